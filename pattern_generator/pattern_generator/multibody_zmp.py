"""The ZMP of the whole multibody H7 (paper Eq. 1), vectorised over samples.

For link i with mass m_i, centre of mass r_i = (x_i, y_i, z_i) and spin angular momentum
h_i = R_i I_i R_i^T w_i about its own COM, the moment balance about the ground point P gives

    x_p = (sum m_i (z_i'' + g) x_i - sum m_i z_i x_i'' - Hdot_y) / sum m_i (z_i'' + g)
    y_p = (sum m_i (z_i'' + g) y_i - sum m_i z_i y_i'' + Hdot_x) / sum m_i (z_i'' + g)

with H = sum h_i. Hdot contains both I_i w_i' and the gyroscopic term w_i x I_i w_i, since it
is the time derivative of the spin momentum itself. (The paper prints the rotational term of x_p
with the opposite sign; the signs here follow from the moment balance and are checked against
Pinocchio's inverse dynamics in the tests.) Derivatives are central finite differences on the
sample grid, second order, one-sided at the two ends (as the paper does).
"""

from dataclasses import dataclass

import numpy as np

GRAVITY = 9.80665  # [m/s^2]


@dataclass(frozen=True)
class PointMass:
    """A carried load: ``mass`` [kg] at ``offset`` (3,) [m] in the frame of body ``body``."""

    body: int
    offset: np.ndarray
    mass: float


def second_derivative(x, dt):
    """d2x/dt2 along axis 0 (second order everywhere, one-sided at the ends)."""
    a = np.empty_like(x)
    a[1:-1] = (x[2:] - 2 * x[1:-1] + x[:-2]) / (dt * dt)
    a[0] = (2 * x[0] - 5 * x[1] + 4 * x[2] - x[3]) / (dt * dt)
    a[-1] = (2 * x[-1] - 5 * x[-2] + 4 * x[-3] - x[-4]) / (dt * dt)
    return a


def first_derivative(x, dt):
    """dx/dt along axis 0 (central, second-order one-sided at the ends)."""
    return np.gradient(x, dt, axis=0, edge_order=2)


@dataclass(frozen=True)
class ZMPTerms:
    """ZMP (N, 2) [m] in odom and the Eq. 5 coefficient k = sum m z / sum m (z'' + g) [s^2]."""

    zmp: np.ndarray
    k: np.ndarray


def spin_momentum(rot, inertia, dt):
    """Total spin angular momentum (N, 3) [kg m^2/s] of bodies with rotations (N, B, 3, 3)
    and inertias (B, 3, 3) about their COMs in body axes.

    Angular velocities come from finite differences of the rotations, in body axes:
    w_body = vee(R^T dR/dt); h = R I w_body (einsum contractions,
    measured the fastest here on (N, B, 3) arrays; diagonal inertias skip a product).
    """
    rdot = first_derivative(rot, dt)
    w = np.stack([
        np.einsum("nbj,nbj->nb", rot[..., 2], rdot[..., 1]),
        np.einsum("nbj,nbj->nb", rot[..., 0], rdot[..., 2]),
        np.einsum("nbj,nbj->nb", rot[..., 1], rdot[..., 0]),
    ], axis=-1)                                                      # (N, B, 3)
    if np.count_nonzero(inertia - inertia * np.eye(3)) == 0:
        iw = w * np.diagonal(inertia, axis1=1, axis2=2)              # diagonal inertias
    else:
        iw = np.einsum("bij,nbj->nbi", inertia, w)
    return np.einsum("nbij,nbj->ni", rot, iw)


def multibody_zmp(com, masses, spin, dt):
    """ZMP of point masses at ``com`` (N, B, 3) [m] with ``masses`` (B,) [kg] plus the spin
    momentum ``spin`` (N, 3) of the bodies; ``dt`` [s] the sample step. Returns ZMPTerms."""
    acc = second_derivative(com, dt)
    hdot = first_derivative(spin, dt)
    fz = masses * (acc[..., 2] + GRAVITY)               # (N, B)
    den = fz.sum(axis=1)
    mz = masses * com[..., 2]                            # (N, B)
    num_x = (fz * com[..., 0]).sum(1) - (mz * acc[..., 0]).sum(1) - hdot[:, 1]
    num_y = (fz * com[..., 1]).sum(1) - (mz * acc[..., 1]).sum(1) + hdot[:, 0]
    zmp = np.stack([num_x / den, num_y / den], axis=1)
    return ZMPTerms(zmp=zmp, k=mz.sum(1) / den)
