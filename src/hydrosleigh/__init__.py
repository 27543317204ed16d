"""hydrosleigh: the hydrodynamic Chaplygin sleigh with circulation.

A planar rigid body in an ideal fluid with circulation ``kappa`` around it and a fin that
forbids sideways motion (Fedorov, Garcia-Naranjo, Vankerschaver, DCDS-A 33(9), 2013).
"""

from hydrosleigh._cite import cite
from hydrosleigh.integrate import EnsembleError, State, Trajectory, ensemble, simulate
from hydrosleigh.model import Sleigh

__version__ = "0.1.0"


def __getattr__(name: str):
    """``load_config``, ``explore`` and ``sweep`` are loaded on first use, so the numerical
    core imports no file I/O, no plotting and no xarray or dask."""
    if name == "load_config":
        from hydrosleigh.io import load_config

        return load_config
    if name == "explore":
        from hydrosleigh.plotting.explore import explore

        return explore
    if name == "sweep":
        import importlib

        return importlib.import_module("hydrosleigh.sweep")
    raise AttributeError(f"module 'hydrosleigh' has no attribute {name!r}")


__all__ = [
    "EnsembleError",
    "Sleigh",
    "State",
    "Trajectory",
    "__version__",
    "cite",
    "ensemble",
    "explore",
    "load_config",
    "simulate",
    "sweep",
]
