"""Recordings open in Foxglove as they are: read here with the `mcap` reader and mcap-protobuf-support
only (what the app itself uses), never with sk8o's own reader.

Checked for a lockstep `sk8o sim` recording and for a recording made by the recorder (`sk8o record`)
of a real-time simulation on an isolated bus: the Foxglove well-known schemas are there, every
message decodes, every topic the shipped layout names is present, the transforms chain map ->
base_link -> camera (and the true pose), and every header stamp is within 1 s of its log time.
"""

from __future__ import annotations

import json
import threading
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

REPO = Path(__file__).resolve().parents[2]
LAYOUT = REPO / "docs" / "foxglove-layout.json"
MISSION = REPO / "missions" / "reach_goal.yaml"
# Layout topics a run has only when people or placed objects are in it (test_foxglove_objects.py).
ONLY_WITH_OBJECTS = {"sim/objects"}

FOXGLOVE_SCHEMAS = {"foxglove.FrameTransforms", "foxglove.PoseInFrame", "foxglove.CompressedImage",
                    "foxglove.RawImage", "foxglove.CameraCalibration", "foxglove.SceneUpdate", "foxglove.Grid",
                    "foxglove.Log", "sk8o.TreeText"}


def layout_topics() -> set[str]:
    from tests.replay.test_replay_layout import topics_named

    return topics_named(json.loads(LAYOUT.read_text()), set())


def header_stamps_ns(msg) -> list[int]:
    """The stamps a message carries: its `timestamp`, or each transform's (FrameTransforms)."""
    if hasattr(msg, "transforms"):
        return [t.timestamp.ToNanoseconds() for t in msg.transforms]
    if "timestamp" in msg.DESCRIPTOR.fields_by_name:
        return [msg.timestamp.ToNanoseconds()]
    return []


class Opened:
    """What a Foxglove-like reader finds in a file."""

    def __init__(self, path: Path) -> None:
        self.schemas: dict[str, str] = {}  # topic -> schema name
        self.messages: dict[str, list] = {}
        self.worst_stamp_gap_s: dict[str, float] = {}
        with open(path, "rb") as f:
            reader = make_reader(f, decoder_factories=[DecoderFactory()])
            self.message_count = sum(reader.get_summary().statistics.channel_message_counts.values())
            decoded = 0
            for schema, channel, message, msg in reader.iter_decoded_messages():
                decoded += 1
                self.schemas[channel.topic] = schema.name
                self.messages.setdefault(channel.topic, []).append(msg)
                for stamp in header_stamps_ns(msg):
                    if stamp:  # unset stamps are checked separately
                        gap = abs(stamp - message.log_time) / 1e9
                        self.worst_stamp_gap_s[channel.topic] = max(gap, self.worst_stamp_gap_s.get(channel.topic, 0.0))
        self.decoded = decoded

    def check(self) -> None:
        assert self.decoded == self.message_count > 0, "every message decodes"
        assert FOXGLOVE_SCHEMAS <= set(self.schemas.values()), FOXGLOVE_SCHEMAS - set(self.schemas.values())
        missing = layout_topics() - set(self.schemas) - ONLY_WITH_OBJECTS
        assert not missing, f"the layout names topics the file does not have: {missing}"
        late = {t: gap for t, gap in self.worst_stamp_gap_s.items() if gap > 1.0}
        assert not late, f"header stamps more than 1 s from log times: {late}"
        frames = {(t.parent_frame_id, t.child_frame_id) for msg in self.messages["tf"] for t in msg.transforms}
        assert {("map", "base_link"), ("base_link", "camera"), ("map", "base_link_truth")} <= frames
        colour = self.messages["camera/colour"][0]
        assert colour.format == "jpeg" and colour.data[:2] == b"\xff\xd8", "a JPEG image"
        depth, calib = self.messages["camera/depth"][0], self.messages["camera/calibration"][0]
        assert depth.encoding == "16UC1" and len(depth.data) == depth.width * depth.height * 2
        assert (calib.width, calib.height) == (depth.width, depth.height) and calib.K[0] > 0
        assert any(line.startswith("[RUNNING]") for t in self.messages["executive/tree_text"] for line in t.lines)


@pytest.fixture(scope="module")
def lockstep_recording(tmp_path_factory) -> Path:
    from bus.config import BusConfig
    from sim.scenario import ScenarioConfig, run_scenario

    path = tmp_path_factory.mktemp("foxglove") / "lockstep.mcap"
    summary, runner = run_scenario(ScenarioConfig(
        str(MISSION), ("mapping_duration_s=1.5",), width=160, height=120, pose_source="slam", record=str(path),
        max_sim_s=12.0, bus=BusConfig.isolated(listen="tcp/127.0.0.1:0"), publish=False))
    runner.close()
    return path


def test_a_lockstep_sim_recording_opens_in_foxglove_as_it_is(lockstep_recording):
    opened = Opened(lockstep_recording)
    opened.check()
    colour = opened.messages["camera/colour"]
    stamps = [c.timestamp.ToNanoseconds() for c in colour]
    assert min(b - a for a, b in zip(stamps[:-1], stamps[1:], strict=True)) >= 0.2e9 - 1, "camera images at most 5 Hz"


def test_a_recording_of_a_realtime_sim_made_by_the_recorder_shares_the_sims_time_base(tmp_path, endpoint):
    """`sk8o record` on a real-time sim: log times follow the sim's `clock`, not the recorder's wall clock."""
    from bus import Bus, BusConfig, Node
    from bus.recorder import Recorder
    from bus_schemas import sk8o_msgs_pb2 as m
    from sim.scenario import ScenarioConfig, ScenarioRunner

    cfg = ScenarioConfig(str(MISSION), ("mapping_duration_s=1.0",), width=160, height=120, pose_source="slam",
                         max_sim_s=6.0, realtime=True, bus=BusConfig.isolated(listen=endpoint))
    runner = ScenarioRunner(cfg)
    bus = Bus(BusConfig.isolated(connect=endpoint))
    node = Node("recorder", bus)
    path = tmp_path / "recorded.mcap"
    recorder = Recorder(node, path)
    seen_clock = threading.Event()
    node.subscribe("clock", lambda received: seen_clock.set())
    try:
        th = threading.Thread(target=runner.run, daemon=True)
        th.start()
        th.join(60)
        assert not th.is_alive(), "the run ends at max_sim_s"
        assert seen_clock.is_set(), "a real-time sim publishes its clock"
        recorder.drain()
    finally:
        recorder.close()
        node.close()
        bus.close()
        runner.close()
    opened = Opened(path)
    opened.check()
    ticks = opened.messages["clock"]
    assert ticks and ticks[-1].now.ToNanoseconds() < 10e9, "sim time starts at zero: log times are not the wall's"
    assert opened.messages["slam/pose"][0].DESCRIPTOR.full_name == m.SlamPose.DESCRIPTOR.full_name
