"""Regenerate the Python modules of the bus schemas from the .proto files.

Run `python3 -m bus_schemas.generate` after editing a .proto; the test suite fails when the committed
modules and the .proto sources describe different messages.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
PROTO_DIR = HERE / "proto"


def _protoc(args: list[str]) -> None:
    try:
        import grpc_tools
        from grpc_tools import protoc
    except ImportError as exc:  # pragma: no cover - dev extra missing
        raise SystemExit("grpcio-tools is needed: python3 -m pip install -e '.[dev]'") from exc
    include = str(Path(grpc_tools.__file__).parent / "_proto")
    rc = protoc.main(["protoc", f"-I{PROTO_DIR}", f"-I{include}", *args])
    if rc != 0:
        raise RuntimeError(f"protoc failed with exit code {rc}")


def proto_files() -> list[str]:
    return sorted(p.name for p in PROTO_DIR.glob("*.proto"))


def generate(out_dir: Path = HERE) -> list[Path]:
    _protoc([f"--python_out={out_dir}", f"--pyi_out={out_dir}", *proto_files()])
    return [out_dir / (Path(f).stem + "_pb2.py") for f in proto_files()]


def compile_descriptor_set() -> bytes:
    """FileDescriptorSet of the .proto sources as protoc compiles them now."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "set.pb"
        _protoc([f"--descriptor_set_out={out}", *proto_files()])
        return out.read_bytes()


if __name__ == "__main__":
    for path in generate():
        print(f"wrote {path.relative_to(HERE.parent)}")
    sys.exit(0)
