"""The shipped suite, run once per test session by the product's own command, for every test that reads it."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from tests.conftest import REPO, python_env

SCENARIOS = REPO / "missions" / "scenarios"


@dataclass(frozen=True)
class SuiteRun:
    status: int
    stderr: str
    junit: Path
    report: Path  # index.html
    runs: Path  # --out: recordings and pictures, <run id>.mcap / .png

    def recording(self, run_id: str) -> Path:
        from scenarios.execute import slug

        return self.runs / f"{slug(run_id)}.mcap"


@pytest.fixture(scope="session")
def shipped_suite(tmp_path_factory) -> SuiteRun:
    """`sk8o test missions/scenarios -j 2 --resolution 320x240 --junit --report`, as CI runs it."""
    out = tmp_path_factory.mktemp("suite")
    junit, report, runs = out / "out.xml", out / "report", out / "runs"
    done = subprocess.run([sys.executable, "-m", "sk8o.cli", "test", str(SCENARIOS), "-j", "2",
                           "--resolution", "320x240", "--out", str(runs), "--junit", str(junit),
                           "--report", str(report)], capture_output=True, text=True, env=python_env(),
                          cwd=out, timeout=1500)
    return SuiteRun(done.returncode, done.stderr, junit, report / "index.html", runs)
