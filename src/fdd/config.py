"""Typed configuration: pydantic models validated once at the boundary, loaded from YAML.

Every default lives in ``configs/``; these models only declare types and allowed ranges, so a
bad value is reported with its file, its field and what is allowed.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal, TypeVar

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from fdd.errors import ConfigError
from fdd.sim.clock import substeps

PositiveFloat = Annotated[float, Field(gt=0)]
NonNegativeFloat = Annotated[float, Field(ge=0)]
M = TypeVar("M", bound=BaseModel)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class PhysicsConfig(_Strict):
    timestep: Annotated[float, Field(gt=0, le=0.02)]


class RatesConfig(_Strict):
    encoder_hz: PositiveFloat
    control_hz: PositiveFloat
    lidar_hz: PositiveFloat


class RobotConfig(_Strict):
    mjcf: str
    max_wheel_speed: PositiveFloat
    max_wheel_accel: PositiveFloat


class BoxObstacle(_Strict):
    shape: Literal["box"]
    size: tuple[PositiveFloat, PositiveFloat]
    pos: tuple[float, float]
    yaw: float = 0.0


class CylinderObstacle(_Strict):
    shape: Literal["cylinder"]
    radius: PositiveFloat
    pos: tuple[float, float]


Obstacle = Annotated[BoxObstacle | CylinderObstacle, Field(discriminator="shape")]


class RandomLayoutConfig(_Strict):
    clearance: NonNegativeFloat
    start_clearance: NonNegativeFloat
    max_tries: Annotated[int, Field(ge=1)]


class RoomConfig(_Strict):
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


class MapConfig(_Strict):
    resolution: Annotated[float, Field(gt=0, le=0.5)]


class LidarConfig(_Strict):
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


class ImuConfig(_Strict):
    acc_noise_std: NonNegativeFloat
    gyro_noise_std: NonNegativeFloat


class AmclConfig(_Strict):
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


class NavigationConfig(_Strict):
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


class EpisodeConfig(_Strict):
    stuck_time: PositiveFloat
    stop_on_collision: bool


class SimConfig(_Strict):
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


def _format_error(path: Path, exc: ValidationError) -> str:
    """One line: the file, the field, what is allowed and what came in.

    Of several errors the most telling is shown: for a value that may be a number or a
    range, "low <= high" says more than "not a number".
    """
    errors = exc.errors()
    err = min(errors, key=lambda e: e["type"].endswith(("_type", "_parsing")))
    field = ".".join(str(p) for p in err["loc"] if not _is_union_branch(p)) or "<root>"
    more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
    value = err.get("input")
    # A whole section as "input" means the message itself names the value.
    shown = err["type"] != "missing" and not isinstance(value, dict | list)
    got = f"; got {value!r}" if shown else ""
    msg = err["msg"].removeprefix("Value error, ")
    return f"{path}: {field}: {msg}{got}{more}"


def _is_union_branch(part) -> bool:
    """Pydantic names the tried member of a plain union in the location: drop it."""
    return isinstance(part, str) and (part in ("float", "int", "str") or part[:1].isupper())


def read_yaml(path: Path) -> dict[str, Any]:
    """Parse a YAML mapping, turning every failure into a one-line ConfigError."""
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark else ""
        raise ConfigError(f"{path}: not valid YAML{where}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: must be a YAML mapping of sections")
    return data


def load_model(model: type[M], path: Path, overrides: dict | None = None) -> M:
    """Validate a YAML file (plus optional nested overrides) against ``model``."""
    return validate(model, path, _merge(read_yaml(path), overrides or {}))


def validate(model: type[M], path: Path, data: dict) -> M:
    """Validate parsed data read from ``path``; errors name the file and the field."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(_format_error(path, exc)) from None


def load_sim_config(path: Path | None = None, overrides: dict | None = None) -> SimConfig:
    """Load ``configs/sim.yaml`` (or ``path``), with optional nested overrides."""
    from fdd.paths import DEFAULT_SIM_CONFIG

    return load_model(SimConfig, Path(path) if path else DEFAULT_SIM_CONFIG, overrides)


def _merge(base: dict, overrides: dict) -> dict:
    out = dict(base)
    for key, value in overrides.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


# --- Fault scenarios (configs/scenarios/*.yaml) ----------------------------------------------

CLASSES = ("Normal", "G_Noise", "Lidar_Offset", "Dropout", "Beam_Loss", "ACC_Fault")
FAULT_CLASS = {
    "gaussian_noise": "G_Noise",
    "radial_offset": "Lidar_Offset",
    "dropout": "Dropout",
    "beam_loss": "Beam_Loss",
    "imu_drift": "ACC_Fault",
}
MAGNITUDE_FIELD = {  # the field holding each fault type's magnitude, and its unit
    "gaussian_noise": ("sigma", "m"),
    "radial_offset": ("offset", "m"),
    "dropout": ("probability", ""),
    "beam_loss": ("percent", "%"),
    "imu_drift": ("accel", "m/s^2"),
}


class UniformRange(_Strict):
    """A magnitude drawn per run, uniformly in [low, high], from the run's fault stream."""

    uniform: tuple[float, float]

    @model_validator(mode="after")
    def _ordered(self) -> UniformRange:
        if self.uniform[0] > self.uniform[1]:
            raise ValueError(f"uniform must be [low, high] with low <= high; got {self.uniform}")
        return self


Magnitude = float | UniformRange


def _bounds(value: Magnitude) -> tuple[float, float]:
    return value.uniform if isinstance(value, UniformRange) else (value, value)


def _check(name: str, value: Magnitude, lo: float, hi: float, *, open_lo=False, open_hi=False):
    a, b = _bounds(value)
    bad_lo = a <= lo if open_lo else a < lo
    bad_hi = b >= hi if open_hi else b > hi
    if bad_lo or bad_hi:
        left, right = "(" if open_lo else "[", ")" if open_hi else "]"
        raise ValueError(f"{name} must lie in {left}{lo:g}, {hi:g}{right}; got {value}")


class ScheduleConfig(_Strict):
    """``always``, or ``periodic``: OFF ``interval`` s, then ON ``duration`` s, repeated."""

    mode: Literal["always", "periodic"]
    interval: NonNegativeFloat | None = None
    duration: PositiveFloat | None = None

    @model_validator(mode="after")
    def _fields_match_mode(self) -> ScheduleConfig:
        periodic = self.interval is not None and self.duration is not None
        if self.mode == "periodic" and not periodic:
            raise ValueError("a periodic schedule needs interval and duration (s)")
        if self.mode == "always" and (self.interval is not None or self.duration is not None):
            raise ValueError("an always schedule takes no interval or duration")
        return self


ALWAYS = ScheduleConfig(mode="always")


class _Fault(_Strict):
    """Fields every fault has: when it exists (onset, duration) and its on/off schedule."""

    onset: NonNegativeFloat = 0.0  # s from the start of the run
    duration: PositiveFloat | None = None  # s from the onset; None: to the end of the run
    schedule: ScheduleConfig = ALWAYS


class GaussianNoiseFault(_Fault):
    type: Literal["gaussian_noise"]
    sigma: Magnitude  # m

    @model_validator(mode="after")
    def _range(self) -> GaussianNoiseFault:
        _check("sigma", self.sigma, 0.0, math.inf)
        return self


class RadialOffsetFault(_Fault):
    type: Literal["radial_offset"]
    offset: Magnitude  # m, d0 of eq. 5 (+d0 at theta = 0)


class DropoutFault(_Fault):
    type: Literal["dropout"]
    probability: Magnitude

    @model_validator(mode="after")
    def _range(self) -> DropoutFault:
        _check("probability", self.probability, 0.0, 1.0)
        return self


class BeamLossFault(_Fault):
    type: Literal["beam_loss"]
    percent: Magnitude  # % of the raw beams in the lost block
    hold_scans: tuple[Annotated[int, Field(ge=1)], Annotated[int, Field(ge=1)]] = (2, 5)

    @model_validator(mode="after")
    def _range(self) -> BeamLossFault:
        _check("percent", self.percent, 0.0, 100.0, open_lo=True, open_hi=True)
        if self.hold_scans[0] > self.hold_scans[1]:
            raise ValueError(f"hold_scans must be [min, max]; got {self.hold_scans}")
        return self


class ImuDriftFault(_Fault):
    type: Literal["imu_drift"]
    accel: Magnitude  # m/s^2, a_x of eq. 6
    warmup: NonNegativeFloat = 0.2  # s after the onset before the drift starts


Fault = Annotated[
    GaussianNoiseFault | RadialOffsetFault | DropoutFault | BeamLossFault | ImuDriftFault,
    Field(discriminator="type"),
]


class ScenarioConfig(_Strict):
    """One fault scenario: its class, its faults, and the default runs and run length."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

    name: str
    description: str
    class_: Literal[CLASSES] = Field(alias="class")
    runs: Annotated[int, Field(ge=1)]
    duration: PositiveFloat  # s per run
    faults: list[Fault]

    @model_validator(mode="after")
    def _class_matches(self) -> ScenarioConfig:
        expected = FAULT_CLASS[self.faults[0].type] if self.faults else "Normal"
        if self.class_ != expected:
            raise ValueError(
                f"class must be {expected!r}, the class of the first listed fault "
                f"(or Normal when there is none); got {self.class_!r}"
            )
        return self

    @property
    def compound(self) -> bool:
        return len(self.faults) > 1


def scenario_names() -> list[str]:
    """Scenario names: the file names in ``configs/scenarios`` without ``.yaml``."""
    from fdd.paths import CONFIG_DIR

    return sorted(p.stem for p in (CONFIG_DIR / "scenarios").glob("*.yaml"))


def load_scenario(name_or_path: str | Path) -> ScenarioConfig:
    """A scenario by name (``configs/scenarios/<name>.yaml``) or by path."""
    from fdd.paths import CONFIG_DIR

    path = Path(name_or_path)
    if path.suffix not in (".yaml", ".yml"):
        path = CONFIG_DIR / "scenarios" / f"{name_or_path}.yaml"
        if not path.is_file():
            raise ConfigError(
                f"unknown scenario {str(name_or_path)!r}; known: {', '.join(scenario_names())}"
            )
    data = read_yaml(path)
    if data.setdefault("name", path.stem) != path.stem:
        raise ConfigError(
            f"{path}: name: must be the file name {path.stem!r}; got {data['name']!r}"
        )
    return validate(ScenarioConfig, path, data)


# --- Campaigns (configs/campaigns/*.yaml) ----------------------------------------------------


class CampaignEntry(_Strict):
    scenario: str
    runs: Annotated[int, Field(ge=1)] | None = None  # default: the scenario's
    duration: PositiveFloat | None = None  # s; default: the campaign's, then the scenario's


class CampaignConfig(_Strict):
    """Which scenarios, how many runs each, how long, from which seed."""

    description: str
    seed: Annotated[int, Field(ge=0)]
    layout: Literal["fixed", "per_run"]  # per_run: obstacle poses drawn from each run's seed
    duration: PositiveFloat | None = None
    scenarios: Annotated[list[CampaignEntry], Field(min_length=1)]


def load_campaign(path: Path) -> CampaignConfig:
    """A campaign file; every scenario it names must exist."""
    campaign = load_model(CampaignConfig, Path(path))
    known = set(scenario_names())
    for i, entry in enumerate(campaign.scenarios):
        if entry.scenario not in known:
            raise ConfigError(
                f"{path}: scenarios.{i}.scenario: unknown scenario {entry.scenario!r}; "
                f"known: {', '.join(sorted(known))}"
            )
    return campaign


# --- Training (configs/train.yaml) -----------------------------------------------------------

MODELS = ("xgboost", "adaboost", "svm", "mlp")


class WindowConfig(_Strict):
    size: Annotated[int, Field(ge=4)]
    stride: Annotated[int, Field(ge=1)]
    policy: Literal["pure", "majority"]


class SelectionConfig(_Strict):
    threshold: Annotated[float, Field(gt=0, le=1)]
    k: Annotated[int, Field(ge=1)]


Num = int | float
Range = tuple[Num, Num] | tuple[Num, Num, Num | Literal["log"]]


class TrainConfig(_Strict):
    protocol: Literal["grouped", "paper"]
    folds: Annotated[int, Field(ge=2, le=20)]
    trials: Annotated[int, Field(ge=1)]
    models: Annotated[list[Literal["xgboost", "adaboost", "svm", "mlp"]], Field(min_length=1)]
    seed: Annotated[int, Field(ge=0)]
    test_fraction: Annotated[float, Field(gt=0, lt=1)]
    validation_fraction: Annotated[float, Field(gt=0, lt=1)]
    early_stopping_fraction: Annotated[float, Field(gt=0, lt=1)]
    early_stopping_rounds: Annotated[int, Field(ge=1)]
    normal_weight: PositiveFloat
    window: WindowConfig
    selection: SelectionConfig
    shap_windows: Annotated[int, Field(ge=1)]  # test windows SHAP explains (stratified)
    spaces: dict[Literal["xgboost", "adaboost", "svm", "mlp"], dict[str, Range]]

    @model_validator(mode="after")
    def _spaces_for_models(self) -> TrainConfig:
        missing = [m for m in self.models if m not in self.spaces]
        if missing:
            raise ValueError(f"spaces must define every model in models; missing {missing}")
        return self


def load_train_config(path: Path | None = None, overrides: dict | None = None) -> TrainConfig:
    from fdd.paths import CONFIG_DIR

    return load_model(TrainConfig, Path(path) if path else CONFIG_DIR / "train.yaml", overrides)
