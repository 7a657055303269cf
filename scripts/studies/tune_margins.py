"""Choose the scripted rules' rest margins per environment on tuning seas.

For every env id, rule and grid point (``scale`` × ``lead_s = lag_s``, and
``vz_scale`` when ``--vz-scales`` is given) it flies ``episodes`` seeded episodes
(episode *i* resets with ``episode_seed(seed, i)``, as ``ship-landing evaluate``
does) with :class:`agents.policies.scripted.ScriptedPolicy` given those margins,
and scores them with :func:`agents.evaluation.scoring.summarize`. The seed is the
tuning seed 77; the reported evaluations use seed 2026, which tuning never sees.

The chosen setting per (env, rule) has the most successes; ties go to the fewest
failed touchdowns (every outcome but success and timeout), then to the shorter
median time to land. ``docs/eval/v1/tuning.md`` records the grid run for the
``-v1`` tables of ``agents/policies/margins.py``.

Run from the repository root: ``python -m scripts.studies.tune_margins`` (writes the
JSON after every finished setting; a rerun reuses the finished settings of the
same seed and episode count, and keeps the other settings already in the file,
so a refinement grid adds to the main one); ``--help`` lists the options.
"""

from __future__ import annotations

import itertools
import json
import multiprocessing as mp
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from agents.evaluation.scoring import EpisodeResult, summarize  # noqa: E402
from agents.jsontext import json_text  # noqa: E402
from agents.policies.rest_forecast import RestMargins  # noqa: E402

UNSAFE_EXCLUDED = ("success", "timeout")
"""Outcomes that are not a failed touchdown (the rest count as unsafe)."""


@dataclass
class Args:
    """Grid search of the scripted rules' rest margins on tuning seas (never on seed 2026)."""

    envs: tuple[str, ...] = ("ShipLanding/Landing-v1", "ShipLanding/Timing-v1")
    """Environment ids to tune on (each flies its own registered sea)."""
    rules: tuple[str, ...] = ("forecast", "oracle")
    """Scripted rules to tune (oracle runs on the env built with forecaster="oracle")."""
    scales: tuple[float, ...] = (0.8, 0.9, 0.98)
    """RestMargins.scale values: multiplier of the angle limits (and of the pad's vz limit)."""
    leads_s: tuple[float, ...] = (0.15, 0.3, 0.5)
    """RestMargins.lead_s = lag_s values: widening of the checked window on each side (s)."""
    vz_scales: tuple[float, ...] = ()
    """RestMargins.vz_scale values (multiplier of the pad's vz limit); empty: as scale."""
    spread_zs: tuple[float, ...] = ()
    """RestMargins.spread_z values (needs forecast_spread in --env-kwargs); empty: 0 only."""
    env_kwargs: str = "{}"
    """JSON of extra gym.make kwargs, e.g. '{"forecaster": "lstm_sea_long"}'."""
    episodes: int = 100
    """Episodes per setting."""
    seed: int = 77
    """Evaluation seed of the tuning seas (77; the reported tables use 2026)."""
    workers: int = 2
    """Worker processes."""
    chunk: int = 5
    """Episodes per job sent to a worker."""
    out: Path = field(default_factory=lambda: ROOT / "results" / "eval" / "v1" / "tuning.json")
    """JSON file of every setting's scores, rewritten after each finished setting."""
    resume: bool = True
    """Reuse the settings already in --out with the same seed and episode count."""


@dataclass(frozen=True)
class Setting:
    """One grid point of one rule on one environment."""

    env: str
    rule: str
    scale: float
    lead_s: float
    vz_scale: float | None
    spread_z: float = 0.0
    env_kwargs: str = "{}"
    """JSON of the extra gym.make kwargs (a string, so a Setting hashes)."""

    @classmethod
    def of(cls, r: dict[str, Any], env: str | None = None) -> Setting:
        """The setting of a JSON record (older records lack spread_z and env_kwargs)."""
        return cls(
            r["env"] if env is None else env, r["rule"], r["scale"], r["lead_s"], r["vz_scale"],
            r.get("spread_z", 0.0), r.get("env_kwargs", "{}"),
        )  # fmt: skip

    def margins(self) -> RestMargins:
        return RestMargins(self.scale, self.lead_s, self.lead_s, self.vz_scale, self.spread_z)

    def label(self) -> str:
        vz = "= scale" if self.vz_scale is None else f"{self.vz_scale:g}"
        z = f", spread_z {self.spread_z:g}" if self.spread_z else ""
        kw = "" if self.env_kwargs == "{}" else f", env {self.env_kwargs}"
        return f"scale {self.scale:g}, lead/lag {self.lead_s:g} s, vz_scale {vz}{z}{kw}"


def grid(args: Args) -> list[Setting]:
    """Every setting, env by env and rule by rule."""
    vzs: tuple[float | None, ...] = args.vz_scales or (None,)
    kwargs = json.dumps(parse_env_kwargs(args.env_kwargs), sort_keys=True)
    return [
        Setting(env, rule, s, lead, vz, z, kwargs)
        for env, rule, s, lead, vz, z in itertools.product(
            args.envs, args.rules, args.scales, args.leads_s, vzs, args.spread_zs or (0.0,)
        )
    ]


def parse_env_kwargs(text: str) -> dict[str, Any]:
    """``--env-kwargs``: a JSON object; ``ValueError`` naming the field otherwise."""
    try:
        kwargs = json.loads(text)
    except json.JSONDecodeError as e:
        raise ValueError(f"env_kwargs: not valid JSON ({e}): {text!r}") from None
    if not isinstance(kwargs, dict):
        raise ValueError(f"env_kwargs: expected a JSON object, got {text!r}")
    return kwargs


# --- worker side ------------------------------------------------------------------


def tuning_env(env_id: str, rule: str, env_kwargs: dict[str, Any] | None = None) -> Any:
    """The env a setting flies: the id's own registered sea (an Irregular id flies
    irregular seas) with ``env_kwargs`` on top, as ``ship-landing evaluate`` does."""
    from agents.evaluation.run import EvalSpec, make_eval_env

    spec = EvalSpec(rule, env_id, env_kwargs=dict(env_kwargs or {}))
    return make_eval_env(spec)


_ENVS: dict[tuple[str, str, str], Any] = {}


def _init_worker() -> None:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import torch

    torch.set_num_threads(1)


def _run_job(setting: Setting, episodes: list[int], seed: int) -> list[EpisodeResult]:
    from agents.envinfo import env_facts
    from agents.evaluation.run import episode_seed, run_episode
    from agents.policies.scripted import ScriptedPolicy

    key = (setting.env, setting.rule, setting.env_kwargs)
    if key not in _ENVS:
        _ENVS[key] = tuning_env(setting.env, setting.rule, json.loads(setting.env_kwargs))
    env = _ENVS[key]
    policy = ScriptedPolicy(setting.rule, env_facts(env), margins=setting.margins())
    return [run_episode(env, policy, i, episode_seed(seed, i)) for i in episodes]


# --- parent side ------------------------------------------------------------------


def score(setting: Setting, results: list[EpisodeResult], seed: int) -> dict[str, Any]:
    """The JSON record of one finished setting."""
    s = summarize(results, setting.rule, setting.env, "registered", seed)
    outcomes = {k: v for k, v in s.outcomes.items() if v}
    return {
        **asdict(setting),
        "lag_s": setting.lead_s,
        "episodes": s.episodes,
        "seed": seed,
        "successes": sum(r.is_success for r in results),
        "success_rate": s.success_rate,
        "success_ci95": list(s.success_ci95),
        "outcomes": outcomes,
        "unsafe": sum(v for k, v in outcomes.items() if k not in UNSAFE_EXCLUDED),
        "median_time_to_land_s": s.median_time_to_land_s,
        "worker_s": sum(r.wall_s for r in results),
    }


def _rank(successes: int, unsafe: int, median_s: float | None) -> tuple[float, float, float]:
    return (-successes, unsafe, median_s or float("inf"))


def choose_joint(records: list[dict[str, Any]]) -> dict[tuple[str, str], dict[str, Any]]:
    """One setting per (rule, env kwargs) for every env of the grid together (the
    margin tables are shared by a family's ids): the most successes summed over
    the envs, then the fewest unsafe touchdowns, then the shortest mean of the
    median times to land. Only settings flown on every env compete."""
    groups: dict[tuple[Setting, int, int], list[dict[str, Any]]] = {}
    for r in records:  # the same margins and kwargs on every env: env "" in the key
        groups.setdefault((Setting.of(r, env=""), r["episodes"], r["seed"]), []).append(r)
    envs = {r["env"] for r in records}
    best: dict[tuple[str, str], dict[str, Any]] = {}
    for (s, _, _), rows in groups.items():
        if {r["env"] for r in rows} != envs:
            continue
        times = [r["median_time_to_land_s"] for r in rows if r["median_time_to_land_s"]]
        joint: dict[str, Any] = {
            "rule": s.rule, "env_kwargs": s.env_kwargs, "scale": s.scale, "lead_s": s.lead_s,
            "lag_s": s.lead_s, "vz_scale": s.vz_scale, "spread_z": s.spread_z,
            "envs": sorted(envs), "successes": sum(r["successes"] for r in rows),
            "episodes": sum(r["episodes"] for r in rows), "unsafe": sum(r["unsafe"] for r in rows),
            "mean_median_time_to_land_s": sum(times) / len(times) if times else None,
        }  # fmt: skip
        b = best.get((s.rule, s.env_kwargs))
        rank = _rank(joint["successes"], joint["unsafe"], joint["mean_median_time_to_land_s"])
        if b is None or rank < _rank(b["successes"], b["unsafe"], b["mean_median_time_to_land_s"]):
            best[(s.rule, s.env_kwargs)] = joint
    return best


def choose(records: list[dict[str, Any]]) -> dict[tuple[str, str, str], dict[str, Any]]:
    """The chosen record per (env, rule, env kwargs): most successes, then fewest
    unsafe touchdowns, then shortest median time to land."""
    best: dict[tuple[str, str, str], dict[str, Any]] = {}
    for r in records:
        key = (r["env"], r["rule"], r.get("env_kwargs", "{}"))
        b = best.get(key)
        rank = _rank(r["successes"], r["unsafe"], r["median_time_to_land_s"])
        if b is None or rank < _rank(b["successes"], b["unsafe"], b["median_time_to_land_s"]):
            best[key] = r
    return best


def format_grid(records: list[dict[str, Any]]) -> str:
    """Markdown table of every setting (chosen ones in bold)."""
    chosen = {id(r) for r in choose(records).values()}
    lines = [
        "| env | rule | scale | lead = lag s | vz_scale | spread_z | success | 95 % CI "
        "| outcomes | median time to land s |",
        "|---|---|---:|---:|---:|---:|---:|---|---|---:|",
    ]
    for r in records:
        lo, hi = r["success_ci95"]
        vz = "= scale" if r["vz_scale"] is None else f"{r['vz_scale']:g}"
        outs = " ".join(f"{k} {v}" for k, v in r["outcomes"].items())
        t = r["median_time_to_land_s"]
        cell = f"{100 * r['success_rate']:.0f} %"
        if id(r) in chosen:
            cell = f"**{cell}**"
        env = r["env"].split("/")[-1]
        if r.get("env_kwargs", "{}") != "{}":
            env += f" `{r['env_kwargs']}`"
        lines.append(
            f"| {env} | {r['rule']} | {r['scale']:g} | {r['lead_s']:g} "
            f"| {vz} | {r.get('spread_z', 0.0):g} | {cell} | {100 * lo:.0f}–{100 * hi:.0f} % "
            f"| {outs} "
            f"| {'–' if t is None else f'{t:.1f}'} |"
        )
    return "\n".join(lines)


def seas_without_usable_rest(env_id: str, episodes: int, seed: int) -> int:
    """How many of the tuning seas offer no usable rest period inside the time
    limit (no rule can land there); read from the sea model, nothing is flown."""
    from agents.envinfo import sea_has_usable_rest
    from agents.evaluation.run import episode_seed

    env = tuning_env(env_id, "naive")
    n = 0
    for i in range(episodes):
        env.reset(seed=episode_seed(seed, i))
        n += not sea_has_usable_rest(env)
    env.close()
    return n


def _write(
    args: Args, records: list[dict[str, Any]], wall_s: float, seas: dict[str, int] | None = None
) -> None:
    args.out.parent.mkdir(parents=True, exist_ok=True)
    keys = ("scale", "lead_s", "lag_s", "vz_scale")
    chosen = [
        {
            "env": env,
            "rule": rule,
            **{k: r[k] for k in keys},
            "spread_z": r.get("spread_z", 0.0),
            "env_kwargs": kwargs,
        }  # fmt: skip
        for (env, rule, kwargs), r in choose(records).items()
    ]
    doc: dict[str, Any] = {"args": {k: str(v) for k, v in asdict(args).items()}}
    doc |= {"wall_s_this_run": wall_s, "seas_without_usable_rest": seas or {}}
    doc |= {"records": records, "chosen": chosen}
    if len({r["env"] for r in records}) > 1:
        doc["chosen_joint"] = list(choose_joint(records).values())
    tmp = args.out.with_name(f".{args.out.name}.tmp")
    tmp.write_text(json_text(doc))
    os.replace(tmp, args.out)


def _same(r: dict[str, Any], s: Setting, args: Args) -> bool:
    return r["episodes"] == args.episodes and r["seed"] == args.seed and Setting.of(r) == s


def main(args: Args) -> list[dict[str, Any]]:
    start = time.perf_counter()
    settings = grid(args)
    old: list[dict[str, Any]] = []
    if args.resume and args.out.exists():
        old = json.loads(args.out.read_text()).get("records", [])
    done = {s: r for s in settings for r in old if _same(r, s, args)}
    kept = [r for r in old if r not in done.values()]  # other grids' settings stay in --out
    todo = [s for s in settings if s not in done]
    print(f"{len(settings)} settings, {len(done)} reused, {len(todo)} to run", flush=True)
    if kept:
        print(f"{len(kept)} other settings kept from {args.out}", flush=True)
    chunks = [
        list(range(i, min(args.episodes, i + args.chunk)))
        for i in range(0, args.episodes, args.chunk)
    ]
    partial: dict[Setting, list[EpisodeResult]] = {s: [] for s in todo}

    def records() -> list[dict[str, Any]]:
        return kept + [done[s] for s in settings if s in done]

    ctx = mp.get_context("spawn")
    with ProcessPoolExecutor(args.workers, mp_context=ctx, initializer=_init_worker) as pool:
        futs = {pool.submit(_run_job, s, c, args.seed): s for s in todo for c in chunks}
        try:
            for fut in as_completed(futs):
                s = futs[fut]
                partial[s] += fut.result()
                if len(partial[s]) == args.episodes:
                    done[s] = score(s, partial[s], args.seed)
                    r = done[s]
                    print(
                        f"{time.perf_counter() - start:6.0f} s  {s.env} {s.rule} {s.label()}: "
                        f"{100 * r['success_rate']:.0f} % {r['outcomes']}",
                        flush=True,
                    )
                    _write(args, records(), time.perf_counter() - start)
        except BaseException:
            for f in futs:
                f.cancel()
            raise
    out = records()
    envs = dict.fromkeys(r["env"] for r in out)
    seas = {env: seas_without_usable_rest(env, args.episodes, args.seed) for env in envs}
    _write(args, out, time.perf_counter() - start, seas)
    print(format_grid(out))
    for (env, rule, _), r in choose(out).items():
        print(f"chosen {env} {rule}: {Setting.of(r).label()}")
    if len({r["env"] for r in out}) > 1:
        for j in choose_joint(out).values():
            both = Setting.of({**j, "env_kwargs": "{}"}, env="")
            print(
                f"chosen for {', '.join(j['envs'])} together, {j['rule']}: {both.label()} "
                f"({j['successes']} of {j['episodes']}, {j['unsafe']} unsafe)"
            )
    for env, n in seas.items():
        print(f"{env}: {n} of {args.episodes} tuning seas offer no usable rest period")
    print(f"wall time {time.perf_counter() - start:.0f} s")
    return out


if __name__ == "__main__":
    import tyro

    main(tyro.cli(Args))
