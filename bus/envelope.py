"""The bus envelope: stamp, per-topic sequence number and sender, carried in the Zenoh attachment.

Keeping it out of the payload lets Foxglove well-known messages travel unchanged while every message
still has a stamp and a sequence number (docs/architecture.md, Messages).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

_HEAD = struct.Struct("<4sqQ")
MAGIC = b"sk8o"


class BadEnvelopeError(ValueError):
    pass


def pack(stamp_ns: int, seq: int, sender_utf8: bytes) -> bytes:
    """The attachment bytes, without building an Envelope (the publish hot path)."""
    return _HEAD.pack(MAGIC, stamp_ns, seq) + sender_utf8


def unpack(data: bytes | None) -> tuple[int, int, str]:
    """(stamp ns, sequence, sender) of attachment bytes, without building an Envelope (the receive
    hot path); no attachment is (0, 0, "")."""
    if not data:
        return 0, 0, ""
    if len(data) < _HEAD.size:
        raise BadEnvelopeError(f"attachment of {len(data)} bytes is shorter than the envelope")
    magic, stamp_ns, seq = _HEAD.unpack_from(data)
    if magic != MAGIC:
        raise BadEnvelopeError("attachment is not an sk8o envelope")
    try:
        return stamp_ns, seq, data[_HEAD.size:].decode("utf-8")
    except UnicodeDecodeError as exc:
        raise BadEnvelopeError("sender name is not UTF-8") from exc


@dataclass(frozen=True)
class Envelope:
    stamp_ns: int
    seq: int
    sender: str = ""

    def encode(self) -> bytes:
        return pack(self.stamp_ns, self.seq, self.sender.encode("utf-8"))

    @classmethod
    def decode(cls, data: bytes | None) -> "Envelope":
        return cls(*unpack(data))
