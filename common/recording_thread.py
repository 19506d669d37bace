"""A recording written on its own thread, so compression and file writes leave the caller's loop.

The lockstep simulator's render -> SLAM -> executive chain is serial; the recorder is not part of it.
Every call goes through one FIFO queue to one thread, so the file holds the messages in the order they
were handed over, as a direct writer would. A failure on that thread (a full disk) is raised from the
next call and from :meth:`finish`, never dropped.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable
from typing import Any

from google.protobuf.message import Message

from common.recording import McapRecordingWriter

_STOP = object()
QUEUE_LENGTH = 512  # calls waiting to be written


class BackgroundWriter:
    """``McapRecordingWriter``'s write calls, queued to a worker thread."""

    def __init__(self, writer: McapRecordingWriter) -> None:
        self.writer = writer
        self.foxglove = writer.foxglove  # read on the caller's thread (camera_due), derived on the worker
        # Bounded: a caller that outruns the disk waits instead of growing memory without end.
        self._queue: queue.Queue[Any] = queue.Queue(maxsize=QUEUE_LENGTH)
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._drain, name="recording", daemon=True)
        self._thread.start()

    def write(self, topic_name: str, data: bytes, log_time_ns: int, publish_time_ns: int, seq: int) -> None:
        self._put(self.writer.write, topic_name, data, log_time_ns, publish_time_ns, seq)

    def write_derived_only(self, topic_name: str, msg: Message, log_time_ns: int, publish_time_ns: int) -> None:
        """``msg`` must not change after this call: it is converted later, on the worker."""
        self._put(self.writer.write_derived_only, topic_name, msg, log_time_ns, publish_time_ns)

    def drain(self) -> None:
        """Wait until everything handed over so far is written (the file stays open)."""
        self._queue.join()
        self._raise()

    def finish(self) -> None:
        """Write everything queued, close the file, and raise what the worker failed with."""
        if self._thread.is_alive():
            self._queue.put(_STOP)
            self._thread.join()
        self.writer.finish()
        self._raise()

    def _put(self, call: Callable[..., None], *args: Any) -> None:
        self._raise()
        self._queue.put((call, args))

    def _raise(self) -> None:
        if self._error is not None:
            error, self._error = self._error, None
            raise error

    def _drain(self) -> None:
        while (item := self._queue.get()) is not _STOP:
            call, args = item
            try:
                call(*args)
            except BaseException as error:  # noqa: BLE001 - handed to the caller's thread
                self._error = error
            finally:
                self._queue.task_done()
        self._queue.task_done()
