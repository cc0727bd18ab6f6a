"""Minibatch draws weighted by how rare their start label is in the buffer (`ReplayConfig.label_rarity`)."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from ltlx.buffers.config import ReplayConfig
from ltlx.buffers.replay import SegmentReplayBuffer
from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace, goal_reward

PROPS = ("a", "b", "c")


def _buffer(capacity: int, label_rarity: float) -> SegmentReplayBuffer:
    layout = GoalLayout(PROPS, GoalSpace.REACH)
    return SegmentReplayBuffer(
        obs_shape=(1,), obs_dtype=np.float32, action_shape=(1,), action_dtype=np.float32, layout=layout,
        reward_fn=functools.partial(goal_reward, layout=layout),
        config=ReplayConfig(capacity=capacity, relabel_ratio=0.0, label_rarity=label_rarity),
    )


def _add(buffer: SegmentReplayBuffer, labels: np.ndarray) -> None:
    """One segment whose transitions start from `labels` (bool (T, P)); obs holds the absolute index."""
    start, length = buffer.total, len(labels)
    obs = np.arange(start, start + length, dtype=np.float32)[:, None]
    reached = np.concatenate([labels[1:], labels[-1:]])  # the label of s_{i+1} is the next one's start
    buffer.add_segment(
        obs=obs, actions=np.zeros((length, 1), np.float32), next_obs=obs, labels=reached, start_label=labels[0],
        goal=buffer.layout.encode(Goal.of(reach={"c": True})), env_terminated=False,
    )


def _segments(rng: np.random.Generator, count: int, rare_share: float) -> list[np.ndarray]:
    """Segments of 1–9 transitions, each starting from {a} (common) or {b} (rare) throughout."""
    out = []
    for _ in range(count):
        row = np.array([False, True, False]) if rng.random() < rare_share else np.array([True, False, False])
        out.append(np.repeat(row[None], int(rng.integers(1, 10)), axis=0))
    return out


def _start_labels(buffer: SegmentReplayBuffer, index: np.ndarray) -> np.ndarray:
    (start,) = buffer.fields_at(index, "start_label")
    return start


def test_weight_one_equalises_the_labels_mass() -> None:
    """β = 1: each label's transitions together weigh n/(1+n) ≈ 1, so a label stored in a tenth
    of the buffer is drawn about half the time (a tenth of the time uniformly)."""
    rng = np.random.default_rng(0)
    uniform, weighted = _buffer(50_000, 0.0), _buffer(50_000, 1.0)
    for labels in _segments(rng, 400, rare_share=0.1):
        _add(uniform, labels)
        _add(weighted, labels)
    stored_rare = _start_labels(uniform, np.arange(uniform.total))[:, 1].mean()
    draws = np.random.default_rng(1)
    rare_uniform = _start_labels(uniform, uniform.sample(20_000, draws).index)[:, 1].mean()
    rare_weighted = _start_labels(weighted, weighted.sample(20_000, draws).index)[:, 1].mean()
    assert 0.05 < stored_rare < 0.15
    assert abs(rare_uniform - stored_rare) < 0.02
    assert abs(rare_weighted - 0.5) < 0.02


def test_zero_keeps_the_uniform_stream() -> None:
    """β = 0 draws the indices a uniform draw makes from the same generator."""
    buffer = _buffer(1_000, 0.0)
    for labels in _segments(np.random.default_rng(2), 300, rare_share=0.3):
        _add(buffer, labels)
    oldest = buffer.total - len(buffer)
    expected = oldest + np.random.default_rng(3).integers(0, len(buffer), size=64)
    assert np.array_equal(buffer.sample(64, np.random.default_rng(3)).index, expected)


def test_counts_follow_the_ring_and_draws_stay_inside_it() -> None:
    """After the ring has wrapped, the census counts exactly what is stored, and every drawn
    index is a stored one whose obs is that index."""
    buffer = _buffer(300, 0.5)
    for labels in _segments(np.random.default_rng(4), 400, rare_share=0.2):
        _add(buffer, labels)
    assert buffer.total > 3 * 300
    stored = _start_labels(buffer, np.arange(buffer.total - len(buffer), buffer.total))
    census = buffer._census
    assert census is not None
    by_label = {row.tobytes(): int(n) for row, n in zip(*np.unique(stored, axis=0, return_counts=True), strict=True)}
    ids = {key: census._id_of[key] for key in by_label}
    assert {key: int(census.counts[i]) for key, i in ids.items()} == by_label
    assert census.counts.sum() == len(buffer)
    batch = buffer.sample(2_000, np.random.default_rng(5))
    assert batch.index.min() >= buffer.total - len(buffer) and batch.index.max() < buffer.total
    assert np.array_equal(batch.obs[:, 0], batch.index.astype(np.float32))


def test_a_loaded_buffer_draws_what_the_saved_one_draws() -> None:
    """The census is rebuilt from the stored labels on loading, so a resumed run samples the same
    minibatches (ids may be numbered differently; the weights are the same)."""
    saved = _buffer(300, 1.0)
    for labels in _segments(np.random.default_rng(6), 200, rare_share=0.2):
        _add(saved, labels)
    loaded = _buffer(300, 1.0)
    loaded.load_state_dict(saved.state_dict())
    a = saved.sample(256, np.random.default_rng(7)).index
    b = loaded.sample(256, np.random.default_rng(7)).index
    assert np.array_equal(a, b)


def test_a_large_exponent_draws_the_rarest_label() -> None:
    """Weights are relative to the rarest stored label, so β = 400 (where (1 + n)^−β underflows
    to 0 for every count here) still draws: only the rarest label's transitions."""
    buffer = _buffer(10_000, 400.0)
    for labels in _segments(np.random.default_rng(8), 200, rare_share=0.2):
        _add(buffer, labels)
    rare = _start_labels(buffer, buffer.sample(500, np.random.default_rng(9)).index)[:, 1]
    assert rare.all()


@pytest.mark.parametrize("beta", [-1.0, float("inf"), float("nan")])
def test_negative_or_infinite_exponents_are_refused(beta: float) -> None:
    with pytest.raises(ValueError, match="label_rarity must be finite and >= 0"):
        ReplayConfig(label_rarity=beta)
