"""A payload: a point mass fixed to one body of an arm, as MuJoCo's compiled inertial fields.

A body's inertia in MuJoCo is its mass m, centre of mass c (``body_ipos``, body frame), and
principal inertia I (``body_inertia``) about c along the axes of ``body_iquat``. A point mass
m_p at p (body frame) makes it m' = m + m_p, c' = (m c + m_p p)/m' and, about c' in the body
frame, J' = R diag(I) Rᵀ + m S(c − c') + m_p S(p − c') with S(a) = |a|² E − a aᵀ (the parallel
axis theorem), diagonalised again into (I', R'). :func:`loaded_model` writes that into a copy
of the model, so that the plant (``MujocoPlant.load_inertia``) and the truth (built from the
loaded model's compiled fields, ``plant/truth.py``) follow the same new arm. The test compares
it with MuJoCo's own compile of the model with the mass as a child body.
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np

Array = np.ndarray
INERTIAL_FIELDS = ("body_mass", "body_ipos", "body_iquat", "body_inertia", "body_subtreemass")


def _parallel(a: Array) -> Array:
    """S(a) = |a|² E − a aᵀ: a unit point mass's inertia at offset a [m²]."""
    return float(a @ a) * np.eye(3) - np.outer(a, a)


def add_point_mass(
    mass: float, ipos: Array, iquat: Array, inertia: Array, m_p: float, p: Array
) -> tuple[float, Array, Array, Array]:
    """(m', c', iquat', I') of a body (m [kg], c [m], iquat, I [kg m²]) with a point mass m_p
    [kg] at p [m] (body frame) added (module docstring)."""
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, np.asarray(iquat, dtype=float))
    R = R.reshape(3, 3)
    c, p = np.asarray(ipos, dtype=float), np.asarray(p, dtype=float)
    m_new = mass + m_p
    c_new = (mass * c + m_p * p) / m_new
    J = R @ np.diag(inertia) @ R.T + mass * _parallel(c - c_new) + m_p * _parallel(p - c_new)
    values, vectors = np.linalg.eigh(0.5 * (J + J.T))
    if np.linalg.det(vectors) < 0:
        vectors[:, 0] = -vectors[:, 0]  # a rotation, not a reflection
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, vectors.reshape(-1))
    return m_new, c_new, quat, values


def loaded_model(model: mujoco.MjModel, body: str, m_p: float, p: Array) -> mujoco.MjModel:
    """A copy of ``model`` with a point mass m_p [kg] at p [m] on ``body``; its constant fields
    (subtree masses) recomputed."""
    out = copy.copy(model)
    b = mujoco.mj_name2id(out, mujoco.mjtObj.mjOBJ_BODY, body)
    mass, ipos, quat, inertia = add_point_mass(
        float(out.body_mass[b]), out.body_ipos[b], out.body_iquat[b], out.body_inertia[b], m_p, p
    )
    out.body_mass[b], out.body_ipos[b], out.body_iquat[b], out.body_inertia[b] = (
        mass,
        ipos,
        quat,
        inertia,
    )
    mujoco.mj_setConst(out, mujoco.MjData(out))
    return out
