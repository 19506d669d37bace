"""Each file in invalid/ holds one kind of mistake and, in its leading comments, the errors it must give.

`# expect: LINE:COL: MESSAGE` (or `# expect: <--set #1>:1:1: ...` for a --set override) pins the position
and the start of the message; `# suggest: NAME` a "did you mean NAME?"; `# set: NAME=VALUE` an override.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from executive.mission import MissionErrors, load_mission, validate_file

INVALID_DIR = Path(__file__).parent / "invalid"
INVALID_FILES = sorted(INVALID_DIR.glob("*.yaml"))
_EXPECT = re.compile(r"^# expect: (?:(<[^>]+>):)?(\d+):(\d+): (.+)$")


def _directives(path: Path) -> tuple[list[tuple[str | None, int, int, str]], list[str], list[str]]:
    expects, suggests, sets = [], [], []
    for line in path.read_text(encoding="utf-8").splitlines():
        match = _EXPECT.match(line)
        if match:
            expects.append((match.group(1), int(match.group(2)), int(match.group(3)), match.group(4)))
        elif line.startswith("# suggest: "):
            suggests.append(line.removeprefix("# suggest: "))
        elif line.startswith("# set: "):
            sets.append(line.removeprefix("# set: "))
    return expects, suggests, sets


def test_invalid_examples_cover_every_validation_error_of_the_language() -> None:
    names = {path.stem for path in INVALID_FILES}
    for required in ("unknown_skill", "unknown_param_key", "wrong_type", "wrong_unit_key", "out_of_range",
                     "missing_required", "unknown_reference", "recursive_subtree", "empty_composite",
                     "yaml_syntax", "duplicate_key", "forbidden_tag", "many_errors"):
        assert required in names


@pytest.mark.parametrize("path", INVALID_FILES, ids=[path.stem for path in INVALID_FILES])
def test_invalid_mission_gives_its_expected_errors(path: Path) -> None:
    expects, suggests, sets = _directives(path)
    assert expects, f"{path.name} declares no '# expect:' line"
    errors = validate_file(path, sets)
    got = [f"{e.file}:{e.line}:{e.column}: {e.message}" for e in errors]
    assert len(errors) == len(expects), "\n".join(got)
    for error, (file, line, column, message) in zip(errors, expects, strict=True):
        assert error.file == (file or str(path))
        assert (error.line, error.column) == (line, column), got
        assert error.message.startswith(message), got
        assert str(error).startswith(f"{error.file}:{line}:{column}: error: {message}")
    assert sorted(suggests) == sorted(e.suggestion for e in errors if e.suggestion)


@pytest.mark.parametrize("path", INVALID_FILES, ids=[path.stem for path in INVALID_FILES])
def test_loading_an_invalid_mission_raises_all_its_errors_at_once(path: Path) -> None:
    _, _, sets = _directives(path)
    with pytest.raises(MissionErrors) as caught:
        load_mission(path, sets)
    assert len(caught.value.errors) == len(validate_file(path, sets))
    assert str(caught.value).splitlines()[-1].endswith(("error", "errors"))
