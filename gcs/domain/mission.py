"""Mission lifecycle: an explicit state machine (illegal transitions are errors, not no-ops)."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum


class MissionState(StrEnum):
    """Where a mission is in its life."""

    CREATED = "created"
    RUNNING = "running"
    PAUSED = "paused"
    COMPLETED = "completed"
    ABORTED = "aborted"
    FAILED = "failed"


TERMINAL = frozenset({MissionState.COMPLETED, MissionState.ABORTED, MissionState.FAILED})

# action -> {from state: to state}
TRANSITIONS: dict[str, dict[MissionState, MissionState]] = {
    "start": {MissionState.CREATED: MissionState.RUNNING},
    "pause": {MissionState.RUNNING: MissionState.PAUSED},
    "resume": {MissionState.PAUSED: MissionState.RUNNING},
    "abort": {
        MissionState.CREATED: MissionState.ABORTED,
        MissionState.RUNNING: MissionState.ABORTED,
        MissionState.PAUSED: MissionState.ABORTED,
    },
    "complete": {MissionState.RUNNING: MissionState.COMPLETED},
    "fail": {
        MissionState.CREATED: MissionState.FAILED,
        MissionState.RUNNING: MissionState.FAILED,
        MissionState.PAUSED: MissionState.FAILED,
    },
}
ACTIONS = tuple(TRANSITIONS)


class IllegalTransitionError(Exception):
    """An action not allowed from the current state (the API answers 409)."""

    def __init__(self, mission_id: str, action: str, state: MissionState) -> None:
        self.mission_id = mission_id
        self.action = action
        self.state = state
        super().__init__(f"mission {mission_id}: cannot {action} a {state.value} mission")


@dataclass(frozen=True, slots=True)
class Transition:
    """One recorded state change (control-center simulated time)."""

    t_s: float
    action: str
    from_state: MissionState
    to_state: MissionState
    reason: str = ""


@dataclass
class MissionRecord:
    """What is known about a mission, independent of its runtime objects."""

    id: str
    scenario: str
    kind: str
    state: MissionState = MissionState.CREATED
    created_s: float = 0.0
    started_s: float | None = None
    ended_s: float | None = None
    reason: str = ""
    history: list[Transition] = field(default_factory=list)

    def apply(self, action: str, t_s: float, reason: str = "") -> Transition:
        """Advance the state machine or raise IllegalTransitionError."""
        table = TRANSITIONS.get(action)
        if table is None:
            raise ValueError(f"unknown mission action {action!r}; known: {', '.join(ACTIONS)}")
        to = table.get(self.state)
        if to is None:
            raise IllegalTransitionError(self.id, action, self.state)
        tr = Transition(t_s, action, self.state, to, reason)
        self.history.append(tr)
        self.state = to
        if action == "start":
            self.started_s = t_s
        if to in TERMINAL:
            self.ended_s = t_s
            self.reason = reason
        return tr
