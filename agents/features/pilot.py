"""Action designs that leave the agent only what a pilot decides, on the Landing ids.

The end-to-end agent (:class:`agents.features.end_to_end.EndToEnd`) flies every
velocity command itself and, measured on ``Landing-v1``, learns a clean touchdown but
not its timing. The published work that beats scripted rules narrows what RL controls:

* RL (SAC) on the heave axis only, classical control on the others (Hennecken, TU Delft
  MSc thesis with NLR: 86.6 % overall, landing in 3.31 s against PID's 11.51 s);
* a policy whose action is only a vertical-velocity reference (WaveLander, arXiv
  2607.01281);
* a bounded residual on a classical controller (residual PPO with 20–30 % authority on
  an INDI baseline, MDPI *Aerospace* 13(6):516, 2026).

Two wrappers follow that work; both decide at ``decision_hz`` (default 5 Hz, the action
held for six 30-Hz control steps), sum the env's rewards over a decision (and its
``info["reward_<term>"]``), and observe :func:`pilot_observation`:

* :class:`VerticalOnly` — action ``Box(-1, 1, (1,))``. ``a < 0``: descend at
  ``|a| · max_sink_mps`` relative to the pad; ``a ≥ 0``: hold the station height or
  climb back to it (a wave-off). The built-in flight of the scripted rules
  (:class:`~agents.policies.scripted.LandingFlight`) holds the pad laterally and in
  yaw at every control step, so the agent decides only when and how fast to go down.
* :class:`ResidualOnRule` — action ``Box(-1, 1, (4,))``, added as
  ``authority · a`` (default 0.25 of the command range) to the scripted ``rule``'s
  command (default ``forecast``), recomputed at every control step, then clipped to
  the env's action range.

The 4-D end-to-end action stays the hard variant (:class:`EndToEnd`).

**The observation** (:func:`pilot_observation`, length :func:`pilot_size`) is what a
pilot has: the env's own observation (state relative to the pad, the deck sensor, the
forecast, its spread with ``forecast_spread=True`` and the anemometer on the ids with
wind), the forecast's rest margins per row and for a descent started now
(:func:`agents.features.decisions.rest_window_features`,
:func:`~agents.features.decisions.touchdown_window_features`), then the first 18
entries of the observation (UAV and deck state) at the ``stack − 1`` previous decisions,
oldest first (a frame stack; repeated at the first decision of an episode), with
``window_leads`` > 0 the landing-window probability (:mod:`predictors.window`: the
share of joint paths of ``ar_long``'s forecast at rest by the env's criteria at the
pad throughout the securing time) for touchdowns ``0.5, 1.0, …, 0.5·window_leads`` s
from now (the env must be built with ``forecaster="ar_long"`` and
``forecast_spread=True``), and with :class:`ResidualOnRule` the rule's command now (4)
and whether it descends (1).

Both wrappers can be named in an rl-zoo3 ``env_wrapper``, and RLlib builds them through
:func:`agents.training.rllib_support.make_rllib_env`.
"""

from __future__ import annotations

from collections import deque
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from agents.envinfo import EnvFacts, env_facts
from agents.features.end_to_end import (
    DEFAULT_DECISION_HZ,
    end_to_end_observation,
    end_to_end_size,
    step_decision,
    steps_per_decision,
)
from agents.policies.scripted import (
    RULES,
    LandingFlight,
    ScriptedPolicy,
    landing_command,
    window_predictor_for,
)
from ship_landing_env.obs import BASE_SIZE, unpack_observation
from ship_landing_env.validation import check_integer, check_number

__all__ = [
    "PILOT_FEATURES",
    "PILOT_WRAPPERS",
    "STATE_SIZE",
    "PilotDesign",
    "ResidualOnRule",
    "VerticalOnly",
    "pilot_observation",
    "pilot_size",
]

STATE_SIZE = 18
"""Entries of the observation in each stacked frame: the UAV's position, velocity,
attitude and rates relative to the pad, the measured deck motion and its rates."""
PILOT_FEATURES = "obs_touchdown_margins"
"""The :data:`~agents.features.end_to_end.E2E_FEATURES` set at the head of
:func:`pilot_observation`."""
RESIDUAL_EXTRA = 5
"""Entries :class:`ResidualOnRule` appends: the rule's command (4), descending (1)."""
WINDOW_LEAD_STEP_S = 0.5
"""Spacing of the touchdown times whose landing-window probability ``window_leads``
adds (s from the decision)."""
WINDOW_LEADS_MAX = 16
"""Most window probabilities a design observes (touchdowns up to 8 s ahead)."""
assert STATE_SIZE < BASE_SIZE


def pilot_size(facts: EnvFacts, stack: int, extra: int = 0) -> int:
    """Length of :func:`pilot_observation`."""
    return end_to_end_size(facts, PILOT_FEATURES) + STATE_SIZE * (stack - 1) + extra


def pilot_observation(
    obs: NDArray[np.floating],
    facts: EnvFacts,
    history: deque[NDArray[np.float32]],
    extra: NDArray[np.float32] | None = None,
) -> NDArray[np.float32]:
    """The agent's observation for one raw env observation and the stacked states of
    the previous decisions (``history``, oldest first, ``stack − 1`` of them)."""
    parts = [end_to_end_observation(obs, facts, PILOT_FEATURES), *history]
    if extra is not None:
        parts.append(extra)
    return np.concatenate(parts).astype(np.float32)


def _check_facts(facts: EnvFacts, who: str) -> None:
    if facts.timing:
        raise ValueError(f"{who}: wraps the Landing ids only (Timing has no velocity action)")
    if facts.layout.horizon == 0:
        raise ValueError(f"{who}: needs a forecast in the observation (forecaster not None)")


class PilotDesign:
    """The state and arithmetic of one pilot design, shared by the gym wrappers and
    by a saved agent replayed on the raw env (:class:`agents.policies.sb3.SB3Policy`).

    ``design`` is ``"vertical"`` or ``"residual"`` (see the module docstring); the
    other arguments are those of :class:`VerticalOnly` and :class:`ResidualOnRule`."""

    def __init__(
        self,
        facts: EnvFacts,
        design: str,
        decision_hz: float = DEFAULT_DECISION_HZ,
        stack: int = 4,
        max_sink_mps: float = 1.0,
        authority: float = 0.25,
        rule: str = "forecast",
        window_leads: int = 0,
        flight: LandingFlight | None = None,
    ) -> None:
        if design not in PILOT_WRAPPERS:
            raise ValueError(f"design: unknown {design!r}; allowed: {', '.join(PILOT_WRAPPERS)}")
        who = PILOT_WRAPPERS[design].__name__
        _check_facts(facts, who)
        self.facts = facts
        self.design = design
        self.decision_hz = float(decision_hz)
        self.steps_per_decision = steps_per_decision(1.0 / facts.control_dt_s, decision_hz)
        self.stack = check_integer("stack", stack, 1, 16)
        self.max_sink_mps = check_number("max_sink_mps", max_sink_mps, 0.1, 2.0)
        self.authority = check_number("authority", authority, 0.0, 1.0, lo_open=True)
        self.flight = flight or LandingFlight()
        self.rule: ScriptedPolicy | None = None
        if design == "residual":
            if rule not in RULES:
                raise ValueError(f"rule: unknown {rule!r}; allowed: {', '.join(RULES)}")
            self.rule = ScriptedPolicy(rule, facts, flight=self.flight)
        self.window_leads = check_integer("window_leads", window_leads, 0, WINDOW_LEADS_MAX)
        self._window: Any = None
        if self.window_leads:
            self._window = window_predictor_for(facts, who=f"{who} window_leads")
        self._leads = WINDOW_LEAD_STEP_S * np.arange(1, self.window_leads + 1)
        self.extra = self.window_leads + (RESIDUAL_EXTRA if design == "residual" else 0)
        self.size = pilot_size(facts, self.stack, self.extra)
        self.action_size = 1 if design == "vertical" else 4
        self._history: deque[NDArray[np.float32]] = deque(maxlen=max(self.stack - 1, 0))
        self._last_state: NDArray[np.float32] = np.zeros(STATE_SIZE, np.float32)
        self._base: tuple[bytes, NDArray[np.float32], bool] | None = None

    def reset(self, obs: NDArray[np.floating]) -> NDArray[np.float32]:
        """Start an episode at its first raw observation; the agent's observation."""
        self._history.clear()
        state = np.asarray(obs[:STATE_SIZE], np.float32)
        for _ in range(self.stack - 1):
            self._history.append(state.copy())
        return self.observe(obs, push=False)

    def observe(self, obs: NDArray[np.floating], push: bool = True) -> NDArray[np.float32]:
        """The agent's observation at a decision; ``push`` first stacks the state of the
        decision before (the wrappers call it once per decision)."""
        if push and self.stack > 1:
            self._history.append(self._last_state)
        self._last_state = np.asarray(obs[:STATE_SIZE], np.float32).copy()
        extras: list[NDArray[np.float32]] = []
        if self._window is not None:
            extras.append(self.window_probabilities(obs))
        if self.rule is not None:
            cmd, descends = self._rule_command(obs)
            extras.append(np.concatenate([cmd, [1.0 if descends else 0.0]]).astype(np.float32))
        extra = np.concatenate(extras) if extras else None
        return pilot_observation(obs, self.facts, self._history, extra)

    def window_probabilities(self, obs: NDArray[np.floating]) -> NDArray[np.float32]:
        """The landing-window probability of touchdowns at the design's leads from now
        (the forecast's age added: its leads count from its last deck sample)."""
        o = unpack_observation(np.asarray(obs), self.facts.layout)
        age = float(o.forecast_age_s)
        wp = self._window
        return np.array(
            [wp.probability_from_distribution(o.forecast, o.forecast_std, lead + age)
             for lead in self._leads],
            dtype=np.float32,
        )  # fmt: skip

    def _rule_command(self, obs: NDArray[np.floating]) -> tuple[NDArray[np.float32], bool]:
        """The rule's command and descent flag on ``obs``; the decision's observation is
        asked twice (for the agent's observation, then for the first control step), so
        the last answer is kept by the observation's bytes."""
        assert self.rule is not None
        key = np.asarray(obs).tobytes()
        if self._base is None or self._base[0] != key:
            action, _, descends = self.rule.act_decide_descend(np.asarray(obs))
            self._base = (key, np.asarray(action, np.float32), descends)
        return self._base[1], self._base[2]

    def command(self, obs: NDArray[np.floating], action: Any) -> NDArray[np.float32]:
        """The env's action at one control step for the held agent ``action``."""
        a = np.minimum(np.maximum(np.asarray(action, dtype=np.float64).reshape(-1), -1.0), 1.0)
        if a.shape != (self.action_size,) or not np.all(np.isfinite(a)):
            raise ValueError(
                f"action: expected {self.action_size} finite number(s) in [-1, 1], got {action!r}"
            )
        if self.rule is not None:
            base, _ = self._rule_command(obs)
            return np.clip(base + self.authority * a, -1.0, 1.0).astype(np.float32)
        o = unpack_observation(np.asarray(obs), self.facts.layout)
        cmd = landing_command(o, self.facts, self.flight, False)  # lateral, yaw, station
        if a[0] < 0.0:
            vz = float(a[0]) * self.max_sink_mps / self.facts.velocity_scale[2]  # re the pad
            cmd[2] = np.float32(-1.0 if vz < -1.0 else 1.0 if vz > 1.0 else vz)
        return cmd


class _PilotWrapper(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Shared machinery: decisions at ``decision_hz``, summed rewards, the observation;
    the constructor's arguments recorded (Gymnasium's checker remakes the env)."""

    design_name = ""

    def __init__(self, env: gym.Env, time_cost: float, **kwargs: Any) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, time_cost=time_cost, **kwargs)
        gym.Wrapper.__init__(self, env)
        self.design = design = PilotDesign(env_facts(env), self.design_name, **kwargs)
        self.facts = design.facts
        self.time_cost = check_number("time_cost", time_cost, 0.0, 100.0)
        self.steps_per_decision = design.steps_per_decision
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (design.size,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (design.action_size,), np.float32)
        self.last_raw_obs: NDArray[np.floating] = np.zeros(self.facts.layout.size)

    def reset(self, **kwargs: Any) -> tuple[NDArray[np.float32], dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self.last_raw_obs = obs
        return self.design.reset(obs), info

    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        obs, total, terminated, truncated, info = step_decision(
            self.env, lambda o: self.design.command(o, action), self.last_raw_obs,
            self.steps_per_decision, self.time_cost, self.facts.control_dt_s,
        )  # fmt: skip
        self.last_raw_obs = obs
        return self.design.observe(obs), total, terminated, truncated, info


class VerticalOnly(_PilotWrapper):
    """A Landing env where the agent commands only the descent rate relative to the pad
    (or holds / climbs back to the station height); see the module docstring."""

    design_name = "vertical"

    def __init__(
        self,
        env: gym.Env,
        decision_hz: float = DEFAULT_DECISION_HZ,
        stack: int = 4,
        max_sink_mps: float = 1.0,
        time_cost: float = 0.0,
        window_leads: int = 0,
    ) -> None:
        super().__init__(
            env, time_cost, decision_hz=decision_hz, stack=stack, max_sink_mps=max_sink_mps,
            window_leads=window_leads,
        )  # fmt: skip


class ResidualOnRule(_PilotWrapper):
    """A Landing env flown by a scripted rule plus the agent's bounded residual on its
    velocity command; see the module docstring."""

    design_name = "residual"

    def __init__(
        self,
        env: gym.Env,
        decision_hz: float = DEFAULT_DECISION_HZ,
        stack: int = 4,
        authority: float = 0.25,
        rule: str = "forecast",
        time_cost: float = 0.0,
        window_leads: int = 0,
    ) -> None:
        super().__init__(
            env, time_cost, decision_hz=decision_hz, stack=stack, authority=authority, rule=rule,
            window_leads=window_leads,
        )  # fmt: skip


PILOT_WRAPPERS: dict[str, type[_PilotWrapper]] = {
    "vertical": VerticalOnly,
    "residual": ResidualOnRule,
}
"""The pilot wrappers by design name (``scripts/train_agent.py --wrapper``)."""
