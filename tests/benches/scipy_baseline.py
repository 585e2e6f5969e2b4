#!/usr/bin/env python3
"""The solver benches' problems in scipy's solve_ivp, timed on this machine: the baseline of
tests/benches/README.md, "Solver". Not part of the test suite (which has no Python).

    pip install scipy numpy        # once
    python3 tests/benches/scipy_baseline.py [--repeats 7]

Problems (the same equations as src/model/quarter_car.rs and src/model/flywheel.rs, the same
inputs as tests/benches/physics.rs):
  variable_step_5s: the Table 3 car with the Table 4 variable inerter (quasi-static sliders,
    b(omega) from Eqs 2-8, at the stop from the stop speed on) on the 0.1 m step, 5 s sampled
    at 1 kHz (t_eval), rtol 1e-9, atol 1e-12;
  passive_step_5s: the same with a passive 6 kg inerter.
For each, RK45 and DOP853 at the same tolerances: the median CPU time of the repeats (after one
warm-up run), the evaluations (nfev), and the RMS body acceleration as a check that the
problem is ours (compare with `inerterlab` Table 6: 2.0046 m/s^2 without inerter).

scipy integrates b(omega)'s corner at the stop speed as it comes (no event location); ours
locates it. The right-hand side is plain Python on floats (numpy per call would be slower).
"""

import argparse
import math
import statistics
import time

import numpy as np
from scipy.integrate import solve_ivp

# Table 3 (quarter car) and Table 4 (flywheel), SI units.
MS, MU, K, C, KT = 317.5, 45.4, 22000.0, 1500.0, 192000.0
RHO, DO, DI, A, L, T, P, KS, N = 1240.0, 0.10, 0.02, 0.005, 0.04, 0.03, 0.05, 1030.0, 4
STEP = 0.1

SCREW = 2.0 * math.pi / P
GAIN = SCREW**2  # Eq 2
SLIDER_MASS = RHO * math.pi * T**3 / 6.0
REST_RADIUS = DI / 2.0 + A + T / 2.0
TRAVEL = L - T / 2.0
DISC = RHO * math.pi * T / 32.0 * (DO**4 - DI**4)  # Eq 4
SLOT = RHO * L * T * T * ((L * L + T * T) / 12.0 + (DI / 2.0 + A + L / 2.0) ** 2)  # Eq 5
FIXED = DISC - N * SLOT
STOP_SPEED = math.sqrt(KS * TRAVEL / (SLIDER_MASS * (REST_RADIUS + TRAVEL)))


def inertance_at(e):
    """b = (2 pi / p)^2 (J_fixed + n m [t^2/10 + (r_0 + e)^2]) (Eqs 2, 3, 6)."""
    return GAIN * (FIXED + N * SLIDER_MASS * (T * T / 10.0 + (REST_RADIUS + e) ** 2))


B_MAX = inertance_at(TRAVEL)


def variable_inertance(omega):
    """Eq 7 below the stop speed, the stop's b from it on (Eq 8)."""
    if omega >= STOP_SPEED:
        return B_MAX
    centrifugal = RHO * math.pi * T**3 * omega * omega
    e = centrifugal / (6.0 * KS - centrifugal) * REST_RADIUS
    return inertance_at(e)


def car(inertance):
    def rhs(_t, y):
        zs, vs, zu, vu = y
        b = inertance(SCREW * abs(vu - vs))
        suspension = K * (zu - zs) + C * (vu - vs)
        tire = KT * (STEP - zu)
        det = MS * MU + b * (MS + MU)
        body = (MU * suspension + b * tire) / det
        wheel = (MS * (tire - suspension) + b * tire) / det
        return [vs, body, vu, wheel]

    return rhs


def body_acceleration(rhs, ts, ys):
    return np.array([rhs(t, y)[1] for t, y in zip(ts, ys.T)])


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    times = np.arange(5001) / 1000.0
    problems = [
        ("variable_step_5s", car(variable_inertance)),
        ("passive_step_5s", car(lambda _omega: 6.0)),
    ]
    print("problem, method, median CPU s, min CPU s, nfev, RMS body acceleration m/s^2")
    for name, rhs in problems:
        for method in ["RK45", "DOP853"]:
            cpu = []
            result = None
            for i in range(args.repeats + 1):
                start = time.process_time()
                result = solve_ivp(rhs, (0.0, 5.0), [0.0] * 4, method=method, t_eval=times, rtol=1e-9, atol=1e-12)
                elapsed = time.process_time() - start
                if i > 0:
                    cpu.append(elapsed)
            assert result.success, result.message
            rms = math.sqrt(float(np.mean(body_acceleration(rhs, result.t, result.y) ** 2)))
            print(f"{name}, {method}, {statistics.median(cpu):.4f}, {min(cpu):.4f}, {result.nfev}, {rms:.6f}")


if __name__ == "__main__":
    main()
