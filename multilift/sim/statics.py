"""Quasi-static hover of a team at its nominal pose: cable tensions and MAV thrust vectors."""

import numpy as np

from multilift import constants as c
from multilift.sim.team import TeamConfig


def hover_tensions_n(team: TeamConfig) -> np.ndarray:
    """[N] axial cable tensions (N) holding the load still at the nominal pose.

    Each cable end carries its axial force plus half the cable's weight; the minimum-norm
    solution is taken where more than three cables make the problem under-determined.
    """
    u = team.cable_directions()
    weight = (team.total_load_mass_kg + team.num_mavs * team.cable_mass_kg / 2) * c.GRAVITY_M_S2
    tensions, *_ = np.linalg.lstsq(u.T, np.array([0.0, 0.0, weight]), rcond=None)
    return tensions


def hover_mav_forces_n(team: TeamConfig) -> np.ndarray:
    """[N, 3] thrust force each MAV must produce (world frame, load level) at nominal hover."""
    up = np.array([0.0, 0.0, 1.0])
    own = (team.mav_mass_kg + team.cable_mass_kg / 2) * c.GRAVITY_M_S2
    return hover_tensions_n(team)[:, None] * team.cable_directions() + own * up
