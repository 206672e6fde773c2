"""Metric names and their definitions, defined once for logs, tables and plots (DESIGN.md)."""

import numpy as np

FINAL_POS_ERR = "eval/final_pos_err_m"  # ||p_G - p_L|| at the end of the episode
FINAL_ATT_ERR = "eval/final_att_err_deg"  # theta(q_G, q_L) at the end of the episode
SURVIVAL = "eval/survival"  # fraction of episodes that ran to time-out
RETURN = "eval/return"  # undiscounted episode return


def summarize_episodes(final_pos_m, final_att_rad, survived, returns) -> dict[str, float]:
    """Medians of the final errors, mean survival and return over episodes [E]."""
    return {
        FINAL_POS_ERR: float(np.median(final_pos_m)),
        FINAL_ATT_ERR: float(np.degrees(np.median(final_att_rad))),
        SURVIVAL: float(np.mean(survived)),
        RETURN: float(np.mean(returns)),
    }
