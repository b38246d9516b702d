"""Rearrangement scenario files: closed-loop push rearrangement (thesis 3.6.3-3.6.4) run in a
Drake simulation, loaded into typed dataclasses.

A scenario file is a rearrangement scenario when it (or its chain of `base` files) has a
`problem:` field; `primitives run` tells the two kinds apart that way. Drake's
`yaml_load_typed` needs real type objects, so this module must not use
`from __future__ import annotations`.
"""

import dataclasses as dc
from pathlib import Path

from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig
from pydrake.visualization import VisualizationConfig

from hardware.pose_source import PoseSourceConfig, SimOptiTrack
from hardware.pusher_driver import PusherDriverConfig, SimGantryDriver
from planning.value_checks import (
    COUNT,
    FRACTION,
    NON_NEGATIVE,
    NON_NEGATIVE_INT,
    POSITIVE,
    SEED,
    one_of,
)
from systems.scenario_files import FieldLocator, load_chain


@dc.dataclass
class BlockPhysics:
    """How the simulated world's blocks differ from the planner's Box2D model: each block
    slides on a PlanarJoint whose viscous damping stands in for table friction, and blocks
    touch each other and the fence through hydroelastic contact."""

    # Height of every block, metres; 0: the block's smaller side (cubes).
    height: float = 0.0
    # Density of the blocks, kg/m^3 (wood, about 700).
    density: float = 700.0
    # Table friction as viscous damping per kg of block, N s/m/kg: a block left moving at
    # the pusher's speed stops within 1/value seconds (quasi-static pushing). The joint's
    # rotational damping follows for friction spread evenly over the footprint:
    # value * mass * (a^2 + b^2) / 12.
    table_damping: float = 60.0
    # Hydroelastic modulus of the (compliant) blocks, Pa.
    hydroelastic_modulus: float = 1.0e6
    # Hunt-Crossley dissipation of the blocks' contacts, s/m.
    dissipation: float = 5.0
    # Coulomb friction coefficient of block-block and fence-block contacts.
    friction: float = 0.3

    __checks__ = {"height": NON_NEGATIVE, "density": POSITIVE, "table_damping": NON_NEGATIVE,
                  "hydroelastic_modulus": POSITIVE, "dissipation": NON_NEGATIVE,
                  "friction": NON_NEGATIVE}


@dc.dataclass
class PushExecution:
    """How the controller executes the plan: one push at a time, replanning from measured
    poses (thesis 3.6.4), with the top-contact retry of section 3.6.3."""

    # Planner: "egreedy", "ils" (the first action of a fresh ILS plan before each push) or
    # "receding" (the receding-horizon ILS executor of planning/rearrangement/receding.py:
    # the kept ILS plan, warm-started and extended from the measured poses; its next
    # action is executed only if it lowers the predicted cost); empty: the problem's.
    method: str = ""
    # ILS and receding: seconds of planning before each push (ILS: wall-clock; receding:
    # CPU seconds of the planning thread, per attempt).
    replan_time_limit: float = 2.0
    # receding: Box2D steps of the rollout simulator per attempt instead of
    # replan_time_limit (0: the CPU-time budget). A CPU-time budget gets a different number
    # of rollouts on each run, so a 30-minute trial was not reproducible at a fixed seed;
    # with a step budget it is. ~15,000 steps are ~1 CPU s of Word-IcRa planning on the
    # development machine (8,900-23,900 per CPU s measured over a game, early to late).
    replan_steps: int = 0
    # receding: when the plan's next action is executed: "next", if the plan predicts a
    # lower cost right after it than now; "final", if it predicts a lower cost at its end.
    receding_rule: str = "next"
    # receding: from this many blocks measured at goal on, the next action is executed only
    # if it lowers the predicted cost by itself (the "next" rule: no detours, which in the
    # late game lose more placed blocks than they gain, README), falling back to
    # receding_rule if no plan starts so; 0: receding_rule throughout. Measured in end-game
    # runs and not kept: without detours the late game stalls at 25-27 of 32 (README).
    detours_until: int = 0
    # egreedy: pushes the planner steers to less than this distance are not executed (they
    # move a block less than the pose source's noise), m.
    min_push: float = 0.002
    # receding: the plans hold no push shorter than this (the pusher's travel), m; 0: off.
    # Planned from the pose source's noisy poses, a 0.6 mm push moved its block in 3-4 % of
    # the cases in Drake, a 1-2 mm one in 38-51 % (README).
    receding_min_push: float = 0.0
    # Seed of the planner; push k plans with seed (seed, k).
    seed: int = 0
    # Speed of the fence during a push, m/s.
    push_speed: float = 0.05
    # Speed of the fence moving between pushes (above the blocks), m/s.
    travel_speed: float = 0.25
    # Speed of the fence going down, m/s.
    vertical_speed: float = 0.1
    # Speed of the fence going up (after a push, or off a block top), m/s: the slide is not
    # watched for top contacts then, so it may be faster than the descent.
    lift_speed: float = 0.1
    # Speed of the fence passing the blocks' tops on its way down (where it may land on
    # one), m/s.
    touch_speed: float = 0.02
    # Speed of the fence going down from below the blocks' tops to push height, m/s: the
    # slide is watched only while the fence passes the tops (a top contact cannot happen
    # below them), so this may be faster than the descent onto them.
    plunge_speed: float = 0.1
    # Turning speed of the fence, rad/s.
    yaw_speed: float = 4.0
    # Clearance between the fence's bottom and the blocks' tops while travelling, m.
    clearance: float = 0.015
    # Pause above the pre-push pose before going down, for the gantry to settle, s.
    dwell: float = 0.1
    # Hold at the push's end before lifting, s: the fence lags its command (by ~2 mm at
    # 50 mm/s with the simulated gantry on its 20 ms plant step) and, lifting at once, it
    # finished the push on its way up: a 3 mm push moved a block 5.4 mm and 5 mm sideways.
    # 0 keeps the earlier behaviour (the Sorting-32 runs of the README).
    push_dwell: float = 0.0
    # Pushes over which the controller measures its overshoot (how much further along the
    # push than predicted its pushed block went, the fence's lag and the block's coasting);
    # each push's fence stops the median of the last this many short of the plan's
    # distance. 0: off (the fence travels the planned distance).
    overshoot_window: int = 0
    # The controller aims this much inside each goal tolerance, m: the planner's goal test
    # (and so which blocks it pushes) and the measured goal that ends the run use the
    # tolerance less this, so that the pose source's noise does not end a run with a block
    # just outside (the true poses are judged by the problem's tolerance).
    goal_margin: float = 0.0
    # The planner alone aims this much further inside each tolerance, m: while any block is
    # out, blocks within the tolerance (less goal_margin) but not within this much less are
    # still pushed towards their goals (a block that ends a push at 2.9 mm of a 3 mm
    # tolerance is knocked out by the next push nearby); the run still ends when the
    # measured poses are within the tolerance less goal_margin.
    aim_margin: float = 0.0
    # The run ends only when the measured poses (the average of confirm_frames frames) are
    # within each tolerance less goal_margin and this, m; while they are within the
    # planner's tolerances but not these, the controller plans to these. Unlike
    # goal_margin, it changes nothing before the first measured goal, so that the pose
    # source's noise does not end a run with a block just outside (session 14: three of
    # five trials ended with a block truly 3.03-3.12 mm from its cell).
    stop_margin: float = 0.0
    # Added to the planner's cost for each block outside its (planning) tolerance, m: the
    # planner then counts blocks at goal as well as their distances, so a push that knocks
    # a placed block out costs this much more. 0: the thesis' Dist(x).
    miss_penalty: float = 0.0
    # Receding executor only: its plans may not move a block that is at its goal (other
    # than the push's target) by more than this, m; a planned push is cut before it would.
    # If no plan of a decision finds an action that way, one more plan may move them.
    # 0: off (the thesis' planner).
    keep_placed: float = 0.0
    # keep_placed applies from this many blocks measured at goal on (the late game); 0:
    # throughout.
    keep_placed_from: int = 0
    # With keep_placed: nor may a planned push bring a block it moves nearer than this to a
    # block at its goal (unless it was nearer already; then not nearer still), m: a block
    # pressed against a placed neighbour cannot be pushed back (no room for the fence).
    # 0: off.
    keep_clear: float = 0.0
    # Receding executor only: the probability that a random action of the planner's local
    # searches is sampled on a block at its goal that walls in one that is not (a gap under
    # half a block side) instead of on a block not at goal (search.SearchContext.dislodge);
    # the thesis samples only the latter (3.4.1), so a block trapped in a letter's
    # counter-space gets out only by chance. 0: off (the thesis' planner).
    dislodge: float = 0.0
    # Receding executor only: the planner samples the fence's sideways offset from its
    # target's centre within this fraction of the largest offset that still meets it
    # (actions.OFFSET_SPREAD: 0.5); smaller turns the blocks less, which Box2D predicts
    # worst (search.SearchContext.offset_spread).
    offset_spread: float = 0.5
    # Slide deflection that counts as the fence standing on a block, m.
    top_contact_threshold: float = 0.0005
    # On top-contact the fence is put this far behind its pre-push pose and the push is
    # retried (thesis 3.6.3: 3 mm), m.
    retry_offset: float = 0.003
    # Retries of one push before it is given up (and the controller replans).
    max_retries: int = 3
    # Wait after each push before poses are read again, s.
    settle_time: float = 0.2
    # Pose frames (distinct captures after the fence stopped) averaged per block before
    # each plan; 1: the latest frame alone. The simulated pose source's noise is drawn per
    # frame, so N frames cut it by sqrt(N) (a camera's calibration bias would not average
    # away); each frame beyond those captured during `settle_time` delays the plan by one
    # frame period.
    pose_frames: int = 1
    # When the measured poses put every block at its goal, the run is done only if the
    # average of this many frames (the one that said so and the next ones) does too;
    # otherwise the controller plans from that average. 1: one frame decides.
    confirm_frames: int = 1
    # How long after the settle time the controller waits for a pose of every block
    # captured after the push (lost packets) before it plans from the last poses it has, s.
    max_pose_age: float = 1.0
    # The run stops after this many pushes.
    max_pushes: int = 1000
    # Consecutive plans that find no useful push before the controller gives up.
    max_failed_plans: int = 20
    # The controller plans as if the out-of-bounds band were this much wider, m: pushes in
    # the real world carry blocks a little further than the planner predicts, and a block
    # deep in the band cannot be pushed back (the fence cannot get behind it).
    band_margin: float = 0.01
    # Period of the controller's state machine, s.
    control_period: float = 0.02

    __checks__ = {"method": one_of("", "ils", "egreedy", "receding"),
                  "receding_rule": one_of("next", "final"), "replan_time_limit": POSITIVE,
                  "replan_steps": NON_NEGATIVE_INT, "stop_margin": NON_NEGATIVE,
                  "detours_until": NON_NEGATIVE_INT,
                  "min_push": NON_NEGATIVE, "receding_min_push": NON_NEGATIVE,
                  "seed": SEED, "push_speed": POSITIVE,
                  "travel_speed": POSITIVE, "vertical_speed": POSITIVE, "lift_speed": POSITIVE,
                  "touch_speed": POSITIVE, "plunge_speed": POSITIVE,
                  "yaw_speed": POSITIVE, "clearance": NON_NEGATIVE, "dwell": NON_NEGATIVE,
                  "push_dwell": NON_NEGATIVE, "overshoot_window": NON_NEGATIVE_INT,
                  "goal_margin": NON_NEGATIVE, "aim_margin": NON_NEGATIVE,
                  "miss_penalty": NON_NEGATIVE, "keep_placed": NON_NEGATIVE,
                  "keep_placed_from": NON_NEGATIVE_INT,
                  "keep_clear": NON_NEGATIVE, "dislodge": FRACTION,
                  "offset_spread": FRACTION,
                  "top_contact_threshold": POSITIVE, "retry_offset": NON_NEGATIVE,
                  "max_retries": NON_NEGATIVE_INT, "settle_time": NON_NEGATIVE,
                  "pose_frames": COUNT, "confirm_frames": COUNT,
                  "max_pose_age": NON_NEGATIVE, "max_pushes": COUNT, "max_failed_plans": COUNT,
                  "band_margin": NON_NEGATIVE, "control_period": POSITIVE}


@dc.dataclass
class RearrangementScenario:
    """Everything needed to run one problem closed loop in simulation."""

    # A scenario file whose fields this one overrides, relative to this file; empty for
    # none.
    base: str = ""
    # Name of the scenario, used in the run folder's name; the file's stem if empty.
    name: str = ""
    # The rearrangement problem: a name in scenarios/rearrangement/ (e.g. sorting-32) or a
    # path relative to this file.
    problem: str = ""
    # Trial of the problem: its random initial state uses seed `initial.seed + trial`.
    trial: int = 0
    # Seed of every stochastic device (pose-source noise, support pads, ...) that does not
    # set its own `seed`.
    random_seed: int = 0
    # Metres per problem unit (1 for the physical problems, which are in metres).
    length_unit: float = 1.0
    # The blocks' physics in the simulated world.
    blocks: BlockPhysics = dc.field(default_factory=BlockPhysics)
    # The MultibodyPlant's time step and contact model.
    plant_config: MultibodyPlantConfig = dc.field(
        default_factory=lambda: MultibodyPlantConfig(
            time_step=0.02,
            contact_model="hydroelastic_with_fallback",
            discrete_contact_approximation="sap",
        )
    )
    # The pusher driver: how `pusher.position` commands reach the fence.
    pusher_driver: PusherDriverConfig = dc.field(default_factory=SimGantryDriver)
    # The pose source (the thesis tracks the blocks with AprilTags from under the table);
    # `bodies` empty: every block (block_0, block_1, ...).
    pose_source: PoseSourceConfig = dc.field(
        default_factory=lambda: SimOptiTrack(bodies=[], rate_hz=30.0, latency=0.05,
                                             position_noise=0.0005, yaw_noise=0.005))
    # How pushes are planned and executed.
    execution: PushExecution = dc.field(default_factory=PushExecution)
    # Simulated seconds to run at most (the thesis capped execution at 30 minutes).
    simulation_duration: float = 1800.0
    # The simulator's settings.
    simulator_config: SimulatorConfig = dc.field(
        default_factory=lambda: SimulatorConfig(target_realtime_rate=0.0)
    )
    # Meshcat visualization: what to draw, and how often.
    visualization: VisualizationConfig = dc.field(
        default_factory=lambda: VisualizationConfig(publish_period=0.1, publish_contacts=False)
    )

    __checks__ = {"trial": NON_NEGATIVE_INT, "random_seed": SEED, "length_unit": POSITIVE,
                  "simulation_duration": POSITIVE}


def load_rearrangement_scenario(path: str | Path) -> RearrangementScenario:
    """Loads `path` (and its chain of `base` files) into a checked RearrangementScenario;
    the problem's path is made absolute."""
    return read_rearrangement_scenario(path)[0]


def read_rearrangement_scenario(path: str | Path
                                ) -> tuple[RearrangementScenario, FieldLocator]:
    """The checked scenario of `path` and where each of its fields was written."""
    from systems.rearrangement.problem_files import resolve_problem

    path = Path(path)
    scenario, locator = load_chain(path, RearrangementScenario)
    scenario.name = scenario.name or path.stem
    if not scenario.problem:
        raise locator.error("problem", "expected a problem name or file")
    problem = Path(scenario.problem)
    if problem.suffix in (".yaml", ".yml") and not problem.is_absolute():
        problem = locator.lines.get("problem", (path.resolve(), 0))[0].parent / problem
    resolved = resolve_problem(problem)
    if not resolved.is_file():
        raise locator.error("problem", f"no such problem '{scenario.problem}'")
    scenario.problem = str(resolved)
    _check(scenario, locator)
    return scenario, locator


def _check(scenario: RearrangementScenario, locator: FieldLocator) -> None:
    """What the schema's per-field checks cannot see: the problem file is valid (its own
    errors name it), its initial state for `trial` can be made, and the tracked bodies."""
    from planning.rearrangement.instance import make_instance
    from systems.rearrangement.problem_files import load_problem

    problem = load_problem(scenario.problem)
    try:
        instance = make_instance(problem, scenario.trial)
    except ValueError as e:
        raise locator.error("trial", f"expected a trial whose initial state can be made, got "
                            f"{scenario.trial} ({e})") from None
    blocks = [f"block_{i}" for i in range(instance.num_objects)]
    bodies = scenario.pose_source.bodies
    if bodies and sorted(bodies) != sorted(blocks):
        raise locator.error("pose_source.bodies", f"expected [] (every block) or all of "
                            f"{blocks[0]} ... {blocks[-1]}, got {bodies}")
