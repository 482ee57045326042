"""Every figure railride writes, checked through matplotlib's API (not its pixels).

Each figure is caught as :func:`railride.plots.save` writes it, drawn again, and checked:

* every data axes has an x and a y label with a unit in brackets (a categorical axis, or
  one whose label a shared sibling carries, excepted);
* an axis whose lines span two decades or more (5th to 95th percentile of the values, all
  of them >= 0) is logarithmic, and a logarithmic one spans at least a decade;
* the limits hold every line's x range and its peak (and, on a linear axis, its lowest
  point; on a logarithmic one at least 95 % of its positive points);
* every colour-mapped artist has a colour bar labelled with a quantity and a unit;
* the titles name the design and the position (the needles given per figure);
* every optimum label (gid ``"optimum-label"``) lies inside its axes, touches no line,
  marker, other label or legend; no legend inside the axes covers a line;
* every text stays inside the figure (each axes' drawn extent, colour bars included, the
  suptitle and the figure legends), and the texts of one axes (its tick labels, axis
  labels and title) keep clear of every other axes and of its texts, of the suptitle and
  of the figure legends.

Small grids throughout; Agg backend.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PathCollection
from matplotlib.contour import ContourSet
from matplotlib.text import Text
from matplotlib.ticker import FixedLocator

import railride
from cli_helpers import invoke
from railride import plots
from railride.spectra import DEFAULT_BAND, PAPER_BAND

UNIT = re.compile(r"\[[^\]]+\]")
#: Span [decades] of an axis's data from which it must be logarithmic.
LOG_FROM_DECADES = 2.0
#: Share of a line's positive points a logarithmic axis may cut below its lower limit.
LOG_CUT_SHARE = 0.05
#: Relative tolerance of the limits check (of the axis span).
LIMIT_RTOL = 1e-6


@pytest.fixture
def captured(monkeypatch: pytest.MonkeyPatch) -> dict[str, Any]:
    """The figures saved through :func:`railride.plots.save`, by file name; with one
    processor, so that ``railride paper`` draws every figure in this process."""
    figures: dict[str, Any] = {}
    real = plots.save

    def spy(fig: Any, path: Any) -> Path:
        out = real(fig, path)
        figures[Path(path).name] = fig
        return out

    monkeypatch.setattr(plots, "save", spy)
    monkeypatch.setattr(os, "cpu_count", lambda: 1)
    return figures


# ----------------------------------------------------------------------------- checks


#: Unicode sub- and superscripts written as in mathtext: ``a₁`` -> ``a_1``.
_SCRIPTS = str.maketrans({"\N{SUBSCRIPT ONE}": "_1", "\N{SUBSCRIPT TWO}": "_2",
                          "\N{LATIN SUBSCRIPT SMALL LETTER V}": "_v",
                          "\N{SUPERSCRIPT PLUS SIGN}": "^+", "\N{SUPERSCRIPT MINUS}": "^-",
                          "\N{SUPERSCRIPT TWO}": "^2"})


def _plain(text: str) -> str:
    """``text`` without mathtext markup, its Unicode sub- and superscripts written as in
    mathtext: ``$\\zeta_b$`` -> ``zeta_b``, ``|Hᵥ⁺|`` -> ``|H_v^+|``."""
    return re.sub(r"[$\\{}]", "", text).translate(_SCRIPTS)


def _data_axes(fig: Any) -> list[Any]:
    return [ax for ax in fig.axes if not hasattr(ax, "_colorbar")]


def _data_lines(ax: Any) -> list[Any]:
    """Lines in data coordinates with points (reference lines and legend entries out)."""
    return [ln for ln in ax.get_lines() if ln.get_visible()
            and ln.get_transform() is ax.transData and np.size(ln.get_xdata()) > 0]


def _number(text: str) -> bool:
    try:
        float(text.replace("\N{MINUS SIGN}", "-"))
    except ValueError:
        return False
    return True


def _categorical(axis: Any) -> bool:
    """Ticks at fixed places labelled with names (bars of parameters), after a draw."""
    if not isinstance(axis.get_major_locator(), FixedLocator):
        return False
    return any(t.get_text() and not _number(t.get_text()) for t in axis.get_ticklabels())


def _values(ax: Any, col: int) -> list[np.ndarray]:
    out = [np.asarray(ln.get_xydata(), dtype=float)[:, col] for ln in _data_lines(ax)]
    for c in ax.collections:
        if isinstance(c, PathCollection) and c.get_offset_transform() is ax.transData:
            out.append(np.asarray(c.get_offsets(), dtype=float)[:, col])
    return out


def _decades(values: np.ndarray) -> float:
    v = values[np.isfinite(values) & (values > 0)]
    if v.size < 2:
        return 0.0
    lo, hi = np.percentile(v, [5.0, 95.0])
    return float(np.log10(hi / lo))


def _check_labels(ax: Any, name: str) -> None:
    for axis, label, shared in ((ax.xaxis, ax.get_xlabel(), ax.get_shared_x_axes()),
                                (ax.yaxis, ax.get_ylabel(), ax.get_shared_y_axes())):
        if _categorical(axis):
            continue
        if not label:  # carried by a sibling sharing this axis
            getter = "get_xlabel" if axis is ax.xaxis else "get_ylabel"
            label = next((getattr(s, getter)() for s in shared.get_siblings(ax)
                          if getattr(s, getter)()), "")
        assert label, f"{name}: an axis without a label"
        assert UNIT.search(label), f"{name}: no unit in brackets in {label!r}"


def _check_scales(ax: Any, name: str) -> None:
    for col, axis in ((0, ax.xaxis), (1, ax.yaxis)):
        if _categorical(axis):
            continue
        values = _values(ax, col)
        if not values:
            continue
        data = np.concatenate(values)
        span = _decades(data)
        if span >= LOG_FROM_DECADES and not np.any(data[np.isfinite(data)] < 0):
            assert axis.get_scale() == "log", (
                f"{name}: {'xy'[col]} data span {span:.1f} decades on a linear axis")
        if axis.get_scale() == "log":
            lo, hi = sorted(ax.get_xlim() if col == 0 else ax.get_ylim())
            assert np.log10(hi / lo) >= 1.0, f"{name}: a log axis over less than a decade"


def _check_limits(ax: Any, name: str) -> None:
    x0, x1 = sorted(ax.get_xlim())
    y0, y1 = sorted(ax.get_ylim())
    log_y = ax.get_yscale() == "log"
    for ln in _data_lines(ax):
        xy = np.asarray(ln.get_xydata(), dtype=float)
        x, y = xy[:, 0], xy[:, 1]
        fx, fy = x[np.isfinite(x)], y[np.isfinite(y)]
        tol_x = LIMIT_RTOL * (x1 - x0)
        assert fx.min() >= x0 - tol_x and fx.max() <= x1 + tol_x, (
            f"{name}: line {ln.get_label()!r} x in [{fx.min():g}, {fx.max():g}] outside "
            f"the limits [{x0:g}, {x1:g}]")
        if log_y:
            pos = fy[fy > 0]
            if pos.size == 0:
                continue
            assert pos.max() <= y1 * (1 + LIMIT_RTOL), f"{name}: a peak above the limits"
            assert np.mean(pos < y0) <= LOG_CUT_SHARE, (
                f"{name}: {np.mean(pos < y0):.0%} of {ln.get_label()!r} below the limits")
        else:
            tol_y = LIMIT_RTOL * (y1 - y0)
            assert fy.min() >= y0 - tol_y and fy.max() <= y1 + tol_y, (
                f"{name}: line {ln.get_label()!r} y in [{fy.min():g}, {fy.max():g}] outside "
                f"the limits [{y0:g}, {y1:g}]")


def _check_colorbars(ax: Any, name: str) -> None:
    mapped = list(ax.images) + [c for c in ax.collections if not isinstance(c, ContourSet)
                                and c.get_array() is not None]
    for artist in mapped:
        bar = artist.colorbar
        assert bar is not None, f"{name}: a colour map without a colour bar"
        label = bar.ax.get_ylabel() or bar.ax.get_xlabel()
        assert UNIT.search(label), f"{name}: colour bar label {label!r} without a unit"


def _dense(points: np.ndarray, step: float = 1.0) -> np.ndarray:
    """The polyline ``points`` (display coordinates) with a point every ``step`` pixels."""
    ok = np.all(np.isfinite(points), axis=1)
    out = [points[ok]]
    a, b = points[:-1], points[1:]
    both = ok[:-1] & ok[1:]
    a, b = a[both], b[both]
    n = np.ceil(np.hypot(*(b - a).T) / step).astype(int)
    for k in range(1, int(n.max(initial=0))):
        sel = n > k
        t = (k / n[sel])[:, None]
        out.append(a[sel] + t * (b[sel] - a[sel]))
    return np.concatenate(out)


def _line_points(ax: Any) -> list[tuple[np.ndarray, float]]:
    """Display points of every line drawn in ``ax`` (densified where a line is drawn)
    with the radius [px] they occupy (their marker's)."""
    px = ax.figure.dpi / 72.0
    out = []
    for ln in ax.get_lines():
        if not ln.get_visible() or np.size(ln.get_xdata()) == 0:
            continue
        with np.errstate(all="ignore"):
            d = ln.get_transform().transform(np.asarray(ln.get_xydata(), dtype=float))
        if ln.get_linestyle() not in ("None", "none", "", " "):
            out.append((_dense(d), 0.0))
        if ln.get_marker() not in (None, "None", "none", "", " "):
            out.append((d[np.all(np.isfinite(d), axis=1)], 0.5 * ln.get_markersize() * px))
    return out


def _inside(points: np.ndarray, box: Any, grow: float) -> int:
    return int(np.count_nonzero((points[:, 0] > box.x0 - grow) & (points[:, 0] < box.x1 + grow)
                                & (points[:, 1] > box.y0 - grow)
                                & (points[:, 1] < box.y1 + grow)))


def _check_text_clear(fig: Any, ax: Any, renderer: Any, name: str) -> int:
    """Optimum labels and in-axes legends clear of the lines; returns the labels seen."""
    frame = ax.get_window_extent(renderer)
    lines = _line_points(ax)
    labels = [t for t in ax.texts if t.get_gid() == "optimum-label" and t.get_visible()]
    boxes = [Text.get_window_extent(t, renderer) for t in labels]
    legend = ax.get_legend()
    legend_box = legend.get_window_extent(renderer) if legend is not None else None
    for t, box in zip(labels, boxes, strict=True):
        assert (box.x0 > frame.x0 and box.x1 < frame.x1 and box.y0 > frame.y0
                and box.y1 < frame.y1), f"{name}: label {t.get_text()!r} on a spine"
        for pts, r in lines:
            hit = _inside(pts, box, r)
            assert hit == 0, f"{name}: label {t.get_text()!r} over {hit} points of a line"
        for other, obox in zip(labels, boxes, strict=True):
            if other is not t:
                assert not box.overlaps(obox), f"{name}: labels {t.get_text()!r} and " \
                                               f"{other.get_text()!r} overlap"
        if legend_box is not None:
            assert not box.overlaps(legend_box), f"{name}: {t.get_text()!r} under the legend"
    if legend_box is not None and frame.contains(legend_box.x0 + 1, legend_box.y0 + 1) \
            and frame.contains(legend_box.x1 - 1, legend_box.y1 - 1):
        for pts, _ in lines:
            hit = _inside(pts, legend_box, 0.0)
            assert hit == 0, f"{name}: the legend covers {hit} points of a line"
    return len(labels)


#: Pixels by which two text boxes may touch (anti-aliased edges) [px].
TOUCH_PX = 0.5


def _shrunk(box: Any) -> Any:
    from matplotlib.transforms import Bbox

    return Bbox.from_extents(box.x0 + TOUCH_PX, box.y0 + TOUCH_PX, box.x1 - TOUCH_PX,
                             box.y1 - TOUCH_PX)


def _text_boxes(ax: Any, renderer: Any) -> list[Any]:
    """The drawn extents of the tick labels and label of each axis of ``ax`` and of its
    title (display coordinates)."""
    boxes = [axis.get_tightbbox(renderer) for axis in (ax.xaxis, ax.yaxis)]
    boxes += [t.get_window_extent(renderer) for t in (ax.title, ax._left_title,
                                                        ax._right_title) if t.get_text()]
    return [_shrunk(b) for b in boxes if b is not None and b.width > 0 and b.height > 0]


def _check_inside_and_apart(fig: Any, renderer: Any, name: str) -> None:
    """Every text inside the figure; the texts of each axes clear of the other axes, of
    their texts, of the suptitle and of the figure legends."""
    page = fig.bbox
    inside = [(f"axes {i}", ax.get_tightbbox(renderer)) for i, ax in enumerate(fig.axes)]
    title = fig._suptitle
    tops = [_shrunk(title.get_window_extent(renderer))] if title is not None else []
    tops += [_shrunk(lg.get_window_extent(renderer)) for lg in fig.legends]
    inside += [("suptitle or figure legend", b) for b in tops]
    for what, box in inside:
        assert (box.x0 >= page.x0 - TOUCH_PX and box.y0 >= page.y0 - TOUCH_PX
                and box.x1 <= page.x1 + TOUCH_PX and box.y1 <= page.y1 + TOUCH_PX), (
            f"{name}: {what} reaches out of the figure: {box.extents} in {page.extents}")
    texts = [_text_boxes(ax, renderer) for ax in fig.axes]
    frames = [_shrunk(ax.get_window_extent(renderer)) for ax in fig.axes]
    for i, mine in enumerate(texts):
        for box in mine:
            for j, frame in enumerate(frames):
                if j != i:
                    assert not box.overlaps(frame), (
                        f"{name}: a text of axes {i} over axes {j}: {box.extents}")
                    for other in texts[j]:
                        assert not box.overlaps(other), (
                            f"{name}: texts of axes {i} and {j} overlap: {box.extents}, "
                            f"{other.extents}")
            for top in tops:
                assert not box.overlaps(top), (
                    f"{name}: a text of axes {i} under the suptitle or a figure legend")


def check_figure(fig: Any, name: str, needles: tuple[str, ...] = ()) -> int:
    """Every check of the module docstring on ``fig``; returns the optimum labels."""
    canvas = FigureCanvasAgg(fig)  # saved figures are closed: a canvas of their own
    canvas.draw()
    renderer = canvas.get_renderer()
    axes = _data_axes(fig)
    assert axes, f"{name}: no axes"
    suptitle = fig.get_suptitle() if hasattr(fig, "get_suptitle") else ""
    titles = " ".join(_plain(" ".join([suptitle, *(ax.get_title() for ax in axes)])).split())
    for needle in needles:
        assert needle in titles, f"{name}: {needle!r} not in the titles {titles!r}"
    _check_inside_and_apart(fig, renderer, name)
    n_labels = 0
    for ax in axes:
        _check_labels(ax, name)
        _check_scales(ax, name)
        _check_limits(ax, name)
        _check_colorbars(ax, name)
        n_labels += _check_text_clear(fig, ax, renderer, name)
    return n_labels


# ------------------------------------------------------------------------ railride paper


#: The figures of ``railride paper``: the design and the position their titles name, and
#: the optima they label.
PAPER = {
    "fig2.png": (("a_1 = 1.3 m", "a_2 = 9.6 m", "x = 0 m", "in-phase", "H_v^+"), 0),
    "fig3.png": (("a_1 = 1.3 m", "x = 9.6 m", "antiphase", "H_v^-"), 0),
    "fig4.png": (("c_1 = 15.3 kN s/m", "x = 0 m", "x = 9.6 m"), 0),
    "fig5.png": (("zeta_c = 0.100", "above the axle", "λ ≥ 1.5 m (paper's band)"), 3),
    "fig6.png": (("zeta_b = 0.365 / 0.305 / 0.245", "x = 0 m"), 6),
    "fig7.png": (("zeta_b = 0.365 / 0.305 / 0.245", "x = 9.6 m"), 6),
    "fig8.png": (("zeta_b = 0.245", "zeta_c = 0.180", "x > 0: leading end"), 0),
    "comfort_map.png": (("zeta_b = 0.245", "zeta_c = 0.180", "along the car body"), 0),
}


def test_every_figure_of_railride_paper(captured, tmp_path):
    r = invoke("paper", "--no-band-study", "--out", tmp_path, "--json")
    assert r.exit_code == 0, r.output
    assert sorted(captured) == sorted(PAPER)
    for name, (needles, n_optima) in PAPER.items():
        assert check_figure(captured[name], name, needles) == n_optima, name
        assert (tmp_path / ("extension" if name == "comfort_map.png" else "") / name).is_file()


def test_filter_figures_explain_the_filters_and_leave_the_peaks_free(captured, tmp_path):
    from railride import paper_figures

    paper_figures._filter_figure("bounce", tmp_path / "fig2.png")
    fig = captured["fig2.png"]
    top = fig.axes[0]
    assert "in-phase filter" in top.get_ylabel() and "H_v^+" in _plain(top.get_ylabel())
    # the legend below the axes: the 11-14 Hz peaks at 120 km/h (up to 0.99) are free
    assert top.get_legend() is None and len(fig.legends) == 1
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    legend = fig.legends[0].get_window_extent(canvas.get_renderer())
    assert legend.y1 < min(ax.get_window_extent().y0 for ax in fig.axes)
    h = top.get_lines()[0]
    f, mag = np.asarray(h.get_xdata()), np.asarray(h.get_ydata())
    peak = mag[(f > 11) & (f < 14)].max()
    assert peak == pytest.approx(0.99, abs=0.01)  # |cos(w a1/V) cos(w a2/V)| near 12.8 Hz
    assert top.get_ylim()[1] >= peak


def test_paper_figures_identical_with_one_or_two_processes(reproduction, tmp_path):
    from railride import paper_figures

    one, two = tmp_path / "one", tmp_path / "two"
    one.mkdir()
    two.mkdir()
    a = paper_figures.write_all(reproduction, one, workers=1)
    b = paper_figures.write_all(reproduction, two, workers=2)
    assert [p.name for p in a] == [p.name for p in b] == [f"fig{k}.png" for k in range(2, 9)]
    for p, q in zip(a, b, strict=True):
        assert p.read_bytes() == q.read_bytes(), p.name


# ------------------------------------------------------------------------ the commands


@pytest.fixture(scope="module")
def cube(tmp_path_factory):
    from railride.sweep import SweepSpec, parse_range, run_sweep

    path = tmp_path_factory.mktemp("cube") / "small.nc"
    spec = SweepSpec(vehicle=railride.paper_vehicle(), speed_kmh=parse_range("80:200:4"),
                     zeta_primary=parse_range("0.2:0.4:3"),
                     zeta_secondary=parse_range("0.05:0.45:5"), x=np.array([0.0, 9.6]))
    run_sweep(spec, path, block=50)
    return path


#: Commands that write figures: arguments (``OUT`` the output directory), the file, the
#: needles of its titles and its optimum labels.
COMMANDS = {
    "frf": (["frf", "--speed-kmh", "120", "--x", "0", "--x", "9.6", "--bogie-pitch",
             "--points", "801", "--out", "OUT"], "frf.png", ("x = 0, 9.6 m", "120 km/h"), 0),
    "optimize-above-bogie": (["optimize", "--speed-kmh", "120", "--target", "above-bogie",
                              "--out", "OUT"], "optimum_curve.png",
                             ("x = 9.6 m", "zeta_b = 0.300", "120 km/h"), 1),
    "optimize-primary": (["optimize", "--speed-kmh", "180", "--target", "primary",
                          "--out", "OUT"], "optimum_curve.png",
                         ("above the axle", "zeta_c = 0.100", "180 km/h"), 1),
    "modes": (["modes", "--shapes", "--out", "OUT"], "modes.png",
              ("Passenger car of the reference paper",), 0),
    "track-show": (["track", "show", "dumitriu", "--out", "OUT"], "track_dumitriu.png",
                   ("dumitriu", "all wavelengths"), 0),
    "track-show-band": (["track", "show", "fra-4", "--lambda-min", "2", "--lambda-max", "100",
                         "--out", "OUT"], "track_fra-4.png", ("fra-4", "λ = 2-100 m"), 0),
    "comfort-map": (["study", "comfort-map", "--speed-kmh", "80:200:4", "--x", "-9.6:9.6:3",
                     "--out", "OUT"], "comfort_map.png",
                    ("zeta_b = 0.300", "zeta_c = 0.100", "along the car body"), 0),
    "flexible": (["study", "flexible", "--bending-hz", "9:12:2", "--speed-kmh", "120:240:2",
                  "--out", "OUT"], "flexible_study.png", ("x = 0 m", "centre"), 0),
    "simulate": (["simulate", "--speed-kmh", "120", "--length-m", "500", "--seed", "0",
                  "--x", "0", "--x", "9.6", "--out", "OUT"], "simulation.png",
                 ("x = 0, 9.6 m", "120 km/h", "seed 0"), 0),
    "plot": (["plot", "CUBE", "--x", "9.6", "--fix", "zeta_primary=0.3", "--out",
              "OUT/map.png"], "map.png", ("zeta_b = 0.3", "x = 9.6 m"), 0),
    "robust": (["robust", "--speed-kmh", "120:200:2", "--x", "9.6", "--out", "OUT"],
               "robust.png", ("x = 9.6 m", "Passenger car", "120-200 km/h"), 1),
    "pareto": (["pareto", "--speed-kmh", "160", "--zeta-primary", "0.1:0.6:4",
                "--zeta-secondary", "0.05:0.4:5", "--out", "OUT"], "pareto.png",
               ("160 km/h", "x = 0 m"), None),
    "sensitivity": (["sensitivity", "--speed-kmh", "160", "--samples", "8", "--out", "OUT"],
                    "sensitivity.png", ("160 km/h", "x = 9.6 m"), 0),
}


@pytest.mark.parametrize("key", sorted(COMMANDS))
def test_every_figure_of_the_commands(captured, tmp_path, cube, key):
    args, name, needles, n_optima = COMMANDS[key]
    out = tmp_path / "out"
    argv = [a.replace("OUT", str(out)).replace("CUBE", str(cube)) for a in args]
    r = invoke(*argv, "--json")
    assert r.exit_code == 0, r.output
    files = json.loads(r.stdout)["files"]
    assert any(Path(f).name == name for f in files), files
    assert name in captured, sorted(captured)
    labelled = check_figure(captured[name], f"{key}: {name}", needles)
    if n_optima is not None:  # the front's labelled ends depend on the front
        assert labelled == n_optima


# ------------------------------------------------- shared figures of the other studies
# robust, pareto and sensitivity figures through the functions of railride.plots


def _save(ax: Any, path: Path) -> Any:
    fig = ax.figure
    plots.save(fig, path)
    return fig


def test_robust_map_is_smooth_with_a_labelled_colour_bar(captured, tmp_path):
    from railride.design import robust_damping

    v = railride.paper_vehicle()
    r = robust_damping(v, speed_kmh=[120.0, 200.0], x=9.6, grid=(6, 6))
    ax = plots.plot_robust(r, objective="worst", x=9.6, design=plots.design_label(v, damping=False))
    fig = _save(ax, tmp_path / "robust.png")
    assert check_figure(fig, "robust.png", ("x = 9.6 m", "Passenger car", "120-200 km/h")) == 1
    image = ax.images[0]
    # interpolated for display: a fine grid through the 6 x 6 search grid's values
    assert image.get_array().shape == (plots.FINE_POINTS, plots.FINE_POINTS)
    finite = r.grid_objective[np.isfinite(r.grid_objective)]
    assert np.nanmin(image.get_array()) >= finite.min() * (1 - 1e-12)  # no overshoot
    assert np.nanmax(image.get_array()) <= finite.max() * (1 + 1e-12)
    assert "worst case over 120-200 km/h" in image.colorbar.ax.get_ylabel()
    assert "[m/s$^2$]" in image.colorbar.ax.get_ylabel()


def test_pareto_front_over_the_designs_evaluated(captured, tmp_path):
    from railride.design import pareto_front
    from railride.sweep import SweepSpec, parse_range, run_sweep

    v = railride.paper_vehicle()
    zp, zs = parse_range("0.05:1:6"), parse_range("0.02:0.6:6")
    ds = run_sweep(SweepSpec(vehicle=v, speed_kmh=np.array([120.0]), zeta_primary=zp,
                             zeta_secondary=zs, x=np.array([0.0])))
    a = ds.comfort_index_n.values[0, :, :, 0].ravel()
    b = ds.bogie_pitch_rms_m_s2.values[0].ravel()
    idx = pareto_front(a, b)
    gp, gs = np.meshgrid(zp, zs, indexing="ij")
    designs = np.column_stack([gp.ravel()[idx], gs.ravel()[idx]])
    ax = plots.plot_pareto(a, b, a[idx], b[idx], speed_kmh=120.0, x=0.0,
                           zeta_primary=gp.ravel(), front_designs=designs,
                           design=plots.design_label(v, damping=False))
    fig = _save(ax, tmp_path / "pareto.png")
    n = check_figure(fig, "pareto.png", ("120 km/h", "x = 0 m", "Passenger car"))
    assert n == (2 if len(idx) > 1 else 1)
    front = ax.get_lines()[0]
    assert np.sort(front.get_xdata()) == pytest.approx(np.sort(a[idx]), rel=1e-12)


def test_sobol_bars_within_the_index_range(captured, tmp_path):
    import warnings

    from railride.design import sobol_indices

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # too few samples for stable indices, on purpose
        r = sobol_indices(lambda p: p[0] + 0.1 * p[1], [(0, 1), (0, 1)], ["a", "b"], n=64,
                          bootstrap=20)
    ax = plots.plot_sobol(r, title="y = a + 0.1 b, a and b uniform on [0, 1]")
    fig = _save(ax, tmp_path / "sensitivity.png")
    check_figure(fig, "sensitivity.png", ("a + 0.1 b",))
    lo, hi = ax.get_ylim()
    assert lo <= -0.1 and hi >= 1.15  # the range of an index, [0, 1], with room
    assert ax.get_xticks() == pytest.approx([0, 1])


def test_optimum_curve_over_the_bounds_with_its_points(captured, tmp_path):
    from railride.optimize import optimal_damping

    v = railride.paper_vehicle()
    r = optimal_damping(v, 120 / 3.6, "above-bogie", band_sensitivity=False)
    ax = plots.plot_optimum(r, design=plots.design_label(v, damping=False))
    fig = _save(ax, tmp_path / "optimum_curve.png")
    assert check_figure(fig, "optimum_curve.png", ("Passenger car", "x = 9.6 m")) == 1
    assert ax.get_xlim() == pytest.approx(r.bounds, abs=0)
    smooth, points = ax.get_lines()[:2]
    assert np.size(smooth.get_xdata()) >= 100  # drawn smooth through the computed points
    assert points.get_xdata() == pytest.approx(r.curve_damping_ratio, abs=0)
    # the interpolation passes through every computed point and the optimum
    at = np.interp(r.curve_damping_ratio, smooth.get_xdata(), smooth.get_ydata())
    assert at == pytest.approx(r.curve_rms, rel=2e-3)
    assert np.min(smooth.get_ydata()) == pytest.approx(r.rms, rel=1e-3)


def test_label_optimum_keeps_clear_of_a_crowd(tmp_path):
    import matplotlib.pyplot as plt

    fig, ax = plots.new_axes(figsize=(5, 3.5))
    x = np.linspace(0, 1, 400)
    for k in range(6):  # curves through and around the labelled point
        ax.plot(x, (x - 0.5) ** 2 * (1 + k) + 0.02 * k, label=f"curve {k}")
    ax.plot(x, 0.5 - x, "k")
    ax.plot([0.5], [0.0], "o")
    ax.legend(loc="upper center")
    labels = [plots.label_optimum(ax, 0.5, 0.0, "the optimum, 0.500"),
              plots.label_optimum(ax, 0.52, 0.02, "a second one")]
    for dpi in (72, 100, 150):  # placed at draw time, at any resolution
        fig.set_dpi(dpi)
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        assert _check_text_clear(fig, ax, renderer, f"crowd at {dpi} dpi") == 2
        assert not Text.get_window_extent(labels[0], renderer).overlaps(
            Text.get_window_extent(labels[1], renderer))
    plt.close(fig)


def test_fine_grid_passes_through_the_data_without_overshoot():
    x = np.array([0.0, 1.0, 2.0, 3.0])
    y = np.array([0.0, 0.5, 2.0])
    z = np.array([[0.0, 1.0, 1.0], [0.0, 1.0, 5.0], [3.0, 3.0, 3.0], [3.0, 2.0, np.inf]])
    xf, yf, zf = plots.fine_grid(x, y, z, points=61)
    assert xf[0] == 0.0 and xf[-1] == 3.0 and yf[-1] == 2.0
    ix = [int(np.argmin(abs(xf - v))) for v in x]
    iy = [int(np.argmin(abs(yf - v))) for v in y]
    on = zf[np.ix_(ix, iy)]
    finite = np.isfinite(z)
    np.testing.assert_allclose(on[finite], z[finite], rtol=0, atol=1e-12)
    assert np.isnan(on[~finite]).all()  # the cell of the missing value left blank
    assert np.nanmin(zf) >= 0.0 and np.nanmax(zf) <= 5.0  # within the data: no overshoot


def test_comfort_map_with_a_title_of_two_lines_keeps_its_texts_apart(captured, tmp_path):
    import warnings

    from railride.studies import comfort_map

    band = railride.Band(f_min=0.5, f_max=80.0, wavelength_min=1.5, wavelength_max=120.0,
                         clip_to_validity=True, name="measured")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # x = +-12.5 m lies beyond the car body, on purpose
        m = comfort_map(railride.paper_vehicle(), x=[-12.5, 0.0, 12.5],
                        speed_kmh=[40.0, 180.0, 320.0], band=band)
    ax = m.plot()
    fig = _save(ax, tmp_path / "comfort_map.png")
    check_figure(fig, "comfort map, two lines of title", ("zeta_b = 0.300", "clipped"))
    assert "\n" in fig.get_suptitle()  # the title on two lines: the axes lowered for it
    top = 4.4 * (1 - max(a.get_position().y1 for a in fig.axes))
    assert top == pytest.approx(0.4584 + plots._SUPTITLE_LINE, abs=1e-9)  # [in]


def test_pchip_agrees_with_scipys():
    from scipy.interpolate import PchipInterpolator

    rng = np.random.default_rng(7)
    for n in (2, 3, 4, 9, 41):  # a line, the end formulas alone, and with interior slopes
        x = np.cumsum(rng.uniform(0.1, 2.0, n))
        y = rng.normal(size=(n, 4))
        y[rng.uniform(size=y.shape) < 0.2] = 0.0  # flat stretches and sign changes
        xn = np.linspace(x[0], x[-1], 257)
        ref = PchipInterpolator(x, y, axis=0)(xn)
        np.testing.assert_allclose(plots._pchip(x, y, xn, axis=0), ref, rtol=0,
                                   atol=1e-13 * np.abs(y).max())
        np.testing.assert_allclose(plots._pchip(x, y.T, xn, axis=1), ref.T, rtol=0,
                                   atol=1e-13 * np.abs(y).max())


def test_pchip_keeps_monotone_data_monotone():
    x = np.array([0.0, 1.0, 1.5, 4.0, 4.2, 9.0])
    y = np.array([0.0, 0.1, 3.0, 3.05, 8.0, 8.0])  # steep and flat stretches
    xn = np.linspace(0.0, 9.0, 2001)
    f = plots._pchip(x, y, xn)
    assert np.all(np.diff(f) >= -1e-12)  # no wiggle below a flat or rising stretch
    np.testing.assert_allclose(plots._pchip(x, y, x), y, rtol=0, atol=1e-12)


def test_fixed_layout_puts_the_axes_at_their_boxes():
    fig, axes = plots.new_axes(1, 2, figsize=(8.0, 4.0), pyplot=False,
                               boxes=((0.5, 0.6, 4.3, 0.4), (4.4, 0.6, 0.2, 0.4)))
    fig.suptitle("a title")
    FigureCanvasAgg(fig).draw()
    left, right = (ax.get_position() for ax in axes)
    assert (left.x0 * 8, left.y0 * 4, 8 - left.x1 * 8, 4 - left.y1 * 4) == pytest.approx(
        (0.5, 0.6, 4.3, 0.4), abs=1e-12)
    assert (right.x0 * 8, 8 - right.x1 * 8) == pytest.approx((4.4, 0.2), abs=1e-12)
    assert fig._suptitle.get_position()[1] == pytest.approx(1 - plots.TITLE_PAD / 4, abs=1e-12)


@pytest.mark.parametrize("box", [(0.5, 0.6, 0.2), (0.5, float("nan"), 0.2, 0.4)])
def test_fixed_layout_refuses_a_bad_box(box):
    from railride.errors import InputError

    fig, _ = plots.new_axes(pyplot=False)
    with pytest.raises(InputError, match="boxes"):
        plots.fixed_layout(fig, [box])


@pytest.mark.parametrize(("band", "text"), [
    (PAPER_BAND, "λ ≥ 1.5 m (paper's band)"),
    (DEFAULT_BAND, "0.4-80 Hz (default band)"),
    (railride.Band(f_max=20.0, wavelength_max=100.0), "0-20 Hz, λ ≤ 100 m"),
    ("paper band (f >= 0 Hz, wavelength >= 1.5 m)", "λ ≥ 1.5 m (paper's band)"),
])
def test_band_label(band, text):
    assert plots.band_label(band) == text


@pytest.mark.parametrize("name", [None, "default", "paper", "my own band"])
def test_band_label_from_text_equals_from_band(name: str | None) -> None:
    """A band's title text is the same from the band and from its ``str()`` (which the
    study results keep), a name with spaces included."""
    import dataclasses

    import railride
    from railride.plots import band_label

    for band in (railride.DEFAULT_BAND, railride.PAPER_BAND,
                 railride.Band(f_min=0.5, f_max=20.0, wavelength_min=2.0)):
        b = dataclasses.replace(band, name=name)
        assert band_label(str(b)) == band_label(b)
        assert band_label(b).count("(") == band_label(b).count(")")


def test_drawing_process_import_draws_the_same_figure(tmp_path):
    """plots._import_for_files (matplotlib imported without the signatures and docstrings
    of the artists' set(), the 3D projection or fontTools.agl, in the drawing processes of
    railride paper) draws two figures byte for byte as the usual import does, puts
    matplotlib's functions back, leaves no blocked module behind, and fontTools.agl loads
    at its first use with the values of the module itself (Á is U+00C1 in the Adobe Glyph
    List)."""
    import subprocess
    import sys

    from railride import paper_figures

    script = (
        "import sys, matplotlib; matplotlib.use('Agg')\n"
        "import matplotlib.artist as a; kwdoc = a.kwdoc\n"
        "update = a.Artist._update_set_signature_and_docstring.__func__\n"
        "from railride import plots, paper_figures\n"
        "plots._import_for_files()\n"
        "assert a.kwdoc is kwdoc and 'matplotlib.figure' in sys.modules\n"
        # imported without the property tables (a normal import lists agg_filter in the
        # docstring and the signature of each artist's set())
        "from matplotlib.figure import Figure\n"
        "assert 'agg_filter' not in (Figure.set.__doc__ or ''), Figure.set.__doc__\n"
        "assert not hasattr(Figure.set, '__signature__')\n"
        "assert a.Artist._update_set_signature_and_docstring.__func__ is update\n"
        "from matplotlib.lines import Line2D\n"
        "print(len(a.kwdoc(Line2D)) > 1000)\n"
        "from pathlib import Path\n"
        f"paper_figures._filter_figure('bounce', Path({str(tmp_path / 'a.png')!r}))\n"
        f"paper_figures._figure4(Path({str(tmp_path / 'a4.png')!r}))\n"
        # left out where matplotlib can do without it (3.8.0 cannot)
        "import inspect, matplotlib.projections as pr\n"
        "guarded = 'except Exception' in inspect.getsource(pr)\n"
        "assert ('mpl_toolkits.mplot3d' in sys.modules) is not guarded\n"
        "assert ('3d' in pr.get_projection_names()) is not guarded\n"
        "import fontTools, fontTools.agl as agl\n"
        "assert type(agl).__name__ == '_LazyModule', type(agl)\n"
        "assert agl.toUnicode('Aacute') == '\\u00c1'\n"
        "assert type(sys.modules['fontTools.agl']).__name__ == 'module'\n"
        "assert fontTools.agl is sys.modules['fontTools.agl']\n"
        "assert fontTools.agl.AGL2UV['Aacute'] == 0xC1\n"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         check=True)
    assert out.stdout.split() == ["True"], out.stdout + out.stderr
    paper_figures._filter_figure("bounce", tmp_path / "b.png")
    paper_figures._figure4(tmp_path / "b4.png")
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()
    assert (tmp_path / "a4.png").read_bytes() == (tmp_path / "b4.png").read_bytes()


def test_decade_labels_in_unicode_on_log_axes_of_many_decades(tmp_path):
    """A logarithmic axis of more than DECADE_TICKS_ABOVE decades with matplotlib's own
    labels is labelled 10⁻⁴ ... 10¹ (superscript digits, no mathtext), as the mathtext
    labels it replaces read; a shorter one, another base and a formatter of the user's
    are left alone."""
    from matplotlib.ticker import FuncFormatter, LogFormatterSciNotation

    fig, axes = plots.new_axes(2, 2, figsize=(8.0, 6.0), pyplot=False)
    (many, few), (base2, own) = axes
    many.semilogy([1.0, 2.0], [1e-4, 10.0])
    many.set_ylim(1e-4, 10.0)
    few.semilogy([1.0, 2.0], [0.1, 10.0])
    base2.semilogy([1.0, 2.0], [1e-4, 10.0], base=2)
    own.semilogy([1.0, 2.0], [1e-4, 10.0])
    mine = FuncFormatter(lambda x, pos: f"{x:g}")
    own.yaxis.set_major_formatter(mine)
    plots.save(fig, tmp_path / "f.png")
    labels = {t.get_text() for t in many.get_yticklabels() if t.get_visible()}
    want = {"10\u207b\u2074", "10\u207b\u00b3", "10\u207b\u00b2", "10\u207b\u00b9",
            "10\u2070", "10\u00b9"}
    assert want <= labels and not any("$" in t for t in labels), labels
    assert type(few.yaxis.get_major_formatter()) is LogFormatterSciNotation
    assert type(base2.yaxis.get_major_formatter()) is LogFormatterSciNotation
    assert own.yaxis.get_major_formatter() is mine
    # the same label as matplotlib's for each decade, once mathtext is read: 10^e
    fallback = LogFormatterSciNotation()
    for e in range(-12, 13):
        text = plots._decade_text(10.0**e, fallback=fallback)
        digits = text[2:].translate(str.maketrans("\u207b\u2070\u00b9\u00b2\u00b3\u2074"
                                                  "\u2075\u2076\u2077\u2078\u2079",
                                                  "-0123456789"))
        assert text[:2] == "10" and int(digits) == e, text
    # not a decade: matplotlib's label
    assert plots._decade_text(2e-3, fallback=fallback) == fallback(2e-3)
