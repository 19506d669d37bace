"""The inet sockets a process owns, from /proc (no psutil here): what it really listens on."""

from __future__ import annotations

import os
import socket
import struct
from pathlib import Path

LISTEN = "0A"  # TCP_LISTEN in /proc/net/tcp
UDP_UNCONNECTED = "07"


def _address(hex_addr: str) -> tuple[str, int]:
    ip, port = hex_addr.split(":")
    raw = bytes.fromhex(ip)
    if len(raw) == 4:
        host = socket.inet_ntop(socket.AF_INET, struct.pack("<I", int(ip, 16)))
    else:
        words = [struct.pack("<I", int(ip[i:i + 8], 16)) for i in range(0, 32, 8)]
        host = socket.inet_ntop(socket.AF_INET6, b"".join(words))
    return host, int(port, 16)


def inet_sockets(pid: int | str = "self") -> set[tuple[str, str, int, str]]:
    """(protocol, local host, local port, state) of every TCP/UDP socket of process ``pid``."""
    inodes = set()
    fd_dir = Path(f"/proc/{pid}/fd")
    for fd in os.listdir(fd_dir):
        try:
            target = os.readlink(fd_dir / fd)
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    found = set()
    for proto in ("tcp", "tcp6", "udp", "udp6"):
        for line in Path(f"/proc/{pid}/net/{proto}").read_text().splitlines()[1:]:
            f = line.split()
            if f[9] in inodes:
                host, port = _address(f[1])
                found.add((proto, host, port, f[3]))
    return found


def listening(pid: int | str = "self") -> set[tuple[str, str, int, str]]:
    """The TCP listeners and the UDP sockets (which take datagrams from anyone who can route to them)."""
    return {s for s in inet_sockets(pid) if (s[0].startswith("tcp") and s[3] == LISTEN) or s[0].startswith("udp")}


def is_loopback(host: str) -> bool:
    return host.startswith("127.") or host == "::1"
