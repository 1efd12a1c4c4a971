"""
Synthesize a four-bar for one stride
====================================

With a single path the adjustable synthesis of Vilas & Ghosal is ordinary path synthesis:
Stage I finds the crank pivot and the driving dyad, Stage II fits the circle of the rocker
(sec. 3), and pedalpath's Stage III refines everything on the true distance to the coupler
curve.  Here: one "D" stride of 54 cm (sec. 5.1) on a coarse grid, to keep it quick.
"""

import matplotlib.pyplot as plt
import numpy as np

from pedalpath.fourbar import coupler_curve
from pedalpath.fourbar.synthesis import Adjustment, SynthesisSettings, synthesize
from pedalpath.paths import d_stride

stride = d_stride(0.27, 0.10, y0=0.0)  # a = half the stride, b = the lift [m]
settings = SynthesisSettings(cells=(8, 8), l3_cells=6, beta_cells=4, resample=40)
res = synthesize([stride], Adjustment.CRANK_LENGTH, settings)
fb = res.fourbars()[0]
err = res.errors["stage3"] if "stage3" in res.errors else res.errors["stage2"]
print(f"l2 = {fb.l2 * 100:.2f} cm, l3 = {fb.l3 * 100:.2f} cm, l4 = {fb.l4 * 100:.2f} cm")
print("E_max [cm]:", np.round(np.asarray(err.e_max_exact) * 100, 3))

# %%
# The coupler curve against the given points.
curve = coupler_curve(fb, n=360)
fig, ax = plt.subplots(figsize=(6, 3.5))
ax.plot(*(curve.T * 100), label="coupler curve")
ax.plot(*(stride.points.T * 100), "o", ms=4, label="given points")
ax.set_aspect("equal")
ax.set_xlabel("x [cm]")
ax.set_ylabel("y [cm]")
ax.legend()
fig.tight_layout()
plt.show()
