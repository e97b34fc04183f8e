#!/usr/bin/env python3
"""A trocar path for the four-arm gantry: each instrument's tip circles 8 cm below its port while the
shaft stays in the fulcrum; the joints are solved at 100 Hz from the arm's home and plotted.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/gantry_trocar_path.py [--config FILE] [--out DIR]
"""
import argparse
import math
import pathlib

import numpy as np

import fulcrum
from fulcrum import io, kinematics as k


def circle_path(arm_config, seconds=4.0, rate=100.0, depth=0.08, radius=0.01):
    """Tip positions (n, 3): a circle of `radius` about the point `depth` down the port axis."""
    axis = arm_config.port_axis
    centre = arm_config.trocar.fulcrum + depth * axis
    u = np.cross(axis, [0.0, 0.0, 1.0])
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    t = np.arange(0.0, seconds, 1.0 / rate)
    phase = 2 * math.pi * t / seconds
    return t, centre + radius * (np.outer(np.cos(phase), u) + np.outer(np.sin(phase), v))


def solve_path(config, name, points):
    """Joints (n, 6) and instrument joints (n, 4) along the points, each solve seeded by the last."""
    a = config.arm(name)
    arm = config.make_arm(name)
    q_robot, q_instrument = a.home
    robot, instrument, errors = [], [], []
    for p in points:
        T = a.trocar.straight_tip(p)
        q_robot, q_instrument = arm.solve(T, 0.0, q_robot, q_instrument)
        robot.append(q_robot)
        instrument.append(q_instrument)
        errors.append(arm.fulcrum_error(q_robot, q_instrument))
    return np.array(robot), np.array(instrument), max(errors)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", help="a fulcrum-system JSON file (default: the paper's gantry)")
    parser.add_argument("--out", default="out/python_gantry", help="where the figure goes")
    parser.add_argument("--no-figure", action="store_true", help="solve and report only")
    args = parser.parse_args()
    config = io.load_system_config(args.config) if args.config else k.SystemConfig.paper_default()
    results = {}
    for a in config.arms:
        if a.tool != "instrument":
            continue
        t, points = circle_path(a)
        robot, instrument, worst = solve_path(config, a.name, points)
        step = np.abs(np.diff(robot, axis=0)).max()
        print(f"{a.name}: {len(t)} poses solved, fulcrum error <= {worst:.1e} m, largest joint step {step:.4f} rad")
        results[a.name] = (t, robot)
    if args.no_figure:
        return
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(len(results), 1, figsize=(8, 2.6 * len(results)), sharex=True)
    for ax, (name, (t, robot)) in zip(np.atleast_1d(axes), results.items()):
        for j in range(6):
            ax.plot(t, np.degrees(robot[:, j]), label=f"J{j + 1}")
        ax.set_ylabel(f"{name} [deg]")
        ax.grid(True, alpha=0.3)
    np.atleast_1d(axes)[0].legend(ncol=6, fontsize=8, loc="upper right")
    np.atleast_1d(axes)[-1].set_xlabel("time [s]")
    fig.suptitle(f"fulcrum {fulcrum.__version__}: a 1 cm circle 8 cm below each port, shaft through the fulcrum")
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out / "gantry_trocar_path.png", dpi=110)
    print(f"wrote {out / 'gantry_trocar_path.png'}")


if __name__ == "__main__":
    main()
