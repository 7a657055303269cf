"""Saved Stable-Baselines3 agents acting on the raw environment.

A saved agent is an SB3 ``NAME.zip`` plus, beside it, its VecNormalize statistics
and a record of how it was trained: which algorithm, and which decision wrapper
and feature set turned the raw observation into the one it learned on.
:class:`SB3Policy` replays that wrapper on the raw environment, so a loaded
agent acts on plain ``Landing-v0`` / ``Timing-v0`` observations like the
scripted policies. Two layouts are understood (see :class:`SB3Policy`): the
``train.json`` sidecar of ``scripts/train_agent.py`` and rl-zoo3's run folder.

Loading unpickles entries of the model zip (SB3 does, even without a ``.pkl``)
and the VecNormalize statistics (``vecnormalize.pkl``), and unpickling can run
code: load only agents you trust, as with SB3's own ``load``. A file that is not
shipped with the package is loaded after an
:class:`~agents.policies.trust.UntrustedFileWarning` (``trusted=True`` silences
it), and a zip is checked against
:data:`~agents.policies.trust.ZIP_INFLATED_MAX_BYTES` first
(:mod:`agents.policies.trust`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents.envinfo import EnvFacts
from agents.features.decisions import (
    feature_observation,
    feature_set,
    feature_size,
    resolve_wrapper,
)
from agents.features.end_to_end import (
    DEFAULT_DECISION_HZ,
    check_action_scale,
    end_to_end_observation,
    end_to_end_size,
    steps_per_decision,
)
from agents.features.pilot import PILOT_WRAPPERS
from agents.policies.pilot_replay import PilotReplay
from agents.policies.registry import policy_metadata as registry_metadata
from agents.policies.scripted import LandingFlight, landing_command
from agents.policies.sidecar import DECISION_INTERVAL_MAX_S, decision_interval, flight_keywords
from agents.policies.trust import check_zip, load_pickle, warn_untrusted
from agents.policies.zoo_files import zoo_metadata, zoo_params_dir
from ship_landing_env.obs import unpack_observation

__all__ = [
    "ALGOS",
    "DECISION_INTERVAL_MAX_S",
    "SB3Policy",
    "policy_metadata",
    "saved_agent_zip",
    "zip_metadata",
]

ALGOS: tuple[str, ...] = ("a2c", "ddpg", "dqn", "ppo", "sac", "td3")
"""``algo`` values a saved agent may name (the Stable-Baselines3 algorithms)."""


def _sidecar(zip_path: Path, suffix: str, generic: str) -> Path | None:
    for cand in (zip_path.with_name(zip_path.stem + suffix), zip_path.with_name(generic)):
        if cand.is_file():
            return cand
    return None


def saved_agent_zip(folder: Path) -> Path:
    """The model zip of a run folder: rl-zoo3's ``ENV.zip`` (beside its
    ``ENV/config.yml``), else ``scripts/train_agent.py``'s ``model.zip``.

    Raises ``FileNotFoundError`` naming what was looked for."""
    folder = Path(folder)
    zoo = sorted(d for d in folder.iterdir() if d.is_dir() and (d / "config.yml").is_file())
    for params in zoo:
        for name in (params.name + ".zip", "best_model.zip"):
            if (folder / name).is_file():
                return folder / name
    if (folder / "model.zip").is_file():
        return folder / "model.zip"
    raise FileNotFoundError(
        f"policy: no SB3 model in folder {folder} (looked for an rl-zoo3 run, ENV.zip beside "
        "ENV/config.yml, and for scripts/train_agent.py's model.zip)"
    )


def policy_metadata(zip_path: Path) -> dict[str, Any]:
    """How the agent in ``zip_path`` was trained (:func:`zip_metadata`); for an
    ensemble manifest (:mod:`agents.policies.ensemble`), the manifest with its
    members' common ``env_id`` (:func:`agents.policies.registry.policy_metadata`,
    which reads any saved policy file by its family)."""
    return registry_metadata(zip_path)


def zip_metadata(zip_path: Path) -> dict[str, Any]:
    """How the agent in ``zip_path`` was trained, in the ``train.json`` format
    (see :class:`SB3Policy`): its ``NAME.json`` / ``train.json`` sidecar, else
    rl-zoo3's saved ``config.yml`` and ``args.yml`` translated; ``{}`` if neither."""
    meta_path = _sidecar(zip_path, ".json", "train.json")
    if meta_path is not None:
        try:
            meta = json.loads(meta_path.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError) as err:
            raise ValueError(f"policy: {meta_path}: not JSON ({err})") from None
        except OSError as err:
            raise ValueError(f"policy: cannot read {meta_path} ({err.strerror or err})") from None
        if not isinstance(meta, dict):
            raise ValueError(f"policy: {meta_path}: must be a JSON object")
        return meta
    params = zoo_params_dir(zip_path)
    return zoo_metadata(params) if params is not None else {}


def vecnormalize_path(zip_path: Path) -> Path | None:
    """The VecNormalize statistics saved with a model zip: ``NAME_vecnormalize.pkl``
    beside it, a CheckpointCallback checkpoint's ``PREFIX_vecnormalize_N_steps.pkl``
    (for ``PREFIX_N_steps.zip``), ``vecnormalize.pkl`` beside it, else rl-zoo3's
    ``ENV/vecnormalize.pkl``; ``None`` if there is none."""
    zip_path = Path(zip_path)
    cands = [zip_path.with_name(zip_path.stem + "_vecnormalize.pkl")]
    prefix, _, steps = zip_path.stem.removesuffix("_steps").rpartition("_")
    if zip_path.stem.endswith("_steps") and prefix and steps.isdigit():
        cands.append(zip_path.with_name(f"{prefix}_vecnormalize_{steps}_steps.pkl"))
    cands.append(zip_path.with_name("vecnormalize.pkl"))
    for cand in cands:
        if cand.is_file():
            return cand
    params = zoo_params_dir(zip_path)
    if params is not None and (params / "vecnormalize.pkl").is_file():
        return params / "vecnormalize.pkl"
    return None


class SB3Policy:
    """A saved SB3 agent acting on the raw environment.

    Observations are turned into the training observation (decision-wrapper
    features, then the saved VecNormalize statistics); with a decision wrapper
    the agent is queried once per ``decision_interval_s`` and its decision is
    held in between, exactly as during training. Per-env decision state is
    reset where ``episode_start`` is true.

    **Files.** ``path`` is the model ``NAME.zip`` (SB3 unpickles entries of it,
    so load only agents you trust; it may inflate to at most
    :data:`~agents.policies.trust.ZIP_INFLATED_MAX_BYTES`). Beside it:

    * VecNormalize statistics, ``NAME_vecnormalize.pkl`` or ``vecnormalize.pkl``
      (optional; unpickled, so load only agents you trust);
    * the training record, ``NAME.json`` or ``train.json`` (the *sidecar*).

    **The sidecar** is one JSON object. These keys are read, all optional:

    * ``algo``: the algorithm that saved the zip, one of :data:`ALGOS`
      (default ``"ppo"``);
    * ``env_id``: the environment it was trained on; ``ship-landing evaluate``
      runs it there only;
    * ``wrapper``: the decision wrapper it was trained through,
      ``"timing_decisions"`` (:class:`~agents.features.decisions.TimingDecisions`),
      ``"landing_decisions"`` (:class:`~agents.features.decisions.LandingDecisions`),
      ``"auto"`` (either, by env id), ``"end_to_end"``
      (:class:`~agents.features.end_to_end.EndToEnd`: the agent's action is the
      Landing env's velocity command, held for one decision), ``"vertical"`` or
      ``"residual"`` (the pilot designs of :mod:`agents.features.pilot`, with the
      keys of :data:`~agents.policies.pilot_replay.PILOT_KEYS`) or ``"none"``
      (default: the raw observation, one action per control step);
    * ``decision_interval_s``: seconds per decision with a wrapper, in ``(0, 60]``
      (:data:`DECISION_INTERVAL_MAX_S`; default 0.5);
    * ``decision_hz``: decisions per second with ``"end_to_end"`` (default 5);
    * ``features``: with ``"end_to_end"`` one of
      :data:`~agents.features.end_to_end.E2E_FEATURES` (default ``"obs"``); else the
      wrapper's feature set, a key of
      :data:`~agents.features.decisions.FEATURE_SETS` or an old name of
      :data:`~agents.features.decisions.FEATURE_ALIASES` (default ``"combined"``,
      the oldest set; ``scripts/train_agent.py`` always writes it);
    * ``flight``: Landing-v0, keyword arguments of
      :class:`~agents.policies.scripted.LandingFlight` (default ``{}``; finite
      numbers, ``follow_deck`` true or false; any other key is refused);
    * ``commit_bias``: for a model whose action net is a
      :class:`~agents.policies.commit_head.CommitHead`, the shift of its commit
      logit (``CommitHead.commit_bias``; default 0).

    Any other key (``command``, ``seed``, ``code_commit``, ``notes``, ...) is a
    record for people. A minimal sidecar for a Timing-v0 agent trained through
    ``TimingDecisions(env, features="touchdown")``::

        {"algo": "ppo", "env_id": "ShipLanding/Timing-v0",
         "wrapper": "timing_decisions", "decision_interval_s": 0.5,
         "features": "touchdown"}

    **rl-zoo3 run folders** need no sidecar: for ``RUN/ENV.zip`` (or
    ``RUN/best_model.zip``) without one, rl-zoo3's ``RUN/ENV/config.yml`` and
    ``args.yml`` give the algorithm, the env id and the ``env_wrapper`` entry
    (``agents.features.decisions.TimingDecisions`` or ``LandingDecisions``, its
    keyword arguments as above, unset ones at the wrapper's defaults), and
    ``RUN/ENV/vecnormalize.pkl`` the statistics. The YAML is read with a safe
    loader (no code runs); other wrappers, ``frame_stack`` and
    ``vec_env_wrapper`` are refused.

    Files that are not shipped with the package are loaded after an
    :class:`~agents.policies.trust.UntrustedFileWarning`; ``trusted=True``
    silences it. Every bad file is a ``ValueError`` naming it."""

    def __init__(self, path: Path, facts: EnvFacts, trusted: bool = False) -> None:
        import stable_baselines3

        path = Path(path)
        check_zip(path)  # before anything is unpacked
        meta = zip_metadata(path)
        algo_name = str(meta.get("algo", "ppo")).lower()
        if algo_name not in ALGOS:
            raise ValueError(
                f"policy {path}: unknown algo {algo_name!r}; allowed: {', '.join(ALGOS)}"
            )
        algo: Any = getattr(stable_baselines3, algo_name.upper())
        norm = vecnormalize_path(path)
        warn_untrusted([path] if norm is None else [path, norm], trusted)
        try:
            self.model = algo.load(path, device="cpu")
        except Exception as err:  # SB3 raises many types for a bad archive
            raise ValueError(f"policy {path}: cannot load an SB3 model ({err})") from None
        self.path, self.facts, self.meta = path, facts, meta
        self.vecnorm: Any = None
        if norm is not None:
            self.vecnorm = load_pickle(norm)
            if not callable(getattr(self.vecnorm, "normalize_obs", None)):
                raise ValueError(
                    f"policy: {norm} holds a {type(self.vecnorm).__name__}, not VecNormalize "
                    "statistics"
                )
            self.vecnorm.training = False
        self.end_to_end = str(meta.get("wrapper", "none")) == "end_to_end"
        self._held: NDArray[np.float32] = np.zeros((0, 4), dtype=np.float32)
        self.pilot: PilotReplay | None = None
        if str(meta.get("wrapper")) in PILOT_WRAPPERS:
            self.pilot = PilotReplay(path, facts, meta)
            expected = self.pilot.size
        elif self.end_to_end:
            expected = self._init_end_to_end(path, facts, meta)
        else:
            expected = self._init_decisions(path, facts, meta)
        got = self.model.observation_space.shape
        if got != (expected,):
            raise ValueError(
                f"policy {path.name}: trained on observations of shape {got}, "
                f"but {facts.env_id} gives ({expected},) after its wrapper"
            )
        self._count: NDArray[np.int64] = np.zeros(0, dtype=np.int64)
        self._decision: NDArray[np.int64] = np.zeros(0, dtype=np.int64)
        self.set_commit_bias(meta.get("commit_bias", 0.0))

    def set_commit_bias(self, bias: Any) -> None:
        """Shift the commit logit of a :class:`~agents.policies.commit_head.CommitHead`
        model by ``bias`` (a finite number; 0 for any other model)."""
        from agents.policies.commit_head import CommitHead
        from ship_landing_env.validation import check_number

        bias = check_number("commit_bias", bias)

        head = getattr(self.model.policy, "action_net", None)
        if not isinstance(head, CommitHead):
            if bias != 0:
                raise ValueError(
                    f"commit_bias: policy {self.path.name} has no commit head, so it must be 0, "
                    f"got {bias!r}"
                )
            return
        head.commit_bias = float(bias)

    def _init_end_to_end(self, path: Path, facts: EnvFacts, meta: dict[str, Any]) -> int:
        if facts.timing:
            raise ValueError(f"policy {path.name}: an end_to_end agent flies the Landing ids only")
        self.decisions = False
        self.flight = LandingFlight()
        self.features = str(meta.get("features", "obs"))
        try:
            hz = float(meta.get("decision_hz", DEFAULT_DECISION_HZ))
            self.steps_per_decision = steps_per_decision(1.0 / facts.control_dt_s, hz)
            self.action_scale = check_action_scale(meta.get("action_scale", (1.0,) * 4))
            return end_to_end_size(facts, self.features)
        except ValueError as err:
            raise ValueError(f"policy {path.name}: {err}") from None

    def _init_decisions(self, path: Path, facts: EnvFacts, meta: dict[str, Any]) -> int:
        wrapper = resolve_wrapper(str(meta.get("wrapper", "none")), facts.env_id)
        self.decisions = wrapper is not None
        interval = decision_interval(path, meta.get("decision_interval_s", 0.5))
        self.steps_per_decision = max(1, round(interval / facts.control_dt_s))
        self.flight = LandingFlight(**flight_keywords(path, meta.get("flight", {})))
        try:  # the first release's names are mapped to the current ones
            self.features = feature_set(str(meta.get("features", "combined")))
        except ValueError as err:
            raise ValueError(f"policy {path.name}: {err}") from None
        return feature_size(facts, self.features) if self.decisions else facts.layout.size

    def __repr__(self) -> str:
        return f"SB3Policy({self.path.name!r}, env={self.facts.env_id!r})"

    def reset(self) -> None:
        self._count = np.zeros(0, dtype=np.int64)
        if self.pilot is not None:
            self.pilot.reset()

    def _model_action(self, rows: NDArray[np.float64]) -> NDArray[Any]:
        x: NDArray[Any]
        if self.end_to_end:
            x = np.stack([end_to_end_observation(r, self.facts, self.features) for r in rows])
        elif self.decisions:
            x = np.stack([feature_observation(r, self.facts, self.features) for r in rows])
        else:
            x = rows
        return self._predict(x)

    def _predict(self, x: NDArray[Any]) -> NDArray[Any]:
        """The model's deterministic action on its observations (normalised here)."""
        if self.vecnorm is not None:
            x = self.vecnorm.normalize_obs(x.astype(np.float32))
        act, _ = self.model.predict(x, deterministic=True)
        return np.asarray(act)

    def predict(
        self,
        observation: NDArray[np.floating] | Any,
        state: tuple[NDArray[Any], ...] | None = None,
        episode_start: NDArray[np.bool_] | None = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[Any], tuple[NDArray[Any], ...] | None]:
        obs = np.asarray(observation, dtype=np.float64)
        batched = obs.ndim == 2
        rows = obs if batched else obs[None]
        n = rows.shape[0]
        if self.pilot is not None:
            act = self.pilot.actions(rows, episode_start, self._predict)
            return (act if batched else act[0]), state
        if self.end_to_end:
            act = self._end_to_end_action(rows, episode_start)
            return (act if batched else act[0]), state
        if not self.decisions:
            act = self._model_action(rows)
            return (act if batched else act[0]), state
        if self._count.shape[0] != n:
            self._count = np.zeros(n, dtype=np.int64)
            self._decision = np.zeros(n, dtype=np.int64)
        if episode_start is not None:
            self._count[np.asarray(episode_start, dtype=bool).reshape(n)] = 0
        due = self._count % self.steps_per_decision == 0
        if np.any(due):
            self._decision[due] = self._model_action(rows[due]).reshape(-1)
        self._count += 1
        acts = np.stack([self._act(r, int(d)) for r, d in zip(rows, self._decision)])
        return (acts if batched else acts[0]), state

    def _end_to_end_action(
        self, rows: NDArray[np.float64], episode_start: NDArray[np.bool_] | None
    ) -> NDArray[np.float32]:
        """The agent's velocity command, queried every ``steps_per_decision`` control
        steps and held in between (as :class:`~agents.features.end_to_end.EndToEnd`)."""
        n = rows.shape[0]
        if self._count.shape[0] != n:
            self._count = np.zeros(n, dtype=np.int64)
            self._held = np.zeros((n, 4), dtype=np.float32)
        if episode_start is not None:
            self._count[np.asarray(episode_start, dtype=bool).reshape(n)] = 0
        due = self._count % self.steps_per_decision == 0
        if np.any(due):
            act = self._model_action(rows[due]).reshape(-1, 4)
            self._held[due] = np.clip(act, -1.0, 1.0) * self.action_scale
        self._count += 1
        return self._held.copy()

    def _act(self, row: NDArray[np.float64], decision: int) -> NDArray[Any]:
        if self.facts.timing:
            return np.asarray(decision, dtype=np.int64)
        o = unpack_observation(row, self.facts.layout)
        return landing_command(o, self.facts, self.flight, decision == 1)
