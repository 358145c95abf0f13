"""Hip-to-cup frame rotation, eqs. (2)-(3) of the paper.

Hip frame: x anterior, y proximal, z lateral (right hip). Cup frame: y along the cup axis,
x and z in the rim plane. ``N = R_c^T N_hip`` and ``omega = R_c^T omega_hip``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def rotation_x(alpha: float) -> NDArray[np.float64]:
    """Rotation matrix about x by ``alpha`` rad, eq. (2)."""
    c, s = np.cos(alpha), np.sin(alpha)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rotation_y(beta: float) -> NDArray[np.float64]:
    """Rotation matrix about y by ``beta`` rad, eq. (23)."""
    c, s = np.cos(beta), np.sin(beta)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rotation_z(gamma: float) -> NDArray[np.float64]:
    """Rotation matrix about z by ``gamma`` rad, eq. (2)."""
    c, s = np.cos(gamma), np.sin(gamma)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def cup_rotation(inclination: float, anteversion: float) -> NDArray[np.float64]:
    """``R_c = R_z(pi/2 - beta_av) R_x(-alpha_in)``, eq. (2).

    Parameters
    ----------
    inclination, anteversion : float
        Cup inclination ``alpha_in`` and anteversion ``beta_av``, rad.

    Returns
    -------
    (3, 3) array mapping cup-frame components to hip-frame components.
    """
    return rotation_z(np.pi / 2 - anteversion) @ rotation_x(-inclination)


def hip_to_cup(vectors: ArrayLike, inclination: float, anteversion: float) -> NDArray[np.float64]:
    """Express hip-frame vectors in the cup frame, eq. (3): ``v_cup = R_c^T v_hip``.

    Parameters
    ----------
    vectors : (3,) or (n, 3) array
        Loads (N) or angular velocities (rad/s) in the hip frame.
    inclination, anteversion : float
        rad.

    Returns
    -------
    Array of the same shape, cup frame.
    """
    v = np.asarray(vectors, dtype=float)
    if v.shape[-1] != 3:
        msg = f'hip_to_cup expects vectors of 3 components, got shape {v.shape}'
        raise ValueError(msg)
    Rc = cup_rotation(inclination, anteversion)
    return v @ Rc  # (R_c^T v)^T = v^T R_c, row-wise


def cup_to_hip(vectors: ArrayLike, inclination: float, anteversion: float) -> NDArray[np.float64]:
    """Inverse of :func:`hip_to_cup`: ``v_hip = R_c v_cup``."""
    v = np.asarray(vectors, dtype=float)
    Rc = cup_rotation(inclination, anteversion)
    return v @ Rc.T
