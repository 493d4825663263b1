"""Reading bags without ROS: floor records to replay and graph recordings to evaluate.

One concept per module:

* :mod:`~mreseat.bags.reader`: open a bag (rosbag2 MCAP/sqlite3 or bare ``.mcap``), resolve
  topics, iterate messages, read a scalar field, :func:`bag_info`;
* :mod:`~mreseat.bags.series`: one scalar field of one topic over time (:class:`Series`);
* :mod:`~mreseat.bags.resampling`: a series on the plant's uniform grid (:func:`resample`);
* :mod:`~mreseat.bags.replay`: the excitation node's floor replay (:class:`ReplayConfig`,
  :func:`load_floor`);
* :mod:`~mreseat.bags.recording`: a graph run as arrays (:func:`read_recording`), decoded
  by the topic contract of :mod:`mreseat_msgs_py.topics`;
* :mod:`~mreseat.bags.accel_signal`: one acceleration topic as an ISO 2631 sampled signal
  (:func:`read_bag_signal`);
* :mod:`~mreseat.bags.recover`: a damaged MCAP bag (a killed writer, a cut file): detected
  (:func:`damage`) and rebuilt from its complete messages (:func:`recover_bag`).

Times are int nanoseconds at the bag boundary and float seconds after :func:`resample`.
"""

from mreseat.bags.accel_signal import is_bag_path, read_bag_signal
from mreseat.bags.reader import (
    DEFAULT_ACCEL_FIELDS,
    BagDamagedError,
    BagInfo,
    TopicInfo,
    bag_info,
    find_topic,
    iter_messages,
)
from mreseat.bags.recording import Recording, read_recording
from mreseat.bags.recover import RecoveryReport, damage, recover_bag
from mreseat.bags.replay import ReplayConfig, load_floor, load_floor_acceleration
from mreseat.bags.resampling import resample
from mreseat.bags.series import TIME_SOURCES, Series, TimeSource, read_series

__all__ = [
    "DEFAULT_ACCEL_FIELDS",
    "TIME_SOURCES",
    "BagDamagedError",
    "BagInfo",
    "Recording",
    "RecoveryReport",
    "ReplayConfig",
    "Series",
    "TimeSource",
    "TopicInfo",
    "bag_info",
    "damage",
    "find_topic",
    "is_bag_path",
    "iter_messages",
    "load_floor",
    "load_floor_acceleration",
    "read_bag_signal",
    "read_recording",
    "read_series",
    "recover_bag",
    "resample",
]
