"""The assembled sleigh: total inertia tensor, fluid density and circulation constants."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hydrosleigh import _validate as check
from hydrosleigh.flow import PotentialFlow
from hydrosleigh.model.body import Body, fluid_coefficients
from hydrosleigh.se2 import change_of_frame, change_of_frame_circulation, rotation
from hydrosleigh.shapes import Ellipse

__all__ = ["Sleigh"]

EPS = float(np.finfo(float).eps)


@dataclass(frozen=True)
class Sleigh:
    """A hydrodynamic Chaplygin sleigh with circulation, in the fin frame.

    The body frame has its origin at the contact point of the fin and its first axis along
    the fin, so the constraint is ``v2 = 0``. The total inertia tensor is

    .. math:: \\mathbb I = \\begin{pmatrix} J & -L_2 & L_1\\\\ -L_2 & M & Z\\\\ L_1 & Z & N
              \\end{pmatrix}

    Parameters
    ----------
    J, M, L1, L2, Z
        Entries of the tensor that the reduced system (E:Working_Hydro_Sleigh_Equations) uses.
    rho
        Fluid density, > 0.
    alpha
        Circulation constant ``alpha`` (E:circ_constants).
    N, beta, kappa
        The rest of the tensor, the second circulation constant and the circulation. Only the
        unreduced equations need them; ``None`` leaves them unknown.
    """

    J: float
    M: float
    L1: float
    L2: float
    Z: float
    rho: float
    alpha: float
    N: float | None = None
    beta: float | None = None
    kappa: float | None = None
    tensor: np.ndarray | None = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("J", "M", "L1", "L2", "Z", "alpha"):
            object.__setattr__(self, name, check.real(name, getattr(self, name)))
        object.__setattr__(self, "rho", check.positive("rho", self.rho))
        for name in ("beta", "kappa"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, check.real(name, getattr(self, name)))
        check.spd("[[J, -L2], [-L2, M]]", [[self.J, -self.L2], [-self.L2, self.M]])
        tensor = None
        if self.N is not None:
            object.__setattr__(self, "N", check.real("N", self.N))
            name = "inertia tensor [[J, -L2, L1], [-L2, M, Z], [L1, Z, N]]"
            tensor = check.spd(
                name,
                [
                    [self.J, -self.L2, self.L1],
                    [-self.L2, self.M, self.Z],
                    [self.L1, self.Z, self.N],
                ],
            )
            with np.errstate(over="ignore", invalid="ignore"):
                finite = np.all(np.isfinite(np.linalg.inv(tensor)))
            if not finite:
                raise ValueError(
                    f"J, M, L1, L2, Z, N are too small: the inverse of the {name} "
                    "overflows; rescale the units"
                )
        object.__setattr__(self, "tensor", tensor)
        self._check_representable()

    def _check_representable(self) -> None:
        """Refuse parameters whose ``rho alpha``, ``D``, ``E`` or critical energies (E:h_1h_2)
        overflow, or underflow although they are not 0 (their exact zeros and infinities,
        at ``alpha = 0``, ``Z = 0`` or ``L1 = 0``, are kept)."""
        moving = self.alpha != 0.0
        quantities = [  # (what, value, is it finite and non-zero, the parameters it comes from)
            ("rho alpha", self.rho_alpha, moving, "rho, alpha"),
            ("(rho alpha)^2", self.rho_alpha * self.rho_alpha, moving, "rho, alpha"),
            ("D = J M - L2^2", self.D, True, "J, M, L2"),
            (
                "E = J Z^2 + 2 Z L1 L2 + M L1^2",
                self.E,
                self.Z != 0.0 or self.L1 != 0.0,
                "J, M, L1, L2, Z",
            ),
            (
                "h0 = (rho alpha)^2 D / (2E)",
                self.h0,
                moving and (self.Z != 0.0 or self.L1 != 0.0),
                "rho, alpha, J, M, L1, L2, Z",
            ),
            (
                "h1 = (rho alpha)^2 M / (2 Z^2)",
                self.h1,
                moving and self.Z != 0.0,
                "rho, alpha, M, Z",
            ),
            (
                "h2 = (rho alpha)^2 J / (2 L1^2)",
                self.h2,
                moving and self.L1 != 0.0,
                "rho, alpha, J, L1",
            ),
        ]
        for what, value, regular, names in quantities:
            if not regular or (math.isfinite(value) and abs(value) >= check.TINY):
                continue
            given = ", ".join(f"{n}={getattr(self, n)!r}" for n in names.split(", "))
            size, fate = ("small", "underflows") if math.isfinite(value) else ("large", "overflows")
            raise ValueError(
                f"{names} are too {size}: {what} {fate} ({given}); rescale the units"
                + ("" if size == "large" else " or set the tiny ones to 0")
            )

    # ---- constructors -------------------------------------------------------------------
    @classmethod
    def from_tensor(
        cls,
        tensor,
        *,
        rho: float,
        alpha: float,
        beta: float | None = None,
        kappa: float | None = None,
    ) -> Sleigh:
        """A sleigh from a symmetric positive-definite 3x3 tensor in the fin frame."""
        t = check.spd("tensor", tensor)
        if t.shape != (3, 3):
            raise ValueError(f"tensor must be 3x3, got shape {t.shape}")
        return cls(
            J=t[0, 0], M=t[1, 1], L1=t[0, 2], L2=-t[0, 1], Z=t[1, 2], N=t[2, 2],
            rho=rho, alpha=alpha, beta=beta, kappa=kappa,
        )  # fmt: skip

    @classmethod
    def from_body(
        cls,
        body: Body,
        *,
        rho: float = 1.0,
        kappa: float = 0.0,
        flow: PotentialFlow | None = None,
        nodes: int | None = None,
        tol: float = 1e-10,
    ) -> Sleigh:
        """A body with a fin in a fluid of density ``rho`` with circulation ``kappa``.

        .. math:: \\mathbb I = \\mathbb I_B + \\rho\\,\\mathrm{Ad}^{-T}\\,\\mathbb I_F\\,
                  \\mathrm{Ad}^{-1}, \\qquad (\\alpha, \\beta)^T = \\kappa\\, R(-\\upsilon)
                  \\big((r, s)^T - c\\big)

        with ``I_B`` the body's tensor in the fin frame (E:Inertia_Matrices_2D), ``I_F`` the
        added inertia (per unit density) in the shape frame, ``c`` the centre of circulation
        and ``(r, s)``, ``upsilon`` the fin's contact point and angle (errata E2, E5, E6).

        Parameters
        ----------
        body
            The body, its mass properties and its fin (:class:`~hydrosleigh.model.Body`).
        rho, kappa
            Fluid density and circulation.
        flow
            A solved :class:`hydrosleigh.flow.PotentialFlow` of ``body.shape`` to use; by
            default an ellipse uses the closed form (E:Added_Inertia_Ellipse, errata E27) and
            any other shape is solved with ``nodes`` and ``tol``.
        nodes, tol
            Resolution of the flow solver (see :class:`~hydrosleigh.flow.PotentialFlow`):
            ``tol`` bounds its self-convergence estimate, the change between ``N/2`` and
            ``N`` nodes; the ``N``-node result it returns is more accurate still (spectrally so
            on smooth bodies, by about two orders on a NACA section).
        """
        if not isinstance(body, Body):
            raise TypeError(f"body must be a hydrosleigh.model.Body, got {type(body).__name__}")
        rho = check.positive("rho", rho)
        kappa = check.real("kappa", kappa)
        added, centre = fluid_coefficients(body.shape, nodes=nodes, tol=tol, flow=flow)
        try:
            with np.errstate(over="ignore", invalid="ignore"):
                own = body.tensor()
                tensor = own + rho * change_of_frame(added, body.contact, body.angle)
                alpha, beta = change_of_frame_circulation(
                    -kappa * centre.real, -kappa * centre.imag, kappa, body.contact, body.angle
                )
            finite = bool(np.all(np.isfinite(tensor))) and math.isfinite(alpha + beta)
        except OverflowError:
            finite = False
        fluid_mass = rho * body.shape.area  # of the fluid the body displaces
        light = {"mass": (body.mass, fluid_mass),
                 "inertia": (body.inertia, fluid_mass * body.shape.size**2)}  # fmt: skip
        for name, (value, scale) in light.items():
            if finite and value < EPS * scale:
                raise ValueError(
                    f"the body's {name}={value!r} is below eps = {EPS:.3g} times the fluid's "
                    f"({scale:.3g}, from rho={rho!r} and the shape): it would be lost in "
                    f"rounding; give {name} >= {EPS * scale:.3g} or rescale the units"
                )
        if not finite or body.mass < check.TINY:
            given = {"mass": body.mass, "inertia": body.inertia, "size": body.shape.size,
                     "centre_of_mass": body.centre_of_mass, "contact": body.contact,
                     "rho": rho, "kappa": kappa}  # fmt: skip
            size, fate = ("large", "overflow") if not finite else ("small", "underflow")
            raise ValueError(
                f"{', '.join(given)} are too {size}: the body's inertia tensor or circulation "
                f"constants {fate} ({', '.join(f'{k}={v!r}' for k, v in given.items())}); "
                "rescale the units"
            )
        try:
            return cls.from_tensor(tensor, rho=rho, alpha=alpha, beta=beta, kappa=kappa)
        except ValueError as exc:
            raise ValueError(
                f"the body's tensor in the fin frame: {exc} (it comes from the body's mass, "
                "inertia and centre_of_mass, the fin's contact and angle, rho and the shape)"
            ) from None

    @classmethod
    def ellipse(
        cls,
        A: float,
        B: float,
        *,
        contact=(0.0, 0.0),
        angle: float = 0.0,
        rho: float = 1.0,
        kappa: float = 0.0,
        density: float | None = None,
        mass: float | None = None,
        inertia: float | None = None,
        centre_of_mass=(0.0, 0.0),
    ) -> Sleigh:
        """An elliptical body with a fin (paper, section 3, Figure 3): :meth:`from_body` of
        an :class:`~hydrosleigh.shapes.Ellipse`, whose added inertia has a closed form.

        Parameters
        ----------
        A, B
            Semi-axes, ``A >= B > 0``.
        contact
            Contact point of the fin ``(r, s)``, in the principal frame of the ellipse
            (origin at the centre, first axis along the major axis).
        angle
            Angle ``upsilon`` from the major axis to the fin, counter-clockwise.
        rho, kappa
            Fluid density and circulation.
        density
            Density of a uniform body; or give ``mass`` and ``inertia`` (about the centre of
            mass) instead.
        centre_of_mass
            Centre of mass in the principal frame, for a body given by ``mass``/``inertia``.

        Notes
        -----
        A fin at an angle or a contact point so close to 0 (below about 1e-150) that ``E`` or
        ``(rho alpha)^2`` underflows is refused, with the parameters named.
        """
        shape = Ellipse(A, B)
        body = Body.from_mass(
            shape,
            density=density,
            mass=mass,
            inertia=inertia,
            centre_of_mass=centre_of_mass,
            contact=contact,
            angle=angle,
        )
        try:
            return cls.from_body(body, rho=rho, kappa=kappa)
        except ValueError as exc:
            if density is None:
                raise
            raise ValueError(f"{exc} (the mass is density * pi A B, density={density!r})") from None

    # ---- derived quantities ---------------------------------------------------------------
    @property
    def rho_alpha(self) -> float:
        """The product ``rho * alpha`` that drives the reduced system."""
        return self.rho * self.alpha

    @property
    def D(self) -> float:
        """``D = J M - L2^2 > 0`` (E:Working_Hydro_Sleigh_Equations)."""
        return self.J * self.M - self.L2 * self.L2

    @property
    def E(self) -> float:
        """``E = J Z^2 + 2 Z L1 L2 + M L1^2``; zero only if ``Z = L1 = 0``."""
        Z, L1 = self.Z, self.L1
        return self.J * (Z * Z) + 2.0 * Z * L1 * self.L2 + self.M * (L1 * L1)

    @property
    def h0(self) -> float:
        """Critical energy ``(rho alpha)^2 D / (2E)``; ``inf`` when ``Z = L1 = 0``."""
        return _ratio(0.5 * self.rho_alpha * self.rho_alpha * self.D, self.E)

    @property
    def h1(self) -> float:
        """Energy of the equilibrium with ``omega = 0`` (E:h_1h_2); ``inf`` when ``Z = 0``."""
        return _ratio(0.5 * self.rho_alpha * self.rho_alpha * self.M, self.Z * self.Z)

    @property
    def h2(self) -> float:
        """Energy of the equilibrium with ``v1 = 0`` (E:h_1h_2); ``inf`` when ``L1 = 0``."""
        return _ratio(0.5 * self.rho_alpha * self.rho_alpha * self.J, self.L1 * self.L1)

    @property
    def reduced_args(self) -> tuple[float, float, float, float, float, float]:
        """``(J, M, L1, L2, Z, rho_alpha)``: the plain floats the reduced kernels take."""
        return (self.J, self.M, self.L1, self.L2, self.Z, self.rho_alpha)

    @property
    def full_args(self) -> tuple[np.ndarray, float, float, float, float]:
        """``(I_inv, rho, kappa, alpha, beta)`` for the unreduced equations of motion."""
        missing = [n for n in ("N", "beta", "kappa") if getattr(self, n) is None]
        if missing:
            raise ValueError(
                f"the unreduced equations need {', '.join(missing)}: give them to the Sleigh"
            )
        return (np.linalg.inv(self.tensor), self.rho, self.kappa, self.alpha, self.beta)

    def restricted_tensor(self) -> np.ndarray:
        """The 2x2 tensor ``I_c = [[J, -L2], [-L2, M]]`` of the energy on ``v2 = 0``."""
        return np.array([[self.J, -self.L2], [-self.L2, self.M]])

    def diagonalizing_rotation(self) -> tuple[np.ndarray, Sleigh]:
        """The rotation ``P`` of the reduction proposition (section 4) and the sleigh it gives.

        ``(omega~, v1~) = P (omega, v1)`` solves the reduced system of the returned sleigh,
        which has ``L2 = 0``, ``J~ M~ = D`` and ``(L1~, Z~) = P (L1, Z)``. ``P`` is the
        rotation closest to the identity that diagonalises ``I_c``.
        """
        ic = self.restricted_tensor()
        phi = 0.5 * math.atan2(2.0 * ic[0, 1], ic[0, 0] - ic[1, 1])
        P = rotation(-phi)
        diag = P @ ic @ P.T
        l1, z = P @ np.array([self.L1, self.Z])
        return P, Sleigh(
            J=diag[0, 0], M=diag[1, 1], L1=l1, L2=0.0, Z=z, rho=self.rho, alpha=self.alpha
        )


def as_sleigh(value, name: str = "sleigh") -> Sleigh:
    """``value`` if it is a :class:`Sleigh`, else a ``TypeError`` naming ``name``."""
    if not isinstance(value, Sleigh):
        raise TypeError(f"{name} must be a hydrosleigh.Sleigh, got {type(value).__name__}")
    return value


def _ratio(num: float, den: float) -> float:
    """``num / den`` with ``x / 0 = inf`` for ``x > 0`` and ``0 / 0 = 0`` (alpha = 0)."""
    if den == 0.0:
        return math.inf if num > 0.0 else 0.0
    return num / den
