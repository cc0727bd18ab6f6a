"""Reach/maintain goals (§3.1): the goal space, the multi-hot layout, and the reward R.

A goal is a conjunction of *reach* literals (must all hold at the end) and *maintain* literals
(must hold at every step until then). Over an environment's sorted proposition list the
multi-hot goal vector has a fixed layout: for each proposition p, in order, one slot per goal
type that the goal space allows, in the order

    reach(p), reach(!p), maintain(p), maintain(!p)

For example with propositions (J, R, W, Y) and the goal space `reach+maintain_neg` (types
reach(p), maintain(!p)), the vector has 8 slots:

    index: 0         1           2         3           4         5           6         7
    slot:  reach(J)  maint(!J)   reach(R)  maint(!R)   reach(W)  maint(!W)   reach(Y)  maint(!Y)

R(s, s') (§3.1) is 1 if every reach literal holds in the new label and no maintain literal is
violated, -1 if any maintain literal is violated, else 0; a non-zero R terminates the goal.
`goal_reward` computes it for whole batches (numpy or torch), since hindsight relabelling
evaluates it on entire minibatches.

A goal of maintain literals only, such as maintain(y & !j), is a *safety goal*: it never
succeeds, R is -1 when it is violated and 0 otherwise, so its value is how long the policy keeps
it. Read literally, §3.1 would score it +1 at once (an empty conjunction of reach literals holds);
a co-safe task graph never poses one (every edge asks for something that does not hold yet), but
an infinite task's stay step does (`FG y`: remain in y), and there "+1 at once" teaches nothing.
The empty goal, `true`, still succeeds at once.

numpy is imported by the vector methods themselves: compiling formulas into task graphs (the
`ltlx compile` path) uses goals but never their vectors, and importing numpy would cost it more
than compiling a few hundred formulas.
"""

from __future__ import annotations

import enum
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ltlx.types import Literal

if TYPE_CHECKING:
    import numpy as np


class GoalType(enum.Enum):
    REACH_POS = "reach(p)"
    REACH_NEG = "reach(!p)"
    MAINTAIN_POS = "maintain(p)"
    MAINTAIN_NEG = "maintain(!p)"

    @staticmethod
    def of(kind: str, value: bool) -> GoalType:
        if kind == "reach":
            return GoalType.REACH_POS if value else GoalType.REACH_NEG
        return GoalType.MAINTAIN_POS if value else GoalType.MAINTAIN_NEG


# Slot order within one proposition's block of the goal vector.
GOAL_TYPE_ORDER: tuple[GoalType, ...] = (
    GoalType.REACH_POS,
    GoalType.REACH_NEG,
    GoalType.MAINTAIN_POS,
    GoalType.MAINTAIN_NEG,
)


class GoalSpace(str, enum.Enum):
    """The four goal spaces of §3.1, from least to most expressive."""

    REACH = "reach"
    REACH_REACH_NEG = "reach+reach_neg"
    REACH_MAINTAIN_NEG = "reach+maintain_neg"
    FULL = "full"

    @property
    def types(self) -> tuple[GoalType, ...]:
        """The goal types this space allows, in slot order."""
        return _SPACE_TYPES[self]


_SPACE_TYPES: dict[GoalSpace, tuple[GoalType, ...]] = {
    GoalSpace.REACH: (GoalType.REACH_POS,),
    GoalSpace.REACH_REACH_NEG: (GoalType.REACH_POS, GoalType.REACH_NEG),
    GoalSpace.REACH_MAINTAIN_NEG: (GoalType.REACH_POS, GoalType.MAINTAIN_NEG),
    GoalSpace.FULL: GOAL_TYPE_ORDER,
}
# The same, as (is_reach, value) pairs: `Goal.fits` runs for every goal of every compiled edge.
_SPACE_LITERAL_KINDS: dict[GoalSpace, frozenset[tuple[bool, bool]]] = {
    space: frozenset(
        (t in (GoalType.REACH_POS, GoalType.REACH_NEG), t in (GoalType.REACH_POS, GoalType.MAINTAIN_POS)) for t in types
    )
    for space, types in _SPACE_TYPES.items()
}


def _literal_str(lit: Literal) -> str:
    return lit[0] if lit[1] else f"!{lit[0]}"


@dataclass(frozen=True, order=True, slots=True)
class Goal:
    """A conjunction of reach and maintain literals; literals are kept sorted by proposition."""

    reach: tuple[Literal, ...]
    maintain: tuple[Literal, ...] = ()

    def __post_init__(self) -> None:
        props = [p for p, _ in self.reach] + [p for p, _ in self.maintain]
        if len(props) != len(set(props)):
            raise ValueError(f"a goal names each proposition at most once: {self}")
        if list(self.reach) != sorted(self.reach) or list(self.maintain) != sorted(self.maintain):
            raise ValueError("goal literals must be sorted; build goals with Goal.of(...)")

    @staticmethod
    def trusted(reach: tuple[Literal, ...], maintain: tuple[Literal, ...]) -> Goal:
        """Build a goal from literals already sorted and disjoint, skipping the checks of
        __post_init__ (the task-graph builder's hot path; its tests cover the invariant)."""
        goal = object.__new__(Goal)
        object.__setattr__(goal, "reach", reach)
        object.__setattr__(goal, "maintain", maintain)
        return goal

    @staticmethod
    def of(reach: Mapping[str, bool] | Iterable[Literal] = (), maintain: Mapping[str, bool] | Iterable[Literal] = ()) -> Goal:
        """Build a goal from {prop: value} mappings or literal pairs, in any order."""
        r = reach.items() if isinstance(reach, Mapping) else reach
        m = maintain.items() if isinstance(maintain, Mapping) else maintain
        return Goal(tuple(sorted((str(p), bool(v)) for p, v in r)), tuple(sorted((str(p), bool(v)) for p, v in m)))

    @property
    def propositions(self) -> frozenset[str]:
        return frozenset(p for p, _ in self.reach + self.maintain)

    def types(self) -> frozenset[GoalType]:
        return frozenset(
            [GoalType.of("reach", v) for _, v in self.reach] + [GoalType.of("maintain", v) for _, v in self.maintain]
        )

    def fits(self, space: GoalSpace) -> bool:
        """True if every literal of this goal is of a type that `space` allows."""
        kinds = _SPACE_LITERAL_KINDS[space]
        return all((True, v) in kinds for _, v in self.reach) and all((False, v) in kinds for _, v in self.maintain)

    def reward(self, label: Iterable[str]) -> int:
        """R of §3.1 for one label (the set of true propositions): 1, -1 or 0."""
        true = set(label)
        if any((p in true) != v for p, v in self.maintain):
            return -1
        if self.maintain and not self.reach:  # a safety goal never succeeds
            return 0
        return 1 if all((p in true) == v for p, v in self.reach) else 0

    def to_json(self) -> dict[str, dict[str, bool]]:
        return {"reach": dict(self.reach), "maintain": dict(self.maintain)}

    def __str__(self) -> str:
        parts = []
        if self.reach:
            parts.append("reach(" + " & ".join(map(_literal_str, self.reach)) + ")")
        if self.maintain:
            parts.append("maintain(" + " & ".join(map(_literal_str, self.maintain)) + ")")
        return " ∧ ".join(parts) if parts else "true"


@dataclass(frozen=True, slots=True)
class GoalLayout:
    """The multi-hot goal vector over `propositions` (sorted) for one goal space."""

    propositions: tuple[str, ...]
    space: GoalSpace

    def __post_init__(self) -> None:
        if list(self.propositions) != sorted(set(self.propositions)):
            raise ValueError(f"propositions must be sorted and distinct: {self.propositions}")

    @property
    def types(self) -> tuple[GoalType, ...]:
        return self.space.types

    @property
    def dim(self) -> int:
        return len(self.propositions) * len(self.types)

    @property
    def reach_mask(self) -> Any:
        """Bool (dim,): the vector's reach entries, reach(p) and reach(!p)."""
        import numpy as np

        reach = np.array([t in (GoalType.REACH_POS, GoalType.REACH_NEG) for t in self.types])
        return np.tile(reach, len(self.propositions))

    def slot(self, prop: str, goal_type: GoalType) -> int:
        """Index of (prop, goal_type) in the vector; KeyError if the space excludes the type."""
        if goal_type not in self.types:
            raise KeyError(f"{goal_type.value} is not in goal space {self.space.value!r}")
        return self.propositions.index(prop) * len(self.types) + self.types.index(goal_type)

    def slot_names(self) -> tuple[str, ...]:
        return tuple(t.value[:-2] + p + ")" for p in self.propositions for t in self.types)

    def encode(self, goal: Goal) -> np.ndarray:
        import numpy as np

        vec = np.zeros(self.dim, dtype=np.float32)
        for kind, lits in (("reach", goal.reach), ("maintain", goal.maintain)):
            for p, v in lits:
                if p not in self.propositions:
                    raise KeyError(f"proposition {p!r} is not one of {self.propositions}")
                vec[self.slot(p, GoalType.of(kind, v))] = 1.0
        return vec

    def encode_many(self, goals: Iterable[Goal]) -> np.ndarray:
        import numpy as np

        rows = [self.encode(g) for g in goals]
        return np.stack(rows) if rows else np.zeros((0, self.dim), dtype=np.float32)

    def decode(self, vec: Any) -> Goal:
        import numpy as np

        arr = np.asarray(vec).reshape(len(self.propositions), len(self.types)) > 0.5
        reach: list[Literal] = []
        maintain: list[Literal] = []
        for i, p in enumerate(self.propositions):
            for k, t in enumerate(self.types):
                if arr[i, k]:
                    value = t in (GoalType.REACH_POS, GoalType.MAINTAIN_POS)
                    (reach if t in (GoalType.REACH_POS, GoalType.REACH_NEG) else maintain).append((p, value))
        return Goal(tuple(reach), tuple(maintain))

    def encode_label(self, label: Iterable[str]) -> np.ndarray:
        """A label (the true propositions) as a bool vector in proposition order."""
        import numpy as np

        true = set(label)
        unknown = true - set(self.propositions)
        if unknown:
            raise KeyError(f"unknown propositions {sorted(unknown)}; expected some of {self.propositions}")
        return np.array([p in true for p in self.propositions], dtype=bool)


def goal_reward(labels: Any, goals: Any, layout: GoalLayout) -> tuple[Any, Any]:
    """R of §3.1 and its termination flag for a batch, in numpy or torch alike.

    labels: bool array (..., P) in `layout.propositions` order, the label of the state reached.
    goals:  multi-hot array (..., layout.dim).
    Returns (reward, terminal): reward in {-1, 0, 1} as float32 of shape (...), terminal = reward != 0;
    a goal of maintain literals only never scores 1 (a safety goal, module docstring).
    """
    num_props, num_types = len(layout.propositions), len(layout.types)
    blocks = goals.reshape(*goals.shape[:-1], num_props, num_types) > 0.5
    label = labels if str(labels.dtype) in ("bool", "torch.bool") else labels > 0.5
    # Start from "all reach literals hold, nothing violated" and fold in one goal type at a time;
    # the same operators (&, |, ~, .all/.any over the last axis) work on numpy and torch arrays.
    reach_ok = (label | ~label).all(-1)
    violated = ~reach_ok
    has_reach, has_maintain = violated, violated  # all False, in the batch's shape
    for k, goal_type in enumerate(layout.types):
        active = blocks[..., k]
        if goal_type is GoalType.REACH_POS:
            reach_ok = reach_ok & (~active | label).all(-1)
        elif goal_type is GoalType.REACH_NEG:
            reach_ok = reach_ok & (~active | ~label).all(-1)
        elif goal_type is GoalType.MAINTAIN_POS:
            violated = violated | (active & ~label).any(-1)
        else:
            violated = violated | (active & label).any(-1)
        if goal_type in (GoalType.REACH_POS, GoalType.REACH_NEG):
            has_reach = has_reach | active.any(-1)
        else:
            has_maintain = has_maintain | active.any(-1)
    success = reach_ok & ~violated & (has_reach | ~has_maintain)  # a safety goal never succeeds
    reward = success.float() - violated.float() if _is_torch(success) else success.astype("float32") - violated.astype("float32")
    return reward, reward != 0


def _is_torch(x: Any) -> bool:
    return type(x).__module__.startswith("torch")

