"""The local backend's worker processes: one thread each, SIGINT left to the parent,
an exit as soon as the parent dies (however it died), and the parent's way to stop
them at once. :class:`agents.evaluation.backends.LocalBackend` starts and stops them."""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import signal
import threading
import time
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from typing import Any

__all__ = [
    "PARENT_POLL_S",
    "exit_with_parent",
    "pool_worker_init",
    "quiet_parent_warnings",
    "SignalsDeferred",
    "sigint_blocked",
    "stop_workers",
    "worker_init",
]


def worker_init() -> None:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:  # pragma: no cover - torch is a dependency
        pass


def quiet_parent_warnings() -> None:
    """In a worker process: no margins warning (the parent built every policy before
    the first episode and has given it once; :mod:`agents.policies.scripted`)."""
    import warnings

    from agents.policies.scripted import UntunedMarginsWarning

    warnings.simplefilter("ignore", UntunedMarginsWarning)


PARENT_POLL_S = 0.5
"""How often a worker checks that its parent is alive (s)."""


def exit_with_parent(poll_s: float = PARENT_POLL_S) -> None:
    """In a worker process: end it (``os._exit``) as soon as its parent is gone.
    A daemon thread waits on the parent's death pipe that ``spawn`` hands every
    child (readable once the parent has died, however it died), and every
    ``poll_s`` also compares ``os.getppid()`` with the parent's pid (where there
    is no such pipe). Without it a worker blocked on the job queue outlives a
    parent killed by SIGKILL, and keeps the resource tracker alive with it."""
    parent = mp.parent_process()
    pid = parent.pid if parent is not None and parent.pid else os.getppid()

    def watch() -> None:
        while True:
            if parent is not None:
                parent.join(poll_s)  # returns early when the parent dies
                gone = not parent.is_alive()
            else:  # pragma: no cover - not started by multiprocessing
                time.sleep(poll_s)
                gone = False
            if gone or os.getppid() != pid:
                os._exit(1)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


def pool_worker_init() -> None:
    """Initializer of the worker processes: one thread each, SIGINT ignored (the
    parent stops the workers; see :func:`sigint_blocked`), SIGTERM at its default
    (the parent's way to end them), an exit when the parent dies, no repeated
    warnings."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM})
    exit_with_parent()
    worker_init()
    quiet_parent_warnings()


@contextlib.contextmanager
def sigint_blocked() -> Iterator[None]:
    """Block SIGINT and SIGTERM in this thread while the pool spawns its workers:
    they inherit the mask, so a Ctrl-C cannot hit them before
    :func:`pool_worker_init` ignores it, and here a signal is delivered (not
    lost) when the block ends."""
    if not hasattr(signal, "pthread_sigmask"):  # pragma: no cover - not POSIX
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


class SignalsDeferred:
    """While in force (a context manager, main thread only), SIGINT and SIGTERM are
    recorded instead of handled; :meth:`check` then hands the first one to the handler
    that was in force before (Ctrl-C's ``KeyboardInterrupt``, or
    :func:`agents.evaluation.ends.sigterm_interrupts`' ``Terminated``) at a point of the
    caller's choosing. The pool's loop checks between waits, so the exception is never
    raised inside ``concurrent.futures`` (a ``submit`` holding the executor's locks,
    which ``shutdown`` then waits for) or inside the caller's per-result code. In
    another thread it does nothing (signals reach only the main thread)."""

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self) -> None:
        self._old: dict[int, Any] = {}
        self._seen: list[int] = []

    def _record(self, signum: int, _frame: Any) -> None:
        self._seen.append(signum)

    def __enter__(self) -> SignalsDeferred:
        if threading.current_thread() is threading.main_thread():
            for sig in self.SIGNALS:
                self._old[sig] = signal.signal(sig, self._record)
        return self

    def _restore(self) -> None:
        for sig, old in self._old.items():
            signal.signal(sig, old)
        self._old = {}

    def __exit__(self, exc_type: object, *exc: object) -> None:
        try:
            if exc_type is None:
                self.check()  # a signal that came in after the last check is not lost
        finally:
            self._restore()

    def check(self) -> None:
        """Handle the first signal recorded so far, as its own handler would have."""
        if not self._seen:
            return
        signum, old = self._seen[0], self._old.get(self._seen[0])
        self._seen.clear()
        self._restore()
        if callable(old):
            old(signum, None)
        elif signum == signal.SIGINT and old != signal.SIG_IGN:
            raise KeyboardInterrupt
        elif old == signal.SIG_DFL:  # SIGTERM at its default: end as it would have
            signal.signal(signum, signal.SIG_DFL)
            os.kill(os.getpid(), signum)


def stop_workers(pool: ProcessPoolExecutor, grace_s: float = 1.0) -> None:
    """Drop the queued chunks and end the workers now (SIGTERM, then SIGKILL
    after ``grace_s``), instead of waiting for every submitted chunk."""
    # ProcessPoolExecutor has no public way to end its workers before Python 3.14
    # (terminate_workers); its _processes mapping is stable since 3.2.
    procs = list((getattr(pool, "_processes", None) or {}).values())
    for proc in procs:
        proc.terminate()
    pool.shutdown(wait=False, cancel_futures=True)
    deadline = time.monotonic() + grace_s
    for proc in procs:
        proc.join(max(0.0, deadline - time.monotonic()))
        if proc.is_alive():
            proc.kill()
            proc.join(grace_s)
