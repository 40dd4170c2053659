"""Build the MuJoCo world (room + attached Stretch base) and its occupancy grid from one layout."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from fdd.config.sim import SimConfig
from fdd.paths import robot_asset
from fdd.sim.layout import Box, RoomLayout, make_layout
from fdd.sim.occupancy import OccupancyGrid, rasterize

ROBOT_PREFIX = "robot/"
WORLD_GROUP = 0  # walls and obstacles
ROBOT_GROUP = 1  # the robot description's geoms
FLOOR_GROUP = 2

_WALL_RGBA = (0.85, 0.82, 0.75, 1.0)
_OBSTACLE_RGBA = (0.55, 0.35, 0.2, 1.0)
_CLUTTER_RGBA = (0.3, 0.45, 0.6, 1.0)
PARKED = (0.0, 0.0, -100.0)  # where an absent person waits: below the floor, out of every ray


def _yaw_quat(yaw: float) -> list[float]:
    return [float(np.cos(yaw / 2)), 0.0, 0.0, float(np.sin(yaw / 2))]


def build_spec(cfg: SimConfig, layout: RoomLayout) -> mujoco.MjSpec:
    """The room of ``layout`` with the robot MJCF attached under the prefix ``robot/``."""
    spec = mujoco.MjSpec()
    spec.modelname = "fdd_room"
    spec.option.timestep = cfg.physics.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    world = spec.worldbody
    xmin, ymin, xmax, ymax = layout.bounds
    world.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[(xmax - xmin) / 2 + 1, (ymax - ymin) / 2 + 1, 0.1],
        group=FLOOR_GROUP,
        rgba=[0.6, 0.6, 0.62, 1.0],
    )
    world.add_light(pos=[0, 0, 4], dir=[0, 0, -1])
    for i, wall in enumerate(layout.walls):
        _add_shape(world, f"wall_{i}", wall, _WALL_RGBA)
    for i, shape in enumerate(layout.obstacles):
        _add_shape(world, f"obstacle_{i}", shape, _OBSTACLE_RGBA)
    for i, shape in enumerate(layout.clutter):
        _add_shape(world, f"clutter_{i}", shape, _CLUTTER_RGBA)
    robot = mujoco.MjSpec.from_file(str(robot_asset(cfg.robot.mjcf)))
    if cfg.robot.payload is not None:  # inside the chassis: no contact, never seen by the LiDAR
        robot.body("base_link").add_geom(
            name="payload",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.05, 0.05, 0.02],
            pos=list(cfg.robot.payload.pos),
            mass=cfg.robot.payload.mass,
            contype=0,
            conaffinity=0,
            group=ROBOT_GROUP,
        )
    spec.attach(robot, prefix=ROBOT_PREFIX, frame=world.add_frame())
    return spec


def build_ray_spec(
    layout: RoomLayout, people: int = 0, person_radius: float = 0.2
) -> mujoco.MjSpec:
    """Walls, obstacles, clutter and ``people`` walkers: the scene the LiDAR casts into.

    ``mj_multiRay`` pays for every geom in its model, even those its group filter drops, so
    the robot and floor are left out; each wall is the plane of its inner face, facing into
    the room (a ray-plane test is cheaper than a ray-box test, and from inside the room the
    two give the same distance). Each person is a cylinder on a mocap body, parked out of
    sight until a run places it.
    """
    spec = mujoco.MjSpec()
    spec.modelname = "fdd_room_rays"
    for i, wall in enumerate(layout.walls):
        normal = -np.sign(wall.center) * (np.abs(wall.center) > 0)
        face = np.asarray(wall.center) + normal * np.asarray(wall.half)
        quat = np.zeros(4)
        mujoco.mju_quatZ2Vec(quat, np.array([normal[0], normal[1], 0.0]))
        spec.worldbody.add_geom(
            name=f"wall_{i}",
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[wall.half[0] + wall.half[1], wall.half[0] + wall.half[1], 0.1],
            pos=[float(face[0]), float(face[1]), wall.height / 2],
            quat=quat.tolist(),
        )
    for i, shape in enumerate(layout.obstacles):
        _add_shape(spec.worldbody, f"obstacle_{i}", shape, _OBSTACLE_RGBA)
    for i, shape in enumerate(layout.clutter):
        _add_shape(spec.worldbody, f"clutter_{i}", shape, _CLUTTER_RGBA)
    for i in range(people):
        body = spec.worldbody.add_body(name=f"person_{i}", mocap=True, pos=list(PARKED))
        body.add_geom(
            name=f"person_{i}", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[person_radius, 0.9, 0.0], pos=[0.0, 0.0, 0.9], group=WORLD_GROUP,
        )  # fmt: skip
    return spec


def _add_shape(world: mujoco.MjsBody, name: str, shape, rgba) -> None:
    if isinstance(shape, Box):
        world.add_geom(
            name=name,
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[shape.half[0], shape.half[1], shape.height / 2],
            pos=[shape.center[0], shape.center[1], shape.height / 2],
            quat=_yaw_quat(shape.yaw),
            group=WORLD_GROUP,
            rgba=list(rgba),
        )
    else:
        world.add_geom(
            name=name,
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[shape.radius, shape.height / 2, 0.0],
            pos=[shape.center[0], shape.center[1], shape.height / 2],
            group=WORLD_GROUP,
            rgba=list(rgba),
        )


@dataclass(frozen=True, eq=False)
class World:
    """A compiled model, its ray-casting scene, and the layout and grid they were built from."""

    config: SimConfig
    layout: RoomLayout
    grid: OccupancyGrid  # walls and obstacles: clutter and people are not in the map
    model: mujoco.MjModel
    ray_model: mujoco.MjModel  # what the LiDAR sees, in the same world frame
    surfaces: np.ndarray  # (ray_model.ngeom, 3): reflectivity, specular, lobe of each geom


def surface_table(cfg: SimConfig, layout: RoomLayout, people: int) -> np.ndarray:
    """The material of each ray-model geom, in its order (walls, obstacles, clutter, people)."""
    mats = cfg.room.materials
    names = [s.material for s in (*layout.walls, *layout.obstacles, *layout.clutter)]
    if people:
        names += [cfg.room.people.material] * people
    return np.array([[mats[n].reflectivity, mats[n].specular, mats[n].lobe] for n in names])


def make_world(cfg: SimConfig, layout_seed: int | None = None) -> World:
    """Compile the world; ``layout_seed`` overrides ``room.layout_seed`` for this world."""
    layout = make_layout(cfg.room, layout_seed)
    model = build_spec(cfg, layout).compile()
    people = cfg.room.people
    n_people = people.count[1] if people else 0
    radius = people.radius if people else 0.2
    ray_model = build_ray_spec(layout, n_people, radius).compile()
    grid = rasterize(layout, cfg.map.resolution)
    return World(cfg, layout, grid, model, ray_model, surface_table(cfg, layout, n_people))
