"""The benchmark's stress spin: faster than the thesis allows, so kept apart from its profiles."""

import math

import pytest

from sim.profiles import PROFILES, STRESS_PROFILES


def test_stress_spin_turns_once_at_45_deg_per_s_and_stays_out_of_the_thesis_profiles():
    spin = STRESS_PROFILES["spin_45dps"]
    assert "spin_45dps" not in PROFILES
    assert sum(duration * yaw_rate for duration, _, yaw_rate in spin.segments) == pytest.approx(2.0 * math.pi)
    assert max(abs(yaw_rate) for _, _, yaw_rate in spin.segments) == pytest.approx(math.radians(45.0))
    assert spin.reference_at(spin.duration_s + 1.0) == (0.0, 0.0)
