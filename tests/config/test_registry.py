"""Every registry entry loads and is usable; malformed YAML and schema errors name file and key."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from ltlx.config.registry import apply_overrides, load_registry
from ltlx.config.strict import ConfigError
from ltlx.envs.catalog import ENVS
from ltlx.taskgraph.compile import compile_formula

REGISTRY = load_registry()


@pytest.mark.parametrize("name", sorted(REGISTRY.experiments))
def test_every_experiment_is_valid(name: str) -> None:
    exp = REGISTRY.experiments[name]
    assert exp.name == name and exp.env.name in ENVS
    if exp.eval_suite:
        assert REGISTRY.suite(exp.eval_suite).env == exp.env.name


def read_lidar_gain(experiment: object) -> float:
    """How steeply the experiment's SAC networks read the zone lidars, up to one factor shared by
    every env: the lidar's distance span (its gain times the arena's size), halved by
    `distance_inputs: sqrt`."""
    (_, _, span), *_ = ENVS[experiment.env.name].distance_inputs  # type: ignore[attr-defined]
    coding = experiment.agent.sac.distance_inputs  # type: ignore[attr-defined]
    assert coding in ("raw", "sqrt")
    return span * (0.5 if coding == "sqrt" else 1.0)


@pytest.mark.parametrize(
    ("variant", "base", "same_gain", "next_goal_share", "exclusive"),
    [("zones-deepltl", "zones", True, 0.5, True), ("zones-deepltl-gcrl", "zones-gcrl", False, 0.0, False)],
)
def test_deepltl_variants_change_only_env_suites_the_termination_score_and_pairs(
    variant: str, base: str, same_gain: bool, next_goal_share: float, exclusive: bool
) -> None:
    """A method on DeepLTL's variant learns as on the faithful env: same learner, explorer and
    budget; only the env, its suites and the score of leaving the arena differ, and ltlx's SAC
    also learns the pair target there. Where the base reads the lidar at half its gain, the
    variant reads its own lidar (at half the faithful gain) as it is, so both networks see the
    zones at the same gain; GCRL-LTL reads both raw. ltlx's evaluations plan on graphs read one
    zone at a time there, while training poses Table 1's goals as on the faithful env."""
    a, b = REGISTRY.experiments[variant], REGISTRY.experiments[base]
    assert a.method == b.method and a.env.name == "zones-deepltl" and a.eval_suite == "deepltl-finite"
    assert a.agent.replay.termination_reward == -1.0 and b.agent.replay.termination_reward == 0.0
    assert (read_lidar_gain(a) == read_lidar_gain(b)) is same_gain
    assert a.agent.sac.next_goal_share == next_goal_share and b.agent.sac.next_goal_share == 0.0
    assert not a.explorer.next_goal  # the pair target alone: the policy is handed one goal
    sac = replace(a.agent.sac, distance_inputs=b.agent.sac.distance_inputs, next_goal_share=b.agent.sac.next_goal_share)
    assert replace(a.agent, replay=b.agent.replay, sac=sac) == b.agent
    assert replace(a.explorer, mastered_controllable=b.explorer.mastered_controllable) == b.explorer
    assert a.task_graph.exclusive is exclusive and a.task_graph.exclusive_in_training is not exclusive
    assert replace(a.task_graph, exclusive=False, exclusive_in_training=True) == b.task_graph and a.total_steps == b.total_steps


def test_zones_trains_by_the_papers_rule_and_plans_with_the_proof() -> None:
    zones, mastered = REGISTRY.experiments["zones"].explorer, REGISTRY.experiments["zones-mastered"].explorer
    assert not zones.mastered_controllable and zones.eval_mastered_controllable and zones.tau_proven == 0.5
    assert mastered == replace(zones, mastered_controllable=True)


@pytest.mark.spot
@pytest.mark.parametrize("name", sorted(REGISTRY.suites))
def test_every_suite_formula_compiles_for_its_env(name: str) -> None:
    suite = REGISTRY.suites[name]
    env = ENVS[suite.env]
    for task in suite.tasks:
        c = compile_formula(task.formula, propositions=env.propositions, aliases=dict(env.aliases), infinite=True)
        assert c.task_graph.goal_reachable(), task  # infinite-horizon tasks: an accepting cycle is reachable


def write(tmp_path: Path, text: str) -> Path:
    (tmp_path / "exp.yaml").write_text(text)
    return tmp_path


GOOD = """
experiments:
  e1:
    description: d
    env: {name: toy}
    total_steps: 100
"""


def test_minimal_entry_and_defaults(tmp_path: Path) -> None:
    reg = load_registry(write(tmp_path, GOOD))
    e = reg.experiments["e1"]
    assert (e.seed, e.method, e.task_graph.goal_space.value) == (0, "ltlx", "full")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (GOOD.replace("total_steps: 100", "total_steps: many"), "experiments.e1.total_steps: expected an integer, got 'many'"),
        (GOOD + "    colour: red\n", "experiments.e1: unknown key 'colour'"),
        (GOOD.replace("{name: toy}", "{name: mars}"), "unknown environment 'mars'"),
        (GOOD.replace("total_steps: 100", ""), "total_steps: required key is missing"),
        (GOOD.replace("toy}", "toy}\n    task_graph: {goal_space: most}"), "goal_space: expected one of"),
        (GOOD.replace("toy}", "toy}\n    task_graph: {exclusive: true}"), "env 'toy' declares no propositions that exclude each other"),
        (GOOD + "    eval_suite: none_such\n", "unknown task suite 'none_such'"),
        ("experiments: [1, 2]\n", "expected a mapping of name -> entry"),
        ("experimentz: {}\n", "unknown top-level key 'experimentz'"),
        ("experiments:\n  e1: {description: d\n", "invalid YAML"),
        (GOOD.replace("    total_steps: 100", "    total_steps: 100\n    name: e2"), "the name is the mapping key"),
        ("suites:\n  s: {description: d, env: toy, gamma: 0.99, tasks: []}\n", "a suite needs at least one task"),
        (GOOD + "    agent: {algo: dqn, action_noise_beta: 1.0}\n", "colored noise is for SAC's continuous actions"),
        (GOOD + "    agent: {action_noise_beta: -1.0}\n", "action_noise_beta: must be >= 0 or null"),
        (GOOD + "    agent: {replay: {n_step: 0}}\n", "n_step must be >= 1"),
        ("suites:\n  s: {description: d, env: toy, gamma: 1.5, tasks: [{name: a, formula: F a, layout_seed: 1}]}\n", "gamma: must be in (0, 1]"),
    ],
)
def test_schema_errors_name_file_key_and_type(tmp_path: Path, text: str, message: str) -> None:
    with pytest.raises(ConfigError) as info:
        load_registry(write(tmp_path, text))
    assert message in str(info.value) and "exp.yaml" in str(info.value)
    assert "\n" not in str(info.value)


def test_overrides_are_revalidated(tmp_path: Path) -> None:
    reg = load_registry(write(tmp_path, GOOD))
    assert reg.experiment("e1", ["seed=5", "env.num_envs=3"]).env.num_envs == 3
    with pytest.raises(ConfigError, match="num_envs: must be >= 1"):
        reg.experiment("e1", ["env.num_envs=0"])
    assert apply_overrides({"a": {"b": 1}}, ["a.c=[1, 2]"]) == {"a": {"b": 1, "c": [1, 2]}}


def test_no_eval_of_yaml_strings(tmp_path: Path) -> None:
    reg = load_registry(write(tmp_path, GOOD.replace("description: d", "description: __import__('os')")))
    assert reg.experiments["e1"].description == "__import__('os')"
