"""benchmarks/minigrid_ladder.py: the oracle high level's subgoal order and its layout settings."""

from __future__ import annotations

import numpy as np
import pytest

from tests.repo_scripts import load_script

ladder = load_script("benchmarks/minigrid_ladder.py")


@pytest.mark.parametrize("layout_seed", [None, 3, 11])
def test_the_oracle_names_the_five_subgoals_in_order_along_an_optimal_solution(layout_seed: int | None) -> None:
    from ltlx.envs.minigrid import TwoKeysTwoDoorsEnv, solve

    kwargs = ladder.env_kwargs("reference") if layout_seed is None else {"observation": "symbolic", "layout_seed": layout_seed}
    env = TwoKeysTwoDoorsEnv(**kwargs)
    _, info = env.reset(seed=0)
    order = [ladder.next_subgoal(frozenset(info["label"]))]
    for action in solve(env):
        _, _, terminated, _, info = env.step(int(action))
        if terminated:
            break
        subgoal = ladder.next_subgoal(frozenset(info["label"]))
        if subgoal != order[-1]:
            order.append(subgoal)
    assert terminated
    assert order == [0, 1, 2, 3, 4]  # red key, red door, drop, green key, green door


def test_the_reference_setting_fixes_one_layout_and_random_draws_one_per_episode() -> None:
    from ltlx.envs.minigrid import REFERENCE_LAYOUT, TwoKeysTwoDoorsEnv

    fixed, free = TwoKeysTwoDoorsEnv(**ladder.env_kwargs("reference")), TwoKeysTwoDoorsEnv(**ladder.env_kwargs("random"))
    layouts = set()
    for seed in range(4):
        fixed.reset(seed=seed)
        free.reset(seed=seed)
        assert fixed.layout == REFERENCE_LAYOUT
        layouts.add(free.layout)
    assert len(layouts) > 1


def test_stage_visits_count_the_labels_that_satisfy_each_stage() -> None:
    import numpy as np

    index = {p: k for k, p in enumerate(ladder.PROPS)}

    def label(*true: str) -> list[bool]:
        return [p in true for p in ladder.PROPS]

    labels = np.array([
        label("holding_red_key"),
        label("holding_red_key", "red_door_unlocked"),
        label("red_door_unlocked"),
        label("red_door_unlocked", "holding_green_key", "facing_green_door"),
        label("red_door_unlocked", "green_door_unlocked"),
    ])  # fmt: skip
    assert labels[:, index["holding_red_key"]].sum() == 2
    visits = dict(ladder.stage_visits(labels))
    assert visits == {
        "holding red key": 2,
        "red door unlocked": 4,
        "red door unlocked, red key dropped": 3,
        "red door unlocked, holding green key": 1,
        "… and facing the green door": 1,
        "facing the green door": 1,
        "green door unlocked": 1,
    }


def test_stage_goals_rank_the_goals_handed_in_a_stage_and_count_the_pursuits_that_reached_them() -> None:
    import numpy as np

    from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace

    layout = GoalLayout(ladder.PROPS, GoalSpace.FULL)
    green_key = layout.encode(Goal.of(reach={"holding_green_key": True}))
    door = layout.encode(Goal.of(reach={"facing_green_door": True}, maintain={"holding_green_key": True}))

    def label(*true: str) -> list[bool]:
        return [p in true for p in ladder.PROPS]

    past = ("red_door_unlocked",)
    labels = np.array([label(*past), label(*past), label(*past, "holding_green_key"), label(*past, "holding_green_key"),
                       label(*past, "holding_green_key", "facing_green_door"), label("holding_red_key")])  # fmt: skip
    goals = np.stack([green_key, green_key, green_key, door, door, green_key])
    rows = ladder.stage_goals(labels, goals, layout, "red door unlocked", top=5)
    assert [(r["goal"], r["steps"], r["reached"]) for r in rows] == [
        ("reach(holding_green_key)", 3, 1),  # the pickup reached once; the step before the door does not count
        ("reach(facing_green_door) ∧ maintain(holding_green_key)", 2, 1),
    ]
    assert all(r["stage_steps"] == 5 for r in rows) and rows[0]["share"] == pytest.approx(0.6)
    assert ladder.stage_goals(labels, goals, layout, "red door unlocked", top=1) == rows[:1]
    assert ladder.stage_goals(labels[5:], goals[5:], layout, "red door unlocked", top=5) == []
    with pytest.raises(ValueError, match="unknown stage 'past the door'"):
        ladder.stage_goals(labels, goals, layout, "past the door", top=5)


class _Always:
    """A fixed policy: the same action in every state."""

    def __init__(self, action: int) -> None:
        self.action = action

    def act(self, obs, goal, explore, step):  # type: ignore[no-untyped-def]
        return np.full(len(obs), self.action)

    def forget(self, rows):  # type: ignore[no-untyped-def]
        pass


def test_ladder_episodes_measure_the_share_of_steps_that_changed_nothing() -> None:
    from ltlx.envs.minigrid.actions import Action
    from ltlx.taskgraph.goals import GoalLayout, GoalSpace

    layout = GoalLayout(ladder.PROPS, GoalSpace.FULL)
    walker = ladder.ladder_episodes(_Always(Action.FORWARD), layout, episodes=2, seed=0, num_envs=2, env_layout="reference")
    turner = ladder.ladder_episodes(_Always(Action.TURN_LEFT), layout, episodes=2, seed=0, num_envs=2, env_layout="reference")
    assert walker.self_loop_share > 0.95  # into the first wall, then nothing changes
    assert turner.self_loop_share == 0.0  # every turn shows another view
    assert walker.task_success == turner.task_success == 0.0
    assert walker.attempts.tolist() == [2, 0, 0, 0, 0] and walker.successes.sum() == 0


class _Recording(_Always):
    """A fixed policy that records the observation shapes it is handed."""

    def __init__(self, action: int) -> None:
        super().__init__(action)
        self.shapes: set[tuple[int, ...]] = set()

    def act(self, obs, goal, explore, step):  # type: ignore[no-untyped-def]
        self.shapes.add(obs.shape[1:])
        return super().act(obs, goal, explore, step)


def test_the_ladder_can_hand_its_learner_the_whole_grid() -> None:
    from ltlx.envs.minigrid.actions import Action
    from ltlx.taskgraph.goals import GoalLayout, GoalSpace

    layout = GoalLayout(ladder.PROPS, GoalSpace.FULL)
    turner = _Recording(Action.TURN_LEFT)
    outcome = ladder.ladder_episodes(turner, layout, episodes=2, seed=0, num_envs=2, env_layout="reference", observation="full")
    assert turner.shapes == {(13, 7, 3)}
    assert outcome.self_loop_share == 0.0  # the agent's cell holds its direction: every turn changes the observation
    assert ladder.env_kwargs("reference", "full") == {"observation": "full", "layout": "reference"}
    assert ladder.env_kwargs("random") == {"observation": "symbolic"}


def _visits_file(tmp_path, run: str, red_door_share: float):
    import csv

    path = tmp_path / f"visits_{run}.csv"
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=ladder.VISIT_COLUMNS)
        writer.writeheader()
        for stage, _ in ladder.STAGES:
            share = red_door_share if stage == "red door unlocked" else 0.0
            writer.writerow({"run": run, "env_step": 1000, "replay_steps": 1000, "stage": stage, "steps": int(share * 1000), "share": share})
    return path


def test_stages_table_gives_each_methods_shares_and_welchs_test_of_ltlx_against_protogoal(tmp_path) -> None:
    files = [
        _visits_file(tmp_path, "minigrid__ltlx__seed0__T", 0.02),
        _visits_file(tmp_path, "minigrid__ltlx__seed1__T", 0.04),
        _visits_file(tmp_path, "minigrid__protogoal__seed0__T", 0.10),
        _visits_file(tmp_path, "minigrid__protogoal__seed1__T", 0.14),
    ]
    table = ladder.stages_table(files)
    row = next(line for line in table.splitlines() if line.startswith("| red door unlocked |"))
    assert "2.00% / 4.00%; **3.00%**" in row and "10.00% / 14.00%; **12.00%**" in row
    from ltlx.eval.stats import welch_test

    expected = welch_test([0.02, 0.04], [0.10, 0.14])
    assert f"{expected.difference:+.2%}, t = {expected.t:.2f}, p = {expected.p_value:.3g}" in row
    one_seed = ladder.stages_table(files[:3])
    assert "fewer than two runs on a side: no test" in one_seed


def test_stages_table_groups_runs_of_one_method_by_setting_and_tests_the_first_two_groups(tmp_path, capsys) -> None:
    (tmp_path / "a").mkdir(), (tmp_path / "b").mkdir()
    on = [_visits_file(tmp_path / "a", f"minigrid__ltlx__seed{k}__T1", share) for k, share in enumerate((0.06, 0.10))]
    off = [_visits_file(tmp_path / "b", f"minigrid__ltlx__seed{k}__T2", share) for k, share in enumerate((0.02, 0.04))]
    table = ladder.stages_table([], [("with it", on), ("without", off)])
    assert "| stage | with it: share of replay steps per run; mean | without: share" in table and "with it − without (Welch)" in table
    row = next(line for line in table.splitlines() if line.startswith("| red door unlocked |"))
    from ltlx.eval.stats import welch_test

    expected = welch_test([0.06, 0.10], [0.02, 0.04])
    assert "6.00% / 10.00%; **8.00%**" in row and f"{expected.difference:+.2%}, t = {expected.t:.2f}" in row
    argv = ["stages", "--group", "with it", *map(str, on), "--group", "without", *map(str, off)]
    assert ladder.main(argv) == 0 and capsys.readouterr().out.strip() == table.strip()
    with pytest.raises(SystemExit) as exit_info:
        ladder.main(["stages", str(on[0]), "--group", "x", str(off[0])])
    assert exit_info.value.code == 2 and "not both" in capsys.readouterr().err


def test_stages_refuses_a_run_given_twice_and_files_that_are_not_visits(tmp_path) -> None:
    twice = _visits_file(tmp_path, "minigrid__ltlx__seed0__T", 0.02)
    with pytest.raises(ValueError, match="given twice"):
        ladder.stages_table([twice, twice])
    other = tmp_path / "other.csv"
    other.write_text("run,success\nx,1\n")
    with pytest.raises(ValueError, match="not a visits CSV"):
        ladder.stages_table([other])
    assert ladder.main(["stages", str(other)]) == 2


def _rung_file(tmp_path, name: str, points: dict[int, dict[str, tuple[int, int]]]):
    import csv

    path = tmp_path / f"oracle-{name}_seed1.csv"
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=ladder.COLUMNS)
        writer.writeheader()
        for step, outcome in points.items():
            for subgoal in [g for g, _ in ladder.SUBGOALS] + ["task"]:
                attempts, successes = outcome.get(subgoal, (0, 0))
                rate = successes / attempts if attempts else float("nan")
                writer.writerow({"rung": f"oracle-{name}", "seed": 1, "env_step": step, "subgoal": subgoal,
                                 "attempts": attempts, "successes": successes, "success_rate": rate})  # fmt: skip
    return path


def test_rungs_table_sets_oracle_files_side_by_side_up_to_a_budget(tmp_path) -> None:
    plain = _rung_file(tmp_path, "plain", {0: {"pick up red key": (40, 3)}, 25000: {"pick up red key": (40, 20), "unlock red door": (20, 5)},
                                           50000: {"pick up red key": (40, 30)}})  # fmt: skip
    treated = _rung_file(tmp_path, "treated", {0: {"pick up red key": (40, 4), "task": (40, 0)}, 25003: {"pick up red key": (40, 10), "task": (40, 1)}})
    table = ladder.rungs_table([plain, treated]).splitlines()
    assert table[0] == "| rung, seed | subgoal | 0k | 25k | 50k | over the points |"  # 25003 evaluates the 25k point
    assert "| oracle-plain, 1 | pick up red key | 3/40 | 20/40 | 30/40 | 53/120 (44%) |" in table
    assert "| oracle-plain, 1 | unlock red door | – | 5/20 | – | 5/20 (25%) |" in table
    assert "| oracle-treated, 1 | task | 0/40 | 1/40 | – | 1/80 (1%) |" in table
    assert "| oracle-plain, 1 | unlock green door | – | – | – | – |" in table
    capped = ladder.rungs_table([plain], up_to=25000)
    assert "50k" not in capped and "| oracle-plain, 1 | pick up red key | 3/40 | 20/40 | 23/80 (29%) |" in capped
    other = tmp_path / "other.csv"
    other.write_text("run,success\nx,1\n")
    assert ladder.main(["rungs", str(other)]) == 2


class _Scripted:
    """A fixed action sequence, then turning left for ever (one sub-env)."""

    def __init__(self, actions: list[int]) -> None:
        self.actions, self.step = list(actions), 0

    def forget(self, rows):  # type: ignore[no-untyped-def]
        pass

    def act(self, obs, goal, explore, step):  # type: ignore[no-untyped-def]
        from ltlx.envs.minigrid.actions import Action

        action = self.actions[self.step] if self.step < len(self.actions) else Action.TURN_LEFT
        self.step += 1
        return np.full(len(obs), int(action))


def test_held_subgoals_end_a_door_pursuit_when_its_key_is_dropped_and_set_the_pickup_again() -> None:
    from ltlx.envs.minigrid import TwoKeysTwoDoorsEnv, solve
    from ltlx.envs.minigrid.actions import Action
    from ltlx.taskgraph.goals import GoalLayout, GoalSpace

    env = TwoKeysTwoDoorsEnv(**ladder.env_kwargs("reference"))
    _, info = env.reset(seed=0)
    to_the_key = []
    for action in solve(env):  # the solver's actions up to the red key's pickup
        to_the_key.append(int(action))
        _, _, _, _, info = env.step(int(action))
        if "holding_red_key" in info["label"]:
            break
    script = [*to_the_key, Action.DROP, Action.PICKUP]  # drop it where it was, and take it again
    layout = GoalLayout(ladder.PROPS, GoalSpace.FULL)
    held = ladder.ladder_episodes(_Scripted(script), layout, episodes=1, seed=0, num_envs=1, env_layout="reference", subgoals=ladder.HELD_SUBGOALS)
    bare = ladder.ladder_episodes(_Scripted(script), layout, episodes=1, seed=0, num_envs=1, env_layout="reference")
    # held: red key reached, its door's pursuit broken by the drop, the key set and reached again, its door set again
    assert held.attempts.tolist() == [2, 2, 0, 0, 0] and held.successes.tolist() == [2, 0, 0, 0, 0]
    # bare: the door's pursuit runs on through the drop and the second pickup
    assert bare.attempts.tolist() == [1, 1, 0, 0, 0] and bare.successes.tolist() == [1, 0, 0, 0, 0]
    # both count the door attempt that let go of the key: held's first, bare's only one
    assert held.let_go.tolist() == [0, 1, 0, 0, 0] and bare.let_go.tolist() == [0, 1, 0, 0, 0]
    assert [g for g, _ in ladder.HELD_SUBGOALS] == [g for g, _ in ladder.SUBGOALS]


def test_revisits_count_the_steps_back_to_a_pose_already_taken_in_the_attempt() -> None:
    from ltlx.envs.minigrid import TwoKeysTwoDoorsEnv, solve
    from ltlx.taskgraph.goals import GoalLayout, GoalSpace

    env = TwoKeysTwoDoorsEnv(**ladder.env_kwargs("reference"))
    _, info = env.reset(seed=0)
    to_the_key = []
    for action in solve(env):
        to_the_key.append(int(action))
        _, _, _, _, info = env.step(int(action))
        if "holding_red_key" in info["label"]:
            break
    layout = GoalLayout(ladder.PROPS, GoalSpace.FULL)
    outcome = ladder.ladder_episodes(_Scripted(to_the_key), layout, episodes=1, seed=0, num_envs=1, env_layout="reference")
    # The solver's way to the key takes no pose twice; then the agent turns left on the spot until
    # the time limit: four poses, every later step a revisit, the last (truncating) step not read.
    door_steps = env.unwrapped.max_steps - len(to_the_key)
    assert outcome.steps.tolist() == [len(to_the_key), door_steps, 0, 0, 0]
    assert outcome.revisits.tolist() == [0, door_steps - 4, 0, 0, 0]


def test_the_oracle_sampler_hands_out_the_chosen_subgoal_set() -> None:
    from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace

    layout = GoalLayout(ladder.PROPS, GoalSpace.FULL)
    labels = np.array([[p in ("holding_green_key", "red_door_unlocked") for p in ladder.PROPS]])
    bare = ladder.OracleSubgoals(layout).sample(np.arange(1), np.zeros((1, 1)), labels, np.random.default_rng(0))
    held = ladder.OracleSubgoals(layout, ladder.HELD_SUBGOALS).sample(np.arange(1), np.zeros((1, 1)), labels, np.random.default_rng(0))
    assert bare == [Goal.of(reach={"green_door_unlocked": True})]
    assert held == [Goal.of(reach={"green_door_unlocked": True}, maintain={"holding_green_key": True})]


class _Valued(_Always):
    """A fixed greedy action, and Q(s, g, a) from a table by action (the same in every state)."""

    def __init__(self, action: int, q: list[float]) -> None:
        super().__init__(action)
        self.q = np.asarray(q, dtype=np.float32)

    def action_value(self, obs, goal, action):  # type: ignore[no-untyped-def]
        return self.q[np.asarray(action)]


def test_random_actions_above_the_floor_leave_out_those_valued_below_it() -> None:
    obs, goals = np.zeros((2, 3)), np.zeros((2, 4))
    agent = _Valued(0, [-0.9, 0.2, -0.6, 0.4])
    assert ladder.above_floor(agent, obs, goals, 4, -0.5).tolist() == [[False, True, False, True]] * 2
    # where every action is below it, the floor does not apply
    assert ladder.above_floor(_Valued(0, [-0.9, -0.8]), obs, goals, 2, -0.5).tolist() == [[True, True]] * 2


def test_an_evaluation_floor_keeps_random_steps_from_dropping_the_key() -> None:
    from ltlx.envs.minigrid.actions import Action
    from ltlx.taskgraph.goals import GoalLayout, GoalSpace

    layout = GoalLayout(ladder.PROPS, GoalSpace.FULL)
    q = [0.0] * len(Action)
    q[Action.DROP] = -0.9
    # always random (ε = 1), on the reference layout: the red key is reached and held at times
    uniform = ladder.ladder_episodes(_Valued(Action.TURN_LEFT, q), layout, episodes=4, seed=0, num_envs=2, epsilon=1.0,
                                     env_layout="reference", subgoals=ladder.HELD_SUBGOALS)  # fmt: skip
    floored = ladder.ladder_episodes(_Valued(Action.TURN_LEFT, q), layout, episodes=4, seed=0, num_envs=2, epsilon=1.0,
                                     env_layout="reference", subgoals=ladder.HELD_SUBGOALS, random_floor=-0.5)  # fmt: skip
    assert uniform.let_go.sum() > 0
    assert floored.let_go.sum() == 0 and floored.successes[0] > 0



def test_the_guards_table_sets_checkpoints_side_by_side_with_their_revisiting_share(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from ltlx.files import write_csv_atomic

    def evaluation(path, step, guard, green_door):  # type: ignore[no-untyped-def]
        rows = [{"run": "r_seed0_run", "env_step": step, "self_loop_guard": True, "eval_epsilon": 0.05, "subgoal": g, "attempts": 4,
                 "successes": green_door if g == "unlock green door" else 4, "success_rate": "", "self_loop_share": 0.1, "let_go": 0,
                 "eval_floor": "", "steps": 10, "revisits": 5 if guard else 9, "loop_guard": guard} for g, _ in ladder.SUBGOALS]  # fmt: skip
        rows.append({**rows[-1], "subgoal": "task", "attempts": 4, "successes": green_door, "steps": 50, "revisits": 0})
        write_csv_atomic(path, ladder.EVALUATE_COLUMNS, rows)
        return path

    files = [evaluation(tmp_path / f"{k}.csv", step, guard, door)
             for k, (step, guard, door) in enumerate([(50_003, False, 1), (75_001, False, 0), (50_003, True, 3), (75_001, True, 2)])]  # fmt: skip
    table = ladder.guards_table(files).splitlines()
    assert table[0].startswith("| run, loop guard, ε | subgoal | 50k | 75k |")
    assert "| r_seed0_run, off, 0.05 | unlock green door | 1/4 | 0/4 | 1/8 (12%) | 90% |" in table
    assert "| r_seed0_run, on, 0.05 | unlock green door | 3/4 | 2/4 | 5/8 (62%) | 50% |" in table
    assert "| r_seed0_run, on, 0.05 | task | 3/4 | 2/4 | 5/8 (62%) | – |" in table


def test_recent_rows_are_the_last_transitions_stored_oldest_first() -> None:
    # not yet wrapped: 7 of a ring of 10 stored, in slots 0..6
    assert ladder.recent_rows(7, 7, 3).tolist() == [4, 5, 6]
    assert ladder.recent_rows(7, 7, None).tolist() == list(range(7))
    # wrapped: 23 ever stored in a ring of 10, transition n at slot n % 10
    assert ladder.recent_rows(23, 10, 4).tolist() == [9, 0, 1, 2]
    assert ladder.recent_rows(23, 10, 50).tolist() == [3, 4, 5, 6, 7, 8, 9, 0, 1, 2]
    assert ladder.recent_rows(0, 0, 5).tolist() == []


@pytest.mark.parametrize("last", ["0", "-5", "many"])
def test_last_takes_only_a_positive_count(last: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        ladder.main(["visits", "--runs", "somewhere", "--last", last])
    assert exit_info.value.code == 2 and "--last: expected" in capsys.readouterr().err
