"""Regenerate the Python package of the robot's LCM types from `bus_schemas/lcm/*.lcm`.

Run `python3 -m bus_schemas.lcm_generate` after editing a .lcm file; `--check` (and the test suite)
fails when the committed package `bus_schemas/lcm_gen/sk8o_lcm` and the .lcm sources differ.
lcm-gen is the native binary shipped in the `lcm` wheel.
"""

from __future__ import annotations

import argparse
import filecmp
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
LCM_DIR = HERE / "lcm"
OUT_DIR = HERE / "lcm_gen"
PACKAGE = "sk8o_lcm"


class LcmGenError(RuntimeError):
    """lcm-gen is missing or rejected a .lcm file."""


def lcm_gen_binary() -> Path:
    """The lcm-gen executable from the installed lcm wheel."""
    try:
        import lcm
    except ImportError as exc:
        raise LcmGenError("the 'lcm' package is not installed: python3 -m pip install lcm") from exc
    path = Path(lcm.LCM_BIN_DIR) / "lcm-gen"
    if not path.exists():
        raise LcmGenError(f"lcm-gen not found at {path}; reinstall the lcm wheel")
    return path


def lcm_files() -> list[Path]:
    return sorted(LCM_DIR.glob("*.lcm"))


def generate(out_dir: Path = OUT_DIR) -> list[Path]:
    """Write `<out_dir>/sk8o_lcm/*.py`; returns the files written."""
    with tempfile.TemporaryDirectory() as tmp:
        proc = subprocess.run([str(lcm_gen_binary()), "--python", "--ppath", tmp, *map(str, lcm_files())],
                              capture_output=True, text=True)
        if proc.returncode != 0:
            raise LcmGenError(f"lcm-gen failed ({proc.returncode}): {proc.stderr.strip()}")
        target = out_dir / PACKAGE
        if target.exists():
            shutil.rmtree(target)
        shutil.copytree(Path(tmp) / PACKAGE, target)
    return sorted(target.glob("*.py"))


def drift(out_dir: Path = OUT_DIR) -> list[str]:
    """Names of generated files that differ from what lcm-gen makes of the .lcm sources now."""
    with tempfile.TemporaryDirectory() as tmp:
        generate(Path(tmp))
        fresh = Path(tmp) / PACKAGE
        committed = out_dir / PACKAGE
        names = {p.name for p in fresh.glob("*.py")} | {p.name for p in committed.glob("*.py")}
        return sorted(n for n in names
                      if not (fresh / n).exists() or not (committed / n).exists()
                      or not filecmp.cmp(fresh / n, committed / n, shallow=False))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only report drift, exit 1 when any")
    args = parser.parse_args(argv)
    if args.check:
        stale = drift()
        for name in stale:
            print(f"stale: bus_schemas/lcm_gen/{PACKAGE}/{name}")
        return 1 if stale else 0
    for path in generate():
        print(f"wrote {path.relative_to(HERE.parent)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
