"""Load a scenario, sweep one of its parameters with numpy, and plot eta along
the motion (a notebook-style script: run it top to bottom, or cell by cell).

    pip install ./python            # once, from the repository's root
    python examples/sweep_door_handle.py [--out door_handle_sweep.png]

Without matplotlib it prints the table instead of plotting it.
"""

# %% Load the door handle of the paper: two soft fingers turn a lever against its spring.
import argparse
import pathlib
import re

import numpy as np

import grasp_harness as gh

REPO = pathlib.Path(__file__).resolve().parents[1]
path = REPO / "scenarios" / "door_handle.toml"
scenario = gh.Scenario.load(path)
print(scenario.name, "-", scenario.description)
print("swept:", {k: v.tolist() for k, v in scenario.parameters.items()})

# %% Sweep x_c (the fingers' distance from the hinge) finer than the file does:
# the same scenario text with another list of values, evaluated in-process.
x_c = np.linspace(0.0, 0.2, 9)
values = ", ".join(repr(float(v)) for v in x_c)
text = re.sub(r"(?m)^x_c = \[.*?\]", f"x_c = [{values}]", path.read_text())
sweep = gh.Scenario.from_text(text, path=path).evaluate()

# %% Every case is arrays along the motion: s (the angle, rad), eta (N·m), status codes.
for case in sweep:
    worst = "-" if case.eta_star is None else f"{case.eta_star:.4f} N·m at {np.degrees(case.s[case.argmin]):.0f} deg"
    crossing = "" if case.zero_crossing_s is None else f", eta crosses 0 at {np.degrees(case.zero_crossing_s):.2f} deg"
    print(f"{case.id:>16}: eta* = {worst}{crossing}")

# %% The closed form of the paper's door handle, checked along every curve:
# eta = 20 (x_c + mu H/2) + 20 max(0, mu H/2 - x_c) - k theta.
for x, case in zip(x_c, sweep):
    closed = 20 * (x + 0.004) + 20 * max(0.0, 0.004 - x) - 0.6 * case.s
    assert np.allclose(case.eta, closed, atol=1e-6), case.id

# %% Plot eta along the motion, one curve per x_c (matplotlib if it is installed).
parser = argparse.ArgumentParser()
parser.add_argument("--out", default="door_handle_sweep.png", help="where the plot goes")
args, _ = parser.parse_known_args()
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed (pip install matplotlib): no plot")
else:
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for x, case in zip(x_c, sweep):
        ax.plot(np.degrees(case.s), case.eta, label=f"x_c = {x:.3f} m")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("theta (deg)")
    ax.set_ylabel("eta (N·m)")
    ax.set_title("door handle: eta along the turn")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print("wrote", args.out)
