"""Every knob of the MAPPO trainer, as one frozen dataclass (defaults: docs/architecture.md)."""

import dataclasses
import importlib.util
import math
from dataclasses import dataclass

from multilift.config_types import typed_config

ACTIVATIONS = ("elu", "relu", "tanh", "silu", "gelu")
NETWORK_DTYPES = ("float32", "bfloat16")
# What one sample of the critic's loss is (TrainConfig.critic_samples).
CRITIC_SAMPLES = ("per_agent", "per_state")
WANDB_MODES = ("off", "offline", "online")  # Weights & Biases beside TensorBoard (optional extra)

_INT_FIELDS = ("num_envs", "rollout_steps", "epochs", "minibatches", "microbatches",
               "num_devices", "total_env_steps", "seed", "checkpoint_every", "checkpoint_keep",
               "log_every")

SEED_LIMIT = 2**32  # jax.random.PRNGKey takes a uint32: a larger seed wraps or overflows


def check_seed(key: str, value) -> int:
    """`value` as an integer seed in [0, 2**32), else ValueError naming `key` (no wrapping)."""
    if isinstance(value, bool) or not isinstance(value, int | float) \
            or float(value) != int(value) or not 0 <= int(value) < SEED_LIMIT:
        raise ValueError(f"{key}={value!r} must be an integer in [0, {SEED_LIMIT - 1}]")
    return int(value)


# Fields that change neither the update nor the trajectory (microbatches: beyond rounding): a
# resumed run may change them, and they do not name a sweep's cell.
RUN_ONLY_FIELDS = ("total_env_steps", "checkpoint_every", "checkpoint_keep", "log_every",
                   "microbatches", "wandb", "wandb_project")


def check_critic_samples(critic_samples: str, shared_input: bool) -> None:
    """Raise ValueError when `critic_samples=per_state` meets a critic whose input differs
    between the agents (`shared_input` False: there is no one state per env step to learn)."""
    if critic_samples == "per_state" and not shared_input:
        raise ValueError(
            "train.critic_samples=per_state needs a critic whose input is the same for every "
            "agent (critic=centralized); this critic gives each agent its own input: use "
            "train.critic_samples=per_agent")


@dataclass(frozen=True)
class TrainConfig:
    """MAPPO hyper-parameters and run bookkeeping; validated on construction."""

    # Batch layout.
    num_envs: int = 4096
    rollout_steps: int = 128
    epochs: int = 5
    minibatches: int = 4
    # Each mini-batch's gradient is summed over this many equal chunks in sequence: the same
    # update (to rounding) with 1/microbatches of the network activations in memory.
    microbatches: int = 1
    num_devices: int | None = None  # None: all local devices; envs are split across them
    # Returns and advantages.
    discount: float = 0.99
    gae_lambda: float = 0.95
    normalize_advantages: bool = True
    advantage_filter: float = 0.5  # fraction of smallest-|A| samples dropped from the policy loss
    # Optimisation (separate actor and critic optimisers).
    lr_actor: float = 5e-4
    lr_critic: float = 1e-4
    max_grad_norm: float = 1.0
    clip_ratio: float = 0.1
    clip_value: float = 0.1
    entropy_coef: float = 0.001
    value_loss_coef: float = 1.0
    # "per_agent": every agent's copy of an env step is a sample of the critic's loss, as for the
    # actor (the MAPPO reference; a centralized critic then sees each state N times).
    # "per_state": a critic whose input is the same for every agent (critic=centralized) learns
    # from each env step once, in mini-batches of its own; the rollout is unchanged.
    critic_samples: str = "per_agent"
    # Networks.
    actor_hidden: tuple[int, ...] = (1024, 512, 256, 128)
    critic_hidden: tuple[int, ...] = (1024, 512, 256, 128)
    activation: str = "elu"
    init_log_std: float = 0.0
    min_log_std: float = -20.0
    max_log_std: float = 2.0
    network_dtype: str = "float32"  # "bfloat16": bf16 matmuls, f32 params and optimiser
    # Running standard scalers.
    normalize_observations: bool = True
    normalize_values: bool = True
    obs_clip: float = 5.0  # normalised observations are clipped to +-obs_clip
    # Run.
    total_env_steps: int = 1_000_000_000
    seed: int = 0
    checkpoint_every: int = 50  # iterations
    checkpoint_keep: int | None = 3  # newest checkpoints kept on disk; None keeps all
    log_every: int = 1  # iterations between metrics rows
    # XLA's deterministic GPU ops (multilift.train.determinism): same seed, same GPU model,
    # same metrics; set before JAX starts (the entry point does).
    deterministic: bool = False
    # Also log every metrics row to Weights & Biases (`pip install -e ".[wandb]"`): "offline"
    # writes run_dir/wandb/ for `wandb sync`, "online" streams (needs `wandb login`).
    wandb: str = "off"
    wandb_project: str = "multilift"

    def __post_init__(self):
        object.__setattr__(self, "actor_hidden", tuple(int(h) for h in self.actor_hidden))
        object.__setattr__(self, "critic_hidden", tuple(int(h) for h in self.critic_hidden))
        # YAML writes budgets as 1e9 (a float): accept integral floats, refuse 2.5 envs.
        object.__setattr__(self, "seed", check_seed("seed", self.seed))
        for name in _INT_FIELDS:
            value = getattr(self, name)
            if value is None and name in ("num_devices", "checkpoint_keep"):
                continue
            if isinstance(value, bool) or not isinstance(value, int | float) \
                    or not math.isfinite(value) or float(value) != int(value):
                raise ValueError(f"train.{name}={value!r} must be an integer")
            object.__setattr__(self, name, int(value))
        positive = ("num_envs", "rollout_steps", "epochs", "minibatches", "microbatches",
                    "total_env_steps",
                    "checkpoint_every", "log_every")
        for name in positive:
            if getattr(self, name) < 1:
                raise ValueError(f"train.{name}={getattr(self, name)} must be >= 1")
        for name in ("num_devices", "checkpoint_keep"):
            value = getattr(self, name)
            if value is not None and value < 1:
                raise ValueError(f"train.{name}={value} must be >= 1 or None")
        for name in ("lr_actor", "lr_critic", "max_grad_norm", "clip_ratio", "clip_value",
                     "obs_clip"):
            if not float(getattr(self, name)) > 0.0:
                raise ValueError(f"train.{name}={getattr(self, name)} must be > 0")
        for name in ("entropy_coef", "value_loss_coef"):
            if not float(getattr(self, name)) >= 0.0:
                raise ValueError(f"train.{name}={getattr(self, name)} must be >= 0")
        for name in ("discount", "gae_lambda"):
            if not 0.0 <= float(getattr(self, name)) <= 1.0:
                raise ValueError(f"train.{name}={getattr(self, name)} must be in [0, 1]")
        if not 0.0 <= float(self.advantage_filter) < 1.0:
            raise ValueError(
                f"train.advantage_filter={self.advantage_filter} must be in [0, 1) "
                "(fraction of samples dropped)"
            )
        if not isinstance(self.deterministic, bool):
            raise ValueError(f"train.deterministic={self.deterministic!r} must be true or false")
        if self.activation not in ACTIVATIONS:
            raise ValueError(
                f"train.activation={self.activation!r} is unknown; allowed: {ACTIVATIONS}"
            )
        if self.network_dtype not in NETWORK_DTYPES:
            raise ValueError(
                f"train.network_dtype={self.network_dtype!r} is unknown; allowed: "
                f"{NETWORK_DTYPES}"
            )
        if self.critic_samples not in CRITIC_SAMPLES:
            raise ValueError(f"train.critic_samples={self.critic_samples!r} is unknown; "
                             f"allowed: {CRITIC_SAMPLES}")
        if self.wandb not in WANDB_MODES:
            raise ValueError(f"train.wandb={self.wandb!r} is unknown; allowed: {WANDB_MODES}")
        if self.wandb != "off" and importlib.util.find_spec("wandb") is None:
            raise ValueError(f"train.wandb={self.wandb!r} needs the wandb package: "
                             'pip install -e ".[wandb]" (or train.wandb=off)')
        for name in ("actor_hidden", "critic_hidden"):
            sizes = getattr(self, name)
            if not sizes or min(sizes) < 1:
                raise ValueError(f"train.{name}={sizes} must be a non-empty tuple of sizes >= 1")
        if not self.min_log_std < self.max_log_std:
            raise ValueError(
                f"train.min_log_std={self.min_log_std} must be < "
                f"train.max_log_std={self.max_log_std}"
            )
        if self.num_devices is not None and self.num_envs % self.num_devices:
            raise ValueError(
                f"train.num_envs={self.num_envs} is not divisible by "
                f"train.num_devices={self.num_devices}"
            )

    @property
    def steps_per_iteration(self) -> int:
        """Env steps (not agent steps) collected by one training iteration."""
        return self.num_envs * self.rollout_steps

    @property
    def num_iterations(self) -> int:
        """Iterations needed to reach total_env_steps (rounded up)."""
        return -(-self.total_env_steps // self.steps_per_iteration)

    def check_layout(self, num_agents: int, num_devices: int) -> None:
        """Raise ValueError unless the batch splits evenly over devices and minibatches."""
        if self.num_envs % num_devices:
            raise ValueError(
                f"train.num_envs={self.num_envs} is not divisible by the device count "
                f"{num_devices} (train.num_devices={self.num_devices})"
            )
        samples = self.num_envs // num_devices * self.rollout_steps * num_agents
        if samples % self.minibatches:
            raise ValueError(
                f"train.minibatches={self.minibatches} does not divide the per-device batch "
                f"num_envs/devices*rollout_steps*num_agents = {self.num_envs}/{num_devices}"
                f"*{self.rollout_steps}*{num_agents} = {samples} agent-samples"
            )
        batch = samples // self.minibatches
        kept = batch - int(float(self.advantage_filter) * batch)  # the actor's share
        sizes = [("mini-batch", batch), ("advantage-filtered mini-batch", kept)]
        if self.critic_samples == "per_state":
            states = samples // num_agents
            if states % self.minibatches:
                raise ValueError(
                    f"train.minibatches={self.minibatches} does not divide the per-device "
                    f"{states} env steps the critic learns from (train.critic_samples=per_state)")
            sizes.append(("critic's per-state mini-batch", states // self.minibatches))
        for name, size in sizes:
            if size % self.microbatches:
                raise ValueError(
                    f"train.microbatches={self.microbatches} does not divide the {name} of "
                    f"{size} agent-samples (train.minibatches={self.minibatches}, "
                    f"train.advantage_filter={self.advantage_filter})"
                )

    def to_dict(self) -> dict:
        """Plain JSON-friendly dict of every field."""
        return {k: list(v) if isinstance(v, tuple) else v
                for k, v in dataclasses.asdict(self).items()}

    @classmethod
    def from_dict(cls, values: dict) -> "TrainConfig":
        """Inverse of to_dict; unknown keys and wrong types raise ValueError naming them."""
        return typed_config(cls, values, "train")
