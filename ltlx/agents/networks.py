"""Networks of the goal-conditioned learner (nn.Modules only, no training logic).

Every network takes the observation and the multi-hot goal vector g (§3.1). Observation encoders
are separate modules with an `out_dim`, so the same Q-head serves symbolic (MLP) and RGB (CNN)
observations.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from typing import Any

import torch
from torch import nn

from ltlx.agents.config import DISTANCE_CODINGS


def mlp(in_dim: int, hidden: Sequence[int], out_dim: int) -> nn.Sequential:
    """Linear layers with ReLU between them (none after the last)."""
    layers: list[nn.Module] = []
    dims = [in_dim, *hidden]
    for a, b in zip(dims[:-1], dims[1:], strict=True):
        layers += [nn.Linear(a, b), nn.ReLU()]
    layers.append(nn.Linear(dims[-1], out_dim))
    return nn.Sequential(*layers)


class FlatEncoder(nn.Module):
    """Symbolic observations: flattened, times a fixed per-feature scale (the MLP head does the work).

    The scale (ones by default) brings inputs of very different ranges to a common one, e.g.
    ZoneEnv's accelerometer, which reads gravity (9.81) where the lidar reads at most 1
    (`EnvInfo.input_scale`). Features with a `log_span` s > 0 read exp(−k · d) of a distance d
    (`EnvInfo.distance_inputs`); with `distance_coding` "sqrt" they are fed as √x = exp(−k · d / 2),
    with "linear" as 1 + log(x) / s, clipped to [0, 1], which is linear in d, and with "both" that
    linear block of obs_dim features (0 where s = 0) follows the scaled observation. Read raw, a
    zone 3 m away reads 0.05 on the lidar and one 0.5 m away 0.6; sqrt, 0.22 and 0.78, a middle way;
    linear, the near ones lose their resolution (0.3 m and 0.1 m from a zone differ by 0.03). Scale
    and spans are buffers, so they travel with the weights in every checkpoint (one saved without
    `log_span` loads as all zeros).
    """

    def __init__(
        self, obs_shape: Sequence[int], scale: Sequence[float] | None = None, log_span: Sequence[float] | None = None,
        distance_coding: str = "raw",
    ) -> None:  # fmt: skip
        super().__init__()
        if distance_coding not in DISTANCE_CODINGS:
            raise ValueError(f"distance_coding must be one of {', '.join(DISTANCE_CODINGS)}, got {distance_coding!r}")
        self.obs_dim = int(math.prod(obs_shape))
        self.distance_coding = distance_coding
        self.out_dim = self.obs_dim * (2 if distance_coding == "both" else 1)
        values = torch.ones(self.obs_dim) if scale is None else torch.as_tensor(scale, dtype=torch.float32)
        spans = torch.zeros(self.obs_dim) if log_span is None else torch.as_tensor(log_span, dtype=torch.float32)
        for name, t in (("scale", values), ("log_span", spans)):
            if t.shape != (self.obs_dim,):
                raise ValueError(f"{name} must have {self.obs_dim} entries, got {tuple(t.shape)}")
        if (spans < 0).any():
            raise ValueError("log_span entries must be >= 0")
        self.register_buffer("scale", values)
        self.register_buffer("log_span", spans)

    def _load_from_state_dict(self, state_dict: dict[str, Any], prefix: str, *args: Any, **kwargs: Any) -> None:
        state_dict.setdefault(prefix + "log_span", torch.zeros_like(self.log_span))
        super()._load_from_state_dict(state_dict, prefix, *args, **kwargs)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        x = obs.float().flatten(1) * self.scale
        if self.distance_coding == "raw":
            return x
        if self.distance_coding == "sqrt":
            return torch.where(self.log_span > 0, x.clamp_min(0.0).sqrt(), x)
        coded = (1.0 + torch.log(x.clamp_min(1e-6)) / self.log_span.clamp_min(1e-6)).clamp(0.0, 1.0)
        if self.distance_coding == "linear":
            return torch.where(self.log_span > 0, coded, x)
        return torch.cat([x, torch.where(self.log_span > 0, coded, torch.zeros_like(x))], dim=1)


class PropositionRoles(nn.Module):
    """Reads the encoded observation through the goal: one shared embedding per proposition's
    sensor block, summed by the role the goal gives that proposition.

    Some envs sense each proposition with a block of features of one shape (ZoneEnv: one 16-bin
    lidar per zone colour, `EnvInfo.proposition_inputs`). Concatenated with the multi-hot goal,
    an MLP has to learn "the zone I must not enter lies between me and the one I must reach" once
    for every ordered pair of colours, from the few layouts that put a forbidden zone on the way.
    Here every block b_p goes through one small network φ shared by all propositions, and its
    embedding e_p = φ(b_p) is summed per goal type t by the goal's entry g[p, t] (reach p,
    reach !p, maintain p, maintain !p, as `GoalLayout` orders them):

        h_t = Σ_p g[p, t] · e_p,   h_none = Σ_p [g[p, ·] = 0] · e_p,   n_t = Σ_p g[p, t]

    The output is the features outside every block, then h_1 … h_T, h_none and n_1 … n_T. It is
    the same for every renaming of the propositions (their blocks and goal entries permuted
    alike), so whatever is learnt about a forbidden zone in the way is learnt for all colours at
    once. The same idea as GenZ-LTL's observation reduction to the subgoal's reach and avoid
    sets, built here as a layer of the goal-conditioned networks.
    """

    def __init__(self, blocks: Sequence[tuple[int, int]], in_dim: int, goal_dim: int, width: int = 32) -> None:
        """`blocks`: per proposition, in goal order, the [start, stop) of its sensor block among the
        `in_dim` encoded features; every block as wide; `goal_dim` = propositions × goal types."""
        super().__init__()
        spans = [(int(a), int(b)) for a, b in blocks]
        if not spans:
            raise ValueError("proposition roles need one sensor block per proposition; the env names none")
        sizes = {b - a for a, b in spans}
        if len(sizes) != 1 or min(sizes) < 1 or any(a < 0 or b > in_dim for a, b in spans):
            raise ValueError(f"proposition blocks must be equally wide ranges within the {in_dim} inputs, got {spans}")
        if goal_dim % len(spans):
            raise ValueError(f"a goal of {goal_dim} entries does not split over {len(spans)} propositions")
        inside = torch.zeros(in_dim, dtype=torch.bool)
        for a, b in spans:
            if inside[a:b].any():
                raise ValueError(f"proposition blocks overlap: {spans}")
            inside[a:b] = True
        self.num_props, self.num_types, self.width = len(spans), goal_dim // len(spans), int(width)
        block = sizes.pop()
        self.register_buffer("block_index", torch.tensor([list(range(a, b)) for a, b in spans], dtype=torch.long), persistent=False)
        self.register_buffer("shared_index", torch.nonzero(~inside).flatten(), persistent=False)
        # Adjacent blocks in order (ZoneEnv's lidars) are read as one slice, and the features around
        # them as two: gathering by index costs a scatter in every backward pass.
        adjacent = all(b == a2 for (_, b), (a2, _) in zip(spans[:-1], spans[1:], strict=True))
        self._slices = (spans[0][0], spans[-1][1]) if adjacent else None
        self.phi = nn.Sequential(nn.Linear(block, 2 * width), nn.ReLU(), nn.Linear(2 * width, width), nn.ReLU())
        self.out_dim = int(self.shared_index.numel()) + (self.num_types + 1) * width + self.num_types

    def spans(self) -> list[list[int]]:
        """The [start, stop) of each proposition's block, as the constructor took them (for specs)."""
        return [[int(row[0]), int(row[-1]) + 1] for row in self.block_index.tolist()]

    def forward(self, z: torch.Tensor, goal: torch.Tensor) -> torch.Tensor:
        n = z.shape[0]
        if self._slices is not None:
            first, last = self._slices
            blocks, shared = z[:, first:last].reshape(n, self.num_props, -1), torch.cat([z[:, :first], z[:, last:]], dim=1)
        else:
            blocks, shared = z[:, self.block_index], z[:, self.shared_index]
        embedded = self.phi(blocks)  # (n, P, width)
        roles = goal.reshape(n, self.num_props, self.num_types).to(embedded.dtype)
        by_type = torch.einsum("npt,npw->ntw", roles, embedded).reshape(n, -1)
        unnamed = ((roles.sum(-1, keepdim=True) == 0).to(embedded.dtype) * embedded).sum(1)
        return torch.cat([shared, by_type, unnamed, roles.sum(1)], dim=-1)


def pair_goals(goal: torch.Tensor, next_goal: torch.Tensor | None, num_props: int) -> torch.Tensor:
    """The input of networks that read a goal and the one after it (`SACConfig.next_goal_share`):
    per proposition, its entries of `goal` followed by its entries of `next_goal` (all zeros:
    no next goal), so that `PropositionRoles` reads the pair as one goal of twice the types.
    Networks without roles read the same vector (num_props 1: the two goals end to end)."""
    if next_goal is None:
        next_goal = torch.zeros_like(goal)
    n = goal.shape[0]
    return torch.cat([goal.reshape(n, num_props, -1), next_goal.reshape(n, num_props, -1)], dim=-1).reshape(n, -1)


def mix_goal(z: torch.Tensor, goal: torch.Tensor, roles: PropositionRoles | None) -> torch.Tensor:
    """The goal-conditioned networks' input: the encoded observation followed by the goal, or read
    through `roles` (`PropositionRoles`) when the learner has them."""
    return torch.cat([z, goal], dim=-1) if roles is None else roles(z, goal)


def mixed_dim(encoder_dim: int, goal_dim: int, roles: PropositionRoles | None) -> int:
    return encoder_dim + goal_dim if roles is None else roles.out_dim


class OneHotEncoder(nn.Module):
    """Categorical observations (small non-negative integers, e.g. MiniGrid's symbolic grid of object,
    colour and state indices): each feature becomes a one-hot vector of its own cardinality.

    An MLP reading raw indices has to carve object types out of one number (key 5 sits between door 4
    and ball 6); one-hot inputs make each (cell, object) a separate feature. Cardinalities come from
    the observation space's per-feature upper bounds (`categories_of`)."""

    def __init__(self, cardinalities: Sequence[int]) -> None:
        super().__init__()
        sizes = torch.as_tensor(list(cardinalities), dtype=torch.long)
        if sizes.ndim != 1 or (sizes < 1).any():
            raise ValueError("one-hot cardinalities must be positive integers, one per feature")
        self.register_buffer("offsets", torch.cumsum(sizes, 0) - sizes)
        self.out_dim = int(sizes.sum())

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        index = obs.long().flatten(1) + self.offsets
        out = torch.zeros(index.shape[0], self.out_dim, device=obs.device)
        return out.scatter_(1, index, 1.0)


def categories_of(high: Any, max_cardinality: int = 64) -> tuple[int, ...]:
    """Per-feature cardinalities (upper bound + 1, flattened) of an integer observation space."""
    import numpy as np

    flat = np.asarray(high, dtype=np.float64).reshape(-1)  # float: uint8 bounds must not wrap at 255 + 1
    if flat.size == 0 or not np.all(np.isfinite(flat)) or flat.max() + 1 > max_cardinality or (flat < 0).any():
        raise ValueError(f"one-hot inputs need integer features with at most {max_cardinality} values each")
    return tuple(int(v) + 1 for v in flat)


class CNNEncoder(nn.Module):
    """RGB observations (uint8, H × W × 3, as gymnasium gives them) → a feature vector.

    `patch` 0: the first convolution (3 × 3) keeps full resolution and the others halve it.
    `patch` k > 0: the first convolution is k × k with stride k, one feature vector per k × k
    patch, and the others (3 × 3) keep that patch grid's resolution. An image rendered from a grid
    of k-pixel tiles (MiniGrid's, `obs_tile_size`) then gets one vector per grid cell, and the
    network costs a fraction of the full-resolution one (BENCHMARKS.md, "MiniGrid CNN update").
    """

    def __init__(
        self, obs_shape: Sequence[int], channels: Sequence[int] = (16, 32, 32), out_dim: int = 128, patch: int = 0
    ) -> None:
        super().__init__()
        height, width, in_channels = obs_shape
        if patch < 0 or (patch and (height % patch or width % patch)):
            raise ValueError(f"cnn patch {patch} must be 0 or divide the observation's {height} × {width} pixels")
        convs: list[nn.Module] = []
        prev = in_channels
        for k, c in enumerate(channels):
            if k == 0 and patch:
                conv = nn.Conv2d(prev, c, kernel_size=patch, stride=patch)
            else:
                conv = nn.Conv2d(prev, c, kernel_size=3, stride=1 if k == 0 or patch else 2, padding=1)
            convs += [conv, nn.ReLU()]
            prev = c
        self.convs = nn.Sequential(*convs, nn.Flatten())
        with torch.no_grad():
            flat = self.convs(torch.zeros(1, in_channels, height, width)).shape[1]
        self.head = nn.Sequential(nn.Linear(flat, out_dim), nn.ReLU())
        self.out_dim = out_dim

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        x = obs.float().permute(0, 3, 1, 2) / 255.0
        return self.head(self.convs(x))


class GoalQNetwork(nn.Module):
    """Q(s, g, ·) for discrete actions: encoder(s) ⊕ g → MLP → one value per action, or with
    `roles` (`PropositionRoles`) the encoded observation read through the goal instead of beside it."""

    def __init__(
        self, encoder: nn.Module, goal_dim: int, num_actions: int, hidden: Sequence[int], roles: PropositionRoles | None = None
    ) -> None:  # fmt: skip
        super().__init__()
        self.encoder = encoder
        self.goal_dim = int(goal_dim)
        self.roles = roles
        self.head = mlp(mixed_dim(int(encoder.out_dim), goal_dim, roles), hidden, num_actions)

    def forward(self, obs: torch.Tensor, goal: torch.Tensor) -> torch.Tensor:
        return self.head(mix_goal(self.encoder(obs), goal, self.roles))


class SquashedGaussianActor(nn.Module):
    """π(a | s, g) for actions in [-1, 1]^d: a Gaussian squashed by tanh, with its log-density.
    `encoder` turns observations into the body's input (its `out_dim` features)."""

    log_std_bounds = (-5.0, 2.0)

    def __init__(
        self, encoder: FlatEncoder, goal_dim: int, action_dim: int, hidden: Sequence[int], action_scale: Sequence[float] | None = None,
        roles: PropositionRoles | None = None,
    ) -> None:  # fmt: skip
        """`action_scale` (action_dim,): the actions are action_scale · tanh(·), commands within
        each actuator's responsive range (`SACConfig.action_range`); None: tanh(·) in [-1, 1].
        `roles`: read the observation through the goal (`PropositionRoles`) instead of beside it."""
        super().__init__()
        self.encoder = encoder
        self.roles = roles
        self.body = mlp(mixed_dim(encoder.out_dim, goal_dim, roles), hidden[:-1], hidden[-1])
        self.mean = nn.Linear(hidden[-1], action_dim)
        self.log_std = nn.Linear(hidden[-1], action_dim)
        # Not part of the weights: rebuilt from the learner's spec, so files saved without it load.
        self.register_buffer("action_scale", _action_scale(action_scale, action_dim), persistent=False)

    def forward(
        self, obs: torch.Tensor, goal: torch.Tensor, deterministic: bool = False, eps: torch.Tensor | None = None
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Returns (action, log π(action | s, g)); deterministic gives tanh(mean) (log-prob still of it).

        `eps` replaces the standard normal draw (colored exploration noise); None draws it here.
        """
        h = torch.relu(self.body(mix_goal(self.encoder(obs), goal, self.roles)))
        mean = self.mean(h)
        lo, hi = self.log_std_bounds
        log_std = lo + 0.5 * (hi - lo) * (torch.tanh(self.log_std(h)) + 1.0)  # smooth clamp
        std = log_std.exp()
        if deterministic:
            pre_tanh = mean
        else:
            pre_tanh = mean + std * (torch.randn_like(mean) if eps is None else eps)
        action = torch.tanh(pre_tanh)
        normal_logp = (-0.5 * ((pre_tanh - mean) / std) ** 2 - log_std - 0.5 * math.log(2 * math.pi)).sum(-1)
        # Change of variables for tanh, in the numerically stable form log(1 - tanh(x)^2) = 2(log 2 - x - softplus(-2x)).
        correction = (2.0 * (math.log(2.0) - pre_tanh - nn.functional.softplus(-2.0 * pre_tanh))).sum(-1)
        if self.action_scale is None:
            return action, normal_logp - correction
        return action * self.action_scale, normal_logp - correction - self.action_scale.log().sum()


class TwinQCritic(nn.Module):
    """Two independent Q(s, g, a) estimates (clipped double-Q for SAC), on one `encoder`'s features."""

    def __init__(
        self, encoder: FlatEncoder, goal_dim: int, action_dim: int, hidden: Sequence[int], action_scale: Sequence[float] | None = None,
        roles: PropositionRoles | None = None,
    ) -> None:  # fmt: skip
        """`action_scale`: the actor's (`SquashedGaussianActor`); the critic reads a / action_scale,
        so that its action inputs span [-1, 1] whatever range the commands have. `roles`: as the actor's."""
        super().__init__()
        self.encoder = encoder
        self.roles = roles
        self.goal_dim = goal_dim
        inputs = mixed_dim(encoder.out_dim, goal_dim, roles) + action_dim
        self.q1 = mlp(inputs, hidden, 1)
        self.q2 = mlp(inputs, hidden, 1)
        self.register_buffer("action_scale", _action_scale(action_scale, action_dim), persistent=False)

    def forward(self, obs: torch.Tensor, goal: torch.Tensor, action: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        if self.action_scale is not None:
            action = action / self.action_scale
        x = torch.cat([mix_goal(self.encoder(obs), goal, self.roles), action], dim=-1)
        return self.q1(x).squeeze(-1), self.q2(x).squeeze(-1)


def _action_scale(scale: Sequence[float] | None, action_dim: int) -> torch.Tensor | None:
    if scale is None:
        return None
    if len(scale) != action_dim or not all(0.0 < s <= 1.0 for s in scale):
        raise ValueError(f"action_scale needs {action_dim} values in (0, 1], got {list(scale)}")
    return torch.tensor([float(s) for s in scale], dtype=torch.float32)


class FrozenCriticBody(nn.Module):
    """A copy of a critic up to its penultimate layer, with the goal (and action) inputs that are
    not given fixed at zero: the frozen state features ψ(s) the explorer fits LSPI on.

    `encoder` is the critic's observation encoder and `body` its MLP without the output layer; both
    are deep copies with gradients off, so later training of the learner leaves ψ unchanged.
    """

    def __init__(
        self, encoder: nn.Module, body: nn.Sequential, roles: PropositionRoles | None = None, goal_dim: int = 0, paired: bool = False
    ) -> None:  # fmt: skip
        """`roles` and `goal_dim`: the critic's `PropositionRoles` and goal size, if it reads the
        observation through the goal (a missing goal is then read as all zeros). `paired`: the
        critic reads a goal and the next one (`pair_goals`); a goal given alone has no next goal."""
        super().__init__()
        self.encoder = copy.deepcopy(encoder)
        self.body = copy.deepcopy(body)
        self.roles = copy.deepcopy(roles)
        self.goal_dim = goal_dim
        self.paired = paired
        self.requires_grad_(False)

    def embed(self, obs: torch.Tensor) -> torch.Tensor:
        """The encoder's output: it does not depend on the goal, so a fit over many goals embeds once."""
        return self.encoder(obs if obs.dtype == torch.uint8 else obs.float()).float()

    def forward(self, obs: torch.Tensor, goal: torch.Tensor | None = None) -> torch.Tensor:
        return self.head(self.embed(obs), goal)

    def head(self, z: torch.Tensor, goal: torch.Tensor | None = None) -> torch.Tensor:
        if goal is not None and self.paired:
            goal = pair_goals(torch.atleast_2d(goal.float()), None, self.roles.num_props if self.roles is not None else 1)
        if self.roles is not None:
            g = z.new_zeros(len(z), self.goal_dim) if goal is None else goal.float().expand(len(z), -1)
            parts = [self.roles(z, g)]
        else:
            parts = [z] if goal is None else [z, goal.float().expand(len(z), -1)]
        filled = sum(p.shape[1] for p in parts)
        zeros = self.body[0].in_features - filled  # the remaining goal (and action) slots of the input
        return self.body(torch.cat([*parts, z.new_zeros(len(z), zeros)], dim=-1))
