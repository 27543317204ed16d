"""Inertia tensors on se(2) and their change of body frame (paper, section 2).

Velocities are ordered ``xi = (omega, v1, v2)`` as in the paper, so every tensor here is the
matrix of a kinetic energy ``T = xi^T I xi / 2``.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "body_inertia",
    "change_of_frame",
    "ellipse_added_inertia",
    "frame_velocity_map",
    "rotation",
    "uniform_ellipse_mass_properties",
]

J2 = np.array([[0.0, -1.0], [1.0, 0.0]])
"""Rotation of the plane by +90 degrees."""


def rotation(angle: float) -> np.ndarray:
    """Rotation matrix ``R(angle)`` of the plane (counter-clockwise)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def body_inertia(mass: float, inertia: float, centre_of_mass=(0.0, 0.0)) -> np.ndarray:
    """Body inertia tensor (E:Inertia_Matrices_2D).

    .. math:: \\mathbb I_B = \\begin{pmatrix} I + m(a^2+b^2) & -mb & ma\\\\ -mb & m & 0\\\\
              ma & 0 & m\\end{pmatrix}

    Parameters
    ----------
    mass
        Mass ``m`` of the body.
    inertia
        Moment of inertia about the centre of mass.
    centre_of_mass
        Body coordinates ``(a, b)`` of the centre of mass.
    """
    a, b = (float(c) for c in centre_of_mass)
    m = float(mass)
    return np.array(
        [[inertia + m * (a * a + b * b), -m * b, m * a], [-m * b, m, 0.0], [m * a, 0.0, m]]
    )


def ellipse_added_inertia(A: float, B: float, rho: float) -> np.ndarray:
    """Added inertia of an ellipse in its principal frame (E:Added_Inertia_Ellipse).

    The first body axis is the major axis ``A``; the origin is the centre.

    .. math:: \\mathbb I_F = \\rho\\pi\\,\\mathrm{diag}\\big((A^2-B^2)^2/4,\\; B^2,\\; A^2\\big)
    """
    return rho * np.pi * np.diag([(A * A - B * B) ** 2 / 4.0, B * B, A * A])


def uniform_ellipse_mass_properties(A: float, B: float, density: float) -> tuple[float, float]:
    """Mass ``density*pi*A*B`` and moment of inertia ``m (A^2+B^2)/4`` of a uniform ellipse."""
    mass = density * np.pi * A * B
    return mass, mass * (A * A + B * B) / 4.0


def frame_velocity_map(origin, angle: float) -> np.ndarray:
    """Matrix ``Ad`` with ``xi_new = Ad @ xi_old`` for a change of body frame.

    The new frame has its origin at ``origin`` (coordinates in the *old* frame) and its first
    axis rotated by ``angle`` (counter-clockwise) from the old first axis. A point at ``d``
    moves with velocity ``v + omega J d``; expressed in the new axes it is rotated by
    ``-angle``. This is the adjoint action of the element ``(R(angle), origin)`` of SE(2).
    """
    d = np.asarray(origin, dtype=float)
    Rt = rotation(angle).T
    ad = np.zeros((3, 3))
    ad[0, 0] = 1.0
    ad[1:, 0] = Rt @ (J2 @ d)
    ad[1:, 1:] = Rt
    return ad


def change_of_frame(tensor: np.ndarray, origin, angle: float) -> np.ndarray:
    """The inertia tensor of the same kinetic energy in a displaced and rotated body frame.

    With ``xi_new = Ad xi_old`` (:func:`frame_velocity_map`) the energy is invariant, so
    ``I_new = Ad^{-T} I_old Ad^{-1}``.

    Parameters
    ----------
    tensor
        Tensor in the old frame.
    origin
        New origin, in old-frame coordinates.
    angle
        Angle from the old first axis to the new one, counter-clockwise.
    """
    inv = np.linalg.inv(frame_velocity_map(origin, angle))
    out = inv.T @ np.asarray(tensor, dtype=float) @ inv
    return 0.5 * (out + out.T)
