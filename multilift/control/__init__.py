"""Low-level control: rotor model, INDI rate loop, acceleration controller, action spaces."""

from multilift.control.adapters import (
    ACTION_SPACES,
    ActionSpace,
    Command,
    ControllerState,
    Measurement,
    init_controller_state,
    make_action_space,
)
from multilift.control.params import MavParams

__all__ = [
    "ACTION_SPACES",
    "ActionSpace",
    "Command",
    "ControllerState",
    "MavParams",
    "Measurement",
    "init_controller_state",
    "make_action_space",
]
