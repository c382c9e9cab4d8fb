#!/usr/bin/env python3
"""The lecture-10 animation (differential drive, a = 0.2 m, d = 0.5 m, wheels 0.5 and
0.2 rad/s from (0.5, 0.5) at 45 degrees, dt = 0.1 s for 100 s, axis [-1 3 -1 3]) drawn with
numpy and matplotlib as a user would script it: MATLAB's loop (Euler, eta += dt J(psi) W omega),
then for every STRIDE-th step `fill` the robot and `plot` the path so far, one 800 x 800 PNG per
drawn step. wmr's benchmark times this script against `wmr run` on the same machine.

Usage: python3 lecture_frames.py OUTDIR [STRIDE]   (needs numpy and matplotlib)
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def simulate(dt=0.1, duration=100.0, a=0.2, d=0.5, wheels=(0.5, 0.2)):
    steps = int(round(duration / dt))
    pose = np.empty((steps + 2, 3))
    pose[0] = (0.5, 0.5, np.pi / 4)
    W = np.array([[a / 2, a / 2], [0.0, 0.0], [-a / (2 * d), a / (2 * d)]])
    zeta = W @ np.asarray(wheels)
    for k in range(steps + 1):
        c, s = np.cos(pose[k, 2]), np.sin(pose[k, 2])
        J = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        pose[k + 1] = pose[k] + dt * (J @ zeta)
    return pose[: steps + 1]


def main():
    out = sys.argv[1]
    stride = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    os.makedirs(out, exist_ok=True)
    pose = simulate()
    length, width = 0.4, 2 * 0.5
    body = np.array(
        [[-1, 1, 1, -1, -1], [-1, -1, 1, 1, -1]], dtype=float
    ) * np.array([[length / 2], [width / 2]])
    fig, ax = plt.subplots(figsize=(8, 8), dpi=100)
    for n, k in enumerate(range(0, len(pose), stride)):
        ax.cla()
        x, y, psi = pose[k]
        R = np.array([[np.cos(psi), -np.sin(psi)], [np.sin(psi), np.cos(psi)]])
        corners = R @ body
        ax.fill(corners[0] + x, corners[1] + y, "g", label="MR")
        ax.plot(pose[: k + 1, 0], pose[: k + 1, 1], "b-", label="Path")
        ax.axis([-1, 3, -1, 3])
        ax.set_aspect("equal")
        ax.grid(True)
        ax.legend()
        ax.set_xlabel("x, [m]")
        ax.set_ylabel("y, [m]")
        fig.savefig(os.path.join(out, f"frame_{n:04d}.png"))
    plt.close(fig)


if __name__ == "__main__":
    main()
