"""Load scenario files with every problem positioned, as mission files are.

Order of work: read the text (bounded, like a mission), compose it with positions
(executive.mission.yamlsource), check the structure against the JSON Schema (scenarios/schema.py),
then what a schema cannot say: the mission exists and is valid with the scenario's parameters (its own
errors point into the mission file), the world loads, each varied value is a valid parameter value, the
reason is a regular expression, topics are the bus's and message fields are the topic's. All problems
of a file come out at once, sorted by position, as executive.mission's MissionErrors.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import jsonschema
import yaml
from google.protobuf.descriptor import Descriptor

from bus_schemas.registry import TOPICS
from common.boundedfile import FileTooBig, NotARegularFile, read_bounded
from executive.mission import validate_file, validate_text
from executive.mission.errors import MissionError, MissionErrors, listing, nearest
from executive.mission.limits import MAX_FILE_BYTES
from executive.mission.yamlsource import Pos, YMap, YSeq, YValue, plain, read_yaml
from scenarios.model import Scenario, WorldRef, flow_text
from scenarios.schema import scenario_schema
from sim import edits
from sim.world import World, WorldError, is_world_name, load_world, resolve_world

__all__ = ["load_scenario", "find_scenario_files", "is_scenario_file", "ScenarioErrors"]

ScenarioErrors = MissionErrors
_VALIDATOR = jsonschema.Draft202012Validator(scenario_schema())
MAX_RUNS = 10_000
"""Runs one scenario may expand to: every combination of its `vary:` lists is a run."""
_SCENARIO_KEY = re.compile(r"^scenario\s*:", re.MULTILINE)


def is_scenario_file(path: Path) -> bool:
    """A YAML file whose top level has a `scenario:` key (a folder may hold missions and worlds too)."""
    try:
        head = read_bounded(path, MAX_FILE_BYTES)
    except (OSError, FileTooBig, NotARegularFile):
        return path.suffix in (".yaml", ".yml")  # let the loader say what is wrong with it
    return bool(_SCENARIO_KEY.search(head.decode("utf-8", errors="replace")))


def find_scenario_files(paths: Iterable[str | Path]) -> list[Path]:
    """Scenario files named or found (recursively, sorted) in the folders named; a named file is always
    taken, so a file that is not a scenario gets a positioned error rather than being skipped."""
    found: list[Path] = []
    for raw in paths:
        path = Path(raw)
        if path.is_dir():
            found.extend(p for p in sorted(path.rglob("*.y*ml")) if p.suffix in (".yaml", ".yml")
                         and is_scenario_file(p))
        else:
            found.append(path)
    return list(dict.fromkeys(found))


def load_scenario(path: str | Path) -> Scenario:
    """The scenario in ``path``; raises ScenarioErrors listing every problem of the file."""
    file = str(path)
    text = _read(file)
    root, errors = read_yaml(text, file)
    if root is None:
        raise ScenarioErrors(errors)
    if errors:
        raise ScenarioErrors(errors)
    document = plain(root)
    errors = [_schema_error(e, root, file) for e in _VALIDATOR.iter_errors(document)]
    if errors:
        raise ScenarioErrors(errors)
    assert isinstance(root, YMap)  # the schema says the top is a mapping
    checker = _Checker(file, root)
    scenario = checker.scenario(document)
    if checker.errors:
        raise ScenarioErrors(checker.errors)
    return scenario


def _read(file: str) -> str:
    def fail(message: str) -> MissionErrors:
        return ScenarioErrors([MissionError(file, 1, 1, message)])

    try:
        data = read_bounded(file, MAX_FILE_BYTES)
    except FileNotFoundError:
        raise fail("the scenario file does not exist") from None
    except FileTooBig as exc:
        raise fail(f"the scenario file is larger than the limit ({exc.size} bytes)") from None
    except NotARegularFile as exc:
        raise fail(f"the scenario file is {exc}") from None
    except OSError as exc:
        raise fail(f"cannot read the scenario file: {exc.strerror or exc}") from None
    try:
        return data.decode("utf-8").replace("\r\n", "\n")
    except UnicodeDecodeError:
        raise fail("the scenario file is not UTF-8 text") from None


# --- positions --------------------------------------------------------------------------------


def _locate(root: YValue, path: Iterable[Any]) -> tuple[YValue | None, Pos]:
    """The value at a JSON path and the best position for it (a key's own position for a mapping entry)."""
    node: YValue | None = root
    pos = root.pos
    for step in path:
        if isinstance(node, YMap) and isinstance(step, str) and step in node.values:
            pos = node.keys[step]
            node = node.values[step]
        elif isinstance(node, YSeq) and isinstance(step, int) and step < len(node.items):
            node = node.items[step]
            pos = node.pos
        else:
            break
    return node, pos


def _where(path: Iterable[Any]) -> str:
    text = ""
    for step in path:
        text += f"[{step}]" if isinstance(step, int) else (f".{step}" if text else str(step))
    return text or "scenario file"


def _show(value: Any) -> str:
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    if value is None:
        return "nothing"
    text = repr(value)
    return text if len(text) <= 60 else text[:60] + "..."


_TYPE_NAMES = {"number": "a number", "integer": "an integer", "string": "a string", "object": "a mapping",
               "array": "a list", "boolean": "true or false"}


def _schema_error(error: jsonschema.ValidationError, root: YValue, file: str) -> MissionError:
    """One schema violation as a positioned, plain-words error."""
    if error.validator in ("anyOf", "oneOf") and error.context:
        deepest = max(error.context, key=lambda e: (len(e.absolute_path), -len(e.message)))
        if len(deepest.absolute_path) > len(error.absolute_path):
            return _schema_error(deepest, root, file)
    path = list(error.absolute_path)
    node, pos = _locate(root, path)
    where = _where(path)
    schema = error.schema if isinstance(error.schema, dict) else {}
    if error.validator == "additionalProperties" and isinstance(node, YMap):
        allowed = list(schema.get("properties", {}))
        unknown = [k for k in node.order if k not in allowed]
        key = unknown[0] if unknown else ""
        return MissionError(file, *_at(node.keys.get(key, pos)), f"{where}: unknown key '{key}'",
                            key=key, expected=listing(allowed), suggestion=nearest(key, allowed))
    if error.validator == "required":
        missing = str(error.message).split("'")[1] if "'" in error.message else "?"
        return MissionError(file, *_at(pos), f"{where}: missing required key '{missing}'", key=missing)
    if error.validator == "enum":
        choices = [str(c) for c in error.validator_value]
        return MissionError(file, *_at(pos), f"{where}: expected one of {', '.join(choices)}, got "
                            f"{_show(error.instance)}", suggestion=nearest(str(error.instance), choices))
    if error.validator == "type":
        wanted = error.validator_value if isinstance(error.validator_value, list) else [error.validator_value]
        names = " or ".join(_TYPE_NAMES.get(str(w), str(w)) for w in wanted)
        return MissionError(file, *_at(pos), f"{where}: expected {names}, got {_show(error.instance)}")
    if error.validator in ("anyOf", "oneOf"):
        described = schema.get("description")
        expected = f"expected {described}" if described else "not a valid value here"
        return MissionError(file, *_at(pos), f"{where}: {expected}, got {_show(error.instance)}")
    if error.validator in ("maxProperties", "minProperties") and where.endswith(".do"):
        return MissionError(file, *_at(pos), f"{where}: expected exactly one action",
                            expected=listing(schema.get("properties", {})))
    return MissionError(file, *_at(pos), f"{where}: {error.message}")


def _at(pos: Pos) -> tuple[int, int]:
    return pos.line, pos.column


# --- what the schema cannot say ----------------------------------------------------------------


class _Checker:
    def __init__(self, file: str, root: YMap) -> None:
        self.file = file
        self.root = root
        self.base = Path(file).resolve().parent
        self.errors: list[MissionError] = []
        self.worlds: dict[str, World] = {}  # the worlds named, loaded

    def error(self, path: list[Any], message: str, **extra: Any) -> None:
        _, pos = _locate(self.root, path)
        self.errors.append(MissionError(self.file, pos.line, pos.column, f"{_where(path)}: {message}", **extra))

    def scenario(self, doc: dict[str, Any]) -> Scenario:
        head = doc["scenario"]
        parameters = doc.get("parameters", {})
        mission_path, mission_text = self.mission(doc["mission"], parameters)
        world = self.world(doc.get("world"), ["world"])
        vary = dict(doc.get("vary", {}))
        if isinstance(vary.get("world"), list):  # each resolved as the scenario's own world is
            vary["world"] = [self.world(item, ["vary", "world", i]) for i, item in enumerate(vary["world"])]
        self.varied_parameters(doc.get("vary", {}).get("parameters", {}), mission_path, mission_text)
        runs = _run_count(doc.get("vary", {}))
        if runs > MAX_RUNS:
            self.error(["vary"], f"the variations make {runs} runs, more than the {MAX_RUNS} a scenario may have; "
                                 "split it into several files")
        expect = doc.get("expect", {})
        if "reason" in expect:
            try:
                re.compile(expect["reason"])
            except re.error as exc:
                self.error(["expect", "reason"], f"not a regular expression: {exc}")
        for key in ("messages", "sequence"):
            for i, match in enumerate(expect.get(key, [])):
                self.match(match, ["expect", key, i])
        for i, topic in enumerate(expect.get("topics", {}).get("present", [])):
            self.topic(topic, ["expect", "topics", "present", i])
        for i, topic in enumerate(expect.get("topics", {}).get("absent", [])):
            self.topic(topic, ["expect", "topics", "absent", i])
        for i, event in enumerate(doc.get("events", [])):
            message = event.get("when", {}).get("message")
            if message is not None:
                self.match(message, ["events", i, "when", "message"])
        if world is not None and world.ref in self.worlds and "world" not in vary:
            self.object_names(doc.get("events", []), self.worlds[world.ref])
        run = doc.get("run", {})
        if "resolution" in run:
            w, h = (int(v) for v in run["resolution"].split("x"))
            if w < 64 or h < 48 or w * 3 != h * 4:
                self.error(["run", "resolution"], f"expected a 4:3 resolution of at least 64x48, got {w}x{h}")
        return Scenario(name=head["name"], file=self.file, description=head.get("description", ""),
                        tags=tuple(head.get("tags", ())), mission_path=mission_path, mission_text=mission_text,
                        world=world, parameters=dict(parameters),
                        goals_from_world=dict(doc.get("goals_from_world", {})), run=dict(run),
                        events=tuple(doc.get("events", ())), expect=dict(expect), vary=vary)

    def mission(self, value: Any, parameters: dict[str, Any]) -> tuple[str | None, str | None]:
        overrides = [f"{k}={flow_text(v)}" for k, v in parameters.items()]
        if isinstance(value, str):
            path = (self.base / value).resolve()
            if not path.is_file():
                self.error(["mission"], f"no mission file '{value}' (looked for {path})")
                return None, None
            self.mission_problems(validate_file(path, overrides=overrides, check_world=False), parameters, None)
            return str(path), None
        text = yaml.safe_dump(value, sort_keys=False)
        self.mission_problems(validate_text(text, "<inline>", overrides=overrides), parameters, "the inline mission")
        return None, text

    def mission_problems(self, problems: list[MissionError], parameters: dict[str, Any], inline: str | None) -> None:
        """A mission's own errors point into its file; those of the scenario's parameters (overrides, whose
        errors name `<--set #N>`) and of an inline mission point into the scenario."""
        names = list(parameters)
        for problem in problems:
            if problem.file.startswith("<--set #"):
                index = int(problem.file.removeprefix("<--set #").rstrip(">")) - 1
                key = names[index] if 0 <= index < len(names) else None
                message = problem.message.split(": ", 1)[-1]
                self.error(["parameters", key] if key else ["parameters"], message, expected=problem.expected,
                           suggestion=problem.suggestion)
            elif inline is not None:
                self.error(["mission"], f"{inline}: line {problem.line}: {problem.message}", expected=problem.expected,
                           suggestion=problem.suggestion)
            else:
                self.errors.append(problem)

    def world(self, value: Any, path: list[Any]) -> WorldRef | None:
        if value is None:
            return None
        if isinstance(value, dict):
            return WorldRef(generate=value["generate"], seed=int(value.get("seed", 0)))
        ref = value if is_world_name(value) else str(Path(resolve_world(value, self.base)).resolve())
        try:
            self.worlds[ref] = load_world(ref)
        except WorldError as exc:
            if exc.line:
                self.error(path, f"the world does not load: {exc}")
            else:
                self.error(path, f"the world does not load: {exc.message}")
        return WorldRef(ref=ref)

    def object_names(self, events: list[dict[str, Any]], world: World) -> None:
        """`move` and `remove` name an object of the world or one an earlier event spawned (file order)."""
        names = set(edits.object_names(world))
        for i, event in enumerate(events):
            ((action, args),) = event["do"].items()
            if action in ("spawn_box", "spawn_cylinder", "actor"):
                if args["name"] in names:
                    self.error(["events", i, "do", action, "name"],
                               f"world '{world.name}' already has an object '{args['name']}' (names are unique)")
                names.add(args["name"])
            elif action in ("move", "remove"):
                name = args["name"]
                if name not in names:
                    self.error(["events", i, "do", action, "name"],
                               f"no object '{name}' in world '{world.name}' nor spawned by an earlier event",
                               suggestion=nearest(name, sorted(names)))
                elif action == "remove":
                    names.discard(name)

    def varied_parameters(self, grid: dict[str, list[Any]], mission_path: str | None,
                          mission_text: str | None) -> None:
        for name, values in grid.items():
            for i, value in enumerate(values):
                override = [f"{name}={flow_text(value)}"]
                problems = (validate_file(mission_path, overrides=override, check_world=False) if mission_path
                            else validate_text(mission_text or "", "<inline>", overrides=override)
                            if mission_text else [])
                for problem in problems:
                    if problem.file.startswith("<--set"):
                        self.error(["vary", "parameters", name, i], problem.message.split(": ", 1)[-1],
                                   expected=problem.expected, suggestion=problem.suggestion)

    def topic(self, topic: str, path: list[Any]) -> Descriptor | None:
        if topic not in TOPICS:
            names = sorted(TOPICS)
            self.error(path, f"no topic '{topic}' on the bus", expected=listing(names),
                       suggestion=nearest(topic, names))
            return None
        descriptor: Descriptor = TOPICS[topic].message_type.DESCRIPTOR
        return descriptor

    def match(self, match: dict[str, Any], path: list[Any]) -> None:
        descriptor = self.topic(match["topic"], [*path, "topic"])
        if descriptor is not None:
            self.fields(descriptor, match.get("where", {}), [*path, "where"])
        if "while" in match:
            inner = self.topic(match["while"]["topic"], [*path, "while", "topic"])
            if inner is not None:
                self.fields(inner, match["while"].get("where", {}), [*path, "while", "where"])

    def fields(self, descriptor: Descriptor, where: dict[str, Any], path: list[Any]) -> None:
        for name, wanted in where.items():
            field = descriptor.fields_by_name.get(name)
            if field is None:
                names = list(descriptor.fields_by_name)
                self.error([*path, name], f"{descriptor.name} has no field '{name}'", expected=listing(names),
                           suggestion=nearest(name, names))
            elif field.message_type is not None and isinstance(wanted, dict) and not _is_comparison(wanted):
                self.fields(field.message_type, wanted, [*path, name])
            elif field.enum_type is not None and isinstance(wanted, str):
                names = list(field.enum_type.values_by_name)
                if wanted not in names:
                    self.error([*path, name], f"expected one of {', '.join(names)}, got '{wanted}'",
                               suggestion=nearest(wanted, names))


def _run_count(vary: dict[str, Any]) -> int:
    """How many runs `vary:` makes, without making them."""
    count = 1
    for key in ("seed", "world"):
        value = vary.get(key)
        if isinstance(value, dict):
            count *= int(value.get("count", 1))
        elif isinstance(value, list):
            count *= len(value)
    for values in vary.get("parameters", {}).values():
        count *= len(values)
    return count


def _is_comparison(value: dict[str, Any]) -> bool:
    return bool(value) and set(value) <= {"lt", "le", "gt", "ge", "eq", "ne", "matches"}


