#!/usr/bin/env python3
"""Ratios from the last `cargo bench -p pmb-bench` run (criterion's median estimates in
target/criterion/), against the targets of benches/RESULTS.md. Not part of CI.

Usage: python3 scripts/bench_ratios.py [TARGET_DIR]
"""
import json
import pathlib
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "target") / "criterion"


def median_ns(group, kind, family):
    p = root / group / kind / family / "new" / "estimates.json"
    return json.loads(p.read_text())["median"]["point_estimate"]


def line(name, value, target, ok):
    print(f"{name:<58} {value:>12} {target:>14}  {'met' if ok else 'MISSED'}")


families = ["tuned-quartic", "free-sextic", "circle"]
print(f"{'measure':<58} {'value':>12} {'target':>14}")
for f in families:
    g, h = median_ns("leg_force", "generated", f), median_ns("leg_force", "hand_written", f)
    line(f"leg_force {f}: generated / hand_written", f"{g / h:.3f}", "<= 1.05", g / h <= 1.05)
for f in families:
    g = median_ns("leg_force", "generated", f)
    for kind in ["runtime", "runtime_tape", "runtime_exmex", "dual"]:
        r = median_ns("leg_force", kind, f) / g
        target = ">= 20" if kind != "dual" else "(info)"
        line(f"leg_force {f}: {kind} / generated", f"{r:.1f}x", target,
             kind == "dual" or r >= 20)
g, h = median_ns("stance", "generated", "tuned-quartic"), median_ns("stance", "hand_written", "tuned-quartic")
line("stance tuned-quartic: generated / hand_written", f"{g / h:.3f}", "<= 1.05", g / h <= 1.05)
line("stance tuned-quartic: generated median per gait", f"{g / 1e3:.1f} us", "<= 10 us", g <= 1e4)
v = median_ns("stance", "generated_verified", "tuned-quartic")
line("stance tuned-quartic: pmb_gait with verification", f"{v / 1e3:.1f} us", "(info)", True)
o, t = median_ns("integrator", "ours", "tuned-quartic"), median_ns("integrator", "ode_solvers", "tuned-quartic")
line("integrator: ode_solvers / ours", f"{t / o:.2f}x", "(info)", True)
e = median_ns("expand", "expand", "all-six")
line("expand all six declarations", f"{e / 1e6:.1f} ms", "< 100 ms", e < 1e8)
# Run-time families (`pmb::runtime`, `--family-file`) against their compiled twins, same planner.
for f in ["tuned-quartic", "free-sextic"]:
    for kind, compiled in [("runtime", "spectral"), ("runtime_time", "time")]:
        try:
            r = median_ns("stance", kind, f) / median_ns("stance", compiled, f)
        except FileNotFoundError:
            continue
        line(f"stance {f}: {kind} / {compiled}", f"{r:.2f}x", "<= 3", r <= 3)
