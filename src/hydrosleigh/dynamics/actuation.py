"""Actuation and dissipation: further terms of the reduced system
(E:Working_Hydro_Sleigh_Equations).

A balanced rotor of inertia ``J_r`` turns on the body by an angle ``phi`` relative to it; the
sleigh's tensor holds the rotor locked (its ``J`` includes ``J_r``), so the kinetic energy is
``T = H + J_r omega phi' + J_r phi'^2 / 2`` and the rotor acts on the body only through
``phi''``. With the drag torque ``Q_omega`` and the force ``Q_v`` along the fin (drag and
thrust ``F``), the reduced equations are

.. math:: \\begin{pmatrix} J & -L_2 \\\\ -L_2 & M \\end{pmatrix}
          \\begin{pmatrix} \\dot\\omega \\\\ \\dot v_1 \\end{pmatrix} =
          \\begin{pmatrix} -s v_1 - J_r \\ddot\\phi + Q_\\omega \\\\ s\\omega + Q_v
          \\end{pmatrix}, \\qquad s = L_1\\omega + Z v_1 + \\rho\\alpha,

the fin's constraint ``v2 = 0`` kept exactly, and the energy balance is
``dT/dt = tau phi' + F v1 - P_d`` with the motor torque ``tau = J_r (omega' + phi'') +
c_rotor phi'`` and the dissipated power ``P_d = -Q_omega omega - (Q_v - F) v1 +
c_rotor phi'^2 >= 0`` (``c_rotor``: the bearing, :class:`Drag`).

The state of :func:`actuated_rhs` is ``(omega, v1, theta, x, y, psi, psi', z, W, Q)``:
the sleigh's, the part ``psi`` of the rotor's angle that a feedback law drives, the
integral ``z`` of the heading error (PI), and the actuator's work ``W`` and the dissipated
energy ``Q`` as quadratures.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from hydrosleigh import _validate as check

__all__ = [
    "FEEDBACK_LAWS",
    "LAWS",
    "STATE",
    "Actuation",
    "Drag",
    "MovingMass",
    "actuated_jacobian",
    "actuated_rhs",
    "heading_error",
    "read_samples",
    "rotor_energy",
    "rotor_law",
    "rotor_torque",
]

LAWS = ("none", "sine", "square", "samples", "feedback-heading", "waypoints")
"""Rotor laws by name; a callable ``law(t) -> (phi, phi', phi'')`` is a law of time too."""
FEEDBACK_LAWS = ("feedback-heading", "waypoints")
STATE = ("omega", "v1", "theta", "x", "y", "psi", "psi_rate", "z", "work", "dissipated")
"""The entries of the state of :func:`actuated_rhs`."""


def _nonnegative(name: str, value) -> float:
    value = check.real(name, value)
    if value < 0.0:
        raise ValueError(f"{name} must be >= 0, got {value}")
    return value


@dataclass(frozen=True)
class Drag:
    """Viscous drag in the directions the fin allows, and the rotor's bearing friction.

    The torque is ``-(c_omega omega + c_omega2 omega |omega|)`` and the force along the fin
    ``-(c_v v1 + c_v2 v1 |v1|)``: ``c_v2`` is the quadratic coefficient in ``v1``, as
    ``c_omega2`` is in ``omega``, not a drag on ``v2``. Nothing damps the sideways velocity
    ``v2``: the fin holds it at 0, but the free body among vortices (``"chaplygin-lamb"``)
    slides sideways without drag. The bearing's torque ``-c_rotor phi'`` on the rotor (its
    reaction on the body: internal, the motion is unchanged) is the motor's to overcome: it
    costs ``c_rotor phi'^2``. Every coefficient is ``>= 0``.
    """

    c_omega: float = 0.0
    c_v: float = 0.0
    c_omega2: float = 0.0
    c_v2: float = 0.0
    c_rotor: float = 0.0

    def __post_init__(self) -> None:
        for name in ("c_omega", "c_v", "c_omega2", "c_v2", "c_rotor"):
            object.__setattr__(self, name, _nonnegative(name, getattr(self, name)))

    def torque(self, omega):
        """The drag torque on the body."""
        return -(self.c_omega + self.c_omega2 * abs(omega)) * omega

    def force(self, v1):
        """The drag force along the fin."""
        return -(self.c_v + self.c_v2 * abs(v1)) * v1

    def power(self, omega, v1, rotor_rate=0.0):
        """The dissipated power ``-(torque omega + force v1) + c_rotor phi'^2 >= 0``."""
        bearing = self.c_rotor * rotor_rate * rotor_rate
        return bearing - (self.torque(omega) * omega + self.force(v1) * v1)


@dataclass(frozen=True)
class MovingMass:
    """A point mass moved inside the body along ``centre + stroke sin(2 pi f t + phase)``
    (fin frame). The sleigh's tensor is the body's without it.

    Parameters
    ----------
    mass
        ``>= 0``.
    centre, stroke
        Points ``(a, b)`` of the fin frame.
    frequency
        ``f > 0``.
    phase
        Radians.
    """

    mass: float
    centre: tuple[float, float] = (0.0, 0.0)
    stroke: tuple[float, float] = (0.0, 0.0)
    frequency: float = 1.0
    phase: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", _nonnegative("mass", self.mass))
        for name in ("centre", "stroke"):
            object.__setattr__(self, name, check.point(name, getattr(self, name), "(a, b)"))
        object.__setattr__(self, "frequency", check.positive("frequency", self.frequency))
        object.__setattr__(self, "phase", check.real("phase", self.phase))

    def path(self, t):
        """``(a, b, a', b', a'', b'')`` at ``t``."""
        w = 2.0 * math.pi * self.frequency
        arg = w * t + self.phase
        trig = (math.sin, math.cos) if isinstance(t, float) else (np.sin, np.cos)
        sin, cos = trig[0](arg), trig[1](arg)
        (a0, b0), (da, db) = self.centre, self.stroke
        return (a0 + da * sin, b0 + db * sin, da * w * cos, db * w * cos,
                -da * w * w * sin, -db * w * w * sin)  # fmt: skip


@dataclass(frozen=True)
class Actuation:
    """A rotor driven by a law of time or of the state, and a thrust along the fin.

    Parameters
    ----------
    rotor_inertia
        ``J_r >= 0``, part of the sleigh's ``J`` (the tensor is that of the body with its rotor
        locked); :func:`~hydrosleigh.integrate.simulate` checks ``J_r <= D/M``.
    law
        The rotor's angle ``phi`` relative to the body: ``"none"`` (locked), ``"sine"``
        (``bias + amplitude (sin(2 pi f t) + skew cos(4 pi f t))``), ``"square"``
        (``bias + amplitude tanh(k sin 2 pi f t)/tanh k``, ``k = sharpness``), ``"samples"``
        (the trigonometric interpolant of evenly spaced ``samples``), ``"feedback-heading"``,
        ``"waypoints"`` or a callable ``law(t) -> (phi, phi', phi'')``.
    amplitude, frequency, bias
        Of the periodic laws; for the feedback laws, an optional sine carrier (the gait).
        The rotor is balanced, so ``bias`` leaves the motion as it is.
    skew
        The second harmonic of the sine law: it breaks the gait's half-period symmetry, and
        so turns the path (:func:`~hydrosleigh.analysis.swimming.steering_gait`).
    sharpness
        ``k > 0`` of the square law.
    samples
        ``(t, phi)`` rows of one period, ``t`` from 0 in equal steps, ``phi`` ending where it
        starts (:func:`read_samples` reads them from a CSV file).
    heading, kp, ki, servo
        Feedback laws: the rotor's angle is the carrier plus ``psi``, whose rate a motor of
        bandwidth ``servo`` drives to ``-(kp e + ki int e dt)`` (``psi'' = servo (command -
        psi')``), ``e`` the heading error ``heading - theta`` wrapped to ``(-pi, pi]``. The
        rotor's rate, not its angle, turns a body with drag: at rest ``J omega + J_r phi'``
        changes by ``-c_omega dtheta`` only, so P leaves an error
        (``e0 / (1 + kp J_r / c_omega)`` for a body that only turns) and PI removes it.
    waypoints, radius
        ``"waypoints"``: the points ``(x, y)`` the contact point steers to in turn; one is
        reached within ``radius``, then the next is the target (the last stays the target).
    thrust
        A constant force ``F`` along the fin.
    moving_mass
        A :class:`MovingMass` inside the body; a periodic rotor law and it share one
        frequency.
    """

    rotor_inertia: float = 0.0
    law: str | Callable = "none"
    amplitude: float = 0.0
    frequency: float | None = None
    bias: float = 0.0
    skew: float = 0.0
    sharpness: float = 5.0
    samples: np.ndarray | None = None
    heading: float = 0.0
    kp: float = 0.0
    ki: float = 0.0
    servo: float = 20.0
    waypoints: np.ndarray | None = None
    radius: float = 0.1
    thrust: float = 0.0
    moving_mass: MovingMass | None = None
    _fourier: object = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "rotor_inertia", _nonnegative("rotor_inertia", self.rotor_inertia))
        law = self.law
        if isinstance(law, str):
            if law not in LAWS:
                raise ValueError(f"law must be one of {LAWS} or a callable, got {law!r}")
        elif not callable(law):
            raise TypeError(
                f"law must be a name in {LAWS} or a callable law(t) -> (phi, phi', phi''), "
                f"got {type(law).__name__} {law!r}"
            )
        for name in ("amplitude", "bias", "skew", "heading", "thrust"):
            set_(self, name, check.real(name, getattr(self, name)))
        for name in ("kp", "ki"):
            set_(self, name, _nonnegative(name, getattr(self, name)))
        set_(self, "sharpness", check.positive("sharpness", self.sharpness))
        set_(self, "servo", check.positive("servo", self.servo))
        set_(self, "radius", check.positive("radius", self.radius))
        periodic = law in ("sine", "square") or (law in FEEDBACK_LAWS and self.amplitude != 0.0)
        if self.frequency is not None or periodic:
            if self.frequency is None:
                raise ValueError(f"frequency must be given (> 0) for the law {law!r}")
            freq = check.real("frequency", self.frequency)
            if freq <= 0.0:
                raise ValueError(f"frequency must be > 0 for the periodic law {law!r}, got {freq}")
            set_(self, "frequency", freq)
        if law == "samples":
            set_(self, "_fourier", _Fourier(self.samples))
        elif self.samples is not None:
            raise ValueError(f"samples are used by law 'samples' only, not by {law!r}")
        if law == "waypoints":
            points = check.reals("waypoints", [] if self.waypoints is None else self.waypoints)
            if points.ndim != 2 or points.shape[1] != 2 or len(points) == 0:
                raise ValueError(f"waypoints must be a list of points (x, y), got shape "
                                 f"{points.shape}")  # fmt: skip
            if not np.all(np.isfinite(points)):
                raise ValueError("waypoints must be finite")
            points.setflags(write=False)
            set_(self, "waypoints", points)
        elif self.waypoints is not None:
            raise ValueError(f"waypoints are used by law 'waypoints' only, not by {law!r}")
        if callable(law):
            _check_callable(law)
        mover = self.moving_mass
        if mover is not None:
            if not isinstance(mover, MovingMass):
                raise TypeError(f"moving_mass must be a MovingMass or None, got "
                                f"{type(mover).__name__}")  # fmt: skip
            rotor = None if law == "none" else self.period
            if rotor is not None and abs(rotor * mover.frequency - 1.0) > 1e-12:
                raise ValueError(f"moving_mass.frequency={mover.frequency} must be the rotor "
                                 f"law's, {1.0 / rotor}")  # fmt: skip

    @property
    def feedback(self) -> bool:
        """Whether the law depends on the state (a heading controller)."""
        return self.law in FEEDBACK_LAWS

    @property
    def period(self) -> float | None:
        """The period of a law of time (``None`` if it has none, or depends on the state)."""
        if self.law == "samples":
            return self._fourier.period
        if self.feedback:
            return None
        if self.frequency is None:
            mover = self.moving_mass
            return None if mover is None or self.law != "none" else 1.0 / mover.frequency
        return 1.0 / self.frequency

    def time_law(self, t):
        """``(phi, phi', phi'')`` of the law of time (the carrier of a feedback law)."""
        law, a = self.law, self.amplitude
        scalar = isinstance(t, float)
        zero = 0.0 if scalar else 0.0 * np.asarray(t, dtype=float)
        if callable(law):
            phi, rate, acc = law(t)
            return phi + zero, rate + zero, acc + zero
        if law == "samples":
            return self._fourier(t)
        if law == "none" or (self.feedback and a == 0.0):
            return self.bias + zero, zero, zero
        w = 2.0 * math.pi * self.frequency
        sin, cos = (math.sin(w * t), math.cos(w * t)) if scalar else (np.sin(w * t), np.cos(w * t))
        if law == "square":
            k = self.sharpness
            u = k * sin
            sech2 = 1.0 / np.cosh(u) ** 2
            c = a / math.tanh(k)
            return (self.bias + c * np.tanh(u), c * k * w * cos * sech2,
                    c * k * w * w * sech2 * (-sin - 2.0 * k * cos * cos * np.tanh(u)))  # fmt: skip
        if self.skew == 0.0:
            return self.bias + a * sin, a * w * cos, -a * w * w * sin
        k = self.skew  # cos 2wt = 1 - 2 sin^2, sin 2wt = 2 sin cos
        return (self.bias + a * (sin + k * (1.0 - 2.0 * sin * sin)),
                a * w * (cos - 4.0 * k * sin * cos),
                -a * w * w * (sin + 4.0 * k * (1.0 - 2.0 * sin * sin)))  # fmt: skip


def _moved(t, J, M, L1, L2, actuation: Actuation):
    """The sleigh's ``J, M, L1, L2`` with the moving mass at its place at ``t``, and the
    mass, its place ``(a, b)``, velocity and acceleration (zeros without one)."""
    mover = actuation.moving_mass
    if mover is None or mover.mass == 0.0:
        return J, M, L1, L2, 0.0, (0.0,) * 6
    m = mover.mass
    path = mover.path(t)
    a, b = path[0], path[1]
    return J + m * (a * a + b * b), M + m, L1 + m * a, L2 + m * b, m, path


def actuated_rhs(t, y, J, M, L1, L2, Z, rho_alpha, actuation: Actuation, drag: Drag,
                 target=None):  # fmt: skip
    """Right-hand side of the actuated, dissipative reduced system (state :data:`STATE`).

    ``target`` is the waypoint ``(x, y)`` a ``"waypoints"`` law steers to. Trailing axes of
    ``y`` are broadcast.
    """
    omega, v1, theta, psi_rate = y[0], y[1], y[2], y[6]
    zero = 0.0 * omega
    rotor_rate, acc, psi_acc, e = rotor_law(t, y[2:5], psi_rate, y[7], actuation, target)
    jr = actuation.rotor_inertia
    J, M, L1, L2, m, (a, b, da, db, dda, ddb) = _moved(t, J, M, L1, L2, actuation)
    s = L1 * omega + Z * v1 + m * db + rho_alpha
    r1 = (drag.torque(omega) - jr * acc - v1 * s
          - m * (2.0 * (a * da + b * db) * omega - db * v1 + a * ddb - b * dda))  # fmt: skip
    r2 = drag.force(v1) + actuation.thrust + omega * s + m * (db * omega - dda)
    D = J * M - L2 * L2
    d_omega = (M * r1 + L2 * r2) / D
    d_v1 = (L2 * r1 + J * r2) / D
    torque = rotor_torque(d_omega, acc, rotor_rate, actuation, drag)
    power = torque * rotor_rate + actuation.thrust * v1
    if m:  # the force that moves the mass, m (d/dt v_p + omega x v_p), times its velocity
        px, py = v1 - omega * b + da, omega * a + db
        fx = m * (d_v1 - d_omega * b - omega * db + dda - omega * py)
        fy = m * (d_omega * a + omega * da + ddb + omega * px)
        power = power + fx * da + fy * db
    return np.array([d_omega, d_v1, omega, v1 * np.cos(theta), v1 * np.sin(theta),
                     psi_rate + zero, psi_acc + zero, e + zero, power + zero,
                     drag.power(omega, v1, rotor_rate)])  # fmt: skip


def rotor_law(t: float | np.ndarray, pose, psi_rate: float | np.ndarray,
              z: float | np.ndarray, actuation: Actuation,
              target: tuple[float, float] | None = None) -> tuple:  # fmt: skip
    """``(phi', phi'', psi'', e)``: the rotor's rate and acceleration, the servo's part
    ``psi''`` of it and the heading error ``e`` (0 for a law of time), at the sleigh's
    ``pose = (theta, x, y)`` and the controller's states ``psi'``, ``z`` (:data:`STATE`)."""
    _, rate, acc = actuation.time_law(t)
    e = psi_acc = 0.0 * psi_rate
    if actuation.feedback:
        e = heading_error(actuation, pose[0], pose[1], pose[2], target)
        command = -(actuation.kp * e + actuation.ki * z)
        psi_acc = actuation.servo * (command - psi_rate)
    return rate + psi_rate, acc + psi_acc, psi_acc, e


def rotor_torque(d_omega, acc, rate, actuation: Actuation, drag: Drag):
    """The motor's torque ``tau = J_r (omega' + phi'') + c_rotor phi'`` at the body's
    ``omega' = d_omega`` and the rotor's ``phi'' = acc``, ``phi' = rate``."""
    return actuation.rotor_inertia * (d_omega + acc) + drag.c_rotor * rate


def rotor_energy(omega, rate, actuation: Actuation):
    """The rotor's share ``J_r phi' (omega + phi' / 2)`` of the kinetic energy ``T``."""
    return actuation.rotor_inertia * rate * (omega + 0.5 * rate)


def actuated_jacobian(t, y, J, M, L1, L2, Z, rho_alpha, actuation: Actuation, drag: Drag):
    """The 2x2 Jacobian of ``(omega', v1')`` of :func:`actuated_rhs` in ``(omega, v1)``, for
    a law of time (a feedback law adds the rotor's states)."""
    omega, v1 = y[0], y[1]
    J, M, L1, L2, m, (a, b, da, db, _, _) = _moved(t, J, M, L1, L2, actuation)
    s = L1 * omega + Z * v1 + m * db + rho_alpha
    dr1 = (-v1 * L1 - (drag.c_omega + 2.0 * drag.c_omega2 * abs(omega))
           - 2.0 * m * (a * da + b * db), -s - v1 * Z + m * db)  # fmt: skip
    dr2 = (s + omega * L1 + m * db, omega * Z - (drag.c_v + 2.0 * drag.c_v2 * abs(v1)))
    D = J * M - L2 * L2
    return np.array([[M * dr1[0] + L2 * dr2[0], M * dr1[1] + L2 * dr2[1]],
                     [L2 * dr1[0] + J * dr2[0], L2 * dr1[1] + J * dr2[1]]]) / D  # fmt: skip


def heading_error(actuation: Actuation, theta, x, y, target=None):
    """``heading - theta`` (or the bearing of ``target`` minus ``theta``) in ``(-pi, pi]``."""
    if target is None:
        reference = actuation.heading
    else:
        reference = np.arctan2(target[1] - y, target[0] - x)
    d = reference - theta
    return np.arctan2(np.sin(d), np.cos(d))


def read_samples(path) -> np.ndarray:
    """``(t, phi)`` rows from a CSV file of two columns (a header line is skipped)."""
    try:
        rows = np.loadtxt(path, delimiter=",", ndmin=2, comments="#")
    except ValueError:
        rows = np.loadtxt(path, delimiter=",", ndmin=2, comments="#", skiprows=1)
    return rows


class _Fourier:
    """The trigonometric interpolant of evenly spaced samples of one period: smooth, with
    exact derivatives (a spline's ``phi''`` has kinks, which cost the solver its steps)."""

    def __init__(self, samples) -> None:
        if samples is None:
            raise ValueError("samples must be given for law 'samples': rows (t, phi) of one "
                             "period")  # fmt: skip
        rows = check.reals("samples", samples)
        if rows.ndim != 2 or rows.shape[1] != 2 or len(rows) < 4:
            raise ValueError(f"samples must be at least 4 rows (t, phi), got shape {rows.shape}")
        if not np.all(np.isfinite(rows)):
            raise ValueError("samples must be finite")
        t, phi = rows.T
        self.period = float(t[-1])
        steps = np.diff(t)
        if t[0] != 0.0 or np.any(steps <= 0.0) or np.ptp(steps) > 1e-9 * self.period:
            raise ValueError("samples: t must start at 0 and increase in equal steps")
        if abs(phi[-1] - phi[0]) > 1e-12 * max(1.0, float(np.max(np.abs(phi)))):
            raise ValueError(f"samples: phi must end where it starts (one period), got "
                             f"{phi[0]} and {phi[-1]}")  # fmt: skip
        n = len(phi) - 1
        c = np.fft.rfft(phi[:-1]) / n
        weights = np.full(c.size, 2.0)
        weights[0] = 1.0
        if n % 2 == 0:
            weights[-1] = 1.0
        self.c = c * weights
        self.k = np.arange(c.size) * (2.0 * math.pi / self.period)

    def __call__(self, t):
        """``(phi, phi', phi'')`` at ``t``."""
        t = np.asarray(t, dtype=float)
        e = np.exp(1j * np.multiply.outer(t, self.k))
        ck = self.c * 1j * self.k
        return (e @ self.c).real, (e @ ck).real, (e @ (ck * 1j * self.k)).real


def _check_callable(law) -> None:
    try:
        values = tuple(float(v) for v in law(0.0))
    except (TypeError, ValueError) as exc:
        raise TypeError(f"law must be a callable law(t) -> (phi, phi', phi''); law(0.0) "
                        f"failed: {exc}") from None  # fmt: skip
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise TypeError(f"law must be a callable law(t) -> (phi, phi', phi'') of finite "
                        f"numbers; law(0.0) gave {values}")  # fmt: skip
