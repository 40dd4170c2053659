"""The Stretch base as a robot: handles into the model, diff-drive commands, encoders, odometry.

This module answers "what is the state"; deciding what to command is the caller's job.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import mujoco
import numpy as np

from fdd.paths import robot_asset
from fdd.se2 import quaternion_yaw
from fdd.sim.world import ROBOT_PREFIX, WORLD_GROUP


@dataclass(frozen=True)
class RobotHandles:
    """Indices into MjModel/MjData arrays, looked up once by name."""

    base_body: int
    free_qpos: int  # first of 7 qpos (x y z qw qx qy qz)
    free_qvel: int  # first of 6 qvel
    wheel_qpos: np.ndarray  # (2,) left, right
    wheel_qvel: np.ndarray  # (2,)
    actuators: np.ndarray  # (2,) left, right velocity actuators, ctrl in rad/s
    lidar_site: int
    imu_site: int
    acc_adr: int  # sensordata slice start of the accelerometer (3 values)
    gyro_adr: int
    geoms: np.ndarray  # every robot geom id
    hits_world: np.ndarray  # (ngeom, ngeom) bool: a contact between the pair is a collision
    wheel_radius: float  # m, from the wheel geoms
    wheel_separation: float  # m, between the wheel centres

    @classmethod
    def from_model(cls, m: mujoco.MjModel, prefix: str = ROBOT_PREFIX) -> RobotHandles:
        def jnt(name: str) -> mujoco._structs._MjModelJointViews:
            return m.joint(prefix + name)

        base = m.body(prefix + "base_link").id
        wheels = [jnt("left_wheel"), jnt("right_wheel")]
        wheel_geoms = [m.geom(prefix + "left_wheel"), m.geom(prefix + "right_wheel")]
        radius = float(wheel_geoms[0].size[0])
        if not np.isclose(radius, wheel_geoms[1].size[0]):
            raise ValueError("left and right wheel radii differ in the robot MJCF")
        y = [m.body(prefix + n).pos[1] for n in ("left_wheel", "right_wheel")]
        robot_geoms = np.flatnonzero(np.isin(m.geom_bodyid, _subtree(m, base)))
        return cls(
            base_body=base,
            free_qpos=int(jnt("base_free").qposadr[0]),
            free_qvel=int(jnt("base_free").dofadr[0]),
            wheel_qpos=np.array([int(w.qposadr[0]) for w in wheels]),
            wheel_qvel=np.array([int(w.dofadr[0]) for w in wheels]),
            actuators=np.array(
                [m.actuator(prefix + "left_wheel").id, m.actuator(prefix + "right_wheel").id]
            ),
            lidar_site=m.site(prefix + "laser").id,
            imu_site=m.site(prefix + "imu").id,
            acc_adr=int(m.sensor(prefix + "imu_acc").adr[0]),
            gyro_adr=int(m.sensor(prefix + "imu_gyro").adr[0]),
            geoms=robot_geoms,
            hits_world=_collision_pairs(m, robot_geoms),
            wheel_radius=radius,
            wheel_separation=float(abs(y[0] - y[1])),
        )


def _collision_pairs(m: mujoco.MjModel, robot_geoms: np.ndarray) -> np.ndarray:
    robot = np.isin(np.arange(m.ngeom), robot_geoms)
    world = (m.geom_group == WORLD_GROUP) & ~robot
    return (robot[:, None] & world[None, :]) | (world[:, None] & robot[None, :])


def _subtree(m: mujoco.MjModel, root: int) -> np.ndarray:
    ids = np.arange(m.nbody)
    inside = ids == root
    for b in ids[1:]:  # parents always precede children in MuJoCo's body order
        inside[b] |= inside[m.body_parentid[b]]
    return ids[inside]


def yaw_from_quat(q: np.ndarray) -> float:
    """Yaw (rad) of a MuJoCo quaternion (w, x, y, z)."""
    return float(quaternion_yaw(*q))


def laser_pose(m: mujoco.MjModel, h: RobotHandles) -> tuple[float, float, float]:
    """Pose (x m, y m, yaw rad) of the LiDAR frame in base_link, from the robot description."""
    return _site_pose(m, h.lidar_site)


@functools.lru_cache(maxsize=8)
def site_mount(mjcf: str, site: str) -> tuple[float, float, float, float]:
    """(x, y, z m, yaw rad) of a sensor site in base_link, from the robot description file
    alone, without a room: what a reader of a run file needs (its metadata names the
    description, not the mounts)."""
    m = mujoco.MjModel.from_xml_path(str(robot_asset(mjcf)))
    k = m.site(site).id
    x, y, z = m.site_pos[k]
    return float(x), float(y), float(z), yaw_from_quat(m.site_quat[k])


def body_returns(mjcf: str, angles: np.ndarray) -> np.ndarray:
    """Per laser-frame beam angle (rad), the range (m) at which the laser sees the robot's own
    body (Stretch's mast), NaN where it sees none: what the raw scan holds in the sector a
    laser filter removes. Cast against each geom of the description at its rest pose, but
    the ones the laser sits inside (its own housing)."""
    m = mujoco.MjModel.from_xml_path(str(robot_asset(mjcf)))
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    k = m.site("laser").id
    origin, rot = d.site_xpos[k].copy(), d.site_xmat[k].reshape(3, 3)
    out = np.full(len(angles), np.nan)
    for g in range(m.ngeom):
        pos, mat, size = d.geom_xpos[g], d.geom_xmat[g], m.geom_size[g]
        inside = mujoco.mju_rayGeom(pos, mat, size, origin, rot[:, 2], m.geom_type[g]) >= 0 and (
            mujoco.mju_rayGeom(pos, mat, size, origin, -rot[:, 2], m.geom_type[g]) >= 0
        )  # a vertical line through the laser meets its housing both ways
        if inside or m.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE:
            continue
        for i, a in enumerate(angles):
            ray = rot @ np.array([np.cos(a), np.sin(a), 0.0])
            r = mujoco.mju_rayGeom(pos, mat, size, origin, ray, m.geom_type[g])
            if r >= 0 and not r >= out[i]:  # nearer than what the beam met so far (or NaN)
                out[i] = r
    return out


def mounted_laser(mjcf: str) -> tuple[float, float, float]:
    """``laser_pose`` from the robot description file alone (``site_mount``)."""
    x, y, _, yaw = site_mount(mjcf, "laser")
    return x, y, yaw


def _site_pose(m: mujoco.MjModel, site: int) -> tuple[float, float, float]:
    x, y, _ = m.site_pos[site]
    return float(x), float(y), yaw_from_quat(m.site_quat[site])


def ground_truth_pose(d: mujoco.MjData, h: RobotHandles) -> np.ndarray:
    """Simulator pose (x m, y m, yaw rad) of base_link in the world frame."""
    q = d.qpos[h.free_qpos : h.free_qpos + 7]
    return np.array([q[0], q[1], yaw_from_quat(q[3:7])])


def tilt(d: mujoco.MjData, h: RobotHandles) -> float:
    """Angle (rad) between base_link's z axis and the world's vertical."""
    zz = d.xmat[h.base_body][8]
    return float(np.arccos(np.clip(zz, -1.0, 1.0)))


def touches_world(d: mujoco.MjData, h: RobotHandles) -> bool:
    """Whether any robot geom is in contact with a wall or obstacle (a collision)."""
    if d.ncon == 0:
        return False
    pairs = d.contact.geom[: d.ncon]
    return bool(h.hits_world[pairs[:, 0], pairs[:, 1]].any())


def place_robot(m: mujoco.MjModel, d: mujoco.MjData, h: RobotHandles, pose) -> None:
    """Put the base at rest on the floor at ``pose`` (x, y, yaw) and refresh derived state."""
    x, y, yaw = pose
    a = h.free_qpos
    d.qpos[a : a + 7] = [x, y, 0.0, np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]
    d.qvel[h.free_qvel : h.free_qvel + 6] = 0.0
    d.qvel[h.wheel_qvel] = 0.0
    d.ctrl[h.actuators] = 0.0
    mujoco.mj_forward(m, d)


class DiffDrive:
    """Body command (v, w) to wheel-rate targets, within Stretch's per-wheel limits.

    ``wheel_radius`` is the one the robot assumes (default: the description's); with a wheel
    radius error the wheels then turn at the assumed rate and cover their own distance.

    A wheel speed above ``max_wheel_speed`` scales both wheels down together, which keeps the
    commanded curvature; each wheel's speed then ramps toward its target at no more than
    ``max_wheel_accel``, as the base's motion profile does.
    """

    def __init__(
        self,
        h: RobotHandles,
        max_wheel_speed: float,
        max_wheel_accel: float,
        wheel_radius: float | None = None,
    ):
        self._h = h
        self._radius = h.wheel_radius if wheel_radius is None else wheel_radius
        self._half_track = h.wheel_separation / 2
        self._vmax = max_wheel_speed
        self._amax = max_wheel_accel
        self._left, self._right = (int(a) for a in h.actuators)
        self.reset()

    def reset(self) -> None:
        """Stop: zero targets and ramp state."""
        self.target = (0.0, 0.0)  # m/s, left and right wheel surface speed
        self.current = (0.0, 0.0)  # m/s, the ramped speed sent to the actuators

    def command(self, v: float, w: float) -> np.ndarray:
        """Set the target from body speed v (m/s) and yaw rate w (rad/s); return it (m/s)."""
        left, right = v - w * self._half_track, v + w * self._half_track
        peak = max(abs(left), abs(right))
        scale = self._vmax / peak if peak > self._vmax else 1.0
        self.target = (left * scale, right * scale)
        return np.array(self.target)

    def apply(self, d: mujoco.MjData, dt: float) -> None:
        """Ramp toward the target over ``dt`` s and write wheel rates (rad/s) to ``d.ctrl``."""
        step = self._amax * dt
        (cl, cr), (tl, tr) = self.current, self.target
        self.current = (cl + min(max(tl - cl, -step), step), cr + min(max(tr - cr, -step), step))
        r = self._radius
        d.ctrl[self._left] = self.current[0] / r
        d.ctrl[self._right] = self.current[1] / r


@dataclass(frozen=True)
class OdometryErrors:
    """What the odometry gets wrong in one run (UMBmark's systematic terms, ticks, slip).

    ``left`` and ``right`` scale each wheel's distance, ``base`` is the wheelbase the
    odometry assumes over the true one; ``tick`` (rad) quantises the wheel angles; ``slip``
    is the relative noise of a wheel's increment at ``max_speed`` (m/s), growing with speed.
    """

    left: float = 1.0
    right: float = 1.0
    base: float = 1.0
    tick: float = 0.0
    slip: float = 0.0
    max_speed: float = 1.0

    @classmethod
    def draw(cls, cfg, max_speed: float, rng: np.random.Generator) -> OdometryErrors:
        """A run's errors from ``OdometryConfig`` ``cfg``: E_d = D_R / D_L and E_b (true over
        assumed wheelbase) drawn about 1, the mean wheel diameter kept (Borenstein & Feng)."""
        e_d = 1.0 + (float(rng.normal(0.0, cfg.wheel_ratio_std)) if cfg.wheel_ratio_std else 0.0)
        e_b = 1.0 + (
            float(rng.normal(0.0, cfg.wheelbase_ratio_std)) if cfg.wheelbase_ratio_std else 0.0
        )
        tick = 2 * math.pi / cfg.encoder_counts if cfg.encoder_counts else 0.0
        return cls(2 / (e_d + 1), 2 / (1 / e_d + 1), 1 / e_b, tick, cfg.slip_std, max_speed)


class WheelOdometry:
    """odom -> base_link integrated from wheel encoder increments, as a diff-drive controller does.

    The odom frame is the pose at ``reset``; arcs are integrated exactly. ``errors`` (with a
    generator for the slip) make it a real robot's odometry; without them it is exact but for
    MuJoCo's own contact slip.
    """

    def __init__(
        self,
        wheel_radius: float,
        wheel_separation: float,
        errors: OdometryErrors | None = None,
        rng: np.random.Generator | None = None,
    ):
        self._r = wheel_radius
        self._b = wheel_separation
        self.errors = errors or OdometryErrors()
        self._rng = rng
        self.pose = np.zeros(3)  # x m, y m, yaw rad in the odom frame (yaw unwrapped)
        self.velocity = np.zeros(2)  # v m/s, w rad/s over the last increment
        self._last: tuple[float, float] | None = None

    def reset(self, wheel_angles: np.ndarray) -> None:
        self.pose = np.zeros(3)
        self.velocity = np.zeros(2)
        left, right = float(wheel_angles[0]), float(wheel_angles[1])
        if self.errors.tick:
            t = self.errors.tick
            left, right = round(left / t) * t, round(right / t) * t
        self._last = (left, right)

    def update(self, wheel_angles: np.ndarray, dt: float) -> np.ndarray:
        """Integrate encoder angles (rad, left and right) read ``dt`` s after the last ones."""
        if self._last is None:
            raise RuntimeError("WheelOdometry.update called before reset")
        e = self.errors
        left, right = float(wheel_angles[0]), float(wheel_angles[1])
        if e.tick:
            left, right = round(left / e.tick) * e.tick, round(right / e.tick) * e.tick
        dl = (left - self._last[0]) * self._r * e.left
        dr = (right - self._last[1]) * self._r * e.right
        self._last = (left, right)
        if e.slip:
            n = self._rng.normal(0.0, e.slip, 2) / e.max_speed / dt
            dl, dr = dl * (1 + n[0] * abs(dl)), dr * (1 + n[1] * abs(dr))
        ds = (dl + dr) / 2
        dth = (dr - dl) / (self._b * e.base)
        x, y, th = self.pose
        if abs(dth) > 1e-9:
            rho = ds / dth
            x += rho * (math.sin(th + dth) - math.sin(th))
            y -= rho * (math.cos(th + dth) - math.cos(th))
        else:
            x += ds * math.cos(th + dth / 2)
            y += ds * math.sin(th + dth / 2)
        self.pose = np.array([x, y, th + dth])
        self.velocity = np.array([ds / dt, dth / dt])
        return self.pose
