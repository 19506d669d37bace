"""Decision debugging on recordings: inspect, rerun, plot and the Foxglove view.

Everything here works from an MCAP recording alone (docs/architecture.md, Time and determinism): the executive's tree
snapshots name the exact input messages each tick saw, so a recording can be explained and re-run.
"""
