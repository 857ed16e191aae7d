"""``PyBulletBackend``: the sim world behind ``RobotBackend`` and ``SimControl``.

The contract is on :class:`domain.robot_backend.RobotBackend` (and in docs/robot-backend.md);
what is particular to this PyBullet cell (a Cartesian stage or a KUKA iiwa, SI units, z up):

* ``move_tool`` turns the wrist at the commanded ``turn_speed`` (2 rad/s unless a skill asks for
  more), at most the rated 2π rad/s. Stretches where the tool stays > 3 mm from
  everything are fast-forwarded (no physics, same sim time; measured by closest points,
  re-checked every 25 steps near things). The socket changer fits the mounted nut-runner's
  socket for the drawing fastener within 4 cm of the target, and not while the socket touches
  anything. Each nut-runner of the rack (domain/tool_rack.py) has its own socket bodies and its
  rated torque.
* Collision pairs that cannot touch are filtered, so bullet's simulation islands (which unite
  every pair whose bounding boxes overlap) stay small and a woken head does not wake the pack:
  fastener–fastener pairs (sim/world.py ``separate_fasteners``) and obstacle–head or
  obstacle–obstacle pairs farther apart than 2 cm, re-checked every 20 ms while the tool is near
  the obstacle (sim/obstacle_pairs.py).
* ``wait`` and ``step`` advance physics at the scenario's fixed step with all commands held.
* Contact forces (the wrist wrench, the torque fingers put on a nut) are summed from pybullet's
  contact points. pybullet reports the normal on the body asked for but the friction directions
  on the contact manifold's first body, which is the body whose broadphase proxies are older; any
  collision filter call rebuilds the proxies of the bodies it names (the obstacle–head filters
  above, the socket coupling, a thread's state change), so the order changes during a run.
  ``sim/force_sensor.py`` ``friction_side`` reads the side from the friction frame's handedness
  about the normal. Before it did, a filter set on a nut after the gripper was built flipped
  the fingers' friction in the torque the thread reads: the nut never broke away, the fingers
  slid round it, and every nut of a pack with an obstacle went to the deep socket.
* ``wrench()`` is low-passed at 100 Hz. Contact is stiff: a guard at 15 N may stop at a few hundred.
* Seating: search for the 12-point entry angle with a slow spindle (≈1 rad/s) at a low torque
  limit (≤ 0.5 N·m; at 2 N·m the ribs wedge on the flats). Once the head is inside the socket the
  spindle stalls on a fastened head (``spindle().velocity == 0``, torque ramps to the limit) and
  breaks it away when the limit reaches the breakaway torque. Retracting while nothing turns
  lifts the socket off the head.
* Camera: mounted 75 mm along tool +y and 100 mm behind the tool point, looking along −z (the
  tool itself is out of view).
* Gripper: a gripper yaw equal to the head yaw (mod 60°) grips two flats; +30° grips corners and
  a turn then cams the fingers. Grip nuts with ≤ 20 N (enough for 0.3 N·m at μ = 1): above ~25 N
  the cylinder-on-flat contact develops a spurious lateral friction force (≈ 0.7 N per N of grip)
  that trips wrist guards.
* A fastener that travels its engaged length while the tool touches it is carried by the tool (a
  free nut is also picked up when the fingers close on it later); opening the gripper does not
  drop it, only ``deposit()`` does. ``deposit`` and ``change_tool`` take the time of the trip
  but do not simulate it.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import replace
from typing import TYPE_CHECKING, Any

from domain import frames
from domain.errors import BackendError, ProtectiveStopError
from domain.frames import Transform
from domain.geometry import CameraFrame, Pose, Wrench
from domain.protective_stop import ProtectiveLimits, ProtectiveStop
from domain.robot_backend import (
    TURN_SPEED,
    WRIST_SPEED,
    FastenerPrior,
    GripperState,
    MotionResult,
    SpindleState,
    ToolName,
)
from domain.tool_rack import is_spindle
from sim.activation import Activation
from sim.camera import EyeInHandCamera
from sim.force_sensor import ForceSensor, axial_torque, contact_wrench
from sim.gripper import Gripper
from sim.nut_runner import NutRunner
from sim.obstacle_pairs import ObstaclePairs
from sim.protective_monitor import Breach, ProtectiveMonitor
from sim.socket_coupling import SocketCoupling
from sim.thread_model import ThreadedFastener, ThreadState
from sim.truth import WorldTruth, state_hash, world_truth
from sim.world import World, park_pose

if TYPE_CHECKING:
    from domain.robot_backend import RobotBackend
    from sim.sim_control import SimControl

NEAR = 0.05  # m: fasteners this close to the tool point are held while fastened
CLEARANCE_QUERY = 0.05  # m: how far fast-forward looks for obstacles around the tool
CLEARANCE_MARGIN = 0.003  # m kept between the tool and anything when fast-forwarding
MIN_SKIP = 10  # steps: shorter free stretches are simulated
RECHECK_STEPS = 25  # physics steps between clearance checks near things
TOOL_REACH = {ToolName.NUT_RUNNER: 0.035, ToolName.HIGH_TORQUE_RUNNER: 0.035,
              ToolName.DEEP_SOCKET_RUNNER: 0.035, ToolName.GRIPPER: 0.06}
FREE_SPEED = 0.25  # m/s of trips to the bin
SAFE_HEIGHT = 0.35
_THREADED = (ThreadState.FASTENED, ThreadState.TURNING)
SHORTLIST = 0.02  # m the tool target may move before the shortlist of nearby fasteners is remade
SLEEP_EVERY = 8  # physics steps between sleep/wake passes (8 ms: the tool moves < 0.5 mm)
OBSTACLE_REACH = 0.03  # m beyond the tool's reach from an obstacle's box within which the tool may move it
STOP_BACK_OFF = 0.002  # m the controller backs off along the measured force on a protective stop
STOP_STEPS = 50  # control steps a stop may take to bring the reading back under the limit
SETTLE_STEPS = 20  # control steps the tool gets to reach the back-off pose after a stop


class PyBulletBackend:
    """A PyBullet battery-pack world: ``RobotBackend`` for the primitives, ``SimControl`` for tests."""

    def __init__(self, world: World, *, guarded: bool = True) -> None:
        self.world = world
        self._p = world.client
        self.dt = world.scenario.physics.time_step
        noise = world.scenario.noise
        self._sensor = ForceSensor(world.streams.wrist, noise.force_std, noise.torque_std, self.dt)
        self._camera = EyeInHandCamera(self._p, world.streams.camera, noise, world.scenario.lighting)
        self._steps = 0
        self._extra = 0.0
        self._tool = ToolName(world.scenario.tool.start)
        spindle = self._tool if is_spindle(self._tool) else ToolName.NUT_RUNNER
        self._runner: NutRunner = next(iter(world.rack[spindle].values()))
        self._holding: str | None = None
        self._touched: set[int] = set()
        self._by_body = {f.body: f for f in world.fasteners.values() if f.body >= 0}
        self._anchors = [(f, f.frame[0]) for f in self._by_body.values()]
        self._shortlist: list[tuple[ThreadedFastener, tuple[float, float, float]]] = []
        self._shortlist_at = (math.inf, math.inf, math.inf)
        self._coupling = SocketCoupling(self._p)
        self._activation = Activation(self._p)
        self._tools: list[NutRunner | Gripper] = list(world.tool_bodies())
        self._obstacle_pairs = ObstaclePairs(self._p, world.obstacles.values(), world.fasteners.values())
        self._obstacle_pairs.check_all()
        # guarded: the protective monitor stops motions, the drives are force-limited, speeds near the
        # work clamped; unguarded keeps only the skills' own checks (the baseline of bench safety)
        self.guarded = guarded
        self._monitor = ProtectiveMonitor()
        self._stopping = False
        self._world_force = (0.0, 0.0, 0.0)
        self._apply_drives()

    # -- clock, tools --------------------------------------------------------------------------------
    def priors(self) -> tuple[FastenerPrior, ...]:
        """Return the fasteners of the pack drawing (nominal poses a few mm off the truth)."""
        return self.world.priors

    @property
    def physics_steps(self) -> int:
        """Physics steps taken so far (fast-forwarded stretches take none)."""
        return self._steps

    def time(self) -> float:
        """Return sim time in seconds."""
        return self._steps * self.dt + self._extra

    def mounted_tool(self) -> ToolName:
        """Return the end effector on the flange."""
        return self._tool

    def _body(self) -> NutRunner | Gripper:
        return self._runner if is_spindle(self._tool) else self.world.gripper

    def change_tool(self, tool: ToolName) -> None:
        """Swap end effectors at the rack; the new tool comes back to the home pose."""
        if tool is self._tool:
            return
        if self._holding is not None:
            raise BackendError(f"cannot change tool while holding {self._holding!r}; deposit it first")
        self._park(self._body())
        self._tool = ToolName(tool)
        if is_spindle(self._tool):  # the new tool's socket of the size last used, else its first
            sockets = self.world.rack[self._tool]
            self._runner = sockets.get(self._runner.size.name) or next(iter(sockets.values()))
        self._apply_drives()
        self._body().carrier.teleport((self.world.scenario.tool.start_position, frames.IDENTITY))
        self._activation.forget(self._body().body)
        self._settle_tool()
        self._extra += self.world.scenario.tool.change_seconds

    def _park(self, body: NutRunner | Gripper) -> None:
        body.carrier.limit_drives(None)
        body.carrier.park(park_pose(self._tools.index(body)))
        self._activation.forget(body.body)

    def _settle_tool(self) -> None:
        body = self._body()
        if isinstance(body, NutRunner):
            body.settle(body.spindle_state()[0])
        else:
            body.settle()
        self._sensor.reset()

    def _fit_socket(self, target: Transform) -> None:
        """Mount the socket of the drawing fastener nearest ``target`` (automatic socket changer)."""
        near = min(self.world.priors, key=lambda f: _dist(f.nominal_pose.position, target[0]), default=None)
        if near is None or _dist(near.nominal_pose.position, target[0]) > 0.04:
            return
        runner = self.world.rack[self._tool].get(near.size)
        if runner is None or runner is self._runner or self._p.getContactPoints(bodyA=self._runner.body):
            return
        old, pose = self._runner, self._runner.carrier.pose()
        angle = old.spindle_state()[0]
        self._park(old)
        runner.drive(old.velocity, old.torque_limit)
        self._runner = runner
        self._apply_drives()
        runner.carrier.teleport(pose)
        self._activation.forget(runner.body)
        runner.settle(angle)

    # -- protective limits ---------------------------------------------------------------------------
    def set_protective_limits(self, limits: ProtectiveLimits) -> None:
        """Arm ``limits``: checked at every physics step from now on, drives limited to a share of them."""
        self._monitor.arm(limits)
        self._apply_drives()

    def _apply_drives(self) -> None:
        if self.guarded:
            self._body().carrier.limit_drives(self._monitor.drive_force, self._monitor.limits.torque)
        else:
            self._body().carrier.limit_drives(None)

    def take_peak_force(self) -> float:
        """Return the largest raw contact force (N) on the tool since the last call (benchmarks only)."""
        return self._monitor.take_peak()

    def _protective_stop(self, breach: Breach, world_force: tuple[float, float, float]) -> None:
        """Stop on the step of ``breach``: hold, spindle off, back off along the force; then raise."""
        body = self._body()
        carrier = body.carrier
        breach_time = self.time()
        here = carrier.pose()
        norm = math.sqrt(sum(f * f for f in world_force))
        axis = frames.rotate(here[1], (0.0, 0.0, 1.0))
        away = tuple(f / norm for f in world_force) if norm > 1e-6 else axis
        back = (tuple(c + STOP_BACK_OFF * a for c, a in zip(here[0], away, strict=True)), here[1])
        carrier.command(back)  # type: ignore[arg-type]
        if isinstance(body, NutRunner):
            body.drive(0.0, body.torque_limit)
        peak, stop_time = breach.value, breach_time
        curve = self._monitor.recent(breach.quantity)
        self._stopping = True
        try:
            for _ in range(STOP_STEPS):
                self._tick()
                value = self._monitored(breach.quantity)
                curve.append((self.time(), value))
                peak = max(peak, value)
                stop_time = self.time()
                if value <= breach.limit:
                    break
            for _ in range(SETTLE_STEPS):
                if _dist(carrier.pose()[0], back[0]) < 1e-4:
                    break
                self._tick()
                curve.append((self.time(), self._monitored(breach.quantity)))
        finally:
            self._stopping = False
        limits = self._monitor.limits
        raise ProtectiveStopError(ProtectiveStop(
            quantity=breach.quantity, unit=breach.unit, limit=breach.limit, peak=peak, skill=limits.skill,
            phase=limits.phase, breach_time=breach_time, stop_time=stop_time,
            backed_off_mm=1000 * _dist(carrier.pose()[0], here[0]),
            curve_t=tuple(t for t, _ in curve), curve_value=tuple(v for _, v in curve)))

    def _monitored(self, quantity: str) -> float:
        """Return this step's raw value of a monitored ``quantity``."""
        if quantity == "sleeve force":
            return self.sleeve_force()
        if quantity == "spindle torque":
            return abs(self._runner.spindle_state()[2])
        fx, fy, fz = self._sensor.raw[:3]
        return math.sqrt(fx * fx + fy * fy + fz * fz)

    # -- motion --------------------------------------------------------------------------------------
    def tool_pose(self) -> Pose:
        """Return the measured tool point pose."""
        pos, orn = self._body().carrier.pose()
        return Pose(pos, orn)

    def move_tool(
        self, target: Pose, *, speed: float = 0.05, force_limit: float = 60.0, turn_speed: float = TURN_SPEED
    ) -> MotionResult:
        """Guarded straight-line move to ``target``; stops when |wrist force| exceeds ``force_limit``."""
        goal: Transform = (tuple(target.position), _unit(target.orientation))  # type: ignore[assignment]
        if is_spindle(self._tool):
            self._fit_socket(goal)
        carrier = self._body().carrier
        start = carrier.target
        dist, turn = _dist(start[0], goal[0]), frames.rotation_angle(start[1], goal[1])
        turn_speed = min(turn_speed, WRIST_SPEED)
        n = self._steps_for(dist, turn, speed, turn_speed)  # at the commanded speed (free stretches)
        near_speed = min(speed, self._near_speed(start, goal))
        near = self._steps_for(dist, turn, near_speed, turn_speed) if self.guarded else n
        peak, done = 0.0, 0.0  # done: the fraction of the line covered
        per_step = (dist + turn * TOOL_REACH[self._tool]) / n  # how far any tool point moves per step
        while done < 1.0:
            skip = self._free_steps(per_step, math.ceil((1.0 - done) * n - 1e-9))
            if skip:
                done = min(1.0, done + skip / n)
                self._teleport(_lerp(start, goal, done), skip * self.dt)
                continue
            for _ in range(RECHECK_STEPS):  # near the work: the speed is clamped to the armed limit
                done = min(1.0, done + 1.0 / near)
                carrier.command(_lerp(start, goal, done))
                self._tick()
                force = self._sensor.force_norm()
                peak = max(peak, force)
                if force > force_limit:
                    carrier.command(carrier.pose())
                    return MotionResult(self.tool_pose(), True, peak)
                if done >= 1.0:
                    break
        return MotionResult(self.tool_pose(), False, peak)

    def _near_speed(self, start: Transform, goal: Transform) -> float:
        """Return the fastest a move may go near the work: the armed limit, and the impact-safe speed.

        The nut-runner's sleeve is compliant along the tool axis (2 kN/m over 15 mm of travel, its
        force never above the limit): only the part of a move across the axis meets the work
        rigidly, so only that part is held to the impact-safe speed. The fingers are rigid every way.
        """
        safe = self._monitor.safe_speed(self._body().carrier.impact)
        if is_spindle(self._tool):
            axis = frames.rotate(start[1], (0.0, 0.0, 1.0))
            step = [g - a for g, a in zip(goal[0], start[0], strict=True)]
            length = math.sqrt(sum(c * c for c in step))
            if length > 1e-9:
                along = sum(c * a for c, a in zip(step, axis, strict=True)) / length
                across = math.sqrt(max(0.0, 1.0 - along * along))
                safe = safe / across if across > 1e-6 else math.inf
        return min(self._monitor.limits.speed, safe)

    def _steps_for(self, dist: float, turn: float, speed: float, turn_speed: float = TURN_SPEED) -> int:
        return max(1, math.ceil(max(dist / max(speed, 1e-6), turn / turn_speed) / self.dt - 1e-9))

    def _free_steps(self, per_step: float, left: int) -> int:
        """How many steps of the move can be fast-forwarded: the tool stays clear of everything."""
        if self._touched or per_step <= 0.0:
            return left if not self._touched else 0
        clear = self._clearance() - CLEARANCE_MARGIN
        steps = min(left, int(clear / per_step)) if clear > 0 else 0
        return steps if steps >= MIN_SKIP or steps == left else 0

    def _clearance(self) -> float:
        """Distance from the mounted tool to the nearest other body (capped at ``CLEARANCE_QUERY``)."""
        body = self._body()
        (x, y, z), _ = body.carrier.pose()
        r = CLEARANCE_QUERY + TOOL_REACH[self._tool]
        mine = {body.body}
        if self._holding is not None:
            mine.add(self.world.fasteners[self._holding].body)
        best = CLEARANCE_QUERY
        around = self._p.getOverlappingObjects([x - r, y - r, z - r], [x + r, y + r, z + r]) or ()
        for other, link in set(around):
            if other in mine:
                continue
            for point in self._p.getClosestPoints(body.body, other, CLEARANCE_QUERY, linkIndexB=link):
                best = min(best, point[8])
        return best

    def _teleport(self, pose: Transform, seconds: float) -> None:
        body = self._body()
        body.carrier.teleport(pose)
        self._activation.forget(body.body)
        if isinstance(body, NutRunner):
            body.settle(body.spindle_state()[0] + body.velocity * seconds)
        else:
            body.settle()
        self._sensor.reset()
        if self._holding is not None:
            self.world.fasteners[self._holding].follow(pose)
        self._extra += seconds

    def wait(self, seconds: float) -> None:
        """Let ``seconds`` of sim time pass with the current commands held."""
        self.step(seconds)

    def step(self, seconds: float) -> None:
        """Advance physics by ``seconds`` (whole fixed steps) with the current commands held."""
        for _ in range(max(0, round(seconds / self.dt))):
            self._tick()

    def _tick(self) -> None:
        """One physics step: sleeve spring, thread holds, step, sensing, coupling, breakaway, freeing."""
        body = self._body()
        runner = body if isinstance(body, NutRunner) else None
        near = self._near(body.carrier.target[0])
        for f in near:
            f.hold()
            if runner is None:
                f.follow_thread()
        if self._steps % SLEEP_EVERY == 0 or self._activation.stale:
            self._sleep_idle(body, near)
        self._coupling.pre_step(self.dt)
        if runner is not None:
            runner.pre_step()
        body.carrier.pre_step()
        self._p.stepSimulation()
        self._steps += 1
        pose = body.carrier.pose()
        contacts = self._p.getContactPoints(bodyA=body.body)
        wrench, self._touched = contact_wrench(contacts, pose)
        if runner is not None and runner.axial_load:
            axis = frames.rotate(pose[1], (0.0, 0.0, 1.0))
            wrench[0:3] = [w + runner.axial_load * a for w, a in zip(wrench[0:3], axis, strict=True)]
            if self._coupling.fastener is not None:
                self._touched.add(self._coupling.fastener.body)
        self._sensor.update(wrench, pose)
        if runner is not None:
            self._drive_coupled(runner, near, pose)
        else:
            self._drive_gripped(contacts, pose, near)
        if self._holding is not None:
            self.world.fasteners[self._holding].follow(pose)
        fx, fy, fz = wrench[0], wrench[1], wrench[2]
        torque = runner.spindle_state()[2] if runner is not None else 0.0
        breach = self._monitor.observe(self.time(), math.sqrt(fx * fx + fy * fy + fz * fz),
                                       self.sleeve_force(), torque)
        if breach is not None and self.guarded and not self._stopping:
            self._protective_stop(breach, (fx, fy, fz))

    def _near(self, target: tuple[float, float, float]) -> list[ThreadedFastener]:
        """Threaded fasteners within ``NEAR`` of the tool target, from a cached shortlist.

        The shortlist holds the anchors within ``NEAR + SHORTLIST`` of where it was made; while the
        target stays within ``SHORTLIST`` of that place it holds every anchor within ``NEAR`` of the
        target (triangle inequality), so the answer is the full scan's at a fraction of its cost.
        """
        tx, ty, tz = target
        cx, cy, cz = self._shortlist_at
        if (tx - cx) ** 2 + (ty - cy) ** 2 + (tz - cz) ** 2 >= SHORTLIST * SHORTLIST:
            reach = (NEAR + SHORTLIST) ** 2
            self._shortlist = [(f, a) for f, a in self._anchors
                               if (a[0] - tx) ** 2 + (a[1] - ty) ** 2 + (a[2] - tz) ** 2 < reach]
            self._shortlist_at = target
        return [f for f, (x, y, z) in self._shortlist
                if (x - tx) ** 2 + (y - ty) ** 2 + (z - tz) ** 2 < NEAR * NEAR and f.mem.state in _THREADED]

    def _sleep_idle(self, body: NutRunner | Gripper, near: list[ThreadedFastener]) -> None:
        """Let everything the tool cannot be touching sleep; let the obstacles it may move meet heads."""
        for tool in self._tools:
            self._activation.set(tool.body, tool is body)
        for f in self._by_body.values():
            self._activation.set(f.body, f in near or f.mem.state in (ThreadState.TURNING, ThreadState.HELD))
        self._activation.stale = False
        reach = TOOL_REACH[self._tool] + OBSTACLE_REACH
        self._obstacle_pairs.check_near(body.carrier.target[0], reach, self.time())

    def _drive_coupled(self, runner: NutRunner, near: list[ThreadedFastener], pose: Transform) -> None:
        if not near and self._coupling.fastener is None:
            return
        coupled = self._coupling.update(runner, near, self._steps)
        if coupled is None:
            return
        if coupled.mem.state is ThreadState.FASTENED:
            coupled.load(runner.spindle_state()[2])
        elif coupled.check_free():  # state is FREE now, so the release keeps the pair filter off
            self._coupling.release()
            if self._holding is None:
                coupled.grab(pose)
                self._holding = coupled.spec.id

    def _drive_gripped(self, contacts: Any, pose: Transform, near: list[ThreadedFastener]) -> None:
        for f in near:
            if f.mem.state is ThreadState.FASTENED:
                touched = f.body in self._touched
                f.load_contact(axial_torque(contacts, f.body, f.frame) if touched else 0.0, self.dt)
        for b in self._touched:
            part = self._by_body.get(b)
            if part is None:
                continue
            if part.mem.state is ThreadState.TURNING:
                part.check_free()
            # a free nut is carried once the fingers hold it (also if it came free between grasps)
            if part.mem.state is ThreadState.FREE and self._holding is None and self.gripper().force > 1.0:
                part.grab(pose)
                self._holding = part.spec.id

    # -- sensors and effectors -----------------------------------------------------------------------
    def camera_frame(self, width: int = 320, height: int = 240) -> CameraFrame:
        """Capture a noisy RGB-D frame from the eye-in-hand camera."""
        return self._camera.capture(self._body().carrier.pose(), width, height, self.time(), False)

    def segmented_frame(self, width: int = 320, height: int = 240) -> CameraFrame:
        """Capture a noisy RGB-D frame with the body id of every pixel (``segmentation``)."""
        return self._camera.capture(self._body().carrier.pose(), width, height, self.time(), True)

    def camera_pose(self, tool: Pose) -> Pose:
        """Return the optical-frame pose the camera would have with the tool at ``tool``."""
        pos, orn = self._camera.pose((tool.position, tool.orientation))
        return Pose(pos, orn)

    def wrench(self) -> Wrench:
        """Return the filtered, noisy wrist wrench (tool frame)."""
        w = self._sensor.filtered
        return Wrench((float(w[0]), float(w[1]), float(w[2])), (float(w[3]), float(w[4]), float(w[5])))

    def joint_torques(self) -> tuple[float, ...]:
        """Return the carrier's joint efforts (N for slides, N·m for revolutes) with seeded noise."""
        states = self._p.getJointStates(self._body().body, self._body().carrier.joints)
        noise = self.world.streams.spindle.normal(0.0, self.world.scenario.noise.torque_std, len(states))
        return tuple(float(s[3] + n) for s, n in zip(states, noise, strict=True))

    def sleeve_force(self) -> float:
        """Return the sleeve's axial force k·x (0 with the gripper mounted)."""
        if not is_spindle(self._tool):
            return 0.0
        return self._runner.k * max(self._runner.sleeve_x(), 0.0)

    def set_spindle(self, velocity: float, torque_limit: float) -> None:
        """Drive the spindle at ``velocity`` rad/s with at most ``torque_limit`` N·m (and the armed limit)."""
        if self.guarded:
            torque_limit = min(torque_limit, self._monitor.limits.torque)
        self._runner.drive(velocity, torque_limit)

    def spindle(self) -> SpindleState:
        """Return the spindle's angle (rad, cumulative), velocity (rad/s) and noisy torque (N·m)."""
        angle, velocity, torque = self._runner.spindle_state()
        noise = float(self.world.streams.spindle.normal(0.0, self.world.scenario.noise.spindle_torque_std))
        return SpindleState(angle, velocity, torque + noise)

    def set_gripper(self, width: float, force: float) -> None:
        """Command the gripper fingers (no effect unless the gripper is mounted)."""
        self.world.gripper.command(width, force)

    def gripper(self) -> GripperState:
        """Return the gripper's measured opening and grip force."""
        width, force = self.world.gripper.reading()
        return GripperState(width, force)

    def part_present(self) -> bool:
        """Return whether the mounted tool carries a loose fastener (socket magnet or closed fingers)."""
        return self._holding is not None

    def deposit(self) -> bool:
        """Carry what the tool holds to the bin and back; return whether a part arrived in the bin."""
        here = self._body().carrier.pose()
        bin_pos = self.world.scenario.bin_position
        trip = 2 * (abs(SAFE_HEIGHT - here[0][2]) + _dist(here[0], bin_pos)) / FREE_SPEED
        self._extra += trip
        if self._holding is None:
            return False
        count = sum(f.mem.state is ThreadState.IN_BIN for f in self.world.fasteners.values())
        self.world.fasteners[self._holding].drop_in_bin((bin_pos[0], bin_pos[1], bin_pos[2] + 0.005 * count))
        self._holding = None
        return True

    # -- look-ahead (SimControl) ---------------------------------------------------------------------
    @contextmanager
    def snapshot(self) -> Iterator[None]:
        """Save the world; restore it (physics and Python-side state) on exit."""
        state = self._p.saveState()
        memo = self._memento()
        try:
            yield
        finally:
            self._p.restoreState(state)
            self._p.removeState(state)
            self._activation.forget()
            self._restore(memo)
            self._obstacle_pairs.check_all()

    def _memento(self) -> dict[str, Any]:
        w = self.world
        return {
            "clock": (self._steps, self._extra, self._tool, self._runner, self._holding, set(self._touched),
                      self._coupling.fastener, self._coupling.spindle_hold),
            "threads": {k: replace(f.mem) for k, f in w.fasteners.items()},
            "sensor": self._sensor.state(),
            "monitor": self._monitor.state(),
            "rngs": [g.bit_generator.state for g in w.streams.all()],
            "runners": {(t, k): (r.velocity, r.torque_limit, r.carrier.target)
                        for t, sockets in w.rack.items() for k, r in sockets.items()},
            "gripper": (w.gripper.width_cmd, w.gripper.force_cmd, w.gripper.carrier.target),
        }

    def _restore(self, memo: dict[str, Any]) -> None:
        w = self.world
        (self._steps, self._extra, self._tool, self._runner, self._holding, self._touched, coupled,
         hold) = memo["clock"]
        self._coupling.release()
        if coupled is not None:
            self._coupling.couple(self._runner, coupled, centre=False)
            self._coupling.spindle_hold = hold
        for key, mem in memo["threads"].items():
            w.fasteners[key].mem = mem
            w.fasteners[key].apply_memory()
        self._sensor.restore(memo["sensor"])
        self._monitor.restore(memo["monitor"])
        self._apply_drives()
        for gen, st in zip(w.streams.all(), memo["rngs"], strict=True):
            gen.bit_generator.state = st
        for (tool, key), (vel, lim, target) in memo["runners"].items():
            w.rack[tool][key].drive(vel, lim)
            w.rack[tool][key].carrier.command(target)
        width, force, target = memo["gripper"]
        w.gripper.command(width, force)
        w.gripper.carrier.command(target)

    # -- ground truth and lifetime (SimControl, not RobotBackend) --------------------------------------
    def truth(self) -> WorldTruth:
        """Return the ground truth of the world, for tests and benchmarks only."""
        coupled = self._coupling.fastener
        return world_truth(self.world, self.time(), self._tool, self.tool_pose(), self._runner.size.name,
                           self._holding, None if coupled is None else coupled.spec.id)

    def socket_coupled(self, fastener_id: str) -> bool:
        """Return whether the socket is locked onto ``fastener_id``'s head (ground truth, benchmarks only)."""
        coupled = self._coupling.fastener
        return coupled is not None and coupled.spec.id == fastener_id

    def state_hash(self) -> str:
        """Hash every body's pose and joint state and the thread states (determinism tests)."""
        return state_hash(self.world, self._steps, self._extra, self._sensor.filtered.tolist())

    def close(self) -> None:
        """Disconnect the physics client."""
        self._p.disconnect()


if TYPE_CHECKING:  # mypy checks that the sim implements both protocols

    def _implements(backend: PyBulletBackend) -> tuple[RobotBackend, SimControl]:
        return backend, backend


def _dist(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b, strict=True)))


def _unit(q: tuple[float, ...]) -> frames.Quat:
    n = math.sqrt(sum(c * c for c in q)) or 1.0
    return (q[0] / n, q[1] / n, q[2] / n, q[3] / n)


def _lerp(a: Transform, b: Transform, t: float) -> Transform:
    (ax, ay, az), (bx, by, bz) = a[0], b[0]
    orientation = a[1] if a[1] == b[1] else frames.slerp(a[1], b[1], t)
    return ((ax + t * (bx - ax), ay + t * (by - ay), az + t * (bz - az)), orientation)
