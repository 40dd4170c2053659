"""What the base's accelerometer reads while the drive ramps the wheels (docs/realism.md, IMU).

    python scripts/drive_shaking.py [--profile stretch]

The robot alone on the floor of its world, both wheels ramped from rest at the drive's
acceleration limit as the simulator ramps them: a new wheel-rate target at each encoder tick
(``DiffDrive.apply``), physics in between. Prints the chassis' mean forward acceleration over
the ramp, the accelerometer's x reading at each physics step of one encoder period (the same
at every period of the ramp), and what the 10 Hz rows, sampled at one phase of that period,
read.
"""

from __future__ import annotations

import argparse
import sys

import mujoco
import numpy as np

from fdd.config.sim import load_sim_config
from fdd.errors import FddError
from fdd.sim.clock import EventClock
from fdd.sim.robot import DiffDrive, RobotHandles, place_robot
from fdd.sim.world import make_world


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--profile", default="stretch")
    args = parser.parse_args()
    try:
        cfg = load_sim_config(profile=args.profile)
    except FddError as exc:
        sys.exit(f"drive_shaking: {exc}")
    world = make_world(cfg)
    m, d = world.model, mujoco.MjData(world.model)
    h = RobotHandles.from_model(m)
    place_robot(m, d, h, world.layout.start_pose)
    r = cfg.rates
    clock = EventClock.from_rates(cfg.physics.timestep, r.encoder_hz, r.control_hz, r.lidar_hz)
    drive = DiffDrive(h, cfg.robot.max_wheel_speed, cfg.robot.max_wheel_accel)
    drive.command(cfg.robot.max_wheel_speed, 0.0)
    ramp_steps = int(0.8 * cfg.robot.max_wheel_speed / cfg.robot.max_wheel_accel / clock.dt)
    settle = 40 * clock.encoder_every  # steps at rest first: the contacts settle
    acc, speed = [], []
    for k in range(settle + ramp_steps):
        if k >= settle and k % clock.encoder_every == 0:
            drive.apply(d, clock.encoder_every * clock.dt)
        mujoco.mj_step(m, d)
        acc.append(d.sensordata[h.acc_adr])
        yaw = world.layout.start_pose[2]
        v = d.qvel[h.free_qvel : h.free_qvel + 2]
        speed.append(np.cos(yaw) * v[0] + np.sin(yaw) * v[1])
    acc, speed = np.array(acc[settle:]), np.array(speed[settle:])
    mean = (speed[-1] - speed[0]) / ((len(speed) - 1) * clock.dt)
    period = acc[-clock.encoder_every * 3 : -clock.encoder_every * 2]
    rows = acc[clock.lidar_every - 1 :: clock.lidar_every]
    print(f"profile {args.profile}: wheels ramped at {cfg.robot.max_wheel_accel:g} m/s^2, a target "
          f"every {clock.encoder_every} physics steps of {clock.dt * 1e3:g} ms")  # fmt: skip
    print(f"chassis forward acceleration over the ramp: {mean:.3f} m/s^2")
    print(
        "accelerometer x over one encoder period (m/s^2): " + " ".join(f"{a:+.2f}" for a in period)
    )
    print(f"its mean over the ramp: {acc.mean():.3f} m/s^2")
    print(f"the 10 Hz rows' samples: {np.round(rows, 3).tolist()}")


if __name__ == "__main__":
    main()
