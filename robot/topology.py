"""The robot's process topology: one OS process per node, started, watched and stopped in order.

The same list of processes serves the robot and its simulation (`sk8o sim --processes`): camera
source, SLAM, perception, executive, arbiter, LCM bridge, a recorder, and a Zenoh router when
asked. In simulation the camera source is `sk8o node sim --motor-link lcm`, which also stands in for
the motor board on the real LCM link; every other process is the one the robot runs.

Start order does not matter for correctness (each node waits for its inputs, and the arbiter and the
bridge hold zero until they have them); `start_order` only says in which order to launch. Stop order
does: the executive first (it sends its final zero), the bridge last but one (its close sends the
motors a final zero), then the recorder, the router last.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from bus.wait import Liveliness
from common.run_metadata import DEFAULT_TICK_RATE_HZ, metadata_arguments, rerun_metadata
from skills.planning.kernels import implementation_of_a_new_process

ROLES = ("router", "recorder", "sim", "bridge", "arbiter", "slam", "perception", "executive")
"""Every process of the simulated robot, in dependency order (inputs before their consumers)."""
STOP_ORDER = ("executive", "perception", "slam", "arbiter", "camera", "sim", "bridge", "recorder", "router")
STOP_GRACE_S = 10.0
_CLOCK_TICKS = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100


def sk8o_argv(*args: str) -> list[str]:
    """The command line of a `sk8o ...` process with this interpreter (the venv's, never PATH's)."""
    return [sys.executable, "-m", "sk8o.cli", *args]


@dataclass(frozen=True)
class Role:
    """One process: its name, command line and the liveliness token that says it is up."""

    name: str
    argv: tuple[str, ...]
    token: str | None  # None: the router (its "listening" line says it is up)


@dataclass
class SimulatedRobot:
    """The processes of `sk8o sim --processes` (the robot's own, with the simulator as camera and
    motor board). ``bus_args`` go to every process; ``endpoint`` is the router's when ``router``."""

    mission: Path
    overrides: tuple[str, ...] = ()
    world: str = "lab"
    seed: int = 0
    width: int = 640
    height: int = 480
    lcm_url: str = ""
    record: Path | None = None
    record_topics: tuple[str, ...] = ()
    router: bool = False
    endpoint: str = ""
    bus_args: tuple[str, ...] = ()
    clock_offsets: dict[str, float] = field(default_factory=dict)

    def _bus(self, role: str) -> list[str]:
        extra = list(self.bus_args)
        if self.router:
            extra += ["--mode", "client", "--connect", self.endpoint, "--no-scouting"]
        offset = self.clock_offsets.get(role, 0.0)
        return extra + (["--clock-offset", f"{offset:g}"] if offset else [])

    def role(self, name: str) -> Role:
        if name == "router":
            return Role(name, tuple(sk8o_argv("router", "--listen", self.endpoint)), None)
        if name == "recorder":
            if self.record is None:
                raise ValueError("no recording asked for")
            topics = ["--topics", *self.record_topics] if self.record_topics else []
            return Role(name, tuple(sk8o_argv("record", "-o", str(self.record), *topics,
                                              *_rerun_arguments(self.mission, self.overrides), *self._bus(name))),
                        "recorder")
        if name == "sim":
            return Role(name, tuple(sk8o_argv("node", "sim", "--world", self.world, "--seed", str(self.seed),
                                              "--width", str(self.width), "--height", str(self.height),
                                              "--motor-link", "lcm", "--lcm-url", self.lcm_url,
                                              *self._bus(name))), "sim")
        if name == "bridge":
            return Role(name, tuple(sk8o_argv("node", "bridge", "--lcm-url", self.lcm_url, *self._bus(name))),
                        "bridge")
        if name == "executive":
            sets = [a for o in self.overrides for a in ("--set", o)]
            return Role(name, tuple(sk8o_argv("node", "executive", str(self.mission), *sets, *self._bus(name))),
                        "executive")
        if name in ("arbiter", "slam", "perception"):
            return Role(name, tuple(sk8o_argv("node", name, *self._bus(name))), name)
        raise ValueError(f"unknown role '{name}' (roles: {', '.join(ROLES)})")

    def roles(self) -> list[Role]:
        names = [r for r in ROLES if (r != "router" or self.router) and (r != "recorder" or self.record)]
        return [self.role(n) for n in names]


ROBOT_ROLES = ("recorder", "camera", "bridge", "arbiter", "slam", "perception", "executive")
"""The robot's processes (`sk8o run --processes`), in dependency order; the router, when the robot
uses one, is a service of its own (deploy/)."""


@dataclass
class RobotProcesses:
    """The processes of `sk8o run --processes`: the same nodes as in simulation, the D455 as camera and
    the bridge on the robot's LCM network; every process reads the robot config (bus, camera, LCM,
    limits)."""

    mission: Path
    config: Path
    overrides: tuple[str, ...] = ()
    record: Path | None = None
    record_topics: tuple[str, ...] = ()

    def role(self, name: str) -> Role:
        bus = ["--bus-config", str(self.config)]
        if name == "recorder":
            if self.record is None:
                raise ValueError("no recording asked for")
            topics = ["--topics", *self.record_topics] if self.record_topics else []
            return Role(name, tuple(sk8o_argv("record", "-o", str(self.record), *topics,
                                              *_rerun_arguments(self.mission, self.overrides), *bus)), "recorder")
        if name in ("camera", "bridge", "arbiter"):
            token = "realsense" if name == "camera" else name  # the node's own name on the bus
            return Role(name, tuple(sk8o_argv("node", name, "--config", str(self.config))), token)
        if name == "executive":
            sets = [a for o in self.overrides for a in ("--set", o)]
            return Role(name, tuple(sk8o_argv("node", "executive", str(self.mission), *sets, *bus)), "executive")
        if name in ("slam", "perception"):
            return Role(name, tuple(sk8o_argv("node", name, *bus)), name)
        raise ValueError(f"unknown role '{name}' (roles: {', '.join(ROBOT_ROLES)})")

    def roles(self) -> list[Role]:
        return [self.role(n) for n in ROBOT_ROLES if n != "recorder" or self.record]


def _rerun_arguments(mission: Path, overrides: tuple[str, ...]) -> list[str]:
    """The recorder's `--metadata` for a rerun of the executive process this topology starts (its default
    rate; the searches of this environment, which the executive process shares)."""
    return metadata_arguments(rerun_metadata(mission, overrides, 1.0 / DEFAULT_TICK_RATE_HZ,
                                             implementation_of_a_new_process()))


class NodeProcess:
    """One node process with its output in files; its CPU time is read from /proc while it runs."""

    def __init__(self, role: Role, instance: int, logdir: Path, env: dict[str, str] | None = None) -> None:
        self.role = role
        self.instance = instance
        self.label = role.name if instance == 1 else f"{role.name}#{instance}"
        self.stdout_path = logdir / f"{self.label}.stdout"
        self.stderr_path = logdir / f"{self.label}.stderr"
        with open(self.stdout_path, "wb") as out, open(self.stderr_path, "wb") as err:
            # A session of its own: a Ctrl-C on the launcher does not reach the nodes behind its back.
            self.popen = subprocess.Popen(list(role.argv), stdout=out, stderr=err, stdin=subprocess.DEVNULL,
                                          env=env or dict(os.environ, PYTHONUNBUFFERED="1"),
                                          start_new_session=True)
        self.started_mono = time.monotonic()
        self.cpu_s = 0.0  # the last reading: kept after the process is gone
        self.wall_s = 0.0
        self.killed = False

    @property
    def pid(self) -> int:
        return self.popen.pid

    def alive(self) -> bool:
        return self.popen.poll() is None

    def sample_cpu(self) -> float:
        """User + system CPU seconds so far (Linux /proc; the last reading once it has exited)."""
        try:
            fields = Path(f"/proc/{self.pid}/stat").read_text().rsplit(")", 1)[1].split()
            self.cpu_s = (int(fields[11]) + int(fields[12])) / _CLOCK_TICKS
            self.wall_s = time.monotonic() - self.started_mono
        except (OSError, IndexError, ValueError):
            pass
        return self.cpu_s

    def kill(self) -> None:
        """SIGKILL: the process gets no chance to clean up (fault injection)."""
        self.sample_cpu()
        if self.alive():
            self.killed = True
            os.kill(self.pid, signal.SIGKILL)
        self.popen.wait()

    def terminate(self, grace_s: float = STOP_GRACE_S) -> bool:
        """SIGTERM and wait; True when it exited in time (else it is SIGKILLed)."""
        self.sample_cpu()
        if not self.alive():
            return True
        os.kill(self.pid, signal.SIGTERM)
        try:
            self.popen.wait(timeout=grace_s)
            return True
        except subprocess.TimeoutExpired:
            self.kill()
            return False

    def output(self) -> str:
        try:
            return self.stdout_path.read_text(errors="replace")
        except FileNotFoundError:
            return ""

    def errors(self) -> str:
        try:
            return self.stderr_path.read_text(errors="replace")
        except FileNotFoundError:
            return ""


class LaunchError(RuntimeError):
    """A process did not come up (its stderr says why)."""


class Launcher:
    """Starts roles as processes and stops them in the safe order; ``live`` sees who is up."""

    def __init__(self, roles: Iterable[Role], logdir: Path, live: Liveliness | None = None) -> None:
        self.roles = {r.name: r for r in roles}
        self.logdir = Path(logdir)
        self.logdir.mkdir(parents=True, exist_ok=True)
        self.live = live
        self.procs: dict[str, NodeProcess] = {}
        self.history: list[NodeProcess] = []  # every instance, restarted ones included

    def start(self, name: str, wait: bool = True, timeout_s: float = 60.0) -> NodeProcess:
        instance = 1 + sum(p.role.name == name for p in self.history)
        proc = NodeProcess(self.roles[name], instance, self.logdir)
        self.procs[name] = proc
        self.history.append(proc)
        if wait:
            self.wait_up(name, timeout_s)
        return proc

    def wait_up(self, name: str, timeout_s: float = 60.0) -> None:
        proc = self.procs[name]
        deadline = time.monotonic() + timeout_s
        if proc.role.token is None:  # the router: its own "listening" line
            while "listening" not in proc.output():
                if not proc.alive() or time.monotonic() > deadline:
                    raise LaunchError(f"{proc.label} did not start: {_last_line(proc.errors())}")
                time.sleep(0.05)  # polling the router's stdout: it has no bus to announce itself on
            return
        if self.live is None:
            return
        while not self.live.wait(proc.role.token, True, 0.5):
            if not proc.alive():
                raise LaunchError(f"{proc.label} exited with status {proc.popen.returncode}: "
                                  f"{_last_line(proc.errors())}")
            if time.monotonic() > deadline:
                raise LaunchError(f"{proc.label}: not up within {timeout_s:g} s ({proc.stderr_path})")

    def start_all(self, order: Iterable[str], wait: bool = True) -> None:
        """Start in ``order``; the router, when there is one, always first (nothing connects without it)."""
        names = [n for n in order if n in self.roles]
        if "router" in names:
            names.remove("router")
            self.start("router")
        for name in names:
            self.start(name, wait=False)
        if wait:
            for name in names:
                self.wait_up(name)

    def stop_all(self, grace_s: float = STOP_GRACE_S) -> list[str]:
        """SIGTERM in STOP_ORDER; the names of processes that had to be SIGKILLed."""
        hung = []
        for name in STOP_ORDER:
            proc = self.procs.get(name)
            if proc is not None and not proc.terminate(grace_s):
                hung.append(proc.label)
        return hung

    def kill_all(self) -> None:
        for proc in self.history:
            if proc.alive():
                proc.kill()

    def sample_cpu(self) -> None:
        for proc in self.history:
            if proc.alive():
                proc.sample_cpu()


def _last_line(text: str) -> str:
    lines = [line for line in text.strip().splitlines() if line.strip()]
    return lines[-1][:300] if lines else "(no output)"


__all__ = ["LaunchError", "Launcher", "NodeProcess", "ROBOT_ROLES", "ROLES", "Role", "RobotProcesses", "STOP_ORDER",
           "SimulatedRobot", "sk8o_argv"]
