"""model_error: off by default, the realistic preset really applied (seeded masses in PyBullet
differ from the URDF by the drawn scale), bad values refused."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

import h7_description as hd
from h7_sim_bridge.config import SimConfig
from h7_sim_bridge.errors import InvalidConfig
from h7_sim_bridge.model_error import ModelError, floor_tiles, preset
from h7_sim_bridge.pybullet_backend import PyBulletBackend


def _urdf_masses():
    root = ET.parse(hd.urdf_path()).getroot()
    return {link.get("name"): float(link.find("inertial/mass").get("value"))
            for link in root.iter("link") if link.find("inertial/mass") is not None}


def test_default_is_the_model():
    assert not ModelError().any
    b = PyBulletBackend(SimConfig())
    try:
        masses = _urdf_masses()
        for link in ("base_link", "l_thigh_link", "r_foot_link"):
            assert b.link_mass(link) == pytest.approx(masses[link], rel=1e-9)
        assert b.applied_model_error == {}
    finally:
        b.close()


def test_realistic_preset_scales_the_simulated_masses_by_the_seeded_draw():
    err = preset("realistic", seed=3)
    assert err.any and err.mass_scale == 0.10 and err.servo_delay == 0.010
    b = PyBulletBackend(SimConfig(model_error=err))
    try:
        masses = _urdf_masses()
        applied = b.applied_model_error
        scales = np.array([s for s, _ in applied.values()])
        assert len(applied) > 20 and np.all(np.abs(scales - 1.0) <= 0.10)
        assert np.std(scales) > 0.02                      # really drawn, not one factor
        for link in ("base_link", "l_thigh_link", "r_shank_link"):
            scale, offset = applied[link]
            assert b.link_mass(link) == pytest.approx(masses[link] * scale, rel=1e-6)
            assert b.link_mass(link) != pytest.approx(masses[link], rel=1e-4)
            assert np.linalg.norm(offset) <= 0.010
        again = PyBulletBackend(SimConfig(model_error=preset("realistic", seed=3)))
        try:
            assert again.link_mass("base_link") == b.link_mass("base_link")
        finally:
            again.close()
    finally:
        b.close()


def test_floor_tiles_are_seeded_bounded_and_flat_at_the_start():
    err = ModelError(floor_step=0.01, floor_tile=0.5, floor_extent=2.0)
    c, h = floor_tiles(err, np.random.default_rng(1))
    assert np.all(np.abs(h) <= 0.01) and np.abs(h).max() > 0.005
    assert h[np.all(np.abs(c) < 1e-9, axis=1)][0] == 0.0


@pytest.mark.parametrize("kw", [{"mass_scale": 0.6}, {"com_offset": -0.01},
                                {"stiffness_scale": 0.0}, {"floor_step": float("nan")},
                                {"seed": 1.5}])
def test_bad_model_error_is_refused(kw):
    with pytest.raises(InvalidConfig):
        ModelError(**kw)


def test_unknown_preset_is_refused():
    with pytest.raises(InvalidConfig, match="realistic"):
        preset("pessimistic")


def test_gyro_and_accelerometer_noise_reach_the_observation():
    quiet = PyBulletBackend(SimConfig())
    noisy = PyBulletBackend(SimConfig(model_error=ModelError(gyro_noise=0.01, accel_noise=0.05)))
    try:
        for b in (quiet, noisy):
            b.reset()
            b.step(50)
        g = np.array([noisy.observe().imu_angular_velocity for _ in range(200)])
        a = np.array([noisy.observe().imu_linear_acceleration for _ in range(200)])
        assert 0.005 < g.std(axis=0).mean() < 0.02 and 0.025 < a.std(axis=0).mean() < 0.1
        q = np.array([quiet.observe().imu_angular_velocity for _ in range(20)])
        assert q.std(axis=0).max() < 1e-12          # no noise: the same reading each time
    finally:
        quiet.close()
        noisy.close()
