"""The robot's bodies: a Pioneer 2-DX differential-drive base and the Bandit torso on it.

Pioneer 2-DX (MobileRobots/ActivMedia; seed §1.2, §10.1.2): footprint 0.44 m long x 0.38 m wide
(Player/Stage ``pioneer2dx`` model: ``size [0.44 0.38 0.22]``, centre of rotation 0.04 m behind the
centre of area, 23 kg with payload); hardware limits about 1.2-1.6 m/s and 300 deg/s. The software
limits chosen here are conservative for a home shared with an older adult: 0.6 m/s, 1.5 rad/s
(86 deg/s), 0.6 m/s^2 and 3 rad/s^2 — the same order as ROS navigation defaults for the Pioneer
(``velocity_bounds``/``acceleration_bounds`` of the Stage model are 1 m/s and 0.5 m/s^2).

Driving follows the pymunk tank example (STYLE R18): a KINEMATIC control body carries the
commanded velocity, and a PivotJoint + GearJoint with ``max_force`` drag the dynamic base after it,
so walls and furniture stop the robot instead of being driven through. Set the command with
``Pioneer.command(v, w)``; never write the base body's position.

Bandit (seed §3.1, ch. 4): per arm a planar shoulder and elbow (degrees, convention of
``bus_schemas.perception``) and a 1-DOF gripper (0 closed .. 1 open); neck pan/tilt (degrees),
eyebrows (-1 frown .. 1 raised) and mouth (0 closed .. 1 open). Every joint moves toward its target
at a limited speed, so a demonstrated gesture takes real time.
"""
from __future__ import annotations

import math
import random
from dataclasses import dataclass, field

import pymunk

from world2d.frames import wrap_angle
from world2d.physics import CT_ROBOT, robot_filter

@dataclass(frozen=True)
class PioneerSpec:
    length_m: float = 0.44
    width_m: float = 0.38
    axle_offset_m: float = 0.04  # centre of area ahead of the centre of rotation
    mass_kg: float = 23.0
    wheel_base_m: float = 0.33  # distance between the drive wheels (estimate from the chassis)
    max_v_mps: float = 0.6  # software limit; hardware about 1.2-1.6 m/s
    max_w_radps: float = 1.5  # software limit; hardware about 300 deg/s
    max_accel_mps2: float = 0.6
    max_alpha_radps2: float = 3.0
    drive_force_n: float = 2000.0  # PivotJoint max_force: how hard the wheels can push
    turn_torque_nm: float = 500.0  # GearJoint max_force
    odom_noise: float = 0.0  # m per sqrt(m): wheel travel error std = odom_noise * sqrt(travel)

    def footprint(self) -> list[tuple[float, float]]:
        """Base outline in the robot frame: a box with chamfered front corners."""
        f = self.length_m / 2 + self.axle_offset_m
        b = -self.length_m / 2 + self.axle_offset_m
        h = self.width_m / 2
        c = 0.06
        return [(b, -h), (f - c, -h), (f, -h + c), (f, h - c), (f - c, h), (b, h)]

    @property
    def radius_m(self) -> float:
        """Radius of the circle around the centre of rotation that covers the footprint."""
        return max(math.hypot(x, y) for x, y in self.footprint())

class Pioneer:
    """The differential-drive base in a pymunk space, with wheel odometry."""

    def __init__(self, space: pymunk.Space, pose: tuple[float, float, float], spec: PioneerSpec,
                 rng: random.Random):
        self.spec = spec
        self._rng = rng
        # explicit mass and moment keep the centre of gravity on the axle (body origin), so the
        # base turns about its centre of rotation like the real differential drive
        self.body = pymunk.Body(spec.mass_kg, pymunk.moment_for_poly(spec.mass_kg, spec.footprint()))
        self.body.position = pose[:2]
        self.body.angle = pose[2]
        self.shape = pymunk.Poly(self.body, spec.footprint())
        self.shape.friction = 0.7
        self.shape.collision_type = CT_ROBOT
        self.shape.filter = robot_filter()
        self.control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.control.position = pose[:2]
        self.control.angle = pose[2]
        pivot = pymunk.PivotJoint(self.control, self.body, (0, 0), (0, 0))
        pivot.max_bias = 0
        pivot.max_force = spec.drive_force_n
        gear = pymunk.GearJoint(self.control, self.body, 0.0, 1.0)
        gear.max_bias = 0
        gear.max_force = spec.turn_torque_nm
        space.add(self.body, self.shape, self.control, pivot, gear)
        self.cmd_v = 0.0
        self.cmd_w = 0.0
        self.v = 0.0  # rate-limited velocity actually sent to the control body
        self.w = 0.0
        self.odom = [float(pose[0]), float(pose[1]), float(pose[2])]
        self.distance_m = 0.0
        self._before = (float(pose[0]), float(pose[1]), float(pose[2]))

    @property
    def pose(self) -> tuple[float, float, float]:
        p = self.body.position
        return (p.x, p.y, wrap_angle(self.body.angle))

    def command(self, v: float, w: float) -> None:
        """Target forward speed [m/s] and turn rate [rad/s], clipped to the software limits."""
        if not (math.isfinite(v) and math.isfinite(w)):
            raise ValueError(f"velocity command must be finite, got v={v}, w={w}")
        s = self.spec
        self.cmd_v = max(-s.max_v_mps, min(s.max_v_mps, v))
        self.cmd_w = max(-s.max_w_radps, min(s.max_w_radps, w))

    def pre_step(self, h: float) -> None:
        """Ramp toward the command under the acceleration limits and drive the control body."""
        s = self.spec
        mv, mw = self.measured_velocity()
        if abs(mv - self.v) > 0.05:  # stalled against an obstacle: wheels restart from what they do
            self.v = mv
        if abs(mw - self.w) > 0.1:
            self.w = mw
        dv = s.max_accel_mps2 * h
        da = s.max_alpha_radps2 * h
        self.v += max(-dv, min(dv, self.cmd_v - self.v))
        self.w += max(-da, min(da, self.cmd_w - self.w))
        mid = self.body.angle + self.w * h / 2  # chord direction of this step's arc
        self.control.velocity = (self.v * math.cos(mid), self.v * math.sin(mid))
        self.control.angular_velocity = self.w
        p = self.body.position
        self._before = (p.x, p.y, self.body.angle)

    def post_step(self, h: float) -> None:
        """Integrate wheel odometry from this sub-step's wheel travel (plus wheel noise).

        Without noise odometry differs from the truth only by the base's physical side slip.
        """
        x0, y0, a0 = self._before
        p = self.body.position
        dth_true = self.body.angle - a0
        mid = a0 + dth_true / 2
        ds_true = (p.x - x0) * math.cos(mid) + (p.y - y0) * math.sin(mid)
        half = self.spec.wheel_base_m / 2
        dl = ds_true - dth_true * half
        dr = ds_true + dth_true * half
        k = self.spec.odom_noise
        if k > 0:  # random walk in travelled distance: independent of the sub-step length
            dl += self._rng.gauss(0.0, k * math.sqrt(abs(dl)))
            dr += self._rng.gauss(0.0, k * math.sqrt(abs(dr)))
        ds = (dl + dr) / 2
        dth = (dr - dl) / self.spec.wheel_base_m
        th = self.odom[2] + dth / 2
        self.odom[0] += ds * math.cos(th)
        self.odom[1] += ds * math.sin(th)
        self.odom[2] = wrap_angle(self.odom[2] + dth)
        self.distance_m += abs(ds)

    def measured_velocity(self) -> tuple[float, float]:
        rv = self.body.rotation_vector
        vel = self.body.velocity
        return (vel.x * rv.x + vel.y * rv.y, self.body.angular_velocity)

    def teleport(self, space: pymunk.Space, pose: tuple[float, float, float]) -> None:
        """Place the robot (e.g. ``--start``); resets velocity, not the odometry origin."""
        for b in (self.body, self.control):
            b.position = pose[:2]
            b.angle = pose[2]
            b.velocity = (0, 0)
            b.angular_velocity = 0
        self.v = self.w = self.cmd_v = self.cmd_w = 0.0
        space.reindex_shapes_for_body(self.body)
        self.odom = [float(pose[0]), float(pose[1]), float(pose[2])]

# ---------------------------------------------------------------- Bandit torso

@dataclass(frozen=True)
class JointSpec:
    lo: float
    hi: float
    speed: float  # units per second
    home: float

BANDIT_JOINTS: dict[str, JointSpec] = {
    "left_shoulder": JointSpec(0.0, 180.0, 90.0, 0.0),  # deg, 0 down at the side, 180 up
    "left_elbow": JointSpec(0.0, 135.0, 120.0, 0.0),  # deg, 0 straight, +90 bent inward
    "right_shoulder": JointSpec(0.0, 180.0, 90.0, 0.0),
    "right_elbow": JointSpec(0.0, 135.0, 120.0, 0.0),
    "left_gripper": JointSpec(0.0, 1.0, 1.0, 1.0),  # 0 closed .. 1 open, full travel in 1 s
    "right_gripper": JointSpec(0.0, 1.0, 1.0, 1.0),
    "neck_pan": JointSpec(-90.0, 90.0, 120.0, 0.0),  # deg, + to the robot's left
    "neck_tilt": JointSpec(-45.0, 45.0, 90.0, 0.0),  # deg, + up
    "eyebrows": JointSpec(-1.0, 1.0, 4.0, 0.0),  # -1 frown .. 1 raised
    "mouth": JointSpec(0.0, 1.0, 12.0, 0.0),  # 0 closed .. 1 open (fast enough for lip sync)
}

@dataclass
class BanditTorso:
    """Joint positions that chase their targets at each joint's speed limit."""

    specs: dict[str, JointSpec] = field(default_factory=lambda: dict(BANDIT_JOINTS))
    position: dict[str, float] = field(default_factory=dict)
    target: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name, s in self.specs.items():
            self.position.setdefault(name, s.home)
            self.target.setdefault(name, s.home)

    def set_targets(self, targets: dict[str, float]) -> None:
        """New joint targets, clipped to each joint's range; unknown joint names raise KeyError."""
        for name, value in targets.items():
            if name not in self.specs:
                raise KeyError(f"unknown Bandit joint {name!r} (known: {sorted(self.specs)})")
            if not math.isfinite(value):
                raise ValueError(f"joint {name!r} target must be finite, got {value}")
            s = self.specs[name]
            self.target[name] = max(s.lo, min(s.hi, float(value)))

    def step(self, h: float) -> None:
        for name, s in self.specs.items():
            err = self.target[name] - self.position[name]
            if err:
                lim = s.speed * h
                self.position[name] += max(-lim, min(lim, err))

    def at_target(self, names: list[str] | None = None, tol: float = 1e-6) -> bool:
        return all(abs(self.target[n] - self.position[n]) <= tol for n in (names or self.specs))

