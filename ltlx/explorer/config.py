"""Settings of the LTL explorer (§3.2, Appendix A.2 Algorithm 2, Appendix B Algorithm 3).

Frozen keyword-only dataclasses with attribute docstrings; `ltlx.config.schema.ExperimentConfig`
holds one `ExplorerConfig` as its `explorer` section, so every field below is a YAML key
(`explorer.tau_reachable`, `explorer.lspi.iterations`, ...). Checks raise ValueError, which the
strict loader turns into a one-line ConfigError naming the key.

Where the paper leaves a choice open, the field says which reading is the default and which
alternatives exist (README "Explorer: choices" lists them all).
"""

from __future__ import annotations

from dataclasses import dataclass, field

COUNT_MODES = ("onset", "step")
CONTROLLABLE_RULES = ("gap-above", "as-printed")
WEIGHT_RULES = ("value", "value+utility")
EDGE_VALUE_SOURCES = ("critic", "lspi")
STAY_GOALS = ("maintain", "reach")
PICK_RULES = ("first-edge", "first-edge-utility")
NOVELTY_RULES = ("global", "from-state")
EDGE_OBSERVED_RULES = ("condition", "reach")
LSPI_FEATURES = ("critic-goal", "critic", "observation")


@dataclass(frozen=True, kw_only=True, slots=True)
class LspiConfig:
    """Seek/avoid general value functions by least-squares policy iteration (Lagoudakis & Parr 2003)."""

    every: int = 10_000
    """Env steps between refits of every tracked goal's V_seek and V_avoid."""
    warmup: int = 2_000
    """Env steps before the first fit; until then only the `observed` criterion can prune."""
    iterations: int = 2
    """Policy-iteration steps (the paper: two). Iteration 1 evaluates the uniform-random policy."""
    samples: int = 5_000
    """Transitions drawn uniformly from the replay buffer for each fit."""
    gamma: float = 0.95
    """Discount of the GVFs (the cumulant terminates on achievement, so V ∈ [0, 1] / [-1, 0])."""
    ridge: float = 1e-2
    """Ridge λ, relative to the mean diagonal of ΦᵀΦ: solves (A + λ·tr(ΦᵀΦ)/k · I) w = b."""
    features: str = "critic-goal"
    """ψ(s) for goal g's GVFs, frozen at fit time: `critic-goal` = the low-level critic's penultimate
    layer with its goal input set to g (action input zero); `critic` = the same with the goal input
    zero (one ψ for all goals); `observation` = the flattened observation."""
    feature_dim: int = 16
    """ψ is reduced to this many whitened principal components (plus a bias) before φ = ψ ⊗ e_a."""
    action_bins: int = 3
    """Box actions are discretised per dimension into this many values in [-1, 1] (3 → 9 actions in 2-D);
    stored actions map to the nearest grid point. Discrete actions are used as they are."""
    min_positives: int = 0
    """k: a fit judges a goal reachable or not, controllable or not, only if the goal's condition
    held in at least k of the sampled transitions' next states; below that both stay unknown and
    prune nothing, as before the first fit. A GVF fitted without a positive example reads 0
    everywhere: it says the goal was not sampled, not that it cannot be brought about. A goal
    achieved once in a 200k-step buffer is in a 5,000-transition sample 2.5 % of the time, so
    under k = 0 (the paper's rule) it is pruned as unreachable, kept out of every hypothesis, and
    no precondition sequence is drawn for it (MiniGrid: the green door, unlocked once in 400k
    steps, read max V_seek 0.000). Such a goal enters hypotheses only as the target of a
    precondition sequence (`precondition_rate`): its novelty 1/N would otherwise win nearly every
    draw and send the agent after it from states it cannot be reached from."""

    def __post_init__(self) -> None:
        if self.every < 1 or self.warmup < 0 or self.iterations < 1 or self.samples < 2:
            raise ValueError("lspi: every >= 1, warmup >= 0, iterations >= 1 and samples >= 2 are required")
        if not 0.0 < self.gamma < 1.0 or self.ridge <= 0.0:
            raise ValueError(f"lspi: need 0 < gamma < 1 and ridge > 0, got {self.gamma}, {self.ridge}")
        if self.features not in LSPI_FEATURES:
            raise ValueError(f"lspi.features: expected one of {', '.join(LSPI_FEATURES)}, got {self.features!r}")
        if self.feature_dim < 1 or self.action_bins < 2:
            raise ValueError("lspi: feature_dim >= 1 and action_bins >= 2 are required")
        if self.min_positives < 0:
            raise ValueError(f"lspi.min_positives must be >= 0, got {self.min_positives}")


@dataclass(frozen=True, kw_only=True, slots=True)
class RecombinationConfig:
    """Goal recombination (§3.2): conjunctions of mastered goals enter tracking."""

    enabled: bool = True
    max_literals: int = 3
    """Largest conjunction (reach and maintain literals together) that recombination creates."""
    max_tracked: int = 64
    """Cap on tracked goals (the single-literal goals of the goal space always count)."""

    def __post_init__(self) -> None:
        if self.max_literals < 2 or self.max_tracked < 1:
            raise ValueError("recombination: max_literals >= 2 and max_tracked >= 1 are required")


@dataclass(frozen=True, kw_only=True, slots=True)
class ExplorerConfig:
    # --- plausibility (§3.2 "Goal Pruning") ---
    tau_reachable: float = 0.1
    """τ1: a goal is reachable if max over sampled buffer states of V_seek(s, g) > τ1."""
    tau_controllable: float = 0.05
    """τ2 of the controllability criterion on gap(g) = E[V_seek] − E[−V_avoid] (see controllable_rule)."""
    controllable_rule: str = "gap-above"
    """gap-above: controllable iff gap(g) > τ2 (the agent reaches g when seeking it clearly more
    often than it is forced into g when avoiding it); as-printed: the paper's text, gap(g) < τ2."""
    mastered_controllable: bool = False
    """A mastered goal (recent pursuit success above tau_mastered) is controllable whatever the GVF gap
    says. The gap of an often-achieved goal hovers near tau_controllable and can flip below it,
    pruning every edge that needs the goal while its pursuits succeed; false: the paper's rule."""
    eval_mastered_controllable: bool | None = None
    """The same rule for the plans of the trained task policy (`ltlx eval`, `ltlx inspect`, the
    learning curves); None: as in training (mastered_controllable). Training with the paper's rule
    and planning with this one keeps the hypotheses the paper's while plans survive a gap that dips
    under τ2."""
    tau_proven: float | None = None
    """With mastered_controllable (or eval_mastered_controllable): the recent pursuit success above which a goal counts as brought
    about when pursued, and so controllable (over at least min_attempts pursuits); None: tau_mastered.
    An often-achieved goal's success also dips: in three 750k `zones` runs, every goal pruned after
    the first 100k steps had recent success 0.55–0.7, just under τ3, and took every chain plan with it."""
    passive_fraction: float = 0.5
    """Edge pruning only: a goal whose condition holds in at least this fraction of buffer states
    (e.g. reach(!J), maintain(!Y)) is satisfied without control, so controllability does not prune
    edges for it (it still keeps it out of hypotheses). Above 1 disables the exemption."""
    # --- goal statistics ---
    count_mode: str = "onset"
    """N(g): onset = the number of times g became true (a first state counts); step = every step it holds."""
    success_window: int = 20
    """Recent pursuit outcomes kept per goal for its success rate."""
    min_attempts: int = 5
    """Pursuits of a goal needed before its success rate can make it mastered."""
    tau_mastered: float = 0.7
    """τ3: a goal whose recent pursuit success rate exceeds τ3 is mastered."""
    recombination: RecombinationConfig = field(default_factory=RecombinationConfig)
    lspi: LspiConfig = field(default_factory=LspiConfig)
    """Seek/avoid GVFs behind the reachable and controllable criteria."""
    # --- edge values and weights (§3.2, Algorithm 2) ---
    weight_rule: str = "value"
    """value: weight −log v (§3.2); value+utility: −log(v + u), u = R(g) + novel(g) (Algorithm 2).
    The argument of the log is clipped to [value_floor, 1], so weights lie in [0, −log value_floor]."""
    value_floor: float = 1e-3
    edge_values: str = "critic"
    """V_seek(s, l_e(e)) for edge goals: critic = the low-level critic Q(s, π(s, g), g) (any
    conjunctive goal); lspi = the LSPI GVF where the edge goal's condition is a tracked goal's, else critic."""
    states_per_node: int = 32
    """Stored concrete states averaged for v(n, n′) (fewer if fewer satisfy l_n(n))."""
    memory_per_label: int = 16
    """Reservoir size of stored (obs, label) per observed label pattern."""
    evidence_strength: float = 0.0
    """s: how many pursuits V_seek counts for when an edge goal is valued at a state. Each state's
    value becomes the Beta posterior mean (s·V_seek + successes) / (s + attempts), where
    successes/attempts are the pursuit record of the goal the low-level policy would pursue from
    that state, begun in that state's label pattern; so a goal pursued often without success from
    such states loses value (and gains weight) whatever V_seek says. 0: V_seek alone."""
    evidence_pooling: bool = False
    """With evidence_strength > 0: the prior of a (goal, start pattern) record is V_seek already
    updated with the goal's record over every start pattern, (s·V_seek + S_all) / (s + N_all), and
    the pattern's own record updates that. Label patterns can be many (MiniGrid: nine propositions,
    the facing_* ones changing every few steps), so each pattern's record stays thin: 79 pursuits of
    reach(holding_red_key & red_door_unlocked) without one success, spread over patterns, left the
    planner preferring that one-edge shortcut to the two edges through holding_red_key. False: each
    pattern's record alone."""
    relaxation_bound: bool = False
    """An edge goal's value at a state is at most the value there of each of its reach literals
    sought alone (V_seek, with the pursuit record when evidence_strength > 0): bringing about
    a & b, or b while keeping c, brings about b. Hindsight relabelling trains one-literal goals
    most, while the task graph's shortcut conjunctions (F(a & F b) has the edge a & b) and the
    maintain literals that strengthening adds make many goal variants, each pursued too rarely
    for its own record to count (MiniGrid: 143 such conjunctions of red_door_unlocked, 0 of 650 pursuits reached).
    False: each goal's own value."""
    event_observed: bool = False
    """§3.2's Observed criterion for the event a reach goal asks for: at a state where one of its
    reach literals is false, a goal whose literal no observed transition has ever made true is
    valued 0 there, and pruned where every state it is valued at is such a state (the current
    state, for the first edge). The criterion as printed looks at conditions, and a literal that
    holds in every episode's first state is observed without ever having been brought about:
    MiniGrid's doors start locked and are never locked again, yet goals such as
    reach(facing_green_key & !red_door_unlocked), pursued from states with the red door open, took
    15 % of a run's steps past the red door (48 tries, none reached). False: conditions only."""
    edge_observed: str = "condition"
    """What of an edge goal must have been observed at once for the edge to stay. condition: its
    whole condition, reach and maintain literals together. reach: its reach literals together,
    each maintain literal on its own (§3.2 judges "the goals on each edge" one by one). An edge
    such as reach(facing_door) ∧ maintain(holding_key), the second edge of the `hold-2` template
    F(holding_key & (holding_key U facing_door)), asks for a conjunction that only pursuing it
    would bring about; under condition it is pruned until chance has brought it about once."""
    evidence_memory: int = 100
    """Forgetting of that pursuit record: each new outcome scales the older ones of its (goal,
    start pattern) by 1 − 1/evidence_memory, so about this many recent pursuits count and a goal
    that becomes achievable regains its value. Used only when evidence_strength > 0."""
    current_state_first_edge: bool = True
    """Value edges out of the agent's current node at its current state instead of the node's stored states."""
    strengthen_goals: bool = True
    """Hand the low-level policy the edge goal with every reach literal that already holds turned
    into a maintain literal (a sufficient condition: reach(w & !j & !r) ∧ maintain(!y) outside j and
    r becomes reach(w) ∧ maintain(!j & !r & !y), the shape hindsight relabelling trains on); edges
    are valued for the same goals. False: pursue l_e(e)'s goals exactly as Table 1 gives them."""
    # --- hypotheses (§3.2 "Generating desirable LTL tasks", Algorithm 3) ---
    novel_max: float = 0.1
    """Algorithm 3's novelty budget: goals are drawn while Σ novel(g) < novel_max and |G| < l_max."""
    novelty: str = "global"
    """What novel(g) in u(g) = R(g) + novel(g) counts. global (§3.2): 1 / N(g), every onset of g
    anywhere, and one queue of hypotheses for every sub-env. from-state: 1 / N_here(g), the onsets
    of g in pursued segments begun where the asking state's literals held, the fewest over those
    literals that have led to g at all (`GoalTracker.novelty_at`; a goal never brought about from
    any of them keeps 1 / N(g)); goals that already hold there are not drawn, and the queue_pick
    hypotheses are drawn afresh for the state that asks for a task. Counted globally, a goal done
    often before a door and rarely behind it (MiniGrid's green key, behind the red door in half
    the layouts) is stale everywhere, and past the door the draws go to goals that hold already or
    are done at once; counted from the state, what is rarely done from there is what is novel."""
    l_max: int = 3
    """Most goals in one hypothesis."""
    max_resamples: int = 30
    """Attempts per hypothesis before giving up (the loop then pursues F(p), p false now, drawn uniformly)."""
    queue_pick: int = 5
    """Hypotheses taken from the queue per task; the one whose first edge has the highest value is pursued."""
    queue_refill: int = 10
    """Hypotheses sampled whenever the queue holds fewer than queue_pick."""
    pick_rule: str = "first-edge"
    """Which of the queue_pick hypotheses is pursued. first-edge (§3.2): the one whose first planned
    edge, from the agent's current state, has the highest value v. first-edge-utility: the highest
    v · Σ u(g) over the hypothesis's goals (u = R + novel, the desirability its goals were drawn
    by), the chance of getting under way times what the hypothesis promises. Under first-edge a
    goal that has just become reachable loses the pick to hypotheses over mastered goals, whose
    first edges are near certain (MiniGrid, past the red door: reach(facing_green_door) got 13 %
    of those steps, reached 2 times in 36). Under first-edge-utility it wins wherever its value is
    not tiny, also from states where it cannot be reached, until the evidence record
    (evidence_strength) brings its value down; measured on MiniGrid, it tripled the practice past
    the door and cost practice before it (BENCHMARKS.md, "Past the red door")."""
    precondition_rate: float = 0.0
    """Share of Algorithm 3's draws that are precondition sequences: a target goal drawn ∝ u(g)
    among the candidates with a recorded precondition, then, while |G| < l_max and the
    preconditions' Σ novel(g) < novel_max, a goal drawn ∝ its lift as a precondition of the goal
    drawn last (`GoalTracker.preconditions`: how much more often it held in the
    precondition_window states before that goal's onsets than anywhere); the template is filled
    earliest first, e.g. F(holding_key & F(door_unlocked)). A draw whose target has no recorded
    precondition is an ordinary draw. 0: ordinary draws only."""
    precondition_window: int = 5
    """k: the states before each onset of a tracked goal that the precondition record looks at
    (within the pursued segment, its start state included). Used only when precondition_rate > 0."""
    return_unpicked: bool = False
    """Put the queue_pick − 1 losers back at the end of the queue instead of discarding them
    (novelty global only: from-state hypotheses are drawn for one state and discarded)."""
    use_compile_cache: bool = True
    """Memoise compiled hypotheses (ltlx.taskgraph.compile's cache)."""
    edge_step_budget: int = 200
    """Env steps an edge may take before the pursuit replans without it."""
    exclude_deviations: bool = False
    """An edge whose pursuit moved the automaton elsewhere than the edge's end is excluded for the
    episode as a timed-out one is (`Pursuit`; training and evaluation). With the `hold` templates a
    lost literal sends the run back to the start, F(a & (a U b)) after dropping a, and the pursuit
    would otherwise take the same edges again until the episode ends: on MiniGrid such hypotheses
    averaged 15–23 replans each and ran into the time limit in about half of a run's steps.
    False: replan along any edge."""
    eval_retries: int | None = 1
    """Evaluation only: how often per episode the task policy may clear its timed-out edges and try
    them again once they leave nothing to plan; null: as often as needed, so a trained agent keeps
    pursuing while the episode lasts and gives up (no_plan) only where the task graph has no way on.
    Training keeps one retry, so that a stuck hypothesis gives way to the next one."""
    label_count_epsilon: float = 0.0
    """Training only, discrete actions: c in a floor under the learner's exploration ε,
    ε(s) ≥ min(1, c / √N(label(s))), N the steps so far whose state had the label of s (every
    proposition's value). Hypotheses range over goals that have been observed (§3.2), so a literal
    no state has had yet, such as a door behind another that only the right key at the right
    place opens, is never asked for: it comes about by chance, and a low-level ε decayed by the
    practice of easier goals makes that chance small exactly where it is rare to be. The floor
    is a count-based exploration bonus in the label space: near 1 in a state the run has hardly
    been in, c / √N after, negligible in common ones. 0: the learner's own ε only."""
    eval_last_resort: bool = False
    """Evaluation only: where pruning leaves the trained task policy no path to acceptance, plan
    again keeping the edge goals pruned on no positive evidence: never observed (§3.2's first
    criterion), or judged unreachable or uncontrollable by a GVF fit that held no positive
    example of them. They are valued by the learner as any other (at least value_floor) and
    pursued; goals that evidence judged stay pruned. Training's plans and hypotheses keep every
    criterion. False (§3.2): such a task has no plan and the policy gives up. A goal done once or
    twice in training and gone from the replay since (MiniGrid's second door) is otherwise
    refused for good, whatever the policy has learnt at the first door."""
    eval_epsilon: float = 0.0
    """Evaluation only, discrete actions: act uniformly at random with this probability instead of
    greedily (0.05 is DQN's usual evaluation ε). A greedy policy on partial observations (MiniGrid's
    egocentric view) can loop between two states for the rest of an episode; a little randomness
    breaks such loops. Continuous-action policies always act with their mean."""
    stay_goal: str = "maintain"
    """Evaluation of infinite tasks: the goal a *stay* step (remain in an accepting node, e.g. the
    loop of `FG y`) gives the policy. "maintain": the stay edge's own goal, maintain(y & !j) — a
    safety goal, which never succeeds and is only broken (`ltlx.taskgraph.goals`); co-safe tasks
    never pose one and hindsight never builds one, so only a learner trained with
    `agent.replay.stay_share` > 0 has practised it. "reach": its positive literals as reach
    literals, reach(y) ∧ maintain(!j), the shape co-safe training practises and the way GCRL-LTL
    pursues a stay; it holds already wherever the stay is pursued, so the policy acts on a goal
    it has only ever seen achieved."""
    next_goal: bool = False
    """Hand a learner that reads the next goal (`agent.sac.next_goal_share` > 0) the plan's next
    edge goal, in training and evaluation (`Explorer.next_policy_goal`). False: none, all zeros,
    so the policy acts on the current goal alone while the learner still learns pairs from the
    replay: the pair target as an auxiliary task. Off because, handed the next goal, pair-trained
    weights patrol at under a third of what they do without it (BENCHMARKS.md, "Legs that
    arrive ready for the next"); true reproduces that study."""
    forced_edges: bool = True
    """Evaluation of infinite tasks: an edge the automaton takes by itself — on the current label,
    or on every label seen in training that its source can be entered with — costs 0 to plan, and a
    stay that may not hold costs ∞ (`ltlx.taskgraph.forced`). An accepting node is often entered on
    a label its self-loop cannot hold (`GF a & GF b & GF c`: the self-loop needs a & b & c), and
    Table 1 writes that self-loop into the goals of the node's exits, whose conditions are then
    never observed: false prunes them, and with them every accepting cycle."""
    refresh_every: int = 2_000
    """Env steps between refreshes of plausibility, recombination and the cached edge values."""
    # --- logging ---
    log_every: int = 5_000
    """Env steps between rows of metrics.csv and goals.csv."""

    def __post_init__(self) -> None:
        if not 0.0 <= self.eval_epsilon <= 1.0:
            raise ValueError(f"eval_epsilon: must be in [0, 1], got {self.eval_epsilon}")
        if not self.label_count_epsilon >= 0.0:
            raise ValueError(f"label_count_epsilon: must be >= 0, got {self.label_count_epsilon}")
        if self.eval_retries is not None and self.eval_retries < 0:
            raise ValueError(f"eval_retries: must be >= 0 or null, got {self.eval_retries}")
        for name, allowed in (
            ("count_mode", COUNT_MODES),
            ("controllable_rule", CONTROLLABLE_RULES),
            ("weight_rule", WEIGHT_RULES),
            ("edge_values", EDGE_VALUE_SOURCES),
            ("stay_goal", STAY_GOALS),
            ("pick_rule", PICK_RULES),
            ("novelty", NOVELTY_RULES),
            ("edge_observed", EDGE_OBSERVED_RULES),
        ):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name}: expected one of {', '.join(allowed)}, got {getattr(self, name)!r}")
        if not 0.0 < self.value_floor < 1.0:
            raise ValueError(f"value_floor: must be in (0, 1), got {self.value_floor}")
        if self.novel_max <= 0.0 or self.l_max < 1:
            raise ValueError("novel_max must be > 0 and l_max >= 1")
        for name in ("success_window", "min_attempts", "states_per_node", "memory_per_label", "max_resamples",
                     "queue_pick", "queue_refill", "edge_step_budget", "refresh_every", "log_every"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name}: must be >= 1, got {getattr(self, name)}")
        if self.evidence_strength < 0.0 or not 0.0 <= self.precondition_rate <= 1.0:
            raise ValueError(
                f"need evidence_strength >= 0 and 0 <= precondition_rate <= 1, got {self.evidence_strength}, {self.precondition_rate}"
            )
        if self.evidence_memory < 1 or self.precondition_window < 1:
            raise ValueError("evidence_memory and precondition_window must be >= 1")
        if not 0.0 <= self.tau_mastered <= 1.0:
            raise ValueError(f"tau_mastered: must be in [0, 1], got {self.tau_mastered}")
        if self.tau_proven is not None and not 0.0 <= self.tau_proven <= 1.0:
            raise ValueError(f"tau_proven: must be in [0, 1] or null, got {self.tau_proven}")
