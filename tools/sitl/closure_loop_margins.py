#!/usr/bin/env python3
"""Stability margins of ``fly --closure-loop`` on a linear model of PX4's position loop.

The closure loop shifts the centre's position setpoint by ``c`` and feeds ``c'`` forward in
the velocity setpoint, with ``c' = -k_i e`` (e: the gripper's error). What PX4 makes of that
shift, per horizontal axis, is its cascade as fly configures it (docs/flying-px4.md):

    v_sp = c' + K_p (c - p)                      MPC_XY_P 2 (MPC_Z_P 1.5)
    a_sp = K_v (v_sp - v) + K_vi int(..) + K_vd d/dt(..)   MPC_XY_VEL_P/I/D_ACC 5, 2, 0.3 (z: 8, 3, 0)
    a    = a_sp e^{-T s} / (tau s + 1)           tau: the thrust axis' lag behind its setpoint
                                                 (110-125 ms measured, section 16; vertical: the
                                                 rotors' 40 ms), T: telemetry and setpoint delay

and the gripper, ``|z_G|`` = rho |cos beta| below the centre, swings back as the vehicle tilts to
accelerate: x_G = x - (|z_G| / g) x'' (a pair of zeros at +-sqrt(g / |z_G|), 5.7 rad/s here: above
it the gripper moves against the centre). The loop gain is L = (k_i / s) G(s) (1 + |z_G| w^2 / g)
horizontally. Prints crossover, phase margin and gain margin for a range of k_i.

    python3 tools/sitl/closure_loop_margins.py
"""
from __future__ import annotations

import math

import numpy as np

W = np.logspace(-1, 2, 20000)


def px4_response(w: np.ndarray, kp: float, kv: float, kvi: float, kvd: float, tau: float, delay: float) -> np.ndarray:
    """p / c of PX4's cascade with c' fed forward (see the module doc)."""
    s = 1j * w
    lag = np.exp(-delay * s) / (tau * s + 1.0)
    velocity = (kv + kvi / s + kvd * s) * lag
    return velocity * (s + kp) / (s * s + velocity * (s + kp))


def margins(ki: float, response: np.ndarray, swing: float) -> tuple:
    """(crossover rad/s, phase margin deg, phase-crossover rad/s, gain margin) of (ki/s) G (1 + swing w^2)."""
    loop = ki / (1j * W) * response * (1.0 + swing * W * W)
    phase = np.unwrap(np.angle(loop))
    above = np.where(np.abs(loop) >= 1.0)[0]
    ic = int(above[-1]) if len(above) else 0
    ip = int(np.argmin(np.abs(phase + math.pi)))
    return W[ic], 180.0 + math.degrees(phase[ic]), W[ip], 1.0 / abs(loop[ip])


def main() -> None:
    rho, beta, g = 0.35, 2.6, 9.81  # the examples' gripper
    z_g = rho * abs(math.cos(beta))
    axes = {"horizontal (MPC_XY_P 2, VEL 5/2/0.3)": (dict(kp=2.0, kv=5.0, kvi=2.0, kvd=0.3), z_g / g,
                                                     [(0.12, 0.03), (0.08, 0.03)]),
            "vertical (MPC_Z_P 1.5, VEL 8/3/0)": (dict(kp=1.5, kv=8.0, kvi=3.0, kvd=0.0), 0.0, [(0.04, 0.03)])}
    print(f"gripper {z_g:.3f} m below the centre: its swing's zeros at {math.sqrt(g / z_g):.1f} rad/s")
    for name, (gains, swing, lags) in axes.items():
        for tau, delay in lags:
            response = px4_response(W, tau=tau, delay=delay, **gains)
            print(f"{name}, tau {tau * 1000:.0f} ms, delay {delay * 1000:.0f} ms: |G| peaks at "
                  f"{np.abs(response).max():.2f} ({W[np.argmax(np.abs(response))]:.1f} rad/s)")
            for ki in (1.0, 1.5, 2.0, 2.5, 3.0, 4.0):
                wc, pm, wp, gm = margins(ki, response, swing)
                print(f"  k_i {ki:3.1f} 1/s: crossover {wc:4.2f} rad/s, phase margin {pm:5.0f} deg, "
                      f"gain margin {gm:4.2f} (at {wp:.1f} rad/s)")


if __name__ == "__main__":
    main()
