"""Your own vehicle, from a TOML file

A vehicle is a TOML file (the keys are listed in [the flexible car body
page](../flexible.md); `examples/paper_vehicle.toml` is the paper's car). This example
writes the file of a lighter, shorter regional car, loads it with
`railride.load_vehicle`, and compares its modes, its RMS accelerations over speed and its
optimal secondary damping with the paper's car. Every command of the command line takes
the same file: `railride rms regional_car.toml --speed-kmh 160 --x 0 --x 8`.
"""

# %% The vehicle file
# SI units; stiffness and damping per suspension side (`2 k1, 2 c1` per axle, `2 k2, 2 c2`
# per bogie), damping as a ratio or as `damping_ns_per_m`. A value outside the plausible
# range of a railway vehicle is refused with a message naming the key.
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import railride

Path("regional_car.toml").write_text("""\
name = "Regional car"

[carbody]
mass_kg = 22000.0
radius_of_gyration_m = 6.0

[bogie]
mass_kg = 2200.0
radius_of_gyration_m = 0.85

[geometry]
wheelbase_m = 2.5
bogie_distance_m = 16.0

[primary]
stiffness_n_per_m = 0.9e6
damping_ratio = 0.30

[secondary]
stiffness_n_per_m = 3.0e5
damping_ns_per_m = 9.0e3
""")
car = railride.load_vehicle("regional_car.toml")
paper = railride.paper_vehicle()
print(car.name, "- secondary damping ratio:", round(car.secondary_damping_ratio, 3))

# %% Modes
# The natural frequencies of both vehicles [Hz]: car body bounce and pitch, then the
# bounce and pitch of the two bogies.
for v in (paper, car):
    m = railride.modes(railride.build_model(v))
    print(f"{v.name:40s}", np.round(m.natural_frequencies_hz, 2))

# %% RMS over speed
# The car body RMS acceleration at the centre and above the leading bogie (`x = a2`), on
# the paper's track over the default band (0.4-80 Hz), from 40 to 240 km/h.
speeds_kmh = np.arange(40.0, 241.0, 10.0)
fig, ax = plt.subplots(figsize=(7, 4.2))
for v, colour in ((paper, "C0"), (car, "C1")):
    r = np.array([railride.rms(v, speed=s / 3.6, x=[0.0, v.a2]).carbody for s in speeds_kmh])
    ax.plot(speeds_kmh, r[:, 0], "-", color=colour, label=f"{v.name}, centre")
    ax.plot(speeds_kmh, r[:, 1], "--", color=colour, label=f"{v.name}, above the bogie")
ax.set(xlabel="speed [km/h]", ylabel="car body RMS acceleration [m/s$^2$]")
ax.grid(True, alpha=0.3)
ax.legend(fontsize=8)

# %% Optimal secondary damping
# The secondary damping ratio that minimises the RMS above the leading bogie at 160 km/h.
# The optimum states the band it used and whether it depends on it.
for v in (paper, car):
    opt = railride.optimal_damping(v, 160 / 3.6, "above-bogie")
    print(f"{v.name:40s} zeta_c = {opt.damping_ratio:.3f}, RMS {opt.rms:.4f} m/s^2, "
          f"band {opt.limits_hz[0]:g}-{opt.limits_hz[1]:g} Hz, "
          f"band-dependent: {opt.band_dependent}")
ax = opt.plot()
ax.set_title(f"{car.name}: RMS above the bogie at 160 km/h against $\\zeta_c$")
