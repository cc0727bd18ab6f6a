"""benchmarks/minigrid_aliasing.py: per-stage distances, aliasing and the policies it builds."""

from __future__ import annotations

import sys

import pytest

from tests.repo_scripts import ROOT, load_script

sys.path.insert(0, str(ROOT / "benchmarks"))  # the script imports minigrid_ladder as its neighbour
aliasing = load_script("benchmarks/minigrid_aliasing.py")


@pytest.fixture(scope="module")
def stages() -> list:
    found, skipped = aliasing.read_stages(6)
    assert skipped < 6
    return found


def test_the_reference_layouts_first_stage_is_five_steps_from_the_red_key() -> None:
    from ltlx.envs.minigrid import Action, TwoKeysTwoDoorsEnv

    env = TwoKeysTwoDoorsEnv(observation="symbolic", layout="reference")
    env.reset(seed=0)
    stage = aliasing.read_stage(env)
    # From (2, 3) facing right to the key at (1, 1): back to (1, 3), turn left, forward, pick up.
    # Turning left first costs one step more (up to (2, 1), turn left, pick up).
    assert stage.index == 0 and stage.start == ((2, 3), 0) and stage.dist[stage.start] == 4
    excess = stage.excess(stage.start)
    assert excess[Action.BACKWARD] == 0 and excess[Action.TURN_LEFT] == 1 and excess[Action.FORWARD] > 0


def test_stages_follow_the_subgoal_order_and_every_pose_has_an_optimal_action(stages: list) -> None:
    assert [st.index for st in stages[:5]] == [0, 1, 2, 3, 4]
    for st in stages:
        assert st.start in st.dist
        for pose in st.views:
            excess = st.excess(pose)
            assert excess.min() == 0 and (excess >= 0).all()


def test_a_policy_that_sees_the_whole_history_of_one_layout_reaches_every_subgoal(stages: list) -> None:
    # One layout's stages alone, with the plan's start: the min-max policy over that layout's views
    # may still alias within it, but the hill-climbed one reaches every stage's subgoal from its
    # start, and the drop stage has no aliased view at all (any free cell in front will do).
    one = stages[:5]
    policy = aliasing.improve(one, aliasing.history_policy(one, 1), 1)
    assert all(aliasing.rollout(st, policy, st.start, 1) is not None for st in one)
    (drop,) = [r for r in aliasing.measure(one, [1]) if r["stage"] == "drop red key" and not r["searched"]]
    assert drop["aliased_poses"] == 0 and drop["reaches_all_poses"] == 1.0


def test_histories_pad_with_the_view_where_the_walk_back_stopped(stages: list) -> None:
    st = stages[0]
    found = aliasing.histories(st, 2)
    start_view = st.views[st.start]
    assert (start_view, start_view) in found[st.start]  # nothing seen before: the view twice
    assert all(len(h) == 2 and h[0] == st.views[pose] for pose, hs in found.items() for h in hs)
