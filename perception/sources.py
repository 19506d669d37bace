"""Camera sources behind one interface: ``frames()`` yields :class:`common.camera.RgbdFrame`.

The conversion between the in-memory frame and the ``camera/rgbd`` bus message lives in
``common.camera`` (re-exported here); this module has the recorded-MCAP source. The live bus source (a
``camera/rgbd`` reader of one) and the RealSense source come with the perception node and the robot issue.
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterator, Protocol

from common.camera import BadFrameError, RgbdFrame, frame_from_msg, frame_to_msg  # noqa: F401 (re-exported)

CAMERA_TOPIC = "camera/rgbd"


class CameraSource(Protocol):
    def frames(self) -> Iterator[RgbdFrame]:
        """Frames in capture order until the source ends."""


class McapCameraSource:
    """Frames of a recorded MCAP file's ``camera/rgbd`` channel, in file order."""

    def __init__(self, path: str | Path, topic: str = CAMERA_TOPIC) -> None:
        self.path = Path(path)
        self.topic = topic

    def frames(self) -> Iterator[RgbdFrame]:
        from common.recording import read_messages

        for record in read_messages(self.path, topics=[self.topic]):
            yield frame_from_msg(record.decode())
