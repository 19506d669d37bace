"""Runs on a real Dask cluster: a scheduler and two single-thread worker processes on loopback."""

from __future__ import annotations

import socket
import subprocess
import sys
import threading
import time
import uuid
from pathlib import Path
from xml.etree import ElementTree

import cv2
import pytest

from scenarios.cluster import ClusterError, describe_cluster, run_on_cluster
from scenarios.local_cluster import LocalDaskCluster
from scenarios.results import ERROR, FAILED, PASSED
from tests.conftest import REPO, python_env
from tests.scenarios.cluster_payload import PayloadSpec, execute, picture_value, recording_bytes

pytest.importorskip("distributed", reason="Dask distributed is not installed (the [cluster] extra)")


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """The scheduler's address and its two workers' addresses (worker processes with one thread each)."""
    with LocalDaskCluster(2, tmp_path_factory.mktemp("dask"), env=python_env()) as dask:
        yield dask.address, dask.workers


def test_runs_spread_over_both_workers_and_their_files_come_back(cluster, tmp_path):
    address, workers = cluster
    token = uuid.uuid4().hex
    specs = [
        PayloadSpec("meet-a", action="meet", peer="meet-b", token=token, variation={"seed": 1}),
        PayloadSpec("meet-b", action="meet", peer="meet-a", token=token, variation={"seed": 2}),
        PayloadSpec("boom", action="raise", scenario="broken", file="broken.yaml", variation={"seed": 3}),
        PayloadSpec("too-far", action="fail"),
        PayloadSpec("same-name-1", recording_name="run.mcap"),
        PayloadSpec("same-name-2", recording_name="run.mcap"),
        PayloadSpec("unsendable", variation={"lock": threading.Lock()}),  # does not pickle
    ]
    out = tmp_path / "out"
    seen, started = [], []
    results = run_on_cluster(address, specs, out, execute, on_result=seen.append, timeout_s=15,
                             on_start=started.append)
    assert sorted(started) == sorted(s.run_id for s in specs if s.run_id != "unsendable"), "the table hears each start"

    assert [r.run_id for r in results] == [s.run_id for s in specs], "spec order, whatever the completion order"
    assert sorted(r.run_id for r in seen) == sorted(s.run_id for s in specs) and len(seen) == len(specs)
    by_id = {r.run_id: r for r in results}

    # The meeting pair could only finish by running at once, so on different single-thread workers.
    assert by_id["meet-a"].worker != by_id["meet-b"].worker
    assert {by_id["meet-a"].worker, by_id["meet-b"].worker} == set(workers)
    assert {r.worker for r in results if r.outcome != ERROR} <= set(workers)

    boom = by_id["boom"]
    assert boom.outcome == ERROR
    assert boom.failures == ["ValueError: world of boom refused"]
    assert (boom.scenario, boom.file, boom.variation) == ("broken", "broken.yaml", {"seed": 3})
    assert boom.recording is None and boom.picture is None

    unsendable = by_id["unsendable"]
    assert unsendable.outcome == ERROR
    assert unsendable.failures == \
        ["the run cannot be sent to the cluster: TypeError: cannot pickle '_thread.lock' object"]

    assert by_id["too-far"].outcome == FAILED
    assert by_id["too-far"].failures == ["reach_goal: 0.80 m from the goal (limit 0.20 m)"]
    assert by_id["meet-a"].outcome == PASSED and by_id["meet-a"].variation == {"seed": 1}

    spec_of = {s.run_id: s for s in specs}
    delivered = set()
    for result in results:
        if result.outcome == ERROR:
            continue
        spec = spec_of[result.run_id]
        recording, picture = Path(result.recording), Path(result.picture)
        assert recording.parent == out and picture.parent == out
        assert recording.read_bytes() == recording_bytes(spec)
        image = cv2.imread(str(picture))
        assert image.shape == (4, 6, 3) and (image == picture_value(spec)).all()
        assert picture.name == f"{spec.run_id}.png"
        delivered |= {recording.name, picture.name}
    assert {Path(by_id["same-name-1"].recording).name, Path(by_id["same-name-2"].recording).name} == \
        {"run.mcap", "run-2.mcap"}
    assert {p.name for p in out.iterdir()} == delivered, "nothing else is written into out_dir"


def test_describe_cluster_counts_workers_and_threads(cluster):
    address, _ = cluster
    assert describe_cluster(address) == f"Dask scheduler {address}: 2 workers, 2 threads"


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


UNREACHABLE = ["tcp://127.0.0.1:{closed_port}", "nosuchscheme://nowhere"]  # stable test ids; the port is picked late


@pytest.mark.parametrize("address", UNREACHABLE)
def test_an_unreachable_scheduler_is_a_one_line_cluster_error_soon(address, tmp_path):
    address = address.format(closed_port=_closed_port())
    started = time.monotonic()
    with pytest.raises(ClusterError) as caught:
        run_on_cluster(address, [PayloadSpec("never")], tmp_path, execute, timeout_s=1.0)
    assert time.monotonic() - started < 8.0
    message = str(caught.value)
    assert message.startswith(f"cannot reach the Dask scheduler at {address}: ")
    assert "\n" not in message
    assert not any(tmp_path.iterdir()), "no run was started"


def test_a_scheduler_without_workers_is_a_cluster_error(tmp_path):
    with LocalDaskCluster(0, tmp_path, env=python_env()) as dask:
        address = dask.address
        with pytest.raises(ClusterError, match=f"^the Dask scheduler at {address} has no workers"):
            run_on_cluster(address, [PayloadSpec("never")], tmp_path / "out", execute, timeout_s=0.5)


FAIL_AND_EXIT = """
import sys
from scenarios.cluster import ClusterError, run_on_cluster
from tests.scenarios.cluster_payload import PayloadSpec, execute
try:
    run_on_cluster(sys.argv[1], [PayloadSpec("never")], sys.argv[2], execute, timeout_s=0.5)
except ClusterError as exc:
    print(exc)
"""


@pytest.mark.parametrize("address", UNREACHABLE)
def test_a_command_that_cannot_reach_the_cluster_exits_promptly_and_quietly(address, tmp_path):
    """The half-made client must not hold the interpreter's exit (its close waits for a stopped loop)."""
    address = address.format(closed_port=_closed_port())
    started = time.monotonic()
    proc = subprocess.run([sys.executable, "-c", FAIL_AND_EXIT, address, str(tmp_path)], cwd=REPO,
                          env=python_env(), capture_output=True, text=True, timeout=60)
    elapsed = time.monotonic() - started
    assert proc.stdout.startswith(f"cannot reach the Dask scheduler at {address}: "), proc.stdout + proc.stderr
    assert "Exception ignored" not in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
    assert elapsed < 3.5 + 0.5, f"took {elapsed:.1f} s to fail and exit"


TINY_SCENARIO = """
scenario: {{name: tiny}}
mission: {mission}
world: empty
run: {{pose_source: truth, resolution: 160x120, max_sim_s: 12}}
expect: {{result: failed, safety_ok: true}}
"""


def test_sk8o_test_on_a_local_cluster_runs_a_real_scenario_and_brings_its_files_back(tmp_path):
    """`--cluster local:2`: the command starts its own scheduler and workers, runs there and stops them."""
    scenario = tmp_path / "tiny.yaml"
    scenario.write_text(TINY_SCENARIO.format(mission=REPO / "missions" / "reach_goal.yaml"), encoding="utf-8")
    out, junit = tmp_path / "out", tmp_path / "junit.xml"
    proc = subprocess.run([sys.executable, "-m", "sk8o.cli", "test", str(scenario), "--cluster", "local:2", "-j", "1",
                           "--out", str(out), "--junit", str(junit)],
                          cwd=REPO, env=python_env(), capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    cases = ElementTree.parse(junit).getroot().findall(".//testcase")
    assert [case.get("name") for case in cases] == ["tiny"]
    assert [child.tag for child in cases[0] if child.tag in ("failure", "error", "skipped")] == [], \
        ElementTree.tostring(cases[0], encoding="unicode")
    assert [p.suffix for p in out.glob("*.mcap")] == [".mcap"] and [p.suffix for p in out.glob("*.png")] == [".png"]
    assert "local Dask cluster" in proc.stderr


@pytest.mark.parametrize("address", ["local:0", "local:x", "local:"])
def test_a_bad_local_cluster_size_is_one_line_and_exit_2(address, tmp_path):
    scenario = tmp_path / "tiny.yaml"
    scenario.write_text(TINY_SCENARIO.format(mission=REPO / "missions" / "reach_goal.yaml"), encoding="utf-8")
    proc = subprocess.run([sys.executable, "-m", "sk8o.cli", "test", str(scenario), "--cluster", address,
                           "--out", str(tmp_path / "out")],
                          cwd=REPO, env=python_env(), capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert proc.stderr.count("\n") == 1 and address in proc.stderr, proc.stderr
    assert not (tmp_path / "out").exists(), "nothing was run"
