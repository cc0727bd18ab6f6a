"""LTL2Action's networks (spec baselines.md §3.4): R-GCN formula encoder, env encoder, actor-critic.

`RGCNEncoder` is RGCN_8x32_ROOT_SHARED written with `index_add_` message passing (no DGL):
h0 = Linear(categories → 32)(one-hot); then one shared relational layer, applied 8 times,

    h ← tanh( Σ_r Σ_{j → i of type r} W_r [h_j ; h0_j] / deg(i)  +  b ),

(4 relations: self, arg, arg1, arg2; deg(i) = number of edges into i, self-loop included — DGL's
"right" normalisation), and the root's vector → Linear(32 → 32) is the formula embedding. Every
operation is per node or a sum over in-edges, so the output does not depend on the order in
which nodes are stored.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import torch
from torch import nn

from ltlx.baselines.ltl2action.graph import NUM_EDGE_TYPES, FormulaGraph


def init_row_normalised(module: nn.Module) -> None:
    """ikostrikov / torch-ac initialisation: Gaussian weights, each output row scaled to unit norm; zero bias."""
    if isinstance(module, nn.Linear):
        with torch.no_grad():
            module.weight.normal_(0.0, 1.0)
            module.weight.div_(module.weight.pow(2).sum(1, keepdim=True).sqrt())
            if module.bias is not None:
                module.bias.zero_()


class RGCNEncoder(nn.Module):
    def __init__(self, num_categories: int, hidden: int = 32, rounds: int = 8, out_dim: int = 32) -> None:
        super().__init__()
        self.num_categories, self.rounds, self.out_dim = num_categories, rounds, out_dim
        self.embed = nn.Linear(num_categories, hidden)
        # One shared relational layer: per relation a (2·hidden → hidden) matrix, one bias.
        self.rel_weight = nn.Parameter(torch.empty(NUM_EDGE_TYPES, 2 * hidden, hidden))
        self.rel_bias = nn.Parameter(torch.zeros(hidden))
        nn.init.xavier_uniform_(self.rel_weight.view(NUM_EDGE_TYPES * 2 * hidden, hidden), gain=math.sqrt(2.0))
        self.readout = nn.Linear(hidden, out_dim)

    def forward(self, g: FormulaGraph) -> torch.Tensor:
        """Embeddings (num_graphs, out_dim) of a batched graph."""
        x = nn.functional.one_hot(g.categories, self.num_categories).float()
        h0 = self.embed(x)
        deg = torch.zeros(g.num_nodes, device=h0.device).index_add_(0, g.dst, torch.ones_like(g.dst, dtype=h0.dtype))
        h = h0
        for _ in range(self.rounds):
            z = torch.cat([h, h0], dim=-1)
            per_rel = torch.einsum("nd,rde->rne", z, self.rel_weight)  # (R, n, hidden)
            msg = per_rel[g.edge_type, g.src]  # (m, hidden)
            agg = torch.zeros_like(h).index_add_(0, g.dst, msg) / deg.unsqueeze(-1)
            h = torch.tanh(agg + self.rel_bias)
        return self.readout(h[g.roots])


def _mlp(dims: Sequence[int], act: type[nn.Module]) -> nn.Sequential:
    layers: list[nn.Module] = []
    for a, b in zip(dims[:-1], dims[1:], strict=True):
        layers += [nn.Linear(a, b), act()]
    return nn.Sequential(*layers)


class ActorCritic(nn.Module):
    """concat(env encoder(obs), formula embedding) → actor (3 × 64 ReLU) and critic (64 tanh → 1).

    Discrete actions: categorical logits. Continuous: mean = 2·tanh(linear), std = softplus(tanh(linear)) + 1e-3
    (an unsquashed Gaussian; the env clips to its box, as LTL2Action's ZoneEnv does).
    """

    def __init__(self, obs_dim: int, num_categories: int, *, action_dim: int, discrete: bool, obs_hidden: Sequence[int] = (128, 64)) -> None:
        super().__init__()
        self.discrete, self.action_dim = discrete, action_dim
        self.env_encoder = _mlp([obs_dim, *obs_hidden], nn.ReLU)
        self.formula_encoder = RGCNEncoder(num_categories)
        joint = obs_hidden[-1] + self.formula_encoder.out_dim
        self.actor_body = _mlp([joint, 64, 64, 64], nn.ReLU)
        self.actor_head = nn.Linear(64, action_dim if discrete else 2 * action_dim)
        self.critic = nn.Sequential(nn.Linear(joint, 64), nn.Tanh(), nn.Linear(64, 1))
        for m in (self.env_encoder, self.actor_body, self.actor_head, self.critic):
            m.apply(init_row_normalised)

    def forward(self, obs: torch.Tensor, formula_emb: torch.Tensor) -> tuple[torch.distributions.Distribution, torch.Tensor]:
        z = torch.cat([self.env_encoder(obs.float()), formula_emb], dim=-1)
        out = self.actor_head(self.actor_body(z))
        if self.discrete:
            dist: torch.distributions.Distribution = torch.distributions.Categorical(logits=out)
        else:
            mean, raw_std = out.split(self.action_dim, dim=-1)
            std = nn.functional.softplus(torch.tanh(raw_std)) + 1e-3
            dist = torch.distributions.Independent(torch.distributions.Normal(2.0 * torch.tanh(mean), std), 1)
        return dist, self.critic(z).squeeze(-1)
