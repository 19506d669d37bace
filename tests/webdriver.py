"""A tiny W3C WebDriver client on urllib: headless Debian chromium through chromedriver, no selenium.

Only what the page tests need: start chromedriver on a free port, open a session, navigate, run a
script, close everything. ``Browser.wait_for`` polls a script until it returns a truthy value or
the deadline passes (tests wait on conditions, never on sleeps).
"""

from __future__ import annotations

import json
import shutil
import socket
import subprocess
import tempfile
import time
import urllib.error
import urllib.request
from pathlib import Path
from typing import Any

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
CHROME_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
               "--disable-background-networking", "--disable-component-update", "--disable-sync",
               "--disable-dev-shm-usage", "--window-size=1400,1000"]


class WebDriverError(RuntimeError):
    """chromedriver answered with an error (its message is the text)."""


def missing() -> str | None:
    """Why the browser tests cannot run here, or None when they can."""
    for path in (CHROMIUM, CHROMEDRIVER):
        if not path.exists():
            return f"{path} is not installed (apt-get install chromium chromium-driver)"
    return None


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class Browser:
    """One chromedriver process and one headless chromium session; use as a context manager."""

    def __init__(self, timeout_s: float = 20.0) -> None:
        self.port = _free_port()
        self.profile = Path(tempfile.mkdtemp(prefix="sk8o-chromium-"))
        self.driver = subprocess.Popen([str(CHROMEDRIVER), f"--port={self.port}"], stdout=subprocess.DEVNULL,
                                       stderr=subprocess.DEVNULL)
        self.base = f"http://127.0.0.1:{self.port}"
        self.session = ""
        try:
            self._wait_ready(timeout_s)
            caps = {"capabilities": {"alwaysMatch": {
                "browserName": "chrome",
                "goog:chromeOptions": {"binary": str(CHROMIUM),
                                       "args": CHROME_ARGS + [f"--user-data-dir={self.profile}"]}}}}
            self.session = self._call("POST", "/session", caps, timeout_s)["sessionId"]
        except BaseException:
            self.close()
            raise

    def _wait_ready(self, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        while True:
            try:
                if self._call("GET", "/status", timeout_s=1.0).get("ready"):
                    return
            except (OSError, WebDriverError):
                pass
            if self.driver.poll() is not None or time.monotonic() > deadline:
                raise WebDriverError(f"chromedriver did not become ready (exit {self.driver.poll()})")
            time.sleep(0.05)  # polling chromedriver's readiness, not synchronising the test

    def _call(self, method: str, path: str, body: dict | None = None, timeout_s: float = 20.0) -> Any:
        data = json.dumps(body).encode() if body is not None else None
        req = urllib.request.Request(self.base + path, data=data, method=method,
                                     headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(req, timeout=timeout_s) as answer:
                doc = json.load(answer)
        except urllib.error.HTTPError as exc:
            doc = json.load(exc)
            value = doc.get("value", {})
            raise WebDriverError(f"{value.get('error', exc.code)}: {value.get('message', '')[:300]}") from None
        return doc.get("value") if isinstance(doc, dict) else doc

    def get(self, url: str) -> None:
        self._call("POST", f"/session/{self.session}/url", {"url": url})

    def run(self, script: str, *args: Any) -> Any:
        """Run ``script`` (a function body; ``arguments`` holds args) in the page, return its value."""
        return self._call("POST", f"/session/{self.session}/execute/sync", {"script": script, "args": list(args)})

    def wait_for(self, script: str, *args: Any, timeout_s: float = 5.0, what: str = "") -> Any:
        """Poll ``script`` until it returns something truthy; AssertionError with ``what`` at the deadline."""
        deadline = time.monotonic() + timeout_s
        value = None
        while time.monotonic() < deadline:
            value = self.run(script, *args)
            if value:
                return value
            time.sleep(0.03)
        raise AssertionError(f"timed out after {timeout_s} s waiting for {what or script}; last value {value!r}")

    def close(self) -> None:
        if self.session:
            try:
                self._call("DELETE", f"/session/{self.session}", timeout_s=5.0)
            except (OSError, WebDriverError):
                pass
            self.session = ""
        if self.driver.poll() is None:
            self.driver.kill()
        self.driver.wait(timeout=5.0)
        shutil.rmtree(self.profile, ignore_errors=True)

    def __enter__(self) -> Browser:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
