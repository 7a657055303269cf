"""Where episodes run: worker processes on this machine, or tasks on a Ray cluster.

A backend takes jobs ``(key, args)`` and a module-level function ``fn``, runs
``fn(*args)`` for every job and hands each output to ``take(key, output)`` as it
arrives, in any order. Every job carries its own episode indices and seeds, so
the results do not depend on the backend, the number of workers or the order in
which jobs finish: the same seeds give identical episodes on both backends.

* :class:`LocalBackend` (``--backend local``, the default): one worker runs the
  jobs in this process; more run them in ``spawn``-ed processes that ignore
  SIGINT, and Ctrl-C ends them at once (:mod:`agents.evaluation.run`).
* :class:`RayBackend` (``--backend ray [--address ADDR]``): every job is a Ray
  task of one CPU. Without an address a private local Ray instance of
  ``--workers`` CPUs is started (and stopped afterwards); with ``--address auto``
  or ``HOST:PORT`` the jobs go to a running cluster (``ray start --head`` on one
  machine, ``ray start --address HOST:PORT`` on the others). Workers import
  ``ship_landing_env`` themselves to register its ids (Gymnasium's registry does
  not travel with a task), so every node needs this package installed. Ctrl-C
  cancels the submitted tasks.

Ray is optional: it is imported only by :class:`RayBackend`, and a missing Ray
is reported as a one-line error naming the ``[ray]`` extra.
"""

from __future__ import annotations

import contextlib
import importlib.util
import logging
import multiprocessing as mp
import os
import signal
import socket
import time
from collections.abc import Callable, Hashable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any, Protocol

__all__ = [
    "ADDRESS_HELP",
    "BACKENDS",
    "BACKEND_HELP",
    "RAY_EXTRA_HINT",
    "Backend",
    "LocalBackend",
    "RayBackend",
    "check_ray_address",
    "make_backend",
    "ray_available",
]

BACKENDS: tuple[str, ...] = ("local", "ray")
BACKEND_HELP = (
    "where the episodes run: local (worker processes on this machine, the default) or ray "
    "(Ray tasks: a private local Ray instance of --workers CPUs, or the cluster at --address)"
)
ADDRESS_HELP = (
    "with --backend ray: the Ray cluster to use, 'auto' (the cluster started on this machine "
    "by 'ray start --head') or HOST:PORT of its head node (default: start a local instance)"
)
RAY_EXTRA_HINT = "install the [ray] extra: pip install 'ship-landing-env[ray]'"

Job = tuple[Hashable, tuple[Any, ...]]
Take = Callable[[Any, Any], None]


# --- the worker processes -----------------------------------------------------------
def worker_init() -> None:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:  # pragma: no cover - torch is a dependency
        pass


def _quiet_parent_warnings() -> None:
    """In a worker process: no margins warning (the parent built every policy before
    the first episode and has given it once; :mod:`agents.policies.scripted`)."""
    import warnings

    from agents.policies.scripted import UntunedMarginsWarning

    warnings.simplefilter("ignore", UntunedMarginsWarning)


def _pool_worker_init() -> None:
    """Initializer of the worker processes: one thread each, SIGINT ignored (the
    parent stops the workers; see :func:`_sigint_blocked`), no repeated warnings."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    worker_init()
    _quiet_parent_warnings()


@contextlib.contextmanager
def _sigint_blocked() -> Iterator[None]:
    """Block SIGINT in this thread while the pool spawns its workers: they inherit
    the mask, so a Ctrl-C cannot hit them before :func:`_pool_worker_init`
    ignores it, and here it is delivered (not lost) when the block ends."""
    if not hasattr(signal, "pthread_sigmask"):  # pragma: no cover - not POSIX
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _stop_workers(pool: ProcessPoolExecutor, grace_s: float = 1.0) -> None:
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


class Backend(Protocol):
    """Runs jobs; see the module docstring."""

    name: str

    def run(self, fn: Callable[..., Any], jobs: Sequence[Job], take: Take) -> None:
        """``take(key, fn(*args))`` for every job ``(key, args)``, as each finishes.
        Any exception (Ctrl-C included) stops the outstanding jobs, then propagates."""
        ...

    def start(self) -> None:
        """Get ready before the first job (connect to Ray); a bad address or a
        cluster that refuses this machine raises ``ValueError`` here."""
        ...

    def describe(self) -> str:
        """A few words for the command's summary line (e.g. ``2 local workers``)."""
        ...

    def close(self) -> None:
        """Release what the backend started (a local Ray instance)."""
        ...


class LocalBackend:
    """``workers`` processes on this machine (1: this process)."""

    name = "local"

    def __init__(self, workers: int = 1) -> None:
        if workers < 1:
            raise ValueError(f"workers: must be >= 1, got {workers}")
        self.workers = int(workers)

    def run(self, fn: Callable[..., Any], jobs: Sequence[Job], take: Take) -> None:
        if self.workers == 1:
            worker_init()
            for key, args in jobs:
                take(key, fn(*args))
            return
        ctx = mp.get_context("spawn")
        pool = ProcessPoolExecutor(self.workers, mp_context=ctx, initializer=_pool_worker_init)
        try:
            with _sigint_blocked():  # the workers are spawned by the first submits
                futs = {pool.submit(fn, *args): key for key, args in jobs}
            for fut in as_completed(futs):
                take(futs[fut], fut.result())
        except BaseException:
            _stop_workers(pool)
            raise
        pool.shutdown()

    def start(self) -> None:
        pass

    def describe(self) -> str:
        return f"{self.workers} local worker{'s' if self.workers != 1 else ''}"

    def close(self) -> None:
        pass

    def __enter__(self) -> LocalBackend:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def ray_available() -> bool:
    """Whether Ray can be imported here."""
    return importlib.util.find_spec("ray") is not None


def _import_ray() -> Any:
    if not ray_available():
        raise ValueError(f"--backend ray: Ray is not installed; {RAY_EXTRA_HINT}")
    import ray

    return ray


def _ray_job(fn: Callable[..., Any], *args: Any) -> Any:
    """What a Ray task runs: one thread per worker and no repeated warnings, as in
    the local processes."""
    worker_init()
    _quiet_parent_warnings()
    return fn(*args)


def _split_address(address: str) -> tuple[str, int]:
    text = address.split("://", 1)[1] if "://" in address else address
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ValueError(
            f"--address: {address!r} is not 'auto' or HOST:PORT (e.g. 10.0.0.5:6379, "
            "the address `ray start --head` prints)"
        )
    return host.strip("[]"), int(port)


def _auto_address() -> str:
    """The address ``auto`` stands for: ``RAY_ADDRESS``, or the cluster that
    ``ray start --head`` recorded on this machine."""
    import os

    if os.environ.get("RAY_ADDRESS") and os.environ["RAY_ADDRESS"] != "auto":
        return os.environ["RAY_ADDRESS"]
    try:  # Ray's own lookup (a private module, stable across 2.x)
        from ray._private.services import canonicalize_bootstrap_address

        found = canonicalize_bootstrap_address("auto")
    except ImportError:  # pragma: no cover - another Ray layout: let ray.init decide
        return "auto"
    except ConnectionError:
        found = None
    if not found:
        raise ValueError(
            "--address auto: no Ray cluster is running on this machine; start one with "
            "`ray start --head` (or give HOST:PORT of a head node)"
        )
    return str(found)


def check_ray_address(address: str, timeout_s: float = 5.0) -> str:
    """The cluster address behind ``address``, after checking that its head node
    accepts connections (``ray.init`` would retry an unreachable address for
    minutes). Raises ``ValueError`` naming ``--address``."""
    resolved = _auto_address() if address == "auto" else address
    if resolved == "auto":  # pragma: no cover - see _auto_address
        return resolved
    host, port = _split_address(resolved)
    try:
        with socket.create_connection((host, port), timeout=timeout_s):
            pass
    except OSError as err:
        shown = address if resolved == address else f"{address} ({resolved})"
        raise ValueError(
            f"--address: cannot reach a Ray head node at {shown}: {err.strerror or err}; "
            "start one there with `ray start --head`, or check the host and port"
        ) from None
    return resolved


class RayBackend:
    """Jobs as Ray tasks (one CPU each), at most ``max_in_flight`` submitted at once
    (default: twice the cluster's CPUs), so Ctrl-C has little to cancel. An
    ``address`` is checked for a reachable head node here, before any episode;
    Ray itself starts (or joins the cluster) at the first :meth:`run`. A Ray
    already initialised in this process is used as it is, and left running."""

    name = "ray"

    def __init__(
        self, address: str | None = None, num_cpus: int | None = None, max_in_flight: int = 0
    ) -> None:
        self._ray = _import_ray()
        self.address = address
        self._resolved = check_ray_address(address) if address else None
        self.num_cpus = num_cpus
        self.max_in_flight = int(max_in_flight)
        self._owned = False  # whether close() shuts Ray down
        self._started = False  # whether this backend started (or joined) Ray
        self._cpus = 0

    def start(self) -> None:
        self._connect()

    def _connect(self) -> Any:
        ray = self._ray
        if not ray.is_initialized():
            quiet = {"logging_level": logging.WARNING, "log_to_driver": False}
            if self._resolved:
                try:
                    ray.init(address=self._resolved, **quiet)
                except ConnectionError as err:
                    first = str(err).strip().splitlines()[0] if str(err).strip() else ""
                    raise ValueError(
                        f"--address: cannot join the Ray cluster at {self.address}: {first} "
                        "(this machine needs the cluster's Ray and Python versions, and its "
                        "auth token in ~/.ray/auth_token: `ray get-auth-token` on the head)"
                    ) from None
            else:
                ray.init(address="local", num_cpus=self.num_cpus, include_dashboard=False, **quiet)
            self._owned = self._started = True
        self._cpus = max(1, int(ray.cluster_resources().get("CPU", 1)))
        return ray

    def run(self, fn: Callable[..., Any], jobs: Sequence[Job], take: Take) -> None:
        ray = self._connect()
        task = ray.remote(num_cpus=1)(_ray_job)
        window = self.max_in_flight or 2 * self._cpus
        todo = iter(jobs)
        pending: dict[Any, Hashable] = {}

        def submit() -> None:
            job = next(todo, None)
            if job is not None:
                pending[task.remote(fn, *job[1])] = job[0]

        try:
            for _ in range(window):
                submit()
            while pending:
                done, _ = ray.wait(list(pending), num_returns=1)
                for ref in done:
                    key = pending.pop(ref)
                    take(key, ray.get(ref))
                    submit()
        except BaseException:
            for ref in pending:
                try:
                    ray.cancel(ref, force=True)
                except Exception:  # pragma: no cover - a task that finished meanwhile
                    pass
            raise

    def describe(self) -> str:
        if self.address:
            where = f"the Ray cluster at {self.address}"
        elif self._started:
            where = "a local Ray instance"
        else:
            where = "the Ray instance this process had started"
        return where + (f" of {self._cpus} CPUs" if self._cpus else "")

    def close(self) -> None:
        if self._owned and self._ray.is_initialized():
            self._ray.shutdown()
        self._owned = False

    def __enter__(self) -> RayBackend:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def make_backend(name: str, address: str | None = None, workers: int = 1) -> Backend:
    """The backend of ``--backend name [--address address]``; ``ValueError`` naming
    the flag for a bad combination or a missing Ray (checked before any episode)."""
    if name not in BACKENDS:
        raise ValueError(f"--backend: must be one of {', '.join(BACKENDS)}, got {name!r}")
    if name == "local":
        if address:
            raise ValueError("--address: only with --backend ray")
        return LocalBackend(workers)
    if address is not None and not address.strip():
        raise ValueError("--address: empty; give 'auto' or HOST:PORT")
    return RayBackend(address or None, num_cpus=workers)
