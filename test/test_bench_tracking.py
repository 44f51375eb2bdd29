"""bench/tracking.py on the robot unlike its model (model_error realistic, seeded, so the runs
repeat bit for bit): the Online Balancer keeps the in-process walk going where open-loop
playback falls, with its DCM estimate and the ZMP about the stance sole within the figures the
gyro-fused attitude and the latency-scaled foot damping reached (README "A robot unlike its
model"); without them the estimate was 49/53 mm and the ZMP 91/60 mm RMS. On the uneven floor
alone, the landing control keeps the demo's first four segments walking where a late landing
down a tile edge dropped the robot."""

import multiprocessing
import os
import sys

import numpy as np

BENCH = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "bench")
sys.path.insert(0, BENCH)

import tracking  # noqa: E402
from walk_reference import walk_reference  # noqa: E402

WALK = 12.0   # [s] of walking: the open loop falls at 12.6 s of the run
# The demo's first four segments; without landing control the balancer falls at 29.6 s.
DEMO_START = "8:0.12,0,0;6:0.22,0,0;8:0.08,0,0.25;6:0,-0.06,0"
TILES = ("floor_step", "floor_tile", "floor_extent")


def test_desired_zmp_relative_to_the_stance_sole_is_inside_it():
    world, rel = tracking.desired_zmp(walk_reference(walk_time=3.0, tail=0.5))
    single = ~np.isnan(rel[:, 0])
    assert single.any() and (~np.isnan(world[:, 0])).sum() > single.sum()
    # The plan's ZMP in single support stays inside the sole (0.245 x 0.135 m).
    assert np.abs(rel[single, 0]).max() < 0.12 and np.abs(rel[single, 1]).max() < 0.065


def test_balancer_walks_the_realistic_robot_that_open_loop_drops():
    jobs = [(fb, "realistic", (), {}, WALK) for fb in ("balancer", "none")]
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        bal, open_loop = pool.map(tracking.run_one, jobs)
    assert open_loop["fell_at_s"] is not None
    assert bal["fell_at_s"] is None, bal
    assert bal["max_tilt_deg"] < 5.0
    assert max(bal["dcm_error_rms_mm"]) < 20.0            # measured 11.8 / 9.3 mm
    x, y = bal["sole_zmp_rms_mm"]
    assert x < 60.0 and y < 45.0                          # measured 39.5 / 32.2 mm


def test_landing_control_walks_the_uneven_floor_where_a_late_landing_dropped_the_robot():
    jobs = [("balancer", "realistic", TILES, gains, DEMO_START)
            for gains in ({}, {"landing_speed": 0.0})]
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        landing, without = pool.map(tracking.run_one, jobs)
    assert without["fell_at_s"] is not None, without
    assert landing["fell_at_s"] is None, landing
    assert landing["max_tilt_deg"] < 5.0
