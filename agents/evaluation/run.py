"""Seeded, parallel evaluation of landing policies.

Episode ``i`` of an evaluation with seed ``S`` resets the environment with
:func:`episode_seed` ``(S, i)`` — the same seas for every policy. Episodes are
split into small chunks and run in worker processes (``spawn``), or as Ray tasks
(:mod:`agents.evaluation.backends`); each result carries its episode index, so
the scores do not depend on the number of workers or on the backend.

Ctrl-C (``KeyboardInterrupt``) stops the workers at once and raises
:class:`EvaluationInterrupted`, which carries the episodes finished so far. The
workers ignore SIGINT themselves (a terminal sends it to the whole process
group), so only the parent decides how they stop. SIGTERM ends a run the same
way when :func:`sigterm_interrupts` is in force (``ship-landing`` does so): it
raises :class:`Terminated`, a ``KeyboardInterrupt``, and the interruption's
:attr:`~EvaluationInterrupted.exit_status` is 143 instead of 130.

An episode that raises in a worker (or a worker that dies, or a lost Ray node)
ends the run with :class:`EvaluationFailed`: the episodes finished so far, and
a one-line message naming the policy, the env, the episode index and its seed.

The jobs are a lazy sequence (:class:`Jobs`) that the backend reads a few at a
time, so memory does not grow with the number of episodes beyond their results.
"""

from __future__ import annotations

import time
from bisect import bisect_right
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from tqdm import tqdm

from agents.evaluation.backends import Backend, BackendLost, JobFailed, LocalBackend
from agents.evaluation.ends import (
    SIGINT_STATUS,
    SIGTERM_STATUS,
    EvaluationFailed,
    EvaluationInterrupted,
    Terminated,
    interrupt_status,
    sigterm_interrupts,
)
from agents.evaluation.scoring import EXTRA_INFO, TOUCHDOWN_STATS, EpisodeResult
from agents.evaluation.seeding import episode_seed

__all__ = [
    "SIGINT_STATUS",
    "SIGTERM_STATUS",
    "EpisodeFailed",
    "EpisodeTrace",
    "EvalSpec",
    "EvaluationFailed",
    "EvaluationInterrupted",
    "Jobs",
    "Terminated",
    "env_kwarg_names",
    "episode_seed",
    "evaluate_policy_episodes",
    "make_eval_env",
    "run_chunk",
    "run_episode",
    "run_specs",
    "sigterm_interrupts",
]


@dataclass(frozen=True, eq=False)
class EvalSpec:
    """One policy on one environment configuration (picklable, sent to workers)."""

    policy: str
    env_id: str
    sea: str | None = None
    """A deck-motion preset name; None (the default) is the id's registered sea."""
    env_kwargs: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.sea is None:
            object.__setattr__(self, "sea", registered_sea(self.env_id))  # frozen

    def key(self) -> str:
        """A stable identity for caching (the kwargs by ``repr``)."""
        return repr((self.policy, self.env_id, self.sea, sorted(self.env_kwargs.items())))


@dataclass
class EpisodeTrace:
    """Per-step record of one episode, for plots (sim time in s)."""

    time_s: list[float] = field(default_factory=list)
    height_over_pad_m: list[float] = field(default_factory=list)
    commit_time_s: float | None = None
    forecast_at_commit: np.ndarray | None = None
    forecast_dt_s: float = 0.5
    forecast_age_s: float = 0.0
    touchdown_time_s: float | None = None
    outcome: str = ""
    deck: Any = None
    deck_t0_s: float = 0.0
    episode_s: float = 0.0
    touchdown_height_m: float = 0.0
    lever_arm: tuple[float, float] = (0.0, 0.0)
    criteria: Any = None
    sink_rate_mps: list[float] = field(default_factory=list)
    """Observed UAV sink rate relative to the pad point per step (m/s, + down)."""
    max_sink_rate_mps: float | None = None
    """The env's hard-landing limit (``landing_criteria.max_sink_rate_mps``)."""
    touchdown_sink_rate_mps: float | None = None
    """The judged sink rate at touchdown (``info["touchdown"]``), signed."""
    has_wind: bool = False
    """Whether the env observes the wind over the deck (envs with ``wind``)."""
    wind_over_deck_mps: list[float] = field(default_factory=list)
    """The anemometer's wind-over-deck speed per step (m/s; empty without wind)."""
    wind_from_deg: list[float] = field(default_factory=list)
    """The direction it comes from per step (° off the bow, + from port)."""
    _facts: Any = None
    _descending: bool = False


def env_kwarg_names(env_id: str) -> tuple[str, ...]:
    """The keyword arguments ``gym.make(env_id, ...)`` passes on to the env: a
    ShipLanding class's ``accepted_keywords()``; for another entry point, the
    parameters of its ``__init__``, following ``**kwargs`` up the bases."""
    import importlib
    import inspect

    import gymnasium as gym

    import ship_landing_env  # noqa: F401  (registers the environments)

    entry = gym.spec(env_id).entry_point
    if isinstance(entry, str):
        module, _, attr = entry.partition(":")
        entry = getattr(importlib.import_module(module), attr)
    if isinstance(entry, type) and hasattr(entry, "accepted_keywords"):
        return tuple(entry.accepted_keywords())
    if isinstance(entry, type):
        inits = [vars(k)["__init__"] for k in entry.__mro__ if "__init__" in vars(k)]
    else:
        inits = [entry]
    kinds = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)
    names: list[str] = []
    for init in inits:
        params = inspect.signature(init).parameters.values()
        names += [p.name for p in params if p.kind in kinds and p.name not in ("self", *names)]
        if not any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params):
            break
    return tuple(names)


def registered_sea(env_id: str) -> str:
    """The sea an env id flies over unless told otherwise (its registered ``sea``)."""
    import gymnasium as gym

    import ship_landing_env  # noqa: F401  (registers the environments)
    from ship_landing_env.deck.registry import DEFAULT_SEA

    return str(gym.spec(env_id).kwargs.get("sea", DEFAULT_SEA))


def make_eval_env(spec: EvalSpec) -> Any:
    """``gym.make`` the spec's environment, with the keywords the policy's registry
    entry asks for (``oracle``: the oracle forecast)."""
    import gymnasium as gym

    import ship_landing_env  # noqa: F401  (registers the environments)
    from agents.policies.registry import policy_env_kwargs

    kwargs = dict(spec.env_kwargs)
    kwargs.setdefault("sea", spec.sea)
    if kwargs["sea"] != registered_sea(spec.env_id):  # another sea: not the id's options
        kwargs.setdefault("sea_options", None)
    kwargs.update(policy_env_kwargs(spec.policy))
    return gym.make(spec.env_id, **kwargs)


def run_episode(
    env: Any, policy: Any, episode: int, seed: int, trace: EpisodeTrace | None = None
) -> EpisodeResult:
    """Run one episode to its end; fill ``trace`` when given."""
    from agents import envinfo

    t_start = time.perf_counter()
    obs, info = env.reset(seed=seed)
    deck_t0, deck_start = _sea_at_start(env)
    if hasattr(policy, "reset"):
        policy.reset()
    start = np.array([True])
    steps = 0
    sea = envinfo.sea_label(env)
    committed = envinfo.committed_index(env)
    was_committed, commit_time = False, None
    if trace is not None:
        envinfo.fill_trace_start(env, trace)
    while True:
        action, _ = policy.predict(obs, episode_start=start, deterministic=True)
        if trace is not None:
            envinfo.record_step(env, obs, action, trace)
        t_before = envinfo.sim_time(env) if committed is not None else 0.0
        obs, _, terminated, truncated, info = env.step(action)
        start = np.array([False])
        steps += 1
        if committed is not None:
            now = bool(obs[committed] > 0.5)
            if now and not was_committed:
                commit_time = t_before
            was_committed = now
        if terminated or truncated:
            break
    td = info.get("touchdown") or {}
    touchdown = {k: abs(float(td[src])) for k, src in TOUCHDOWN_STATS.items() if src in td}
    if "time_s" in td:
        touchdown["time_s"] = float(td["time_s"])
    if trace is not None:
        trace.outcome = str(info.get("outcome", ""))
        trace.touchdown_time_s = touchdown.get("time_s")
        if "sink_rate_mps" in td:
            trace.touchdown_sink_rate_mps = float(td["sink_rate_mps"])
    return EpisodeResult(
        episode=episode,
        seed=seed,
        outcome=str(info.get("outcome", "timeout")),
        is_success=bool(info.get("is_success", False)),
        steps=steps,
        sim_time_s=envinfo.sim_time(env),
        touchdown=touchdown,
        usable_rest=envinfo.sea_has_usable_rest(env),
        wall_s=time.perf_counter() - t_start,
        extra={k: float(info[k]) for k in EXTRA_INFO if k in info},
        sea=sea,
        commit_time_s=commit_time,
        deck_t0_s=deck_t0,
        deck_start=deck_start,
    )


def _sea_at_start(env: Any) -> tuple[float | None, tuple[float, float, float] | None]:
    """The sea's phase at the episode's start and the deck's [heave, pitch, roll]
    there (the deck model is a pure function of time: reading it changes nothing);
    None where the env does not expose them."""
    u = env.unwrapped
    t0, motion = getattr(u, "t0", None), getattr(getattr(u, "model", None), "motion", None)
    if t0 is None:
        return None, None
    if motion is None:
        return float(t0), None
    heave, pitch, roll = (float(v) for v in np.asarray(motion(float(t0)), dtype=float)[:3])
    return float(t0), (heave, pitch, roll)


WORKER_CACHE_SIZE = 16
"""Envs (with their policies) a worker keeps, least recently used first out: a
run of many specs (an envelope's cells) holds at most this many PyBullet worlds."""
_WORKER_CACHE: OrderedDict[str, tuple[Any, Any]] = OrderedDict()


def _env_and_policy(spec: EvalSpec) -> tuple[Any, Any]:
    """The worker's env and policy for ``spec``, built on first use and reused for
    the spec's later episodes. A reused env gives the episodes a fresh one gives
    (``tests/envs/test_api.py::test_a_reused_env_matches_a_fresh_one``), so results
    do not depend on which worker ran what before."""
    from agents.policies.registry import make_policy

    key = spec.key()
    if key in _WORKER_CACHE:
        _WORKER_CACHE.move_to_end(key)
        return _WORKER_CACHE[key]
    while len(_WORKER_CACHE) >= WORKER_CACHE_SIZE:
        old_env, _ = _WORKER_CACHE.popitem(last=False)[1]
        old_env.close()
    env = make_eval_env(spec)
    _WORKER_CACHE[key] = (env, make_policy(spec.policy, env))
    return _WORKER_CACHE[key]


class EpisodeFailed(Exception):
    """An episode raised in a worker; the message (one line) names the policy, the
    env, the episode index, its seed and the error. Picklable: it crosses from a
    worker process to the parent."""


def _spec_label(spec: EvalSpec) -> str:
    return f"policy {spec.policy} on {spec.env_id}"


def _fail_text(err: BaseException) -> str:
    text = str(err).strip().splitlines()
    return f"{type(err).__name__}: {text[0]}" if text else type(err).__name__


def run_chunk(
    spec: EvalSpec,
    episodes: Sequence[int],
    seed: int,
    trace_episodes: Sequence[int] = (),
    setup: Callable[[], None] | None = None,
) -> list[tuple[EpisodeResult, EpisodeTrace | None]]:
    """What a job runs in a worker: episodes ``episodes`` of ``spec``, episode ``i``
    reset with :func:`episode_seed` ``(seed, i)``; traces of ``trace_episodes``.
    Any error becomes :class:`EpisodeFailed` naming the episode and its seed."""
    if setup is not None:
        setup()
    try:
        env, policy = _env_and_policy(spec)
    except Exception as err:
        eps = ", ".join(map(str, episodes))
        raise EpisodeFailed(
            f"{_spec_label(spec)}: building the env and policy for episode {eps} failed: "
            f"{_fail_text(err)}"
        ) from err
    out = []
    for i in episodes:
        trace = EpisodeTrace() if i in trace_episodes else None
        s = episode_seed(seed, i)
        try:
            out.append((run_episode(env, policy, i, s, trace), trace))
        except Exception as err:
            raise EpisodeFailed(
                f"{_spec_label(spec)}: episode {i} (seed {s}) failed: {_fail_text(err)}"
            ) from err
    return out


CHUNK_EPISODES = 1
"""Episodes per job sent to a worker: results reach the parent per episode, so
an interrupted run keeps every finished episode (the cost, a few kB of pickles
per episode, did not show against episodes of 0.1-1 s)."""


class Jobs(Sequence[tuple[int, tuple[Any, ...]]]):
    """The jobs of :func:`run_specs`, computed when read: job ``k`` is ``(j, (spec,
    episodes, seed, trace_episodes, setup))`` for the ``k``-th chunk of
    :data:`CHUNK_EPISODES` episodes, spec by spec. Nothing is held per job, so a
    run of a million episodes costs no memory before its first result."""

    def __init__(
        self,
        specs: Sequence[EvalSpec],
        counts: Sequence[int],
        seeds: Sequence[int],
        trace_episodes: tuple[int, ...],
        setup: Callable[[], None] | None,
    ) -> None:
        self.specs, self.counts, self.seeds = list(specs), list(counts), list(seeds)
        self.trace_episodes, self.setup = trace_episodes, setup
        self._starts = [0]
        for n in self.counts:
            self._starts.append(self._starts[-1] + -(-n // CHUNK_EPISODES))

    def __len__(self) -> int:
        return self._starts[-1]

    def __getitem__(self, k: Any) -> Any:
        if isinstance(k, slice):
            return [self[i] for i in range(*k.indices(len(self)))]
        k = int(k) + (len(self) if int(k) < 0 else 0)
        if not 0 <= k < len(self):
            raise IndexError(f"job {k} of {len(self)}")
        j = bisect_right(self._starts, k) - 1
        i = (k - self._starts[j]) * CHUNK_EPISODES
        episodes = list(range(i, min(self.counts[j], i + CHUNK_EPISODES)))
        return (j, (self.specs[j], episodes, self.seeds[j], self.trace_episodes, self.setup))


def _failure_message(err: JobFailed, specs: Sequence[EvalSpec]) -> str:
    """One line naming the failed job: the worker's own message for an episode that
    raised, else the spec, its episodes and their seeds, and the error."""
    cause = err.__cause__
    if isinstance(cause, EpisodeFailed):
        return str(cause)

    def where(args: tuple[Any, ...]) -> str:
        spec, episodes, seed = args[:3]
        eps = ", ".join(f"episode {i} (seed {episode_seed(seed, i)})" for i in episodes)
        return f"{_spec_label(spec)}, {eps}"

    if err.in_flight:
        return f"{err.detail} while running one of: {'; '.join(map(where, err.in_flight))}"
    spec, episodes, seed = err.args_[:3]
    eps = ", ".join(f"episode {i} (seed {episode_seed(seed, i)})" for i in episodes)
    return f"{_spec_label(spec)}: {eps} failed: {err.detail}"


Collected = list[tuple[list[EpisodeResult], dict[int, EpisodeTrace]]]


def run_specs(
    specs: Sequence[EvalSpec],
    episodes: int | Sequence[int],
    seeds: Sequence[int],
    backend: Backend | None = None,
    trace_episodes: Sequence[int] = (),
    progress: bool = True,
    on_result: Callable[[int, EpisodeResult], None] | None = None,
    worker_setup: Callable[[], None] | None = None,
    desc: str = "episodes",
) -> Collected:
    """The one runner: episodes ``0 .. n-1`` of every spec ``j`` (``n`` is
    ``episodes``, or ``episodes[j]``), seeded from ``seeds[j]``, one job per
    :data:`CHUNK_EPISODES` on ``backend`` (default one local worker). Per spec (in
    order) its results sorted by episode and the traces of ``trace_episodes``;
    ``on_result(j, result)`` is called in this process as each episode arrives.

    Raises :class:`EvaluationInterrupted` on Ctrl-C (or SIGTERM under
    :func:`sigterm_interrupts`) and :class:`EvaluationFailed` when an episode
    raises, a worker dies or the backend is lost, each with the episodes finished
    so far; the backend has stopped its workers first. The jobs (:class:`Jobs`)
    are read a few at a time, so the memory is flat in the number of episodes."""
    counts = [episodes] * len(specs) if isinstance(episodes, int) else list(episodes)
    if len(counts) != len(specs) or len(seeds) != len(specs):
        raise ValueError("run_specs: one episode count and one seed per spec")
    results: list[list[EpisodeResult]] = [[] for _ in specs]
    traces: list[dict[int, EpisodeTrace]] = [{} for _ in specs]
    calls = Jobs(specs, counts, seeds, tuple(trace_episodes), worker_setup)
    bar = tqdm(total=sum(counts), desc=desc, disable=not progress, unit="ep")

    def take(j: int, chunk_out: list[tuple[EpisodeResult, EpisodeTrace | None]]) -> None:
        for res, tr in chunk_out:
            results[j].append(res)
            if tr is not None:
                traces[j][res.episode] = tr
            if on_result is not None:
                on_result(j, res)
        bar.update(len(chunk_out))

    def collected() -> Collected:
        return [(sorted(r, key=lambda e: e.episode), t) for r, t in zip(results, traces)]

    backend = backend if backend is not None else LocalBackend(1)
    try:
        if calls:
            backend.run(run_chunk, calls, take)
    except KeyboardInterrupt as stop:
        raise EvaluationInterrupted(collected(), exit_status=interrupt_status(stop)) from None
    except JobFailed as err:
        raise EvaluationFailed(collected(), _failure_message(err, specs)) from err
    except BackendLost as err:
        raise EvaluationFailed(collected(), str(err)) from err
    finally:
        bar.close()
    return collected()


def evaluate_policy_episodes(
    specs: Sequence[EvalSpec],
    episodes: int,
    seed: int,
    workers: int = 1,
    trace_episodes: Sequence[int] = (),
    progress: bool = True,
    on_result: Callable[[EvalSpec, EpisodeResult], None] | None = None,
    backend: Backend | None = None,
    worker_setup: Callable[[], None] | None = None,
) -> Collected:
    """Run ``episodes`` seeded episodes of every spec, all seeded from ``seed`` (the
    same seas for every policy); per spec (in order) its results sorted by episode
    and the traces of ``trace_episodes``. :func:`run_specs` with one seed.

    ``worker_setup``, a module-level function (it is pickled by name), runs in the
    worker before each chunk, e.g. to set the caller's warning filters there too;
    it must be cheap and safe to repeat.

    ``backend`` runs the chunks (:mod:`agents.evaluation.backends`); by default
    ``workers`` local processes. The results do not depend on it.

    Raises :class:`EvaluationInterrupted` (a ``KeyboardInterrupt``) on Ctrl-C,
    with the episodes finished so far; the workers are stopped first."""
    if episodes < 1:
        raise ValueError(f"episodes: must be >= 1, got {episodes}")
    if workers < 1:
        raise ValueError(f"workers: must be >= 1, got {workers}")
    report = None if on_result is None else (lambda j, res: on_result(specs[j], res))
    return run_specs(
        specs, episodes, [seed] * len(specs), backend or LocalBackend(workers), trace_episodes,
        progress, report, worker_setup,
    )  # fmt: skip
