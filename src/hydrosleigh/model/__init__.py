"""Bodies, added masses, circulation constants and the assembled sleigh."""

from hydrosleigh.model.circulation import change_of_frame_circulation
from hydrosleigh.model.inertia import (
    body_inertia,
    change_of_frame,
    ellipse_added_inertia,
    frame_velocity_map,
    uniform_ellipse_mass_properties,
)
from hydrosleigh.model.sleigh import Sleigh

__all__ = [
    "Sleigh",
    "body_inertia",
    "change_of_frame",
    "change_of_frame_circulation",
    "ellipse_added_inertia",
    "frame_velocity_map",
    "uniform_ellipse_mass_properties",
]
