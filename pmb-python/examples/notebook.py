# %% [markdown]
# # pmb in a notebook
#
# A notebook-style script (each `# %%` is a cell for Jupyter, VS Code or Spyder): many
# steps of the tuned quartic from its periodic gait, the stability of that gait, and a
# sweep over the touch-down speed into a pandas DataFrame and a Matplotlib plot
# (docs/model.md has the science). Run it whole as
#
#     python pmb-python/examples/notebook.py [OUT_DIR]
#
# (pip install pandas matplotlib first); it writes OUT_DIR/speed_sweep.csv and
# OUT_DIR/speed_sweep.png, OUT_DIR a new temporary folder when not given.

# %%
from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files, no window: runs on a headless machine too
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

import pmb  # noqa: E402

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="pmb-notebook-"))
out.mkdir(parents=True, exist_ok=True)
family = "tuned-quartic"

# %% [markdown]
# ## Many steps
# Ten stances from the periodic gait at the paper's touch-down (vx0 3 m/s, vy0 -0.5 m/s),
# each re-planned symmetric; `steps` is one dict per stance.

# %%
run = pmb.steps(family, steps=10)
stances = pd.DataFrame(run.steps).set_index("step")
stances["apex_height_m"] = [s["apex_after"]["height_m"] for s in run.steps]
print(f"steps: {len(run.steps)} stances, completed {run.completed}")
print(stances[["max_force_n", "stance_time_s", "step_length_m", "apex_height_m"]])

# %% [markdown]
# ## Stability
# The Floquet multipliers of the apex return map at that gait.

# %%
st = pmb.stability(family)
print(f"stability: {st.verdict}; moduli {', '.join(f'{m:.4f}' for m in st.moduli)}")

# %% [markdown]
# ## A sweep over the touch-down speed
# 2.5 to 4 m/s in 0.5 m/s steps (a tuple is a grid, both ends included), each at its own
# SLIP periodic attack angle and the default velocity angle; one DataFrame row per speed,
# the columns of the CLI's sweep.csv.

# %%
sweep = pmb.sweep(family, over={"speed": (2.5, 4.0, 0.5)}, progress=True)
df = sweep.to_pandas()
df.to_csv(out / "speed_sweep.csv", index=False)
print(df[["speed_mps", "feasible", "cot", "max_force_n", "stance_time_s", "step_frequency_hz"]])

# %%
feasible = df[df.feasible]
fig, force = plt.subplots(figsize=(6, 4))
force.plot(feasible.speed_mps, feasible.max_force_n, "o-", color="C0")
force.set_xlabel("touch-down speed V (m/s)")
force.set_ylabel("largest leg force (N)", color="C0")
cot = force.twinx()
cot.plot(feasible.speed_mps, feasible.cot, "s--", color="C1")
cot.set_ylabel("cost of transport (1)", color="C1")
force.set_title(f"{family}: periodic gaits by touch-down speed")
fig.tight_layout()
fig.savefig(out / "speed_sweep.png", dpi=100)
plt.close(fig)
print(f"wrote {out / 'speed_sweep.csv'} and {out / 'speed_sweep.png'}")
