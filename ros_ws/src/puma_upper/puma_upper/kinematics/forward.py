"""Forward kinematics (thesis §3.1.1): link frames and the arm matrix T from the DH table.

The chain product of eq. 3.1, ``0T_i = 0A_1 1A_2 … i-1A_i``, with the link matrix of eq. 3.2,
``A_i = Rot(z, q_i) Trans(z, d_i) Trans(x, a_i) Rot(x, alpha_i)``, evaluated on floats with the
``math`` module. For the PUMA table this is eqs. 3.4-3.10: ``T = T1 T2 = [n s a p; 0 0 0 1]``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from puma_description.kinematics import DHLink, KinematicModel, default_model
from puma_upper.kinematics._validate import joint_vector

# A frame as 12 floats: the x, y, z columns of the rotation, then the origin p (base frame).
Frame = tuple[float, float, float, float, float, float, float, float, float, float, float, float]
_BASE: Frame = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)


def chain(q: list[float], links: tuple[DHLink, ...]) -> list[Frame]:
    """The frames ``0T_0 … 0T_n`` (eq. 3.1) for the joint angles ``q`` (rad), as 12-float rows.

    One link: translate ``d`` along z, turn ``q`` about z (x' = c x + s y, y' = -s x + c y),
    translate ``a`` along x', turn ``alpha`` about x' (y'' = cα y' + sα z, z'' = -sα y' + cα z).
    """
    frames = [_BASE]
    xx, xy, xz, yx, yy, yz, zx, zy, zz, px, py, pz = _BASE
    for link, angle in zip(links, q, strict=True):
        c = math.cos(angle)
        s = math.sin(angle)
        px += link.d * zx
        py += link.d * zy
        pz += link.d * zz
        xx, xy, xz, yx, yy, yz = (
            c * xx + s * yx, c * xy + s * yy, c * xz + s * yz,
            c * yx - s * xx, c * yy - s * xy, c * yz - s * xz,
        )
        px += link.a * xx
        py += link.a * xy
        pz += link.a * xz
        ca = link.cos_alpha
        sa = link.sin_alpha
        yx, yy, yz, zx, zy, zz = (
            ca * yx + sa * zx, ca * yy + sa * zy, ca * yz + sa * zz,
            ca * zx - sa * yx, ca * zy - sa * yy, ca * zz - sa * yz,
        )
        frames.append((xx, xy, xz, yx, yy, yz, zx, zy, zz, px, py, pz))
    return frames


def frame_matrix(frame: Frame) -> NDArray[np.float64]:
    """A 12-float frame as its 4×4 homogeneous matrix ``[x y z p; 0 0 0 1]``."""
    xx, xy, xz, yx, yy, yz, zx, zy, zz, px, py, pz = frame
    return np.array(
        [[xx, yx, zx, px], [xy, yy, zy, py], [xz, yz, zz, pz], [0.0, 0.0, 0.0, 1.0]]
    )


def forward(q: ArrayLike, model: KinematicModel | None = None) -> NDArray[np.float64]:
    """The arm matrix ``T = 0A_6`` (eqs. 3.3-3.10): 4×4, metres, for joint angles ``q`` (rad).

    Columns: normal n, sliding s, approach a (= z6) and the hand position p.
    """
    links = (model or default_model()).links
    return frame_matrix(chain(joint_vector(q), links)[-1])


def pose_xyz_rpy(
    xyz: ArrayLike, rpy: ArrayLike = (0.0, 0.0, 0.0)
) -> NDArray[np.float64]:
    """A hand pose (4×4) at position ``xyz`` (m) with roll, pitch, yaw ``rpy`` (rad).

    ``R = Rot(z, yaw) Rot(y, pitch) Rot(x, roll)`` (the Robotics Toolbox's ``rpy2r`` default,
    order "zyx"): roll about the base x axis first, then pitch about y, then yaw about z.
    """
    x, y, z = joint_vector(xyz, 3, "xyz", "coordinates")
    roll, pitch, yaw = joint_vector(rpy, 3, "rpy", "angles")
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr, x],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr, y],
        [-sp, cp * sr, cp * cr, z],
        [0.0, 0.0, 0.0, 1.0],
    ])


def link_frames(q: ArrayLike, model: KinematicModel | None = None) -> NDArray[np.float64]:
    """The poses of every link frame, ``0T_0 … 0T_6`` (eq. 3.1), as a (7, 4, 4) array in metres.

    Index 0 is the base (identity), index i the frame of link i; frame 4's origin is the wrist
    centre (eq. 3.11), frame 6 is the hand (``forward(q)``).
    """
    links = (model or default_model()).links
    frames = chain(joint_vector(q), links)
    out = np.zeros((len(frames), 4, 4))
    out[:, :3, :3] = np.array([f[:9] for f in frames]).reshape(-1, 3, 3).transpose(0, 2, 1)
    out[:, :3, 3] = np.array([f[9:] for f in frames])
    out[:, 3, 3] = 1.0
    return out
