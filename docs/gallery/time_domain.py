"""Time-domain simulation over a generated track

The frequency domain gives RMS values and comfort indices directly from the track
spectrum; a time-domain run gives what a test would record: acceleration histories over
a track. railride generates a track profile with the spectrum's PSD (deterministic
amplitudes, seeded random phases: the same seed gives the same track), drives every axle
with it at its exact delay and integrates the same matrix model exactly between samples
([generated track and simulation](../simulation.md)). This example generates a track,
runs the paper's car over it, checks the time-domain RMS against the frequency domain
and evaluates EN 12299's mean comfort by the standard method on the histories.
"""

# %% A generated track
# 2 km of the paper's track spectrum between wavelengths of 1.5 and 100 m on a 0.25 m
# grid, seed 7. With deterministic amplitudes the sample variance over the length equals
# the PSD integral over the band, for every seed.
import matplotlib.pyplot as plt
import numpy as np

import railride
from railride.comfort.vehicle import comfort

track = railride.paper_track()
band = (2 * np.pi / 100.0, 2 * np.pi / 1.5)  # rad/m
profile = railride.generate_profile(track, 2000.0, wavenumber_band=band, spacing=0.25, seed=7)
print(f"{profile.n} points, spacing {profile.spacing * 1e3:.1f} mm")
print(f"sample RMS {np.std(profile.elevation()) * 1e3:.4f} mm, "
      f"target {np.sqrt(profile.target_variance) * 1e3:.4f} mm")
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4))
s = profile.distance
ax1.plot(s[s < 200], profile.elevation()[s < 200] * 1e3, lw=0.8)
ax1.set(xlabel="distance [m]", ylabel="elevation [mm]", title="the first 200 m")
ax1.grid(True, alpha=0.3)
profile.plot(ax=ax2)

# %% A run at 160 km/h
# 30 km at 160 km/h over the default band (0.4-80 Hz): 675 s of car body accelerations at
# the centre and above the leading bogie, and the pitch acceleration of the leading bogie.
v = railride.paper_vehicle().with_damping_ratios(primary=0.245, secondary=0.18)
run = railride.simulate.simulate(v, 160 / 3.6, 30_000.0, seed=1, x=[0.0, v.a2])
print(f"{run.time.size} samples at {run.sample_rate:.0f} Hz over {run.time[-1]:.0f} s")
for xi, t, f in zip(run.x, run.rms, run.frequency_domain_rms, strict=True):
    print(f"x = {xi:4.1f} m: RMS {t:.4f} m/s^2 (time domain), {f:.4f} m/s^2 "
          f"(frequency domain), difference {100 * (t / f - 1):+.3f} %")
ax = run.plot(seconds=10.0)

# %% EN 12299 by the standard method
# The Wb-weighted acceleration in 5-s blocks, the 95th percentile of the block RMS values
# over each 5-min record, `N_VZ = 6 a_ZP95`; beside it the simplified `N = 6 a_wb` from
# the frequency domain, `railride.comfort.vehicle.comfort`.
td = run.comfort_en12299()
fd = comfort(v, 160 / 3.6, run.x)
for xi, t, n, n95 in zip(run.x, td, fd.comfort_index_n, fd.comfort_index_n_p95, strict=True):
    print(f"x = {xi:4.1f} m: N_VZ = {t.mean:.3f} over {t.records} records "
          f"(frequency domain: 6 a_wb = {n:.3f}, P95 estimate {n95:.3f})")
fig, ax = plt.subplots(figsize=(7, 3.5))
for xi, t in zip(run.x, td, strict=True):
    ax.plot(np.arange(t.block_rms.size) * 5.0, t.block_rms, ".-", ms=3, label=f"x = {xi:g} m")
ax.set(xlabel="time [s]", ylabel="Wb-weighted RMS of each 5-s block [m/s$^2$]")
ax.grid(True, alpha=0.3)
ax.legend()
