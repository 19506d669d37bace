"""Mission YAML is read without constructing objects and without letting a hostile file hang or crash."""

from __future__ import annotations

from pathlib import Path

from executive.mission import validate_text


def test_python_tags_are_refused_and_never_run(tmp_path: Path) -> None:
    marker = tmp_path / "ran"
    text = f'mission: {{name: m}}\ntree: !!python/object/apply:os.system ["touch {marker}"]\n'
    (error,) = validate_text(text, "m.yaml")
    assert "is not allowed in a mission file" in error.message and error.line == 2
    assert not marker.exists()


def test_alias_expansion_bomb_is_an_error_not_a_hang() -> None:
    rows = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    rows += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]" for i in range(1, 7)]
    errors = validate_text("\n".join(rows) + "\n", "m.yaml")
    assert len(errors) == 1 and "more than" in errors[0].message


def test_very_deep_nesting_is_an_error() -> None:
    errors = validate_text("tree: " + "[" * 400 + "]" * 400 + "\n", "m.yaml")
    assert len(errors) == 1 and "nested deeper" in errors[0].message


def test_merge_keys_are_refused_with_a_pointer_to_subtrees() -> None:
    text = "mission: {name: m}\nbase: &b {max_speed_mps: 0.2}\ntree:\n  follow_carrot:\n    <<: *b\n"
    messages = [e.message for e in validate_text(text, "m.yaml")]
    assert any("merge keys" in m and "subtrees" in m for m in messages)


def test_second_yaml_document_is_an_error() -> None:
    errors = validate_text("mission: {name: m}\ntree: plan\n---\ntree: wait\n", "m.yaml")
    assert [e.line for e in errors] == [4] and "one YAML document" in errors[0].message


def test_empty_file_says_what_a_mission_holds() -> None:
    (error,) = validate_text("# only a comment\n", "m.yaml")
    assert error.message == "the file is empty" and "mission" in (error.expected or "")
