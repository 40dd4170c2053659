"""The simulation config (``configs/sim.yaml``): room, robot, LiDAR, IMU, AMCL, navigator."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, model_validator

from fdd.config.load import load_model
from fdd.params import NonNegativeFloat, PositiveFloat, Strict
from fdd.timing import substeps


class PhysicsConfig(Strict):
    timestep: Annotated[float, Field(gt=0, le=0.02)]


class RatesConfig(Strict):
    encoder_hz: PositiveFloat
    control_hz: PositiveFloat
    lidar_hz: PositiveFloat


class RobotConfig(Strict):
    mjcf: str
    max_wheel_speed: PositiveFloat
    max_wheel_accel: PositiveFloat


class BoxObstacle(Strict):
    shape: Literal["box"]
    size: tuple[PositiveFloat, PositiveFloat]
    pos: tuple[float, float]
    yaw: float = 0.0


class CylinderObstacle(Strict):
    shape: Literal["cylinder"]
    radius: PositiveFloat
    pos: tuple[float, float]


Obstacle = Annotated[BoxObstacle | CylinderObstacle, Field(discriminator="shape")]


class RandomLayoutConfig(Strict):
    clearance: NonNegativeFloat
    start_clearance: NonNegativeFloat
    max_tries: Annotated[int, Field(ge=1)]


class RoomConfig(Strict):
    size: tuple[PositiveFloat, PositiveFloat]
    wall_thickness: PositiveFloat
    wall_height: PositiveFloat
    obstacle_height: PositiveFloat
    start_pose: tuple[float, float, float]
    layout_seed: Annotated[int, Field(ge=0)] | None
    obstacles: list[Obstacle]
    random_layout: RandomLayoutConfig

    @model_validator(mode="after")
    def _start_inside(self) -> RoomConfig:
        x, y, _ = self.start_pose
        if abs(x) >= self.size[0] / 2 or abs(y) >= self.size[1] / 2:
            raise ValueError(
                f"start_pose must lie inside the room |x| < {self.size[0] / 2}, "
                f"|y| < {self.size[1] / 2}; got ({x}, {y})"
            )
        return self


class MapConfig(Strict):
    resolution: Annotated[float, Field(gt=0, le=0.5)]


class LidarConfig(Strict):
    n_beams: Annotated[int, Field(ge=8, le=100_000)]
    n_logged: Annotated[int, Field(ge=1)]
    range_min: NonNegativeFloat
    range_max: PositiveFloat
    r_inf: PositiveFloat
    noise_std: NonNegativeFloat

    @model_validator(mode="after")
    def _consistent(self) -> LidarConfig:
        if self.n_logged > self.n_beams:
            raise ValueError(f"n_logged must be <= n_beams ({self.n_beams}); got {self.n_logged}")
        if self.range_min >= self.range_max:
            raise ValueError(
                f"range_min must be < range_max ({self.range_max}); got {self.range_min}"
            )
        if self.r_inf <= self.range_max:
            raise ValueError(f"r_inf must be > range_max ({self.range_max}); got {self.r_inf}")
        return self


class ImuConfig(Strict):
    acc_noise_std: NonNegativeFloat
    gyro_noise_std: NonNegativeFloat


class AmclConfig(Strict):
    min_particles: Annotated[int, Field(ge=1)]
    max_particles: Annotated[int, Field(ge=1, le=100_000)]
    pf_err: Annotated[float, Field(gt=0, lt=1)]
    pf_z: PositiveFloat
    kld_bin: tuple[PositiveFloat, PositiveFloat, PositiveFloat]
    update_min_d: NonNegativeFloat
    update_min_a: NonNegativeFloat
    resample_interval: Annotated[int, Field(ge=1)]
    recovery_alpha_slow: Annotated[float, Field(ge=0, le=1)]
    recovery_alpha_fast: Annotated[float, Field(ge=0, le=1)]
    motion_model: Literal["nav2_diff", "ros1_diff"]
    alphas: tuple[NonNegativeFloat, NonNegativeFloat, NonNegativeFloat, NonNegativeFloat]
    max_beams: Annotated[int, Field(ge=2)]
    z_hit: Annotated[float, Field(ge=0, le=1)]
    z_rand: Annotated[float, Field(ge=0, le=1)]
    sigma_hit: PositiveFloat
    laser_likelihood_max_dist: PositiveFloat
    laser_max_range: float
    laser_min_range: float
    initial_cov: tuple[NonNegativeFloat, NonNegativeFloat, NonNegativeFloat]

    @model_validator(mode="after")
    def _consistent(self) -> AmclConfig:
        if self.min_particles > self.max_particles:
            raise ValueError(
                f"min_particles must be <= max_particles ({self.max_particles}); "
                f"got {self.min_particles}"
            )
        return self


class NavigationConfig(Strict):
    robot_radius: PositiveFloat
    inflation_radius: PositiveFloat
    cost_scaling_factor: PositiveFloat
    neutral_cost: PositiveFloat
    cost_factor: NonNegativeFloat
    replan_hz: PositiveFloat
    max_linear: PositiveFloat
    max_angular: PositiveFloat
    lookahead: PositiveFloat
    rotate_to_heading: Annotated[float, Field(gt=0, le=3.1416)]
    regulated_min_radius: NonNegativeFloat
    approach_distance: NonNegativeFloat
    min_approach_speed: NonNegativeFloat
    goal_tolerance: PositiveFloat
    progress_distance: PositiveFloat
    progress_time: PositiveFloat
    recovery_spin: NonNegativeFloat
    recovery_backup: NonNegativeFloat
    recovery_speed: PositiveFloat
    n_goals: Annotated[int, Field(ge=1, le=50)]
    goal_clearance: NonNegativeFloat
    goal_separation: NonNegativeFloat

    @model_validator(mode="after")
    def _consistent(self) -> NavigationConfig:
        if self.inflation_radius < self.robot_radius:
            raise ValueError(
                f"inflation_radius must be >= robot_radius ({self.robot_radius}); "
                f"got {self.inflation_radius}"
            )
        return self


class EpisodeConfig(Strict):
    stuck_time: PositiveFloat
    stop_on_collision: bool


class SimConfig(Strict):
    physics: PhysicsConfig
    rates: RatesConfig
    robot: RobotConfig
    room: RoomConfig
    map: MapConfig
    lidar: LidarConfig
    imu: ImuConfig
    amcl: AmclConfig
    navigation: NavigationConfig
    episode: EpisodeConfig

    @model_validator(mode="after")
    def _whole_steps(self) -> SimConfig:
        for name in ("encoder_hz", "control_hz", "lidar_hz"):
            hz = getattr(self.rates, name)
            try:
                substeps(1.0 / hz, self.physics.timestep)
            except ValueError as exc:
                raise ValueError(f"rates.{name}: {exc}") from None
        try:
            substeps(1.0 / self.navigation.replan_hz, 1.0 / self.rates.control_hz)
        except ValueError as exc:
            raise ValueError(f"navigation.replan_hz: {exc} (control period)") from None
        return self


def load_sim_config(path: Path | None = None, overrides: dict | None = None) -> SimConfig:
    """Load ``configs/sim.yaml`` (or ``path``), with optional nested overrides."""
    from fdd.paths import DEFAULT_SIM_CONFIG

    return load_model(SimConfig, Path(path) if path else DEFAULT_SIM_CONFIG, overrides)
