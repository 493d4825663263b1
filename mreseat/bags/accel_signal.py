"""One acceleration topic of a bag as a :class:`~mreseat_iso2631.sources.SampledSignal`.

Bag reading is application code (rosbags/mcap); the ISO 2631 package below it only sees the
sampled signal (``mreseat iso2631 evaluate`` and ``mreseat bag evaluate --topic``).
"""

from __future__ import annotations

from pathlib import Path

from mreseat.bags.reader import DEFAULT_ACCEL_FIELDS, iter_messages
from mreseat.bags.resampling import resample
from mreseat.bags.series import read_series
from mreseat_core.errors import ParameterError
from mreseat_iso2631.sources import SampledSignal

__all__ = ["is_bag_path", "read_bag_signal"]


def is_bag_path(path: str | Path) -> bool:
    """True for a rosbag2 directory (has ``metadata.yaml``) or a bare ``.mcap``/``.db3`` file."""
    candidate = Path(path)
    if candidate.is_dir():
        return (candidate / "metadata.yaml").exists() or any(candidate.glob("*.mcap"))
    return candidate.suffix in (".mcap", ".db3")


def read_bag_signal(path: str | Path, *, topic: str, field: str | None = None,
                    fs_hz: float | None = None) -> SampledSignal:
    """Read one acceleration topic of a bag as a uniformly sampled signal.

    Parameters
    ----------
    path : str or Path
        rosbag2 directory (MCAP or sqlite3 storage) or bare ``.mcap`` file.
    topic : str
        Topic name (a relative name matches any namespace, e.g. ``head/accel``).
    field : str, optional
        Dotted field path; default from the message type
        (:data:`~mreseat.bags.reader.DEFAULT_ACCEL_FIELDS`).
    fs_hz : float, optional
        Rate [Hz] to resample onto (linear interpolation on the message stamps); default:
        the record's own mean rate. A record at a uniform rate is returned sample for sample.

    Raises
    ------
    ParameterError
        A message type without a default field (and no ``field``), or fewer than 2 samples.
    BagError
        Missing bag, topic or field.
    """
    if field is None:
        msg_type = next(iter((t for _, t, _ in iter_messages(path, topic))), "")
        if msg_type not in DEFAULT_ACCEL_FIELDS:
            msg = (f"topic {topic!r} has type {msg_type!r} with no default acceleration field; "
                   f"pass --field (known types: {sorted(DEFAULT_ACCEL_FIELDS)})")
            raise ParameterError(msg)
        field = DEFAULT_ACCEL_FIELDS[msg_type]
    series = read_series(path, topic, field)
    if series.values.size < 2:
        msg = f"topic {topic!r} of {str(path)!r} has {series.values.size} sample; expected >= 2"
        raise ParameterError(msg)
    rate = fs_hz if fs_hz is not None else (series.values.size - 1) / float(series.time_s[-1])
    samples = resample(series, rate)
    return SampledSignal(samples, float(rate), f"{path}:{series.topic}:{field}")
