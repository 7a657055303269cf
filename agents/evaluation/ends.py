"""How an evaluation run ends short of finishing: Ctrl-C (exit status 130), SIGTERM
(handled like Ctrl-C, 143) and a failed episode, each carrying what finished
(``partial``). :mod:`agents.evaluation.run` and the CLI raise and catch these."""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from typing import Any

__all__ = [
    "SIGINT_STATUS",
    "SIGTERM_STATUS",
    "EvaluationFailed",
    "EvaluationInterrupted",
    "Terminated",
    "interrupt_status",
    "sigterm_interrupts",
]


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread by :func:`sigterm_interrupts`' handler, so
    that a terminated run stops as on Ctrl-C (partial results, workers stopped)."""


SIGINT_STATUS = 130
"""Exit status of a run cut short by Ctrl-C (128 + SIGINT)."""
SIGTERM_STATUS = 143
"""Exit status of a run cut short by SIGTERM (128 + SIGTERM)."""


def _raise_terminated(signum: int, frame: Any) -> None:
    raise Terminated(f"terminated by signal {signum}")


@contextlib.contextmanager
def sigterm_interrupts() -> Iterator[None]:
    """While in force, SIGTERM raises :class:`Terminated` in the main thread (the
    previous handler is put back afterwards). Does nothing in another thread."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


class EvaluationInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM) during a run (:func:`evaluate_policy_episodes`,
    :func:`run_specs`, or :func:`agents.evaluation.envelope.run_envelope`).
    ``partial`` is what the function would have returned, holding only the
    episodes that finished; ``exit_status`` is 130 after Ctrl-C, 143 after SIGTERM."""

    def __init__(
        self, partial: Any, what: str = "evaluation", exit_status: int = SIGINT_STATUS
    ) -> None:
        super().__init__(
            f"{what} {'terminated' if exit_status == SIGTERM_STATUS else 'interrupted'}"
        )
        self.partial = partial
        self.exit_status = exit_status

    @property
    def terminated(self) -> bool:
        """Whether SIGTERM (not Ctrl-C) ended the run."""
        return self.exit_status == SIGTERM_STATUS


class EvaluationFailed(Exception):
    """An episode raised (in a worker or here), a worker died, or the backend was
    lost. ``partial`` is what the run would have returned, holding only the
    episodes that finished; the message (one line) says which episode failed."""

    def __init__(self, partial: Any, message: str) -> None:
        super().__init__(message)
        self.partial = partial
        self.message = message


def interrupt_status(stop: BaseException) -> int:
    return (
        SIGTERM_STATUS
        if isinstance(stop, Terminated)
        else getattr(stop, "exit_status", SIGINT_STATUS)
    )
