"""The design explorer: ``railride app``, an interactive page of one vehicle design.

Controls set the vehicle (masses, radii of gyration, geometry, stiffnesses, damping ratios,
the flexible car body's first bending mode), the speed, the track spectrum, the band, the
filtering mode and the car body points; every view is recomputed on each change from the
same API calls as the command line (``docs/app.md``).

The package is split so that only :mod:`railride.app.page` needs Panel and Bokeh (the
``railride[app]`` extra):

* :mod:`railride.app.form`: the page's inputs, checked with the command line's messages;
* :mod:`railride.app.compute`: the numbers of every view, cached by what they depend on;
* :mod:`railride.app.toml`: the vehicle file writer (the download);
* :mod:`railride.app.cube`: a sweep cube opened and sliced for its heat map;
* :mod:`railride.app.page`: the page itself and its server.
"""

__all__: list[str] = []
