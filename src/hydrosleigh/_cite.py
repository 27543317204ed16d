"""BibTeX for the paper the package implements and for the package itself."""

from __future__ import annotations

PAPER = """@article{FedorovGarciaNaranjoVankerschaver2013,
  author  = {Fedorov, Yuri N. and Garc{\\'\\i}a-Naranjo, Luis C. and Vankerschaver, Joris},
  title   = {The motion of the {2D} hydrodynamic {C}haplygin sleigh in the presence of circulation},
  journal = {Discrete and Continuous Dynamical Systems},
  volume  = {33},
  number  = {9},
  pages   = {4017--4040},
  year    = {2013},
  doi     = {10.3934/dcds.2013.33.4017},
  eprint  = {1201.5054},
  archivePrefix = {arXiv}
}"""

PACKAGE = """@software{hydrosleigh,
  title   = {hydrosleigh: the hydrodynamic {C}haplygin sleigh with circulation},
  author  = {{hydrosleigh developers}},
  version = {0.1.0},
  year    = {2026}
}"""


def cite() -> str:
    """BibTeX entries for the paper (DCDS 33(9), 2013) and for this package."""
    return PAPER + "\n\n" + PACKAGE + "\n"
