"""Assertions on a walking_demo summary shared by the system tests (not a test module)."""


import math

from h7_sim_bridge.fall import FallThresholds


def assert_no_fall(summary):
    """The project's fall definition (h7_sim_bridge.fall.FallThresholds): no fall event, tilt
    and root drop under its thresholds."""
    limits = FallThresholds()
    assert summary["fell"] is False, summary.get("fall_reasons")
    assert summary["max_tilt_deg"] < math.degrees(limits.max_tilt)
    assert summary["max_root_drop_m"] < limits.max_root_drop


def assert_only_startup_misses(summary):
    """Nothing dropped but answers superseded ('stale') and at most two 'missing' ones: the
    manager's first standing requests can go out before the generator has subscribed."""
    rejected = dict(summary["updates_rejected"])
    assert rejected.pop("missing", 0) <= 2
    rejected = {k: v for k, v in rejected.items() if not k.startswith("stale")}
    assert not rejected, rejected
