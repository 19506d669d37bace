"""`sk8o version`: versions of sk8o and the libraries it talks through."""

from __future__ import annotations

import argparse
from importlib import metadata


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("version", help="print versions of sk8o and its key libraries")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:  # noqa: ARG001
    for dist in ("sk8o", "eclipse-zenoh", "py-trees", "protobuf", "mcap", "lcm", "opencv-python-headless",
                 "numpy"):
        try:
            v = metadata.version(dist)
        except metadata.PackageNotFoundError:
            v = "not installed"
        print(f"{dist:<24} {v}")
    return 0
