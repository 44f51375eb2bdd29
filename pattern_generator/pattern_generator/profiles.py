"""Smooth scalar profiles over arrays of times: the building blocks of the initial motion."""

import numpy as np

#: Samples of the target that ``transition`` differentiates (its t = 0 derivatives need 4;
#: one more keeps the second gradient's value at index 2, which they use, central).
TRANSITION_HEAD = 5


def smoothstep5(s):
    """Quintic 0 -> 1 on s in [0, 1] with zero first and second derivatives at both ends."""
    s = np.clip(s, 0.0, 1.0)
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s))


def bump7(s):
    """Bump 0 -> 1 -> 0 on s in [0, 1] (64 s^3 (1 - s)^3, peak 1 at s = 1/2), zero first and
    second derivatives at both ends (so a profile it is added to keeps smoothstep5's
    continuity); 0 outside [0, 1]."""
    s = np.clip(s, 0.0, 1.0)
    return 64.0 * (s * (1.0 - s)) ** 3


def piecewise_smooth(t, knot_times, knot_values):
    """Values (N, D) at times t (N,) moving between knots (K,) / (K, D) along smoothstep5.

    Before the first knot the first value holds, after the last the last value.
    Every knot is passed with zero velocity and acceleration.
    """
    knot_times = np.asarray(knot_times, float)
    knot_values = np.asarray(knot_values, float)
    if knot_values.ndim == 1:
        knot_values = knot_values[:, None]
    if knot_times.size == 1:
        return np.repeat(knot_values, t.size, axis=0)
    i = np.clip(np.searchsorted(knot_times, t, side="right") - 1, 0, knot_times.size - 2)
    t0, t1 = knot_times[i], knot_times[i + 1]
    s = np.where(t1 > t0, (t - t0) / np.where(t1 > t0, t1 - t0, 1.0), 1.0)
    w = smoothstep5(s)[:, None]
    return knot_values[i] + w * (knot_values[i + 1] - knot_values[i])


def transition(t, start, start_velocity, start_acceleration, target, duration,
               target_rates=None):
    """Blend from a moving start state into ``target`` (N, D) over ``duration`` [s].

    The result equals ``target`` after ``duration``, and at t[0] has exactly the given
    position, velocity and acceleration (D,): it adds the start's difference from the target,
    extrapolated to second order, faded out by 1 - smoothstep5. ``target_rates``: the
    target's (velocity, acceleration) at t[0] when known (a constant target: zeros), which
    lets ``t`` have any number of samples; else they are differentiated from its first ones.
    """
    if duration <= 0:
        return target
    if target_rates is None:
        dt = t[1] - t[0]
        # Only the target's velocity and acceleration at t = 0 are used: second-order
        # one-sided differences there read its first four samples, and the gradient of the
        # first TRANSITION_HEAD gives exactly the values the whole array's would (at a
        # fraction of the cost on long trajectories).
        head = target[:TRANSITION_HEAD]
        tv = np.gradient(head, dt, axis=0, edge_order=2)
        target_rates = (tv[0], np.gradient(tv, dt, axis=0, edge_order=2)[0])
    d0 = start - target[0]
    d1 = start_velocity - target_rates[0]
    d2 = start_acceleration - target_rates[1]
    tt = t[:, None] - t[0]
    fade = 1.0 - smoothstep5(tt / duration)
    return target + (d0 + d1 * tt + 0.5 * d2 * tt * tt) * fade
