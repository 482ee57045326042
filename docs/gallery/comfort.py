"""Ride comfort: EN 12299 and Sperling

The RMS acceleration is not what a passenger feels: the standards weight it over
frequency first. railride has the frequency weightings of ISO 8041 (Wb for vertical
vibration in rail vehicles, Wk), EN 12299's mean comfort index `N` and Sperling's ride
index `Wz`, all from the same frequency response ([comfort](../comfort.md) gives the
definitions, constants and sources). This example draws the weightings, the comfort
indices along the car body, their change with speed, and the optimal secondary damping
by comfort rather than by RMS.
"""

# %% The weightings
# The magnitude of three frequency weightings: Wb (ISO 8041-1, vertical vibration in
# rail vehicles, the weighting of EN 12299's comfort index), Wk (ISO 2631-1, vertical
# whole-body vibration) and Sperling's vertical weighting.
import matplotlib.pyplot as plt
import numpy as np

import railride
from railride.comfort import weighting_response
from railride.comfort.vehicle import comfort

f = np.logspace(-1, 2, 400)  # Hz
fig, ax = plt.subplots(figsize=(7, 4))
for name in ("Wb", "Wk", "sperling-vertical"):
    ax.loglog(f, np.abs(weighting_response(name, f)), label=name)
ax.set(xlabel="frequency [Hz]", ylabel="|W(f)| [-]", ylim=(1e-2, 2), title="weightings")
ax.grid(True, which="both", alpha=0.3)
ax.legend()

# %% Along the car body
# At 200 km/h on the paper's track, with the damping ratios of the paper's Figure 8:
# EN 12299's `N` (simplified, `6 a_wb`, and the Gaussian estimate of the 95th percentile)
# and Sperling's `Wz` at nine points from the trailing to the leading bogie.
v = railride.paper_vehicle().with_damping_ratios(primary=0.245, secondary=0.18)
x = np.linspace(-v.a2, v.a2, 9)
c = comfort(v, 200 / 3.6, x)
for xi, n, cls, wz in zip(c.x, c.comfort_index_n, c.comfort_classes, c.sperling_wz,
                          strict=True):
    print(f"x = {xi:+5.1f} m   N = {n:.2f} ({cls})   Wz = {wz:.2f}")
ax = c.plot()

# %% Over speed
# The comfort index at the centre and above the leading bogie from 40 to 240 km/h. Above
# the bogies the car body pitch adds to the bounce: the comfort there is the worse.
speeds_kmh = np.arange(40.0, 241.0, 20.0)
results = [comfort(v, s / 3.6, [0.0, v.a2]) for s in speeds_kmh]
n = np.array([r.comfort_index_n for r in results])
wz = np.array([r.sperling_wz for r in results])
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
for j, label in enumerate(("centre", "above the bogie")):
    ax1.plot(speeds_kmh, n[:, j], "o-", label=label)
    ax2.plot(speeds_kmh, wz[:, j], "o-", label=label)
ax1.set(xlabel="speed [km/h]", ylabel="EN 12299 N = 6 $a_{wb}$ [-]")
ax2.set(xlabel="speed [km/h]", ylabel="Sperling Wz [-]")
for ax in (ax1, ax2):
    ax.grid(True, alpha=0.3)
    ax.legend()

# %% Optimal damping by comfort
# `optimal_damping` minimises any of the criteria: here the RMS acceleration and EN 12299's
# `N` and Sperling's `Wz` above the leading bogie at 200 km/h. The weighting moves the
# optimum: Wb counts the frequencies of 4-12 Hz, which a stiffer damper passes to the
# car body, about twice as much as the car body modes near 1 Hz (the first figure), so
# the comfort optimum is the lower damping ratio.
for criterion in ("rms", "comfort", "sperling"):
    opt = railride.optimal_damping(v, 200 / 3.6, "above-bogie", criterion=criterion)
    print(f"criterion {criterion:9s}: zeta_c = {opt.damping_ratio:.3f}, value {opt.rms:.3f}")
