"""Torso posture, arm preset and payload measures of a walking-demo run (ROS-free, numpy).

Inputs are the arrays the demo's monitor collects (simulated time [s], angles [rad]):
segment windows of the teleop script, the measured root roll/pitch/yaw (/odom), the executed
plan's root orientation (/walking/root_trajectory of the accepted trajectories), the executed
landings, the manager's executed joints (/walking/executed), the measured joints
(/joint_states) and the generator's per-trajectory diagnostics. Every result is a plain dict
for summary.json; angles are reported in degrees where the key says ``_deg``.
"""

import math

import numpy as np

import h7_description as h7

#: The plan has settled on a segment's torso command when its roll, pitch and yaw offset are
#: within this of the commanded values [rad].
POSTURE_SETTLED_TOL = 0.005
#: The executed arms have reached a preset when every upper-body joint is within this [rad].
ARM_REACHED_TOL = 0.01
#: A segment's command stays in the plan after the segment ends for at most the generation
#: budget plus a step cycle plus the posture / arm delay: look this much further [s] (the
#: settled tests above cut the window where the next command starts to show).
HOLD_AFTER_SEGMENT = 0.5
#: Executed-sample continuity is reported per this spacing [s] (the manager's 100 Hz).
CONTINUITY_SPACING = 0.01
#: Sample gaps longer than this [s] (dropped messages) are not used for continuity.
MAX_SAMPLE_GAP = 0.015
#: Fewest settled samples for a tracking figure.
MIN_SAMPLES = 5
#: The measured arms are judged where the executed ones have held the preset this long [s]:
#: when a blend into the next trajectory takes the executed arms out of the tolerance for a
#: moment, the servos' catching up after it is not an error of the hold.
ARM_HOLD_SETTLE = 0.1

ARM_COLUMNS = np.array([h7.JOINT_NAMES.index(n) for n in h7.LEFT_ARM + h7.RIGHT_ARM])
UPPER_COLUMNS = np.array([i for i, n in enumerate(h7.JOINT_NAMES)
                          if n not in h7.LEFT_LEG + h7.RIGHT_LEG])


def wrap(a):
    """Angles wrapped to [-pi, pi)."""
    return (np.asarray(a, float) + math.pi) % (2.0 * math.pi) - math.pi


def segment_windows(segment_starts, scenario, end_time):
    """[(segment index, start, end)] in sim time from the monitor's (time, index) changes."""
    out = []
    for k, (t, index) in enumerate(segment_starts):
        end = segment_starts[k + 1][0] if k + 1 < len(segment_starts) else end_time
        out.append((index, float(t), float(end)))
    return out


def feet_mean_yaw(times, landings, initial_yaw, correction=None):
    """Mean yaw of the two feet [rad] at ``times`` (N,): each foot holds the yaw of its last
    landing (``landings`` = [(t, side, x, y, yaw)]), ``initial_yaw`` before its first one.

    ``correction``: callable(times) -> the plans' accumulated yaw correction [rad] at those
    times (plans made from the measured soles each turn the plans' world a little); the
    landings then carry a 6th element, the correction of the plan that made them, and each
    is turned into the frame of the plan executing at ``times``."""
    times = np.asarray(times, float)
    now = np.zeros_like(times) if correction is None else np.asarray(correction(times), float)
    yaw = {}
    for side in ("l", "r"):
        lt = np.array([lp[0] for lp in landings if lp[1] == side])
        ly = np.array([lp[4] - (lp[5] if correction is not None else 0.0)
                       for lp in landings if lp[1] == side])
        order = np.argsort(lt)
        lt, ly = lt[order], ly[order]
        k = np.searchsorted(lt, times, side="right") - 1
        yaw[side] = now + np.where(k >= 0, ly[np.clip(k, 0, None)] if ly.size else 0.0,
                                   initial_yaw)
    return yaw["l"] + 0.5 * wrap(yaw["r"] - yaw["l"])


def torso_tracking(windows, scenario, measured, planned, landings, correction=None):
    """Commanded vs planned vs measured torso posture per segment.

    ``correction``: see feet_mean_yaw (the feet in the frame of the plan executing then).

    measured: (M, 4) t, roll, pitch, yaw of the simulated root (/odom); planned: (K, 4) of the
    executed plan. The yaw offset is the root's yaw minus the mean yaw of the feet (planned
    landings). A segment's settled samples are the planned ones, from its start to
    HOLD_AFTER_SEGMENT after its end, where the plan holds the command (POSTURE_SETTLED_TOL);
    the errors are measured - commanded there.
    """
    if measured.shape[0] < 2 or planned.shape[0] < 2:
        return {"segments": []}
    yaw0 = float(measured[0, 3])
    feet = feet_mean_yaw(planned[:, 0], landings, yaw0, correction)
    p_off = wrap(planned[:, 3] - feet)
    m_yaw = np.unwrap(measured[:, 3])
    m_at = np.column_stack([np.interp(planned[:, 0], measured[:, 0], measured[:, 1]),
                            np.interp(planned[:, 0], measured[:, 0], measured[:, 2]),
                            np.interp(planned[:, 0], measured[:, 0], m_yaw)])
    m_at[:, 2] = wrap(m_at[:, 2] - feet)
    p_at = np.column_stack([planned[:, 1], planned[:, 2], p_off])
    segments = []
    for index, t0, t1 in windows:
        cmd = np.asarray(scenario[index].torso, float)
        span = (planned[:, 0] >= t0) & (planned[:, 0] <= t1 + HOLD_AFTER_SEGMENT)
        settled = span & np.all(np.abs(wrap(p_at - cmd)) < POSTURE_SETTLED_TOL, axis=1)
        entry = {"label": scenario[index].label, "commanded_deg": np.degrees(cmd).tolist(),
                 "settled_samples": int(settled.sum())}
        if settled.sum() >= MIN_SAMPLES:
            err = np.abs(wrap(m_at[settled] - cmd))
            entry.update({
                "plan_settled_after_s": float(planned[settled, 0][0] - t0),
                "measured_mean_deg": np.degrees(m_at[settled].mean(0)).tolist(),
                "error_max_deg": np.degrees(err.max(0)).tolist(),
                "error_mean_deg": np.degrees(err.mean(0)).tolist(),
            })
        segments.append(entry)
    used = [s for s in segments if "error_max_deg" in s]
    out = {"segments": segments}
    for i, name in enumerate(("roll", "pitch", "yaw")):
        if used:
            out[f"{name}_error_max_deg"] = max(s["error_max_deg"][i] for s in used)
            out[f"{name}_error_mean_deg"] = max(s["error_mean_deg"][i] for s in used)
    # Segments whose command was never held by the plan long enough to measure.
    out["unsettled_segments"] = [s["label"] for s in segments if "error_max_deg" not in s
                                 and any(abs(c) > 0 for c in s["commanded_deg"])]
    return out


def preset_reference(name):
    """callable(t (N,)) -> (N, 36) joint angles of the named arm preset (with its periodic
    part) on the upper-body columns (the legs are NaN), or None for an unknown name."""
    from pattern_generator.upper_body import UnknownPreset, preset_motion, preset_target

    try:
        target, motion = preset_target(name), preset_motion(name)
    except UnknownPreset:
        return None

    def reference(t):
        t = np.asarray(t, float)
        q = np.full((t.size, len(h7.JOINT_NAMES)), np.nan)
        q[:, UPPER_COLUMNS] = target if motion is None else target + motion(t)
        return q

    return reference


def _time_inside(t, inside):
    """For each sample, how long [s] ``inside`` (bool (N,)) has been true without a break up to
    it (0 where false). t: (N,) increasing times [s]."""
    out = np.zeros(t.size)
    start = None
    for k in range(t.size):
        if inside[k]:
            start = t[k] if start is None else start
            out[k] = t[k] - start
        else:
            start = None
    return out


def arm_tracking(windows, scenario, executed_t, executed_q, measured_t, measured_q):
    """Per segment: when the executed upper body reached the preset (ARM_REACHED_TOL on all
    22 upper-body joints, periodic parts included), and the measured arm joints' error from
    the preset where the executed ones have held it for ARM_HOLD_SETTLE, at measured samples
    no further than MAX_SAMPLE_GAP away. Also the largest executed arm step per
    CONTINUITY_SPACING. Times (N,) [s], joints (N, 36) [rad]."""
    out = {"segments": []}
    if executed_t.size < 2:
        return out
    for index, t0, t1 in windows:
        seg = scenario[index]
        ref = preset_reference(seg.arms)
        entry = {"label": seg.label, "arms": seg.arms}
        span = (executed_t >= t0) & (executed_t <= t1 + HOLD_AFTER_SEGMENT)
        if ref is None or span.sum() < MIN_SAMPLES:
            out["segments"].append(entry)
            continue
        t = executed_t[span]
        target = ref(t)
        err = np.abs(executed_q[span][:, UPPER_COLUMNS] - target[:, UPPER_COLUMNS]).max(1)
        reached = np.flatnonzero(err < ARM_REACHED_TOL)
        if reached.size:
            first = reached[0]
            left = np.flatnonzero(err[first:] >= ARM_REACHED_TOL)
            last = first + (left[0] if left.size else err.size - first)
            entry["reached_after_s"] = float(t[first] - t0)
            entry["held_s"] = float(t[last - 1] - t[first])
            # Every sample from the first reach on where the executed arms are at the preset
            # (a blend into the next trajectory may leave the tolerance for a moment).
            inside = err < ARM_REACHED_TOL
            at = np.flatnonzero(inside)
            entry["at_preset_s"] = float(at.size * np.median(np.diff(t))) if t.size > 1 \
                else 0.0
            held = at[_time_inside(t, inside)[at] >= ARM_HOLD_SETTLE]
            if measured_t.size > 1:
                # Only where a measured sample is near: no interpolation across dropped ones.
                k = np.clip(np.searchsorted(measured_t, t[held]), 1, measured_t.size - 1)
                near = np.minimum(np.abs(measured_t[k] - t[held]),
                                  np.abs(measured_t[k - 1] - t[held]))
                held = held[near <= MAX_SAMPLE_GAP]
            if measured_t.size > 1 and held.size >= MIN_SAMPLES:
                meas = np.column_stack([np.interp(t[held], measured_t, measured_q[:, j])
                                        for j in ARM_COLUMNS])
                e = np.abs(meas - target[held][:, ARM_COLUMNS])
                entry["measured_error_max_rad"] = float(e.max())
                entry["measured_error_mean_rad"] = float(e.mean())
        else:
            entry["closest_rad"] = float(err.min())
        out["segments"].append(entry)
    used = [s for s in out["segments"] if "measured_error_max_rad" in s]
    if used:
        out["measured_error_max_rad"] = max(s["measured_error_max_rad"] for s in used)
        out["reached_after_s_max"] = max(s["reached_after_s"] for s in used)
    out["not_reached"] = [s["label"] for s in out["segments"] if "closest_rad" in s]
    dt = np.diff(executed_t)
    ok = (dt > 0) & (dt <= MAX_SAMPLE_GAP)
    if ok.any():
        steps = np.abs(np.diff(executed_q[:, ARM_COLUMNS], axis=0))[ok].max(1)
        # A pair a little further apart than the spacing counts pro rata.
        out["executed_arm_step_max_rad"] = float(
            (steps * np.minimum(1.0, CONTINUITY_SPACING / dt[ok])).max())
        out["continuity_pairs"] = int(ok.sum())
    return out


def payload_generation(generation):
    """Generator ZMP errors [mm] of the trajectories it accepted, split into those with and
    without a payload, those at a payload switch (whose payload differs from the one of the
    trajectory they continue: the connection state was planned for the other mass), and the
    switch's settling: re-plans inside the switch's first step (they start before its
    ``next_connection_time``), which continue its transient from the switch's state."""
    by_id = {g["trajectory_id"]: g for g in generation}
    groups = {"with_payload": [], "without_payload": [], "switch": [], "switch_settling": []}
    settling_until = {}     # trajectory id -> end of the switch's first step [s]
    for g in sorted(generation, key=lambda g: g["start_time"]):
        if g.get("validation") not in ("ok", ""):
            continue
        prev = by_id.get(g.get("connected_to", ""))
        before = prev["payload_kg"] if prev is not None else 0.0
        until = settling_until.get(g.get("connected_to", ""), -math.inf)
        if abs(before - g["payload_kg"]) > 1e-6:
            groups["switch"].append(g)
            settling_until[g["trajectory_id"]] = g.get("next_connection_time", -math.inf)
        elif g["start_time"] < until - 1e-6:
            groups["switch_settling"].append(g)
            settling_until[g["trajectory_id"]] = until
        elif g["payload_kg"] > 0:
            groups["with_payload"].append(g)
        else:
            groups["without_payload"].append(g)
    out = {}
    for name, gs in groups.items():
        out[name] = {"count": len(gs)}
        if gs:
            out[name]["zmp_error_mean_mm_max"] = max(g["zmp_error_mean_mm"] for g in gs)
            out[name]["zmp_error_max_mm_max"] = max(g["zmp_error_max_mm"] for g in gs)
        out[name]["trajectories"] = [
            {k: g.get(k) for k in ("start_time", "connected_to", "steps", "payload_kg",
                                   "arm_posture", "zmp_error_mean_mm", "zmp_error_max_mm")}
            for g in gs]
    return out


def payload_windows(windows, scenario):
    """[(mass [kg], start, end)] of the spans with a payload attached (set at the start of a
    segment with payload_kg > 0, cleared at the first segment without)."""
    out = []
    current = None
    for index, t0, t1 in windows:
        m = scenario[index].payload_kg
        if current is not None and m != current[0]:
            out.append((current[0], current[1], t0))
            current = None
        if m > 0 and current is None:
            current = (m, t0)
    if current is not None:
        out.append((current[0], current[1], windows[-1][2]))
    return out


def liftoffs(contacts, start, end, lift_force, contact_force):
    """Lift-offs of either foot in [start, end] [s] (hysteresis on the vertical force [N])."""
    n = 0
    for side in ("l", "r"):
        loaded = True
        for c in contacts[side]:
            if loaded and c[1] < lift_force:
                loaded = False
                n += start <= c[0] <= end
            elif not loaded and c[1] > contact_force:
                loaded = True
    return int(n)
