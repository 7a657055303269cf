"""Train a Stable-Baselines3 agent on a ship-landing environment.

CleanRL-style: one dataclass of arguments, one ``make_env`` thunk, then a
straight-line ``main(args)``. PPO by default, SAC as an option (continuous
actions only). Vectorised with ``SubprocVecEnv``; observations (and rewards)
normalised by ``VecNormalize``, whose statistics are saved beside the model;
an ``EvalCallback`` on a separate, frozen-statistics env logs the success rate;
checkpoints and TensorBoard logs go under ``--out``.

Examples (from the repository root; ``--help`` lists every flag)::

    python -m scripts.train_agent --env-id ShipLanding/Timing-v0 --timesteps 200000
    python -m scripts.train_agent --env-id ShipLanding/Landing-v0 --wrapper landing_decisions
    python -m scripts.train_agent --env-id ShipLanding/Landing-v1 --wrapper end_to_end \
        --decision-hz 5 --features obs_row_margins --vec-env dummy --n-envs 4

With ``--wrapper end_to_end`` (:class:`agents.features.end_to_end.EndToEnd`) the agent
flies the Landing ids itself: its action is the env's 4-D velocity command, held for
one decision (``--decision-hz``), and ``--features`` is ``obs``, ``obs_row_margins`` or
``obs_touchdown_margins``.
``--curve-episodes N`` evaluates the policy every ``--curve-freq`` agent steps on the
same N seas (seeds ``--curve-seed`` …, full-length episodes of the env id) and writes
the learning curve to ``curve.jsonl`` (:mod:`agents.training.curves`).

Run by path, as the commands recorded with the shipped policies do
(``python scripts/train_agent.py ...``), it puts the repository root on ``sys.path``
first, so those commands still run as written. Building or loading the model
(``--init-from``) is in ``scripts/_train_model.py``.

Outputs in ``out``: ``model.zip``, ``vecnormalize.pkl``, ``train.json`` (the exact
command, seed, wrapper and wall time), ``best/``, ``checkpoints/``, ``tb/``,
``curve.jsonl`` (with ``--curve-episodes``), and
with a warm start ``bc_model.zip`` + ``bc_model_vecnormalize.pkl`` (the cloned
policy before any PPO update).
"""

from __future__ import annotations

import json
import shlex
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

import tyro

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # run by path (python scripts/train_agent.py), not only -m
    sys.path.insert(0, str(ROOT))

from scripts._cli import argv_of as _argv_of  # noqa: E402
from scripts._train_model import (  # noqa: E402
    init_files,
    init_record,
    load_model,
    make_model,
    normalized,
)
from ship_landing_env.validation import check_integer, check_number  # noqa: E402

__all__ = ["Args", "main", "make_env"]

JsonObject = Annotated[
    dict[str, Any],
    tyro.constructors.PrimitiveConstructorSpec(
        nargs=1,
        metavar="JSON",
        instance_from_str=lambda strings: _json_object(strings[0]),
        is_instance=lambda value: isinstance(value, dict),
        str_from_instance=lambda value: [json.dumps(value)],
    ),
]
"""A ``dict`` given on the command line as one JSON object (``'{"sea": "knox"}'``)."""


def _json_object(text: str) -> dict[str, Any]:
    value = json.loads(text)
    if not isinstance(value, dict):
        raise ValueError(f"env_kwargs: expected a JSON object, got {text!r}")
    return value


@dataclass
class Args:
    """Train a Stable-Baselines3 agent (PPO or SAC) on a ship-landing environment.

    A decision wrapper (agents.features.decisions.WRAPPERS) lets the agent decide every
    decision interval and gives it rest features (FEATURE_SETS): channels (the raw
    observation + roll, pitch and vz margins per forecast row), combined (their maximum
    per row), compact (forecast age + per-row margins) or touchdown (compact + the three
    margins over the securing window of a descent started now). A bc-commit-prob below 1
    gathers the warm-start data with a hesitant copy of the rule: it acts on the rule's 1s
    only with that probability (the labels stay the rule's), so episodes show more commits.
    """

    env_id: str = "ShipLanding/Timing-v0"
    """Gymnasium id of the environment."""
    algo: str = "ppo"
    """ppo or sac (SAC needs a continuous action space)."""
    wrapper: str = "auto"
    """Wrapper: timing_decisions, landing_decisions, end_to_end, vertical, residual, none, auto."""
    decision_interval_s: float = 0.5
    """Simulated seconds per agent decision (the decision wrappers)."""
    decision_hz: float = 5.0
    """Decisions per simulated second (end_to_end, vertical, residual; divides the control rate)."""
    stack: int = 4
    """Decisions in the pilot designs' frame stack (vertical, residual; 1: none)."""
    max_sink_mps: float = 1.0
    """Sink rate relative to the pad at action -1 (vertical), 0.1-2 m/s."""
    authority: float = 0.25
    """Residual's share of the command range (residual), in (0, 1]."""
    rule: str = "forecast"
    """Scripted rule under the residual (residual)."""
    window_leads: int = 0
    """Landing-window probabilities observed, touchdowns 0.5 s apart (vertical, residual; 0-16)."""
    features: str = "touchdown_margins"
    """Rest features of the wrapper (decisions: touchdown_margins…; end_to_end: obs…)."""
    time_cost: float = 0.0
    """Training reward per simulated second, subtracted (end_to_end only; 0: none)."""
    action_scale: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    """Factors on the agent's vx, vy, vz, yaw-rate commands, each in (0, 1] (end_to_end)."""
    curriculum_start_scale: float = 1.0
    """Sea amplitude scale the training seas start at (random seas; 1: no curriculum)."""
    curriculum_approach_scale: float = 1.0
    """Start-state scale of the first training episodes (0: centred 3 m up; 1: none)."""
    curriculum_gate: float = 0.0
    """Run the curriculum's clock only while ≥ this share of an env's last 20 episodes land."""
    curriculum_hold_steps: int = 0
    """Agent steps (summed over envs) at the start scale before the ramp."""
    curriculum_ramp_steps: int = 0
    """Agent steps (summed over envs) of the linear ramp of the scale to 1."""
    timesteps: int = 200_000
    """Agent steps to train for (with init_from: steps on top of the saved model's)."""
    n_envs: int = 2
    """Parallel training environments."""
    vec_env: str = "subproc"
    """subproc (SubprocVecEnv when n_envs > 1) or dummy (all envs in this process)."""
    seed: int = 0
    """Seed of the agent, the training envs (seed + i) and the eval env (seed + 10_000)."""
    episode_seconds: float | None = None
    """Simulated seconds per episode (None: the env's default)."""
    env_kwargs: JsonObject = field(default_factory=dict)
    """Extra gym.make keyword arguments, as one JSON object ('{"sea": "knox"}')."""
    learning_rate: float = 3e-4
    """Optimizer step size."""
    n_steps: int = 256
    """PPO rollout length per env."""
    batch_size: int = 64
    """Minibatch size."""
    n_epochs: int = 10
    """PPO epochs per rollout."""
    gamma: float = 0.99
    """Discount factor (per agent decision)."""
    gae_lambda: float = 0.95
    """PPO GAE lambda."""
    clip_range: float = 0.2
    """PPO clip range."""
    target_kl: float | None = None
    """PPO: stop a rollout's epochs once the approximate KL passes 1.5× this (None: never)."""
    log_std_init: float = 0.0
    """Initial log standard deviation of the Gaussian policy (continuous actions)."""
    ent_coef: float = 0.01
    """PPO entropy bonus."""
    net_arch: tuple[int, ...] = (64, 64)
    """Hidden layer sizes of actor and critic."""
    commit_head: bool = False
    """PPO, end_to_end: hold and descent heads blended by a commit logit (CommitHeadPolicy)."""
    init_from: str | None = None
    """Go on training a saved model zip or checkpoint (with its statistics; PPO: wind added)."""
    bc_steps: int = 0
    """Agent steps of scripted-expert data for a behaviour-cloning warm start (0: none)."""
    bc_rule: str = "forecast"
    """Scripted rule cloned by the warm start: forecast, reactive or naive."""
    bc_epochs: int = 30
    """Epochs of the behaviour-cloning fit."""
    bc_commit_prob: float = 1.0
    """Act on the rule's 1s with this probability while gathering warm-start data."""
    bc_action_noise: float = 0.1
    """Gaussian noise on the rule's commands while gathering warm-start data (end_to_end)."""
    bc_dagger_rounds: int = 0
    """DAgger rounds after the first fit: the clone flies, the rule labels (end_to_end)."""
    bc_commit_weight: float = 1.0
    """Weight of the cloning loss where the rule allows landing (its rare commits), 1 to 1000."""
    critic_warmup_steps: int = 0
    """PPO: agent steps at the start during which the actor is fixed and only the critic learns."""
    eval_freq: int = 10_000
    """Agent steps (summed over envs) between evaluations; 0 disables."""
    eval_episodes: int = 20
    """Episodes per evaluation."""
    curve_episodes: int = 0
    """Episodes on fixed seas per learning-curve point (0: no curve)."""
    curve_freq: int = 20_000
    """Agent steps (summed over envs) between learning-curve points."""
    curve_seed: int = 10_000
    """First seed of the learning-curve seas (seeds curve_seed … + curve_episodes − 1)."""
    checkpoint_freq: int = 50_000
    """Agent steps (summed over envs) between checkpoints; 0 disables."""
    out: str = "runs/train"
    """Output directory (model, statistics, train.json, checkpoints, logs)."""
    tensorboard: bool = True
    """Write TensorBoard logs under out/tb (needs the tensorboard package)."""
    progress: bool = True
    """Show a progress bar."""
    verbose: int = 0
    """SB3 verbosity (0, 1 or 2)."""


def make_env(args: Args, rank: int, seed: int, full_episodes: bool = False) -> Callable[[], Any]:
    """Thunk building one monitored, wrapped env (importable in a subprocess);
    ``full_episodes``: the env id's own episode length (the learning curve's seas)."""

    def thunk() -> Any:
        import gymnasium as gym
        from stable_baselines3.common.monitor import Monitor

        import ship_landing_env  # noqa: F401
        from agents.features.decisions import resolve_wrapper
        from agents.features.end_to_end import EndToEnd
        from agents.features.pilot import ResidualOnRule, VerticalOnly

        kwargs = dict(args.env_kwargs)
        if args.episode_seconds is not None and not full_episodes:
            kwargs["episode_seconds"] = args.episode_seconds
        env = gym.make(args.env_id, **kwargs)
        if args.wrapper == "end_to_end":
            cost = 0.0 if full_episodes else args.time_cost
            env = EndToEnd(
                env,
                decision_hz=args.decision_hz,
                features=args.features,
                time_cost=cost,
                action_scale=args.action_scale,
            )
        elif args.wrapper in ("vertical", "residual"):
            cost = 0.0 if full_episodes else args.time_cost
            hz, stack = args.decision_hz, args.stack
            leads = args.window_leads
            env = (
                VerticalOnly(env, hz, stack, args.max_sink_mps, cost, window_leads=leads)
                if args.wrapper == "vertical"
                else ResidualOnRule(env, hz, stack, args.authority, args.rule, cost, leads)
            )
        else:
            wrap = resolve_wrapper(args.wrapper, args.env_id)
            if wrap is not None:
                env = wrap(
                    env, decision_interval_s=args.decision_interval_s, features=args.features
                )
        if not full_episodes:
            from agents.training.curriculum import SeaCurriculum, StartCurriculum

            n = max(1, args.n_envs)
            for cls, scale in (
                (SeaCurriculum, args.curriculum_start_scale),
                (StartCurriculum, args.curriculum_approach_scale),
            ):
                if scale < 1.0:
                    env = cls(
                        env,
                        scale,
                        args.curriculum_ramp_steps // n,
                        args.curriculum_hold_steps // n,
                        gate=args.curriculum_gate,
                    )
        env = Monitor(env, info_keywords=("is_success",))
        env.reset(seed=seed + rank)
        env.action_space.seed(seed + rank)
        return env

    return thunk


def _vec_env(args: Args, n: int, seed: int) -> Any:
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    from agents.training.vec_rewards import Float32Rewards

    thunks = [make_env(args, i, seed) for i in range(n)]
    # float32 rewards from either backend (SubprocVecEnv's are float64); every vec env
    # gets the same wrapper so that the training and eval envs' stacks match
    if n > 1 and args.vec_env == "subproc":
        return Float32Rewards(SubprocVecEnv(thunks, start_method="spawn"))
    return Float32Rewards(DummyVecEnv(thunks))


def main(args: Args) -> Path:
    """Train, save ``model.zip`` + ``vecnormalize.pkl`` + ``train.json``; return ``out``."""
    import torch
    from stable_baselines3.common.callbacks import CheckpointCallback, EvalCallback
    from stable_baselines3.common.vec_env import VecNormalize

    if args.algo not in ("ppo", "sac"):
        raise ValueError(f"algo: unknown {args.algo!r}; allowed: ppo, sac")
    if args.timesteps < 1 or args.n_envs < 1:
        raise ValueError("timesteps and n_envs: must be >= 1")
    if args.vec_env not in ("subproc", "dummy"):
        raise ValueError(f"vec_env: unknown {args.vec_env!r}; allowed: subproc, dummy")
    if args.target_kl is not None:
        check_number("target_kl", args.target_kl, 0.0, 10.0, lo_open=True)
    if args.critic_warmup_steps and args.algo != "ppo":
        raise ValueError("critic_warmup_steps: only for algo 'ppo' (SAC has no such phase)")
    check_integer("critic_warmup_steps", args.critic_warmup_steps, 0, 10**9)
    check_number("bc_commit_weight", args.bc_commit_weight, 1.0, 1000.0, lo_open=False)
    if args.commit_head and (args.algo != "ppo" or args.wrapper != "end_to_end"):
        raise ValueError(
            f"commit_head: only for --algo ppo with --wrapper end_to_end "
            f"(got --algo {args.algo}, --wrapper {args.wrapper})"
        )
    torch.set_num_threads(1)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    if args.init_from is not None and args.bc_steps > 0:
        raise ValueError("init_from, bc_steps: a warm start is either a saved model or cloning")
    raw = _vec_env(args, args.n_envs, args.seed)
    probe = make_env(args, 0, args.seed + 30_000, full_episodes=True)
    init = init_files(args, raw, out, probe) if args.init_from is not None else None
    venv = normalized(args, raw, None if init is None else init[1])
    callbacks: list[Any] = []
    eval_env = None
    if args.eval_freq > 0:
        eval_env = VecNormalize(
            _vec_env(args, 1, args.seed + 10_000), training=False, norm_reward=False
        )
        callbacks.append(
            EvalCallback(
                eval_env,
                n_eval_episodes=args.eval_episodes,
                eval_freq=max(1, args.eval_freq // args.n_envs),
                best_model_save_path=str(out / "best"),
                log_path=str(out / "eval"),
                deterministic=True,
                verbose=args.verbose,
            )
        )
    if args.checkpoint_freq > 0:
        callbacks.append(
            CheckpointCallback(
                max(1, args.checkpoint_freq // args.n_envs),
                str(out / "checkpoints"),
                name_prefix="model",
                save_vecnormalize=True,
            )
        )
    if args.curve_episodes > 0:
        callbacks.append(_curve_callback(args, out, t0))
    if args.critic_warmup_steps > 0:
        from agents.training.warmup import CriticWarmup

        callbacks.append(CriticWarmup(args.critic_warmup_steps, verbose=1))
    model = make_model(args, venv, out) if init is None else load_model(args, venv, out, init[0])
    bc: dict[str, float] = {}
    if args.bc_steps > 0:
        bc = _warm_start(args, model, venv)
        print(f"behaviour cloning of {args.bc_rule!r}: {bc}")
        # the warm-started policy before any PPO update, loadable like the final one
        model.save(out / "bc_model.zip")
        venv.save(str(out / "bc_model_vecnormalize.pkl"))
    # the record is written before training too, so a run stopped early still has it
    (out / "train.json").write_text(json.dumps(_meta(args, bc, None, init), indent=2) + "\n")
    model.learn(
        args.timesteps,
        callback=callbacks,
        progress_bar=args.progress,
        reset_num_timesteps=args.init_from is None,
    )
    model.save(out / "model.zip")
    venv.save(str(out / "vecnormalize.pkl"))
    meta = _meta(args, bc, round(time.time() - t0, 1), init)
    (out / "train.json").write_text(json.dumps(meta, indent=2) + "\n")
    venv.close()
    if eval_env is not None:
        eval_env.close()
    return out


def _meta(
    args: Args,
    bc: dict[str, float],
    wall_time_s: float | None,
    init: tuple[Path, Path, slice | None] | None = None,
) -> dict[str, Any]:
    """The training record (``train.json``); ``wall_time_s`` None while training;
    ``init``: :func:`~scripts._train_model.init_files`' answer (a run with ``init_from``)."""
    from agents.policies.registry import RUN_TIME_KEYS

    return {
        "command": "python -m scripts.train_agent " + shlex.join(_argv_of(args)),
        "seed": args.seed,
        "env_id": args.env_id,
        "algo": args.algo,
        "wrapper": _wrapper_name(args),
        **_decision_rate(args),
        "features": args.features,
        "env_kwargs": args.env_kwargs,
        "run_time_env_kwargs": {k: v for k, v in args.env_kwargs.items() if k in RUN_TIME_KEYS},
        "episode_seconds": args.episode_seconds,
        "timesteps": args.timesteps,
        "behaviour_cloning": bc,
        "init_from": init_record(args, None if init is None else init[2]),
        "curriculum": {
            "start_scale": args.curriculum_start_scale,
            "approach_scale": args.curriculum_approach_scale,
            "gate": args.curriculum_gate,
            "hold_steps": args.curriculum_hold_steps,
            "ramp_steps": args.curriculum_ramp_steps,
        }
        if min(args.curriculum_start_scale, args.curriculum_approach_scale) < 1.0
        else None,
        "wall_time_s": wall_time_s,
        "code_commit": _git_commit(),
    }


def _curve_callback(args: Args, out: Path, t0: float) -> Any:
    from agents.training.curves import FixedSeedEvaluation

    thunk = make_env(args, 0, args.curve_seed, full_episodes=True)
    probe = thunk()
    per_decision = int(getattr(probe.unwrapped, "control_hz", 1) / args.decision_hz)
    per_decision = per_decision if args.wrapper in _RATE_WRAPPERS else 1
    probe.close()
    seeds = range(args.curve_seed, args.curve_seed + args.curve_episodes)
    return FixedSeedEvaluation(
        thunk, seeds, max(1, args.curve_freq), out / "curve.jsonl", per_decision, t0
    )


def _git_commit() -> str | None:
    """The full commit of the code that trained (None without git)."""
    from agents.evaluation.provenance import git_commit

    return git_commit()[0]


_RATE_WRAPPERS = ("end_to_end", "vertical", "residual")
"""Wrappers that decide at ``decision_hz`` (the others every ``decision_interval_s``)."""


def _decision_rate(args: Args) -> dict[str, Any]:
    if args.wrapper in _RATE_WRAPPERS:
        rate = {
            "decision_hz": args.decision_hz,
            "decision_interval_s": 1.0 / args.decision_hz,
            "time_cost": args.time_cost,
        }
        if args.wrapper == "end_to_end":
            return {**rate, "action_scale": list(args.action_scale)}
        pilot = {**rate, "stack": args.stack, "window_leads": args.window_leads}
        if args.wrapper == "vertical":
            return {**pilot, "max_sink_mps": args.max_sink_mps}
        return {**pilot, "authority": args.authority, "rule": args.rule}
    return {"decision_interval_s": args.decision_interval_s}


def _warm_start(args: Args, model: Any, venv: Any) -> dict[str, float]:
    from agents.envinfo import env_facts
    from agents.training.behaviour_cloning import behaviour_clone

    probe = make_env(args, 0, args.seed)()
    facts = env_facts(probe)
    probe.close()
    return behaviour_clone(
        model,
        venv,
        facts,
        args.bc_rule,
        args.bc_steps,
        args.bc_epochs,
        progress=args.progress,
        commit_prob=args.bc_commit_prob,
        action_noise=args.bc_action_noise,
        dagger_rounds=args.bc_dagger_rounds,
        commit_weight=args.bc_commit_weight,
    )


def _wrapper_name(args: Args) -> str:
    from agents.features.decisions import WRAPPERS, resolve_wrapper

    if args.wrapper in _RATE_WRAPPERS:
        return args.wrapper
    cls = resolve_wrapper(args.wrapper, args.env_id)
    return next(k for k, v in WRAPPERS.items() if v is cls)


if __name__ == "__main__":
    main(tyro.cli(Args))
