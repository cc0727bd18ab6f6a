"""The replay buffer's settings, importable without torch or numpy (the registry schema embeds them)."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass


class RelabelStrategy(str, enum.Enum):
    """Which achieved step of the segment supplies the hindsight goal (names usable in YAML)."""

    FUTURE = "future"
    """An achieved step drawn uniformly from this transition onwards (HER's `future`)."""
    FINAL = "final"
    """The last achieved step of the segment, if it is at or after this transition."""
    EPISODE = "episode"
    """An achieved step drawn uniformly from the whole stored segment (no maintain literals if earlier)."""
    NONE = "none"
    """No relabelling: every sampled transition keeps the goal it was collected with."""


@dataclass(frozen=True, kw_only=True, slots=True)
class ReplayConfig:
    capacity: int = 1_000_000
    """Number of transitions kept; the oldest are overwritten first."""
    strategy: RelabelStrategy = RelabelStrategy.FUTURE
    """Which achieved step supplies hindsight goals."""
    relabel_ratio: float = 0.8
    """Fraction of each minibatch offered a hindsight goal (0.8 is HER's k = 4)."""
    maintain_prob: float = 0.5
    """Probability of keeping each eligible maintain literal in a hindsight goal."""
    n_step: int = 1
    """Transitions summed into each sampled return: reward = Σ_k γ^k R_k over k < m ≤ n steps of the
    same segment (stopping at the first R ≠ 0, an env termination or the segment's end) and the
    learner bootstraps from s_{i+m} with γ^m. Uncorrected for the behaviour policy, as in Rainbow
    or D4PG: it trades a little bias for value that travels n steps per update, which long sparse
    goals (ZoneEnv: ~100 steps to a zone) need."""
    hindsight_violations: bool = True
    """Eligible maintain literals are those that held at the transition's start state s_i (as a
    goal set there would have them), so a hindsight goal may be violated later in its window
    and R = -1 teaches avoidance. False: only literals that held over the whole window i..j,
    so hindsight goals are always successes (the agent then learns maintain only from the
    collected goals' own violations)."""

    relabel_changed: bool = False
    """Hindsight reach literals only from those false at the transition's start state s_i and
    true at the achieved step: goals the segment actually brought about. False draws from every
    literal true at the achieved step, which with reach(!p) goals in the space is mostly
    propositions that were false all along, each a one-step success under R; on MiniGrid's nine
    propositions that leaves about one relabelled goal in nine for what the agent changed."""

    relabel_rarity: float = 0.0
    """Exponent β of a rarity bias in hindsight reach literals: each candidate literal is drawn
    with weight (1 + n)^−β, n the number of transitions so far that brought it about (false at s_i,
    true after the step). 0 draws uniformly. Most of what an agent brings about is common (on
    MiniGrid, turning to face a wall); the few segments that reach a rare stage (the second door)
    also pass many common literals, and a uniform draw spends most of their rows on those, so the
    rare goal gets almost no positive targets. Weighting by rarity gives the learner its rarest
    achievements first, as MEGA's low-density achieved goals do for exploration."""

    label_rarity: float = 0.0
    """Exponent β of a rarity bias in which stored transitions a minibatch draws: transition i is
    drawn with weight (1 + n)^−β, n the number of stored transitions whose start state s_i has the
    same label. 0 draws uniformly, with the same random stream as before the option existed. Where
    a stage is reached a few times in the buffer's whole span (on MiniGrid, the green key carried
    to the green door: tens of the 200k stored steps), a uniform minibatch holds such a step once
    in hundreds of updates, so what the learner learns there is washed out by the common labels
    between two visits. Weighting by the label's count spreads the updates over the labels instead.
    No importance weights: the Q-learning target does not depend on the state distribution, only
    how the fit's error is spread over states does. The explorer's GVF fits keep drawing
    uniformly (`sample_indices`)."""

    reach_literals: int = 1
    """Most reach literals in one hindsight goal: each relabelled goal gets m of the candidate
    literals, m drawn uniformly from 1..min(reach_literals, candidates), e.g. reach(holding_key &
    door_open). Task-graph edges ask for conjunctions (Table 1 gives F(a & F b) the edge a & b, and
    recombination adds conjunctions of mastered goals); with 1, the only positive targets such a
    goal gets are its own rare real successes."""

    violation_share: float = 0.0
    """Share of each minibatch's rows offered a *violation goal*: where a proposition p turns true
    in the row's n-step window (false at s_i, true at some step k of i..i+n-1 of the same segment:
    the zone the robot is about to enter), the row's goal becomes reach(q) ∧ maintain(!p), q drawn
    among the propositions that stay false until step k, so its return is the violation, −γ^k.
    Without it, few sampled goals are broken: 0.3 % of a `zones` minibatch at 300k steps, against
    78 % that end in R = +1 (most of them reach(!q) goals that already hold), and the critic reads
    about 0, not −1, in the steps before a violation (BENCHMARKS.md, "The critic does not see a
    violation coming"). Rows whose window brings nothing about, or leaves no such q, keep their
    goal. Needs reach(p) and maintain(!p) in the goal space."""

    stay_share: float = 0.0
    """Share of each minibatch's rows offered a *stay goal*: where some proposition p holds at the
    row's start state s_i (the robot is in zone p), the row's goal becomes the safety goal
    maintain(p), with maintain(!q) added for each proposition q false at s_i with probability
    `maintain_prob`; its return is −γ^k if p or a q breaks at step k of the n-step window, and 0 with
    bootstrapping otherwise (a goal of maintain literals only never succeeds:
    `ltlx.taskgraph.goals`). Co-safe tasks never pose such a goal and hindsight never builds one, so
    without it a policy asked to remain in an accepting node (`FG y`) acts on a goal it has never
    practised. Pair it with `explorer.stay_goal: maintain`. Rows where nothing holds keep their
    goal. Needs maintain(p) in the goal space."""

    termination_reward: float = 0.0
    """R of a transition at which the env itself terminated (not a truncation) while the goal was
    still open (R = 0 there): 0 leaves the env's end as the end of bootstrapping only; −1 scores it
    as a failure in the learner's TD targets, for the collected goal and every hindsight goal alike
    (the explorer's pursuit statistics and GVFs are unchanged). An env that ends the episode on a mistake no proposition
    names (DeepLTL's ZoneEnv variant when the robot leaves the arena, −1 in DeepLTL's own training)
    otherwise teaches the agent nothing against it but the lost future reward."""

    def __post_init__(self) -> None:
        if not -1.0 <= self.termination_reward <= 0.0:
            raise ValueError(f"termination_reward must be in [-1, 0], got {self.termination_reward}")
        if self.capacity <= 0:
            raise ValueError(f"capacity must be positive, got {self.capacity}")
        if not 0.0 <= self.relabel_ratio <= 1.0:
            raise ValueError(f"relabel_ratio must be in [0, 1], got {self.relabel_ratio}")
        if not 0.0 <= self.maintain_prob <= 1.0:
            raise ValueError(f"maintain_prob must be in [0, 1], got {self.maintain_prob}")
        if not 0.0 <= self.violation_share <= 1.0:
            raise ValueError(f"violation_share must be in [0, 1], got {self.violation_share}")
        if not 0.0 <= self.stay_share <= 1.0:
            raise ValueError(f"stay_share must be in [0, 1], got {self.stay_share}")
        if not 0.0 <= self.label_rarity < math.inf:
            raise ValueError(f"label_rarity must be finite and >= 0, got {self.label_rarity}")
        if not 0.0 <= self.relabel_rarity < math.inf:
            raise ValueError(f"relabel_rarity must be finite and >= 0, got {self.relabel_rarity}")
        if self.reach_literals < 1:
            raise ValueError(f"reach_literals must be >= 1, got {self.reach_literals}")
        if self.n_step < 1:
            raise ValueError(f"n_step must be >= 1, got {self.n_step}")
