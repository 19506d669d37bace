"""Safety invariants over a whole recording: the product's own auditor (skills.safety_rules)."""

from __future__ import annotations

from skills.safety_rules import audit_recording


def safety_violations(path) -> list[str]:
    """Every cmd/motors message that moves the robot when it must not, in recording order."""
    return audit_recording(path)
