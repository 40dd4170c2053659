"""The simulation config (``configs/sim.yaml``): room, robot, LiDAR, IMU, AMCL, navigator."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, ValidationError, model_validator

from fdd.config.load import format_error, merge, read_yaml, validate
from fdd.config.randomise import Draw, check_paths, corners
from fdd.errors import ConfigError
from fdd.params import NonNegativeFloat, PositiveFloat, Probability, Strict
from fdd.timing import substeps

Count = Annotated[int, Field(ge=0)]
Interval = tuple[NonNegativeFloat, NonNegativeFloat]  # [low, high] of a uniform draw


def _check_interval(name: str, value: tuple[float, float]) -> None:
    if value[0] > value[1]:
        raise ValueError(f"{name} must be [low, high] with low <= high; got {list(value)}")


def _unset(value) -> bool:
    """An optional field left at its default: out of the dump, so configs that do not use
    it hash as they did before it existed."""
    return not value


class PhysicsConfig(Strict):
    timestep: Annotated[float, Field(gt=0, le=0.02)]


class RatesConfig(Strict):
    encoder_hz: PositiveFloat
    control_hz: PositiveFloat
    lidar_hz: PositiveFloat  # the laser's own scan rate: what AMCL and the monitor get
    # Rows of a run (one per logged scan); None: every scan. A faster laser logs at the
    # dataset's rate so windows of samples span the same seconds.
    record_hz: PositiveFloat | None = Field(default=None, exclude_if=_unset)

    @property
    def row_hz(self) -> float:
        return self.record_hz or self.lidar_hz

    @property
    def scans_per_row(self) -> int:
        return round(self.lidar_hz / self.row_hz)

    @model_validator(mode="after")
    def _whole_scans_per_row(self) -> RatesConfig:
        ratio = self.lidar_hz / self.row_hz
        if ratio < 1 or abs(ratio - round(ratio)) > 1e-9:
            raise ValueError(
                f"record_hz must divide lidar_hz ({self.lidar_hz}) a whole number of times; "
                f"got {self.record_hz}"
            )
        return self


class PayloadConfig(Strict):
    """A load carried inside the chassis: a heavier base with its centre of mass moved."""

    mass: PositiveFloat  # kg
    pos: tuple[float, float, float]  # m, base_link


class RobotConfig(Strict):
    mjcf: str
    max_wheel_speed: PositiveFloat
    max_wheel_accel: PositiveFloat
    payload: PayloadConfig | None = Field(default=None, exclude_if=_unset)
    # The wheels' effective radius over the one the drive and odometry assume (worn or
    # loaded tyres); None: the description's radius, exactly.
    wheel_radius_ratio: PositiveFloat | None = Field(default=None, exclude_if=_unset)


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


class GeneratedObstacles(Strict):
    """Obstacles drawn per layout instead of the listed ones: count, shapes and sizes."""

    count: tuple[Count, Count]
    cylinder_share: Probability
    box_side: Interval  # m, each side of a box footprint
    cylinder_radius: Interval  # m

    @model_validator(mode="after")
    def _intervals(self) -> GeneratedObstacles:
        for name in ("count", "box_side", "cylinder_radius"):
            _check_interval(name, getattr(self, name))
        return self


class RandomLayoutConfig(Strict):
    clearance: NonNegativeFloat
    start_clearance: NonNegativeFloat
    max_tries: Annotated[int, Field(ge=1)]
    size: tuple[Interval, Interval] | None  # m; room x, y extents drawn per layout; null: room.size
    generate: GeneratedObstacles | None  # null: the listed obstacles at drawn poses

    @model_validator(mode="after")
    def _intervals(self) -> RandomLayoutConfig:
        for axis, value in zip("xy", self.size or (), strict=False):
            _check_interval(f"size ({axis})", value)
        return self


class Material(Strict):
    """How a surface returns the LiDAR's light: a diffuse share and a mirror-like lobe."""

    reflectivity: Annotated[float, Field(gt=0, le=1)]  # diffuse (Lambertian) albedo
    specular: NonNegativeFloat  # peak of the specular lobe, in albedo units
    lobe: PositiveFloat  # rad; the lobe's width in incidence angle


class ClutterConfig(Strict):
    """Unmapped static objects standing near the walls: in the room, not in the map."""

    count: tuple[Count, Count]
    side: Interval  # m, box side or cylinder diameter
    wall_band: Interval  # m, from a wall's inner face to the object's centre
    materials: Annotated[list[str], Field(min_length=1)]

    @model_validator(mode="after")
    def _intervals(self) -> ClutterConfig:
        for name in ("count", "side", "wall_band"):
            _check_interval(name, getattr(self, name))
        return self


class PeopleConfig(Strict):
    """People walking between random points of the free floor: seen by the LiDAR, not mapped."""

    count: tuple[Count, Count]
    radius: PositiveFloat  # m, a person as an upright cylinder
    speed: Interval  # m/s, drawn per person
    pause: Interval  # s standing at each destination
    keep_away: NonNegativeFloat  # m; a walker turns away when the robot is this close ahead
    material: str

    @model_validator(mode="after")
    def _intervals(self) -> PeopleConfig:
        for name in ("count", "speed", "pause"):
            _check_interval(name, getattr(self, name))
        return self


class RoomConfig(Strict):
    size: tuple[PositiveFloat, PositiveFloat]
    wall_thickness: PositiveFloat
    wall_height: PositiveFloat
    obstacle_height: PositiveFloat
    start_pose: tuple[float, float, float]
    layout_seed: Annotated[int, Field(ge=0)] | None
    obstacles: list[Obstacle]
    random_layout: RandomLayoutConfig
    materials: dict[str, Material]
    wall_materials: Annotated[list[str], Field(min_length=1)]  # drawn per wall
    obstacle_materials: Annotated[list[str], Field(min_length=1)]  # drawn per obstacle
    clutter: ClutterConfig | None
    people: PeopleConfig | None

    @model_validator(mode="after")
    def _start_inside(self) -> RoomConfig:
        x, y, _ = self.start_pose
        if abs(x) >= self.size[0] / 2 or abs(y) >= self.size[1] / 2:
            raise ValueError(
                f"start_pose must lie inside the room |x| < {self.size[0] / 2}, "
                f"|y| < {self.size[1] / 2}; got ({x}, {y})"
            )
        return self

    @model_validator(mode="after")
    def _known_materials(self) -> RoomConfig:
        used = {"wall_materials": self.wall_materials,
                "obstacle_materials": self.obstacle_materials}  # fmt: skip
        if self.clutter:
            used["clutter.materials"] = self.clutter.materials
        if self.people:
            used["people.material"] = [self.people.material]
        for name, values in used.items():
            unknown = [v for v in values if v not in self.materials]
            if unknown:
                raise ValueError(
                    f"{name}: unknown material {unknown[0]!r}; room.materials has "
                    f"{', '.join(self.materials) or 'none'}"
                )
        return self


class MapConfig(Strict):
    resolution: Annotated[float, Field(gt=0, le=0.5)]


class MixedPixelConfig(Strict):
    """Beams whose footprint straddles a depth edge (what a shadows filter removes)."""

    probability: Probability  # of each beam within ``width`` beams of an edge
    drop_share: Probability  # of those: no return instead of an in-between range
    min_step: PositiveFloat  # m; the range jump between two surfaces that makes an edge
    width: Annotated[int, Field(ge=1)]  # raw beams on each side of the edge


class ReturnConfig(Strict):
    """Whether a beam returns, from the power a surface sends back (``sim/lidar_model.py``)."""

    enabled: bool
    white_range: PositiveFloat  # m; a white target at normal incidence returns half the time here
    softness: PositiveFloat  # width of the detection edge in log received power


class SensorLayout(Strict):
    """Another laser's own beams: ``beams`` evenly over ``fov`` (both ends included, as a
    LaserScan's angle_min to angle_max), centred on ``center`` in the laser frame."""

    beams: Annotated[int, Field(ge=2, le=100_000)]
    fov: Annotated[float, Field(gt=0, le=2 * math.pi)]  # rad
    center: float  # rad, laser frame


class LidarConfig(Strict):
    n_beams: Annotated[int, Field(ge=8, le=100_000)]  # the logged grid's raw beams over 360 deg
    n_logged: Annotated[int, Field(ge=1)]
    # A laser other than the grid's: cast and modelled on its own beams, its scans
    # resampled by angle onto the logged beams, as `fdd import` does. None: the grid's.
    sensor: SensorLayout | None = Field(default=None, exclude_if=_unset)
    range_min: NonNegativeFloat
    range_max: PositiveFloat
    r_inf: PositiveFloat
    noise_std: NonNegativeFloat
    noise_per_m: NonNegativeFloat  # sigma grows by this much per m of range
    bias_std: NonNegativeFloat  # m; a calibration bias drawn once per run
    quantum: NonNegativeFloat  # m; reported ranges are multiples of it (0: continuous)
    azimuth_std: NonNegativeFloat  # rad; each beam's true angle about its nominal one
    speckle_probability: Probability  # per beam: an isolated return short of the surface
    occluded: list[tuple[float, float]]  # rad, laser-frame sectors [low, high] the body blocks
    mixed_pixels: MixedPixelConfig
    returns: ReturnConfig

    @model_validator(mode="after")
    def _consistent(self) -> LidarConfig:
        for lo, hi in self.occluded:
            if not -math.pi <= lo < hi <= math.pi:
                raise ValueError(
                    f"occluded sectors must be [low, high] with -pi <= low < high <= pi "
                    f"(split one across +-pi in two); got {[lo, hi]}"
                )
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
    acc_noise_std: NonNegativeFloat  # m/s^2 per axis and sample
    gyro_noise_std: NonNegativeFloat  # rad/s per axis and sample
    acc_bias_std: NonNegativeFloat  # m/s^2; turn-on bias drawn once per run and axis
    gyro_bias_std: NonNegativeFloat  # rad/s
    acc_bias_walk: NonNegativeFloat  # m/s^2/sqrt(s); the bias's random walk
    gyro_bias_walk: NonNegativeFloat  # rad/s/sqrt(s)


class OdometryConfig(Strict):
    """Wheel odometry's errors (UMBmark's systematic terms, encoder ticks, slip)."""

    wheel_ratio_std: NonNegativeFloat  # E_d - 1: right over left effective diameter, per run
    wheelbase_ratio_std: NonNegativeFloat  # E_b - 1: true over assumed wheelbase, per run
    encoder_counts: Count  # per wheel revolution; 0: exact angles
    slip_std: NonNegativeFloat  # relative noise of a wheel's increment at full wheel speed


class SafetyConfig(Strict):
    """A collision monitor after the controller, on the scan the robot receives (nav2's)."""

    enabled: bool
    footprint: tuple[float, float, float, float]  # m, base_link: x_min, x_max, y_min, y_max
    stop_margin: NonNegativeFloat  # m around the footprint: no motion into it
    slowdown_margin: NonNegativeFloat  # m around the footprint: speed scaled
    slowdown_ratio: Probability  # speed kept inside the slowdown zone
    time_before_collision: PositiveFloat  # s of the commanded motion checked ahead
    min_points: Annotated[int, Field(ge=1)]  # scan points that make a zone occupied


class AmclConfig(Strict):
    min_particles: Annotated[int, Field(ge=1)]
    max_particles: Annotated[int, Field(ge=1, le=100_000)]
    pf_err: Annotated[float, Field(gt=0, lt=1)]
    pf_z: PositiveFloat
    kld_bin: tuple[PositiveFloat, PositiveFloat, PositiveFloat]
    update_min_d: NonNegativeFloat
    update_min_a: NonNegativeFloat
    resample_interval: Annotated[int, Field(ge=1)]
    recovery_alpha_slow: Probability
    recovery_alpha_fast: Probability
    motion_model: Literal["nav2_diff", "ros1_diff"]
    alphas: tuple[NonNegativeFloat, NonNegativeFloat, NonNegativeFloat, NonNegativeFloat]
    max_beams: Annotated[int, Field(ge=2)]
    z_hit: Probability
    z_rand: Probability
    sigma_hit: PositiveFloat
    laser_likelihood_max_dist: PositiveFloat
    laser_max_range: float
    laser_min_range: float
    initial_cov: tuple[NonNegativeFloat, NonNegativeFloat, NonNegativeFloat]
    initial_pose: Literal["true", "drawn"]  # drawn: the start estimate is off by initial_cov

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
    recovery_time: PositiveFloat | None  # s a spin or backup may take; null: until done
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
    profile: str  # the profile (configs/profiles/) merged over configs/sim.yaml
    physics: PhysicsConfig
    rates: RatesConfig
    robot: RobotConfig
    room: RoomConfig
    map: MapConfig
    lidar: LidarConfig
    imu: ImuConfig
    odometry: OdometryConfig
    amcl: AmclConfig
    navigation: NavigationConfig
    safety: SafetyConfig
    episode: EpisodeConfig
    # Domain randomisation (``fdd.config.randomise``): ranges drawn per run, and one run's
    # draw. Left out of the dump when empty, so configs without them hash as before.
    randomise: dict[str, Draw] = Field(default_factory=dict, exclude_if=_unset)
    drawn: dict[str, float] = Field(default_factory=dict, exclude_if=_unset)

    @model_validator(mode="after")
    def _randomised_paths(self) -> SimConfig:
        if self.randomise:
            check_paths(self.model_dump(mode="json"), self.randomise)
        unknown = set(self.drawn) - set(self.randomise)
        if unknown:
            raise ValueError(f"drawn: {sorted(unknown)[0]} is not a randomise path")
        return self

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


def profile_names() -> list[str]:
    """The profiles shipped in ``configs/profiles``."""
    from fdd.paths import PROFILE_DIR

    return sorted(p.stem for p in PROFILE_DIR.glob("*.yaml"))


def profile_path(profile: str) -> Path:
    """A profile's file: a name in ``configs/profiles`` or a path to a YAML file."""
    from fdd.paths import PROFILE_DIR

    path = Path(profile)
    if path.suffix in (".yaml", ".yml") and path.is_file():
        return path
    path = PROFILE_DIR / f"{profile}.yaml"
    if not path.is_file():
        raise ConfigError(
            f"--profile must be one of {', '.join(profile_names())} or a YAML file; got {profile!r}"
        )
    return path


def load_sim_config(
    path: Path | None = None, overrides: dict | None = None, profile: str = "ideal"
) -> SimConfig:
    """``configs/sim.yaml`` (or ``path``) with the profile's overrides merged over it, then
    ``overrides``; the profile's name is part of the config, so of every run's hash."""
    from fdd.paths import DEFAULT_SIM_CONFIG

    source = Path(path) if path else DEFAULT_SIM_CONFIG
    base = read_yaml(source)
    if "profile" in base:
        raise ConfigError(f"{source}: profile: set by --profile or a campaign, not in the file")
    prof = profile_path(profile)
    data = merge(merge(base, _profile_data(prof)), overrides or {})
    data["profile"] = prof.stem
    where = f"{source} with profile {prof}"
    cfg = validate(SimConfig, where, data)
    try:
        corners(cfg)
    except ValidationError as exc:
        raise ConfigError(
            f"{format_error(where, exc)} (with every randomise range at one end)"
        ) from None
    return cfg


def _profile_data(path: Path, seen: tuple[Path, ...] = ()) -> dict:
    """A profile's overrides, merged over those of the profile it ``extends`` (if any)."""
    if path in seen:
        chain = " -> ".join(p.stem for p in (*seen, path))
        raise ConfigError(f"{path}: extends: profiles extend each other in a circle ({chain})")
    data = read_yaml(path)
    parent = data.pop("extends", None)
    if parent is None:
        return data
    if not isinstance(parent, str):
        raise ConfigError(f"{path}: extends: must be a profile name; got {parent!r}")
    try:
        base = profile_path(parent)
    except ConfigError as exc:
        raise ConfigError(f"{path}: extends: {str(exc).removeprefix('--profile ')}") from None
    return merge(_profile_data(base, (*seen, path)), data)
