"""How an episode ends and what it scores: the touchdown judged, the securing
time flown with the motors cut (``touchdown="flown"``), the terminal reward
(a part of :class:`~ship_landing_env.envs.base.ShipLandingBase`)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ship_landing_env.deck.kinematics import DeckPose
from ship_landing_env.deck.rest import RestCriteria
from ship_landing_env.envs import config as cfg
from ship_landing_env.envs import securing
from ship_landing_env.envs.geometry import flight_outcome
from ship_landing_env.envs.judge import TouchdownRecord, judge_touchdown, touchdown_record
from ship_landing_env.envs.truth import Scene
from ship_landing_env.sim.world import ContactEvent, UavState, World

__all__ = ["EpisodeEndMixin"]


class EpisodeEndMixin:
    """Episode end and terminal reward of the env (see the module docstring)."""

    world: World
    kin: Any
    model: Any
    deck: DeckPose
    lever_arm: tuple[float, float]
    limits: cfg.LandingCriteria
    rest: RestCriteria
    touchdown: str
    substeps: int
    steps: int
    max_steps: int
    success_bonus: float
    failure_penalty: float
    t0: float
    t: float
    scene: Scene
    _secured: securing.SecuringReport | None
    _deck_poses: Callable[..., list[DeckPose]]
    _deck_at: Callable[[float], tuple[Any, DeckPose]]
    _move_deck: Callable[[], None]
    _read_truth: Callable[[UavState], None]
    _sense: Callable[[], None]
    _air_force: Callable[[], tuple[float, float, float]]

    def _episode_end(
        self, s: UavState, event: ContactEvent | None
    ) -> tuple[str | None, TouchdownRecord | None]:
        if event is not None:
            rec = self._touchdown_record(s, event)
            outcome = judge_touchdown(rec, event.gear_only, self.limits)
            if self.touchdown == "flown" and outcome in ("success", "outside_rest_period"):
                self._secured = self._fly_securing()
                outcome = securing.judge_securing(self._secured, self.limits) or outcome
            return outcome, rec
        sc = self.scene
        return flight_outcome(sc.cos_tilt, sc.rel, self.steps >= self.max_steps), None

    def _touchdown_record(self, s: UavState, event: ContactEvent) -> TouchdownRecord:
        """The record of the contact ``event`` (``s``: the UAV after it)."""
        return touchdown_record(
            s, event.velocity_before, self.deck, self.model, self.t0 + self.t, self.t,
            self.lever_arm, self.rest,
        )  # fmt: skip

    def _fly_securing(self) -> securing.SecuringReport:
        """Physics through the securing time with the motors cut (see
        :mod:`~ship_landing_env.envs.securing`). The sensors keep sampling every
        control period, so the last observation is of the UAV on the deck, not
        the pre-touchdown estimate extrapolated over the securing time."""
        t_touch = self.t

        def sense(elapsed_s: float) -> None:
            self.t = t_touch + elapsed_s
            self._move_deck()
            self._read_truth(self.world.uav_state())
            self._sense()

        rep, elapsed = securing.fly(
            self.world, self.t0 + t_touch, self.rest.securing_time_s, self.substeps, sense,
            self._air_force, poses=self._deck_poses, final_pose=lambda t: self._deck_at(t)[1],
        )  # fmt: skip
        self.t = t_touch + elapsed
        self._move_deck()
        return rep

    def _terminal_reward(self, outcome: str | None) -> float:
        if outcome is None:
            return 0.0
        return self.success_bonus if outcome == "success" else -self.failure_penalty
