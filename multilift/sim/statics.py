"""Quasi-static hover of a team at its nominal pose: cable tensions and MAV thrust vectors.

Both are affine in the load mass (the tensions carry the load's and half the cables' weight, a
MAV's own weight adds to its thrust), so they take a traced load mass as well as a float: the
env computes the hover of each episode's sampled load inside its jitted reset.
"""

import numpy as np

from multilift import constants as c
from multilift.sim.team import TeamConfig


def hover_tension_shares(team: TeamConfig) -> np.ndarray:
    """[N] axial cable tension per newton of carried weight at the nominal pose (N / N).

    The minimum-norm solution is taken where more than three cables make the problem
    under-determined.
    """
    shares, *_ = np.linalg.lstsq(team.cable_directions().T, np.array([0.0, 0.0, 1.0]),
                                 rcond=None)
    return shares


def hover_tensions_n(team: TeamConfig, load_mass_kg=None) -> np.ndarray:
    """[N] axial cable tensions (N) holding the load still at the nominal pose.

    Each cable end carries its axial force plus half the cable's weight (exact for a single rigid
    rod). `load_mass_kg` (float or traced scalar; default the team's) replaces the rigid load's
    mass; loose items keep theirs.
    """
    load = team.load_mass_kg if load_mass_kg is None else load_mass_kg
    items = team.total_load_mass_kg - team.load_mass_kg
    weight = (load + items + team.num_mavs * team.cable_mass_kg / 2) * c.GRAVITY_M_S2
    return hover_tension_shares(team) * weight


def hover_mav_forces_n(team: TeamConfig, load_mass_kg=None) -> np.ndarray:
    """[N, 3] thrust force each MAV must produce (load frame; world frame for a level load with
    no yaw) at nominal hover; `load_mass_kg` as in `hover_tensions_n`."""
    up = np.array([0.0, 0.0, 1.0])
    own = (team.mav_mass_kg + team.cable_mass_kg / 2) * c.GRAVITY_M_S2
    return hover_tensions_n(team, load_mass_kg)[:, None] * team.cable_directions() + own * up
