"""The variants each EnvConfig key that picks one may name, read from their registries.

Importing this module loads JAX (the registries are the jitted implementations), so the
JAX-free layers call it where they build a config (`env_config`, the evaluation's preset
check) and the env checks again when it is built; EnvConfig itself stays JAX-free.
"""

from multilift.control.adapters import ACTION_SPACES
from multilift.envs.observations import CRITICS, OBSERVATIONS
from multilift.envs.terminations import TERMINATION_SETS

VARIANTS: dict[str, tuple[str, ...]] = {
    "action_space": tuple(ACTION_SPACES),
    "observation": tuple(OBSERVATIONS),
    "critic": tuple(CRITICS),
    "terminations": tuple(TERMINATION_SETS),
}


def check_variant(key: str, value, name: str | None = None) -> None:
    """Raise ValueError naming the config key (`name`, default `key`) and the registered
    variants of `key` if `value` is not one of them."""
    if value not in VARIANTS[key]:
        raise ValueError(f"{name or key}={value!r} is not one of {sorted(VARIANTS[key])}")


def check_variants(cfg) -> None:
    """Check every variant-picking key of an EnvConfig against its registry."""
    for key in VARIANTS:
        check_variant(key, getattr(cfg, key))
