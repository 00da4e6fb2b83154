"""Read ``sensor_msgs/JointState`` messages of a ROS bag into an encoder-log DataFrame.

Uses the pure-Python ``rosbags`` package (ROS 1 ``.bag`` files and ROS 2 bag folders, no
ROS installation). Each message becomes one row: the header stamp (falling back to the bag
time) as ``t_s`` relative to the first message, then ``q{j}_rad``, ``qd{j}_rad_s`` and
``tau{j}_Nm`` in the order of ``joints`` (the name list of the first message by default).
``attrs["joint_names"]`` keeps the names. Messages are matched by joint *name*, so a
publisher that reorders its joints is read correctly; a message that lacks a requested joint
is an error naming the message and the joint. Prismatic joints are not told apart (ROS
does not say): rename ``q{j}_rad`` to ``q{j}_m`` for them.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from rplik.exceptions import DataFormatError

__all__ = ["read_joint_states"]


def read_joint_states(
    path: str | Path, topic: str = "/joint_states", joints: Sequence[str] | None = None
) -> Any:
    """The ``JointState`` messages of ``topic`` in the bag at ``path`` as a DataFrame.

    Parameters
    ----------
    path : str or pathlib.Path
        A ROS 1 ``.bag`` file or a ROS 2 bag folder.
    topic : str
        The topic, ``/joint_states`` by default.
    joints : sequence of str, optional
        Joint names to read, in column order. Default: those of the first message.

    Returns
    -------
    pandas.DataFrame
        Index ``t_s``; columns ``q{j}_rad`` and, where every message has them,
        ``qd{j}_rad_s`` and ``tau{j}_Nm``.

    Raises
    ------
    DataFormatError
        If the bag cannot be read, has no such topic, or a message lacks a joint.
    """
    import pandas as pd

    try:
        from rosbags.highlevel import AnyReader
    except ImportError as exc:  # pragma: no cover - rosbags is in the robots extra
        raise ImportError("Reading ROS bags needs 'rosbags' (pip install rosbags).") from exc
    src = str(path)
    rows_t, pos, vel, eff = [], [], [], []
    names: list[str] | None = list(joints) if joints is not None else None
    try:
        with AnyReader([Path(path)]) as reader:
            conns = [c for c in reader.connections if c.topic == topic]
            if not conns:
                topics = sorted({c.topic for c in reader.connections})
                raise DataFormatError(f"The bag {src!r} has no topic {topic!r}; it has {topics}.")
            for k, (conn, stamp, raw) in enumerate(reader.messages(connections=conns)):
                msg = reader.deserialize(raw, conn.msgtype)
                if names is None:
                    names = list(msg.name)
                index = {n: i for i, n in enumerate(msg.name)}
                missing = [n for n in names if n not in index]
                if missing:
                    raise DataFormatError(
                        f"Message {k} of {topic!r} in {src!r} has no joint {missing[0]!r} "
                        f"(it has {list(msg.name)})."
                    )
                sel = [index[n] for n in names]
                sec = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
                rows_t.append(sec if sec > 0 else stamp * 1e-9)
                pos.append(np.asarray(msg.position, dtype=float)[sel])
                for store, values in ((vel, msg.velocity), (eff, msg.effort)):
                    arr = np.asarray(values, dtype=float)
                    store.append(arr[sel] if len(arr) == len(msg.name) else None)
    except DataFormatError:
        raise
    except Exception as exc:  # rosbags raises its own error classes for broken files
        raise DataFormatError(f"Cannot read the ROS bag {src!r}: {exc}") from exc
    if not rows_t or names is None:
        raise DataFormatError(f"The bag {src!r} has no message on {topic!r}.")
    t = np.asarray(rows_t)
    order = np.argsort(t, kind="stable")
    data: dict[str, Any] = {}
    q = np.array(pos)[order]
    for j in range(len(names)):
        data[f"q{j + 1}_rad"] = q[:, j]
    for store, fmt in ((vel, "qd{j}_rad_s"), (eff, "tau{j}_Nm")):
        if all(v is not None for v in store):
            arr = np.array(store)[order]
            for j in range(len(names)):
                data[fmt.format(j=j + 1)] = arr[:, j]
    frame = pd.DataFrame(data, index=pd.Index(t[order] - t[order][0], name="t_s"))
    frame.attrs["joint_names"] = list(names)
    frame.attrs["source"] = src
    return frame
