"""First-order low-pass filter used (synchronously) on gyro, accelerometer and rotor speeds."""

import math

import jax.numpy as jnp


def lowpass_coeff(cutoff_hz: float, dt_s: float) -> float:
    """Smoothing factor 1 - exp(-2 pi f_c dt): the exact sampled first-order low-pass."""
    return 1.0 - math.exp(-2.0 * math.pi * cutoff_hz * dt_s)


def lowpass(prev: jnp.ndarray, x: jnp.ndarray, coeff: float) -> jnp.ndarray:
    """One filter step: prev + coeff * (x - prev), any shape."""
    return prev + coeff * (x - prev)
