"""A graceful stop for the training loops: the first SIGINT (Ctrl-C, or the `timeout
--signal=INT` of the recipes' time limits) lets the iteration in flight finish, so the loop
can checkpoint it and then raise KeyboardInterrupt; a second SIGINT interrupts at once.

A run stopped so resumes from the iteration it stopped at, not from its last periodic
checkpoint, so the periodic ones (`train.checkpoint_every`) can be rare: on an H100 one
checkpoint of a 3-seed paper cell takes 2-3 s, 15 % of the training time when taken every 5
iterations of 3 s (reports/provenance.md, session 22).
"""

import logging
import signal
import threading
from types import TracebackType

_log = logging.getLogger(__name__)


class StopRequest:
    """Context manager: while inside, the first SIGINT sets `requested` instead of raising
    (`finishing`: what the caller finishes first, for the log line).

    Only where SIGINT would raise KeyboardInterrupt anyway (Python's default handler, in the
    main thread): an ignored SIGINT stays ignored, a caller's own handler stays in place, and
    outside the main thread (where no handler can be set) `requested` stays False.
    """

    def __init__(self, finishing: str = "this iteration, with a checkpoint") -> None:
        self.requested = False
        self.finishing = finishing
        self._installed = False

    def __enter__(self) -> "StopRequest":
        if threading.current_thread() is threading.main_thread() \
                and signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            signal.signal(signal.SIGINT, self._first)
            self._installed = True
        return self

    def _first(self, signum: int, frame) -> None:
        self.requested = True
        signal.signal(signal.SIGINT, signal.default_int_handler)  # the next one raises
        _log.info("interrupt: stopping after %s (interrupt again to stop at once)",
                  self.finishing)

    def __exit__(self, kind: type | None, error: BaseException | None,
                 trace: TracebackType | None) -> None:
        if self._installed:
            signal.signal(signal.SIGINT, signal.default_int_handler)
            self._installed = False

    def stops_after(self, iteration: int, last: int) -> bool:
        """Whether the loop stops after `iteration` (of `last`; the last one just finishes).
        Read it once per iteration and decide both the checkpoint and `stopped_after` by that
        reading: a signal between two readings would stop without a checkpoint."""
        return self.requested and iteration != last

    @staticmethod
    def stopped_after(iteration: int) -> None:
        """Raise the KeyboardInterrupt of a requested stop, once its checkpoint is written."""
        _log.info("stopped after iteration %d (checkpointed)", iteration)
        raise KeyboardInterrupt(f"stopped after iteration {iteration}, checkpointed")
