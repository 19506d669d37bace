"""Import pyrealsense2 on a machine without the system's libusb.

The pyrealsense2 wheel links against ``libusb-1.0.so.0`` but does not ship it, and a bare machine has
none. The ``libusb-package`` wheel (in the ``[robot]`` extra) ships that library under the same soname:
loaded first with ``RTLD_GLOBAL``, it satisfies librealsense's dependency, so the README's install works
with no system package. When the system has libusb, that one is used and the wheel's is never loaded.
"""

from __future__ import annotations

import ctypes
import importlib
from types import ModuleType


def load_bundled_libusb() -> str | None:
    """Load the libusb that the libusb-package wheel ships; its path, or None when it is not installed."""
    try:
        import libusb_package
    except ImportError:
        return None
    path = libusb_package.get_library_path()
    if path is None:
        return None
    ctypes.CDLL(str(path), mode=ctypes.RTLD_GLOBAL)
    return str(path)


def import_pyrealsense2() -> ModuleType:
    """pyrealsense2, with the bundled libusb loaded first if the system's is missing."""
    try:
        return importlib.import_module("pyrealsense2")
    except ImportError as exc:
        if "libusb" not in str(exc) or load_bundled_libusb() is None:
            raise
    return importlib.import_module("pyrealsense2")


__all__ = ["import_pyrealsense2", "load_bundled_libusb"]
