"""Third-party start-up noise is filtered one message at a time; our own messages are kept.
(mujoco's warp-probe print: tests/test_run.py, in the output of the real CLI.)"""

import logging
import shlex
import warnings

import pytest
from hydra.core.override_parser.overrides_parser import OverridesParser

from multilift.console import exec_children_only, hydra_override, next_steps, quiet_third_party

BRAX_WARNING = ("Brax System, piplines and environments are not actively being maintained. "
                "Please see MJX for a well maintained JAX-based physics engine")


def test_brax_maintenance_warning_is_filtered_but_other_warnings_are_not():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        quiet_third_party()
        warnings.warn(BRAX_WARNING, UserWarning, stacklevel=1)
        warnings.warn("a warning of ours", UserWarning, stacklevel=1)
    assert [str(w.message) for w in caught] == ["a warning of ours"]


def test_jax_tpu_and_mjx_device_lines_are_dropped(caplog):
    quiet_third_party()
    with caplog.at_level(logging.INFO):
        logging.getLogger("jax._src.xla_bridge").info(
            "Unable to initialize backend 'tpu': INTERNAL: Failed to open libtpu.so")
        logging.info("Using JAX default device: %s.", "cpu:0")  # what mujoco.mjx logs
        logging.info("a root message of ours")
        logging.getLogger("jax._src.xla_bridge").warning("a jax warning")
    assert [r.getMessage() for r in caplog.records] == ["a root message of ours", "a jax warning"]


def test_next_steps_name_the_folder_and_the_commands():
    text = next_steps("runs/2026-12-16/10-00-00")
    assert text.splitlines()[0] == "[multilift] run folder: runs/2026-12-16/10-00-00"
    assert "python -m multilift.eval run=runs/2026-12-16/10-00-00 scenario=setpoint" in text
    assert "python -m multilift.report runs/2026-12-16/10-00-00" in text
    assert "tensorboard --logdir runs/2026-12-16/10-00-00/tb" in text


@pytest.mark.parametrize("value", ["runs/2026-12-16/10-00-00", "runs/paper3/seed=0",
                                   "runs/ablations/critic/critic=local,seed=1", "my runs/a [b]",
                                   'odd"name'])
def test_hydra_override_reads_back_as_the_value_through_shell_and_hydra(value):
    """The printed word, split as a shell splits it and parsed by Hydra, is `run=<value>`."""
    (word,) = shlex.split(hydra_override("run", value))
    override = OverridesParser.create().parse_override(word)
    assert override.key_or_group == "run" and override.value() == value


def test_next_steps_of_a_seed_folder_are_commands_that_run():
    text = next_steps("runs/paper3/seed=0")
    line = next(line for line in text.splitlines() if "multilift.eval" in line)
    assert """python -m multilift.eval 'run="runs/paper3/seed=0"' scenario=setpoint""" in line


def test_fork_warning_is_off_only_around_children_that_exec():
    fork = ("os.fork() was called. os.fork() is incompatible with multithreaded code, and JAX "
            "is multithreaded, so this will likely lead to a deadlock.")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with exec_children_only():
            warnings.warn(fork, RuntimeWarning, stacklevel=1)
        warnings.warn(fork, RuntimeWarning, stacklevel=1)
    assert len(caught) == 1
