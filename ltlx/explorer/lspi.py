"""Seek and avoid general value functions by least-squares policy iteration (§3.2, spec §A.6).

For every tracked goal g with condition c_g, two GVFs are fitted on the same batch of replay
transitions (s_i, a_i, s'_i):

- seek:  cumulant  c_g(s'_i) ∈ {0, 1}, terminating where c_g(s'_i) holds (or the env terminated);
- avoid: cumulant −c_g(s'_i), same termination; so V_seek ∈ [0, 1] is a discounted probability
  of reaching g when trying to, and −V_avoid ∈ [0, 1] that of being forced into g when trying not to.

Features are linear: φ(s, a) = ψ(s) ⊗ e_a over a finite action set (Box actions are discretised
on a grid, `action_grid`), so Φ has one block of d columns per action. LSTDQ for a target policy π
solves (A + λI) w = b with

    A = Σ_i φ(s_i, a_i) [φ(s_i, a_i) − γ_i Σ_a' π(a' | s'_i) φ(s'_i, a')]ᵀ,   b = Σ_i φ(s_i, a_i) r_i,

γ_i = γ unless the transition terminates the GVF (then 0), and λ = ridge · tr(ΦᵀΦ) / k. The block
structure is used to build A in O(n·|A|·d²) instead of O(n·k²). LSPI starts from the uniform
random policy (w₀ = 0 with ties broken uniformly), so with the paper's two iterations it evaluates
the uniform policy, then the policy greedy with respect to that evaluation. Each GVF's policy is
greedy with respect to its own Q; iteration 1 is shared (avoid's w is −seek's). Off-policy LSTD
can blow up; a solve whose |Q| exceeds `VALUE_BOUND` on the sampled states (the returns lie in
[-1, 1]) is repeated with 10x the ridge, up to three times.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import torch


def action_grid(action_dim: int, bins: int) -> np.ndarray:
    """Every combination of `bins` evenly spaced values in [-1, 1] per dimension: (bins**D, D)."""
    values = np.linspace(-1.0, 1.0, bins)
    return np.array(list(itertools.product(values, repeat=action_dim)), dtype=np.float32)


def discretise(actions: np.ndarray, bins: int) -> np.ndarray:
    """Index into `action_grid` of the nearest grid point of each continuous action (n, D)."""
    a = np.clip(np.asarray(actions, dtype=np.float64), -1.0, 1.0)
    per_dim = np.rint((a + 1.0) / 2.0 * (bins - 1)).astype(np.int64)
    radix = bins ** np.arange(a.shape[1] - 1, -1, -1)
    return per_dim @ radix


@dataclass(frozen=True, slots=True)
class _Design:
    """The transitions grouped by action: rows and ψ(s) of each action's block, and ΦᵀΦ (block diagonal)."""

    rows: tuple[torch.Tensor, ...]
    blocks: tuple[torch.Tensor, ...]
    gram: torch.Tensor
    num_actions: int
    dim: int
    live_dim: int
    """Columns of ψ that are not zero everywhere (`FeatureMap` pads rank-deficient features with
    zero columns; the ridge is scaled by the mean diagonal over the others)."""

    @staticmethod
    def of(psi: np.ndarray, actions: np.ndarray, num_actions: int) -> _Design:
        d = psi.shape[1]
        psi_t = torch.as_tensor(psi, dtype=torch.float64)
        rows = tuple(torch.as_tensor(np.flatnonzero(actions == a)) for a in range(num_actions))
        blocks = tuple(psi_t[r] for r in rows)
        gram = torch.block_diag(*(x.T @ x for x in blocks))
        live = max(int((psi_t != 0).any(dim=0).sum()), 1)
        return _Design(rows, blocks, gram, num_actions, d, live)


def lstdq(
    psi: np.ndarray,
    actions: np.ndarray,
    psi_next: np.ndarray,
    next_policy: np.ndarray,
    cumulant: np.ndarray,
    continuation: np.ndarray,
    num_actions: int,
    ridge: float,
    design: _Design | None = None,
) -> np.ndarray:
    """Weights W (|A|, d) with Q(s, a) = ψ(s) · W[a] for the policy `next_policy` ((n, |A|) probabilities at s').

    Only the block row of a_i is non-zero in φ(s_i, a_i), so A's block row a is
    X_aᵀ X_a e_a − X_aᵀ [γ_i π(·|s'_i) ⊗ ψ(s'_i)]_{i: a_i = a}: O(n·|A|·d²) work. The algebra runs
    in torch (float64), which obeys torch.set_num_threads; numpy's OpenBLAS starts a thread per
    core, which is several times slower on a shared 2-core machine.
    """
    n, d = psi.shape
    k = num_actions * d
    design = _Design.of(psi, actions, num_actions) if design is None else design
    weights = torch.as_tensor(continuation, dtype=torch.float64)[:, None] * torch.as_tensor(next_policy, dtype=torch.float64)
    next_weighted = (weights[:, :, None] * torch.as_tensor(psi_next, dtype=torch.float64)[:, None, :]).reshape(n, k)
    r = torch.as_tensor(cumulant, dtype=torch.float64)
    a_mat = design.gram.clone()
    b_vec = torch.zeros(k, dtype=torch.float64)
    for a, (rows, x) in enumerate(zip(design.rows, design.blocks, strict=True)):
        if len(rows):
            a_mat[a * d : (a + 1) * d] -= x.T @ next_weighted[rows]
            b_vec[a * d : (a + 1) * d] = x.T @ r[rows]
    lam = ridge * max(float(design.gram.diagonal().sum()), 1e-12) / (num_actions * design.live_dim)
    w = torch.linalg.solve(a_mat + lam * torch.eye(k, dtype=torch.float64), b_vec)
    return w.numpy().reshape(num_actions, d)


def q_values(w: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """Q (n, |A|) of weights (|A|, d) at features (n, d)."""
    return (torch.as_tensor(psi, dtype=torch.float64) @ torch.as_tensor(w, dtype=torch.float64).T).numpy()


def lspi_seek_avoid(
    psi: np.ndarray,
    actions: np.ndarray,
    psi_next: np.ndarray,
    achieved_next: np.ndarray,
    env_terminal: np.ndarray,
    *,
    num_actions: int,
    gamma: float,
    ridge: float,
    iterations: int = 2,
) -> tuple[np.ndarray, np.ndarray]:
    """Seek and avoid weights, each (G, |A|, d), for the G goal columns of `achieved_next` (n, G) bool."""
    n, d = psi.shape
    num_goals = achieved_next.shape[1]
    uniform = np.full((n, num_actions), 1.0 / num_actions)
    w_seek = np.zeros((num_goals, num_actions, d))
    w_avoid = np.zeros((num_goals, num_actions, d))
    design = _Design.of(psi, actions, num_actions)
    for g in range(num_goals):
        hit = achieved_next[:, g].astype(np.float64)
        cont = gamma * (1.0 - hit) * (1.0 - env_terminal.astype(np.float64))
        def solve(policy: np.ndarray, cumulant: np.ndarray) -> np.ndarray:
            return _bounded_lstdq(psi, actions, psi_next, policy, cumulant, cont, num_actions, ridge, design)

        first = solve(uniform, hit)
        seek, avoid = first, -first
        for _ in range(iterations - 1):
            seek = solve(_greedy(seek, psi_next), hit)
            avoid = solve(_greedy(avoid, psi_next), -hit)
        w_seek[g], w_avoid[g] = seek, avoid
    return w_seek, w_avoid


VALUE_BOUND = 1.5
"""Seek/avoid returns lie in [-1, 1]; an LSTDQ solution with |Q| above this bound at the sampled
states is a blow-up of the (off-policy, hence not always stable) solve."""


def _bounded_lstdq(
    psi: np.ndarray,
    actions: np.ndarray,
    psi_next: np.ndarray,
    policy: np.ndarray,
    cumulant: np.ndarray,
    cont: np.ndarray,
    num_actions: int,
    ridge: float,
    design: _Design,
    retries: int = 3,
) -> np.ndarray:
    """LSTDQ, re-solved with 10x the ridge (up to `retries` times) while |Q| exceeds VALUE_BOUND."""
    for _ in range(retries + 1):
        w = lstdq(psi, actions, psi_next, policy, cumulant, cont, num_actions, ridge, design)
        if np.abs(q_values(w, psi)).max() <= VALUE_BOUND:
            break
        ridge *= 10.0
    return w


def _greedy(w: np.ndarray, psi: np.ndarray) -> np.ndarray:
    q = q_values(w, psi)
    policy = np.zeros_like(q)
    policy[np.arange(len(q)), q.argmax(axis=1)] = 1.0
    return policy


def state_values(w: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """V(s) = max_a Q(s, a) for every goal: (n, G) from weights (G, |A|, d) and features (n, d)."""
    q = torch.einsum("nd,gad->nga", torch.as_tensor(psi, dtype=torch.float64), torch.as_tensor(w, dtype=torch.float64))
    return q.max(dim=2).values.numpy()


@dataclass(frozen=True, slots=True)
class FeatureMap:
    """Whitened principal components of raw state features, plus a bias column: ψ(s) ∈ ℝ^(dim+1).

    Where the features span fewer than `dim` directions (a critic whose units have died for some
    goal's input) the missing components are zero columns, so every goal's ψ has the same width and
    the per-goal weights stack; with the ridge term a zero column gets weight 0 and leaves the
    other weights as they are."""

    mean: np.ndarray
    projection: np.ndarray

    @staticmethod
    def fit(raw: np.ndarray, dim: int) -> FeatureMap:
        x = np.asarray(raw, dtype=np.float64)
        mean = x.mean(axis=0)
        _, s_t, vt_t = torch.linalg.svd(torch.as_tensor(x - mean), full_matrices=False)
        s, vt = s_t.numpy(), vt_t.numpy()
        keep = int(min(dim, (s > 1e-8 * max(s.max(initial=0.0), 1e-12)).sum()))
        scale = s[:keep] / np.sqrt(max(len(x) - 1, 1))
        projection = np.zeros((x.shape[1], dim))
        projection[:, :keep] = vt[:keep].T / scale
        return FeatureMap(mean=mean, projection=projection)

    def __call__(self, raw: np.ndarray) -> np.ndarray:
        centred = torch.as_tensor(np.asarray(raw, dtype=np.float64) - self.mean)
        z = (centred @ torch.as_tensor(self.projection)).numpy()
        return np.hstack([z, np.ones((len(z), 1))])
