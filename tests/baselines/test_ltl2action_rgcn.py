"""LTL2Action's formula graph and R-GCN: structure, node-order invariance, batching."""

from __future__ import annotations

import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlx.baselines.ltl2action.graph import EDGE_ARG, EDGE_ARG1, EDGE_ARG2, EDGE_SELF, Vocabulary, batch_graphs, build_graph, permute_nodes
from ltlx.baselines.ltl2action.model import ActorCritic, RGCNEncoder
from ltlx.ltl.formula import ap, op
from ltlx.ltl.ltl2action_progression import to_ltl2action
from tests.formula_strategies import PROPS, co_safe_formulas

VOCAB = Vocabulary(PROPS)
torch.manual_seed(0)
ENCODER = RGCNEncoder(VOCAB.size)


def test_graph_of_the_docstring_example():
    g = build_graph(op("U", op("Not", ap("a")), ap("b")), VOCAB)
    assert g.categories.tolist() == [6, 2, 9, 10]  # until, not, a, b
    edges = set(zip(g.src.tolist(), g.dst.tolist(), g.edge_type.tolist(), strict=True))
    assert edges == {(0, 0, EDGE_SELF), (1, 1, EDGE_SELF), (2, 2, EDGE_SELF), (3, 3, EDGE_SELF), (1, 0, EDGE_ARG1), (3, 0, EDGE_ARG2), (2, 1, EDGE_ARG)}
    assert g.roots.tolist() == [0] and VOCAB.size == 22


@settings(max_examples=60, deadline=None)
@given(co_safe_formulas().map(to_ltl2action), st.randoms(use_true_random=False))
def test_embedding_is_invariant_to_the_order_nodes_are_stored_in(formula, rnd):
    g = build_graph(formula, VOCAB)
    order = list(range(g.num_nodes))
    rnd.shuffle(order)
    shuffled = permute_nodes(g, torch.tensor(order))
    with torch.no_grad():
        torch.testing.assert_close(ENCODER(shuffled), ENCODER(g), rtol=1e-5, atol=1e-5)


def test_batched_graphs_embed_like_single_graphs_and_formulas_differ():
    fs = [to_ltl2action(f) for f in (op("U", op("Not", ap("a")), ap("b")), op("U", op("Not", ap("b")), ap("a")), op("F", ap("c")))]
    with torch.no_grad():
        together = ENCODER(batch_graphs([build_graph(f, VOCAB) for f in fs]))
        alone = torch.cat([ENCODER(build_graph(f, VOCAB)) for f in fs])
    torch.testing.assert_close(together, alone, rtol=1e-5, atol=1e-5)
    assert (together[0] - together[1]).abs().max() > 1e-4  # swapping avoid and reach changes the embedding


def test_actor_critic_shapes_and_continuous_head():
    torch.manual_seed(0)
    net = ActorCritic(76, VOCAB.size, action_dim=2, discrete=False)
    emb = net.formula_encoder(batch_graphs([build_graph(op("F", ap("a")), VOCAB)] * 5))
    dist, value = net(torch.zeros(5, 76), emb)
    assert dist.mean.shape == (5, 2) and value.shape == (5,)
    assert (dist.mean.abs() <= 2).all() and (dist.stddev > 1e-3).all()
    linear = net.actor_body[0]
    torch.testing.assert_close(linear.weight.norm(dim=1), torch.ones(64))  # row-normalised initialisation
