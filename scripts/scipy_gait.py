#!/usr/bin/env python3
"""The SciPy workflow pmb replaces, timed per gait (benches/RESULTS.md, target: >= 1000x the
`stance/generated` median of `cargo bench -p pmb-bench`).

The same tuned-quartic gait as the benchmark: touch-down 3 / -0.5 m/s at the SLIP-periodic
attack angle (solved here once, untimed), coefficients by numpy's linear solve of the position,
velocity and acceleration conditions, the stance by solve_ivp (DOP853, rtol = atol = 1e-10)
with the work, signed work and impulses as quadrature states, terminal events for the mirror
point and the infeasibilities (xd = 0, singular path, leg force below -1e-9 m g, leg over
length), a non-terminal mid-stance event, and the metrics (maximum force, peak power) from the
dense output. Checked against docs/model.md's Table 1 row `a x^4 + b x^2 + c`, so it is the same
gait.

Not part of CI. Needs numpy and scipy: `pip install numpy scipy`, then
`python3 scripts/scipy_gait.py [--repeats 30] [--rust-median-us 12.3]`.
"""

import argparse
import math
import statistics
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

M, R0, K, G = 61.9, 0.95, 16000.0, 9.807
VX0, VY0 = 3.0, -0.5
RTOL = ATOL = 1e-10
F_MIN = -1e-9 * M * G
R_MAX = R0 * (1.0 + 1e-9)


def touchdown(theta0):
    return -R0 * math.sin(theta0), R0 * math.cos(theta0)


def slip_vy_error(theta0):
    """vy(take-off) + vy0 of the SLIP stance at this attack angle (0 at the periodic one)."""
    x0, y0 = touchdown(theta0)

    def rhs(t, s):
        x, y, vx, vy = s
        r = math.hypot(x, y)
        f = K * (R0 - r)
        return [vx, vy, f * x / (M * r), f * y / (M * r) - G]

    def takeoff(t, s):
        return math.hypot(s[0], s[1]) - R0 if t > 1e-9 else -1.0

    takeoff.terminal, takeoff.direction = True, 1
    sol = solve_ivp(rhs, (0, 2), [x0, y0, VX0, VY0], method="DOP853", rtol=1e-12,
                    atol=1e-12, events=takeoff)
    s = sol.y_events[0][0]
    assert s[2] > 0, "backward take-off"
    return s[3] + VY0


def periodic_attack_angle():
    return brentq(slip_vy_error, math.radians(10), math.radians(25), xtol=1e-13)


def gait(theta0):
    """One tuned-quartic gait: fit, stance with events, metrics."""
    x0, y0 = touchdown(theta0)
    a_mat = np.array([[x0**4, x0**2, 1.0], [4 * x0**3, 2 * x0, 0.0], [12 * x0**2, 2.0, 0.0]])
    b_vec = np.array([y0, VY0 / VX0, -G / VX0**2])
    a, b, c = np.linalg.solve(a_mat, b_vec)

    def path(x):
        x2 = x * x
        return ((a * x2 + b) * x2 + c, (4 * a * x2 + 2 * b) * x, 12 * a * x2 + 2 * b)

    def dyn(x, xd):
        p, dp, d2p = path(x)
        den = p - x * dp
        q = (G + d2p * xd * xd) / den
        r = math.sqrt(x * x + p * p)
        return p, dp, den, x * q, M * r * q, r

    def rhs(t, s):
        x, xd = s[0], s[1]
        p, dp, _, xdd, f, r = dyn(x, xd)
        power = f * (x * xd + p * dp * xd) / r
        return [xd, xdd, abs(power), power, f * p / r, f * x / r]

    def mirror(t, s):
        return s[0] + x0 if s[0] > 0 else -1.0  # x = -x0, not the touch-down x = x0

    def stops(t, s):
        return s[1]

    def singular(t, s):
        return dyn(s[0], s[1])[2]

    def force_negative(t, s):
        return dyn(s[0], s[1])[4] - F_MIN

    def over_length(t, s):
        return dyn(s[0], s[1])[5] - R_MAX

    def mid(t, s):
        return s[0]

    for ev, term, direction in [(mirror, True, 1), (stops, True, -1), (singular, True, 0),
                                (force_negative, True, -1), (over_length, True, 1),
                                (mid, False, 1)]:
        ev.terminal, ev.direction = term, direction
    events = [mirror, stops, singular, force_negative, over_length, mid]
    sol = solve_ivp(rhs, (0, 5), [x0, VX0, 0, 0, 0, 0], method="DOP853", rtol=RTOL, atol=ATOL,
                    events=events, dense_output=True)
    if sol.status != 1 or len(sol.t_events[0]) != 1:
        raise RuntimeError(f"stance did not end at the mirror point: {sol.message}")
    t_end, end = sol.t_events[0][0], sol.y_events[0][0]
    t_mid, mid_state = sol.t_events[5][0], sol.y_events[5][0]

    def force(t):
        s = sol.sol(t)
        return dyn(s[0], s[1])[4]

    def power(t):
        s = sol.sol(t)
        p, dp, _, _, f, r = dyn(s[0], s[1])
        return f * (s[0] * s[1] + p * dp * s[1]) / r

    # Metrics from the dense output: a grid, refined by a bounded scalar search.
    grid = np.linspace(0, t_end, 401)
    def refine(fun):
        vals = [fun(t) for t in grid]
        k = int(np.argmax(vals))
        lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
        r = minimize_scalar(lambda t: -fun(t), bounds=(lo, hi), method="bounded",
                            options={"xatol": 1e-12})
        return max(-r.fun, vals[k])

    max_force = refine(force)
    peak_power = refine(lambda t: abs(power(t)))
    work = end[2]
    flight = 2 * abs(VY0) / G
    step = 2 * R0 * math.sin(theta0) + VX0 * flight
    return {
        "stance_time_s": t_end,
        "start_force_n": force(0.0),
        "mid_force_n": dyn(mid_state[0], mid_state[1])[4],
        "mid_time_s": t_mid,
        "max_force_n": max_force,
        "peak_power_w": peak_power,
        "work_j": work,
        "cot": work / (M * G * step),
        "evaluations": sol.nfev,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--rust-median-us", type=float, default=None,
                    help="the stance/generated median of cargo bench, for the ratio")
    args = ap.parse_args()

    theta0 = periodic_attack_angle()
    g = gait(theta0)
    rel = lambda a, b: abs(a - b) / abs(b)
    checks = [
        ("start force 0 N", abs(g["start_force_n"]) < 1e-6 * M * G),
        ("mid-stance force 1295 N (0.5%)", rel(g["mid_force_n"], 1295.0) < 5e-3),
        ("stance time 0.2007 s (0.5%)", rel(g["stance_time_s"], 0.2007) < 5e-3),
        ("single hump: max = mid-stance force", rel(g["max_force_n"], g["mid_force_n"]) < 1e-9),
        ("COT by definition, 0-2.4% above the printed 0.2454",
         0.2454 < g["cot"] < 0.2454 * 1.024),
    ]
    print(f"attack angle {math.degrees(theta0):.6f} deg; gait: " +
          ", ".join(f"{k} {v:.10g}" for k, v in g.items()))
    for name, ok in checks:
        print(f"  Table 1 check: {name}: {'ok' if ok else 'FAILED'}")
    if not all(ok for _, ok in checks):
        sys.exit(1)

    times = []
    for _ in range(args.repeats):
        t = time.perf_counter()
        gait(theta0)
        times.append(time.perf_counter() - t)
    med = statistics.median(times)
    print(f"SciPy {__import__('scipy').__version__} solve_ivp DOP853: median {med * 1e3:.2f} ms per "
          f"gait over {args.repeats} (min {min(times) * 1e3:.2f} ms)")
    if args.rust_median_us:
        print(f"ratio to the Rust stance/generated median ({args.rust_median_us} us): "
              f"{med * 1e6 / args.rust_median_us:.0f}x")


if __name__ == "__main__":
    main()
