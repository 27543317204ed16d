"""Analysis of the reduced system and of the motion on the plane (paper, sections 3 and 4)."""
