"""Node diagnostics as text: one row per node's newest report (live in `sk8o topics`, from a
recording in `sk8o inspect`)."""

from __future__ import annotations

from typing import Iterable

from bus_schemas import sk8o_msgs_pb2 as m

COUNTERS = ("published", "received", "malformed", "wrong_type", "future_stamp", "refused", "callback_errors")


def totals(d: m.NodeDiagnostics) -> dict[str, int]:
    """A node's counters summed over its topics."""
    return {f: int(sum(getattr(t, f) for t in d.topics)) for f in COUNTERS}


def summary(d: m.NodeDiagnostics) -> dict:
    """JSON-friendly summary of one report."""
    return {"node": d.node, **totals(d), "tick_overruns": int(d.tick_overruns),
            "max_abs_skew_s": round(d.max_abs_skew_s, 4), "warnings": list(d.warnings)}


def table(summaries: Iterable[dict], title: str = "node") -> list[str]:
    """Rows of :func:`summary` dicts under one header."""
    lines = [f"{title:<20} {'published':>9} {'received':>9} {'malformed':>9} {'wrong type':>10} {'future':>7} "
             f"{'refused':>8} {'cb errors':>9} {'overruns':>8} {'max skew s':>10}"]
    for d in summaries:
        lines.append(f"{d['node'][:20]:<20} {d['published']:>9} {d['received']:>9} {d['malformed']:>9} "
                     f"{d['wrong_type']:>10} {d['future_stamp']:>7} {d['refused']:>8} {d['callback_errors']:>9} "
                     f"{d['tick_overruns']:>8} {d['max_abs_skew_s']:>10.3f}")
    return lines


def format_diagnostics(reports: Iterable[m.NodeDiagnostics]) -> str:
    """One row per node from its newest `diagnostics` message, then its warnings."""
    summaries = [summary(d) for d in sorted(reports, key=lambda d: d.node)]
    lines = table(summaries)
    warnings = [f"  {d['node']}: {w}" for d in summaries for w in d["warnings"]]
    if warnings:
        lines += ["warnings:", *warnings]
    return "\n".join(lines)
