#!/usr/bin/python3
"""A motion computed in Python, driving the C++ device and firmware: a rest-to-rest yaw of 45 deg and back
at 0.5 Hz, while the unit sits tilted 10 deg about its x axis. The scenario still names a motion (the file
must be valid), but this node's motion is the truth of the run.

    PYTHONPATH=harness/python:build/python build/bin/hil run scenarios/rotation_60deg_1hz.yaml \\
        --node rig=docs/examples/python_rig.py --out runs/python-rig
"""
import math
import sys

from hil.node import Kinematics, Motion, rotate_into_device, run_rig

G = 9.80665


def quaternion_multiply(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw)


class TiltedYaw(Motion):
    """ψ(t) = A/2 (1 − cos 2πft) about the world's z, after a fixed tilt of the unit about its own x."""

    def __init__(self, amplitude_deg=45.0, frequency_hz=0.5, tilt_deg=10.0, temperature_c=25.0):
        self.a = math.radians(amplitude_deg)
        self.w = 2 * math.pi * frequency_hz
        half = math.radians(tilt_deg) / 2
        self.tilt = (math.cos(half), math.sin(half), 0.0, 0.0)
        self.temperature_c = temperature_c

    def kinematics(self, t_s):
        psi = self.a / 2 * (1 - math.cos(self.w * t_s))
        rate = self.a / 2 * self.w * math.sin(self.w * t_s)
        accel = self.a / 2 * self.w ** 2 * math.cos(self.w * t_s)
        yaw = (math.cos(psi / 2), 0.0, 0.0, math.sin(psi / 2))
        q = quaternion_multiply(yaw, self.tilt)  # device → world
        # ω and α about the world's z, seen in the device frame; the device's origin does not move.
        omega = rotate_into_device(q, (0.0, 0.0, rate))
        alpha = rotate_into_device(q, (0.0, 0.0, accel))
        force = rotate_into_device(q, (0.0, 0.0, G))  # Rᵀ(a − g) with a = 0, g = (0, 0, −G)
        return Kinematics((0.0, 0.0, 0.0), q, omega, alpha, force, self.temperature_c)


if __name__ == "__main__":
    sys.exit(run_rig(TiltedYaw()))
