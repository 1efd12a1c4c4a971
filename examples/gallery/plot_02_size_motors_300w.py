"""
Size the motors for a 300 W user
================================

DeJong et al. (2011, sec. 6) simulate a 104 kg user delivering 300 W on a machine with a
10 kg m^2 flywheel and a 3.5 N m s damper, and rate the actuators by their peak power.  We
run the same design (``examples/dejong_section6.toml``) through the job layer, exactly as
``pedalpath robot simulate --json`` does, and set our ratings beside the paper's.
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from pedalpath.jobs import load_design, run

EXAMPLES = Path("..")  # the shipped design files (the gallery runs in its own folder)

design = load_design(EXAMPLES / "dejong_section6.toml", "robot_simulate")
result = run("robot_simulate", design).to_dict()

print(f"cadence {result['cadence_rpm']:.1f} rpm, user power {result['user_power_w']:.0f} W, "
      f"max path error {result['max_path_error_mm']:.2f} mm")
ours = [result["actuators"][k]["peak_power_w"] for k in "1234"]
torque = [result["actuators"][k]["peak_torque_nm"] for k in "1234"]
paper = [1400.0, 1650.0, 750.0, 470.0]  # DeJong 2011 sec. 6.2
for k, p, t, d in zip("1234", ours, torque, paper, strict=True):
    print(f"actuator {k}: peak {p:6.0f} W, {t:6.1f} N m  (paper {d:.0f} W)")

# %%
# The 3-4 pair (flywheel/damper and the phase actuator) needs far smaller motors than the
# 1-2 pair would, which is the point of the differential.
x = np.arange(4)
fig, ax = plt.subplots(figsize=(6, 3.5))
ax.bar(x - 0.2, ours, 0.4, label="pedalpath")
ax.bar(x + 0.2, paper, 0.4, label="DeJong 2011 sec. 6.2")
ax.set_xticks(x, [f"actuator {k}" for k in "1234"])
ax.set_ylabel("peak power [W]")
ax.legend()
fig.tight_layout()
plt.show()
