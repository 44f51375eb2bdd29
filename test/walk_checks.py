"""Assertions on a walking_demo summary shared by the system tests (not a test module)."""


def assert_no_fall(summary):
    """The project's fall definition: no fall event, tilt under 20 deg, root drop under 0.15 m."""
    assert summary["fell"] is False, summary.get("fall_reasons")
    assert summary["max_tilt_deg"] < 20 and summary["max_root_drop_m"] < 0.15


def assert_only_startup_misses(summary):
    """Nothing dropped but answers superseded ('stale') and at most two 'missing' ones: the
    manager's first standing requests can go out before the generator has subscribed."""
    rejected = dict(summary["updates_rejected"])
    assert rejected.pop("missing", 0) <= 2
    rejected = {k: v for k, v in rejected.items() if not k.startswith("stale")}
    assert not rejected, rejected
