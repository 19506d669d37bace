"""People and objects placed during a run show in its picture and in Foxglove.

Two real lockstep runs of the default mission in the lab at 160x120 on the simulator's true pose, one
with scenario events (a person walks across the room, a box appears) and the same one without: the
recording's sim/truth says where the person and the box were, the run's picture (debug/plot.py) draws
them and only then, and the `sim/objects` channel opens in Foxglove's own reader (mcap-protobuf-support)
with a cylinder for the person and a cube for the box, in the map frame.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from bus_schemas import sk8o_msgs_pb2 as m
from common.foxglove_channels import OBJECTS_TOPIC, FoxgloveChannels
from common.recording import read_messages
from debug.plot import PERSON_BGR, PLACED_BGR, plot_recording
from scenarios.execute import execute_run
from scenarios.expand import RunOptions, expand
from scenarios.loader import load_scenario

REPO = Path(__file__).resolve().parents[2]
MISSION = (REPO / "missions" / "reach_goal.yaml").as_posix()
FAST = RunOptions(resolution=(160, 120), pose_source="truth")
# Map frame: the person walks across the room 2 m ahead while the robot maps standing still; the box
# appears off the route to the goal (5.4, 1.6).
EVENTS = """events:
  - name: a person crosses
    when: {at_s: 1.0}
    do: {actor: {name: visitor, path: [[2.0, -1.0], [2.0, 1.5]], speed_mps: 0.5, radius_m: 0.3}}
  - name: a box appears
    when: {at_s: 2.0}
    do: {spawn_box: {name: parcel, centre: [1.5, -1.2], size: [0.6, 0.4], yaw_deg: 30, height_m: 0.6}}
"""
BOX_MAP_XY = (1.5, -1.2)
PERSON_END_MAP_XY = (2.0, 1.5)


def _run(out: Path, events: str):
    out.mkdir(parents=True, exist_ok=True)
    path = out / "s.yaml"
    path.write_text(f"scenario: {{name: s}}\nmission: {MISSION}\nworld: lab\nrun: {{max_sim_s: 15}}\n{events}"
                    "expect: {min_clearance_m: 0.0}\n", encoding="utf-8")
    (spec,) = expand(load_scenario(path), FAST)
    result = execute_run(spec, out / "out", picture=False)
    assert result.outcome != "error" and result.recording and Path(result.recording).exists(), result.failures
    return Path(result.recording)


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Path]:
    tmp = tmp_path_factory.mktemp("objects")
    return {"with": _run(tmp / "with", EVENTS), "without": _run(tmp / "without", "")}


def count_colour(img: np.ndarray, bgr) -> int:
    return int(np.count_nonzero(np.all(img == np.array(bgr, dtype=np.uint8), axis=-1)))


def test_the_recorded_truth_has_the_person_walking_and_the_box_where_it_appeared(runs):
    truths = [r.decode() for r in read_messages(runs["with"], topics=["sim/truth"])]
    first = next(i for i, t in enumerate(truths) if t.objects)
    assert 0.9 <= truths[first].timestamp.ToNanoseconds() / 1e9 <= 1.2, "the person comes with the event"
    last = {o.name: o for o in truths[-1].objects}
    assert sorted(last) == ["parcel", "visitor"] and (last["visitor"].kind, last["parcel"].kind) == ("person", "box")
    person, box = last["visitor"], last["parcel"]
    assert (person.pose_map.x_m, person.pose_map.y_m) == pytest.approx(PERSON_END_MAP_XY, abs=1e-6)
    assert (box.pose_map.x_m, box.pose_map.y_m) == pytest.approx(BOX_MAP_XY, abs=1e-6)
    assert box.pose_map.yaw_rad == pytest.approx(np.radians(30.0), abs=1e-9)
    trail = np.array([(o.pose_map.x_m, o.pose_map.y_m) for t in truths for o in t.objects if o.name == "visitor"])
    assert np.allclose(trail[:, 0], 2.0) and np.all(np.diff(trail[:, 1]) >= 0.0), "straight across, never back"
    assert trail[0, 1] == pytest.approx(-1.0, abs=0.04), "from the first waypoint (one step of walking at most)"
    plain = [r.decode() for r in read_messages(runs["without"], topics=["sim/truth"])]
    assert plain and not any(t.objects for t in plain)


def test_the_picture_draws_the_person_and_the_box_only_when_the_run_has_them(runs, tmp_path):
    counts = {}
    for name, recording in runs.items():
        summary = plot_recording(recording, tmp_path / f"{name}.png")
        img = cv2.imread(str(summary.path))
        counts[name] = (count_colour(img, PERSON_BGR), count_colour(img, PLACED_BGR))
    assert counts["with"][0] > 200, "the person's trail and where they stopped"
    assert counts["with"][1] > 50, "the box's outline"
    assert counts["without"] == (0, 0), "nothing of the kind in a run without people or placed objects"


def test_the_objects_open_in_foxglove_as_a_scene_in_the_map_frame(runs):
    from tests.replay.test_foxglove_recording import Opened

    opened = Opened(runs["with"])
    opened.check()
    assert opened.schemas["sim/objects"] == "foxglove.SceneUpdate"
    updates = opened.messages["sim/objects"]
    assert len(updates) < len(opened.messages["sim/truth"]) / 2, "only changes: not once a step when still"
    last = {e.id: e for e in updates[-1].entities}
    assert sorted(last) == ["box/parcel", "person/visitor"], "the last update holds everything there is"
    person, box = last["person/visitor"], last["box/parcel"]
    assert person.frame_id == box.frame_id == "map"
    (cyl,) = person.cylinders
    assert (cyl.pose.position.x, cyl.pose.position.y) == pytest.approx(PERSON_END_MAP_XY, abs=1e-6)
    assert cyl.size.x == pytest.approx(0.6) and cyl.pose.position.z == pytest.approx(cyl.size.z / 2)
    (cube,) = box.cubes
    assert (cube.pose.position.x, cube.pose.position.y, cube.pose.position.z) == pytest.approx((*BOX_MAP_XY, 0.3))
    assert (cube.size.x, cube.size.y, cube.size.z) == pytest.approx((0.6, 0.4, 0.6))
    assert cube.pose.orientation.z == pytest.approx(np.sin(np.radians(15.0)), abs=1e-9)
    assert [t.text for t in person.texts] == ["visitor"] and [t.text for t in box.texts] == ["parcel"]
    with open(runs["without"], "rb") as f:
        topics = {c.topic for c in make_reader(f, decoder_factories=[DecoderFactory()]).get_summary().channels.values()}
    assert "sim/truth" in topics and "sim/objects" not in topics


def test_an_object_removed_is_deleted_from_the_scene():
    fc = FoxgloveChannels()

    def truth(stamp_ns: int, *names: str) -> m.SimTruth:
        t = m.SimTruth(objects=[m.SimObject(name=n, kind="cylinder", radius_m=0.1, height_m=0.5) for n in names])
        t.timestamp.FromNanoseconds(stamp_ns)
        return t

    def scene(msg: m.SimTruth) -> SceneUpdate | None:
        derived = [d for d in fc.derive("sim/truth", msg) if d.topic == OBJECTS_TOPIC]
        return SceneUpdate.FromString(derived[0].data) if derived else None

    assert scene(truth(1)) is None, "no objects: no channel"
    both = scene(truth(2, "a", "b"))
    assert both is not None and [e.id for e in both.entities] == ["cylinder/a", "cylinder/b"]
    assert scene(truth(3, "a", "b")) is None, "nothing changed"
    one = scene(truth(4, "a"))
    assert one is not None and [d.id for d in one.deletions] == ["cylinder/b"] and len(one.entities) == 1
    none = scene(truth(5))
    assert none is not None and [d.id for d in none.deletions] == ["cylinder/a"] and not none.entities
    fc.reset()
    again = scene(truth(6, "a"))
    assert again is not None and [e.id for e in again.entities] == ["cylinder/a"], "after a seek it starts afresh"
