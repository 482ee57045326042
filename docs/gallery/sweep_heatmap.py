"""A design sweep and its heat map

`railride.run_sweep` evaluates a whole (speed x primary damping x secondary damping x
car body point) cube in one call and returns it as an `xarray.Dataset`; with `out=` it
writes a netCDF file, and the command line's `railride sweep` and `railride plot` do the
same from a shell ([design studies](../design.md)). This example sweeps a small cube and
draws two of its slices with `railride.plots.plot_sweep_heatmap`, which marks the
optimal damping ratio at each speed.
"""

# %% The cube
# 21 speeds, 6 primary and 19 secondary damping ratios, at the car body centre and above
# the leading bogie: 2 394 design-speeds at two points. `workers=1` computes in this
# process; by default there is one thread per core, and `scheduler=` takes a Dask cluster.
import matplotlib.pyplot as plt
import numpy as np

import railride
from railride.plots import plot_sweep_heatmap

v = railride.paper_vehicle()
spec = railride.SweepSpec(
    vehicle=v,
    speed_kmh=np.linspace(40.0, 240.0, 21),
    zeta_primary=np.linspace(0.1, 0.6, 6),
    zeta_secondary=np.linspace(0.05, 0.5, 19),
    x=np.array([0.0, v.a2]),
)
cube = railride.run_sweep(spec, workers=1)
print(cube)

# %% Heat maps
# The car body RMS above the bogie (`x = 9.6 m`) over speed and the secondary damping
# ratio, with the primary damping ratio fixed, and the bogie pitch RMS over speed and the
# primary damping ratio, with the secondary one fixed. The white line is the damping
# ratio that minimises the quantity at each speed.
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.5))
plot_sweep_heatmap(cube["rms_m_s2"].sel(x_m=v.a2, zeta_primary=0.3, method="nearest"), ax=ax1)
plot_sweep_heatmap(cube["bogie_pitch_rms_m_s2"].sel(zeta_secondary=0.1, method="nearest"), ax=ax2)
fig.tight_layout()

# %% The optimum at each speed
# The same minimum read from the cube: the secondary damping ratio of the grid that
# minimises the RMS above the bogie, for each speed.
slice_ = cube["rms_m_s2"].sel(x_m=v.a2, zeta_primary=0.3, method="nearest")
best = slice_["zeta_secondary"].values[slice_.argmin("zeta_secondary").values]
for s, z in zip(slice_["speed_kmh"].values[::4], best[::4], strict=True):
    print(f"{s:5.0f} km/h: zeta_c = {z:.2f}")
