"""The paper's COT and max-force maps of the tuned quartic: its 34 x 34 sweep of attack angle
theta0 and velocity angle beta0 (1..34 deg each) at 3 m/s (docs/model.md "Other studies the
paper makes"), drawn with Matplotlib. Infeasible cells are masked (left grey).

    MPLBACKEND=Agg python pmb-python/examples/paper_maps.py OUT_DIR

writes OUT_DIR/cot.png and OUT_DIR/max_force.png (pip install matplotlib first).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import LogNorm

import pmb


def draw(result: pmb.SweepResult, values: np.ndarray, title: str, label: str, path: Path,
         log: bool = False) -> None:
    # contourf wants z[j, i] at (x[i], y[j]): theta0 across, beta0 up.
    z = np.ma.masked_invalid(values).T
    fig, ax = plt.subplots(figsize=(7.5, 6))
    ax.set_facecolor("0.82")  # shows through the masked (infeasible) cells
    if log:  # the force spans two decades (steep legs at small attack angles)
        levels = np.geomspace(z.min(), z.max(), 25)
        filled = ax.contourf(result.theta0_deg, result.beta0_deg, z, levels=levels,
                             norm=LogNorm(), cmap="viridis")
    else:
        filled = ax.contourf(result.theta0_deg, result.beta0_deg, z, levels=24, cmap="viridis")
    bar = fig.colorbar(filled, ax=ax, label=label)
    if log:
        ticks = [t for t in (200, 500, 1000, 2000, 5000, 10000, 20000, 50000)
                 if z.min() <= t <= z.max()]
        bar.set_ticks(ticks, labels=[f"{t:g}" for t in ticks])
    best = result.summary["min_ni"]
    if best is not None:
        ax.plot(best["theta0_deg"], best["beta0_deg"], marker="*", color="red", markersize=14,
                linestyle="none", label=f"min NI = {best['ni']:.3f}")
    ax.plot([], [], marker="s", color="0.82", markeredgecolor="0.3", linestyle="none",
            markersize=10, label="infeasible")
    ax.legend(loc="lower right")
    ax.set_xlabel("attack angle theta0 (deg)")
    ax.set_ylabel("velocity angle beta0 below the horizontal (deg)")
    s = result.summary
    ax.set_title(f"{title}: {s['family']}, V = {s['speed_mps']:g} m/s, rtol {s['rtol']:g}")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="folder for cot.png and max_force.png")
    parser.add_argument("--rtol", type=float, default=1e-10, help="integration tolerance")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    result = pmb.sweep("tuned-quartic", rtol=args.rtol)  # the paper's grid by default
    s = result.summary
    print(f"{s['cells']} cells, {s['feasible']} feasible, {s['wall_time_s']:.2f} s; "
          f"infeasible by reason: {s['infeasible_by_reason']}")
    draw(result, result.cot, "Cost of transport", "COT = W / (m g L)", args.out / "cot.png")
    draw(result, result.max_force_n, "Maximum leg force", "max leg force (N, log scale)",
         args.out / "max_force.png", log=True)
    for name in ("cot.png", "max_force.png"):
        print(f"wrote {args.out / name}")


if __name__ == "__main__":
    main()
