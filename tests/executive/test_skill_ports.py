"""Skill ports as data: every skill declares the blackboard keys it reads and writes, the blackboard
refuses any other key to it, and the declarations are exactly what the skills do when ticked."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import pytest
from py_trees.common import Status

import skills.catalogue  # noqa: F401  (registers every skill)
from bus_schemas import sk8o_msgs_pb2 as m
from common.received import Received
from executive.mission import load_mission, load_mission_text
from executive.mission.schema import mission_schema
from executive.runtime import Executive
from executive.show import ports_markdown, render_tree
from skills import keys
from skills.base import Skill
from skills.context import Blackboard, ExecutiveContext, PortError, Ports
from skills.inputs import InputSnapshot
from skills.spec import SKILLS, SkillSpec, SpecError
from tests.executive.harness import open_room
from tests.executive.scripted import ScriptedRobot

S = m.MissionStatus
ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "mission-language.md"


# --- declarations ---------------------------------------------------------------------------------

def test_every_registered_skill_declares_its_ports_with_known_keys() -> None:
    for name, spec in SKILLS.items():
        assert spec.declares_ports, f"skill {name} declares no blackboard ports (reads=, writes=)"
        assert set(spec.reads or ()) | set(spec.writes or ()) <= set(keys.KEYS), name
        assert spec.behaviour is not None and spec.behaviour.skill_spec is spec, name


def test_follow_carrot_writes_the_carrot() -> None:
    assert keys.CARROT in SKILLS["follow_carrot"].writes


def test_a_port_must_name_a_key_of_skills_keys_once() -> None:
    with pytest.raises(SpecError, match="'gaol', which skills.keys does not define"):
        SkillSpec("x", (), "doc", reads=("gaol",), writes=())
    with pytest.raises(SpecError, match="must be a tuple of keys, not the string 'goal'"):
        SkillSpec("x", (), "doc", reads="goal", writes=())
    with pytest.raises(SpecError, match="twice"):
        SkillSpec("x", (), "doc", reads=(), writes=(keys.PATH, keys.PATH))


# --- enforcement ----------------------------------------------------------------------------------

def _probe(reads, writes, body, declared: bool = True) -> type[Skill]:
    """A skill class with its own (unregistered) spec whose update runs ``body(skill)``."""
    spec = SkillSpec("probe", (), "a test skill", reads=reads if declared else None,
                     writes=writes if declared else None)

    class Probe(Skill):
        def update(self) -> Status:
            body(self)
            return Status.SUCCESS

    spec.attach(Probe)
    return Probe


def _tick(cls: type[Skill]) -> ExecutiveContext:
    ctx = ExecutiveContext("ports")
    ctx.blackboard.set(keys.PATH, [(0.0, 0.0), (1.0, 0.0)])  # the executive may write anything
    cls("my probe", ctx, {}, "t.yaml:3:7").tick_once()
    return ctx


def test_reading_an_undeclared_key_fails_with_the_skill_and_the_key() -> None:
    cls = _probe((keys.GOAL,), (), lambda s: s.ctx.blackboard.get(keys.PATH))
    with pytest.raises(PortError) as err:
        _tick(cls)
    assert str(err.value) == ("skill 'probe' (node 'my probe') reads blackboard key 'path', which it does not "
                              "declare (it reads goal): add it to reads=(...) in register_skill('probe', ...)")


def test_writing_or_deleting_an_undeclared_key_fails() -> None:
    with pytest.raises(PortError, match="writes blackboard key 'carrot', which it does not declare"):
        _tick(_probe((), (keys.PATH,), lambda s: s.ctx.blackboard.set(keys.CARROT, (1.0, 2.0))))
    with pytest.raises(PortError, match="writes blackboard key 'goal'"):
        _tick(_probe((keys.GOAL,), (), lambda s: s.ctx.blackboard.delete(keys.GOAL)))


def test_writing_does_not_grant_reading() -> None:
    with pytest.raises(PortError, match="reads blackboard key 'path'"):
        _tick(_probe((), (keys.PATH,), lambda s: s.ctx.blackboard.get(keys.PATH)))


def test_the_context_helpers_are_checked_too() -> None:
    with pytest.raises(PortError, match="reads blackboard key 'goal'"):
        _tick(_probe((), (), lambda s: s.ctx.goal()))


def test_a_skill_without_ports_may_touch_no_key() -> None:
    with pytest.raises(PortError, match="declares no blackboard ports"):
        _tick(_probe((), (), lambda s: s.ctx.blackboard.get(keys.GOAL), declared=False))


def test_declared_access_passes_and_records_nothing_extra() -> None:
    cls = _probe((keys.PATH,), (keys.CARROT,),
                 lambda s: s.ctx.blackboard.set(keys.CARROT, tuple(s.ctx.blackboard.get(keys.PATH)[-1])))
    ctx = _tick(cls)
    assert ctx.blackboard.take_changes() == {"path": "[[0.0, 0.0], [1.0, 0.0]]", "carrot": "[1.0, 0.0]"}


def test_terminate_runs_under_the_skills_own_ports() -> None:
    written = []

    class Halted(Skill):
        def update(self) -> Status:
            return Status.RUNNING

        def terminate(self, new_status: Status) -> None:
            self.ctx.blackboard.set(keys.RATE_PAUSED, False)
            written.append(new_status)

    SkillSpec("halted", (), "doc", reads=(), writes=(keys.RATE_PAUSED,)).attach(Halted)
    ctx = ExecutiveContext("ports")
    skill = Halted("halted", ctx, {})
    skill.tick_once()
    with ctx.blackboard.ports(Ports("other", "other", (), ())):  # whoever is halting it
        skill.stop(Status.INVALID)
    assert written == [Status.INVALID]
    assert ctx.blackboard.get(keys.RATE_PAUSED) is False  # outside every skill: open again


def test_an_undeclared_key_fails_the_mission_naming_the_skill_and_its_line(monkeypatch) -> None:
    monkeypatch.setattr(SKILLS["set_goal"], "writes", (keys.GOAL,))  # as if it forgot the path it clears
    robot = ScriptedRobot("mission: {name: p}\ntree:\n  set_goal: {goal: {x: 1.0, y: 0.0}}\n")
    result = robot.tick()
    assert robot.executive.state == S.FAILED
    assert robot.executive.reason == (
        "exception in skill 'set_goal' (scripted.yaml:3:3): PortError: skill 'set_goal' writes blackboard "
        "key 'path', which it does not declare (it writes goal): add it to writes=(...) in "
        "register_skill('set_goal', ...)")
    assert (result.command.speed_mps, result.command.yaw_rate_rps) == (0.0, 0.0)


def test_the_operator_goal_is_written_by_the_executive_outside_any_skill() -> None:
    executive = Executive(load_mission_text("mission: {name: g}\ntree: {goal_reached: {tolerance_m: 0.2}}\n",
                                            "g.yaml"))
    cmd = m.OperatorCommand(action=m.OperatorCommand.SET_GOAL, sender="operator", request_id="1")
    cmd.goal.x, cmd.goal.y = 2.0, 1.0
    result = executive.tick(InputSnapshot(now_ns=1_000_000_000,
                                          commands=(Received("executive/command", cmd, 1_000_000_000, 1, "op"),)))
    assert result.replies[0].accepted
    changes = {kv.key: kv.value for kv in result.snapshot.blackboard_changes}
    assert changes == {"goal": "[2.0, 1.0]", "goal_source": '"operator"'}
    assert executive.state == S.FAILED and executive.reason == "goal_reached: no pose"  # it read the goal


# --- the declarations match what the skills do -----------------------------------------------------

@dataclass
class PortRobot(ScriptedRobot):
    """The scripted robot, with a published floor and a camera yaw rate when asked."""

    floor: bool = False
    yaw_rate_dps: float = 0.0

    def snapshot(self) -> InputSnapshot:
        snap = super().snapshot()
        latest = dict(snap.latest)
        if self.yaw_rate_dps and "slam/pose" in latest:
            latest["slam/pose"].msg.yaw_rate_rps = math.radians(self.yaw_rate_dps)
        if self.floor:
            floor = m.FloorPlane(valid=True, camera_height_m=0.42, method="script")
            floor.timestamp.FromNanoseconds(self.now_ns)
            latest["perception/floor"] = self._received("perception/floor", floor)
        return InputSnapshot(now_ns=snap.now_ns, latest=latest, commands=snap.commands, grid=snap.grid)


def _floor(robot: PortRobot) -> None:
    robot.floor = True
    robot.run(1.0)


def _drive(robot: PortRobot) -> None:
    robot.run(25.0)


def _stall(robot: PortRobot) -> None:
    robot.run(3.0)
    robot.blocked = True
    robot.run(3.0)


def _guards(robot: PortRobot) -> None:
    robot.run(0.5)
    robot.yaw_rate_dps = 90.0  # pause mapping ...
    robot.run(0.3)
    robot.tracking = m.TrackingStatus.LOST  # ... and, while paused, lose tracking: the pause is halted
    robot.run(0.5)
    robot.tracking = m.TrackingStatus.OK
    robot.yaw_rate_dps = 0.0
    robot.run(6.0)


def _recover(robot: PortRobot) -> None:
    robot.run(15.0)


CASES = {
    "floor": ("initialise_floor_plane: {timeout_s: 2.0}", _floor, S.SUCCEEDED),
    "drive": ("""
  sequence:
    - set_goal: {goal: {x: 1.5, y: 0.0}}
    - parallel:
        policy: success_on_one
        children:
          - replan: {period_s: 0.5}  # plans first (no path yet), then keeps or replaces it
          - sequence: [follow_carrot, goal_reached]
""", _drive, S.SUCCEEDED),
    "stall": ("""
  sequence:
    - set_goal: {goal: {x: 3.0, y: 0.0}}
    - plan
    - follow_carrot
""", _stall, S.FAILED),
    "guards": ("""
  guard:
    condition: {stop_on_tracking_loss: {relocalise_timeout_s: 5.0}}
    child:
      guard:
        condition: pause_on_excessive_rate
        child: {wait: {duration_s: 3.0}}
""", _guards, S.SUCCEEDED),
    "recover": ("""
  sequence:
    - set_goal: {goal: {x: 2.0, y: 1.0}}
    - plan
    - map_while_stationary: {duration_s: 0.2}
    - rotate_in_place: {towards: path}
    - rotate_in_place: {towards: goal}
    - force_success: {child: back_up}
    - clear_local_map: {forget_marks: true}
    - wait: {duration_s: 0.2}
    - log: {message: done}
""", _recover, S.SUCCEEDED),
}


def _robot(name: str, tree: str) -> PortRobot:
    body = tree if tree.startswith("\n") else f"\n  {tree}\n"
    robot = PortRobot(f"mission: {{name: {name}}}\ntree:{body}")
    robot.set_grid(*open_room())
    return robot


@pytest.fixture(scope="module")
def observed() -> tuple[dict[str, set[tuple[str, str]]], set[str]]:
    """Every (access, key) each skill made while the cases ran, and the skills they contain."""
    seen: dict[str, set[tuple[str, str]]] = {}
    kinds: set[str] = set()
    for name, (tree, drive, expected) in CASES.items():
        robot = _robot(name, tree)
        robot.executive.ctx.blackboard.trace = set()
        drive(robot)
        assert robot.executive.state == expected, f"{name}: {robot.executive.reason}"
        assert "PortError" not in robot.executive.reason
        for skill, access, key in robot.executive.ctx.blackboard.trace:
            seen.setdefault(skill, set()).add((access, key))
        kinds |= {n.kind for n in robot.executive.mission.tree.walk() if n.category == "skill"}
    return seen, kinds


def test_the_cases_tick_every_registered_skill(observed) -> None:
    _, kinds = observed
    assert kinds == set(SKILLS), f"add a case for {sorted(set(SKILLS) - kinds)}"


@pytest.mark.parametrize("skill", sorted(SKILLS))
def test_declared_ports_are_what_the_skill_does(observed, skill: str) -> None:
    seen, _ = observed
    spec = SKILLS[skill]
    did = seen.get(skill, set())
    assert {key for access, key in did if access == "read"} == set(spec.reads or ()), f"{skill} reads"
    assert {key for access, key in did if access == "write"} == set(spec.writes or ()), f"{skill} writes"


def test_the_check_leaves_the_snapshots_as_they_were() -> None:
    """The same run with the ports checked and with every key open records the same changes."""
    tree = CASES["drive"][0]

    def changes(open_board: bool) -> list[list[tuple[str, str]]]:
        robot = _robot("d", tree)
        if open_board:
            robot.executive.ctx.blackboard.ports = _no_ports  # type: ignore[method-assign]
        out = []
        for _ in range(60):
            result = robot.tick()
            out.append([(kv.key, kv.value) for kv in result.snapshot.blackboard_changes])
        return out

    checked, unchecked = changes(False), changes(True)
    assert checked == unchecked
    assert any(key == keys.CARROT for tick in checked for key, _ in tick)


def _no_ports(_ports: Ports):
    from contextlib import nullcontext

    return nullcontext()


# --- where the ports are shown --------------------------------------------------------------------

def test_show_prints_each_skill_of_the_mission_once_with_its_ports_after_the_tree() -> None:
    mission = load_mission(ROOT / "missions" / "reach_goal.yaml")
    lines = render_tree(mission).splitlines()
    start = lines.index("blackboard ports:")
    ports = lines[start + 1:]
    assert [line.split()[0] for line in ports] == list(dict.fromkeys(
        n.kind for n in mission.tree.walk() if n.category == "skill"))
    assert "  follow_carrot            reads path, path_id, marked_obstacles; writes carrot, cross_track_m, " \
           "free_ahead_m, marked_obstacles" in ports
    assert "  wait                     reads nothing; writes nothing" in ports


def test_schema_annotates_every_skill_with_its_ports() -> None:
    defs = mission_schema()["$defs"]
    for name, spec in SKILLS.items():
        assert defs[name]["x-reads"] == list(spec.reads) and defs[name]["x-writes"] == list(spec.writes)
        assert f"Blackboard: {spec.ports_text()}." in defs[name]["description"]


def test_documented_ports_are_up_to_date() -> None:
    assert ports_markdown() in DOC.read_text(encoding="utf-8"), (
        "regenerate the ports section of docs/mission-language.md from "
        "python3 -c 'from executive.show import ports_markdown; print(ports_markdown(), end=\"\")'")


def test_the_blackboard_outside_a_skill_is_open() -> None:
    board = Blackboard()
    board.set("anything", 1)
    assert board.get("anything") == 1
