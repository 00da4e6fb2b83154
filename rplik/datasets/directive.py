"""The first line of a log rplik wrote: ``#@rplik-log v1 rows=N [sidecar=KIND:SHA256]``.

It records the number of data rows (a truncated file is refused) and the sidecar the log was
written with (a stale or edited sidecar is refused). Logs without it (older or foreign) load as
before.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = ["DIRECTIVE_PREFIX", "Directive", "parse_directive", "render_directive"]

#: First line of a log rplik wrote: the number of data rows, and the sidecar (kind and SHA-256)
#: the log was written with, if any. Logs without it (older or foreign) load as before.
DIRECTIVE_PREFIX = b"#@rplik-log"
_DIRECTIVE = re.compile(
    r"#@rplik-log v1 rows=(?P<rows>[0-9]{1,15})"  # ASCII digits only
    r"(?: sidecar=(?P<kind>yaml|json):(?P<sha>[0-9a-f]{64}))?"
)


@dataclass(frozen=True)
class Directive:
    """What the first line of a log rplik wrote records."""

    rows: int
    sidecar_kind: str | None
    sidecar_sha256: str | None


def render_directive(rows: int, sidecar: tuple[str, str] | None = None) -> str:
    """The first line of a log (with its newline); ``sidecar`` is ``(kind, sha256 hex)``."""
    tail = f" sidecar={sidecar[0]}:{sidecar[1]}" if sidecar else ""
    return f"{DIRECTIVE_PREFIX.decode()} v1 rows={rows}{tail}\n"


def parse_directive(text: str) -> Directive | None:
    """The :class:`Directive` of a first line, or None when it is malformed."""
    m = _DIRECTIVE.fullmatch(text.rstrip())
    if m is None:
        return None
    return Directive(int(m["rows"]), m["kind"], m["sha"])
