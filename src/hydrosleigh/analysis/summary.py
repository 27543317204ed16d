"""Everything the paper derives for one sleigh and one initial state, as one record."""

from __future__ import annotations

from hydrosleigh.analysis.energies import Regime, state_energy
from hydrosleigh.analysis.exact import reduced_state
from hydrosleigh.analysis.planar import limit_circles, monodromy
from hydrosleigh.analysis.regions import region
from hydrosleigh.integrate.state import State
from hydrosleigh.model.sleigh import Sleigh

__all__ = ["KEYS", "analyze"]

KEYS = (
    "D", "E", "h", "h0", "h1", "h2", "regime", "region", "boundary", "period", "delta_theta",
    "delta_x", "delta_y", "planar_motion", "rotation", "r_plus", "r_minus",
    "centre_distance", "same_direction", "cusps",
)  # fmt: skip


def analyze(sleigh: Sleigh, initial: State | tuple) -> dict:
    """Critical energies, regime, region, monodromy or limit circles of ``initial``.

    Keys that do not apply to the regime are ``None``; infinite values stay ``inf`` (the
    CLI writes them as JSON ``null``).
    """
    st = reduced_state(initial)
    reg = region(sleigh, st)
    out = dict.fromkeys(KEYS)
    out.update(D=sleigh.D, E=sleigh.E, h0=sleigh.h0, h1=sleigh.h1, h2=sleigh.h2)
    out.update(
        h=state_energy(sleigh, st.omega, st.v1), regime=reg.regime.value, region=reg.label,
        boundary=reg.boundary, same_direction=reg.same_direction, cusps=reg.cusps,
    )  # fmt: skip
    if reg.boundary == "equilibrium":  # a relative equilibrium: a circle, or a straight line
        straight = st.omega == 0.0 and st.v1 != 0.0
        out.update(
            r_plus=reg.r_plus, r_minus=reg.r_minus, centre_distance=None if straight else 0.0,
            planar_motion="unbounded" if straight else "periodic",
        )  # fmt: skip
    elif reg.regime is Regime.SUBCRITICAL:
        out.update(_subcritical(sleigh, st))
    else:
        lc = limit_circles(sleigh, st)
        out.update(r_plus=lc.r_plus, r_minus=lc.r_minus, centre_distance=lc.distance)
    return out


def _subcritical(sleigh: Sleigh, st: State) -> dict:
    m = monodromy(sleigh, st)
    return {
        "period": m.period,
        "delta_theta": m.delta_theta,
        "delta_x": m.delta_x,
        "delta_y": m.delta_y,
        "planar_motion": m.motion.value,
        "rotation": None if m.rotation is None else str(m.rotation),
        "centre_distance": None,
        "r_plus": None,
        "r_minus": None,
    }
