"""The packages import in the directions docs/architecture.md draws, and the algorithms load without Zenoh."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import REPO, python_env

PACKAGES = ("bus_schemas", "common", "bus", "perception", "skills", "sim", "robot", "executive", "debug", "scenarios",
            "sk8o")

# What each package may import (besides itself and third-party code). The transport modules of the
# algorithm packages (their bus nodes) are listed apart: they are the only ones that may use `bus`.
ALLOWED = {
    "bus_schemas": set(),
    "common": {"bus_schemas"},
    "bus": {"bus_schemas", "common"},
    "perception": {"bus_schemas", "common"},
    "skills": {"bus_schemas", "common"},
    "sim": {"bus_schemas", "common"},
    "robot": {"bus_schemas", "common", "bus", "skills"},
    "executive": {"bus_schemas", "common", "skills", "sim"},
    "debug": {"bus_schemas", "common", "skills", "executive", "perception", "sim", "bus"},
    # Scenario testing sits on the whole lockstep stack (sim.scenario) and the recording audit (debug).
    "scenarios": {"bus_schemas", "common", "bus", "skills", "executive", "perception", "sim", "robot", "debug"},
    "sk8o": set(PACKAGES),
}
NODE_MODULES = {  # the bus adapters of pure cores: they may import the transport
    "perception/node.py": {"bus"},
    "perception/slam_node.py": {"bus"},
    "sim/node.py": {"bus"},
    "executive/node.py": {"bus"},
    # The whole stack in lockstep: above the executive, perception and the robot's arbiter, like the CLI.
    "sim/scenario.py": {"bus", "executive", "perception", "robot", "skills"},
}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), str(path))
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module.split(".")[0])
    return found & set(PACKAGES)


def _modules(package: str) -> list[Path]:
    return sorted(p for p in (REPO / package).rglob("*.py") if "__pycache__" not in p.parts)


@pytest.mark.parametrize("package", PACKAGES)
def test_each_package_imports_only_what_the_layer_picture_allows(package):
    wrong = []
    for path in _modules(package):
        rel = path.relative_to(REPO).as_posix()
        allowed = ALLOWED[package] | NODE_MODULES.get(rel, set()) | {package}
        extra = _imports(path) - allowed
        if extra:
            wrong.append(f"{rel} imports {', '.join(sorted(extra))}")
    assert not wrong, "\n".join(wrong)


def _pure_modules() -> list[str]:
    """Every module of the algorithm packages except the bus adapters and the whole-stack runner."""
    names = []
    for package in ("common", "perception", "skills", "sim", "executive", "debug"):
        for path in _modules(package):
            rel = path.relative_to(REPO).as_posix()
            if rel in NODE_MODULES or (package == "debug" and rel == "debug/view.py"):
                continue
            names.append(rel[:-3].replace("/", ".").removesuffix(".__init__"))
    return names


BLOCK_ZENOH = """
import importlib, sys

class NoZenoh:
    def find_spec(self, name, path=None, target=None):
        if name == "zenoh" or name.startswith("zenoh."):
            raise ImportError(f"{name} is blocked: this module must not need the transport")
        return None

sys.meta_path.insert(0, NoZenoh())
failed = []
for name in sys.argv[1:]:
    try:
        importlib.import_module(name)
    except Exception as exc:
        failed.append(f"{name}: {type(exc).__name__}: {exc}")
print("\\n".join(failed))
sys.exit(1 if failed else 0)
"""


def test_every_algorithm_module_imports_with_zenoh_blocked():
    modules = _pure_modules()
    assert {"skills.planning.search", "skills.control.follower", "perception.mapping.mapper"} <= set(modules)
    proc = subprocess.run([sys.executable, "-c", BLOCK_ZENOH, *modules], env=python_env(), cwd=REPO,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    # The block is real: the transport does need Zenoh.
    proc = subprocess.run([sys.executable, "-c", BLOCK_ZENOH, "bus.node"], env=python_env(), cwd=REPO,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1 and "zenoh is blocked" in proc.stdout
