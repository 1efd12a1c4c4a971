"""
One machine, a programme of four paths
======================================

A workout programme changes the pedal path between sessions: three strides and a
stair-climber loop (``examples/dejong_programme.toml``).  DeJong et al. (2011, sec.
5.4.1) note that paths a device cannot follow "can be achieved by offline actuating the
lengths of three of the four Crank Arm links"; ``robot check`` dimensions one device for
all four and checks each path on its own setting.
"""

from pathlib import Path

import matplotlib.pyplot as plt

from pedalpath.design.common import load_toml
from pedalpath.jobs import load_design, run

EXAMPLES = Path("..")  # the shipped design files (the gallery runs in its own folder)

file = EXAMPLES / "dejong_programme.toml"
out = run("robot_check", load_design(file, "robot_check")).to_dict()
print("every path valid:", out["valid"])
for p in out["paths"]:
    s = p["setting"]
    print(f"{s['name']:18s} r1 {s['crank1_radius']:6.2f}  r2 {s['crank2_radius']:6.2f}  "
          f"L2 {s['crank2_rod_length']:7.2f}  shift {s['shift_x']:+.2f} cm  valid: {p['valid']}")

# %%
# The four paths as given, on one pedal plane.
doc = load_toml(file)
fig, ax = plt.subplots(figsize=(6, 3.5))
for t in doc["programme"]:
    path = load_design({"length_unit": doc["length_unit"], "path": t}, "robot_check").path
    ax.plot(*(path.points.T * 100), ".-", ms=2, label=t.get("name", t.get("shape")))
ax.set_aspect("equal")
ax.set_xlabel("x [cm]")
ax.set_ylabel("z [cm]")
ax.legend(fontsize=8)
fig.tight_layout()
plt.show()
