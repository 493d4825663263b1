"""``mreseat bag recover`` and damaged bags, without ROS: good bags cut at random offsets.

The reference for what a cut bag holds is the good bag itself, read by the ``mcap``
package (its messages in file order and its chunk index), not by the code under test.
"""

from __future__ import annotations

import hashlib
import random
import sys
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap.records import Message
from mcap.stream_reader import StreamReader
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer

from mreseat.bags import BagDamagedError, bag_info, damage, iter_messages, recover_bag
from mreseat.cli import main
from mreseat.recording.mcap_append import bag_appender

sys.path.insert(0, str(Path(__file__).parent))
from test_mcap_append import STORE, TOPIC_TYPES, _records

FLUSH_EVERY = 150  # messages per chunk: the recorder's chunk_period_s, in messages


def _good_bag(path: Path, n: int = 2000, seed: int = 5) -> Path:
    """A closed bag of the graph's types, chunks closed every FLUSH_EVERY messages."""
    writer = Writer(path, version=8, storage_plugin=StoragePlugin.MCAP)
    with writer:
        conns = [writer.add_connection(t, ty, typestore=STORE) for t, ty in TOPIC_TYPES]
        appender = bag_appender(writer)
        for k, (i, log_ns, data) in enumerate(_records(n, seed)):
            appender.write(conns[i], log_ns, data)
            if k % FLUSH_EVERY == FLUSH_EVERY - 1:
                appender.flush()
    return path


def _file_order(mcap: Path) -> list[tuple[int, int, bytes]]:
    """(channel, log time, data) of every message, in file order (the mcap package)."""
    with mcap.open("rb") as f:
        return [(r.channel_id, r.log_time, r.data) for r in StreamReader(f).records
                if isinstance(r, Message)]


def _recovered(out: Path) -> list[tuple[str, int, bytes]]:
    """(topic, log time, data) of the recovered bag, through rosbags' AnyReader, and the
    same messages through the mcap reader (checked equal as multisets)."""
    with AnyReader([out]) as reader:
        rosbags_msgs = sorted((c.topic, t, bytes(d)) for c, t, d in reader.messages())
    with next(out.glob("*.mcap")).open("rb") as f:
        mcap_msgs = sorted((ch.topic, m.log_time, bytes(m.data))
                           for _, ch, m in make_reader(f).iter_messages())
    assert rosbags_msgs == mcap_msgs
    return rosbags_msgs


def test_a_whole_bag_is_recovered_entirely(tmp_path: Path) -> None:
    bag = _good_bag(tmp_path / "good")
    report = recover_bag(bag)
    assert report.output == str(tmp_path / "good.recovered")
    assert report.stopped == ""
    assert report.skipped_bytes == 0
    topics = {c: t for c, (t, _) in enumerate(TOPIC_TYPES, start=1)}
    reference = sorted((topics[c], t, d) for c, t, d in _file_order(bag / "good.mcap"))
    assert _recovered(Path(report.output)) == reference
    assert report.message_count == 2000
    assert (Path(report.output) / "metadata.yaml").is_file()


@pytest.fixture(scope="module")
def good_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One closed 2000-message bag, shared by the cut tests (only read)."""
    return _good_bag(tmp_path_factory.mktemp("shared") / "good")


@pytest.mark.parametrize("seed", range(8))
def test_a_bag_cut_at_a_random_offset_keeps_every_complete_message(
        tmp_path: Path, good_bag: Path, seed: int) -> None:
    good = good_bag
    data = (good / "good.mcap").read_bytes()
    order = _file_order(good / "good.mcap")
    cut = random.Random(seed).randrange(200, len(data) - 100)
    bag = tmp_path / "cut"
    bag.mkdir()
    (bag / "cut.mcap").write_bytes(data[:cut])
    digest = hashlib.sha256((bag / "cut.mcap").read_bytes()).hexdigest()

    assert "no metadata.yaml" in damage(bag)
    assert "end magic" in damage(bag)
    report = recover_bag(bag)

    # every message of a chunk that ends before the cut is there, in file order, unchanged
    with (good / "good.mcap").open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    complete = sum(1 for c in summary.chunk_indexes
                   if c.chunk_start_offset + c.chunk_length <= cut) * FLUSH_EVERY
    complete = min(complete, len(order))
    n = report.message_count
    assert complete <= n <= len(order)
    assert n - complete == report.partial_chunk_messages  # the cut chunk's complete ones
    topics = {c: t for c, (t, _) in enumerate(TOPIC_TYPES, start=1)}
    assert _recovered(Path(report.output)) == sorted(
        (topics[c], t, d) for c, t, d in order[:n])
    assert report.file_bytes == cut
    assert 0 <= report.skipped_bytes < cut
    assert report.stopped
    # the original is untouched
    assert hashlib.sha256((bag / "cut.mcap").read_bytes()).hexdigest() == digest
    assert not (bag / "metadata.yaml").exists()


def test_bag_info_on_a_cut_bag_names_the_damage_and_the_recover_command(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    good = _good_bag(tmp_path / "good", n=600)
    data = (good / "good.mcap").read_bytes()
    bag = tmp_path / "cut"
    bag.mkdir()
    (bag / "cut.mcap").write_bytes(data[: len(data) // 2])
    assert main(["bag", "info", str(bag)]) == 1
    err = capsys.readouterr().err
    assert "damaged" in err
    assert f"mreseat bag recover '{bag}'" in err
    assert "Traceback" not in err
    with pytest.raises(BagDamagedError, match="end magic"):
        bag_info(bag / "cut.mcap")  # a bare, cut .mcap too
    with pytest.raises(BagDamagedError, match="recover"):
        list(iter_messages(bag, "/head/accel"))
    # a whole bag whose metadata.yaml is missing (a writer killed after its last chunk)
    (good / "metadata.yaml").unlink()
    with pytest.raises(BagDamagedError, match=r"no metadata\.yaml"):
        bag_info(good)


def test_recover_cli_exit_codes_and_json(tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    import json

    good = _good_bag(tmp_path / "good", n=600)
    data = (good / "good.mcap").read_bytes()
    bag = tmp_path / "cut.mcap"
    bag.write_bytes(data[: 2 * len(data) // 3])
    out = tmp_path / "rebuilt"
    assert main(["bag", "recover", str(bag), "--out", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["output"] == str(out)
    assert doc["message_count"] > 0
    assert sum(t["count"] for t in doc["topics"].values()) == doc["message_count"]
    assert main(["bag", "info", str(out)]) == 0
    capsys.readouterr()
    # the output exists: refused, nothing overwritten
    before = sorted(p.name for p in out.iterdir())
    assert main(["bag", "recover", str(bag), "--out", str(out)]) == 1
    assert sorted(p.name for p in out.iterdir()) == before
    # not a bag: exit 2 with a message
    (tmp_path / "text.mcap").write_text("hello")
    assert main(["bag", "recover", str(tmp_path / "text.mcap")]) == 2
    assert main(["bag", "recover", str(tmp_path / "missing")]) == 2
    assert "not an MCAP file" in capsys.readouterr().err
    # only the header survived: nothing to recover, exit 1, no empty bag left behind
    (tmp_path / "head.mcap").write_bytes(data[:40])
    assert main(["bag", "recover", str(tmp_path / "head.mcap")]) == 1
    assert not (tmp_path / "head.mcap.recovered").exists()


def test_an_open_bag_is_recoverable_after_each_flush(tmp_path: Path) -> None:
    """A writer that is never closed (what a SIGKILL leaves): after ``flush`` every message
    written so far is in the file, schemas and channels included."""
    writer = Writer(tmp_path / "open", version=8, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    conns = [writer.add_connection(t, ty, typestore=STORE) for t, ty in TOPIC_TYPES]
    appender = bag_appender(writer)
    records = _records(400, seed=9)
    for i, log_ns, data in records[:250]:
        appender.write(conns[i], log_ns, data)
    assert appender.flush()
    assert not appender.flush()  # nothing new: no empty chunk
    for i, log_ns, data in records[250:]:
        appender.write(conns[i], log_ns, data)  # in the open chunk, not in the file
    report = recover_bag(tmp_path / "open", tmp_path / "rec")
    assert report.message_count == 250
    assert sorted(t for _, t, _ in _recovered(tmp_path / "rec")) == sorted(
        t for _, t, _ in records[:250])
    writer.close()


def test_readers_skip_and_report_messages_that_do_not_decode(tmp_path: Path) -> None:
    """What the recorder records from a garbage publisher: the readers skip it, count it,
    and warn once; the good messages around it are read."""
    import numpy as np
    from test_mcap_append import _message

    from mreseat.bags.reader import UndecodableMessages, iter_topics

    rng = np.random.default_rng(0)
    accel = "geometry_msgs/msg/AccelStamped"
    with Writer(tmp_path / "g", version=8, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection("/head/accel", accel, typestore=STORE)
        writer.write(conn, 1, _message(accel, "/head/accel", 1, rng))
        writer.write(conn, 2, b"\x00\x01\x00\x00" + bytes.fromhex("ffffffff") + b"garbage")
        writer.write(conn, 3, b"\x00\x01\x00\x00\x05\x00\x00\x00")
        writer.write(conn, 4, _message(accel, "/head/accel", 4, rng))
    with pytest.warns(UndecodableMessages, match=r"skipped 2 messages .*'/head/accel': 2"):
        assert [t for t, _, _ in iter_messages(tmp_path / "g", "head/accel")] == [1, 4]
    with pytest.warns(UndecodableMessages, match="skipped 2"):
        assert [t for _, t, _, _ in iter_topics(tmp_path / "g", ["head/accel"])] == [1, 4]
