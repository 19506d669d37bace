"""A minimal Foxglove WebSocket protocol client for the view tests.

The client offers both the classic subprotocol name (foxglove.websocket.v1) and the one foxglove-sdk
0.30 accepts (foxglove.sdk.v1); the framing used here (advertise, subscribe, message data) is the same.
"""

from __future__ import annotations

import asyncio
import json
import struct

import websockets

SUBPROTOCOLS = ["foxglove.websocket.v1", "foxglove.sdk.v1"]
MESSAGE_DATA = 0x01


async def _collect(url: str, topics: list[str], timeout_s: float,
                   enough=None) -> tuple[dict[str, dict], dict[str, list[bytes]]]:
    """Channels advertised by topic, and payloads received per subscribed topic: one message each at
    least, or until ``enough(received)`` says so."""
    channels: dict[str, dict] = {}
    received: dict[str, list[bytes]] = {t: [] for t in topics}
    by_sub: dict[int, str] = {}
    async with websockets.connect(url, subprotocols=SUBPROTOCOLS, max_size=None) as ws:
        async def run() -> None:
            subscribed = False
            async for frame in ws:
                if isinstance(frame, str):
                    msg = json.loads(frame)
                    if msg.get("op") == "advertise":
                        for ch in msg["channels"]:
                            channels[ch["topic"]] = ch
                    if not subscribed and all(t in channels for t in topics):
                        subs = [{"id": i + 1, "channelId": channels[t]["id"]} for i, t in enumerate(topics)]
                        by_sub.update({s["id"]: t for s, t in zip(subs, topics, strict=True)})
                        await ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
                        subscribed = True
                elif frame[0] == MESSAGE_DATA:
                    sub_id, _log_time = struct.unpack_from("<IQ", frame, 1)
                    received[by_sub[sub_id]].append(bytes(frame[13:]))
                    if (enough(received) if enough is not None else all(received.values())):
                        return

        await asyncio.wait_for(run(), timeout_s)
    return channels, received


def collect(url: str, topics: list[str], timeout_s: float = 20.0, enough=None):
    return asyncio.run(_collect(url, topics, timeout_s, enough))
