"""What the command-line entry points print: our messages, not other packages' start-up noise.

`quiet_third_party()` (which the entry points run first, by importing `multilift.quiet`)
silences, one by one, messages that are neither ours nor news to a user, and nothing else:

- mujoco.mjx prints "Failed to import warp" / "mujoco_warp" when its optional GPU backend is
  absent (a print at import: filtered out of stdout while mujoco.mjx is imported here);
- jax logs at INFO that it found no TPU ("Unable to initialize backend 'tpu'");
- mujoco.mjx logs "Using JAX default device" on the root logger at every `put_model`;
- brax warns that its System / pipelines are not maintained (we use only its training pieces
  and MJCF reader);

`exec_children_only()` silences jax's `os.fork()` warning around code that starts processes
which exec at once (the OpenGL probe, the ffmpeg encoder): the warning is about a forked child
that goes on running Python, which these never do.

`say(text)` is how the entry points report: through `logging`, so Hydra's `run.log` holds it.
"""

import contextlib
import io
import logging
import re
import shlex
import sys
import warnings

NOISE_PRINTS = ("Failed to import warp", "Failed to import mujoco_warp")
NOISE_LOGS = ("Using JAX default device",)
LOGGER = "multilift"


class _DropMessages(logging.Filter):
    """Drops records whose message starts with one of `prefixes`."""

    def __init__(self, prefixes: tuple[str, ...]):
        super().__init__()
        self.prefixes = prefixes

    def filter(self, record: logging.LogRecord) -> bool:
        return not str(record.msg).startswith(self.prefixes)


def _import_mjx_quietly() -> None:
    """Import mujoco.mjx with its warp probe's prints removed from stdout (others kept)."""
    if "mujoco.mjx" in sys.modules:
        return
    captured = io.StringIO()
    with contextlib.redirect_stdout(captured):
        import mujoco.mjx  # noqa: F401
    kept = [line for line in captured.getvalue().splitlines(keepends=True)
            if not line.startswith(NOISE_PRINTS)]
    sys.stdout.write("".join(kept))


FORK_WARNING = r"os\.fork\(\) was called"


@contextlib.contextmanager
def exec_children_only():
    """Within: jax's os.fork() warning is off (subprocesses that exec at once only)."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=FORK_WARNING, category=RuntimeWarning)
        yield


def quiet_third_party() -> None:
    """Install the filters listed in the module docstring (idempotent)."""
    warnings.filterwarnings("ignore", message="Brax System, piplines and environments",
                            category=UserWarning)
    logging.getLogger("jax._src.xla_bridge").setLevel(logging.WARNING)
    logging.getLogger("absl").setLevel(logging.WARNING)
    root = logging.getLogger()
    if not any(isinstance(f, _DropMessages) for f in root.filters):
        root.addFilter(_DropMessages(NOISE_LOGS))
    _import_mjx_quietly()


def say(text: str) -> None:
    """Report a result or a step to the user: the `multilift` logger at INFO (outside Hydra,
    which configures logging itself, a plain stderr handler is installed on first use)."""
    if not logging.getLogger().handlers:
        logging.basicConfig(format="%(message)s")  # root stays at WARNING: others stay quiet
    logger = logging.getLogger(LOGGER)
    logger.setLevel(logging.INFO)
    logger.info(text)


# What Hydra's override grammar takes unquoted in a value (a path of these needs no quotes).
_HYDRA_PLAIN = re.compile(r"[A-Za-z0-9_./+~@-]*")


def hydra_override(key: str, value) -> str:
    """`key=value` as one shell word that Hydra reads back as that value: a value holding
    characters of Hydra's grammar (`=` and `,` of a seed set's or a cell's folder, spaces,
    brackets) is quoted for Hydra, and the word for the shell."""
    text = str(value)
    if _HYDRA_PLAIN.fullmatch(text):
        return f"{key}={text}"
    return shlex.quote(f"{key}=" + '"' + text.replace('"', '\\"') + '"')


def next_steps(run_dir) -> str:
    """Where a finished run is and the commands that look at it (the end of `make run`)."""
    run = str(run_dir)
    return "\n".join([
        f"[multilift] run folder: {run}",
        f"  evaluate:       python -m multilift.eval {hydra_override('run', run)} "
        "scenario=setpoint eval=gazebo_like",
        f"  learning curve: python -m multilift.report {shlex.quote(run)}",
        f"  TensorBoard:    tensorboard --logdir {shlex.quote(run + '/tb')}   "
        "(pip install tensorboard)",
    ])

