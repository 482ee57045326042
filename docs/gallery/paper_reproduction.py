"""The reference paper, two of its figures

railride's reference is M. Dumitriu, *Vertical suspension damping optimization on the
running behaviour criterion of the railway vehicle*. This example redraws two of its
figures with the public API: Figure 4, the frequency response of the car body at three
speeds, and Figure 6, the RMS acceleration of the car body centre against the secondary
damping ratio, with the optima beside the published ones. `make paper` draws all of
Figures 2-8 (`railride paper`); the band of the RMS integrals, which the paper does not
state, is `railride.PAPER_BAND` (see [the band](../band.md)).
"""

# %% The paper's vehicle
# `paper_vehicle()` is the passenger car of the paper's numerical application (the same
# vehicle as `examples/paper_vehicle.toml`). Figure 4 uses the paper's damping
# coefficients `c1 = 15.3 kN s/m` and `c2 = 11 kN s/m` per suspension side.
import dataclasses

import matplotlib.pyplot as plt
import numpy as np

import railride
from railride.reproduction import PUBLISHED

vehicle = railride.paper_vehicle()
fig4_vehicle = dataclasses.replace(vehicle, primary_damping=15.3e3, secondary_damping=11.0e3)
m = railride.modes(railride.build_model(vehicle))
for label, f in zip(m.labels, m.natural_frequencies_hz, strict=True):
    print(f"{label:16s} {f:6.3f} Hz")

# %% Figure 4: frequency response
# The acceleration of the car body per unit track acceleration, at the centre and above
# the leading bogie (`x = a2 = 9.6 m`). The geometric filter of the wheelbase and the
# bogie spacing puts its minima at speed-dependent frequencies; the dotted line is the
# paper's non-filtering case, all axles in phase, at 120 km/h.
f = np.linspace(0.0, 20.0, 2001)  # Hz
fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
for ax, x, title in zip(axes, (0.0, vehicle.a2), ("car body centre", "above the bogie"),
                        strict=True):
    for kmh, style in ((120, "-"), (180, "--"), (240, "-.")):
        fr = railride.frequency_response(fig4_vehicle, f, speed=kmh / 3.6, x=[x])
        ax.semilogy(f, np.abs(fr.carbody[:, 0]), style, lw=1.0, label=f"{kmh} km/h")
    fr = railride.frequency_response(fig4_vehicle, f, speed=120 / 3.6, x=[x], filtering="none")
    ax.semilogy(f, np.abs(fr.carbody[:, 0]), ":", color="k", label="non-filtering")
    ax.set(title=title, xlabel="frequency [Hz]", ylim=(1e-4, 10))
    ax.grid(True, which="both", alpha=0.3)
axes[0].set_ylabel("acceleration magnification factor [-]")
axes[0].legend(fontsize=8)
fig.suptitle("Figure 4 of the paper, redrawn")

# %% Figure 6: the optimal secondary damping at the centre
# `optimal_damping` finds the secondary damping ratio `zeta_c` that minimises the RMS
# acceleration at the car body centre, with the paper's band; as in the paper, the
# primary damping ratio is its own primary optimum at each speed. Each result carries the
# curve behind its optimum.
fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
for ax, filtering, key in zip(axes, ("none", "geometric"),
                              ("secondary_centre_no_filtering", "secondary_centre_filtering"),
                              strict=True):
    for kmh, style in ((120, "-"), (180, "--"), (240, "-.")):
        base = vehicle.with_damping_ratios(primary=PUBLISHED["primary"][kmh])
        opt = railride.optimal_damping(base, kmh / 3.6, "centre", band=railride.PAPER_BAND,
                                       filtering=filtering, bounds=(0.01, 0.5),
                                       n_grid=50, band_sensitivity=False)
        (line,) = ax.plot(opt.curve_damping_ratio, opt.curve_rms, style, label=f"{kmh} km/h")
        ax.plot([opt.damping_ratio], [opt.rms], "o", color=line.get_color())
        print(f"{filtering:9s} {kmh} km/h: zeta_c = {opt.damping_ratio:.3f} "
              f"(paper {PUBLISHED[key][kmh]:.3f}), RMS {opt.rms:.4f} m/s^2")
    ax.set(title=f"filtering: {filtering}", xlabel="secondary damping ratio $\\zeta_c$ [-]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
axes[0].set_ylabel("car body acceleration RMS at the centre [m/s$^2$]")
fig.suptitle("Figure 6 of the paper, redrawn")
