"""The finished rows of a fleet run, kept on disk while the rest runs, for ``--resume``.

A fleet of thousands of logs runs for hours; a run killed (a dead scheduler, a lost laptop
lid, Ctrl-C) must not lose what it finished. :class:`Checkpoint` writes every finished record
to a JSON-lines file, rewritten atomically (at most once a second, and at the end), so the
file always holds complete records of one moment. A resumed run checks that the checkpoint
belongs to the same list of logs, keeps its records and identifies only the others; its table
equals the table of a run that was never interrupted. The file is removed when the run ends.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from rplik._atomic import atomic_write
from rplik._strict import StrictInputError, decode_utf8, read_regular_file
from rplik.exceptions import DataFormatError, OutputExistsError

__all__ = ["Checkpoint"]

#: At most one rewrite of the checkpoint per this many seconds (and one at the end).
SAVE_EVERY_S = 1.0
_MAX_BYTES = 1 << 30


def _plain(value: Any) -> Any:
    """numpy scalars as Python numbers (a record's values are numbers and strings)."""
    if hasattr(value, "item"):
        return value.item()
    return value


class Checkpoint:
    """Records of finished logs, on disk (see the module).

    Parameters
    ----------
    path : str or Path
        The checkpoint file.
    logs : sequence of str
        The fleet's logs, in order (a record ``i`` must be of ``logs[i]``).
    resume : bool, default False
        Continue from an existing checkpoint.
    overwrite : bool, default False
        Start over, discarding an existing checkpoint.

    Raises
    ------
    OutputExistsError
        A checkpoint exists and neither ``resume`` nor ``overwrite`` is given.
    DataFormatError
        Resuming from a checkpoint that is unreadable or of another list of logs.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "progress.jsonl"
    >>> cp = Checkpoint(path, ["a.csv", "b.csv"])
    >>> cp.add([(0, {"index": 0, "log": "a.csv", "status": "ok", "x": 1.5})])
    >>> cp.flush()
    >>> Checkpoint(path, ["a.csv", "b.csv"], resume=True).remaining()
    [1]
    """

    def __init__(
        self,
        path: str | Path,
        logs: Sequence[str],
        *,
        resume: bool = False,
        overwrite: bool = False,
    ) -> None:
        self.path = Path(path)
        self.logs = [str(p) for p in logs]
        self.done: dict[int, dict[str, Any]] = {}
        self._saved_at = -math.inf
        self._dirty = False
        exists = self.path.exists() or self.path.is_symlink()
        if exists and resume:
            self._load()
        elif exists and not overwrite:
            raise OutputExistsError(
                f"{self.path}: an interrupted run left its finished rows here; resume it "
                "(--resume, resume=True) or start over (--force, overwrite=True)."
            )

    def _load(self) -> None:
        try:
            text = decode_utf8(
                read_regular_file(self.path, _MAX_BYTES, "checkpoint"), str(self.path)
            )
        except StrictInputError as exc:
            raise DataFormatError(str(exc)) from None
        for n, line in enumerate(text.splitlines(), start=1):
            if not line.strip():
                continue
            try:
                rec = json.loads(line)
                i = int(rec["index"])
                log = rec["log"]
            except (ValueError, KeyError, TypeError):
                raise DataFormatError(
                    f"{self.path}, line {n}: not a record of a fleet run"
                ) from None
            if not 0 <= i < len(self.logs) or self.logs[i] != log:
                raise DataFormatError(
                    f"{self.path}, line {n}: the checkpoint records {log!r} as log {i}, which "
                    "is not this run's; it belongs to another list of logs (--force starts over)."
                )
            self.done[i] = rec

    def remaining(self) -> list[int]:
        """Indices of the logs still to identify, in order."""
        return [i for i in range(len(self.logs)) if i not in self.done]

    def add(self, finished: list[tuple[int, dict[str, Any]]]) -> None:
        """Keep ``(index, record)`` pairs; rewrite the file if the last save is old enough."""
        for i, rec in finished:
            self.done[int(i)] = {k: _plain(v) for k, v in rec.items()}
        self._dirty = True
        if time.monotonic() - self._saved_at >= SAVE_EVERY_S:
            self.flush()

    def flush(self) -> None:
        """Rewrite the file with every record kept (atomically)."""
        if not self._dirty:
            return
        lines = [json.dumps(self.done[i], allow_nan=True) for i in sorted(self.done)]
        self.path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(self.path, "".join(line + "\n" for line in lines), overwrite=True)
        self._saved_at = time.monotonic()
        self._dirty = False

    def records(self) -> list[dict[str, Any]]:
        """Every record kept, in index order."""
        return [self.done[i] for i in sorted(self.done)]

    def remove(self) -> None:
        """Delete the file (the run finished)."""
        self.path.unlink(missing_ok=True)
