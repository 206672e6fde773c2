"""Metric names and their definitions, defined once for logs, tables and plots (docs/metrics.md).

Pure numpy (no JAX) so that report code can import it. Per-repetition series are time-major:
`t [T]` in seconds, positions `[T, 3]` in metres, quaternions `[T, 4]` as (w, x, y, z).
"""

import numpy as np

FINAL_POS_ERR = "eval/final_pos_err_m"  # ||p_G - p_L|| at the end of the episode
FINAL_ATT_ERR = "eval/final_att_err_deg"  # theta(q_G, q_L) at the end of the episode
SURVIVAL = "eval/survival"  # fraction of episodes that ran to time-out
RETURN = "eval/return"  # undiscounted episode return

POS_RMSE = "eval/pos_rmse_m"  # RMSE of ||p_G - p_L|| over the whole scenario; NaN if crashed
ATT_RMSE = "eval/att_rmse_deg"  # RMSE of theta(q_G, q_L) over the whole scenario; NaN if crashed
TIME_TO_TARGET = "eval/time_to_target_s"  # first t with both errors under tolerance; NaN if never
FINAL_POS = "eval/final_pos_m"  # position RMSE over the last window; NaN if crashed
FINAL_ATT = "eval/final_att_deg"  # attitude RMSE over the last window; NaN if crashed
CRASHED = "eval/crashed"  # 1.0 if any termination before the end; its mean is the crash rate
CRASH_TIME = "eval/crash_time_s"  # time of the crash (the first terminated step); NaN if none
GROUND_CONTACTS = "eval/failed_mav_ground_contacts"  # touch-downs of the unpowered MAV
OSCILLATION = "eval/oscillation_m"  # detrended load-position RMS over the last window

POS_TOL_M = 0.10  # time-to-target tolerances (docs/metrics.md)
ATT_TOL_DEG = 10.0
FINAL_WINDOW_S = 5.0  # default "last seconds" for final displacement and oscillation


def summarize_episodes(final_pos_m, final_att_rad, survived, returns) -> dict[str, float]:
    """Medians of the final errors, mean survival and return over episodes [E]."""
    return {
        FINAL_POS_ERR: float(np.median(final_pos_m)),
        FINAL_ATT_ERR: float(np.degrees(np.median(final_att_rad))),
        SURVIVAL: float(np.mean(survived)),
        RETURN: float(np.mean(returns)),
    }


def position_error(load_pos, goal_pos) -> np.ndarray:
    """Euclidean distance ||p_G - p_L||; load_pos, goal_pos [T, 3] -> [T] (m)."""
    return np.linalg.norm(np.asarray(goal_pos, float) - np.asarray(load_pos, float), axis=-1)


def attitude_error_deg(load_quat, goal_quat) -> np.ndarray:
    """Axis-angle norm of q_G * conj(q_L) in degrees, in [0, 180]; [T, 4] each -> [T].

    Invariant to the sign of either quaternion; atan2 makes it insensitive to their scale too.
    """
    lw, lx, ly, lz = np.moveaxis(np.asarray(load_quat, float), -1, 0)
    gw, gx, gy, gz = np.moveaxis(np.asarray(goal_quat, float), -1, 0)
    # Hamilton product q_G * (lw, -lx, -ly, -lz).
    w = gw * lw + gx * lx + gy * ly + gz * lz
    x = -gw * lx + gx * lw - gy * lz + gz * ly
    y = -gw * ly + gx * lz + gy * lw - gz * lx
    z = -gw * lz - gx * ly + gy * lx + gz * lw
    vec = np.sqrt(x * x + y * y + z * z)
    return np.degrees(2.0 * np.arctan2(vec, np.abs(w)))


def rmse(err, alive=None) -> float:
    """Root mean square of err [T] over the samples where alive [T] (bool) holds; NaN if none."""
    err = np.asarray(err, float)
    if alive is not None:
        err = err[np.asarray(alive, bool)]
    return float(np.sqrt(np.mean(err**2))) if err.size else float("nan")


def time_to_target(t, pos_err, att_err_deg, pos_tol=POS_TOL_M, att_tol_deg=ATT_TOL_DEG) -> float:
    """First t [T] at which pos_err [T] < pos_tol and att_err_deg [T] < att_tol_deg; NaN if never.

    The time is read off the episode clock `t` as given (not shifted to start at zero).
    """
    hit = (np.asarray(pos_err) < pos_tol) & (np.asarray(att_err_deg) < att_tol_deg)
    return float(np.asarray(t, float)[np.argmax(hit)]) if hit.any() else float("nan")


def _last_window(t, window_s: float) -> np.ndarray:
    """Mask [T] of the samples within `window_s` of the last time stamp (inclusive)."""
    t = np.asarray(t, float)
    return t >= t[-1] - window_s - 1e-9


def final_displacement(t, err, window_s: float = FINAL_WINDOW_S) -> float:
    """RMSE of err [T] over the last `window_s` seconds of t [T]."""
    return rmse(err, _last_window(t, window_s))


def oscillation_index(t, load_pos, window_s: float = FINAL_WINDOW_S) -> float:
    """RMS (m) of the load position [T, 3] about its least-squares linear trend in the last window.

    Subtracting a per-axis line a + b t removes a constant offset from the goal and a slow drift,
    so steady hovering scores ~0 wherever it hovers, while a sustained swing of amplitude A along
    one axis scores ~A / sqrt(2) (sqrt of the summed per-axis residual variances). The line also
    absorbs part of an oscillation that is slow compared with the window: at most a variance
    fraction of about 24 / (omega * window_s)^2, i.e. under 10 % for a 0.5 Hz swing over 5 s.
    """
    mask = _last_window(t, window_s)
    tw = np.asarray(t, float)[mask]
    pw = np.asarray(load_pos, float)[mask]
    # Centred time keeps the fit well conditioned when the window sits late in the episode.
    basis = np.stack([np.ones_like(tw), tw - tw.mean()], -1)
    coef, *_ = np.linalg.lstsq(basis, pw, rcond=None)
    residual = pw - basis @ coef
    return float(np.sqrt(np.mean(np.sum(residual**2, axis=-1))))


def crash_cause(termination_flags: dict) -> str | None:
    """Name of the earliest termination flag [T] (bool) that fired; ties go to dict order.

    None when no flag ever fired.
    """
    cause, first = None, None
    for name, flags in termination_flags.items():
        fired = np.flatnonzero(np.asarray(flags, bool))
        if fired.size and (first is None or fired[0] < first):
            cause, first = name, fired[0]
    return cause


def ground_contacts(height_m, radius_m: float) -> int:
    """How many times a body of radius_m comes down onto the ground: the number of runs of
    height_m [T] (its centre, m) below radius_m (one counted if it starts there)."""
    down = np.asarray(height_m, float) < radius_m
    return int(down[0]) + int(np.sum(down[1:] & ~down[:-1])) if down.size else 0


def score_repetition(series: dict, window_s: float = FINAL_WINDOW_S,
                     pos_tol: float = POS_TOL_M, att_tol_deg: float = ATT_TOL_DEG
                     ) -> dict[str, float]:
    """All per-repetition metrics of one rollout.

    Args:
      series: `t` [T] (s), `load_pos` and `goal_pos` [T, 3], `load_quat` and `goal_quat` [T, 4],
        and optionally `alive` [T] bool (True while the episode runs; all True if absent).
    Returns:
      {POS_RMSE, ATT_RMSE} over the whole scenario; {FINAL_POS, FINAL_ATT, OSCILLATION} over
      its last `window_s` seconds; all NaN for a crashed repetition (it flew part of the
      scenario, so no number comparable to a whole-flight one exists); TIME_TO_TARGET over the
      samples before a crash; CRASHED as 0.0 or 1.0 and CRASH_TIME (t of the first step not
      alive; NaN if none).
    """
    t = np.asarray(series["t"], float)
    alive = np.asarray(series.get("alive", np.ones(t.shape, bool)), bool)
    pos_err = position_error(series["load_pos"], series["goal_pos"])
    att_err = attitude_error_deg(series["load_quat"], series["goal_quat"])
    crashed = not alive.all()
    nan = float("nan")
    return {
        POS_RMSE: nan if crashed else rmse(pos_err),
        ATT_RMSE: nan if crashed else rmse(att_err),
        TIME_TO_TARGET: time_to_target(t[alive], pos_err[alive], att_err[alive],
                                       pos_tol, att_tol_deg),
        FINAL_POS: nan if crashed else final_displacement(t, pos_err, window_s),
        FINAL_ATT: nan if crashed else final_displacement(t, att_err, window_s),
        OSCILLATION: nan if crashed else oscillation_index(t, series["load_pos"], window_s),
        CRASHED: float(crashed),
        CRASH_TIME: float(t[np.argmin(alive)]) if crashed else nan,
    }


def aggregate(rows: list[dict], ddof: int = 0) -> dict[str, float]:
    """Mean and std over repetitions of each metric: keys `<name>` and `<name>_std`.

    NaN entries (a target never reached, a final window a crash never saw) are left out of both;
    a metric with no finite value gets NaN. The mean of CRASHED is the crash rate.
    """
    names = list(dict.fromkeys(name for row in rows for name in row))
    out = {}
    for name in names:
        values = np.array([row.get(name, np.nan) for row in rows], float)
        values = values[~np.isnan(values)]
        enough = values.size > ddof
        out[name] = float(values.mean()) if values.size else float("nan")
        out[f"{name}_std"] = float(values.std(ddof=ddof)) if enough else float("nan")
    return out
