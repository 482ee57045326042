"""Figures of results (matplotlib). The numerical modules never import this one.

Every figure of railride is drawn through the pieces of this module, so that one set of
rules holds everywhere:

* :func:`style` (a context of :data:`STYLE`) and :func:`new_axes`: font sizes, a colour and
  line-style cycle that stays distinct in grey print, constrained layout, or fixed places
  (:func:`fixed_layout`) for a figure whose texts are known;
* :func:`save`: PNG at :data:`DPI`, written atomically;
* :func:`label_optimum`: a label placed at draw time where it overlaps no curve, marker,
  other label, legend or spine;
* :func:`colorbar`: a colour bar with its quantity and unit;
* :func:`fine_grid` and :func:`draw_map`: a map interpolated for display (shape-preserving,
  no overshoot) with contours from the fine grid, the one drawing of every map (the
  comfort map, Figure 8, the sweep heat map, the robust design's objective);
* :func:`log_if_decades`: a logarithmic axis where the data span decades;
* :func:`band_label`: an integration band as a reader expects it in a title.
"""

from __future__ import annotations

__all__ = [
    "COLOURS",
    "DPI",
    "LINESTYLES",
    "PAPER_STYLES",
    "STYLE",
    "TITLE_PAD",
    "band_label",
    "colorbar",
    "design_label",
    "draw_map",
    "fine_grid",
    "fixed_layout",
    "label_optimum",
    "legend_outside",
    "log_if_decades",
    "new_axes",
    "plot_acceleration_psd",
    "plot_comfort",
    "plot_comfort_map",
    "plot_flexible_study",
    "plot_frequency_response",
    "plot_modes",
    "plot_optimum",
    "plot_pareto",
    "plot_rms",
    "plot_robust",
    "plot_simulation",
    "plot_sobol",
    "plot_sweep_heatmap",
    "plot_track_spectra",
    "save",
    "set_title",
    "style",
    "suptitle",
]

import functools
import math
import re
import types
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar, cast

import numpy as np
from cycler import cycler
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.colorbar import Colorbar
    from matplotlib.figure import Figure
    from matplotlib.text import Annotation

    from .comfort.vehicle import ComfortResult
    from .design import RobustResult, SobolResult
    from .model import Modes
    from .optimize import OptimumResult
    from .response import FrequencyResponse
    from .simulate import SimulationResult
    from .spectra import AccelerationPsd, Band, RmsResult
    from .studies import ComfortMap, FlexibleStudy
    from .track import TrackSpectrum

#: Line styles of the paper's figures: 120, 180, 240 km/h, non-filtering.
PAPER_STYLES = {120: "-", 180: "--", 240: "-.", "none": ":"}

#: Resolution of the saved PNG files [dots per inch].
DPI = 150

#: Line colours (Okabe and Ito's colour-blind safe set, yellow left out: too pale on white).
COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9")

#: Line styles cycled with :data:`COLOURS`: the n-th line differs from the others in both.
LINESTYLES: tuple[Any, ...] = ("-", "--", "-.", ":", (0, (6, 1.5, 1, 1.5, 1, 1.5)),
                               (0, (9, 2)))

#: Points of a fine grid along each axis of a map drawn for display (:func:`fine_grid`).
FINE_POINTS = 160


#: The rcParams of every figure (:func:`style`).
STYLE: dict[str, Any] = {
    "font.size": 9.0,
    "axes.titlesize": 9.5,
    "axes.labelsize": 9.0,
    "figure.titlesize": 10.5,
    "legend.fontsize": 8.0,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "axes.grid": True,
    "grid.alpha": 0.35,
    "grid.linewidth": 0.5,
    "lines.linewidth": 1.3,
    "lines.markersize": 4.0,
    "legend.framealpha": 0.9,
    "legend.handlelength": 2.6,
    "axes.prop_cycle": cycler(color=list(COLOURS), linestyle=list(LINESTYLES)),
    "image.cmap": "viridis",
    # glyphs unhinted: the same text to the eye at 150 dpi (advances a fraction of a pixel
    # apart), without FreeType's interpreter of the font's hinting programs, a sixth of
    # the time a figure takes
    "text.hinting": "no_hinting",
    "savefig.dpi": DPI,
    "figure.dpi": 100,
    "figure.constrained_layout.h_pad": 0.04,
    "figure.constrained_layout.w_pad": 0.04,
}


@contextmanager
def style() -> Iterator[None]:
    """The shared style of railride's figures, as a context.

    Artists take most of their properties when they are made, so a figure is drawn in
    full inside it; :func:`new_axes`, :func:`save` and every ``plot_*`` function of this
    module enter it themselves.

    Yields
    ------
    None
        Inside, ``matplotlib.rcParams`` hold :data:`STYLE`; they are restored on exit.
    """
    import matplotlib

    with matplotlib.rc_context(cast(Any, STYLE)):
        yield


_F = TypeVar("_F", bound=Callable[..., Any])


def _styled(fn: _F) -> _F:
    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        with style():
            return fn(*args, **kwargs)

    return cast(_F, wrapper)


def new_axes(nrows: int = 1, ncols: int = 1, *,
             boxes: Sequence[tuple[float, float, float, float]] | None = None,
             pyplot: bool = True, **kwargs: Any) -> tuple[Figure, Any]:
    """A figure and axes on the non-interactive Agg canvas, in the shared style.

    Parameters
    ----------
    nrows, ncols : int
        Rows and columns of axes.
    boxes : sequence of (float, float, float, float), optional
        Fixed places of the axes (:func:`fixed_layout`) [in], in place of constrained
        layout: for a figure whose texts are known, laid out in a fraction of the time.
    pyplot : bool
        Made through ``matplotlib.pyplot`` (shown by a notebook, closed by :func:`save`);
        ``False``: a figure on an Agg canvas of its own, for a file only.
    **kwargs
        Passed to ``matplotlib.pyplot.subplots`` (``figsize`` in inches, ``sharex``, ...);
        the layout is ``"constrained"`` unless ``layout`` or ``boxes`` say otherwise.

    Returns
    -------
    fig : matplotlib.figure.Figure
    ax : matplotlib.axes.Axes or ndarray of them
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    if boxes is not None:
        kwargs["layout"] = None
    kwargs.setdefault("layout", "constrained")
    with style():
        if pyplot:
            import matplotlib.pyplot as plt

            fig, ax = plt.subplots(nrows, ncols, **kwargs)
        else:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure

            grid = {k: kwargs.pop(k) for k in ("sharex", "sharey", "squeeze", "subplot_kw",
                                                "gridspec_kw", "width_ratios",
                                                "height_ratios") if k in kwargs}
            fig = Figure(**kwargs)
            FigureCanvasAgg(fig)
            ax = fig.subplots(nrows, ncols, **grid)
        if boxes is not None:
            fixed_layout(fig, boxes)
    return fig, ax


#: Space between a figure's top edge and its suptitle under :func:`fixed_layout` [in]
#: (as constrained layout leaves it: ``figure.constrained_layout.h_pad``).
TITLE_PAD = 0.04


@functools.cache
def _fixed_layout_class() -> type:
    from matplotlib.layout_engine import LayoutEngine

    class FixedLayout(LayoutEngine):
        """Axes at fixed distances from the figure's edges [in], the suptitle at the top."""

        _adjust_compatible = False
        _colorbar_gridspec = True  # colour bars split their axes' place in the grid

        def __init__(self, boxes: Sequence[tuple[float, float, float, float]]) -> None:
            super().__init__()
            self._params = {"boxes": tuple(tuple(float(v) for v in b) for b in boxes)}

        def set(self, *, boxes: Any = None) -> None:
            if boxes is not None:
                self._params["boxes"] = tuple(tuple(float(v) for v in b) for b in boxes)

        def execute(self, fig: Any) -> None:
            width, height = fig.get_size_inches()
            for ax, (left, bottom, right, top) in zip(fig.axes, self._params["boxes"],
                                                      strict=False):
                ax.set_position([left / width, bottom / height,
                                 1.0 - (left + right) / width, 1.0 - (bottom + top) / height])
                if (ax.xaxis.get_ticks_position() == "bottom"
                        and ax.xaxis.get_label_position() == "bottom"):
                    # nothing above the axes: the title stays where matplotlib would
                    # place it (its pad above the top edge), without measuring every tick
                    # label of the axes at each draw to find that out
                    ax._autotitlepos = False
            title = getattr(fig, "_suptitle", None)
            if title is not None and getattr(title, "_autopos", False):
                title.set_y(1.0 - TITLE_PAD / height)

    return FixedLayout


def fixed_layout(fig: Figure, boxes: Sequence[tuple[float, float, float, float]]) -> None:
    """Lay ``fig`` out with its axes at fixed places instead of constrained layout.

    Constrained layout measures every text of the figure twice before it is drawn, about
    half the time a figure takes; a figure whose texts are known (those of ``railride
    paper``) is laid out once, with the places it gives, and drawn in the rest of the
    time. A figure legend placed ``"outside lower center"`` stays at the bottom edge, a
    colour bar made after this call splits its axes' place in the grid (as without a
    layout), and the suptitle is :data:`TITLE_PAD` below the top edge.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    boxes : sequence of (float, float, float, float)
        ``(left, bottom, right, top)`` of each axes of ``fig.axes`` in order (colour bars,
        made later, after the axes they belong to): the distances of its edges from the
        figure's left, bottom, right and top edges [in]. Axes beyond them keep their place.

    Returns
    -------
    None
        The places are applied each time ``fig`` is drawn.
    """
    from .errors import InputError

    rows = [tuple(b) for b in boxes]
    bad = [b for b in rows if len(b) != 4 or not all(math.isfinite(float(v)) for v in b)]
    if bad:
        raise InputError([("boxes", f"each box is (left, bottom, right, top) in inches, "
                                    f"got {bad[0]!r}")])
    fig.set_layout_engine(_fixed_layout_class()(rows))


def save(fig: Figure, path: str | Path) -> Path:
    """Save ``fig`` as PNG at :data:`DPI` (atomically: written to a temporary name, then
    renamed) and close it.

    A figure with a layout engine (:func:`new_axes` gives constrained layout, or fixed
    places) is laid out once at :data:`DPI`, drawn once and written by :func:`_write_png`;
    one without is cropped to its drawn extent.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or Path
        The PNG file.

    Returns
    -------
    Path
        ``path``.
    """
    import os
    import sys

    from matplotlib.backends.backend_agg import FigureCanvasAgg

    p = Path(path)
    tmp = p.with_name(f".{p.name}.{os.getpid()}.part")
    try:
        with style():
            engine = fig.get_layout_engine()
            if engine is not None:  # savefig would draw twice: once to lay out, once to print
                _decade_ticks(fig)
                fig.set_dpi(DPI)
                engine.execute(fig)
                fig.set_layout_engine(None)  # laid out: no engine, no layout draw
            if engine is not None and type(fig.canvas) is FigureCanvasAgg:
                fig.canvas.draw()
                _write_png(np.asarray(fig.canvas.buffer_rgba()), tmp)
            else:
                extra: dict[str, Any] = {} if engine is not None else {"bbox_inches": "tight"}
                fig.savefig(tmp, dpi=DPI, format="png", pil_kwargs={"compress_level": 3},
                            **extra)
        tmp.replace(p)
    finally:
        tmp.unlink(missing_ok=True)
        plt = sys.modules.get("matplotlib.pyplot")
        if plt is not None:  # a figure of pyplot's (one on a canvas of its own has nothing)
            plt.close(fig)
    return p


def _png_chunk(kind: bytes, data: bytes) -> bytes:
    import struct
    import zlib

    return (struct.pack(">I", len(data)) + kind + data
            + struct.pack(">I", zlib.crc32(kind + data)))


def _write_png(rgba: NDArray[np.uint8], path: Path) -> None:
    """Write the image ``rgba`` (height, width, 4) to ``path`` as PNG at :data:`DPI`.

    The rows unfiltered, deflated at level 3, and the ``Software`` text matplotlib writes:
    the same pixels as ``savefig`` in about a third of the time, a file of about the same
    size (a plot is mostly flat colour, which deflate takes in long runs; the adaptive row
    filters Pillow tries for each row cost more than they save).

    The file is laid out as ISO/IEC 15948:2004 (the PNG specification) states: the
    signature, then the chunks ``IHDR`` (8-bit RGBA, no interlace), ``tEXt``, ``pHYs``
    (pixels per metre), one ``IDAT`` (zlib stream of the rows, each after its filter-type
    byte 0) and ``IEND``, each with its CRC-32.
    """
    import struct
    import zlib

    import matplotlib

    height, width, _ = rgba.shape
    rows = np.empty((height, 1 + 4 * width), dtype=np.uint8)
    rows[:, 0] = 0  # filter type None
    rows[:, 1:] = rgba.reshape(height, 4 * width)
    per_metre = int(DPI / 0.0254 + 0.5)
    software = f"Matplotlib version{matplotlib.__version__}, https://matplotlib.org/"
    with open(path, "wb") as fh:
        fh.write(b"\x89PNG\r\n\x1a\n")
        fh.write(_png_chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)))
        fh.write(_png_chunk(b"tEXt", b"Software\x00" + software.encode("latin-1")))
        fh.write(_png_chunk(b"pHYs", struct.pack(">IIB", per_metre, per_metre, 1)))
        fh.write(_png_chunk(b"IDAT", zlib.compress(rows.data, 3)))
        fh.write(_png_chunk(b"IEND", b""))


def _import_for_files() -> None:
    """Import matplotlib's figure and Agg canvas for a process that only draws railride's
    figures into files, leaving out what such a process never uses:

    * the docstring and the signature matplotlib writes for the ``set`` method of each
      artist class as it defines the class (a table of every property of the class, by
      :func:`matplotlib.artist.kwdoc`, and a parameter for each, by inspecting every
      ``set_`` and ``get_`` method): only introspection reads them (``help``), not
      ``set`` itself; the property tables that matplotlib's docstring interpolation asks
      for meanwhile are kept empty in that process too;
    * the 3D projection (``mpl_toolkits.mplot3d``, which :mod:`matplotlib.projections`
      imports where it can): not registered in that process (where matplotlib needs
      it, 3.8.0, it is imported);
    * ``fontTools.agl`` (the Adobe Glyph List, imported by :mod:`matplotlib.dviread` and
      read there for TeX's fonts only): a stand-in (:class:`_LazyModule`) loads it at the
      first use of one of its names.

    Without the signatures, the 3D projection and the glyph list, matplotlib's import
    and the warm-up execute about a fifth fewer instructions (docs/performance.md).
    Drawing is unchanged: the same figures, byte for byte (tests/test_figures.py)."""
    import sys

    import matplotlib.artist as artist

    kwdoc = getattr(artist, "kwdoc", None)
    # made for each artist class as matplotlib defines it: the signature and docstring of
    # its set(); here only the mark that the class has its own (_mark_set_only)
    update = vars(artist.Artist).get(_SET_UPDATE)
    try:
        if callable(kwdoc):
            artist.kwdoc = lambda cls: ""  # type: ignore[assignment]
        if isinstance(update, classmethod):
            setattr(artist.Artist, _SET_UPDATE, classmethod(_mark_set_only))
        if "fontTools.agl" not in sys.modules:
            try:
                _LazyModule.install("fontTools.agl")
            except ImportError:  # no fontTools: matplotlib's import says so itself
                pass
        _import_projections_without_3d()
        import matplotlib.backends.backend_agg
        import matplotlib.figure  # noqa: F401
    finally:
        if callable(kwdoc):
            artist.kwdoc = kwdoc
        if isinstance(update, classmethod):
            setattr(artist.Artist, _SET_UPDATE, update)


def _import_projections_without_3d() -> None:
    """Import :mod:`matplotlib.projections` without the 3D projection, where neither is
    imported yet; where matplotlib cannot do without it (3.8.0 imports it
    unconditionally), leave both for the import of the figure."""
    import sys
    import warnings

    if "matplotlib.projections" in sys.modules or "mpl_toolkits.mplot3d" in sys.modules:
        return
    sys.modules["mpl_toolkits.mplot3d"] = None  # type: ignore[assignment]
    try:
        with warnings.catch_warnings():
            # it warns that it could not import the 3D projection
            warnings.filterwarnings("ignore", message="Unable to import Axes3D")
            import matplotlib.projections  # noqa: F401
    except ImportError:
        pass  # matplotlib 3.8.0: imported with the figure, the 3D projection included
    finally:
        if sys.modules.get("mpl_toolkits.mplot3d", 0) is None:
            del sys.modules["mpl_toolkits.mplot3d"]


#: matplotlib's class method that makes an artist class's ``set()``, as the class is made.
_SET_UPDATE = "_update_set_signature_and_docstring"


def _mark_set_only(cls: type) -> None:
    """What an artist class's ``set`` needs of
    ``matplotlib.artist.Artist._update_set_signature_and_docstring`` to behave: the mark
    that it was made for the class (so that its subclasses get theirs), without the
    signature and docstring listing the class's properties."""
    cls.set._autogenerated_signature = True  # type: ignore[attr-defined]


class _LazyModule(types.ModuleType):
    """A stand-in for the module ``name`` in :data:`sys.modules` (and on its package),
    which imports the module at the first use of one of its names and hands it over
    (:meth:`install`). Unlike :class:`importlib.util.LazyLoader`, it answers the import
    machinery's questions (``__spec__``, ``__path__``) without loading: Python 3.11's
    import reads ``__spec__`` of a module imported by name, which loads a LazyLoader's
    module at once."""

    @classmethod
    def install(cls, name: str) -> _LazyModule:
        """Put a stand-in for the module ``name`` (of a package) in its place."""
        import importlib
        import sys

        parent, _, child = name.rpartition(".")
        package = importlib.import_module(parent)
        stand_in = cls(name)
        sys.modules[name] = stand_in
        setattr(package, child, stand_in)
        return stand_in

    def _load(self) -> types.ModuleType:
        """The module itself, imported on the first call."""
        import importlib
        import sys

        module = sys.modules.get(self.__name__)
        if module is self or module is None:
            sys.modules.pop(self.__name__, None)
            module = importlib.import_module(self.__name__)  # sets the package's name too
        return module

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__") and name.endswith("__"):
            raise AttributeError(name)  # the import machinery's questions
        return getattr(self._load(), name)


def _warm_up() -> None:
    """Make this process ready to draw: a small figure in :data:`STYLE`, with mathtext,
    drawn and thrown away, so that the fonts are loaded and mathtext's parser is built
    (a tenth of a second, paid by the first figure of a process otherwise). A process
    that forks others to draw does it once for all of them."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    with style():
        fig = Figure(figsize=(2.0, 1.5), dpi=DPI)
        canvas = FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        ax.plot([0.0, 1.0], [0.0, 1.0], label="x")
        ax.set_xlabel("$\\zeta_b$ [-]")
        ax.set_title("x")
        ax.legend(loc="upper left")
        canvas.draw()


#: Decades of a logarithmic axis above which it has ticks at the decades only.
DECADE_TICKS_ABOVE = 3.0


def _decade_ticks(fig: Figure) -> None:
    """Logarithmic axes of ``fig`` spanning more than :data:`DECADE_TICKS_ABOVE` decades
    lose their minor ticks: an unlabelled comb between gridded decades, and most of the
    time a figure takes to draw. Where such an axis has matplotlib's own labels of base
    10, its decades are labelled in Unicode (``10⁻⁴``, :func:`_decade_text`) instead of
    mathtext (``$\\mathdefault{10^{-4}}$``): the same label, without a mathtext layout for
    each."""
    import matplotlib
    from matplotlib.ticker import FuncFormatter, LogFormatterSciNotation, LogLocator, NullLocator

    for ax in fig.get_axes():
        for axis, lim in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
            lo, hi = sorted(lim)
            if (axis.get_scale() == "log" and lo > 0
                    and math.log10(hi / lo) > DECADE_TICKS_ABOVE
                    and isinstance(axis.get_minor_locator(), LogLocator)):
                axis.set_minor_locator(NullLocator())
                major = axis.get_major_formatter()
                if (type(major) is LogFormatterSciNotation
                        and getattr(axis.get_transform(), "base", None) == 10
                        and not matplotlib.rcParams["text.usetex"]):
                    axis.set_major_formatter(FuncFormatter(
                        functools.partial(_decade_text, fallback=major)))


#: Superscript digits and minus sign (Unicode's "Superscripts and Subscripts" and
#: "Latin-1 Supplement" blocks).
_SUPERSCRIPT = str.maketrans("-0123456789", "\u207b\u2070\u00b9\u00b2\u00b3\u2074\u2075"
                                            "\u2076\u2077\u2078\u2079")


def _decade_text(x: float, pos: int | None = None, *, fallback: Any) -> str:
    """The label of the tick at ``x`` of a logarithmic axis: ``10`` and the exponent in
    superscript digits where ``x`` is a power of ten (to 1e-10 in the exponent),
    ``fallback(x, pos)`` otherwise."""
    if x > 0 and math.isfinite(x):
        e = math.log10(x)
        if abs(e - round(e)) < 1e-10:
            return "10" + str(round(e)).translate(_SUPERSCRIPT)
    return str(fallback(x, pos))


def _axes(ax: Axes | None, figsize: tuple[float, float] = (7.0, 4.2)) -> Axes:
    if ax is None:
        _, ax = new_axes(figsize=figsize)
    assert ax is not None
    return ax


# ----------------------------------------------------------------------------- text


def set_title(ax: Axes, text: str, **kwargs: Any) -> None:
    """``ax.set_title(text)``, wrapped onto lines that fit the axes' width.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    text : str
        The title; parts separated by ``"; "`` or ``", "`` are kept whole where possible.
    **kwargs
        Passed to ``set_title``.
    """
    ax.set_title(_wrap(text, _chars(ax, kwargs.get("fontsize"))), **kwargs)


def suptitle(fig: Figure, text: str, **kwargs: Any) -> None:
    """``fig.suptitle(text)``, wrapped onto lines that fit the figure's width.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    text : str
    **kwargs
        Passed to ``suptitle``.
    """
    size = float(kwargs.get("fontsize", STYLE["figure.titlesize"]))
    fig.suptitle(_wrap(text, _suptitle_chars(fig.get_figwidth(), size)), **kwargs)


def _suptitle_chars(width: float, size: float | None = None) -> int:
    """Characters of a suptitle in ``size`` [pt] that fit across a figure ``width`` [in]
    wide."""
    size = float(STYLE["figure.titlesize"]) if size is None else size
    return max(30, int(0.97 * width * 72 / (0.52 * size)))


def _chars(ax: Axes, fontsize: Any = None) -> int:
    """Characters of the title font that fit across ``ax``."""
    fig = ax.get_figure()
    width_in = float(getattr(fig, "get_figwidth", lambda: 7.0)()) * ax.get_position().width
    size = float(fontsize) if isinstance(fontsize, int | float) else float(
        STYLE["axes.titlesize"])
    return max(20, int(width_in * 72 / (0.52 * size)))


def _visible_len(text: str) -> int:
    """Length of ``text`` as drawn: a ``$...$`` span counted by the symbols it shows."""
    def shown(m: re.Match[str]) -> str:
        body = re.sub(r"\\[a-zA-Z]+", "x", m.group(1))
        return "x" * len(re.sub(r"[{}_^\\ ]", "", body))

    return len(re.sub(r"\$([^$]*)\$", shown, text))


def _wrap(text: str, width: int) -> str:
    """``text`` broken into lines of at most ``width`` drawn characters: at ``"; "`` or
    ``", "`` where a line can end there, else at a space outside ``$...$``."""
    if _visible_len(text) <= width:
        return text
    chunks = [c for c in re.split(r"(?<=[;,:]) ", text) if c]
    words: list[str] = []
    for chunk in chunks:  # a clause too long for a line is broken at its spaces
        words.extend([chunk] if _visible_len(chunk) <= width
                     else re.findall(r"(?:\$[^$]*\$|\S)+", chunk))
    lines: list[str] = []
    line = ""
    for word in words:
        trial = f"{line} {word}" if line else word
        if line and _visible_len(trial) > width:
            lines.append(line)
            line = word
        else:
            line = trial
    return "\n".join([*lines, line])


def band_label(band: Band | str | None) -> str:
    """An integration band as text for a title: ``"λ ≥ 1.5 m (paper's band)"``,
    ``"0.4-80 Hz (default band)"``.

    Parameters
    ----------
    band : Band, str or None
        The band, or its ``str()`` (as :class:`~railride.studies.ComfortMap` keeps it).

    Returns
    -------
    str
        Empty for ``None`` or ``""``.
    """
    if band is None or band == "":
        return ""
    if isinstance(band, str):
        # "NAME band (LIMITS)" for a named band (NAME may hold spaces), else "LIMITS"
        m = re.fullmatch(r"(.+?) band \((.*)\)", band)
        name, body = (m.group(1), m.group(2)) if m else (None, band)
        body = body.replace("f >= 0 Hz, ", "").replace("f >= 0 Hz", "")
        body = body.replace("wavelength >= ", "λ ≥ ").replace("wavelength <= ", "λ ≤ ")
        body = body.replace(">=", "≥").replace("<=", "≤")
    else:
        parts = []
        if band.f_max is not None:
            parts.append(f"{band.f_min:g}-{band.f_max:g} Hz")
        elif band.f_min > 0:
            parts.append(f"f ≥ {band.f_min:g} Hz")
        lo, hi = band.wavelength_min, band.wavelength_max
        if lo is not None and hi is not None:
            parts.append(f"{lo:g} m ≤ λ ≤ {hi:g} m")
        elif lo is not None:
            parts.append(f"λ ≥ {lo:g} m")
        elif hi is not None:
            parts.append(f"λ ≤ {hi:g} m")
        body = ", ".join(parts)
        if band.clip_to_validity:
            body += ", clipped to the track's valid wavelengths"
        name = band.name
    if not name:
        return body
    return f"{body} ({name}'s band)" if name == "paper" else f"{body} ({name} band)"


def design_label(vehicle: Any, *, damping: bool = True) -> str:
    """A vehicle as text for a title: its name and, with ``damping``, its damping ratios.

    Parameters
    ----------
    vehicle : Vehicle
    damping : bool
        Add ``zeta_b`` and ``zeta_c`` [-] (leave them out where the figure varies one).

    Returns
    -------
    str
        For the ``design=`` argument of the ``plot_*`` functions.
    """
    name = str(getattr(vehicle, "name", "") or "vehicle")
    if not damping:
        return name
    return (f"{name}, $\\zeta_b$ = {vehicle.primary_damping_ratio:.3f}, "
            f"$\\zeta_c$ = {vehicle.secondary_damping_ratio:.3f}")


def _limits_text(limits_hz: tuple[float, float]) -> str:
    return f"band {limits_hz[0]:g}-{limits_hz[1]:.3g} Hz"


# ----------------------------------------------------------------------- axes scales


def _decades(values: ArrayLike) -> float:
    """Decades between the 5th and 95th percentiles of the positive finite ``values``."""
    v = np.asarray(values, dtype=float).ravel()
    v = v[np.isfinite(v) & (v > 0)]
    if v.size < 2:
        return 0.0
    lo, hi = np.percentile(v, [5.0, 95.0])
    return float(np.log10(hi / lo)) if lo > 0 else math.inf


def log_if_decades(ax: Axes, axis: str = "y", decades: float = 2.0) -> bool:
    """Make ``axis`` of ``ax`` logarithmic where its lines' data span ``decades`` or more
    (5th to 95th percentile of the positive values).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    axis : {"x", "y"}
    decades : float
        The span [decades] from which the axis is logarithmic.

    Returns
    -------
    bool
        The axis is logarithmic.
    """
    col = 0 if axis == "x" else 1
    data = [np.asarray(line.get_xydata(), dtype=float)[:, col] for line in ax.get_lines()
            if line.get_transform().contains_branch(ax.transData)
            and np.size(line.get_xdata())]
    if not data or _decades(np.concatenate(data)) < decades:
        return False
    (ax.set_xscale if axis == "x" else ax.set_yscale)("log")
    return True


# ----------------------------------------------------------------------------- legends


def legend_outside(ax: Axes, where: str = "right", **kwargs: Any) -> Any:
    """A legend beside the axes (``"right"``) or below them (``"below"``), never on the
    data; constrained layout makes room for it.

    Below, the legend is the figure's (under every label of the axes) where ``ax`` is the
    figure's only axes besides colour bars; otherwise it goes to the right.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    where : {"right", "below"}
    **kwargs
        Passed to ``legend``.

    Returns
    -------
    matplotlib.legend.Legend
    """
    fig = ax.get_figure()
    alone = fig is not None and [a for a in fig.get_axes()
                                 if not hasattr(a, "_colorbar")] == [ax]
    if where == "below" and alone and fig is not None:
        kwargs.setdefault("ncols", 3)
        handles, labels = ax.get_legend_handles_labels()
        return fig.legend(handles, labels, loc="outside lower center", **kwargs)
    kwargs.pop("ncols", None)
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
                     **kwargs)


# ------------------------------------------------------------------- optimum labels


def _display_segments(ax: Axes, exclude: Any = None) -> tuple[
        list[NDArray[np.float64]], list[tuple[NDArray[np.float64], float]]]:
    """The polylines (display coordinates, NaN-free pieces) and marker points (with
    their radius [px]) drawn in ``ax``."""
    from matplotlib.collections import LineCollection, PathCollection
    from matplotlib.contour import ContourSet

    fig = ax.get_figure()
    assert fig is not None
    px = fig.dpi / 72.0
    lines: list[NDArray[np.float64]] = []
    points: list[tuple[NDArray[np.float64], float]] = []
    for line in ax.get_lines():
        if not line.get_visible() or line is exclude:
            continue
        xy = np.asarray(line.get_xydata(), dtype=float)
        if xy.size == 0:
            continue
        with np.errstate(all="ignore"):
            d = line.get_transform().transform(xy)
        ls = line.get_linestyle()
        if ls not in ("None", "none", "", " "):
            lines.extend(_pieces(d))
        if line.get_marker() not in (None, "None", "none", "", " "):
            ok = np.all(np.isfinite(d), axis=1)
            points.append((d[ok], 0.5 * float(line.get_markersize()) * px + 1.0))
    for c in ax.collections:
        if not c.get_visible():
            continue
        if isinstance(c, LineCollection | ContourSet) and not getattr(c, "filled", False):
            trans = c.get_transform()
            for path in c.get_paths():
                with np.errstate(all="ignore"):
                    d = trans.transform(path.vertices)
                lines.extend(_pieces(d))
        elif isinstance(c, PathCollection):
            offsets = np.asarray(c.get_offsets(), dtype=float)
            if offsets.size:
                with np.errstate(all="ignore"):
                    d = c.get_offset_transform().transform(offsets)
                sizes = c.get_sizes()
                radius = 0.5 * math.sqrt(float(np.max(sizes))) * px if len(sizes) else 3.0
                ok = np.all(np.isfinite(d), axis=1)
                points.append((d[ok], radius + 1.0))
    return lines, points


def _pieces(d: NDArray[np.float64]) -> list[NDArray[np.float64]]:
    """The finite runs (two points or more) of the polyline ``d`` (n, 2)."""
    ok = np.all(np.isfinite(d), axis=1)
    if ok.all():
        return [d] if len(d) > 1 else []
    idx = np.flatnonzero(np.diff(np.concatenate([[0], ok.astype(np.int8), [0]])))
    return [d[a:b] for a, b in zip(idx[::2], idx[1::2], strict=True) if b - a > 1]


_Segments = tuple[NDArray[np.float64], NDArray[np.float64]]


def _near(lines: list[NDArray[np.float64]], points: list[tuple[NDArray[np.float64], float]],
          box: tuple[float, float, float, float]) -> tuple[
        _Segments, list[tuple[NDArray[np.float64], float]]]:
    """The segments ``(starts, ends)`` of ``lines`` and the ``points`` within ``box``
    (x0, y0, x1, y1)."""
    x0, y0, x1, y1 = box
    starts, ends = [np.zeros((0, 2))], [np.zeros((0, 2))]
    for d in lines:
        a, b = d[:-1], d[1:]
        keep = ~((np.maximum(a[:, 0], b[:, 0]) < x0) | (np.minimum(a[:, 0], b[:, 0]) > x1)
                 | (np.maximum(a[:, 1], b[:, 1]) < y0) | (np.minimum(a[:, 1], b[:, 1]) > y1))
        starts.append(a[keep])
        ends.append(b[keep])
    out = (np.concatenate(starts), np.concatenate(ends))
    pts = []
    for q, r in points:
        inside = (q[:, 0] >= x0) & (q[:, 0] <= x1) & (q[:, 1] >= y0) & (q[:, 1] <= y1)
        if inside.any():
            pts.append((q[inside], r))
    return out, pts


def _hits(boxes: NDArray[np.float64], segments: _Segments,
          points: list[tuple[NDArray[np.float64], float]], pad: float) -> NDArray[np.int_]:
    """Segments crossing and markers touching each box ``(x0, y0, x1, y1)`` of ``boxes``
    (k, 4) grown by ``pad``: (k,) counts."""
    x0, y0 = boxes[:, :1] - pad, boxes[:, 1:2] - pad
    x1, y1 = boxes[:, 2:3] + pad, boxes[:, 3:] + pad
    n = np.zeros(len(boxes), dtype=int)
    a, b = segments
    if len(a):
        near = ~((np.maximum(a[:, 0], b[:, 0]) < x0) | (np.minimum(a[:, 0], b[:, 0]) > x1)
                 | (np.maximum(a[:, 1], b[:, 1]) < y0) | (np.minimum(a[:, 1], b[:, 1]) > y1))
        # Liang-Barsky clipping of each segment to each box
        dx, dy = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
        t0, t1 = np.zeros(near.shape), np.ones(near.shape)
        ok = near.copy()
        for p, q in ((-dx, a[:, 0] - x0), (dx, x1 - a[:, 0]), (-dy, a[:, 1] - y0),
                     (dy, y1 - a[:, 1])):
            zero = p == 0
            ok &= ~(zero & (q < 0))
            with np.errstate(divide="ignore", invalid="ignore"):
                t = np.where(zero, 0.0, q / np.where(zero, 1.0, p))
            t0 = np.where(~zero & (p < 0), np.maximum(t0, t), t0)
            t1 = np.where(~zero & (p > 0), np.minimum(t1, t), t1)
        n += np.count_nonzero(ok & (t0 <= t1), axis=1)
    for pts, r in points:
        if len(pts):
            inside = ((pts[:, 0] >= x0 - r) & (pts[:, 0] <= x1 + r)
                      & (pts[:, 1] >= y0 - r) & (pts[:, 1] <= y1 + r))
            n += np.count_nonzero(inside, axis=1)
    return n


def _crossings(p: Any, q: tuple[float, float], skip: float, segments: _Segments) -> int:
    """Segments that cross the leader from ``p`` to ``q`` (display coordinates), its
    first ``skip`` pixels (at the labelled point) left out."""
    p0, p1 = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
    length = float(np.hypot(*(p1 - p0)))
    if length <= skip:
        return 0
    p0 = p0 + (p1 - p0) * (skip / length)
    u = p1 - p0
    lo, hi = np.minimum(p0, p1), np.maximum(p0, p1)
    a, b = segments
    keep = ~((np.maximum(a[:, 0], b[:, 0]) < lo[0]) | (np.minimum(a[:, 0], b[:, 0]) > hi[0])
             | (np.maximum(a[:, 1], b[:, 1]) < lo[1]) | (np.minimum(a[:, 1], b[:, 1]) > hi[1]))
    if not keep.any():
        return 0
    a, b = a[keep], b[keep]
    v = b - a
    o1 = u[0] * (a[:, 1] - p0[1]) - u[1] * (a[:, 0] - p0[0])
    o2 = u[0] * (b[:, 1] - p0[1]) - u[1] * (b[:, 0] - p0[0])
    o3 = v[:, 0] * (p0[1] - a[:, 1]) - v[:, 1] * (p0[0] - a[:, 0])
    o4 = v[:, 0] * (p1[1] - a[:, 1]) - v[:, 1] * (p1[0] - a[:, 0])
    return int(np.count_nonzero((o1 * o2 <= 0) & (o3 * o4 <= 0)))


@functools.cache
def _label_class() -> type:
    from matplotlib.text import Annotation, Text

    class OptimumLabel(Annotation):
        """An annotation that, each time it is drawn, moves its text to the nearest
        place clear of the curves, markers, earlier labels, the legend and the spines."""

        #: Distances of the text's edge from the point [points].
        radii = (3.0, 6.0, 10.0, 15.0, 21.0, 28.0, 37.0, 48.0)
        #: Directions tried at each distance (on a square): below, above, their shifts to
        #: either side, the diagonals, the sides.
        directions = ((0.0, -1.0), (0.0, 1.0), (0.6, -1.0), (-0.6, -1.0), (0.6, 1.0),
                      (-0.6, 1.0), (1.0, -1.0), (-1.0, -1.0), (1.0, 1.0), (-1.0, 1.0),
                      (1.0, -0.5), (-1.0, -0.5), (1.0, 0.5), (-1.0, 0.5), (1.0, 0.0),
                      (-1.0, 0.0))

        def draw(self, renderer: Any) -> None:
            if self.get_visible() and self.axes is not None:
                self._place(renderer)
            super().draw(renderer)

        def _place(self, renderer: Any) -> None:
            ax = self.axes
            assert ax is not None
            with np.errstate(all="ignore"):
                p = ax.transData.transform(np.asarray(self.xy, dtype=float))
            if not np.all(np.isfinite(p)):
                return
            self.xyann = (0.0, 0.0)
            self.update_positions(renderer)
            ext = Text.get_window_extent(self, renderer)
            w, h = ext.width, ext.height
            pt = renderer.points_to_pixels(1.0)
            reach = (self.radii[-1] * pt + max(w, h)) * 1.5 + 4 * pt
            window = (p[0] - reach, p[1] - reach, p[0] + reach, p[1] + reach)
            segments, points = _near(*_display_segments(cast("Axes", ax)), window)
            texts = list(ax.texts)
            mine = texts.index(self) if self in texts else len(texts)
            others = [Text.get_window_extent(t, renderer) for i, t in enumerate(texts)
                      if t is not self and t.get_visible() and t.get_text()
                      and (i < mine or not isinstance(t, type(self)))]
            legend = ax.get_legend()
            if legend is not None and legend.get_visible():
                others.append(legend.get_window_extent(renderer))
            frame = ax.get_window_extent(renderer)
            pad, clear = 2.0 * pt, 2.5 * pt
            near = 0.5 * math.hypot(w, h) + 12.0 * pt
            # every place tried at once, in order: the radii outwards, the directions at
            # each; the first that overlaps nothing, else the one that overlaps least
            reach_ = np.repeat(np.asarray(self.radii, dtype=float) * pt, len(self.directions))
            ux, uy = np.tile(np.asarray(self.directions, dtype=float), (len(self.radii), 1)).T
            cx = p[0] + ux * (reach_ + w / 2)
            cy = p[1] + uy * (reach_ + h / 2)
            boxes = np.column_stack([cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2])
            out = ((boxes[:, 0] < frame.x0 + pad) | (boxes[:, 2] > frame.x1 - pad)
                   | (boxes[:, 1] < frame.y0 + pad) | (boxes[:, 3] > frame.y1 - pad))
            bad = 1000 * out.astype(int)
            for o in others:
                if o.width:
                    bad += 10 * ((boxes[:, 0] < o.x1 + pad) & (boxes[:, 2] > o.x0 - pad)
                                 & (boxes[:, 1] < o.y1 + pad) & (boxes[:, 3] > o.y0 - pad))
            far = np.array([math.hypot(a - p[0], b - p[1]) > near for a, b in zip(
                cx.tolist(), cy.tolist(), strict=True)], dtype=bool)
            inside = bad < 1000
            bad[inside] += _hits(boxes[inside], segments, points, clear)
            for k in np.flatnonzero(bad == 0):  # a far one: the leader to the text too
                if not far[k]:
                    break
                qx = min(max(p[0], boxes[k, 0]), boxes[k, 2])
                qy = min(max(p[1], boxes[k, 1]), boxes[k, 3])
                bad[k] += 3 * _crossings(p, (qx, qy), 4.0 * pt, segments)
                if bad[k] == 0:
                    break
            best = int(np.argmin(bad))  # the first of the least
            self.xyann = (float(cx[best] - p[0]), float(cy[best] - p[1]))
            if self.arrow_patch is not None:
                self.arrow_patch.set_visible(bool(far[best]))

    return OptimumLabel


def label_optimum(ax: Axes, x: float, y: float, text: str, *, color: Any = None,
                  **kwargs: Any) -> Annotation:
    """Label the point ``(x, y)`` (data coordinates) with ``text`` placed clear of the
    curves, markers, other labels, the legend and the spines.

    The place is chosen each time the figure is drawn, once its layout and limits are
    final: the nearest of several distances and directions around the point that overlaps
    nothing (or, failing that, the least); a thin leader joins a far label to its point.
    Labels made earlier in the same axes keep their place; later ones avoid them.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    x, y : float
        The point, in the axes' data units.
    text : str
    color : matplotlib colour, optional
        Of the text and the leader (default: the text colour).
    **kwargs
        Passed to the ``Annotation`` (``fontsize``, ...).

    Returns
    -------
    matplotlib.text.Annotation
        With gid ``"optimum-label"``.
    """
    import matplotlib
    from matplotlib.transforms import IdentityTransform

    cls = _label_class()
    colour = color if color is not None else matplotlib.rcParams["text.color"]
    kwargs.setdefault("fontsize", 8)
    ann = cls(text, (x, y), xytext=(0.0, 0.0), textcoords="offset pixels", ha="center",
              va="center", color=colour, annotation_clip=False,
              arrowprops={"arrowstyle": "-", "lw": 0.6, "color": colour, "shrinkA": 1.0,
                          "shrinkB": 3.0}, **kwargs)
    ann.set_gid("optimum-label")
    ann.set_in_layout(False)
    ann.set_transform(IdentityTransform())
    ax._add_text(ann)  # type: ignore[attr-defined]  # as Axes.annotate does
    return cast("Annotation", ann)


# ------------------------------------------------------------------------------- maps


def _pchip(x: NDArray[np.float64], y: NDArray[np.float64], xnew: NDArray[np.float64],
           axis: int = 0) -> NDArray[np.float64]:
    """The shape-preserving piecewise cubic Hermite interpolant (PCHIP) of ``y`` over the
    increasing ``x`` (along ``axis`` of ``y``), at ``xnew`` (within ``[x[0], x[-1]]``).

    The slopes at the data are Fritsch and Butland's weighted harmonic mean of the two
    neighbouring secants where these have the same sign, else zero; at the ends the
    non-centred three-point formula, set to zero where its sign differs from the first
    secant's and limited to three times that secant where the secants change sign.
    Two points: a straight line. NumPy only, so that a figure needs no SciPy.

    References
    ----------
    F. N. Fritsch and R. E. Carlson (1980), "Monotone piecewise cubic interpolation",
    SIAM J. Numer. Anal. 17(2), 238-246. F. N. Fritsch and J. Butland (1984), "A method for
    constructing local monotone piecewise cubic interpolants", SIAM J. Sci. Stat. Comput.
    5(2), 300-304. C. Moler (2004), Numerical Computing with MATLAB, SIAM, section 3.4
    (the end slopes).
    """
    ya = np.moveaxis(np.asarray(y, dtype=float), axis, 0)
    h = np.diff(x).reshape((-1,) + (1,) * (ya.ndim - 1))
    delta = np.diff(ya, axis=0) / h
    d = np.zeros_like(ya)
    if len(x) == 2:
        d[:] = delta[0]
    else:
        w1, w2 = 2 * h[1:] + h[:-1], h[1:] + 2 * h[:-1]
        same = np.sign(delta[:-1]) * np.sign(delta[1:]) > 0
        with np.errstate(divide="ignore", invalid="ignore"):
            mean = (w1 + w2) / (w1 / delta[:-1] + w2 / delta[1:])
        d[1:-1] = np.where(same, mean, 0.0)
        for end, (h1, h2, s1, s2) in ((0, (h[0], h[1], delta[0], delta[1])),
                                      (-1, (h[-1], h[-2], delta[-1], delta[-2]))):
            e = ((2 * h1 + h2) * s1 - h1 * s2) / (h1 + h2)
            e = np.where(np.sign(e) != np.sign(s1), 0.0, e)
            d[end] = np.where((np.sign(s1) != np.sign(s2)) & (np.abs(e) > 3 * np.abs(s1)),
                              3 * s1, e)
    k = np.clip(np.searchsorted(x, xnew, side="right") - 1, 0, len(x) - 2)
    t = (np.asarray(xnew, dtype=float) - x[k]).reshape((-1,) + (1,) * (ya.ndim - 1))
    hk, sk, d0, d1 = h[k], delta[k], d[k], d[k + 1]
    c2 = (3 * sk - 2 * d0 - d1) / hk
    c3 = (d0 - 2 * sk + d1) / hk**2
    out = ya[k] + t * (d0 + t * (c2 + t * c3))
    return np.moveaxis(out, 0, axis)


def fine_grid(x: ArrayLike, y: ArrayLike, z: ArrayLike, points: int = FINE_POINTS) -> tuple[
        NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``z`` on a regular fine grid over the range of ``x`` and ``y``, for display.

    Piecewise cubic Hermite interpolation (PCHIP) along ``x``, then along ``y``: it passes
    through every value, keeps the data's monotone stretches and never overshoots them.
    Where ``z`` is not finite the fine grid is NaN over the nearest cell.

    Parameters
    ----------
    x : array_like, shape (n_x,)
        Increasing coordinates of the first axis of ``z``.
    y : array_like, shape (n_y,)
        Increasing coordinates of the second axis of ``z``.
    z : array_like, shape (n_x, n_y)
    points : int
        Points of the fine grid along each axis.

    Returns
    -------
    xf : ndarray, shape (points,) or (n_x,)
    yf : ndarray, shape (points,) or (n_y,)
    zf : ndarray, shape (len(xf), len(yf))
        An axis of a single value is kept as it is.
    """
    xa, ya = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    za = np.asarray(z, dtype=float)
    bad = ~np.isfinite(za)
    filled = za.copy()
    if bad.any():
        filled[bad] = np.nanmax(np.where(bad, np.nan, za)) if (~bad).any() else 0.0
    xf = np.linspace(xa[0], xa[-1], points) if xa.size > 1 else xa
    yf = np.linspace(ya[0], ya[-1], points) if ya.size > 1 else ya
    zf = filled
    if xa.size > 1:
        zf = _pchip(xa, zf, xf, axis=0)
    if ya.size > 1:
        zf = _pchip(ya, zf, yf, axis=1)
    if bad.any():
        ix = np.abs(xf[:, None] - xa[None, :]).argmin(axis=1)
        iy = np.abs(yf[:, None] - ya[None, :]).argmin(axis=1)
        zf = np.where(bad[np.ix_(ix, iy)], np.nan, zf)
    return xf, yf, np.asarray(zf, dtype=float)


def colorbar(mappable: Any, ax: Axes, label: str, **kwargs: Any) -> Colorbar:
    """A colour bar of ``mappable`` beside ``ax``, labelled with a quantity and its unit.

    Parameters
    ----------
    mappable : matplotlib.cm.ScalarMappable
    ax : matplotlib.axes.Axes
    label : str
        ``"quantity [unit]"``.
    **kwargs
        Passed to ``Figure.colorbar``.

    Returns
    -------
    matplotlib.colorbar.Colorbar
    """
    fig = ax.get_figure()
    assert fig is not None
    bar = fig.colorbar(mappable, ax=ax, **kwargs)
    bar.set_label(label)
    return bar


def _nice_levels(z: NDArray[np.float64], n: int = 7) -> NDArray[np.float64]:
    from matplotlib.ticker import MaxNLocator

    finite = z[np.isfinite(z)]
    if finite.size == 0 or np.ptp(finite) == 0:
        return np.array([])
    lo, hi = float(finite.min()), float(finite.max())
    levels = np.asarray(MaxNLocator(n).tick_values(lo, hi), dtype=np.float64)
    return levels[(levels > lo) & (levels < hi)]


def draw_map(ax: Axes, x: ArrayLike, y: ArrayLike, z: ArrayLike, label: str, *,
             levels: Sequence[float] | None = None, contours: bool = True,
             fmt: str = "%.3g", **kwargs: Any) -> Any:
    """``z`` over ``(x, y)`` as a smooth colour map with contours and a labelled colour bar.

    The data are interpolated onto a fine grid (:func:`fine_grid`) for display; the
    contours are drawn from it. Cells where ``z`` is not finite are left blank (grey).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    x, y : array_like, shape (n_x,), (n_y,)
        Increasing coordinates along the horizontal and vertical axis.
    z : array_like, shape (n_x, n_y)
    label : str
        Of the colour bar: ``"quantity [unit]"``.
    levels : sequence of float, optional
        Contour levels drawn bold and labelled (e.g. class limits); those outside the
        data are left out. Thin unlabelled contours at round values are drawn too.
    contours : bool
        Draw contours at all.
    fmt : str
        Format of the contour labels.
    **kwargs
        Passed to ``imshow`` (``cmap``, ``vmin``, ...).

    Returns
    -------
    matplotlib.image.AxesImage
    """
    import matplotlib

    xf, yf, zf = fine_grid(x, y, z)
    cmap = kwargs.pop("cmap", "viridis")
    if isinstance(cmap, str):
        cmap = matplotlib.colormaps[cmap]
    cmap = cmap.with_extremes(bad="0.85")
    dx = (xf[-1] - xf[0]) / (len(xf) - 1) / 2 if len(xf) > 1 else 0.5
    dy = (yf[-1] - yf[0]) / (len(yf) - 1) / 2 if len(yf) > 1 else 0.5
    image = ax.imshow(np.ma.masked_invalid(zf.T), origin="lower", aspect="auto",
                      interpolation="bilinear", cmap=cmap,
                      extent=(xf[0] - dx, xf[-1] + dx, yf[0] - dy, yf[-1] + dy), **kwargs)
    ax.set_xlim(xf[0], xf[-1])
    ax.set_ylim(yf[0], yf[-1])
    ax.grid(False)
    colorbar(image, ax, label)
    if contours and min(len(xf), len(yf)) > 2:
        fine = np.ma.masked_invalid(zf.T)
        thin = _nice_levels(zf)
        finite = zf[np.isfinite(zf)]
        bold = [lv for lv in (levels or ()) if finite.size and finite.min() < lv < finite.max()]
        if bold:  # the given levels bold and labelled, round values thin between them
            thin = np.array([lv for lv in thin if all(abs(lv - b) > 1e-9 for b in bold)])
        else:  # none within the data: the round values, labelled
            bold, thin = list(thin), np.array([])
        if len(thin):
            ax.contour(xf, yf, fine, levels=thin, colors="w", linewidths=0.5, alpha=0.6)
        if bold:
            cs = ax.contour(xf, yf, fine, levels=bold, colors="w", linewidths=1.0)
            ax.clabel(cs, fontsize=7, fmt=fmt)
    return image


# --------------------------------------------------------------------- result figures


def _design(design: str | None) -> str:
    return f"{design}: " if design else ""


def _x_text(x: ArrayLike) -> str:
    xs = np.atleast_1d(np.asarray(x, dtype=float))
    if xs.size == 0:
        return ""
    return "x = " + ", ".join(f"{v:g}" for v in xs) + " m"


@_styled
def plot_frequency_response(r: FrequencyResponse, ax: Axes | None = None, *,
                            design: str | None = None, **kwargs: Any) -> Axes:
    """``|H|`` of the car body at each ``x`` (and the bogie pitch) against frequency, on a
    logarithmic magnitude axis (five decades below twice the peak).

    Parameters
    ----------
    r : FrequencyResponse
    ax : matplotlib.axes.Axes, optional
        Drawn into a new figure if not given.
    design : str, optional
        The vehicle's name, for the title.
    **kwargs
        Passed to ``ax.plot``.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax, (7.5, 4.2))
    for j, x in enumerate(r.x):
        ax.plot(r.frequency, np.abs(r.carbody[:, j]), label=f"car body, x = {x:g} m", **kwargs)
    if r.bogie_pitch is not None:
        ax.plot(r.frequency, np.abs(r.bogie_pitch), label="bogie pitch above the axle",
                **kwargs)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("|acceleration / track acceleration| [-]")
    # the response spans decades above the bogie modes (and vanishes at the filter zeros)
    ax.set_yscale("log")
    lines = [np.abs(r.carbody).ravel()]
    if r.bogie_pitch is not None:
        lines.append(np.abs(r.bogie_pitch).ravel())
    values = np.concatenate(lines)
    peak = float(np.max(values[np.isfinite(values)], initial=1.0))
    ax.set_ylim(max(peak * 1e-5, 1e-12), peak * 2)
    f = np.asarray(r.frequency, dtype=float)
    ax.set_xlim(float(f.min()), float(f.max()))
    ax.grid(True, which="major", alpha=0.35)
    set_title(ax, f"{_design(design)}{_x_text(r.x)}, {r.speed * 3.6:g} km/h, "
                  f"filtering: {r.filtering}")
    legend_outside(ax)
    return ax


@_styled
def plot_acceleration_psd(r: AccelerationPsd, ax: Axes | None = None, *,
                          design: str | None = None, **kwargs: Any) -> Axes:
    """One-sided acceleration PSD over Hz, log scale.

    Parameters
    ----------
    r : AccelerationPsd
    ax : matplotlib.axes.Axes, optional
    design : str, optional
        The vehicle's name, for the title.
    **kwargs
        Passed to ``ax.plot``.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    for j, x in enumerate(r.x):
        ax.semilogy(r.frequency, 2 * r.carbody[:, j], label=f"car body, x = {x:g} m", **kwargs)
    if r.bogie_pitch is not None:
        ax.semilogy(r.frequency, 2 * r.bogie_pitch, label="bogie pitch above the axle",
                    **kwargs)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("acceleration PSD, one-sided [(m/s$^2$)$^2$/Hz]")
    values = np.concatenate([2 * np.ravel(r.carbody)] + (
        [2 * np.ravel(r.bogie_pitch)] if r.bogie_pitch is not None else []))
    finite = values[np.isfinite(values) & (values > 0)]
    if finite.size:
        ax.set_ylim(float(finite.max()) * 1e-6, float(finite.max()) * 3)
    set_title(ax, f"{_design(design)}{_x_text(r.x)}, {r.speed * 3.6:g} km/h")
    ax.legend(loc="best")
    return ax


def _smooth(x: NDArray[np.float64], y: NDArray[np.float64],
            points: int = 200) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    xf = np.linspace(x[0], x[-1], points)
    return xf, _pchip(np.asarray(x, dtype=float), y, xf)


@_styled
def plot_optimum(r: OptimumResult, ax: Axes | None = None, *, design: str | None = None,
                 **kwargs: Any) -> Axes:
    """The criterion against the damping ratio over the search bounds, the optimum marked
    and labelled.

    The curve's computed points are drawn as markers, joined by a shape-preserving
    interpolation (PCHIP) through them and the optimum.

    Parameters
    ----------
    r : OptimumResult
    ax : matplotlib.axes.Axes, optional
    design : str, optional
        The vehicle's name, for the title.
    **kwargs
        Passed to ``ax.plot`` (of the curve).

    Returns
    -------
    matplotlib.axes.Axes
    """
    from .comfort.vehicle import CRITERIA

    ax = _axes(ax)
    zeta = np.asarray(r.curve_damping_ratio, dtype=float)
    value = np.asarray(r.curve_rms, dtype=float)
    keep = np.isfinite(zeta) & np.isfinite(value)
    zeta, value = zeta[keep], value[keep]
    if np.isfinite(r.damping_ratio) and np.isfinite(r.rms):
        at = np.searchsorted(zeta, r.damping_ratio)
        if at == len(zeta) or not math.isclose(zeta[at], r.damping_ratio, abs_tol=1e-12):
            zeta, value = np.insert(zeta, at, r.damping_ratio), np.insert(value, at, r.rms)
    label = f"{r.speed * 3.6:g} km/h"
    if zeta.size >= 3:
        xf, yf = _smooth(zeta, value)
        (line,) = ax.plot(xf, yf, label=label, **kwargs)
        ax.plot(r.curve_damping_ratio, r.curve_rms, "o", ms=3.0, color=line.get_color(),
                mfc="white", mew=0.9)
    else:
        (line,) = ax.plot(zeta, value, marker="o", label=label, **kwargs)
    ax.plot([r.damping_ratio], [r.rms], "o", ms=6, color=line.get_color(), zorder=4)
    sym = "$\\zeta_b$" if r.target.varies == "primary" else "$\\zeta_c$"
    label_optimum(ax, r.damping_ratio, r.rms, f"{sym} = {r.damping_ratio:.3f}",
                  color=line.get_color())
    which = "primary" if r.target.varies == "primary" else "secondary"
    ax.set_xlabel(f"{which} damping ratio {sym} [-]")
    ax.set_ylabel(CRITERIA[r.criterion][2].replace("m/s^2", "m/s$^2$"))
    lo, hi = (float(b) for b in r.bounds)
    ax.set_xlim(lo, hi)
    if r.target.kind == "primary":
        where = "bogie pitch above the axle"
    else:
        name = r.target.label or "car body"
        where = name if f"x = {r.target.x:g} m" in name else f"{name} (x = {r.target.x:g} m)"
    other = "$\\zeta_c$" if r.target.varies == "primary" else "$\\zeta_b$"
    set_title(ax, f"{_design(design)}{where}, {r.speed * 3.6:g} km/h, {other} = "
                  f"{r.other_damping_ratio:.3f}, {_limits_text(r.limits_hz)}")
    ax.legend(loc="best")
    return ax


@_styled
def plot_rms(r: RmsResult, ax: Axes | None = None, *, design: str | None = None,
             **kwargs: Any) -> Axes:
    """Car body RMS acceleration along ``x``: one line of points per design of a batch.

    Parameters
    ----------
    r : RmsResult
    ax : matplotlib.axes.Axes, optional
    design : str, optional
        The vehicle's name, for the title.
    **kwargs
        Passed to ``ax.plot``.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    values = np.asarray(r.carbody).reshape(-1, r.x.size)
    style_ = {"marker": "o", **kwargs}
    for i, row in enumerate(values):
        label = "car body" if values.shape[0] == 1 else f"design {i}"
        ax.plot(r.x, row, label=label, **style_)
    if r.bogie_pitch is not None:  # an order above the car body: in the legend, not drawn
        values_bp = ", ".join(f"{float(b):.3g}" for b in np.atleast_1d(r.bogie_pitch).ravel())
        ax.plot([], [], ls="none", label=f"bogie pitch above the axle: {values_bp} m/s$^2$")
    ax.set_ylim(bottom=0.0, top=float(np.nanmax(values)) * 1.25 if values.size else None)
    ax.set_xlabel("car body position x [m]")
    ax.set_ylabel("RMS acceleration [m/s$^2$]")
    set_title(ax, f"{_design(design)}{r.speed * 3.6:g} km/h, {_limits_text(r.limits_hz)}, "
                  f"filtering: {r.filtering}")
    ax.legend(loc="best")
    return ax


@_styled
def plot_modes(m: Modes, ax: Axes | None = None, *, design: str | None = None,
               **kwargs: Any) -> Axes:
    """Undamped natural frequencies as stems over the mode number, labelled with the
    dominant coordinate.

    Parameters
    ----------
    m : Modes
    ax : matplotlib.axes.Axes, optional
    design : str, optional
        The vehicle's name, for the title.
    **kwargs
        Passed to ``ax.stem``.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    n = np.arange(1, m.natural_frequencies_hz.size + 1)
    ax.stem(n, m.natural_frequencies_hz, **kwargs)
    for k, f, name in zip(n, m.natural_frequencies_hz, m.labels, strict=False):
        ax.annotate(f"{name}\n{f:.3g} Hz", (float(k), float(f)), textcoords="offset points",
                    xytext=(0, 5), ha="center", va="bottom", fontsize=7)
    ax.set_xticks(n)
    ax.set_xlim(0.4, n.size + 0.6)
    ax.set_ylim(0.0, float(np.max(m.natural_frequencies_hz, initial=1.0)) * 1.3)
    ax.set_xlabel("mode number [-]")
    ax.set_ylabel("undamped natural frequency [Hz]")
    set_title(ax, f"{_design(design)}undamped natural frequencies")
    ax.grid(True, axis="y")
    ax.grid(False, axis="x")
    return ax


@_styled
def plot_sobol(r: SobolResult, ax: Axes | None = None, *, title: str | None = None,
               **kwargs: Any) -> Axes:
    """First-order and total Sobol indices as bars with 95 % bootstrap intervals.

    The indices lie in [0, 1]; the axes show that range and every index. An interval
    reaching beyond is cut at the axes' limits, a triangle at the cut end.

    Parameters
    ----------
    r : SobolResult
    ax : matplotlib.axes.Axes, optional
    title : str, optional
        What the indices are of (output, design, position), put before the sample size.
    **kwargs
        Passed to ``ax.bar``.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    pos = np.arange(len(r.names), dtype=float)
    width = 0.38
    first, total = np.asarray(r.first_order, float), np.asarray(r.total, float)
    both = np.concatenate([first, total])
    finite = both[np.isfinite(both)]
    lo = min(-0.1, float(finite.min(initial=0.0)) - 0.1)
    hi = max(1.15, float(finite.max(initial=1.0)) + 0.15)
    inset = 0.02 * (hi - lo)
    cut = False
    for k, (values, conf, label) in enumerate(((first, r.first_order_conf, "first order $S_i$"),
                                               (total, r.total_conf, "total $S_{Ti}$"))):
        at = pos + (k - 0.5) * width
        ax.bar(at, values, width, label=label, color=COLOURS[k], **kwargs)
        half = np.asarray(conf, float)
        low, up = values - half, values + half
        low_cut, up_cut = low < lo + inset, up > hi - inset
        cut = cut or bool(low_cut.any() or up_cut.any())
        low, up = np.maximum(low, lo + inset), np.minimum(up, hi - inset)
        ax.vlines(at, low, up, color="k", lw=1.0)
        ax.plot(at[~low_cut], low[~low_cut], "_", color="k", ms=7, mew=1.0)
        ax.plot(at[~up_cut], up[~up_cut], "_", color="k", ms=7, mew=1.0)
        ax.plot(at[low_cut], low[low_cut], "v", color="k", ms=4.5)
        ax.plot(at[up_cut], up[up_cut], "^", color="k", ms=4.5)
    ax.plot([], [], "k", lw=1.0, marker="_", ms=7,
            label="95 % interval" + (" (triangle: cut at the axes' limit)" if cut else ""))
    ax.set_xticks(pos, [str(n) for n in r.names], rotation=15 if len(pos) > 3 else 0)
    ax.set_xlim(-0.6, len(pos) - 0.4)
    ax.set_xlabel("parameter")
    ax.set_ylabel("Sobol index [-]")
    ax.set_ylim(lo, hi)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.grid(True, axis="y")
    ax.grid(False, axis="x")
    head = f"{title}; " if title else ""
    set_title(ax, f"{head}{r.n_evaluations} evaluations, 95 % bootstrap intervals")
    legend_outside(ax, "below", ncols=3)
    return ax


#: Colour bar names of :func:`railride.design.robust_damping`'s criteria.
_ROBUST_LABELS = {"rms": "car body RMS acceleration [m/s$^2$]",
                  "comfort": "EN 12299 comfort index N [-]"}


@_styled
def plot_robust(r: RobustResult, ax: Axes | None = None, criterion: str = "rms", *,
                objective: str | None = None, x: float | None = None,
                design: str | None = None, **kwargs: Any) -> Axes:
    """The objective over the damping plane (blank where the bogie pitch cap fails), with
    the optimum marked and a colour bar.

    The search grid is interpolated for display (:func:`draw_map`); contours come from the
    fine grid.

    Parameters
    ----------
    r : RobustResult
    ax : matplotlib.axes.Axes, optional
    criterion : {"rms", "comfort"}
        The one :func:`~railride.design.robust_damping` was called with (the result does
        not record it): car body RMS [m/s^2] or EN 12299 ``N`` [-].
    objective : {"worst", "mean"}, optional
        The same for the objective over the speeds, for the colour bar.
    x : float, optional
        The car body position [m], for the title.
    design : str, optional
        The vehicle's name, for the title.
    **kwargs
        Passed to ``imshow``.

    Returns
    -------
    matplotlib.axes.Axes
    """
    from .errors import InputError

    if criterion not in _ROBUST_LABELS:
        raise InputError([("criterion", f"must be one of {', '.join(_ROBUST_LABELS)}, got "
                                        f"{criterion!r}")])
    ax = _axes(ax, (6.5, 4.6))
    kmh = np.asarray(r.speed_kmh, dtype=float)
    speeds = f"{kmh.min():g}-{kmh.max():g} km/h"
    kind = {"worst": "worst case", "mean": "weighted mean"}.get(objective or "", "objective")
    grid = np.where(np.isfinite(r.grid_objective), r.grid_objective, np.nan)
    draw_map(ax, r.grid_zeta_primary, r.grid_zeta_secondary, grid,
             f"{kind} over {speeds}: {_ROBUST_LABELS[criterion]}", **kwargs)
    ax.plot([r.zeta_primary], [r.zeta_secondary], "*", color="w", ms=12, mec="k",
            label="optimum")
    label_optimum(ax, r.zeta_primary, r.zeta_secondary,
                  f"$\\zeta_b$ = {r.zeta_primary:.3f}, $\\zeta_c$ = {r.zeta_secondary:.3f}",
                  color="w", fontsize=8)
    ax.set_xlabel("primary damping ratio $\\zeta_b$ [-]")
    ax.set_ylabel("secondary damping ratio $\\zeta_c$ [-]")
    where = "" if x is None else f"car body at x = {x:g} m, "
    cap = "" if r.feasible else ", bogie pitch cap not met"
    blank = ", grey: cap not met" if not np.all(np.isfinite(r.grid_objective)) else ""
    set_title(ax, f"{_design(design)}{where}{speeds}{cap}{blank}")
    return ax


@_styled
def plot_comfort(r: ComfortResult, ax: Axes | None = None, *, design: str | None = None,
                 **kwargs: Any) -> Axes:
    """EN 12299 ``N`` (simplified and P95) and Sperling's ``Wz`` along ``x``.

    Parameters
    ----------
    r : ComfortResult
    ax : matplotlib.axes.Axes, optional
    design : str, optional
        The vehicle's name, for the title.
    **kwargs
        Passed to ``ax.plot``.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    style_ = {"marker": "o", **kwargs}
    ax.plot(r.x, r.comfort_index_n, label="EN 12299 N = 6 $a_{wb}$", **style_)
    ax.plot(r.x, r.comfort_index_n_p95, label="EN 12299 N (P95)", **style_)
    ax.plot(r.x, r.sperling_wz, label=f"Sperling Wz ({r.sperling_form})", **style_)
    ax.set_xlabel("car body position x [m]")
    ax.set_ylabel("comfort index [-]")
    top = float(np.nanmax(np.concatenate([np.ravel(r.comfort_index_n),
                                          np.ravel(r.comfort_index_n_p95),
                                          np.ravel(r.sperling_wz)]), initial=1.0))
    ax.set_ylim(0.0, top * 1.3)
    set_title(ax, f"{_design(design)}{r.speed * 3.6:g} km/h, {_limits_text(r.limits_hz)}, "
                  f"Wb {r.wb}")
    ax.legend(loc="best")
    return ax


@_styled
def plot_simulation(r: SimulationResult, ax: Axes | None = None, seconds: float = 20.0, *,
                    design: str | None = None, **kwargs: Any) -> Axes:
    """The first ``seconds`` of the car body histories; without ``ax``, below them their
    PSDs (Welch) against the frequency-domain PSDs. Returns the histories' axes.

    Parameters
    ----------
    r : SimulationResult
    ax : matplotlib.axes.Axes, optional
        Only the histories are drawn into a given axes.
    seconds : float
        Length of history shown [s].
    design : str, optional
        The vehicle's name, for the title.
    **kwargs
        Passed to ``ax.plot`` (of the histories).

    Returns
    -------
    matplotlib.axes.Axes
    """
    own = ax is None
    if ax is None:
        fig, axes = new_axes(2, 1, figsize=(8, 6.2))
        ax = axes[0]
    assert ax is not None
    n = min(r.time.size, int(seconds * r.sample_rate))
    style_ = {"lw": 0.8, "ls": "-", **kwargs}
    for j, x in enumerate(r.x):
        ax.plot(r.time[:n], r.carbody[:n, j], label=f"x = {x:g} m", **style_)
    ax.set_xlim(float(r.time[0]), float(r.time[max(n - 1, 0)]))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("car body acceleration [m/s$^2$]")
    ax.legend(loc="upper right", ncols=max(1, len(r.x)))
    head = (f"{_design(design)}{_x_text(r.x)}, {r.speed * 3.6:g} km/h over "
            f"{r.profile.length / 1000:g} km, seed {r.profile.seed}")
    if not own:
        set_title(ax, head)
        return ax
    ax.margins(y=0.18)
    import scipy.signal

    psd_ax = axes[1]
    peak = 0.0
    f_top = min(r.limits_hz[1], 30.0)  # [Hz]: the PSDs drawn up to it only
    fd = np.asarray(r.psd_frequency, dtype=float)
    shown = fd <= f_top
    for j, x in enumerate(r.x):
        f, p = scipy.signal.welch(r.carbody[:, j], fs=r.sample_rate,
                                  nperseg=min(r.time.size, int(60 * r.sample_rate)))
        keep = f <= f_top
        psd_ax.semilogy(f[keep], p[keep], lw=0.8, ls="-", color=COLOURS[j % len(COLOURS)],
                        label=f"x = {x:g} m, time domain (Welch)")
        psd_ax.semilogy(fd[shown], r.frequency_domain_psd[shown, j], "k--",
                        lw=0.7, zorder=3)
        peak = max(peak, float(np.max(r.frequency_domain_psd[:, j])))
    psd_ax.plot([], [], "k--", lw=0.8, label="frequency domain")
    psd_ax.set_xlim(0, f_top)
    psd_ax.set_ylim(peak * 1e-8, peak * 3)
    psd_ax.set_xlabel("frequency [Hz]")
    psd_ax.set_ylabel("PSD, one-sided [(m/s$^2$)$^2$/Hz]")
    psd_ax.legend(loc="upper right", ncols=max(1, len(r.x) + 1) if len(r.x) < 3 else 2)
    suptitle(fig, head)
    return ax


#: Axis labels of the sweep cube's coordinates and variables (``railride plot``).
SWEEP_LABELS = {
    "speed_kmh": "speed [km/h]",
    "zeta_primary": "primary damping ratio $\\zeta_b$ [-]",
    "zeta_secondary": "secondary damping ratio $\\zeta_c$ [-]",
    "x_m": "car body position x [m]",
    "rms_m_s2": "RMS acceleration [m/s$^2$]",
    "bogie_pitch_rms_m_s2": "bogie pitch RMS acceleration [m/s$^2$]",
    "awb_rms_m_s2": "Wb-weighted RMS acceleration [m/s$^2$]",
    "comfort_index_n": "EN 12299 N = 6 $a_{wb}$ [-]",
}


@_styled
def plot_sweep_heatmap(
    da: Any, ax: Axes | None = None, *, optimum: bool = True, design: str | None = None,
    **kwargs: Any
) -> Axes:
    """A heat map of a two-dimensional slice ``da`` (an ``xarray.DataArray``) of a sweep cube.

    The first dimension of ``da`` runs along the horizontal axis, the second along the
    vertical one. The slice is interpolated for display (:func:`draw_map`), contours from
    the fine grid. With ``optimum``, where the vertical axis is a damping ratio, the line of
    its minimising grid value at each horizontal value is drawn (white, with points): the
    first line of the axes.

    Parameters
    ----------
    da : xarray.DataArray
        Two dimensions; the others held (scalar coordinates, named in the title).
    ax : matplotlib.axes.Axes, optional
    optimum : bool
        Draw the line of the minimising damping ratio.
    design : str, optional
        The vehicle's name, for the title.
    **kwargs
        Passed to ``imshow``.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax, (7.0, 4.5))
    xname, yname = da.dims
    x, y = np.asarray(da[xname].values, float), np.asarray(da[yname].values, float)
    z = np.asarray(da.values, dtype=float)  # (x, y)
    ox, oy = np.argsort(x), np.argsort(y)
    draw_map(ax, x[ox], y[oy], z[np.ix_(ox, oy)],
             SWEEP_LABELS.get(str(da.name), str(da.name)), **kwargs)
    if optimum and str(yname).startswith("zeta") and y.size > 2:
        best = y[np.nanargmin(z, axis=1)]
        from matplotlib.patheffects import withStroke

        ax.plot(x, best, "w.-", lw=1.5, ms=6, mec="k", mew=0.4,
                path_effects=[withStroke(linewidth=2.6, foreground="0.15")],
                label=f"optimal {SWEEP_LABELS[str(yname)].split(' $')[0]} (grid minimum)")
        legend_outside(ax, "below", ncols=1)
    ax.set_xlabel(SWEEP_LABELS.get(str(xname), str(xname)))
    ax.set_ylabel(SWEEP_LABELS.get(str(yname), str(yname)))
    short = {"speed_kmh": ("V", " km/h"), "zeta_primary": ("$\\zeta_b$", ""),
             "zeta_secondary": ("$\\zeta_c$", ""), "x_m": ("x", " m")}
    fixed = [f"{short.get(str(k), (str(k), ''))[0]} = {float(v.values):g}"
             f"{short.get(str(k), ('', ''))[1]}" for k, v in da.coords.items() if v.ndim == 0]
    if fixed or design:
        set_title(ax, _design(design) + ", ".join(fixed))
    return ax


# ------------------------------------------------------------------ study figures


#: EN 12299 comfort classes of ``N`` (limits between "very comfortable", "comfortable",
#: "medium", "uncomfortable", "very uncomfortable") and Sperling's usual ``Wz`` steps.
COMFORT_LEVELS = {"n": (1.0, 2.0, 4.0, 5.0), "wz": (1.5, 2.0, 2.5, 3.0)}


#: Height of a line of a suptitle in the shared style [in] (constrained layout's step
#: between figures of one and two lines).
_SUPTITLE_LINE = 0.2068


def _comfort_map_boxes(head: str) -> tuple[tuple[float, float, float, float], ...]:
    """Places of :func:`plot_comfort_map`'s axes and colour bars [in] (constrained
    layout's, with room for one more digit in the tick labels of the position), the top
    lowered by a line for each line of the suptitle ``head`` beyond the first."""
    top = 0.4584 + _SUPTITLE_LINE * _wrap(head, _suptitle_chars(11.0)).count("\n")
    return ((0.6611, 0.4289, 6.4045, top), (6.1761, 0.4289, 0.8895, top),
            (4.7957, 0.4289, 6.0287, top), (10.3107, 0.4289, 0.5137, top))


@_styled
def plot_comfort_map(m: ComfortMap, ax: Axes | None = None, index: str | None = None,
                     **kwargs: Any) -> Axes:
    """EN 12299 ``N`` and Sperling's ``Wz`` as smooth maps over speed and position, with
    contours (bold and labelled: the EN 12299 class limits and Sperling's steps).

    Parameters
    ----------
    m : ComfortMap
    ax : matplotlib.axes.Axes, optional
        Without it, a figure of both maps side by side (``index`` ignored); with it, the
        map ``index`` alone.
    index : {"n", "wz"}, optional
        Which index to draw into ``ax`` (default ``"n"``).
    **kwargs
        Passed to ``imshow``.

    Returns
    -------
    matplotlib.axes.Axes
        The (first) map's axes.
    """
    return _comfort_map(m, ax, index, pyplot=True, **kwargs)


def _comfort_map(m: ComfortMap, ax: Axes | None, index: str | None, *, pyplot: bool,
                 **kwargs: Any) -> Axes:
    """:func:`plot_comfort_map`, its figure (without ``ax``) made through pyplot or, with
    ``pyplot`` ``False``, on a canvas of its own (for a file only)."""
    names = {"n": ("(a) EN 12299 N = 6 $a_{wb}$ (simplified)",
                   "EN 12299 N = 6 $a_{wb}$ [-]", m.comfort_index_n),
             "wz": ("(b) Sperling $W_z$ (RMS form)", "Sperling $W_z$ (RMS form) [-]",
                    m.sperling_wz)}
    band = band_label(m.band)
    head = (f"Comfort along the car body: $\\zeta_b$ = {m.zeta_primary:.3f}, $\\zeta_c$ = "
            f"{m.zeta_secondary:.3f}{'; ' + band if band else ''}")
    if ax is None:
        fig, axes = new_axes(1, 2, figsize=(11, 4.4), boxes=_comfort_map_boxes(head),
                             pyplot=pyplot)
        pairs = list(zip(axes, ("n", "wz"), strict=True))
    else:
        fig = cast("Figure", ax.get_figure())
        pairs = [(ax, index or "n")]
    for a, key in pairs:
        title, label, z = names[key]
        draw_map(a, m.speed_kmh, m.x, np.asarray(z, float), label,
                 levels=COMFORT_LEVELS[key], fmt="%g", **kwargs)
        a.set_xlabel("speed [km/h]")
        a.set_ylabel("car body position x [m] (> 0: leading end)")
        a.set_title(title if ax is None else title[4:])
    if ax is None:
        assert fig is not None
        suptitle(fig, head)
    else:
        set_title(ax, head.replace("Comfort along the car body: ", ""))
    return pairs[0][0]


@_styled
def plot_flexible_study(s: FlexibleStudy, ax: Axes | None = None,
                        quantity: str | None = None, **kwargs: Any) -> Axes:
    """The optimal ``zeta_c`` and EN 12299 ``N`` at the car body centre against the first
    bending frequency, one line per speed, the rigid car body's values as dotted lines of
    the same colour.

    Parameters
    ----------
    s : FlexibleStudy
    ax : matplotlib.axes.Axes, optional
        Without it, a figure of both panels; with it, ``quantity`` alone.
    quantity : {"damping", "comfort"}, optional
        Which panel to draw into ``ax`` (default ``"damping"``).
    **kwargs
        Passed to ``ax.plot``.

    Returns
    -------
    matplotlib.axes.Axes
        The (first) panel's axes.
    """
    panels = {"damping": (s.optimal_damping_ratio, s.rigid_damping_ratio,
                          "optimal secondary damping ratio $\\zeta_c$ [-]",
                          "(a) optimal $\\zeta_c$ by EN 12299 N at the centre, x = 0 m"),
              "comfort": (s.comfort_index_n, s.rigid_comfort_index_n,
                          "EN 12299 N = 6 $a_{wb}$ at the centre [-]",
                          "(b) N at the centre (x = 0 m) with that $\\zeta_c$")}
    if ax is None:
        fig, axes = new_axes(1, 2, figsize=(11, 4.3))
        pairs = list(zip(axes, ("damping", "comfort"), strict=True))
    else:
        fig = cast("Figure", ax.get_figure())
        pairs = [(ax, quantity or "damping")]
    f = np.asarray(s.bending_frequency_hz, float)
    for a, key in pairs:
        table, rigid, ylabel, title = panels[key]
        for j, kmh in enumerate(s.speed_kmh):
            colour = COLOURS[j % len(COLOURS)]
            style_ = {"ls": PAPER_STYLES.get(int(kmh), LINESTYLES[j % len(LINESTYLES)]),
                      "marker": "o", "ms": 3.5, "color": colour, **kwargs}
            a.plot(f, np.asarray(table)[:, j], label=f"{kmh:g} km/h", **style_)
            a.axhline(float(rigid[j]), color=colour, lw=1.3, ls=(0, (1, 1.5)))
        a.plot([], [], color="0.3", lw=1.3, ls=(0, (1, 1.5)), label="rigid car body")
        a.set_xlabel("first bending frequency of the car body [Hz]")
        a.set_ylabel(ylabel)
        a.set_xlim(float(f.min()), float(f.max()))
        a.set_title(title)
        a.margins(y=0.12)
        if a is pairs[-1][0]:
            legend_outside(a)
    head = "Flexible car body (uniform beam): optimal secondary damping and comfort"
    if ax is None:
        assert fig is not None
        suptitle(fig, head)
    return pairs[0][0]


@_styled
def plot_pareto(carbody: ArrayLike, bogie_pitch: ArrayLike, front_carbody: ArrayLike,
                front_bogie_pitch: ArrayLike, ax: Axes | None = None, *,
                criterion: str = "comfort", speed_kmh: float | None = None,
                x: float | None = None, method: str = "grid",
                zeta_primary: ArrayLike | None = None,
                front_designs: ArrayLike | None = None,
                design: str | None = None) -> Axes:
    """Car body criterion against bogie pitch RMS: every design evaluated (coloured by its
    primary damping ratio where given) and the Pareto front, its two ends labelled with
    their damping ratios.

    Parameters
    ----------
    carbody, bogie_pitch : array_like, shape (n,)
        Every design evaluated: the car body criterion (EN 12299 ``N`` [-] or RMS
        [m/s^2]) and the bogie pitch RMS [m/s^2].
    front_carbody, front_bogie_pitch : array_like, shape (m,)
        The Pareto front's designs.
    ax : matplotlib.axes.Axes, optional
    criterion : {"comfort", "rms"}
        What ``carbody`` is.
    speed_kmh : float, optional
        [km/h], for the title.
    x : float, optional
        The car body position [m], for the title.
    method : str
        How the front was found (``"grid"``, ``"nsga2"``), for the legend.
    zeta_primary : array_like, shape (n,), optional
        The primary damping ratio of each design evaluated [-]: the points' colour.
    front_designs : array_like, shape (m, 2), optional
        ``(zeta_b, zeta_c)`` of the front's designs [-]: the ends are labelled with them.
    design : str, optional
        The vehicle's name, for the title.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax, (7.0, 4.6))
    a, b = np.asarray(carbody, float).ravel(), np.asarray(bogie_pitch, float).ravel()
    fa, fb = np.asarray(front_carbody, float).ravel(), np.asarray(front_bogie_pitch, float)
    fb = fb.ravel()
    if zeta_primary is not None:
        points = ax.scatter(a, b, c=np.asarray(zeta_primary, float).ravel(), s=7,
                            cmap="viridis", alpha=0.75, linewidths=0, label="designs evaluated")
        colorbar(points, ax, "primary damping ratio $\\zeta_b$ of a design [-]")
    else:
        ax.plot(a, b, ".", color="0.6", ms=3, ls="none", label="designs evaluated")
    order = np.argsort(fa)
    fa, fb = fa[order], fb[order]
    ax.plot(fa, fb, color="k", lw=1.2, ls="-", drawstyle="steps-post" if method == "grid"
            else "default", marker="o", ms=4, mfc="w",
            label=f"Pareto front ({method}, {fa.size} designs)")
    if front_designs is not None and fa.size:
        d = np.asarray(front_designs, float).reshape(-1, 2)[order]
        for k in sorted({0, fa.size - 1}):
            label_optimum(ax, fa[k], fb[k], f"$\\zeta_b$ {d[k, 0]:.3g}, $\\zeta_c$ {d[k, 1]:.3g}",
                          fontsize=7.5)
    ax.set_xlabel("EN 12299 N = 6 $a_{wb}$ of the car body [-]" if criterion == "comfort"
                  else "car body RMS acceleration [m/s$^2$]")
    ax.set_ylabel("bogie pitch RMS acceleration above the axle [m/s$^2$]")
    ax.margins(0.06)
    parts = [p for p in (f"{speed_kmh:g} km/h" if speed_kmh is not None else "",
                         f"car body at x = {x:g} m" if x is not None else "") if p]
    set_title(ax, _design(design) + ", ".join(parts) if parts or design else
              "Pareto front")
    ax.legend(loc="upper right")
    return ax


#: Groups of the track spectra in :func:`plot_track_spectra`: a prefix and a title.
_TRACK_GROUPS = (("fra-", "(a) FRA classes 1-6"),
                 ("", "(b) ORE B176, German, SNCF and the paper's"))


@_styled
def plot_track_spectra(spectrum: TrackSpectrum, band: tuple[float, float],
                       ax: Axes | None = None, *, others: Sequence[TrackSpectrum] = (),
                       rms_mm: float | None = None) -> Axes:
    """Track spectrum ``spectrum`` against ``others``: one-sided PSDs ``G(n)`` over the
    spatial frequency ``n`` [cycle/m] (``sigma^2 = int_0^inf G dn``, ``G = 2 S(2 pi n)``
    from railride's internal ``S``), wavelength on the top axis, log-log.

    Each spectrum is drawn over the wavelengths its source states it for (one line for
    spectra that are the same under two names); ``spectrum`` in black, bold over ``band``.
    Without ``ax`` the others are split into two panels (the FRA classes; the rest),
    ``spectrum`` in both.

    Parameters
    ----------
    spectrum : TrackSpectrum
        The spectrum shown.
    band : (float, float)
        Its wave-number band ``(Omega_min, Omega_max)`` [rad/m] (``inf`` allowed).
    ax : matplotlib.axes.Axes, optional
        Draw all in one axes.
    others : sequence of TrackSpectrum
        The spectra to compare with.
    rms_mm : float, optional
        RMS of ``spectrum`` over ``band`` [mm], for the title.

    Returns
    -------
    matplotlib.axes.Axes
        The (first) panel's axes.
    """
    from .track.conventions import Convention, from_internal

    one_sided = Convention("cycle/m", "one-sided", "m")
    n = np.logspace(-3.0, 0.7, 240)  # [cycle/m]: wavelengths 0.2 m to 1000 m
    omega = 2 * np.pi * n
    if ax is None:
        fig, axes = new_axes(1, 2, figsize=(11, 4.6), sharey=True)
        groups: list[tuple[Axes, list[TrackSpectrum], str]] = []
        used: set[str] = set()
        for a, (prefix, title) in zip(axes, _TRACK_GROUPS, strict=True):
            members = [o for o in others if o.name not in used and o.name.startswith(prefix)]
            used.update(o.name for o in members)
            groups.append((a, members, title))
    else:
        fig = cast("Figure", ax.get_figure())
        groups = [(ax, list(others), "")]
    n_lo, n_hi = band[0] / (2 * np.pi), band[1] / (2 * np.pi)
    for a, members, title in groups:
        drawn: list[tuple[list[str], NDArray[np.float64], NDArray[np.bool_]]] = []
        for o in members:
            lam_lo, lam_hi = o.valid_wavelength_range
            keep = (n >= 1 / lam_hi) & (n <= (np.inf if lam_lo == 0 else 1 / lam_lo))
            g = np.asarray(from_internal(o.psd(omega[keep]), one_sided), dtype=float)
            same = [d for d in drawn if np.array_equal(d[2], keep)
                    and np.allclose(d[1], g, rtol=1e-12, atol=0)]
            if same:  # one spectrum under two names: one line, both names
                same[0][0].append(o.name)
            else:
                drawn.append(([o.name], g, keep))
        for j, (names, g, keep) in enumerate(drawn):
            a.loglog(n[keep], g, color=COLOURS[j % len(COLOURS)],
                     ls=LINESTYLES[j % len(LINESTYLES)], lw=1.1, label=" = ".join(names))
        lam_lo, lam_hi = spectrum.valid_wavelength_range
        valid = (n >= 1 / lam_hi) & (n <= (np.inf if lam_lo == 0 else 1 / lam_lo))
        g = np.where(valid, from_internal(spectrum.psd(omega), one_sided), np.nan)
        inside = valid & (n >= n_lo) & (n <= n_hi)
        if np.any(valid & ~inside):
            a.loglog(n, g, color="k", lw=0.8, ls=(0, (2, 2)),
                     label=f"{spectrum.name}, outside the band")
        a.loglog(n[inside], g[inside], color="k", lw=2.4, ls="-",
                 label=f"{spectrum.name} over the band" if np.any(valid & ~inside)
                 else spectrum.name)
        a.set_xlim(float(n[0]), float(n[-1]))
        a.set_xlabel("spatial frequency n [cycle/m]")
        top = a.secondary_xaxis("top", functions=(_reciprocal, _reciprocal))
        top.set_xlabel("wavelength [m]")
        if title:
            a.set_title(title)
        a.grid(True, which="major")
        a.legend(loc="lower left", ncols=1 if len(drawn) < 4 else 2, fontsize=7.5)
    groups[0][0].set_ylabel(
        "one-sided PSD G(n) [m$^2$/(cycle/m)], $\\sigma^2 = \\int_0^\\infty G\\,dn$")
    lam_lo = 2 * np.pi / band[1] if np.isfinite(band[1]) and band[1] > 0 else 0.0
    lam_hi = 2 * np.pi / band[0] if band[0] > 0 else math.inf
    if lam_lo == 0 and math.isinf(lam_hi):
        where = "all wavelengths"
    elif math.isinf(lam_hi):
        where = f"λ ≥ {lam_lo:.3g} m"
    else:
        where = f"λ = {lam_lo:.3g}-{lam_hi:.3g} m"
    head = f"Track spectrum {spectrum.name} over {where}"
    if rms_mm is not None:
        head += f": RMS {rms_mm:.3g} mm"
    if ax is None:
        assert fig is not None
        suptitle(fig, head)
    else:
        set_title(ax, head)
    return groups[0][0]


def _reciprocal(v: Any) -> Any:
    with np.errstate(divide="ignore"):
        return 1.0 / np.asarray(v, dtype=float)
