"""
Compare the adjustment types
============================

Which link should the machine adjust to change the stride: the crank, the rocker pivot,
the coupler...?  Vilas & Ghosal (sec. 4.2) try every type and keep the best.  We run the
paper's Example 2 (``examples/vilas_example2.toml``) with ``adjustment = "auto"`` through
the job layer and chart each type's Stage II error.
"""

from pathlib import Path

import matplotlib.pyplot as plt

from pedalpath.design.common import load_toml
from pedalpath.jobs import load_design, run

EXAMPLES = Path("..")  # the shipped design files (the gallery runs in its own folder)

doc = load_toml(EXAMPLES / "vilas_example2.toml")
doc["adjustment"] = "auto"
doc["stage3"] = {"refine": False}
design = load_design(doc, "synth", base_dir=EXAMPLES)
out = run("synth", design).to_dict()

print("chosen:", out["adjustment"])
names, errors = [], []
for t in out["types"]:
    ok = t["passed"]
    print(f"{t['adjustment']:15s} {'passed' if ok else 'failed':7s} "
          f"E_total {t['e_total'] if ok else float('nan'):.4g} {out['length_unit']}")
    if ok:
        names.append(t["adjustment"])
        errors.append(t["e_total"])

# %%
fig, ax = plt.subplots(figsize=(6, 3.5))
ax.barh(names, errors)
ax.set_xscale("log")
ax.set_xlabel(f"E_total after Stage II [{out['length_unit']}]")
ax.set_title("Vilas & Ghosal Example 2: every adjustment type")
fig.tight_layout()
plt.show()
