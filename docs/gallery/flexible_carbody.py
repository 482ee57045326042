"""A flexible car body

A long, light car body bends: its first vertical bending mode can fall near 10 Hz, where
the comfort weighting Wb of ISO 8041-1 counts vibration most (the [comfort
example](comfort.md) draws it). railride models the
body as a free-free Euler-Bernoulli beam on top of its rigid bounce and pitch
([the flexible car body](../flexible.md)); in a vehicle file it is the table
`[carbody.flexibility]` (`examples/flexible_vehicle.toml`). This example adds the bending
to the paper's car, draws the mode shapes and the frequency response, and shows how the
comfort at the centre and the optimal secondary damping change with the first bending
frequency.
"""

# %% The flexible vehicle
# The paper's car with a 24.5 m body whose first free bending mode is at 10 Hz, 2 % modal
# damping, two bending modes (symmetric, then antisymmetric).
import dataclasses

import matplotlib.pyplot as plt
import numpy as np

import railride
from railride.beam import bending_modes
from railride.comfort.vehicle import comfort

rigid = railride.paper_vehicle().with_damping_ratios(primary=0.245, secondary=0.18)


def flexible(f_bending_hz: float) -> railride.Vehicle:
    """The paper's car with a car body whose first bending frequency is f_bending_hz."""
    return dataclasses.replace(
        rigid, carbody_length=24.5,
        flexibility=railride.Flexibility(first_bending_frequency=f_bending_hz,
                                         damping_ratio=0.02, bending_modes=2),
    )


v = flexible(10.0)
m = railride.modes(railride.build_model(v))
for label, f in zip(m.labels, m.natural_frequencies_hz, strict=True):
    print(f"{label:18s} {f:7.3f} Hz")

# %% Mode shapes
# The shapes of the two bending modes along the body, scaled to a unit mean square
# (`railride.beam`); the dotted lines are the bogie pivots at `x = ±a2`, where the
# secondary suspension drives the body.
x = np.linspace(-12.25, 12.25, 201)
fig, ax = plt.subplots(figsize=(7, 3.5))
for mode in bending_modes(24.5, 10.0, 0.02, n=2):
    ax.plot(x, mode.shape(x), label=f"mode {mode.order}, {mode.frequency:.1f} Hz")
for xb in (-v.a2, v.a2):
    ax.axvline(xb, color="k", lw=0.8, ls=":")
ax.set(xlabel="x [m]", ylabel="shape $\\phi(x)$ [-]", title="bending modes (dotted: pivots)")
ax.grid(True, alpha=0.3)
ax.legend()

# %% Frequency response at the centre
# The car body acceleration per unit track acceleration at the centre, rigid and with the
# first bending frequency at 8, 10 and 12 Hz, at 160 km/h.
f = np.linspace(0.1, 20.0, 2000)
fig, ax = plt.subplots(figsize=(7, 4))
ax.semilogy(f, np.abs(railride.frequency_response(rigid, f, 160 / 3.6, [0.0]).carbody[:, 0]),
            "k", label="rigid")
for fb in (8.0, 10.0, 12.0):
    fr = railride.frequency_response(flexible(fb), f, 160 / 3.6, [0.0])
    ax.semilogy(f, np.abs(fr.carbody[:, 0]), label=f"$f_{{bending}}$ = {fb:g} Hz")
ax.set(xlabel="frequency [Hz]", ylabel="acceleration magnification factor [-]",
       ylim=(1e-3, 10))
ax.grid(True, which="both", alpha=0.3)
ax.legend()

# %% Comfort and the optimum against the bending frequency
# EN 12299's `N` at the centre at 160 km/h (with `zeta_c = 0.18`) and the secondary
# damping ratio that minimises it, for first bending frequencies from 7 to 20 Hz; the
# dashed lines are the rigid body's. The default band (0.4-80 Hz) holds every bending
# mode here. `railride.studies.flexible_study` (`railride study flexible`) computes the
# same optimum over several speeds.
fbs = np.array([7.0, 8.0, 9.0, 10.0, 12.0, 15.0, 20.0])
n_centre = [float(comfort(flexible(fb), 160 / 3.6, 0.0).comfort_index_n[0]) for fb in fbs]
opt = [railride.optimal_damping(flexible(fb), 160 / 3.6, "centre", criterion="comfort",
                                band_sensitivity=False).damping_ratio for fb in fbs]
n_rigid = float(comfort(rigid, 160 / 3.6, 0.0).comfort_index_n[0])
opt_rigid = railride.optimal_damping(rigid, 160 / 3.6, "centre", criterion="comfort",
                                     band_sensitivity=False).damping_ratio
for fb, n, z in zip(fbs, n_centre, opt, strict=True):
    print(f"f_bending {fb:4.0f} Hz: N = {n:.3f}, optimal zeta_c = {z:.3f}")
print(f"rigid           : N = {n_rigid:.3f}, optimal zeta_c = {opt_rigid:.3f}")
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
ax1.plot(fbs, n_centre, "o-")
ax1.axhline(n_rigid, color="k", ls="--")
ax1.set(xlabel="first bending frequency [Hz]", ylabel="EN 12299 N at the centre [-]")
ax2.plot(fbs, opt, "o-")
ax2.axhline(opt_rigid, color="k", ls="--")
ax2.set(xlabel="first bending frequency [Hz]", ylabel="optimal $\\zeta_c$ by N [-]")
for ax in (ax1, ax2):
    ax.grid(True, alpha=0.3)
