"""The low-level learners' hyperparameters, importable without torch (the registry schema embeds them)."""

from __future__ import annotations

from dataclasses import dataclass


def check_hidden(hidden: tuple[int, ...]) -> None:
    if not hidden or any(width < 1 for width in hidden):
        raise ValueError(f"hidden: need one or more layer widths, each >= 1, got {list(hidden)}")


DISTANCE_CODINGS = ("raw", "sqrt", "linear", "both")
"""How SAC's networks read distance-coded inputs (`SACConfig.distance_inputs`, `ltlx.agents.networks.FlatEncoder`)."""
ACTION_RANGES = ("full", "responsive")
"""Which commands SAC's actor spans (`SACConfig.action_range`)."""
GOAL_INPUTS = ("flat", "propositions")
"""How SAC's networks combine the observation with the goal (`SACConfig.goal_inputs`)."""


@dataclass(frozen=True, kw_only=True, slots=True)
class SACConfig:
    gamma: float = 0.98
    """Discount per env step."""
    tau: float = 0.005
    """Polyak factor of the target critic update (1.0 copies the critic)."""
    actor_lr: float = 3e-4
    critic_lr: float = 3e-4
    alpha_lr: float = 3e-4
    init_alpha: float = 0.1
    """Initial entropy temperature α."""
    autotune_alpha: bool = True
    """Learn α so that the policy entropy tracks `target_entropy_per_dim` × action dimension."""
    target_entropy_per_dim: float = -1.0
    backup_entropy: bool = True
    """Include −α log π in the critic's target (standard SAC). False keeps the entropy bonus in the
    actor's loss only, so Q is the plain expected R. With goals that end on R ≠ 0 the soft backup
    pays α·H per step for *not* ending: at α = 0.01 and H ≈ 0.7 nats that is ≈ 0.7 over γ = 0.99's
    horizon, as much as a success 150 steps away (0.99^150 ≈ 0.22) is worth."""
    hidden: tuple[int, ...] = (256, 256)
    """Hidden layer widths of the actor and of each critic."""
    distance_inputs: str = "raw"
    """How the networks read the env's distance-coded inputs (`EnvInfo.distance_inputs`: ZoneEnv's
    lidars, exp(−d) of the distance to a zone): "raw", as the env gives them; "sqrt", their square
    root, exp(−d/2): half the gain; "linear", as 1 − d / (the arena's size) instead; "both", the raw
    ones followed by the linear ones. Raw, a zone 3 m away reads 0.05 beside 0.6 for one 0.5 m away;
    sqrt, 0.22 beside 0.78 (`ltlx.agents.networks.FlatEncoder`)."""
    action_range: str = "full"
    """Which commands the actor's outputs span: "full", the action space's [-1, 1] per dimension;
    "responsive", the range over which each actuator responds (`EnvInfo.action_spans`). ZoneEnv's
    thrust saturates at |a0| = 0.05, so under "full" 95 % of the actor's range is one command, full
    thrust, and a small change of the actor's output brakes nothing: a policy that has learned to
    drive at top speed cannot learn to slow down by degrees. The critic reads the actions on the
    actor's scale either way, and the replay keeps the commands the env was given."""
    goal_inputs: str = "flat"
    """How the actor and critic see the goal: "flat", the multi-hot goal beside the encoded
    observation; "propositions", the observation read through the goal: each proposition's
    sensor block (`EnvInfo.proposition_inputs`, ZoneEnv's lidar of each colour) embedded by one
    network shared by all propositions and summed by the role the goal gives it
    (`ltlx.agents.networks.PropositionRoles`), so that the networks are the same for every
    renaming of the colours and what one colour pair teaches serves all. Not with
    distance_inputs "both"."""
    role_width: int = 32
    """The width of each proposition's embedding under goal_inputs "propositions"."""
    next_goal_share: float = 0.0
    """Condition the actor and critic on the goal that follows as well: π(a | s, g, g'), with g'
    the goal the pursuit will hand out after g (`Explorer.next_policy_goal`; none after a plan's
    last edge). In that share of each minibatch's rows g' is another row's goal (where g is
    achieved, one neither achieved nor broken at the state reached: `SegmentReplayBuffer`), and a
    row whose own goal is achieved is worth, instead of R = 1, what the critic gives g' at the
    state reached: Q(s, a, g, g') = E[γ^(T−1) · V(s_T, g')], the value of doing both in turn. A
    reach goal that ends the moment its zone is entered then values arriving ready for the next
    leg (speed and heading). The other rows have no g' and learn Q(s, a, g) as before. 0: no
    next goal, the networks read g alone (`ltlx.agents.sac.SACAgent`)."""
    next_goal_weight: float = 1.0
    """How much of an achieved goal's worth, under next_goal_share, the next goal decides: R · (1 −
    w + w · V(s', g')). 1: the value of doing both in turn, γ^(T−1) · V(s_T, g'), whose scale is
    the product of the two legs' (a fifth of one leg's where each is worth about 0.45), so the
    actor's entropy term weighs five times as much against it; below 1, a success keeps 1 − w of
    its own worth and the next goal orders the arrivals within the rest."""

    def __post_init__(self) -> None:
        if not 0.0 <= self.next_goal_share <= 1.0:
            raise ValueError(f"next_goal_share must be in [0, 1], got {self.next_goal_share}")
        if not 0.0 < self.next_goal_weight <= 1.0:
            raise ValueError(f"next_goal_weight must be in (0, 1], got {self.next_goal_weight}")
        if self.action_range not in ACTION_RANGES:
            raise ValueError(f"action_range must be one of {', '.join(ACTION_RANGES)}, got {self.action_range!r}")
        if not 0.0 < self.gamma <= 1.0 or not 0.0 < self.tau <= 1.0:
            raise ValueError(f"need 0 < gamma <= 1 and 0 < tau <= 1, got {self.gamma}, {self.tau}")
        if self.init_alpha <= 0.0:
            raise ValueError(f"init_alpha must be positive, got {self.init_alpha}")
        check_hidden(self.hidden)
        if self.distance_inputs not in DISTANCE_CODINGS:
            raise ValueError(f"distance_inputs must be one of {', '.join(DISTANCE_CODINGS)}, got {self.distance_inputs!r}")
        if self.goal_inputs not in GOAL_INPUTS:
            raise ValueError(f"goal_inputs must be one of {', '.join(GOAL_INPUTS)}, got {self.goal_inputs!r}")
        if self.goal_inputs == "propositions" and self.distance_inputs == "both":
            raise ValueError("goal_inputs 'propositions' reads one block per proposition; distance_inputs 'both' gives two: use raw, sqrt or linear")
        if self.role_width < 1:
            raise ValueError(f"role_width must be >= 1, got {self.role_width}")


@dataclass(frozen=True, kw_only=True, slots=True)
class DQNConfig:
    gamma: float = 0.98
    """Discount per env step."""
    lr: float = 5e-4
    """Adam learning rate."""
    tau: float = 1.0
    """Target update factor: 1.0 copies the online net every `target_update_interval` updates."""
    target_update_interval: int = 250
    """Gradient updates between target-network updates."""
    eps_start: float = 1.0
    eps_end: float = 0.05
    eps_decay_steps: int = 10_000
    """Env steps over which ε decays linearly from eps_start to eps_end."""
    eps_per_goal: bool = False
    """Run ε's schedule per goal: a row's ε decays with the exploring steps taken under that row's
    goal so far, not with the run's env steps. A goal first pursued late in training (one behind a
    door that is opened late) then starts fully exploratory instead of at eps_end, and the
    goals practised from the start decay as before. False: one schedule over env steps (DQN's)."""
    eps_goal_clock: str = "goal"
    """With eps_per_goal, which goals share one ε clock. goal: each distinct goal vector has its
    own; reach: goals with the same reach literals share one, whatever their maintain literals
    (those constrain how a goal is reached, not what ε explores for). The explorer hands the
    policy one reach target with many maintain parts (its edges' constraints, strengthened
    goals): on MiniGrid one run posed 184 goal vectors whose reach part holds red_door_unlocked,
    and with a clock each most of their steps were taken at ε near 1."""
    self_loop_guard: bool = False
    """Do not take an action again in a sub-env whose observation it just left unchanged, until the
    observation changes (`ltlx.agents.self_loops`). A greedy Q-policy in a deterministic env stalls
    on such an action (a step into a wall, a pickup with nothing in front) once function
    approximation ranks it first, since its value is within (1 − γ)·V of the best action's. Exact
    where an unchanged observation means an unchanged state; false: plain ε-greedy."""
    loop_guard: bool = False
    """Do not take an action again in an observation where the sub-env took it already during the
    same pursuit (one goal in one episode); take the best-valued of the others
    (`ltlx.agents.self_loops.LoopGuard`). Back where it has been, a greedy policy of a partial
    view goes round the same loop for the rest of the pursuit: handed the optimal subgoals, the
    MiniGrid learner's green-door attempts spent 83–89 % of their steps in poses
    they had already taken. Greedy and random actions alike, as `self_loop_guard`; false: off."""
    random_action_floor: float | None = None
    """Exploring steps draw their random action among those whose Q(s, g, a) is above this floor
    (all actions where none is). With R ∈ {-1, 0, 1} and termination, Q near -1 predicts a
    violation of the goal's maintain literals: -0.5 keeps ε from undoing what the goal keeps
    (dropping the key it carries to a door), which ε-greedy does at every step with probability
    ε/|A|, while the actions it explores among stay uniform. None: uniform over all actions."""
    act_average: float = 0.0
    """Greedy actions (the ones evaluation takes) come from an exponential moving average of the online network's weights, moved this far towards them after
    every update (0.001 averages over about the last thousand updates); exploring steps and the
    values V(s, g) the explorer reads keep the online network. An argmax over Q-values that differ
    by (1 − γ)·V flips with every update's small change, so the policy a checkpoint evaluates can
    differ from the one a few hundred updates earlier far more than its values do; averaging the
    weights damps that churn. 0: greedy actions from the online network."""
    max_grad_norm: float = 10.0
    value_bounds: tuple[float, float] = (-1.0, 1.0)
    """Range of the TD target; R ∈ {-1, 0, 1} with termination bounds every return to [-1, 1]."""
    hidden: tuple[int, ...] = (256, 256)
    """Hidden widths of the Q head (after the observation encoder)."""
    encoder: str = "flat"
    """Observation encoder: "flat" (symbolic vectors), "onehot" (small-integer grids such as MiniGrid's
    symbolic view, each feature one-hot up to its observation-space bound) or "cnn" (uint8 RGB
    images, H × W × 3)."""
    cnn_patch: int = 0
    """The CNN's first convolution: 0 is 3 × 3 at full resolution (each later one halves it); k > 0
    is k × k with stride k, one feature vector per k × k patch (later ones keep that resolution),
    for images drawn from k-pixel grid tiles such as MiniGrid's. Must divide the image's sides."""
    goal_inputs: str = "flat"
    """How the Q-network sees the goal: "flat", the multi-hot goal beside the encoded observation;
    "propositions", the observation read through the goal (`ltlx.agents.networks.PropositionRoles`,
    as `SACConfig.goal_inputs`): each proposition's block of the observation
    (`EnvInfo.proposition_blocks`, MiniGrid's per-proposition maps under `observation: roles`)
    embedded by one network shared by all propositions and summed by the goal's role for it. What
    is learnt about reaching one door then serves the other. Needs the flat encoder."""
    role_width: int = 32
    """The width of each proposition's embedding under goal_inputs "propositions"."""

    @property
    def clock_by_reach(self) -> bool:
        """Per-goal ε clocks keyed by the goals' reach literals (eps_per_goal with eps_goal_clock reach)."""
        return self.eps_per_goal and self.eps_goal_clock == "reach"

    def __post_init__(self) -> None:
        if self.cnn_patch < 0:
            raise ValueError(f"cnn_patch must be >= 0, got {self.cnn_patch}")
        if self.random_action_floor is not None and not -1.0 <= self.random_action_floor < 1.0:
            raise ValueError(f"random_action_floor: must be in [-1, 1) or null, got {self.random_action_floor}")
        if self.eps_goal_clock not in ("goal", "reach"):
            raise ValueError(f"eps_goal_clock: expected goal or reach, got {self.eps_goal_clock!r}")
        if self.goal_inputs not in GOAL_INPUTS:
            raise ValueError(f"goal_inputs must be one of {', '.join(GOAL_INPUTS)}, got {self.goal_inputs!r}")
        if self.goal_inputs == "propositions" and self.encoder != "flat":
            raise ValueError(f"goal_inputs 'propositions' reads the flat observation's blocks; encoder {self.encoder!r} moves them: use flat")
        if self.role_width < 1:
            raise ValueError(f"role_width must be >= 1, got {self.role_width}")
        if self.encoder not in ("flat", "onehot", "cnn"):
            raise ValueError(f"encoder must be 'flat', 'onehot' or 'cnn', got {self.encoder!r}")
        if not 0.0 < self.gamma <= 1.0 or not 0.0 < self.tau <= 1.0:
            raise ValueError(f"need 0 < gamma <= 1 and 0 < tau <= 1, got {self.gamma}, {self.tau}")
        if self.eps_decay_steps <= 0 or self.target_update_interval <= 0:
            raise ValueError("eps_decay_steps and target_update_interval must be positive")
        if not 0.0 <= self.act_average < 1.0:
            raise ValueError(f"act_average: must be in [0, 1), got {self.act_average}")
        check_hidden(self.hidden)
