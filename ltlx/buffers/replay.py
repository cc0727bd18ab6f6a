"""A ring buffer of goal segments with per-step labels, relabelled lazily at sample time.

The collector hands over whole goal segments (every transition from the moment a goal was set
until R ≠ 0, the env ended or the goal timed out), so each transition is written exactly once,
together with the bookkeeping that sampling needs; nothing stored is ever modified afterwards,
and sampling never calls back into an env.

Indices are *absolute* (the n-th transition ever added is n); its ring slot is n % capacity.
Transition n is stored iff n >= total - capacity. Per transition we keep:

- `seg_start`, `seg_end`: the absolute bounds [start, end) of its segment;
- `true_cum` (P,): how often each proposition was true in all labels added up to and including
  n, so the count over labels i..j is true_cum[j] - true_cum[i] + label[i];
- `onset_total` (P, 2), for the buffer as a whole: how many transitions ever added brought each
  literal (p, !p) about, false at s_i and true at the reached label (`ReplayConfig.relabel_rarity`);
- with `ReplayConfig.label_rarity` > 0, a `LabelCensus` of the start labels of what is stored
  (kept beside the columns, rebuilt from them on loading), which minibatch draws are weighted by;
- `rank`: how many *achieved* steps (see relabel.achieved_mask) were added up to and including
  n, and `seg_end_rank`, `seg_start_rank` the counts at the segment's end and before its start.
  `achieved_at[(r - 1) % capacity]` is the absolute index of the r-th achieved step, so drawing
  an achieved step in a range of indices is drawing a rank in a range of integers.

Example: capacity 8, two segments of 3 and 2 transitions whose labels achieve at absolute steps
1 and 3. Then rank = [0, 1, 1, 2, 2] and achieved_at[0] = 1, achieved_at[1] = 3. For i = 0 the
achieved steps in [0, 3) have ranks (rank[0] - achieved[0], seg_end_rank] = (0, 1], i.e. step 1.

Rewards and terminations of sampled transitions come from the injected `reward_fn`
(`functools.partial(goal_reward, layout=layout)`), evaluated on the sampled goal, relabelled or
not; bootstrapping stops where R ≠ 0 or the env itself terminated, never at a truncation (where
the env terminated on a goal still open, R is `termination_reward`, 0 by default).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Generic, NamedTuple, TypeVar

import numpy as np
import torch

from ltlx.buffers.config import RelabelStrategy, ReplayConfig
from ltlx.buffers.relabel import achieved_mask, hindsight_goals
from ltlx.taskgraph.goals import GoalLayout, GoalType

RewardFn = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
"""(labels (B, P) bool, goals (B, dim)) -> (reward (B,) float32 in {-1, 0, 1}, terminal (B,) bool)."""

ArrayT = TypeVar("ArrayT", np.ndarray, torch.Tensor)


class Batch(NamedTuple, Generic[ArrayT]):
    """A minibatch of transitions (numpy from the buffer; `to_torch` for the learners)."""

    obs: ArrayT
    action: ArrayT
    next_obs: ArrayT
    goal: ArrayT
    """The goal the transition is scored against: the collected one or a hindsight goal."""
    reward: ArrayT
    """R of §3.1 for `goal` at the reached label, float32 in {-1, 0, 1}."""
    terminal: ArrayT
    """True where bootstrapping stops: R ≠ 0 or the env terminated (never on truncation)."""
    relabelled: ArrayT
    """Whether `goal` is a hindsight goal (relabelled, a violation or a stay goal) rather than the collected one."""
    index: ArrayT
    """Absolute indices of the sampled transitions."""
    steps: ArrayT
    """Env steps from `obs` to `next_obs` (int64): 1, or up to `n_step` for n-step returns, so the
    learner bootstraps with γ^steps; `reward` is then the discounted sum over those steps."""
    next_goal: ArrayT | None = None
    """The goal pursued after `goal` (all zeros: none), for a learner that reads one; None from a
    buffer that draws none (`next_goal_share` 0)."""

    def to_torch(self, device: torch.device | str) -> Batch[torch.Tensor]:
        return Batch(*(None if x is None else torch.as_tensor(x, device=device) for x in self))


class SegmentReplayBuffer:
    """Goal segments with labels; samples relabelled minibatches (see the module docstring)."""

    def __init__(
        self,
        *,
        obs_shape: tuple[int, ...],
        obs_dtype: Any,
        action_shape: tuple[int, ...],
        action_dtype: Any,
        layout: GoalLayout,
        reward_fn: RewardFn,
        config: ReplayConfig,
        gamma: float | None = None,
        next_goal_share: float = 0.0,
    ) -> None:
        """`gamma`: the learner's discount, which n-step returns (config.n_step > 1) are summed with.
        `next_goal_share`: the share of each minibatch's rows given a next goal (`_next_goals`),
        for a learner that reads one (`SACConfig.next_goal_share`)."""
        if config.n_step > 1 and (gamma is None or not 0.0 < gamma <= 1.0):
            raise ValueError(f"n-step returns need the learner's discount 0 < gamma <= 1, got {gamma}")
        if not 0.0 <= next_goal_share <= 1.0:
            raise ValueError(f"next_goal_share must be in [0, 1], got {next_goal_share}")
        self.next_goal_share = next_goal_share
        self.layout = layout
        self.reward_fn = reward_fn
        self.config = config
        self.gamma = 1.0 if gamma is None else gamma
        cap, props = config.capacity, len(layout.propositions)
        self._data: dict[str, np.ndarray] = {
            "obs": np.zeros((cap, *obs_shape), dtype=obs_dtype),
            "action": np.zeros((cap, *action_shape), dtype=action_dtype),
            "next_obs": np.zeros((cap, *obs_shape), dtype=obs_dtype),
            "label": np.zeros((cap, props), dtype=bool),
            "start_label": np.zeros((cap, props), dtype=bool),
            "goal": np.zeros((cap, layout.dim), dtype=np.float32),
            "env_terminal": np.zeros(cap, dtype=bool),
            "seg_start": np.zeros(cap, dtype=np.int64),
            "seg_end": np.zeros(cap, dtype=np.int64),
            "true_cum": np.zeros((cap, props), dtype=np.int64),
            "achieved": np.zeros(cap, dtype=bool),
            "rank": np.zeros(cap, dtype=np.int64),
            "seg_start_rank": np.zeros(cap, dtype=np.int64),
            "seg_end_rank": np.zeros(cap, dtype=np.int64),
            "achieved_at": np.zeros(cap, dtype=np.int64),
        }
        self.total = 0
        """Transitions ever added (the next absolute index)."""
        self.total_achieved = 0
        self._true_total = np.zeros(props, dtype=np.int64)
        self._onset_total = np.zeros((props, 2), dtype=np.int64)
        self._census = LabelCensus(cap) if config.label_rarity > 0 else None

    def __len__(self) -> int:
        return min(self.total, self.config.capacity)

    # ---- writing ------------------------------------------------------------------------------

    def add_segment(
        self,
        *,
        obs: np.ndarray,
        actions: np.ndarray,
        next_obs: np.ndarray,
        labels: np.ndarray,
        start_label: np.ndarray,
        goal: np.ndarray,
        env_terminated: bool,
    ) -> None:
        """Store one finished goal segment of T transitions.

        labels: bool (T, P), the label of each reached state (of next_obs), in proposition order.
        start_label: bool (P,), the label of obs[0], where the goal was set.
        goal: the multi-hot goal pursued during the segment.
        env_terminated: whether the env itself terminated at the last step (not a truncation).
        """
        length = len(labels)
        cap = self.config.capacity
        if not 0 < length <= cap:
            raise ValueError(f"a segment must have 1..{cap} transitions, got {length}")
        labels = np.asarray(labels, dtype=bool)
        idx = self.total + np.arange(length)
        slot = idx % cap
        achieved = achieved_mask(labels, self.layout)
        rank = self.total_achieved + np.cumsum(achieved)
        true_cum = self._true_total + np.cumsum(labels, axis=0)
        terminal = np.zeros(length, dtype=bool)
        terminal[-1] = env_terminated

        columns = {
            "obs": obs,
            "action": actions,
            "next_obs": next_obs,
            "label": labels,
            "start_label": np.concatenate([np.asarray(start_label, dtype=bool)[None], labels[:-1]]),
            "goal": np.broadcast_to(goal, (length, self.layout.dim)),
            "env_terminal": terminal,
            "seg_start": self.total,
            "seg_end": self.total + length,
            "true_cum": true_cum,
            "achieved": achieved,
            "rank": rank,
            "seg_start_rank": self.total_achieved,
            "seg_end_rank": rank[-1],
        }
        if self._census is not None:
            self._census.record(slot, columns["start_label"], overwrites=idx >= cap)
        for name, values in columns.items():
            self._data[name][slot] = values
        self._onset_total += _onsets(labels, columns["start_label"])
        self._data["achieved_at"][(rank[achieved] - 1) % cap] = idx[achieved]

        self.total += length
        self.total_achieved = int(rank[-1])
        self._true_total = true_cum[-1].copy()

    # ---- sampling -----------------------------------------------------------------------------

    def sample(self, batch_size: int, rng: np.random.Generator) -> Batch[np.ndarray]:
        """A minibatch of stored transitions, part of it relabelled: drawn uniformly, or weighted
        by the rarity of their start labels (`ReplayConfig.label_rarity`)."""
        if self.total == 0:
            raise ValueError("cannot sample from an empty buffer")
        d, cap = self._data, self.config.capacity
        oldest = self.total - len(self)
        if self._census is None:
            idx = oldest + rng.integers(0, len(self), size=batch_size)
        else:
            drawn = self._census.draw_slots(len(self), batch_size, self.config.label_rarity, rng)
            idx = oldest + (drawn - oldest) % cap
        slot = idx % cap

        goal = d["goal"][slot]  # fancy indexing copies: the stored goals stay untouched
        relabelled = np.zeros(batch_size, dtype=bool)
        # A ratio of 0 is no relabelling at all, drawing nothing: the same stream as strategy none.
        if self.config.strategy is not RelabelStrategy.NONE and self.config.relabel_ratio > 0:
            offer = rng.random(batch_size) < self.config.relabel_ratio
            if offer.any():  # a small ratio (or 0) may offer no row at all
                new_goal, ok = self._hindsight(idx[offer], rng)
                rows = np.flatnonzero(offer)[ok]
                goal[rows] = new_goal[ok]
                relabelled[rows] = True
        if self.config.violation_share > 0:
            posed = self._violation_goals(idx, goal, np.flatnonzero(rng.random(batch_size) < self.config.violation_share), rng)
            relabelled[posed] = True
        if self.config.stay_share > 0:
            posed = self._stay_goals(idx, goal, np.flatnonzero(rng.random(batch_size) < self.config.stay_share), rng)
            relabelled[posed] = True

        reward, terminal, last = self._returns(idx, goal)
        next_goal = self._next_goals(goal, reward, terminal, last, rng) if self.next_goal_share > 0 else None
        return Batch(
            obs=d["obs"][slot],
            action=d["action"][slot],
            next_obs=d["next_obs"][last % cap],
            goal=goal,
            reward=reward,
            terminal=terminal,
            relabelled=relabelled,
            index=idx,
            steps=last - idx + 1,
            next_goal=next_goal,
        )

    NEXT_GOAL_DRAWS = 4
    """How many other rows' goals `_next_goals` tries at a row whose goal is achieved."""

    def _next_goals(
        self, goal: np.ndarray, reward: np.ndarray, terminal: np.ndarray, last: np.ndarray, rng: np.random.Generator
    ) -> np.ndarray:  # fmt: skip
        """Next goals for `next_goal_share` of the rows (all zeros in the others): another row's
        goal. Where the row's own goal is achieved, the learner values that success by the next
        goal's value at the state reached, so there the next goal must be one a plan could pose
        next: neither achieved nor broken at the label reached (say, not maintain(!green) at the
        moment green is entered). Up to `NEXT_GOAL_DRAWS` other rows' goals are tried; where none
        qualifies, the row has no next goal."""
        batch = len(goal)
        out = np.zeros_like(goal)
        paired = np.flatnonzero(rng.random(batch) < self.next_goal_share)
        out[paired] = goal[rng.integers(0, batch, size=paired.size)]
        arrived = paired[terminal[paired] & (reward[paired] > 0)]
        if arrived.size:
            k = self.NEXT_GOAL_DRAWS
            candidates = goal[rng.integers(0, batch, size=(arrived.size, k))]  # (A, k, dim)
            label = self._data["label"][last[arrived] % self.config.capacity]
            r, _ = self.reward_fn(np.repeat(label, k, axis=0), candidates.reshape(arrived.size * k, -1))
            open_there = np.asarray(r).reshape(arrived.size, k) == 0
            first = open_there.argmax(axis=1)
            chosen = candidates[np.arange(arrived.size), first]
            out[arrived] = np.where(open_there.any(axis=1)[:, None], chosen, 0.0)
        return out

    def _returns(self, idx: np.ndarray, goal: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(reward, terminal, last): the n-step return of `goal` from transition idx, whether it
        ended the goal or the env, and the absolute index of the last transition it spans."""
        d, cap, n = self._data, self.config.capacity, self.config.n_step
        batch = len(idx)
        span = idx[:, None] + np.arange(n)[None, :]  # (B, n): transitions i .. i+n-1
        in_segment = span < d["seg_end"][idx % cap][:, None]  # always true for k = 0
        span = np.where(in_segment, span, idx[:, None])
        span_slot = span % cap
        labels = d["label"][span_slot]  # (B, n, P)
        reward, goal_terminal = self.reward_fn(labels.reshape(batch * n, -1), np.repeat(goal, n, axis=0))
        reward = np.asarray(reward, dtype=np.float32).reshape(batch, n)
        env_end = d["env_terminal"][span_slot] & in_segment
        if self.config.termination_reward != 0.0:
            reward = np.where(env_end & (reward == 0), np.float32(self.config.termination_reward), reward)
        stops = (np.asarray(goal_terminal, dtype=bool).reshape(batch, n) | env_end) & in_segment
        terminal = stops.any(axis=1)
        # The last step taken: the first stop, or else the last step still in the segment.
        last_k = np.where(terminal, stops.argmax(axis=1), in_segment.sum(axis=1) - 1)
        taken = np.arange(n)[None, :] <= last_k[:, None]
        discounts = (self.gamma ** np.arange(n, dtype=np.float64)).astype(np.float32)
        total = (reward * discounts[None, :] * taken).sum(axis=1).astype(np.float32)
        return total, terminal, idx + last_k

    def first_onsets(self, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Per absolute index i: the proposition (its index) that turns true first in the n-step
        window i..i+n-1 of i's segment, false at s_i (the lowest index on a tie), or −1 where none
        does; and which propositions held at some step from i up to that one (bool (B, P))."""
        d, cap, n = self._data, self.config.capacity, self.config.n_step
        span = idx[:, None] + np.arange(n)[None, :]
        in_segment = span < d["seg_end"][idx % cap][:, None]
        labels = d["label"][np.where(in_segment, span, idx[:, None]) % cap] & in_segment[..., None]  # (B, n, P)
        fresh = labels & ~d["start_label"][idx % cap][:, None, :]
        first = np.where(fresh.any(axis=1), fresh.argmax(axis=1), n)  # (B, P): the first step p holds
        step = first.min(axis=1)
        onset = np.where(step < n, first.argmin(axis=1), -1)
        upto = np.arange(n)[None, :] <= step[:, None]
        held = (labels & upto[..., None]).any(axis=1) | d["start_label"][idx % cap]
        return onset, held

    def _violation_goals(self, idx: np.ndarray, goal: np.ndarray, rows: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Replace goal[rows] by reach(q) ∧ maintain(!p) where p is `first_onsets` of their
        transition and q is drawn among the propositions that stay false until p holds
        (ReplayConfig.violation_share); rows without an onset or without such a q keep theirs.
        Returns the rows replaced."""
        types = self.layout.types
        if GoalType.MAINTAIN_NEG not in types or GoalType.REACH_POS not in types or not rows.size:
            return rows[:0]
        onset, held = self.first_onsets(idx[rows])
        candidates = ~held
        candidates[np.arange(len(rows)), np.maximum(onset, 0)] = False
        noise = np.where(candidates, rng.random(candidates.shape), -1.0)
        target = noise.argmax(axis=1)
        keep = (onset >= 0) & candidates.any(axis=1)
        rows, onset, target = rows[keep], onset[keep], target[keep]
        goal[rows] = 0.0
        width = len(types)
        goal[rows, target * width + types.index(GoalType.REACH_POS)] = 1.0
        goal[rows, onset * width + types.index(GoalType.MAINTAIN_NEG)] = 1.0
        return rows

    def _stay_goals(self, idx: np.ndarray, goal: np.ndarray, rows: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Replace goal[rows] by maintain(p) for a proposition p true at their start state s_i,
        drawn uniformly, and maintain(!q) for each q false there with probability `maintain_prob`
        (ReplayConfig.stay_share); rows where nothing holds keep theirs. Returns the rows replaced."""
        types = self.layout.types
        if GoalType.MAINTAIN_POS not in types or not rows.size:
            return rows[:0]
        start = self._data["start_label"][idx[rows] % self.config.capacity]  # (R, P)
        keep = start.any(axis=1)
        rows, start = rows[keep], start[keep]
        held = np.where(start, rng.random(start.shape), -1.0).argmax(axis=1)
        goal[rows] = 0.0
        width = len(types)
        goal[rows, held * width + types.index(GoalType.MAINTAIN_POS)] = 1.0
        if GoalType.MAINTAIN_NEG in types:
            avoid = ~start & (rng.random(start.shape) < self.config.maintain_prob)
            r, q = np.nonzero(avoid)
            goal[rows[r], q * width + types.index(GoalType.MAINTAIN_NEG)] = 1.0
        return rows

    def _hindsight(self, idx: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Hindsight goals for absolute indices `idx`; ok[b] is False where none exists."""
        d, cap = self._data, self.config.capacity
        slot = idx % cap
        rank_before = d["rank"][slot] - d["achieved"][slot]  # achieved steps strictly before i
        hi = d["seg_end_rank"][slot]
        strategy = self.config.strategy
        if strategy is RelabelStrategy.FUTURE:
            lo = rank_before
            ok = hi > lo
            chosen = lo + 1 + np.floor(rng.random(len(idx)) * np.maximum(hi - lo, 1)).astype(np.int64)
        elif strategy is RelabelStrategy.FINAL:
            ok = hi > rank_before
            chosen = hi
        else:  # EPISODE
            # The segment's first transitions may have been overwritten; only ranks of stored
            # transitions are valid, so start from the oldest stored transition if it is later.
            oldest_slot = (self.total - len(self)) % cap
            rank_before_oldest = d["rank"][oldest_slot] - d["achieved"][oldest_slot]
            lo = np.maximum(d["seg_start_rank"][slot], rank_before_oldest)
            ok = hi > lo
            chosen = lo + 1 + np.floor(rng.random(len(idx)) * np.maximum(hi - lo, 1)).astype(np.int64)
        chosen = np.minimum(chosen, hi)  # guards the float rounding of floor(u * n) at u → 1
        j = np.where(ok, d["achieved_at"][(np.maximum(chosen, 1) - 1) % cap], idx)
        j_slot = j % cap

        # Maintain window: labels i..j when j >= i; an earlier j (episode strategy) gets none.
        # With hindsight violations the window is just the start state s_i (count of the start label).
        forward = j >= idx
        if self.config.hindsight_violations:
            counts = d["start_label"][slot].astype(np.int64)
            window = forward.astype(np.int64)
        else:
            counts = d["true_cum"][j_slot] - d["true_cum"][slot] + d["label"][slot]
            window = np.where(forward, j - idx + 1, 0)
        goals, has_goal = hindsight_goals(
            d["label"][j_slot], counts, window, self.layout, self.config.maintain_prob, rng,
            start_labels=d["start_label"][slot] if self.config.relabel_changed else None,
            reach_literals=self.config.reach_literals,
            literal_weights=self.literal_weights() if self.config.relabel_rarity > 0 else None,
        )
        return goals, ok & has_goal

    def literal_weights(self) -> np.ndarray:
        """float (P, 2): the weight (1 + onsets)^−β of each reach literal (p, !p) in hindsight
        draws, β = `ReplayConfig.relabel_rarity` (all 1 when β = 0)."""
        return (1.0 + self._onset_total) ** -float(self.config.relabel_rarity)

    def sample_indices(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """`n` absolute indices of stored transitions, uniformly with replacement."""
        if self.total == 0:
            raise ValueError("cannot sample from an empty buffer")
        return self.total - len(self) + rng.integers(0, len(self), size=n)

    def fields_at(self, index: np.ndarray, *names: str) -> tuple[np.ndarray, ...]:
        """Copies of stored columns at absolute indices, as collected (no relabelling): e.g.
        "obs", "action", "next_obs", "label" (of next_obs), "start_label", "goal", "env_terminal"."""
        slot = np.asarray(index) % self.config.capacity
        return tuple(self._data[name][slot] for name in names)

    # ---- checkpointing ------------------------------------------------------------------------

    def state_dict(self) -> dict[str, Any]:
        """Stored data and counters as tensors and ints (loadable with torch.load(weights_only=True))."""
        n = len(self)
        return {
            "total": self.total,
            "total_achieved": self.total_achieved,
            "true_total": torch.from_numpy(self._true_total.copy()),
            "onset_total": torch.from_numpy(self._onset_total.copy()),
            # Only the filled slots: until the ring wraps they are the first n.
            "data": {k: torch.from_numpy(np.ascontiguousarray(v[:n])) for k, v in self._data.items()},
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        n = min(int(state["total"]), self.config.capacity)
        for k, v in state["data"].items():
            if v.shape[0] != n or v.shape[1:] != self._data[k].shape[1:]:
                raise ValueError(f"buffer state {k!r} has shape {tuple(v.shape)}, expected ({n}, ...)")
            self._data[k][:n] = v.numpy()
        self.total = int(state["total"])
        self.total_achieved = int(state["total_achieved"])
        self._true_total = state["true_total"].numpy().copy()
        if self._census is not None:
            self._census = LabelCensus(self.config.capacity)
            self._census.record(np.arange(n), self._data["start_label"][:n], overwrites=np.zeros(n, dtype=bool))
        if "onset_total" in state:
            self._onset_total = state["onset_total"].numpy().copy()
        else:  # a checkpoint written before the counts were kept: count what it stores
            self._onset_total = _onsets(self._data["label"][:n], self._data["start_label"][:n])


class LabelCensus:
    """How many stored transitions start from each label, and which label each ring slot holds:
    what `ReplayConfig.label_rarity` weights minibatch draws by. Labels get small integer ids in
    the order they first appear, so a draw's weights are one lookup per slot."""

    def __init__(self, capacity: int) -> None:
        self.ids = np.zeros(capacity, dtype=np.int64)
        """The id of the start label stored in each ring slot (meaningful in filled slots only)."""
        self.counts = np.zeros(0, dtype=np.int64)
        """Stored transitions per label id."""
        self._id_of: dict[bytes, int] = {}
        self._cumulative: np.ndarray | None = None

    def record(self, slots: np.ndarray, start_labels: np.ndarray, *, overwrites: np.ndarray) -> None:
        """Transitions with these start labels (bool (T, P)) are written to `slots`; `overwrites`
        marks the slots whose previous transition they replace."""
        np.subtract.at(self.counts, self.ids[slots[overwrites]], 1)
        rows, inverse = np.unique(np.asarray(start_labels, dtype=bool), axis=0, return_inverse=True)
        row_ids = np.array([self._id(row.tobytes()) for row in rows], dtype=np.int64)
        ids = row_ids[inverse.reshape(-1)]
        self.ids[slots] = ids
        np.add.at(self.counts, ids, 1)
        self._cumulative = None

    def draw_slots(self, filled: int, size: int, beta: float, rng: np.random.Generator) -> np.ndarray:
        """`size` slots among the first `filled`, each with weight (1 + its label's count)^−β."""
        if self._cumulative is None:  # `record` clears it: the stored labels changed
            # relative to the rarest stored label, whose weight is 1: a large β cannot underflow every weight to 0
            rarest = self.counts[self.counts > 0].min()
            weight = ((1.0 + self.counts) / (1.0 + rarest)) ** -float(beta)
            self._cumulative = np.cumsum(weight[self.ids[:filled]])
        cumulative = self._cumulative
        return np.minimum(np.searchsorted(cumulative, rng.random(size) * cumulative[-1], side="right"), filled - 1)

    def _id(self, key: bytes) -> int:
        if key not in self._id_of:
            self._id_of[key] = len(self._id_of)
            self.counts = np.append(self.counts, 0)
        return self._id_of[key]


def _onsets(labels: np.ndarray, start_labels: np.ndarray) -> np.ndarray:
    """int (P, 2): per literal (p, !p), the transitions (rows of labels / start_labels) that
    brought it about: p false at the start and true after, or the reverse for !p."""
    labels, start = np.asarray(labels, dtype=bool), np.asarray(start_labels, dtype=bool)
    return np.stack([(labels & ~start).sum(axis=0), (~labels & start).sum(axis=0)], axis=-1).astype(np.int64)
