"""One-way latency and throughput between two processes: sk8o publish/subscribe vs raw Zenoh.

Both sides read CLOCK_MONOTONIC (system-wide on Linux), so the receiver computes one-way latency from
a send time the sender writes into the message. Both paths serialize the same protobuf message and
parse it on arrival; the difference is sk8o's layer: the envelope (stamp, sequence, sender in the
attachment), registry lookup, error counting and the typed callback. The depth-frame cases use
camera/rgbd, a latest-value topic whose publisher drops rather than blocks when a reader falls behind,
so a burst at full speed may deliver fewer frames than were sent.
The pose figure is the median over alternating raw / sk8o rounds (--rounds, default 3).
Run: python3 benchmarks/bus_latency.py [--count N] [--rounds N]
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import struct
import sys
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

POSE_COUNT = 2000
FRAME_COUNT = 150
DEPTH_BYTES = 640 * 480 * 2  # 614 KB


def _make_payload(kind: str, send_ns: int) -> bytes:
    from bus_schemas import sk8o_msgs_pb2 as m

    if kind == "pose":
        msg = m.SlamPose(frame_id="map", yaw_rad=0.1, pitch_rad=0.02, roll_rad=0.0, source="slam")
        msg.timestamp.FromNanoseconds(send_ns)
        msg.t_map_camera.translation.x = 1.0
        msg.t_map_camera.rotation.w = 1.0
        msg.robot.x_m = 1.0
        return msg
    msg = m.RgbdFrame(frame_id="camera", depth_u16=bytes(DEPTH_BYTES), depth_scale_m=0.001)
    msg.timestamp.FromNanoseconds(send_ns)
    return msg


def receiver(endpoint: str, mode: str, kind: str, count: int, results, ready) -> None:

    from bus import Bus, BusConfig, Node

    latencies: list[int] = []
    done = threading.Event()
    bus = Bus(BusConfig.isolated(listen=endpoint))
    topic = "slam/pose" if kind == "pose" else "camera/rgbd"
    if mode == "sk8o":
        node = Node("bench-rx", bus)

        def on_msg(r) -> None:
            latencies.append(time.monotonic_ns() - r.msg.timestamp.ToNanoseconds())
            if len(latencies) >= count:
                done.set()

        node.subscribe(topic, on_msg)
    else:
        from bus_schemas import sk8o_msgs_pb2 as m

        message_type = m.SlamPose if kind == "pose" else m.RgbdFrame

        def on_sample(sample) -> None:  # what a user of raw Zenoh does: read the bytes, parse them
            data = sample.payload.to_bytes()
            msg = message_type()
            msg.ParseFromString(data[8:])
            latencies.append(time.monotonic_ns() - struct.unpack_from("<q", data)[0])
            if len(latencies) >= count:
                done.set()

        sub = bus.session.declare_subscriber(f"raw/{topic}", on_sample)  # noqa: F841
    ready.set()
    done.wait(120)
    results.put(latencies)
    bus.close()


def sender(endpoint: str, mode: str, kind: str, count: int, rate_hz: float | None) -> float:
    import zenoh

    from bus import Bus, BusConfig, Node
    from bus.wait import wait_for_match

    bus = Bus(BusConfig.isolated(connect=endpoint))
    topic = "slam/pose" if kind == "pose" else "camera/rgbd"
    msg = _make_payload(kind, 0)  # built once: both paths pay only for sending it
    if mode == "sk8o":
        node = Node("bench-tx", bus)
        pub = node.publisher(topic)
        wait_for_match(pub)

        def send() -> None:
            msg.timestamp.FromNanoseconds(time.monotonic_ns())
            pub.publish(msg)
    else:
        zpub = bus.session.declare_publisher(f"raw/{topic}", congestion_control=zenoh.CongestionControl.BLOCK)
        matched = threading.Event()
        listener = zpub.declare_matching_listener(lambda s: matched.set() if s.matching else None)
        if not zpub.matching_status.matching:
            matched.wait(10)
        listener.undeclare()  # only needed for the wait above (as in bus.wait.wait_for_match)

        def send() -> None:  # raw: the same protobuf bytes behind an 8-byte send time
            zpub.put(struct.pack("<q", time.monotonic_ns()) + msg.SerializeToString())
    t0 = time.perf_counter()
    period = 1.0 / rate_hz if rate_hz else 0.0
    for i in range(count):
        if period:
            target = t0 + i * period
            while time.perf_counter() < target:
                time.sleep(max(0.0, min(0.002, target - time.perf_counter())))
        elif kind == "pose":
            time.sleep(0.0005)  # paced: measure latency, not queueing behind a burst
        send()
    elapsed = time.perf_counter() - t0
    time.sleep(0.2)
    bus.close()
    return elapsed


def run_case(mode: str, kind: str, count: int, rate_hz: float | None) -> dict:
    from bus.config import free_tcp_endpoint

    ctx = mp.get_context("spawn")
    results = ctx.Queue()
    ready = ctx.Event()
    endpoint = free_tcp_endpoint()
    rx = ctx.Process(target=receiver, args=(endpoint, mode, kind, count, results, ready))
    rx.start()
    ready.wait(30)
    elapsed = sender(endpoint, mode, kind, count, rate_hz)
    lat = np.array(results.get(timeout=180), dtype=float) / 1e6
    rx.join(30)
    warm = lat[min(len(lat) // 10, 20):]
    return {"mode": mode, "kind": kind, "n": len(lat), "p50_ms": float(np.percentile(warm, 50)),
            "p99_ms": float(np.percentile(warm, 99)), "rate_hz": len(lat) / elapsed}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--count", type=int, default=POSE_COUNT, help="pose messages per case")
    parser.add_argument("--rounds", type=int, default=3, help="alternating raw/sk8o pose rounds (median)")
    args = parser.parse_args()
    rows = []
    # Pose rounds alternate raw and sk8o: scheduler and frequency drift on a shared machine moves
    # both alike, and the median over the rounds is the figure (each round is printed too).
    pose_rounds = [{mode: run_case(mode, "pose", args.count, None) for mode in ("raw", "sk8o")}
                   for _ in range(args.rounds)]
    for mode in ("raw", "sk8o"):
        per_round = [r[mode] for r in pose_rounds]
        rows.append({**per_round[0], "p50_ms": float(np.median([r["p50_ms"] for r in per_round])),
                     "p99_ms": float(np.median([r["p99_ms"] for r in per_round])),
                     "n": sum(r["n"] for r in per_round)})
    for mode in ("raw", "sk8o"):
        rows.append(run_case(mode, "depth15hz", FRAME_COUNT, 15.0))
    for mode in ("raw", "sk8o"):
        rows.append(run_case(mode, "depthmax", FRAME_COUNT, None))
    for i, r in enumerate(pose_rounds, 1):
        raw_us, sk8o_us = r["raw"]["p50_ms"] * 1000, r["sk8o"]["p50_ms"] * 1000
        change = (sk8o_us / raw_us - 1) * 100
        print(f"pose round {i}: raw p50 {raw_us:.0f} us, sk8o p50 {sk8o_us:.0f} us ({change:+.0f} %)")
    print(f"{'case':<12} {'path':<6} {'n':>5} {'p50 ms':>8} {'p99 ms':>8} {'msg/s':>9}  (pose: median of rounds)")
    for r in rows:
        print(f"{r['kind']:<12} {r['mode']:<6} {r['n']:>5} {r['p50_ms']:>8.3f} {r['p99_ms']:>8.3f} "
              f"{r['rate_hz']:>9.1f}")
    get = {(r["mode"], r["kind"]): r for r in rows}
    overhead = get[("sk8o", "pose")]["p50_ms"] / get[("raw", "pose")]["p50_ms"] - 1.0
    d15 = get[("sk8o", "depth15hz")]
    dmax = get[("sk8o", "depthmax")]
    print(f"pose p50 sk8o {get[('sk8o', 'pose')]['p50_ms'] * 1000:.0f} us vs raw "
          f"{get[('raw', 'pose')]['p50_ms'] * 1000:.0f} us: {overhead * 100:+.0f} % (goal <= 20 %, median of "
          f"{len(pose_rounds)} rounds) | "
          f"depth 15 Hz p99 {d15['p99_ms']:.2f} ms (goal < 5) | depth max {dmax['rate_hz']:.0f} frames/s")


if __name__ == "__main__":
    main()
