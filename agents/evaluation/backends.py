"""Where episodes run: worker processes on this machine, or tasks on a Ray cluster.

A backend takes jobs ``(key, args)`` and a module-level function ``fn``, runs
``fn(*args)`` for every job and hands each output to ``take(key, output)`` as it
arrives, in any order. Every job carries its own episode indices and seeds, so
the results do not depend on the backend, the number of workers or the order in
which jobs finish: the same seeds give identical episodes on both backends.

* :class:`LocalBackend` (``--backend local``, the default): one worker runs the
  jobs in this process; more run them in ``spawn``-ed processes that ignore
  SIGINT, and Ctrl-C (or SIGTERM) ends them at once (:mod:`agents.evaluation.run`).
  A worker also ends by itself within a second when the parent dies without
  stopping it (SIGKILL): a thread waits on the parent's death pipe and polls
  ``os.getppid()`` (:mod:`agents.evaluation.workers`), and the resource tracker,
  which only the parent and the workers hold open, then ends too.
* :class:`RayBackend` (``--backend ray [--address ADDR]``): every job is a Ray
  task of one CPU. Without an address a private local Ray instance of
  ``--workers`` CPUs is started (and stopped afterwards); with ``--address auto``
  or ``HOST:PORT`` the jobs go to a running cluster (``ray start --head`` on one
  machine, ``ray start --address HOST:PORT`` on the others). Workers import
  ``ship_landing_env`` themselves to register its ids (Gymnasium's registry does
  not travel with a task), so every node needs this package installed. Ctrl-C
  cancels the submitted tasks.

Both backends hold at most a few jobs per worker in flight and take the next job
from ``jobs`` only when one finishes, so ``jobs`` may be a lazy sequence and the
memory does not grow with the number of jobs. A job that raises is reported as
:class:`JobFailed` (the job's key and arguments, and the error in one line); a
worker process that died, or a lost Ray node (:class:`BackendLost`), end the run
the same way, after the outstanding jobs are stopped.

Ray is optional: it is imported only by :class:`RayBackend`, and a missing Ray
is reported as a one-line error naming the ``[ray]`` extra.
"""

from __future__ import annotations

import importlib.util
import logging
import multiprocessing as mp
import os
import socket
from collections.abc import Callable, Hashable, Iterable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Protocol

from agents.evaluation.workers import (
    SignalsDeferred,
    pool_worker_init,
    quiet_parent_warnings,
    sigint_blocked,
    stop_workers,
    worker_init,
)

__all__ = [
    "ADDRESS_HELP",
    "BACKENDS",
    "BACKEND_HELP",
    "RAY_EXTRA_HINT",
    "Backend",
    "BackendLost",
    "JobFailed",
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

SIGNAL_POLL_S = 0.05
"""How often the local pool's loop looks for a deferred Ctrl-C or SIGTERM (s)."""

IN_FLIGHT_PER_WORKER = 4
"""Jobs submitted ahead per worker (local processes): enough to keep every worker
busy while the parent takes results, few enough that memory stays flat."""


def _one_line(err: BaseException) -> str:
    """``Type: message``, first line of the message only."""
    text = str(err).strip().splitlines()
    return f"{type(err).__name__}: {text[0]}" if text else type(err).__name__


class JobFailed(Exception):
    """A job raised, or the worker running it died: ``key`` and ``args`` of the
    job, ``detail`` the error in one line (the original is the ``__cause__``)."""

    def __init__(
        self,
        key: Hashable,
        args: tuple[Any, ...],
        detail: str,
        in_flight: list[tuple[Any, ...]] | None = None,
    ) -> None:
        super().__init__(detail)
        self.key, self.args_, self.detail = key, args, detail
        self.in_flight = in_flight
        """For a worker process that died: the arguments of every job then in
        flight (which one it ran is not known); None otherwise."""


class BackendLost(Exception):
    """The backend itself failed (a Ray node died); the message is one line."""


class Backend(Protocol):
    """Runs jobs; see the module docstring."""

    name: str

    def run(self, fn: Callable[..., Any], jobs: Iterable[Job], take: Take) -> None:
        """``take(key, fn(*args))`` for every job ``(key, args)``, as each finishes,
        with at most a few jobs per worker taken from ``jobs`` at a time. A job
        that raises gives :class:`JobFailed`; any exception (Ctrl-C included)
        stops the outstanding jobs, then propagates."""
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
    """``workers`` processes on this machine (1: this process), at most
    ``max_in_flight`` jobs submitted at once (default
    :data:`IN_FLIGHT_PER_WORKER` per worker)."""

    name = "local"

    def __init__(self, workers: int = 1, max_in_flight: int = 0) -> None:
        if workers < 1:
            raise ValueError(f"workers: must be >= 1, got {workers}")
        self.workers = int(workers)
        self.max_in_flight = int(max_in_flight) or IN_FLIGHT_PER_WORKER * self.workers

    def run(self, fn: Callable[..., Any], jobs: Iterable[Job], take: Take) -> None:
        if self.workers == 1:
            worker_init()
            for key, args in jobs:
                try:
                    out = fn(*args)
                except Exception as err:
                    raise JobFailed(key, args, _one_line(err)) from err
                take(key, out)
            return
        ctx = mp.get_context("spawn")
        pool = ProcessPoolExecutor(self.workers, mp_context=ctx, initializer=pool_worker_init)
        todo = iter(jobs)
        pending: dict[Future[Any], Job] = {}

        def submit() -> bool:
            job = next(todo, None)
            if job is None:
                return False
            pending[pool.submit(fn, *job[1])] = job
            return True

        try:
            with SignalsDeferred() as signals:  # Ctrl-C lands between waits, below
                with sigint_blocked():  # the workers are spawned by the first submits
                    while len(pending) < self.max_in_flight and submit():
                        pass
                self._collect(pending, submit, take, signals)
        except BaseException:
            stop_workers(pool)
            raise
        pool.shutdown()

    def _collect(
        self,
        pending: dict[Future[Any], Job],
        submit: Callable[[], bool],
        take: Take,
        signals: SignalsDeferred,
    ) -> None:
        """Hand every finished job to ``take`` and submit the next, until none is left;
        a deferred Ctrl-C or SIGTERM is raised at each wait's end."""
        while pending:
            signals.check()
            done, _ = wait(pending, timeout=SIGNAL_POLL_S, return_when=FIRST_COMPLETED)
            signals.check()
            for fut in done:
                key, args = pending.pop(fut)
                try:
                    out = fut.result()
                except BrokenProcessPool as err:
                    detail = "a worker process died (killed, out of memory, or a crash)"
                    others = [a for _, a in pending.values()]
                    raise JobFailed(key, args, detail, [args, *others]) from err
                except Exception as err:
                    raise JobFailed(key, args, _one_line(err)) from err
                take(key, out)
            while len(pending) < self.max_in_flight and submit():
                pass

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
    quiet_parent_warnings()
    return fn(*args)


RAY_LOST_ERRORS = (
    "LocalRayletDiedError",
    "NodeDiedError",
    "RaySystemError",
    "WorkerCrashedError",
    "ObjectLostError",
    "OwnerDiedError",
)
"""Ray's exceptions (by class name) that mean a node, worker or object was lost
rather than a job raising: the run ends with :class:`BackendLost`, or, for a
worker that crashed running one job, :class:`JobFailed` naming it."""


def ray_failure(
    err: BaseException, key: Hashable | None = None, args: tuple[Any, ...] | None = None
) -> JobFailed | BackendLost | None:
    """What a Ray exception means for the run: :class:`JobFailed` for a task that
    raised (``RayTaskError``, the task's own error in one line) or whose worker
    crashed, :class:`BackendLost` for a lost node (a raylet that died), None for
    anything else (re-raised as it is). Picks by class name, so Ray need not be
    importable to test it."""
    names = {k.__name__ for k in type(err).__mro__}
    if "RayTaskError" in names:
        cause = getattr(err, "cause", None)
        detail = _one_line(cause) if isinstance(cause, BaseException) else _one_line(err)
        if key is not None and args is not None:
            return JobFailed(key, args, detail)
        return BackendLost(f"--backend ray: a task failed: {detail}")
    lost = names & set(RAY_LOST_ERRORS)
    if not lost:
        return None
    if "WorkerCrashedError" in names and key is not None and args is not None:
        return JobFailed(key, args, "the Ray worker running it died (WorkerCrashedError)")
    first = str(err).strip().splitlines()
    why = f": {first[0][:200]}" if first else ""
    return BackendLost(
        f"--backend ray: the Ray node running the episodes was lost ({sorted(lost)[0]}{why})"
    )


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

    def run(self, fn: Callable[..., Any], jobs: Iterable[Job], take: Take) -> None:
        ray = self._connect()
        task = ray.remote(num_cpus=1)(_ray_job)
        window = self.max_in_flight or 2 * self._cpus
        todo = iter(jobs)
        pending: dict[Any, Job] = {}

        def submit() -> None:
            job = next(todo, None)
            if job is not None:
                pending[task.remote(fn, *job[1])] = job

        try:
            for _ in range(window):
                submit()
            while pending:
                done, _ = ray.wait(list(pending), num_returns=1)
                for ref in done:
                    key, args = pending.pop(ref)
                    try:
                        out = ray.get(ref)
                    except Exception as err:
                        job_failure = ray_failure(err, key, args)
                        if job_failure is None:
                            raise
                        raise job_failure from err
                    take(key, out)
                    submit()
        except BaseException as err:
            failure: BaseException = err
            if isinstance(err, Exception) and not isinstance(err, (JobFailed, BackendLost)):
                failure = ray_failure(err) or err
            if not isinstance(failure, BackendLost):  # a lost node has nothing to cancel
                for ref in pending:
                    try:
                        ray.cancel(ref, force=True)
                    except Exception:  # pragma: no cover - a task that finished meanwhile
                        pass
            if failure is err:
                raise
            raise failure from err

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
