"""The model of ``scripts/train_agent.py``: the algorithm and its hyperparameters from
the run's arguments, a new model, or one going on from a saved agent (``--init-from``:
its zip and VecNormalize statistics, widened when this env's observation has inputs
the saved agent lacks, and the record of what it started from).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # for the annotations only: nothing of train_agent is imported at run time
    from scripts.train_agent import Args

__all__ = [
    "algorithm",
    "hyperparameters",
    "init_files",
    "init_paths",
    "init_record",
    "load_model",
    "make_model",
    "normalized",
]


def hyperparameters(args: Args, out: Path) -> dict[str, Any]:
    """The algorithm's keyword arguments from ``args`` (a new model's and a loaded one's)."""
    common: dict[str, Any] = {
        "learning_rate": args.learning_rate,
        "gamma": args.gamma,
        "tensorboard_log": str(out / "tb") if args.tensorboard else None,
        "seed": args.seed,
        "verbose": args.verbose,
    }
    if args.algo == "ppo":
        common |= {
            "n_steps": args.n_steps,
            "batch_size": args.batch_size,
            "n_epochs": args.n_epochs,
            "ent_coef": args.ent_coef,
            "gae_lambda": args.gae_lambda,
            "clip_range": args.clip_range,
            "target_kl": args.target_kl,
        }
    elif args.algo == "sac":
        common["batch_size"] = max(args.batch_size, 256)
    else:
        raise ValueError(f"algo: unknown {args.algo!r}; allowed: ppo, sac")
    return common


def algorithm(args: Args) -> Any:
    from stable_baselines3 import PPO, SAC

    return PPO if args.algo == "ppo" else SAC


def make_model(args: Args, venv: Any, out: Path) -> Any:
    policy_kwargs = {"net_arch": list(args.net_arch), "log_std_init": args.log_std_init}
    params = hyperparameters(args, out)
    policy: Any = "MlpPolicy"
    if args.commit_head:
        from agents.policies.commit_head import CommitHeadPolicy

        policy = CommitHeadPolicy
    return algorithm(args)(policy, venv, policy_kwargs=policy_kwargs, device="cpu", **params)


def init_paths(args: Args) -> tuple[Path, Path]:
    """The model zip of ``init_from`` and its VecNormalize statistics; errors name the field."""
    from agents.policies.sb3 import vecnormalize_path

    zip_path = Path(str(args.init_from))
    if not zip_path.is_file():
        raise FileNotFoundError(f"init_from: no model zip at {zip_path}")
    stats = vecnormalize_path(zip_path)
    if stats is None:
        raise FileNotFoundError(
            f"init_from: no VecNormalize statistics beside {zip_path} "
            f"({zip_path.stem}_vecnormalize.pkl, vecnormalize.pkl, or a checkpoint's "
            "PREFIX_vecnormalize_N_steps.pkl)"
        )
    return zip_path, stats


def init_files(
    args: Args, raw: Any, out: Path, probe_env: Callable[[], Any]
) -> tuple[Path, Path, slice | None]:
    """The model and statistics to start from: ``init_from``'s, or, when this env's
    observation has the wind block that the saved agent's lacks, a widened copy of
    them in ``out/init_widened`` (:mod:`agents.training.transfer`; the new entries'
    statistics from 64 resets of ``probe_env()``, an env of this run's id with its
    full episodes). Also returns the inserted block.

    The files are unpickled, which can run code: a zip or statistics file that is not
    shipped gets the one-line :class:`~agents.policies.trust.UntrustedFileWarning`
    first (``SHIP_LANDING_TRUST_AGENT_FILES=1`` silences it), and the zip must inflate
    within the saved-agent bound."""
    from agents.policies.trust import check_zip, load_pickle, warn_untrusted
    from agents.training.transfer import inserted_block, widen_agent

    zip_path, stats_path = init_paths(args)
    warn_untrusted([zip_path, stats_path])
    check_zip(zip_path)
    old_space = load_pickle(stats_path).observation_space
    new_space = raw.observation_space
    if old_space.shape == new_space.shape:
        return zip_path, stats_path, None
    if args.algo != "ppo" or args.wrapper not in ("end_to_end", "none"):
        raise ValueError(
            f"init_from: the saved agent's observation {old_space.shape} is not this env's "
            f"{new_space.shape}; widening it is for PPO with --wrapper end_to_end or none"
        )
    probe = probe_env()
    try:
        layout = probe.unwrapped.layout
        block = inserted_block(int(old_space.shape[0]), int(new_space.shape[0]), layout)
        assert block is not None  # the shapes differ
        samples = [probe.reset(seed=args.seed + 30_000 + i)[0] for i in range(64)]
    finally:
        probe.close()
    print(f"init_from: inserting zero-weight inputs {block.start}:{block.stop} (wind)")
    zip_w, stats_w = widen_agent(
        zip_path, stats_path, new_space, block, samples, out / "init_widened"
    )
    return zip_w, stats_w, block


def normalized(args: Args, raw: Any, stats: Path | None) -> Any:
    """The training envs behind ``VecNormalize``: new statistics, or ``stats``
    (``init_from``'s)."""
    from stable_baselines3.common.vec_env import VecNormalize

    if stats is None:
        return VecNormalize(raw, gamma=args.gamma)
    venv = VecNormalize.load(str(stats), raw)
    venv.training, venv.norm_reward, venv.gamma = True, True, args.gamma
    return venv


def load_model(args: Args, venv: Any, out: Path, zip_path: Path) -> Any:
    """``init_from``'s model on ``venv``, with this run's hyperparameters (the network
    and its initial spread are the saved model's); its step count carries on."""
    return algorithm(args).load(zip_path, env=venv, device="cpu", **hyperparameters(args, out))


def init_record(args: Args, widened: slice | None = None) -> dict[str, Any] | None:
    """The saved model a run went on from: its path and the hashes of its files, and
    the observation entries inserted to carry it over (``widened_inputs``)."""
    if args.init_from is None:
        return None
    from agents.evaluation.provenance import file_sha256

    zip_path, stats = init_paths(args)
    return {
        "model": str(zip_path),
        "model_sha256": file_sha256(zip_path),
        "vecnormalize_sha256": file_sha256(stats),
        "widened_inputs": None if widened is None else [widened.start, widened.stop],
    }
