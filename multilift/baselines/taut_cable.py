"""Taut-cable model of a load carried by N MAVs (Sun et al. 2025 style), in CasADi symbols.

The load is a rigid body (nominal mass plus half of every cable, nominal inertia about its
centre of mass), each cable a massless rigid link of length L that is always taut, every MAV a
point at the cable's far end (mass plus the other half of its cable). All vectors world frame
unless named body.

State x [13 + 7 N]:
    p [3] load centre of mass, v [3] its velocity, q [4] attitude (w, x, y, z; world from
    load), w [3] body rate (load frame); per cable i, stacked cable after cable: s_i [3] unit
    direction from its attachment point to its MAV, r_i [3] its angular velocity (r_i . s_i = 0),
    t_i [1] tension (N).
Input u [4 N]: per cable gamma_i [3] angular acceleration (its part along s_i is dropped, so
    r_i stays normal to s_i) and lambda_i [1] tension rate (N/s).

Dynamics (rho_i: attachment point from the centre of mass, load frame; J, m: load):
    p' = v                    v' = sum_i t_i s_i / m - g e_z
    q' = q (x) (0, w) / 2     J w' = sum_i rho_i x (R^T t_i s_i) - w x J w
    s_i' = r_i x s_i          r_i' = gamma_i - (gamma_i . s_i) s_i          t_i' = lambda_i
MAV i follows from the load pose and its cable (the kinematics the NMPC hands to the MAVs):
    p_i = p + R rho_i + L s_i
    a_i = v' + R (w' x rho_i + w x (w x rho_i)) + L (r_i' x s_i + r_i x (r_i x s_i))
    f_i = m_i (a_i + g e_z) + t_i s_i        (the thrust MAV i must produce)
"""

import dataclasses

import casadi as ca
import numpy as np

from multilift import constants as c
from multilift.baselines.geometric import LoadModel
from multilift.sim.team import TeamConfig

LOAD_STATES, CABLE_STATES, CABLE_INPUTS = 13, 7, 4


def quat_to_mat(q):
    """Rotation matrix (3x3 CasADi) of a quaternion (w, x, y, z), normalised first."""
    w, x, y, z = ca.vertsplit(q / ca.norm_2(q))
    return ca.vertcat(
        ca.horzcat(1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
        ca.horzcat(2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
        ca.horzcat(2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)),
    )


def _quat_rate(q, w_body):
    """q' = q (x) (0, w_body) / 2."""
    qw, qx, qy, qz = ca.vertsplit(q)
    wx, wy, wz = ca.vertsplit(w_body)
    return 0.5 * ca.vertcat(-qx * wx - qy * wy - qz * wz, qw * wx + qy * wz - qz * wy,
                            qw * wy - qx * wz + qz * wx, qw * wz + qx * wy - qy * wx)


@dataclasses.dataclass(frozen=True)
class TautCableModel:
    """The model of the module docstring for one team; methods map CasADi vectors."""

    load: LoadModel
    mav_mass_kg: float  # MAV plus half its cable

    @classmethod
    def from_team(cls, team: TeamConfig) -> "TautCableModel":
        """The nominal model of a team config."""
        return cls(LoadModel.from_team(team), team.mav_mass_kg + team.cable_mass_kg / 2)

    @property
    def num_cables(self) -> int:
        return self.load.attachments_m.shape[0]

    @property
    def nx(self) -> int:
        return LOAD_STATES + CABLE_STATES * self.num_cables

    @property
    def nu(self) -> int:
        return CABLE_INPUTS * self.num_cables

    @property
    def lever_arms_m(self) -> np.ndarray:
        """[N, 3] attachment points from the centre of mass, load frame."""
        return self.load.attachments_m - self.load.com_m

    def hover_state(self, com_pos) -> np.ndarray:
        """x [nx] of the nominal quasi-static hover with the load level at `com_pos` [3]."""
        forces = self.load.hover_forces_n
        tensions = np.linalg.norm(forces, axis=-1)
        cables = [np.concatenate([f / t, np.zeros(3), [t]]) for f, t in zip(forces, tensions,
                                                                            strict=True)]
        return np.concatenate([com_pos, np.zeros(3), [1.0, 0, 0, 0], np.zeros(3), *cables])

    def split(self, x):
        """(p, v, q, w, [s_i], [r_i], [t_i]) of a state vector."""
        p, v, q, w = x[0:3], x[3:6], x[6:10], x[10:13]
        cab = [x[LOAD_STATES + CABLE_STATES * i:LOAD_STATES + CABLE_STATES * (i + 1)]
               for i in range(self.num_cables)]
        return p, v, q, w, [k[0:3] for k in cab], [k[3:6] for k in cab], [k[6] for k in cab]

    def _accelerations(self, x, u):
        """(v', w' body, [r_i'], [t_i'], R) of state x and input u."""
        _, _, q, w, s, r, t = self.split(x)
        rot = quat_to_mat(q)
        force = sum(t_i * s_i for t_i, s_i in zip(t, s, strict=True))
        acc = force / self.load.mass_kg - ca.DM([0.0, 0.0, c.GRAVITY_M_S2])
        inertia = ca.DM(np.diag(self.load.inertia_kg_m2))
        moment = sum(ca.cross(ca.DM(rho), rot.T @ (t_i * s_i))
                     for rho, t_i, s_i in zip(self.lever_arms_m, t, s, strict=True))
        ang_acc = ca.solve(inertia, moment - ca.cross(w, inertia @ w))
        gam = [u[CABLE_INPUTS * i:CABLE_INPUTS * i + 3] for i in range(self.num_cables)]
        cable_acc = [g - ca.dot(g, s_i) * s_i for g, s_i in zip(gam, s, strict=True)]
        rates = [u[CABLE_INPUTS * i + 3] for i in range(self.num_cables)]
        return acc, ang_acc, cable_acc, rates, rot

    def dynamics(self, x, u):
        """x' [nx]."""
        _, v, q, w, s, r, _ = self.split(x)
        acc, ang_acc, cable_acc, rates, _ = self._accelerations(x, u)
        cables = [ca.vertcat(ca.cross(r_i, s_i), a_i, l_i)
                  for s_i, r_i, a_i, l_i in zip(s, r, cable_acc, rates, strict=True)]
        return ca.vertcat(v, acc, _quat_rate(q, w), ang_acc, *cables)

    def mav_positions(self, x):
        """[p_i] (3-vectors) of the MAVs."""
        p, _, q, _, s, _, _ = self.split(x)
        rot, length = quat_to_mat(q), self.load.cable_length_m
        return [p + rot @ ca.DM(rho) + length * s_i
                for rho, s_i in zip(self.lever_arms_m, s, strict=True)]

    def mav_velocities(self, x):
        """[v_i] (3-vectors) of the MAVs."""
        _, v, q, w, s, r, _ = self.split(x)
        rot, length = quat_to_mat(q), self.load.cable_length_m
        return [v + rot @ ca.cross(w, ca.DM(rho)) + length * ca.cross(r_i, s_i)
                for rho, s_i, r_i in zip(self.lever_arms_m, s, r, strict=True)]

    def mav_accelerations(self, x, u):
        """[a_i] (3-vectors): the acceleration each MAV must follow."""
        _, _, _, w, s, r, _ = self.split(x)
        acc, ang_acc, cable_acc, _, rot = self._accelerations(x, u)
        length = self.load.cable_length_m
        out = []
        for rho, s_i, r_i, a_i in zip(self.lever_arms_m, s, r, cable_acc, strict=True):
            rho = ca.DM(rho)
            point = rot @ (ca.cross(ang_acc, rho) + ca.cross(w, ca.cross(w, rho)))
            out.append(acc + point + length * (ca.cross(a_i, s_i)
                                               + ca.cross(r_i, ca.cross(r_i, s_i))))
        return out

    def mav_thrusts(self, x, u):
        """[f_i] (3-vectors, N): the thrust each MAV needs for its acceleration and cable."""
        _, _, _, _, s, _, t = self.split(x)
        up = ca.DM([0.0, 0.0, c.GRAVITY_M_S2])
        return [self.mav_mass_kg * (a_i + up) + t_i * s_i
                for a_i, s_i, t_i in zip(self.mav_accelerations(x, u), s, t, strict=True)]

    def rk4(self, x, u, h: float):
        """One classical Runge-Kutta step of length h (s), input held."""
        k1 = self.dynamics(x, u)
        k2 = self.dynamics(x + h / 2 * k1, u)
        k3 = self.dynamics(x + h / 2 * k2, u)
        k4 = self.dynamics(x + h * k3, u)
        return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    def functions(self) -> dict[str, ca.Function]:
        """Numeric CasADi functions of (x, u): dynamics, one RK4 step of (x, u, h), MAV
        positions/velocities/accelerations and thrusts ([3, N] matrices, column i = MAV i)."""
        x, u, h = ca.SX.sym("x", self.nx), ca.SX.sym("u", self.nu), ca.SX.sym("h")
        return {
            "dynamics": ca.Function("dynamics", [x, u], [self.dynamics(x, u)]),
            "rk4": ca.Function("rk4", [x, u, h], [self.rk4(x, u, h)]),
            "mav_pos": ca.Function("mav_pos", [x], [ca.horzcat(*self.mav_positions(x))]),
            "mav_vel": ca.Function("mav_vel", [x], [ca.horzcat(*self.mav_velocities(x))]),
            "mav_acc": ca.Function("mav_acc", [x, u],
                                   [ca.horzcat(*self.mav_accelerations(x, u))]),
            "mav_thrust": ca.Function("mav_thrust", [x, u], [ca.horzcat(*self.mav_thrusts(x, u))]),
        }
