"""A tiny ROS 1 bag of /joint_states, written here with rosbags, read back into the log schema."""

from __future__ import annotations

import numpy as np
import pytest

from rplik.datasets.rosbag import read_joint_states
from rplik.exceptions import DataFormatError

rosbags = pytest.importorskip("rosbags")


def write_bag(path, names_per_msg, n=20):  # type: ignore[no-untyped-def]
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS1_NOETIC)
    JointState = ts.types["sensor_msgs/msg/JointState"]
    Header = ts.types["std_msgs/msg/Header"]
    Time = ts.types["builtin_interfaces/msg/Time"]
    with Writer(path) as writer:
        conn = writer.add_connection("/joint_states", JointState.__msgtype__, typestore=ts)
        for k in range(n):
            names = names_per_msg(k)
            t = 100.0 + 0.01 * k
            value = {name: (j + 1) * 0.1 * k for j, name in enumerate(sorted(names))}
            msg = JointState(
                header=Header(
                    seq=k, stamp=Time(sec=int(t), nanosec=round((t % 1) * 1e9)), frame_id=""
                ),
                name=list(names),
                position=np.array([value[m] for m in names]),
                velocity=np.array([10 * value[m] for m in names]),
                effort=np.array([-value[m] for m in names]),
            )
            writer.write(conn, int(t * 1e9), ts.serialize_ros1(msg, JointState.__msgtype__))
    return path


def test_joint_states_become_the_encoder_log_schema(tmp_path) -> None:  # type: ignore[no-untyped-def]
    # The publisher swaps the order of its joints every other message: matched by name.
    bag = write_bag(tmp_path / "js.bag", lambda k: ["a", "b"] if k % 2 else ["b", "a"])
    df = read_joint_states(bag, joints=["a", "b"])
    assert list(df.columns) == ["q1_rad", "q2_rad", "qd1_rad_s", "qd2_rad_s", "tau1_Nm", "tau2_Nm"]
    np.testing.assert_allclose(df.index.to_numpy(), 0.01 * np.arange(20), atol=1e-6)
    np.testing.assert_allclose(df["q1_rad"], 0.1 * np.arange(20))
    np.testing.assert_allclose(df["q2_rad"], 0.2 * np.arange(20))
    np.testing.assert_allclose(df["tau2_Nm"], -0.2 * np.arange(20))
    assert df.attrs["joint_names"] == ["a", "b"]


def test_bad_bags_are_named(tmp_path) -> None:  # type: ignore[no-untyped-def]
    bag = write_bag(tmp_path / "gap.bag", lambda k: ["a", "b"] if k != 3 else ["a"])
    with pytest.raises(DataFormatError, match=r"Message 3 .* no joint 'b'"):
        read_joint_states(bag)
    with pytest.raises(DataFormatError, match="no topic '/other'"):
        read_joint_states(bag, topic="/other")
    junk = tmp_path / "junk.bag"
    junk.write_bytes(b"not a bag")
    with pytest.raises(DataFormatError, match=r"junk\.bag"):
        read_joint_states(junk)
