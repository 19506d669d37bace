"""`sk8o record` writes real MCAP that mcap's own reader decodes; `--recover` mends a SIGKILLed file."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from bus import Node
from bus.wait import wait_for_match, wait_for_node
from bus_schemas import sk8o_msgs_pb2 as m
from common.recording import read_messages
from tests.conftest import python_env

TOPICS = ("cmd/auto", "executive/tree", "executive/command")


def _record_cmd(endpoint: str, out, *extra: str) -> list[str]:
    return [sys.executable, "-m", "sk8o.cli", "record", "-o", str(out), "--connect", endpoint,
            "--no-scouting", *extra]


def _messages(i: int):
    return {
        "cmd/auto": m.VelocityCommand(speed_mps=0.001 * i, yaw_rate_rps=-0.002 * i, source="test"),
        "executive/tree": m.TreeSnapshot(tick=i, mission="rec", nodes=[m.TreeNode(id=1, name="root",
                                                                                  status="RUNNING")]),
        "executive/command": m.OperatorCommand(action=m.OperatorCommand.SET_GOAL, goal=m.Point2(x=i, y=-i)),
    }


def test_record_1000_messages_on_3_topics_decodes_back_equal_with_schemas(bus, tmp_path):
    out = tmp_path / "rec.mcap"
    proc = subprocess.Popen(_record_cmd(bus.config.listen[0], out, "--max-messages", "1000"),
                            env=python_env(), stderr=subprocess.PIPE, text=True)
    assert wait_for_node(bus, "recorder", 30), "recorder did not come up"
    node = Node("source", bus)
    pubs = {t: node.publisher(t) for t in TOPICS}
    for p in pubs.values():
        assert wait_for_match(p, 20)
    sent = {t: [] for t in TOPICS}
    for i in range(334):
        for t, msg in _messages(i).items():
            if sum(len(v) for v in sent.values()) < 1000:
                pubs[t].publish(msg)
                sent[t].append(msg)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err
    node.close()

    decoded = {t: [] for t in TOPICS}
    with open(out, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        schema_names = {s.name for s in summary.schemas.values()}
        for schema, channel, _message, proto in reader.iter_decoded_messages():
            assert schema.encoding == "protobuf"
            decoded.setdefault(channel.topic, []).append(proto)
    # The bus topics' schemas, and the Foxglove channels derived from the tree (text and status log).
    assert schema_names == {"sk8o.VelocityCommand", "sk8o.TreeSnapshot", "sk8o.OperatorCommand",
                            "sk8o.TreeText", "foxglove.Log"}
    assert set(decoded) - set(TOPICS) == {"executive/tree_text", "executive/log"}
    assert len(decoded["executive/tree_text"]) == len(sent["executive/tree"]), "one text per snapshot"
    for t in TOPICS:
        assert [d.SerializeToString() for d in decoded[t]] == [s.SerializeToString() for s in sent[t]], t
    assert sum(len(decoded[t]) for t in TOPICS) == 1000


def test_sigkilled_recorder_leaves_a_file_that_recover_makes_valid(bus, tmp_path):
    out = tmp_path / "killed.mcap"
    fixed = tmp_path / "fixed.mcap"
    proc = subprocess.Popen(_record_cmd(bus.config.listen[0], out), env=python_env(),
                            stderr=subprocess.DEVNULL)
    assert wait_for_node(bus, "recorder", 30)
    node = Node("source", bus)
    pub = node.publisher("cmd/auto")
    assert wait_for_match(pub, 20)
    batch_a = [m.VelocityCommand(speed_mps=i * 1e-3, source="a") for i in range(500)]
    for msg in batch_a:
        pub.publish(msg)
    # Wait until the recorder has flushed batch A to disk: the event is the data being readable.
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        if out.exists() and sum(1 for _ in read_messages(out)) >= 500:
            break
        time.sleep(0.05)
    else:
        raise AssertionError("recorder never flushed the first batch")
    batch_b = [m.VelocityCommand(speed_mps=1 + i * 1e-3, source="b") for i in range(100)]
    for msg in batch_b:
        pub.publish(msg)
    proc.send_signal(signal.SIGKILL)
    proc.wait(10)
    node.close()

    with open(out, "rb") as f:  # the cut file has no summary/footer
        try:
            make_reader(f).get_summary()
            cut_is_valid = True
        except Exception:  # noqa: BLE001 - any error means the file is not a valid MCAP
            cut_is_valid = False
    result = subprocess.run([sys.executable, "-m", "sk8o.cli", "record", "--recover", str(out), "-o",
                             str(fixed)], env=python_env(), capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    with open(fixed, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_summary() is not None
        got = [proto for _, _, _, proto in reader.iter_decoded_messages()]
    sent = batch_a + batch_b
    assert len(got) >= 500
    assert [g.SerializeToString() for g in got] == [s.SerializeToString() for s in sent[: len(got)]]
    assert not cut_is_valid or len(got) == 600


def test_recover_refuses_to_overwrite_its_input(tmp_path):
    path = tmp_path / "x.mcap"
    path.write_bytes(b"")
    result = subprocess.run([sys.executable, "-m", "sk8o.cli", "record", "--recover", str(path), "-o",
                             str(path)], env=python_env(), capture_output=True, text=True, timeout=60)
    assert result.returncode == 2  # not done: it would overwrite its input (sk8o/cli.py convention)
    assert "new file" in result.stderr
