"""A message as a consumer gets it: decoded, with its envelope and the moment it arrived.

The transport (`bus.node`) makes these from Zenoh samples; a lockstep simulation, a rerun or a test
makes them directly. Algorithms only ever see this type, never the transport.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Generic, TypeVar

from google.protobuf.message import Message

M = TypeVar("M", bound=Message)


@dataclass(slots=True)
class Received(Generic[M]):
    """A decoded message with its envelope and the receiver's clock at receipt.

    ``received_ns`` defaults to the stamp: a lockstep simulation or a rerun hands messages over on
    the clock they were stamped with.
    """

    topic: str
    msg: M
    stamp_ns: int
    seq: int
    sender: str
    received_ns: int | None = None

    def __post_init__(self) -> None:
        if self.received_ns is None:
            self.received_ns = self.stamp_ns
