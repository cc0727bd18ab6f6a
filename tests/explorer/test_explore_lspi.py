"""LSPI recovers known seek/avoid values on small MDPs with tabular features."""

from __future__ import annotations

import numpy as np

from ltlx.explorer.lspi import FeatureMap, action_grid, discretise, lspi_seek_avoid, state_values

GAMMA = 0.9


def chain_data(n_states: int = 5, repeats: int = 3) -> tuple[np.ndarray, ...]:
    """A deterministic chain 0..n-1, actions 0 = left, 1 = right (walls clip); every (s, a) `repeats` times.
    The goal is state n-1 (achieved on arriving there)."""
    s, a = np.meshgrid(np.arange(n_states - 1), np.arange(2), indexing="ij")  # the goal state is terminal
    s, a = np.repeat(s.ravel(), repeats), np.repeat(a.ravel(), repeats)
    nxt = np.clip(s + np.where(a == 1, 1, -1), 0, n_states - 1)
    eye = np.eye(n_states)
    return eye[s], a, eye[nxt], (nxt == n_states - 1)[:, None], np.zeros(len(s), dtype=bool)


def test_two_iterations_recover_the_optimal_seek_values_on_a_chain() -> None:
    psi, a, psi_next, hit, term = chain_data()
    w_seek, w_avoid = lspi_seek_avoid(psi, a, psi_next, hit, term, num_actions=2, gamma=GAMMA, ridge=1e-9, iterations=2)
    v_seek = state_values(w_seek, np.eye(5)[:4])[:, 0]
    # Greedy w.r.t. the uniform policy's Q already walks right: V*(s) = γ^(steps to the goal − 1).
    np.testing.assert_allclose(v_seek, [GAMMA**3, GAMMA**2, GAMMA, 1.0], atol=1e-6)
    # Walking left forever avoids the goal everywhere except next to it, where the wall... is not:
    # from state 3 going left to 2 avoids it too, so V_avoid = 0 everywhere.
    np.testing.assert_allclose(state_values(w_avoid, np.eye(5)[:4])[:, 0], 0.0, atol=1e-6)


def test_one_iteration_evaluates_the_uniform_random_policy() -> None:
    psi, a, psi_next, hit, term = chain_data(n_states=3)
    w_seek, _ = lspi_seek_avoid(psi, a, psi_next, hit, term, num_actions=2, gamma=GAMMA, ridge=1e-9, iterations=1)
    q = np.einsum("sd,ad->sa", np.eye(3)[:2], w_seek[0])
    # Uniform policy: Q(s,a) = c + γ·½(Q(s',0)+Q(s',1)); solve the 4 equations by hand (numerically).
    m = np.zeros((4, 4))
    r = np.zeros(4)
    idx = {(0, 0): 0, (0, 1): 1, (1, 0): 2, (1, 1): 3}
    for (s, act), i in idx.items():
        nxt = min(max(s + (1 if act else -1), 0), 2)
        m[i, i] = 1.0
        if nxt == 2:
            r[i] = 1.0
        else:
            m[i, idx[(nxt, 0)]] -= GAMMA / 2
            m[i, idx[(nxt, 1)]] -= GAMMA / 2
    expected = np.linalg.solve(m, r).reshape(2, 2)
    np.testing.assert_allclose(q, expected, atol=1e-6)


def test_unavoidable_goal_has_avoid_value_minus_one() -> None:
    """Two states: from 0 every action leads to the goal state 1: forced in, so −V_avoid = 1 = V_seek (gap 0)."""
    psi = np.eye(2)[[0, 0, 0, 0]]
    a = np.array([0, 1, 0, 1])
    psi_next = np.eye(2)[[1, 1, 1, 1]]
    hit = np.ones((4, 1), dtype=bool)
    w_seek, w_avoid = lspi_seek_avoid(psi, a, psi_next, hit, np.zeros(4, dtype=bool), num_actions=2, gamma=GAMMA, ridge=1e-9)
    assert abs(state_values(w_seek, np.eye(2)[:1])[0, 0] - 1.0) < 1e-6
    assert abs(state_values(w_avoid, np.eye(2)[:1])[0, 0] + 1.0) < 1e-6


def test_action_grid_and_nearest_point_discretisation() -> None:
    grid = action_grid(2, 3)
    assert grid.shape == (9, 2)
    idx = discretise(np.array([[-0.9, 0.8], [0.1, -0.2], [1.0, 1.0]]), 3)
    np.testing.assert_array_equal(grid[idx], [[-1, 1], [0, 0], [1, 1]])


def test_feature_map_whitens_and_adds_a_bias() -> None:
    rng = np.random.default_rng(0)
    raw = rng.normal(size=(500, 6)) @ rng.normal(size=(6, 6)) + 3.0
    fmap = FeatureMap.fit(raw, 4)
    z = fmap(raw)
    assert z.shape == (500, 5) and np.all(z[:, -1] == 1.0)
    np.testing.assert_allclose(z[:, :-1].mean(axis=0), 0.0, atol=1e-9)
    np.testing.assert_allclose(np.cov(z[:, :-1].T), np.eye(4), atol=1e-6)


def test_rank_deficient_features_keep_the_full_width_and_the_same_values() -> None:
    """Goals whose features span fewer directions still get ψ of width dim + 1 (zero columns), so
    their weights stack with the others', and the zero columns change no value."""
    rng = np.random.default_rng(1)
    raw = rng.normal(size=(400, 2)) @ rng.normal(size=(2, 6))  # rank 2 in 6 columns
    full, narrow = FeatureMap.fit(raw, 4), FeatureMap.fit(raw, 2)
    psi, psi_narrow = full(raw), narrow(raw)
    assert psi.shape == (400, 5) and np.all(psi[:, 2:4] == 0.0)
    np.testing.assert_allclose(psi[:, [0, 1, 4]], psi_narrow, atol=1e-12)
    actions = rng.integers(0, 3, size=400)
    order = rng.permutation(400)
    cumulant = (raw[:, :1] > 1.0).astype(np.float64)
    terminal = np.zeros((400,), dtype=bool)
    args = dict(num_actions=3, gamma=0.9, ridge=1e-2, iterations=2)
    w_full = lspi_seek_avoid(psi, actions, psi[order], cumulant, terminal, **args)[0]
    w_narrow = lspi_seek_avoid(psi_narrow, actions, psi_narrow[order], cumulant, terminal, **args)[0]
    np.testing.assert_allclose(state_values(w_full, psi), state_values(w_narrow, psi_narrow), atol=1e-8)
