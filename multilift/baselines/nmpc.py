"""Centralized NMPC over the taut-cable load-cable-MAV model (CasADi + IPOPT), host side.

Model: `taut_cable.TautCableModel` (load pose and rates, per-cable unit direction, its angular
velocity and tension; inputs per-cable angular acceleration and tension rate), after Sun et al.
2025 (cooperative cable-suspended load transport with a taut-cable model). The MAVs enter
through kinematics: MAV i sits at p + R rho_i + L s_i, so its acceleration follows from the load's
and the cable's; the thrust it needs follows from that acceleration and its cable's tension.

Optimal control problem, every policy step (100 Hz), multiple shooting over K nodes
(`nodes`, spacing h = `horizon_s` / K, one RK4 step per interval, input held per interval):

    min  sum_{k=1..K} h c_k [ w_pos |p_k - R_k c - p_ref,k|^2 + w_att |vec(q_ref^-1 q_k)|^2
                              + w_vel |v_k - v_ref,k|^2 + w_rate |w_k|^2 ]
         + sum_{k=1..K} h [ w_cable_rate sum_i |r_i,k|^2 + w_tension sum_i (t_i,k - t_hover,i)^2
                            + w_separation sum_{i<j} max(0, d_min^2 - |p_i,k - p_j,k|^2)^2
                            + w_cable_angle sum_i max(0, cos(angle_max) - s_i,k . R_k e_z)^2 ]
         + sum_{k=0..K-1} h [ w_ang_acc sum_i |gamma_i,k|^2 + w_tension_rate sum_i lambda_i,k^2 ]
         + w_initial_tension sum_i (t_i,0 - t_i,prev)^2
    s.t. x_{k+1} = RK4(x_k, u_k, h);  x_0 = measured state (tensions excepted, see below);
         T_min <= t_i,k <= T_max;  |f_i(x_k, u_k)| <= max_thrust;  box bounds on v, w, r_i
         (nodes 1..K) and on the inputs.
    c_k = 1, and 1 + terminal_scale at k = K; p is the centre of mass, c its offset from the
    load origin (the goal is the origin's pose); |vec(q_ref^-1 q)|^2 = sin^2(theta / 2).
    The soft terms (separation: the termination is at 0.6 m; cable angle to the load normal:
    85 deg) are hinge residuals: zero inside the limit.

The measured state comes from the `full` observation (the geometric baseline's read-out:
`geometric.read_team`): load pose and rates, cable directions from the MAV positions relative
to their attachment points, cable rates from the MAV velocities. Tension is not observed, so
the node-0 tensions are free, pulled towards the previous plan's tensions one control step
later (the nominal hover tensions at the first step). The reference is the observed goal,
extrapolated over the horizon with its finite-difference velocity and acceleration from the
last three observed goals (`geometric.goal_feedforward`: jumps carry none), attitude held.

Solver: CasADi `nlpsol` + IPOPT (MUMPS). Every cost term is a weighted residual, and the
Hessian given to IPOPT is the Gauss-Newton one, 2 J^T J of the residuals, without the
constraints' curvature: the exact Hessian of the RK4 steps costs ~20x a whole Gauss-Newton
iteration (1.7 M SX instructions for N = 3). Warm start from the previous plan shifted by one
control step (primal and dual); `max_iter` iterations and `max_cpu_time_s` per solve (an
episode's cold first solve gets up to COLD_START_SOLVES budgets, each going on from the last
iterate). A solve that stops early is still used if its iterate satisfies model and bounds to
`feasibility_tol`; otherwise the fallback is the last accepted plan continued (its state
integrated to the current time, its input held); `stats` records which, per step.

Output per control step: every MAV's acceleration on the accepted plan `lookahead_s` after its
node 0 (the MAVs' acceleration loop, rotors and the sensing delay lag by about that much), sent
as the env's ACC / ACCBR action through the same adapters and INDI chain as a policy
(`geometric.acceleration_action`). IPOPT runs on the host, so the controller is a host-side
object (`runs_on_host`); the harness steps the jitted env one policy step at a time around it
(`eval.episodes`). The simulated plant waits for the solver: solve time is not charged as
latency (the compute study reports it). Its model is the nominal team, like the geometric
baseline's.
"""

import dataclasses
import time

import casadi as ca
import jax
import jax.numpy as jnp
import numpy as np

from multilift.baselines.config import NmpcConfig
from multilift.baselines.geometric import (
    HISTORY,
    acceleration_action,
    full_team_env_config,
    read_team,
)
from multilift.baselines.taut_cable import (
    CABLE_INPUTS,
    CABLE_STATES,
    LOAD_STATES,
    TautCableModel,
    quat_to_mat,
)
from multilift.envs.observations import observation_size
from multilift.sim.rotations import mat_to_quat
from multilift.sim.team import TeamConfig

ACCEPTED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
COLD_START_SOLVES = 4  # an episode's first solve continues from its own iterate this often


def _quat_error_vector(q_ref, q):
    """Vector part of conj(q_ref) (x) q: linear in q, zero where q = +-q_ref."""
    rw, rx, ry, rz = ca.vertsplit(q_ref)
    qw, qx, qy, qz = ca.vertsplit(q)
    return ca.vertcat(rw * qx - rx * qw - ry * qz + rz * qy,
                      rw * qy + rx * qz - ry * qw - rz * qx,
                      rw * qz - rx * qy + ry * qx - rz * qw)


@dataclasses.dataclass
class Plan:
    """One solution: states [K + 1, nx], inputs [K, nu] and IPOPT's multipliers."""

    x: np.ndarray
    u: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    status: str
    iterations: int
    solve_s: float
    violation: float  # largest constraint or bound violation of the returned iterate

    @property
    def tensions(self) -> np.ndarray:
        """[K + 1, N] planned tensions."""
        return self.x[:, LOAD_STATES + CABLE_STATES - 1::CABLE_STATES]


class NmpcProblem:
    """The optimal control problem of one team, built once and solved per control step."""

    def __init__(self, model: TautCableModel, cfg: NmpcConfig):
        self.model, self.cfg = model, cfg
        self.n, self.k, self.nx, self.nu = model.num_cables, cfg.nodes, model.nx, model.nu
        self.h = cfg.node_dt_s
        self.hover_tensions = np.linalg.norm(model.load.hover_forces_n, axis=-1)
        self.functions = model.functions()
        self._build()

    # ---- layout ----------------------------------------------------------------------------
    def _split_w(self, w):
        nxs = self.nx * (self.k + 1)
        return ca.reshape(w[:nxs], self.nx, self.k + 1), ca.reshape(w[nxs:], self.nu, self.k)

    def _pack(self, xs: np.ndarray, us: np.ndarray) -> np.ndarray:
        return np.concatenate([xs.reshape(-1), us.reshape(-1)])

    def _unpack(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        nxs = self.nx * (self.k + 1)
        return w[:nxs].reshape(self.k + 1, self.nx), w[nxs:].reshape(self.k, self.nu)

    def _tension_rows(self) -> np.ndarray:
        return LOAD_STATES + CABLE_STATES * np.arange(self.n) + CABLE_STATES - 1

    # ---- problem ---------------------------------------------------------------------------
    def _node_residuals(self, xk, p_ref, v_ref, q_ref, weight):
        """Weighted residuals of one node k >= 1 (its cost is their sum of squares)."""
        cfg, model, h = self.cfg, self.model, self.h
        p, v, q, w, s, r, t = model.split(xk)
        rot = quat_to_mat(q)
        origin = p - rot @ ca.DM(model.load.com_m)
        q_err = _quat_error_vector(q_ref, q)  # |.|^2 = 1 - <q, q_ref>^2 = sin^2(theta / 2)
        mavs = model.mav_positions(xk)
        d2 = cfg.min_separation_m ** 2
        sep = [ca.fmax(0, d2 - ca.sumsqr(mavs[i] - mavs[j]))
               for i in range(self.n) for j in range(i + 1, self.n)]
        cos_max, normal = np.cos(np.radians(cfg.max_cable_angle_deg)), rot[:, 2]
        return ca.vertcat(
            np.sqrt(cfg.w_pos * weight * h) * (origin - p_ref),
            np.sqrt(cfg.w_att * weight * h) * q_err,
            np.sqrt(cfg.w_vel * weight * h) * (v - v_ref),
            np.sqrt(cfg.w_rate * weight * h) * w,
            np.sqrt(cfg.w_cable_rate * h) * ca.vertcat(*r),
            np.sqrt(cfg.w_tension * h) * (ca.vertcat(*t) - ca.DM(self.hover_tensions)),
            np.sqrt(cfg.w_separation * h) * ca.vertcat(*sep),
            np.sqrt(cfg.w_cable_angle * h) * ca.vertcat(
                *[ca.fmax(0, cos_max - ca.dot(s_i, normal)) for s_i in s]),
        )

    def _input_residuals(self, uk):
        cfg, n, h = self.cfg, self.n, self.h
        gam = ca.vertcat(*[uk[CABLE_INPUTS * i:CABLE_INPUTS * i + 3] for i in range(n)])
        lam = ca.vertcat(*[uk[CABLE_INPUTS * i + 3] for i in range(n)])
        return ca.vertcat(np.sqrt(cfg.w_ang_acc * h) * gam, np.sqrt(cfg.w_tension_rate * h) * lam)

    def _build(self) -> None:
        cfg, model, k, n = self.cfg, self.model, self.k, self.n
        w = ca.SX.sym("w", self.nx * (k + 1) + self.nu * k)
        xs, us = self._split_w(w)
        p = ca.SX.sym("p", self.n + 6 * (k + 1) + 4)
        t_prev = p[:n]
        p_ref = ca.reshape(p[n:n + 3 * (k + 1)], 3, k + 1)
        v_ref = ca.reshape(p[n + 3 * (k + 1):n + 6 * (k + 1)], 3, k + 1)
        q_ref = p[n + 6 * (k + 1):]
        res = [np.sqrt(cfg.w_initial_tension) * (xs[self._tension_rows(), 0] - t_prev)]
        dyn, thrust = [], []
        for j in range(k):
            xj, uj = xs[:, j], us[:, j]
            dyn.append(xs[:, j + 1] - model.rk4(xj, uj, self.h))
            thrust += [ca.sumsqr(f) for f in model.mav_thrusts(xj, uj)]
            weight = 1.0 + (cfg.terminal_scale if j + 1 == k else 0.0)
            res += [self._input_residuals(uj),
                    self._node_residuals(xs[:, j + 1], p_ref[:, j + 1], v_ref[:, j + 1], q_ref,
                                         weight)]
        res, g = ca.vertcat(*res), ca.vertcat(*dyn, *thrust)
        # Gauss-Newton Hessian: 2 J^T J of the residuals; the constraints' curvature is left
        # out (the exact Hessian of the RK4 steps costs ~20x more to evaluate than a whole
        # Gauss-Newton iteration).
        jac = ca.jacobian(res, w)
        lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", g.shape[0])
        hess = ca.Function("nlp_hess_l", [w, p, lam_f, lam_g], [ca.triu(2 * lam_f * (jac.T @ jac))],
                           ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])
        self._ng_dyn = self.nx * k
        self.lbg = np.concatenate([np.zeros(self._ng_dyn), np.zeros(n * k)])
        self.ubg = np.concatenate([np.zeros(self._ng_dyn), np.full(n * k, cfg.max_thrust_n ** 2)])
        opts = {"ipopt.max_iter": cfg.max_iter, "ipopt.max_cpu_time": cfg.max_cpu_time_s,
                "ipopt.tol": cfg.tol, "ipopt.acceptable_tol": 10 * cfg.tol,
                "ipopt.acceptable_iter": 3, "ipopt.print_level": 0, "ipopt.sb": "yes",
                "print_time": False, "ipopt.linear_solver": "mumps", "hess_lag": hess,
                "ipopt.warm_start_init_point": "yes", "ipopt.warm_start_bound_push": 1e-6,
                "ipopt.warm_start_mult_bound_push": 1e-6, "ipopt.mu_init": 1e-3}
        self.solver = ca.nlpsol("nmpc", "ipopt", {"x": w, "p": p, "f": ca.sumsqr(res), "g": g},
                                opts)
        self._bounds()

    def _bounds(self) -> None:
        cfg, n = self.cfg, self.n
        lo, hi = np.full(self.nx, -np.inf), np.full(self.nx, np.inf)
        lo[3:6], hi[3:6] = -cfg.max_speed_m_s, cfg.max_speed_m_s
        lo[10:13], hi[10:13] = -cfg.max_rate_rad_s, cfg.max_rate_rad_s
        for i in range(n):
            base = LOAD_STATES + CABLE_STATES * i
            lo[base + 3:base + 6], hi[base + 3:base + 6] = (-cfg.max_cable_rate_rad_s,
                                                            cfg.max_cable_rate_rad_s)
        lo[self._tension_rows()], hi[self._tension_rows()] = cfg.min_tension_n, cfg.max_tension_n
        ulo = np.tile(np.r_[np.full(3, -cfg.max_ang_acc_rad_s2), -cfg.max_tension_rate_n_s], n)
        self._x_lo, self._x_hi, self._u_lo, self._u_hi = lo, hi, ulo, -ulo

    def bounds(self, x0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(lbx, ubx): node 0 fixed at x0 but for its tensions; bounds on the rest."""
        lo = np.tile(self._x_lo, (self.k + 1, 1))
        hi = np.tile(self._x_hi, (self.k + 1, 1))
        free = self._tension_rows()
        fixed = np.setdiff1d(np.arange(self.nx), free)
        lo[0, fixed], hi[0, fixed] = x0[fixed], x0[fixed]
        return (self._pack(lo, np.tile(self._u_lo, (self.k, 1))),
                self._pack(hi, np.tile(self._u_hi, (self.k, 1))))

    def parameters(self, t_prev, p_ref, v_ref, q_ref) -> np.ndarray:
        """Parameter vector: previous tensions [N], reference positions and velocities
        [K + 1, 3] (node times 0, h, .., K h), reference attitude [4]."""
        return np.concatenate([t_prev, np.asarray(p_ref).T.reshape(-1, order="F"),
                               np.asarray(v_ref).T.reshape(-1, order="F"), q_ref])

    # ---- solving ---------------------------------------------------------------------------
    def initial_guess(self, x0: np.ndarray) -> Plan:
        """A cold start: the measured state held over the horizon, zero input."""
        xs = np.tile(x0, (self.k + 1, 1))
        xs[:, self._tension_rows()] = self.hover_tensions
        return Plan(xs, np.zeros((self.k, self.nu)), np.zeros(xs.size + self.k * self.nu),
                    np.zeros(self.lbg.size), "cold", 0, 0.0, 0.0)

    def solve(self, x0: np.ndarray, params: np.ndarray, guess: Plan) -> Plan:
        """IPOPT from `guess`; the returned Plan carries its status and constraint violation."""
        lbx, ubx = self.bounds(x0)
        w0 = np.clip(self._pack(guess.x, guess.u), lbx, ubx)
        start = time.perf_counter()
        sol = self.solver(x0=w0, p=params, lbx=lbx, ubx=ubx, lbg=self.lbg, ubg=self.ubg,
                          lam_x0=guess.lam_x, lam_g0=guess.lam_g)
        elapsed = time.perf_counter() - start
        stats = self.solver.stats()
        w, g = np.asarray(sol["x"]).ravel(), np.asarray(sol["g"]).ravel()
        violation = max(np.max(np.maximum(self.lbg - g, g - self.ubg), initial=0.0),
                        np.max(np.maximum(lbx - w, w - ubx), initial=0.0))
        xs, us = self._unpack(w)
        return Plan(xs, us, np.asarray(sol["lam_x"]).ravel(), np.asarray(sol["lam_g"]).ravel(),
                    stats["return_status"], int(stats["iter_count"]), elapsed, float(violation))

    def accepted(self, plan: Plan) -> bool:
        """Converged, or stopped early on an iterate that satisfies model and bounds."""
        finite = np.all(np.isfinite(plan.x)) and np.all(np.isfinite(plan.u))
        return bool(finite and (plan.status in ACCEPTED
                                or plan.violation <= self.cfg.feasibility_tol))

    def continued(self, plan: Plan, tau: float) -> tuple[np.ndarray, np.ndarray]:
        """(x, u) of `plan` tau seconds after its node 0: integrated from the node before."""
        j = min(int(tau // self.h), self.k - 1)
        u = plan.u[j] if tau < self.k * self.h else np.zeros(self.nu)
        x = np.asarray(self.functions["rk4"](plan.x[j], u, tau - j * self.h)).ravel()
        return x, u

    def shifted(self, plan: Plan, tau: float) -> Plan:
        """`plan` moved tau seconds on (linear interpolation between nodes, last node held),
        multipliers kept: the warm start of the next solve."""
        t = np.arange(self.k + 1) * self.h + tau
        grid = np.arange(self.k + 1) * self.h
        xs = np.stack([np.interp(t, grid, col) for col in plan.x.T], -1)
        us = np.stack([np.interp(t[:-1], grid[:-1], col) for col in plan.u.T], -1)
        return dataclasses.replace(plan, x=xs, u=us)

    def mav_accelerations(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """[N, 3] MAV accelerations of (x, u)."""
        return np.asarray(self.functions["mav_acc"](x, u)).T


def measured_state(obs_width: int, dt: float, cfg: NmpcConfig, model: TautCableModel):
    """jit(obs_actor -> (x0 [nx] with zero tensions, p_ref [K+1, 3], v_ref [K+1, 3], q_ref [4]))."""
    n = model.num_cables
    attach = jnp.asarray(model.load.attachments_m, jnp.float32)
    com = jnp.asarray(model.load.com_m, jnp.float32)
    node_t = jnp.arange(cfg.nodes + 1, dtype=jnp.float32)[:, None] * cfg.node_dt_s

    @jax.jit
    def measure(obs):
        s, goal_vel, goal_acc = read_team(obs, n, obs_width, dt, cfg.max_ff_speed_m_s,
                                          cfg.max_ff_acc_m_s2)
        rot, omega = s.load_rot, s.load_ang
        com_w = rot @ com
        att = s.load_pos + attach @ rot.T  # [N, 3]
        d = s.mav_pos - att
        length = jnp.linalg.norm(d, axis=-1, keepdims=True)
        direction = d / length
        att_vel = s.load_vel + jnp.cross(omega, attach @ rot.T)
        cable_rate = jnp.cross(direction, s.mav_vel - att_vel) / length
        cables = jnp.concatenate([direction, cable_rate, jnp.zeros((n, 1))], -1).reshape(-1)
        x0 = jnp.concatenate([s.load_pos + com_w, s.load_vel + jnp.cross(omega, com_w),
                              mat_to_quat(rot), rot.T @ omega, cables])
        p_ref = s.goal_pos + goal_vel * node_t + 0.5 * goal_acc * node_t**2
        v_ref = goal_vel + goal_acc * node_t
        q_ref = mat_to_quat(s.goal_from_load @ rot)
        return x0, p_ref, v_ref, q_ref

    return measure


class NmpcController:
    """Host-side controller: obs_actor [N, 3 (30 + 19 N)] -> action [N, A] (numpy).

    Call `reset()` at the start of every episode; `stats` lists one record per control step
    (its time, IPOPT's time, status and iterations, whether the fallback was used), `summary()`
    condenses them.
    """

    runs_on_host = True

    def __init__(self, env, team: TeamConfig | None = None, cfg: NmpcConfig | None = None):
        ecfg = env.cfg
        if ecfg.observation != "full" or ecfg.history != HISTORY:
            raise ValueError(f"controller=nmpc reads observation='full' with history={HISTORY}, "
                             f"got observation={ecfg.observation!r}, history={ecfg.history}")
        full_team_env_config(ecfg)  # checks the action space
        self.cfg = cfg or NmpcConfig()
        self.model = TautCableModel.from_team(team or ecfg.team)
        self.problem = NmpcProblem(self.model, self.cfg)
        self.dt = env.dt
        self.measure = measured_state(observation_size("full", env.num_agents), env.dt,
                                      self.cfg, self.model)
        self._scale, self._size = env.adapter.acc_scale_m_s2, env.action_size
        self.stats: list[dict] = []
        self.reset()

    def reset(self) -> None:
        """Forget the previous episode's plan (the stats of all episodes are kept)."""
        self.plan, self.since_plan_s = None, 0.0

    def summary(self) -> dict:
        """Solver statistics over every control step so far (times in ms)."""
        step_ms = 1e3 * np.array([r["step_s"] for r in self.stats])
        statuses = [r["status"] for r in self.stats]
        return {"control_steps": len(self.stats), "step_ms_median": float(np.median(step_ms)),
                "step_ms_p90": float(np.percentile(step_ms, 90)),
                "step_ms_max": float(step_ms.max()),
                "iterations_median": float(np.median([r["iterations"] for r in self.stats])),
                "fallback_fraction": float(np.mean([r["fallback"] for r in self.stats])),
                "statuses": {k: statuses.count(k) for k in sorted(set(statuses))}}

    def __call__(self, obs) -> np.ndarray:
        start = time.perf_counter()
        x0, p_ref, v_ref, q_ref = (np.asarray(a, float) for a in self.measure(jnp.asarray(obs)))
        prob = self.problem
        if self.plan is None:
            guess, t_prev = prob.initial_guess(x0), prob.hover_tensions
        else:
            guess = prob.shifted(self.plan, self.since_plan_s + self.dt)
            t_prev = guess.tensions[0]
        x0[prob._tension_rows()] = t_prev
        guess.x[0] = x0
        params = prob.parameters(t_prev, p_ref, v_ref, q_ref)
        plan = prob.solve(x0, params, guess)
        for _ in range(COLD_START_SOLVES - 1 if self.plan is None else 0):
            if plan.status in ACCEPTED:
                break
            plan = prob.solve(x0, params, plan)  # the first plan may take several budgets
        ok = prob.accepted(plan)
        if ok:
            self.plan, self.since_plan_s = plan, 0.0
        elif self.plan is not None:
            self.since_plan_s += self.dt
        if self.plan is not None:
            x, u = prob.continued(self.plan, self.since_plan_s + self.cfg.lookahead_s)
        else:  # nothing accepted yet: hold the measured state with zero input (hover)
            x, u = x0, np.zeros(prob.nu)
        acc = prob.mav_accelerations(x, u)
        action = np.asarray(acceleration_action(jnp.asarray(acc, jnp.float32), self._scale,
                                                self._size))
        self.stats.append({"step_s": time.perf_counter() - start, "solve_s": plan.solve_s,
                           "status": plan.status, "iterations": plan.iterations,
                           "fallback": not ok})
        return action
