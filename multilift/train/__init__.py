"""MAPPO trainer: config, networks, losses, the jitted update, the run loop, checkpoints, logs."""

from multilift.train.checkpoint import load_policy
from multilift.train.config import TrainConfig
from multilift.train.mappo import MAPPO, TrainState
from multilift.train.runner import TrainingDiverged, train

__all__ = ["MAPPO", "TrainConfig", "TrainState", "TrainingDiverged", "load_policy", "train"]
