"""The demo's and the soak's verdict on a run: fell or not, and why."""

from h7_bringup.walking_demo import FALL_DROP, fall_verdict


def test_a_run_the_manager_stopped_for_a_fall_counts_as_fallen():
    """The soak stops on the manager's fall reaction, sometimes before the simulator's fall
    report arrives: the run must still say it fell, and why."""
    stops = [(10.14, "tilt 21.1 deg > 20.0 deg")]
    fell, reasons = fall_verdict(False, [], stops, 0.01)
    assert fell and reasons == ["the manager's fall reaction at 10.14 s: tilt 21.1 deg > 20.0 deg"]
    fell, reasons = fall_verdict(True, ["fallen: tilt 21.1 deg"], stops, 0.01)
    assert fell and reasons == ["fallen: tilt 21.1 deg"]
    assert fall_verdict(False, [], [], FALL_DROP - 0.01) == (False, [])
    fell, reasons = fall_verdict(False, [], [], FALL_DROP + 0.01)
    assert fell and "below standing height on /odom" in reasons[0]
