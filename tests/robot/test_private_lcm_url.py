"""A private LCM link must be on a port LCM can bind: a random port may be one another socket holds."""

from __future__ import annotations

import socket

import lcm

from bus_schemas import lcm_link


def test_a_private_url_skips_a_port_another_socket_holds(monkeypatch):
    holder = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    holder.bind(("", 0))  # no SO_REUSEADDR: LCM cannot share this port
    held = holder.getsockname()[1]
    try:
        urls = [lcm_link.private_lcm_url() for _ in range(50)]
        assert all(f":{held}?" not in url for url in urls)
        assert all(url.startswith("udpm://239.255.76.67:") and url.endswith("?ttl=0") for url in urls)
        lcm.LCM(urls[0])  # binds
    finally:
        holder.close()
