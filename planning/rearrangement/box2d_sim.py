"""The rollout simulator of the planner (thesis section 3.6.1: "implemented in Box2D").

Blocks slide on a table modelled as in the project's facts file ("2D push rollouts"): zero
gravity, each block held to a static ground body by four friction joints at (+-0.27 s, +-0.27 s)
for a block of side s, each limited to a quarter of the friction force and with no torque
limit; time step 0.02 s, 10 velocity and 10 position iterations, a kinematic pusher moving 0.1
internal units per step. Lengths are scaled so that the first block's larger side is 4 internal
units (the thesis' simulated blocks), which keeps Box2D's fixed tolerances (linear slop 0.005)
small relative to the objects whatever the problem's units (metres for the physical problems).

Determinism. Box2D caches contact and joint impulses and orders contacts by their history, so
`set_state` (1) wakes every block and parks it far away, (2) steps with dt = 0, which destroys
every contact, (3) copies the poses back with zero velocity. The first step of the next push runs
with warm starting off (joint impulses are zeroed) and creates all contacts afresh, in an order
fixed by the fixtures' proxy ids; then every block is put to sleep, so that only blocks the
pusher reaches (and the blocks they touch) are solved. A push from a given state is therefore
bit-for-bit the same whatever was simulated before.

Speed. A block can only move if a chain of touching contacts links it to the pusher, so a
contact listener collects the touching pairs (those of the start state fire when the contacts
are rebuilt) and only the blocks connected to the pusher are read at each step.
"""

import dataclasses as dc

import numpy as np
from Box2D import b2

from planning.rearrangement.rollout import PushResult

INTERNAL_BLOCK_SIZE = 4.0
"""Side, in internal units, to which the first block is scaled."""
TIME_STEP = 0.02
"""Seconds per Box2D step (facts file)."""
STEP_TRAVEL = 0.1
"""Internal units of pusher travel per step: 5 units/s at dt = 0.02 (facts file)."""
ITERATIONS = 10
"""Velocity and position iterations per step (facts file)."""
ANCHOR = 0.27
"""Friction joint anchors at (+-ANCHOR s, +-ANCHOR s) for a block of side s (facts file)."""
PARK_SPACING = 100.0
"""Spacing, in internal units, of the far-away parking spots used to clear contacts."""


PUSHER = -1
"""userData of the pusher body (blocks carry their index)."""


class _TouchGraph(b2.contactListener):
    """Which blocks may move: those linked to the pusher by contacts that touched."""

    def __init__(self, n: int):
        super().__init__()
        self.edges: list[list[int]] = [[] for _ in range(n + 1)]  # index n is the pusher
        self.active = [False] * n + [True]
        self.moving: list[int] = []  # the blocks that may have moved, in order of contact
        self.n = n

    def reset(self) -> None:
        """Forgets every contact."""
        for e in self.edges:
            e.clear()
        self.active = [False] * self.n + [True]
        self.moving = []

    def BeginContact(self, contact: b2.contact) -> None:  # noqa: N802 - Box2D's name.
        a, b = contact.fixtureA.body.userData, contact.fixtureB.body.userData
        a, b = (self.n if a == PUSHER else a), (self.n if b == PUSHER else b)
        self.edges[a].append(b)
        self.edges[b].append(a)
        if self.active[a] != self.active[b]:
            self._spread(b if self.active[a] else a)

    def _spread(self, start: int) -> None:
        stack = [start]
        self.active[start] = True
        self.moving.append(start)
        while stack:
            for j in self.edges[stack.pop()]:
                if not self.active[j]:
                    self.active[j] = True
                    self.moving.append(j)
                    stack.append(j)


@dc.dataclass(frozen=True)
class SimParams:
    """Physical parameters of the rollout model (internal units: see the module docstring)."""

    # Coulomb friction force per unit mass between a block and the table (internal units/s^2).
    # 100 makes a block released at the pusher's speed (5 units/s) stop within ~0.1 units:
    # quasi-static pushing (thesis 3.3.1), measured with a 0.5 x 0.5 pusher.
    friction_accel: float = 100.0
    # Coulomb friction coefficient of block-block and pusher-block contacts.
    contact_friction: float = 0.5
    # Steps between two recorded states of a push (the steering function's resolution).
    record_every: int = 1


class Box2DPushSim:
    """Rectangular blocks pushed by a rectangular kinematic pusher, in Box2D.

    Poses are (n, 3) arrays of x, y, theta in the problem's units; the pusher is a rectangle
    `pusher_size` = (along the push, across it), always oriented perpendicular to its motion.
    """

    def __init__(self, sizes: np.ndarray, pusher_size: tuple[float, float],
                 params: SimParams | None = None):
        self.params = params or SimParams()
        sizes = np.asarray(sizes, dtype=float).reshape(-1, 2)
        self.scale = INTERNAL_BLOCK_SIZE / float(max(sizes[0]))
        self.touch = _TouchGraph(len(sizes))
        self.world = b2.world(gravity=(0.0, 0.0), doSleep=True, contactListener=self.touch)
        self.world.continuousPhysics = False
        ground = self.world.CreateStaticBody()
        self.bodies = [self._create_block(ground, s * self.scale, i) for i, s in enumerate(sizes)]
        self.pusher = self.world.CreateKinematicBody(position=(-PARK_SPACING, -PARK_SPACING),
                                                     userData=PUSHER)
        depth, width = (float(v) * self.scale for v in pusher_size)
        self.pusher.CreatePolygonFixture(box=(depth / 2, width / 2),
                                         friction=self.params.contact_friction)
        self._poses = np.zeros((len(sizes), 3))
        self._dirty = True
        # Box2D time steps of every push so far (planning.rearrangement.receding's
        # deterministic budget counts these).
        self.steps_taken = 0

    def _create_block(self, ground: b2.body, size: np.ndarray, index: int) -> b2.body:
        body = self.world.CreateDynamicBody(position=self._park_spot(index), userData=index)
        body.CreatePolygonFixture(box=(size[0] / 2, size[1] / 2), density=1.0,
                                  friction=self.params.contact_friction)
        force = self.params.friction_accel * body.mass / 4.0
        for sx in (-1.0, 1.0):
            for sy in (-1.0, 1.0):
                anchor = (ANCHOR * size[0] * sx, ANCHOR * size[1] * sy)
                self.world.CreateFrictionJoint(
                    bodyA=ground, bodyB=body, localAnchorA=body.GetWorldPoint(anchor),
                    localAnchorB=anchor, maxForce=force, maxTorque=0.0)
        return body

    @staticmethod
    def _park_spot(index: int) -> tuple[float, float]:
        return (PARK_SPACING * (index + 2), 10.0 * PARK_SPACING)

    @property
    def num_objects(self) -> int:
        """Number of blocks."""
        return len(self.bodies)

    def set_state(self, poses: np.ndarray) -> None:
        """Puts the blocks at `poses` (n x 3) at rest, with no cached contacts or impulses."""
        poses = np.asarray(poses, dtype=float)
        for i, body in enumerate(self.bodies):
            body.awake = True
            body.transform = (self._park_spot(i), 0.0)
        self.world.Step(0.0, ITERATIONS, ITERATIONS)  # destroys every contact
        s = self.scale
        for body, (x, y, theta) in zip(self.bodies, poses, strict=True):
            body.transform = ((x * s, y * s), theta)
            body.linearVelocity = (0.0, 0.0)
            body.angularVelocity = 0.0
        self._poses = self._read_all()
        self._dirty = False

    def state(self) -> np.ndarray:
        """The blocks' poses (n x 3), as last set or simulated."""
        return self._poses.copy()

    def _read_all(self) -> np.ndarray:
        inv = 1.0 / self.scale
        return np.array([(b.position[0] * inv, b.position[1] * inv, b.angle) for b in self.bodies])

    def push(self, start: np.ndarray, direction: np.ndarray, distance: float) -> PushResult:
        """Moves the pusher from pose `start` (x, y, ignored theta) along unit `direction` for
        `distance` (problem units), from the current state; records the blocks' poses every
        `record_every` steps. The simulator is left at the push's final state."""
        if self._dirty:
            self.set_state(self._poses)
        s = self.scale
        direction = np.asarray(direction, dtype=float)
        angle = float(np.arctan2(direction[1], direction[0]))
        self.pusher.transform = ((start[0] * s, start[1] * s), angle)
        speed = STEP_TRAVEL / TIME_STEP
        self.pusher.linearVelocity = (direction[0] * speed, direction[1] * speed)
        n_steps = max(1, int(round(distance * s / STEP_TRAVEL)))
        result = self._run(n_steps)
        self.steps_taken += n_steps + 1  # the pushes' steps and the first, contact-making one
        self.pusher.linearVelocity = (0.0, 0.0)
        self.pusher.transform = ((-PARK_SPACING, -PARK_SPACING), 0.0)
        self._poses = result.states[-1].copy()
        self._dirty = True
        return result

    def _run(self, n_steps: int) -> PushResult:
        world, bodies = self.world, self.bodies
        self.touch.reset()
        world.warmStarting = False
        world.Step(TIME_STEP, ITERATIONS, ITERATIONS)
        world.warmStarting = True
        world.Step(0.0, ITERATIONS, ITERATIONS)  # marks the new contacts touching or not
        for body in bodies:
            body.awake = False
        every, inv = self.params.record_every, 1.0 / self.scale
        # The first step has no contacts yet (they are made at its end), so nothing moves.
        # Recorded steps: 0 and 1, then every `every`-th and the last; each recorded state is
        # the previous one with the blocks that may have moved read back (one preallocated
        # array: the per-step Python work is most of a rollout's cost after Box2D's own).
        ks = [k for k in range(2, n_steps + 1) if k % every == 0 or k == n_steps]
        states = np.empty((len(ks) + 2, len(bodies), 3))
        states[0] = states[1] = self._poses
        travels = np.empty(len(ks) + 2)
        travels[0], travels[1] = 0.0, STEP_TRAVEL * inv
        travels[2:] = np.array(ks, dtype=float) * STEP_TRAVEL * inv
        moving, step = self.touch.moving, world.Step
        row = 2
        for k in range(2, n_steps + 1):
            step(TIME_STEP, ITERATIONS, ITERATIONS)
            if k % every and k != n_steps:
                continue
            current = states[row]
            current[:] = states[row - 1]
            for i in moving:
                body = bodies[i]
                p = body.position
                current[i] = (p[0] * inv, p[1] * inv, body.angle)
            row += 1
        return PushResult(travels, states)
