"""ROS 2 bags: export -> import is the same run (features and verdicts), a second MCAP reader
decodes every exported message, and a bag written by plain rosbags code in Stretch's layout
imports by angle and by time."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml
from typer.testing import CliRunner

from fdd.cli import app
from fdd.config.features import WindowConfig
from fdd.config.sim import load_sim_config
from fdd.config.topics import load_topics, start_ns
from fdd.dataset.store import read_metadata, read_run
from fdd.features.extract import run_windows
from fdd.features.pool import pool
from fdd.learn.verdicts import diagnose_columns, load_diagnoser, load_run
from fdd.ros.from_bag import BagError, read_bag
from fdd.ros.to_bag import export_run
from fdd.sim.lidar import beam_angles, logged_indices
from fdd.sim.lidar_model import in_sectors

EPOCH = load_topics().start_time  # export's default start

PER_ROW = (
    "/scan_filtered",
    "/scan",
    "/odom",
    "/tf",
    "/imu_mobile_base",
    "/stretch/cmd_vel",
    "/joint_states",
    "/fdd/nav_state",
    "/fdd/ground_truth",
    "/fdd/wheel_odom",
    "/fdd/collision",
    "/fdd/label",
)
LATCHED = ("/tf_static", "/map", "/fdd/run")
TRANSIENT_LOCAL = 1  # rmw's enums, as Humble's metadata holds them
RELIABILITY = {"reliable": 1, "best_effort": 2}


def one_run_per_class(raw: Path) -> list[Path]:
    runs = {}
    for p in sorted(raw.glob("scenario=*/*.parquet")):
        runs.setdefault(read_metadata(p).cls, p)
    assert len(runs) == 6
    return list(runs.values())


@pytest.fixture(scope="module")
def exported(demo_raw, tmp_path_factory):
    """One run of every class as an MCAP bag (one also as SQLite3) and imported back."""
    root = tmp_path_factory.mktemp("bags")
    pairs = []
    for k, run in enumerate(one_run_per_class(demo_raw)):
        storage = "sqlite3" if k == 0 else "mcap"
        bag = export_run(
            run, root / "bags", storage=storage, distro="jazzy" if k == 1 else "humble"
        )
        result = CliRunner().invoke(app, ["import", str(bag), "--out", str(root / "runs")])
        assert result.exit_code == 0, result.output
        pairs.append((run, bag, Path(result.stdout.strip().splitlines()[-1])))
    return pairs


def test_round_trip_gives_the_same_run_and_features(exported):
    window = WindowConfig(size=60, stride=30, policy="last")
    for run, _, back in exported:
        a, b = read_run(run), read_run(back)
        assert a.column_names == b.column_names and a.num_rows == b.num_rows
        for name in a.column_names:
            x, y = a.column(name).to_pylist(), b.column(name).to_pylist()
            if name == "map_yaw":  # map -> odom's yaw comes back in (-pi, pi]: equal modulo 2 pi
                d = np.angle(np.exp(1j * (np.array(x) - np.array(y))))
                assert np.abs(d).max() < 1e-9
            elif a.schema.field(name).type in (pq.read_schema(run).field("t").type,):
                np.testing.assert_allclose(x, y, rtol=0, atol=1e-9, err_msg=name)
            else:
                assert x == y, name
        fa, _ = run_windows(run, window)
        fb, _ = run_windows(back, window)
        for f in fa:
            if f in ("run_id", "scenario"):
                continue
            va, vb = np.asarray(fa[f]), np.asarray(fb[f])
            if va.dtype.kind == "f":
                np.testing.assert_allclose(va, vb, rtol=1e-5, atol=1e-6, err_msg=f)
            else:
                assert (va == vb).all(), f
        meta_a, meta_b = read_metadata(run), read_metadata(back)
        assert meta_b.recorded["missing"] == [] and meta_b.run_id == meta_a.run_id
        assert meta_b.config_hash == meta_a.config_hash and meta_b.seed == meta_a.seed


def test_diagnose_on_the_imported_bag_equals_the_run(exported, demo_experiment):
    for run, bag, _ in exported:
        verdicts = []
        for src in (run, bag):
            cols, meta = load_run(src)
            verdicts.append(
                diagnose_columns(load_diagnoser(demo_experiment, meta, "xgboost"), cols)
            )
        a, b = verdicts
        assert len(a) > 0 and list(a["predicted"]) == list(b["predicted"])
        np.testing.assert_allclose(a["probability"], b["probability"], atol=1e-5)


def test_every_exported_message_decodes_with_the_mcap_reader(exported):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    for run, bag, _ in exported:
        files = list(bag.glob("*.mcap"))
        if not files:
            continue
        table = read_run(run)
        rows = table.num_rows
        seen: dict[str, list] = {}
        with files[0].open("rb") as f:
            reader = make_reader(f, decoder_factories=[DecoderFactory()])
            for _, channel, message, decoded in reader.iter_decoded_messages():
                seen.setdefault(channel.topic, []).append((channel, message, decoded))
        assert set(seen) == set(PER_ROW) | set(LATCHED) | {"/amcl_pose", "/fdd/filter_state"}
        for topic in PER_ROW:
            assert len(seen[topic]) == rows, topic
            stamps = np.array([m.log_time for _, m, _ in seen[topic]])
            assert (np.diff(stamps) > 0).all(), topic
        updates = int(np.sum(table.column("amcl_updated").to_numpy()))
        assert len(seen["/amcl_pose"]) == len(seen["/fdd/filter_state"]) == updates
        start = start_ns(EPOCH)
        for topic in LATCHED:
            ((channel, msg, _),) = seen[topic]
            assert msg.log_time == start
            qos = yaml.safe_load(channel.metadata["offered_qos_profiles"])[0]
            assert qos["durability"] in ("transient_local", TRANSIENT_LOCAL), topic
        for topic, reliability, depth in (("/scan", "best_effort", 5), ("/tf", "reliable", 100),
                                          ("/imu_mobile_base", "best_effort", 5)):  # fmt: skip
            qos = yaml.safe_load(seen[topic][0][0].metadata["offered_qos_profiles"])[0]
            assert qos["reliability"] in (reliability, RELIABILITY[reliability]), topic
            assert qos["depth"] == depth, topic
        for messages in seen.values():  # numbered per channel from 1, as published
            assert [m.sequence for _, m, _ in messages] == list(range(1, len(messages) + 1))
        sim = load_sim_config()
        logged = logged_indices(sim.lidar.n_beams, sim.lidar.n_logged)
        ranges = np.stack(table.column("ranges").to_numpy(zero_copy_only=False))
        codes = np.stack(table.column("range_code").to_numpy(zero_copy_only=False))
        assert ((ranges >= sim.lidar.r_inf) == (codes > 0)).all()
        t = table.column("t").to_numpy()
        for (_, _, raw), (_, _, kept) in zip(seen["/scan"], seen["/scan_filtered"], strict=True):
            # the ideal profile's laser sees no body: the driver's scan is the filtered one
            assert np.array_equal(raw.ranges, kept.ranges, equal_nan=True)
        for i, (_, m, scan) in enumerate(seen["/scan_filtered"]):
            assert scan.header.frame_id == "laser"
            n = len(scan.ranges)
            angles = scan.angle_min + scan.angle_increment * np.arange(n)
            # LaserScan's angles are float32: 2e-8 rad from the true ones at most over 2,000 beams
            np.testing.assert_allclose(angles[logged], beam_angles(n)[logged], atol=1e-6)
            got = np.asarray(scan.ranges, dtype=np.float32)[logged]
            # REP 117: +inf nothing in range, -inf too close, NaN filtered or dropped
            want = np.select([codes[i] == c for c in (1, 2, 3)], [np.inf, -np.inf, np.nan],
                             ranges[i])  # fmt: skip
            assert np.array_equal(got, want, equal_nan=True)
            assert np.isnan(np.delete(np.asarray(scan.ranges), logged)).all()
            assert m.log_time == start + round(t[i] * 1e9)
            assert scan.header.stamp.sec * 10**9 + scan.header.stamp.nanosec == m.log_time
        ((_, _, static),) = seen["/tf_static"]
        frames = {(tr.header.frame_id, tr.child_frame_id) for tr in static.transforms}
        assert ("base_link", "laser") in frames
        # joint positions the rates integrate to, and the truth's own twist
        rates = table.column("wheel_rate_left").to_numpy()
        positions = np.array([d.position[0] for _, _, d in seen["/joint_states"]])
        steps = 0.5 * (rates[1:] + rates[:-1]) * np.diff(t)
        np.testing.assert_allclose(positions, np.r_[0.0, np.cumsum(steps)], atol=1e-9)
        gt = [d.twist.twist for _, _, d in seen["/fdd/ground_truth"]]
        x = table.column("gt_x").to_numpy()
        speed = np.hypot(np.diff(x), np.diff(table.column("gt_y").to_numpy())) / np.diff(t)
        moved = np.hypot([g.linear.x for g in gt[1:]], [g.linear.y for g in gt[1:]])
        np.testing.assert_allclose(moved, speed, atol=1e-9)
        run_meta = json.loads(seen["/fdd/run"][0][2].data)
        assert run_meta["fdd.run_id"] == read_metadata(run).run_id
        labels = [json.loads(d.data)["label"] for _, _, d in seen["/fdd/label"]]
        assert labels == table.column("label").to_pylist()


def test_a_stretch_run_exports_the_drivers_scan_with_the_mast_beside_the_filtered_one(tmp_path):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    from fdd.config.scenario import load_scenario
    from fdd.dataset.batch import plan, run_campaign
    from fdd.sim.robot import body_returns

    sim = load_sim_config(profile="stretch")
    specs = plan([(load_scenario("normal"), 1, 3.0)], sim, seed=1)
    assert run_campaign(specs, tmp_path / "raw", workers=1).ok
    (run,) = (tmp_path / "raw").glob("scenario=*/*.parquet")
    assert read_metadata(run).profile == "stretch" and sim.lidar.occluded
    bag = export_run(run, tmp_path)
    scans: dict[str, list] = {}
    with next(bag.glob("*.mcap")).open("rb") as f:
        for _, channel, _, msg in make_reader(
            f, decoder_factories=[DecoderFactory()]
        ).iter_decoded_messages(topics=["/scan", "/scan_filtered"]):
            scans.setdefault(channel.topic, []).append(np.asarray(msg.ranges))
    raw, kept = (np.stack(scans[t]) for t in ("/scan", "/scan_filtered"))
    body = np.isfinite(body_returns(sim.robot.mjcf, beam_angles(sim.lidar.n_beams)))
    assert body.sum() > 100  # the mast, seen by the beams that meet it
    assert np.isneginf(raw[:, body]).all()  # nearer than range_min (0.08-0.14 m): -inf
    assert np.array_equal(raw[:, ~body], kept[:, ~body], equal_nan=True)
    sector = in_sectors(beam_angles(sim.lidar.n_beams), sim.lidar.occluded)
    logged = np.zeros(sim.lidar.n_beams, bool)
    logged[logged_indices(sim.lidar.n_beams, sim.lidar.n_logged)] = True
    assert np.isnan(kept[:, sector & logged]).all()  # the filter's sector: NaN (REP 117)
    run_ranges = np.stack(read_run(run).column("ranges").to_numpy(zero_copy_only=False))
    assert np.array_equal(read_bag(bag)[0]["ranges"], run_ranges)  # import: the filtered scan


# --- a bag written without fdd's exporter, in Stretch's layout ---------------------------------


def _stretch_bag(
    path: Path,
    *,
    beams: int = 1440,
    scans: int = 51,
    with_scan: bool = True,
    shuffle_odom: bool = False,
    repeat_odom: bool = False,
    jitter_ms: float = 0.0,
    with_map: bool = True,
    with_amcl: bool = True,
    fov: float = 2 * np.pi,
    hz: float = 10.0,
    storage: str = "mcap",
    drop: tuple[str, ...] = (),
) -> dict:
    """A 5 s recording: a 1,440-beam scan at 10 Hz whose range is a known function of the
    angle, /odom at 30 Hz driving at 0.2 m/s with a yaw rate, AMCL's map -> odom on /tf,
    /amcl_pose at 2 Hz, the IMU at 100 Hz, /stretch/cmd_vel, /joint_states and a latched /map."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    P, Q = T["geometry_msgs/msg/Point"], T["geometry_msgs/msg/Quaternion"]
    V = T["geometry_msgs/msg/Vector3"]
    t0 = 1_700_000_000_000_000_000  # a wall-clock epoch, as on a robot

    def header(ns, frame):
        return Header(stamp=Time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id=frame)

    def quat(yaw):
        return Q(x=0.0, y=0.0, z=np.sin(yaw / 2), w=np.cos(yaw / 2))

    def pose(x, y, yaw):
        return T["geometry_msgs/msg/Pose"](position=P(x=x, y=y, z=0.0), orientation=quat(yaw))

    def tr(ns, parent, child, x, y, yaw):
        return T["geometry_msgs/msg/TransformStamped"](
            header=header(ns, parent),
            child_frame_id=child,
            transform=T["geometry_msgs/msg/Transform"](
                translation=V(x=x, y=y, z=0.0), rotation=quat(yaw)
            ),
        )

    truth = {"odom": [], "scan": []}
    plugin = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}[storage]
    with Writer(path, version=9, storage_plugin=plugin) as w:
        c = {
            name: w.add_connection(topic, typ, typestore=ts)
            for name, topic, typ in (
                ("scan", "/scan", "sensor_msgs/msg/LaserScan"),
                ("odom", "/odom", "nav_msgs/msg/Odometry"),
                ("tf", "/tf", "tf2_msgs/msg/TFMessage"),
                ("static", "/tf_static", "tf2_msgs/msg/TFMessage"),
                ("amcl", "/amcl_pose", "geometry_msgs/msg/PoseWithCovarianceStamped"),
                ("imu", "/imu_mobile_base", "sensor_msgs/msg/Imu"),
                ("cmd", "/stretch/cmd_vel", "geometry_msgs/msg/Twist"),
                ("joints", "/joint_states", "sensor_msgs/msg/JointState"),
                ("map", "/map", "nav_msgs/msg/OccupancyGrid"),
                ("other", "/camera/info", "std_msgs/msg/String"),
            )
            if (name != "map" or with_map) and (name != "amcl" or with_amcl) and name not in drop
        }

        def put(name, ns, msg, typ):  # a topic the recording lacks is not written
            if name in c:
                w.write(c[name], ns, ts.serialize_cdr(msg, typ))

        static = T["tf2_msgs/msg/TFMessage"](
            transforms=[tr(t0, "base_link", "laser", 0.004, 0.0, np.pi)]
        )
        put("static", t0, static, "tf2_msgs/msg/TFMessage")
        grid = np.zeros((40, 60), np.int8)
        grid[0, :], grid[:, 0], grid[10:12, 20:25] = 100, 100, 100
        grid[30:, 50:] = -1
        info = T["nav_msgs/msg/MapMetaData"](
            map_load_time=Time(sec=0, nanosec=0),
            resolution=0.1,
            width=60,
            height=40,
            origin=pose(-1.0, -2.0, 0.0),
        )
        put(
            "map",
            t0,
            T["nav_msgs/msg/OccupancyGrid"](header=header(t0, "map"), info=info, data=grid.ravel()),
            "nav_msgs/msg/OccupancyGrid",
        )
        put("other", t0, T["std_msgs/msg/String"](data="ignored"), "std_msgs/msg/String")
        odom_times = t0 + np.arange(0, 5_000_000_000, 33_333_333)
        stamped = odom_times.copy()  # header stamps; recorded in the order of odom_times
        if shuffle_odom:
            stamped[5], stamped[6] = stamped[6], stamped[5]
        if repeat_odom:  # a driver that stamps a burst of two at once
            stamped[6] = stamped[5]
        for ns, hdr in zip(odom_times, stamped, strict=True):
            s = (ns - t0) / 1e9
            x, y, yaw = 0.2 * s, 0.0, 0.3 * s
            truth["odom"].append((ns, x, y, yaw))
            tw = T["geometry_msgs/msg/TwistWithCovariance"](
                twist=T["geometry_msgs/msg/Twist"](
                    linear=V(x=0.2, y=0.0, z=0.0), angular=V(x=0.0, y=0.0, z=0.3)
                ),
                covariance=np.zeros(36),
            )
            odom = T["nav_msgs/msg/Odometry"](
                header=header(int(hdr), "odom"),
                child_frame_id="base_link",
                pose=T["geometry_msgs/msg/PoseWithCovariance"](
                    pose=pose(x, y, yaw), covariance=np.zeros(36)
                ),
                twist=tw,
            )
            put("odom", int(ns), odom, "nav_msgs/msg/Odometry")
            # AMCL publishes map -> odom: without it, no pose in the map.
            located = [tr(int(ns), "map", "odom", 1.0, 2.0, 0.5)] if with_amcl else []
            tf = T["tf2_msgs/msg/TFMessage"](
                transforms=[tr(int(ns), "odom", "base_link", x, y, yaw), *located]
            )
            put("tf", int(ns), tf, "tf2_msgs/msg/TFMessage")
        for k in range(0, 5000, 10):  # IMU at 100 Hz
            ns = t0 + k * 1_000_000
            imu = T["sensor_msgs/msg/Imu"](
                header=header(ns, "imu_mobile_base"),
                orientation=quat(0.0),
                orientation_covariance=np.r_[-1.0, np.zeros(8)],
                angular_velocity=V(x=0.0, y=0.0, z=0.3),
                angular_velocity_covariance=np.zeros(9),
                linear_acceleration=V(x=0.01 * k, y=0.0, z=9.81),
                linear_acceleration_covariance=np.zeros(9),
            )
            put("imu", ns, imu, "sensor_msgs/msg/Imu")
        for k in range(10):  # AMCL at 2 Hz
            ns = t0 + k * 500_000_000
            cov = np.zeros(36)
            cov[0], cov[7], cov[35] = 0.01 * (k + 1), 0.02, 0.003
            amcl = T["geometry_msgs/msg/PoseWithCovarianceStamped"](
                header=header(ns, "map"),
                pose=T["geometry_msgs/msg/PoseWithCovariance"](
                    pose=pose(1.0 + k, 2.0, 0.1), covariance=cov
                ),
            )
            put("amcl", ns, amcl, "geometry_msgs/msg/PoseWithCovarianceStamped")
        full = fov >= 2 * np.pi  # a 360-degree laser's last beam stops one step short
        inc = fov / beams if full else fov / (beams - 1)
        angles = -fov / 2 + inc * np.arange(beams)
        truth["angles"] = angles
        for k in range(scans if with_scan else 0):
            ns = t0 + round(k * 1e9 / hz) + 3_000_000  # the driver stamps 3 ms after the grid
            if jitter_ms and 0 < k < scans - 1:  # and its period wanders
                ns += int(1e6 * jitter_ms * np.sin(1.7 * k))
            r = (2.0 + np.cos(angles) + 0.01 * k).astype(np.float32)
            r[:10] = np.inf  # no return
            r[10:20] = np.nan  # erroneous
            r[20:30] = 0.05  # below range_min
            r[30:40] = 30.0  # beyond range_max
            truth["scan"].append(r)
            scan = T["sensor_msgs/msg/LaserScan"](
                header=header(ns, "laser"),
                angle_min=float(angles[0]),
                angle_max=float(angles[-1]),
                angle_increment=inc,
                time_increment=0.0,
                scan_time=1.0 / hz,
                range_min=0.15,
                range_max=12.0,
                ranges=r,
                intensities=np.zeros(0, np.float32),
            )
            put("scan", ns, scan, "sensor_msgs/msg/LaserScan")
            put(
                "cmd",
                ns,
                T["geometry_msgs/msg/Twist"](
                    linear=V(x=0.2, y=0.0, z=0.0), angular=V(x=0.0, y=0.0, z=0.3)
                ),
                "geometry_msgs/msg/Twist",
            )
            js = T["sensor_msgs/msg/JointState"](
                header=header(ns, ""),
                name=["joint_lift", "joint_right_wheel", "joint_left_wheel"],
                position=np.zeros(3),
                velocity=np.array([0.0, 2.5, 1.5]),
                effort=np.zeros(0),
            )
            put("joints", ns, js, "sensor_msgs/msg/JointState")
    return truth


def test_a_plain_rosbags_stretch_bag_imports_by_angle_and_time(tmp_path):
    truth = _stretch_bag(tmp_path / "stretch")
    cols, meta = read_bag(tmp_path / "stretch")
    sim = load_sim_config(profile="stretch")
    assert meta.rows == 51 and meta.scenario == "recorded" and meta.cls == "unknown"
    np.testing.assert_allclose(cols["t"], np.arange(51) / 10)
    # Scans: the nearest of the 1,440 beams to each logged angle; invalid readings -> r_inf.
    target = beam_angles(sim.lidar.n_beams)[logged_indices(sim.lidar.n_beams, sim.lidar.n_logged)]
    inc = 2 * np.pi / 1440
    nearest = np.rint((target + np.pi) / inc).astype(int) % 1440
    for k in (0, 25, 50):
        want = truth["scan"][k][nearest]
        want = np.where(np.isfinite(want) & (want >= 0.15) & (want <= 12.0), want, sim.lidar.r_inf)
        assert np.array_equal(cols["ranges"][k], want.astype(np.float32))
    assert (cols["ranges"][:, :3] == sim.lidar.r_inf).all()  # the first beams were invalid
    # REP 117 as the driver said it: +inf and beyond range_max nothing in range, NaN invalid,
    # below range_min too close
    raw_code = np.zeros(1440, np.uint8)
    raw_code[:10], raw_code[10:20], raw_code[20:30], raw_code[30:40] = 1, 3, 2, 1
    assert (cols["range_code"] == raw_code[nearest]).all()
    assert set(np.unique(cols["range_code"])) == {0, 1, 2, 3}
    # Every other topic as of each row: its latest message stamped at or before the row.
    odom = np.array(truth["odom"])
    for k in (0, 7, 50):
        row_ns = truth["odom"][0][0] + 3_000_000 + k * 10**8  # rows start at the first scan
        j = np.searchsorted(odom[:, 0], row_ns, side="right") - 1
        np.testing.assert_allclose([cols["tf_x"][k], cols["tf_yaw"][k]], odom[j, [1, 3]], atol=1e-9)
    np.testing.assert_allclose(cols["wheel_rate_left"], 1.5)  # found by joint name
    np.testing.assert_allclose(cols["wheel_rate_right"], 2.5)
    np.testing.assert_allclose(cols["amcl_x"][[0, 4, 5, 50]], [1.0, 1.0, 2.0, 10.0])
    np.testing.assert_allclose(cols["amcl_cov_trace"][0], 0.01 + 0.02 + 0.003)
    np.testing.assert_allclose(cols["map_x"][0], 1.0 + np.cos(0.5) * cols["tf_x"][0], atol=1e-9)
    assert meta.start_pose == pytest.approx((1.0, 2.0, 0.5))
    assert meta.recorded["laser"] == pytest.approx([0.004, 0.0, np.pi])
    assert meta.recorded["scan"]["beams"] == 1440
    # What the bag cannot give is null and named.
    for name in (
        "gt_x",
        "odom_x",
        "label",
        "labels",
        "fault_active",
        "particle_count",
        "n_eff",
        "amcl_updated",
        "nav_state",
        "cmd_wheel_left",
        "collision",
    ):
        assert name in meta.missing, name
    for name in ("tf_x", "map_x", "amcl_x", "imu_acc_x", "cmd_v", "wheel_rate_left"):
        assert name not in meta.missing, name


@pytest.mark.parametrize(
    "beams,fov_deg,hz,storage",
    [(1081, 270, 40.0, "mcap"), (360, 360, 5.0, "sqlite3"), (720, 180, 15.0, "mcap")],
    ids=["hokuyo-270deg-40Hz", "360beams-5Hz-sqlite3", "180deg-15Hz"],
)
def test_other_lasers_import_by_angle_and_time(tmp_path, beams, fov_deg, hz, storage):
    # A Hokuyo UST-10LX's layout (1,081 beams over 270 deg at 40 Hz), a slow 360-beam scanner
    # in SQLite3, a half-circle one: every scan by angle onto the logged beams, on 10 Hz rows
    fov = np.deg2rad(fov_deg)
    n = int(5 * hz) + 1
    truth = _stretch_bag(tmp_path / "b", beams=beams, scans=n, fov=fov, hz=hz, storage=storage)
    cols, meta = read_bag(tmp_path / "b")
    assert meta.rows == 51 and meta.recorded["storage"] == storage
    assert meta.recorded["scan"]["beams"] == beams
    assert meta.recorded["scan"]["rate_hz"] == pytest.approx(hz, rel=1e-3)
    sim = load_sim_config(profile="stretch")
    target = beam_angles(sim.lidar.n_beams)[logged_indices(sim.lidar.n_beams, sim.lidar.n_logged)]
    angles = truth["angles"]
    inc = angles[1] - angles[0]
    covered = (
        np.abs(np.angle(np.exp(1j * (target - angles.mean())))) <= np.deg2rad(fov_deg) / 2 + inc / 2
    )
    codes = cols["range_code"]
    assert (codes[:, ~covered] == 3).all() and (
        cols["ranges"][:, ~covered] == sim.lidar.r_inf
    ).all()
    # each row's scan: the latest stamped up to half a row after its grid time
    scan_of_row = np.minimum(np.floor((np.arange(51) / 10 + 0.05) * hz + 1e-9), int(5 * hz))
    ok = covered[None, :] & (codes == 0)
    offset = np.nanmedian(
        np.where(ok, cols["ranges"] - 2 - np.cos(target), np.nan), axis=1
    )  # r = 2 + cos(angle) + 0.01 k; the nearest beam is within half a step of the target
    np.testing.assert_allclose(offset, 0.01 * scan_of_row, atol=inc + 1e-3)


def test_scans_that_jitter_about_the_grid_each_fill_their_own_row(tmp_path):
    truth = _stretch_bag(tmp_path / "jitter", jitter_ms=30.0)
    cols, meta = read_bag(tmp_path / "jitter")
    assert meta.rows == 51
    # r = 2 + cos(theta) + 0.01 k: the offset of each row's scan names the scan it took
    sim = load_sim_config(profile="stretch")
    target = beam_angles(sim.lidar.n_beams)[logged_indices(sim.lidar.n_beams, sim.lidar.n_logged)]
    offset = np.nanmedian(
        np.where(cols["ranges"] < 12, cols["ranges"] - 2 - np.cos(target), np.nan), axis=1
    )
    np.testing.assert_allclose(offset, 0.01 * np.arange(51), atol=2e-3)
    assert len(truth["scan"]) == 51


def test_an_imported_recording_is_diagnosed_with_undefined_features_named(
    tmp_path, demo_experiment
):
    _stretch_bag(tmp_path / "stretch", scans=101)
    out = tmp_path / "diag"
    result = CliRunner().invoke(
        app,
        ["diagnose", str(tmp_path / "stretch"), "--exp", str(demo_experiment), "--out", str(out)],
    )
    assert result.exit_code == 0, result.output
    assert "stretch: " in result.stdout and "windows" in result.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["agreement"] is None and "label" in summary["missing_columns"]
    assert (out / "timeline.png").stat().st_size > 0 and (out / "predictions.csv").exists()
    run = CliRunner().invoke(
        app, ["import", str(tmp_path / "stretch"), "--out", str(tmp_path / "d")]
    )
    assert run.exit_code == 0, run.output
    features = CliRunner().invoke(
        app, ["features", "--data", str(tmp_path / "d"), "--out", str(tmp_path / "w.parquet")]
    )
    assert features.exit_code == 2 and "labels" in features.output


@pytest.mark.parametrize(
    "with_map,drop",
    [(True, ()), (False, ("imu", "joints", "cmd", "static"))],
    ids=["map-no-amcl", "scan-and-odometry-only"],
)
def test_a_bag_without_localisation_is_diagnosed_with_its_undefined_features_named(
    tmp_path, demo_experiment, with_map, drop
):
    # Many robots record no /amcl_pose and no map -> odom (and some no /map, IMU, wheels,
    # commands or laser mount): what reads them is NaN and named, never a traceback (once:
    # NaN poses cast to grid cells).
    _stretch_bag(tmp_path / "bare", scans=101, with_map=with_map, with_amcl=False, drop=drop)
    out = tmp_path / "diag"
    result = CliRunner().invoke(
        app, ["diagnose", str(tmp_path / "bare"), "--exp", str(demo_experiment), "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    gone = {"map_x", "amcl_x"} | ({"imu_acc_x", "wheel_rate_left", "cmd_v"} if drop else set())
    assert gone <= set(summary["missing_columns"])
    undefined = summary["undefined_features"]
    assert undefined and all(f in result.output for f in undefined)
    family = {f: pool()[f].family for f in undefined}
    assert "map" in family.values() or "pose" in family.values(), family


def test_diagnose_reports_the_alarms_of_an_exported_run(exported, demo_experiment, tmp_path):
    _, bag, _ = next(p for p in exported if read_metadata(p[0]).cls == "Lidar_Offset")
    result = CliRunner().invoke(
        app, ["diagnose", str(bag), "--exp", str(demo_experiment), "--out", str(tmp_path / "d")]
    )
    assert result.exit_code == 0, result.output
    assert "Lidar_Offset: raised 8.9 s, active at the end" in result.stdout
    assert "agreement with the labels" in result.stdout
    frame = pq.read_table(tmp_path / "d" / "predictions.parquet").to_pandas()
    assert (frame["label"] == "Lidar_Offset").all()


def test_diagnose_writes_the_source_with_its_alarms_on_diagnostics(
    exported, demo_experiment, tmp_path
):
    """--bag-out: every message of the source bag again, and one DiagnosticArray a window,
    read with the independent MCAP reader: ERROR on the LiDAR while its alarm is active."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    _, bag, _ = next(p for p in exported if read_metadata(p[0]).cls == "Lidar_Offset")
    out = tmp_path / "bags"
    args = ["diagnose", str(bag), "--exp", str(demo_experiment), "--out", str(tmp_path / "d"),
            "--bag-out", str(out)]  # fmt: skip
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    frame = pq.read_table(tmp_path / "d" / "predictions.parquet").to_pandas()

    def topics(path: Path) -> dict[str, list]:
        seen: dict[str, list] = {}
        with next(path.glob("*.mcap")).open("rb") as f:
            reader = make_reader(f, decoder_factories=[DecoderFactory()])
            for _, channel, message, decoded in reader.iter_decoded_messages():
                seen.setdefault(channel.topic, []).append((message, decoded))
        return seen

    source, written = topics(bag), topics(next(out.iterdir()))
    diagnostics = written.pop("/diagnostics")
    assert {t: len(v) for t, v in written.items()} == {t: len(v) for t, v in source.items()}
    assert len(diagnostics) == len(frame)
    for (message, msg), (_, w) in zip(diagnostics, frame.iterrows(), strict=True):
        assert message.log_time == start_ns(EPOCH) + round(w["t_end"] * 1e9)
        lidar = {s.name: s for s in msg.status}["fdd: LiDAR"]
        values = {kv.key: kv.value for kv in lidar.values}
        assert values["class"] == w["alarm"] and lidar.level == (2 if w["alarm"] != "Normal" else 0)
    assert (frame["alarm"] == "Lidar_Offset").any()
    again = CliRunner().invoke(app, args)
    assert again.exit_code == 2 and "exists" in again.output  # never overwritten


@pytest.mark.parametrize(
    "case,needle",
    [
        ("missing", "no such"),
        ("corrupt", "unreadable bag"),
        ("no_scan", "no scans on /scan"),
        ("unordered", "goes back"),
        ("repeated", "one stamp"),
    ],
)
def test_bad_bags_give_one_clear_line_and_exit_2(tmp_path, demo_experiment, case, needle):
    bag = tmp_path / "bag"
    if case == "corrupt":
        _stretch_bag(bag, scans=5)
        mcap = next(bag.glob("*.mcap"))
        mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])
    elif case == "no_scan":
        _stretch_bag(bag, with_scan=False)
    elif case == "unordered":
        _stretch_bag(bag, scans=5, shuffle_odom=True)
    elif case == "repeated":
        _stretch_bag(bag, scans=5, repeat_odom=True)
    for command in (
        ["import", str(bag), "--out", str(tmp_path / "o")],
        ["diagnose", str(bag), "--exp", str(demo_experiment), "--out", str(tmp_path / "d")],
    ):
        result = CliRunner().invoke(app, command)
        assert result.exit_code == 2, result.output
        assert needle in result.output and len(result.output.strip().splitlines()) == 1


def test_export_refuses_bad_input_in_one_line(tmp_path, demo_raw):
    run = next(demo_raw.glob("scenario=normal/*.parquet"))
    for args, needle in (
        ([str(tmp_path / "nope.parquet")], "no such run file"),
        ([str(run), "--storage", "zip"], "mcap"),
        ([str(run), "--distro", "noetic"], "humble"),
    ):
        result = CliRunner().invoke(app, ["export", *args, "--out", str(tmp_path / "b")])
        assert result.exit_code == 2 and needle in result.output, result.output
    garbage = tmp_path / "g.parquet"
    garbage.write_bytes(b"not parquet")
    result = CliRunner().invoke(app, ["export", str(garbage), "--out", str(tmp_path / "b")])
    assert result.exit_code == 2 and "not a readable Parquet run file" in result.output
    with pytest.raises(BagError):
        read_bag(tmp_path)


def test_a_bad_topics_file_names_the_field_in_one_line(tmp_path):
    from fdd.paths import CONFIG_DIR

    good = (CONFIG_DIR / "ros" / "topics.yaml").read_text()
    for text, needle in (
        (good.replace("profile: stretch", "profile: moon"), "profile"),
        (good.replace("scan: /scan", "scan: scan"), "topics.scan"),
        (good.replace("occupied_threshold: 65", "occupied_threshold: 0"), "occupied_threshold"),
    ):
        path = tmp_path / "topics.yaml"
        path.write_text(text)
        result = CliRunner().invoke(
            app, ["import", str(tmp_path), "--out", str(tmp_path / "o"), "--topics", str(path)]
        )
        assert result.exit_code == 2 and needle in result.output, result.output
        assert len(result.output.strip().splitlines()) == 1
