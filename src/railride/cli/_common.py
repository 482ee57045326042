"""Shared parts of the ``railride`` command line: the group, options and parsing.

Every command prints a table, or with ``--json`` one JSON object on stdout. Bad input gets
one message naming the option or field and the value, exit status 1 (2 for click's own
usage errors), no traceback, and no file written.
"""

from __future__ import annotations

import contextlib
import json
import math
import sys
import warnings
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn, TypeVar

import click

from .. import __version__
from ..errors import InputError, RailrideError, RailrideWarning
from .options import (
    damping_ratio,
    describe_error,
    filtering_mode,
    positions,
    speed_from_kmh,
    track_spectrum,
    with_option_names,
)

if TYPE_CHECKING:
    from ..spectra import Band
    from ..track import TrackSpectrum
    from ..vehicle import Vehicle

#: ``railride.response.FILTERING_MODES`` and the names of ``railride.spectra.BANDS``,
#: written out so that building the command line imports neither numpy nor scipy
#: (``tests/test_cli.py`` checks that they agree).
FILTERING_MODES = ("geometric", "none", "in-phase")
BAND_NAMES = ("default", "paper", "iso2631", "en12299", "sperling")

F = TypeVar("F", bound=Callable[..., Any])

#: ``ctx.meta`` keys of the band options, read by :func:`_band` and :func:`_filtering`.
_BAND_NAME = "railride.band_name"
_STRICT = "railride.strict_validity"
_BAND = "railride.band"
_WARNINGS = "railride.warnings"
_DEBUG = "railride.debug"
_JSON = "railride.json"
_QUIET = "railride.quiet"
_OUTPUTS = "railride.outputs"


def _quiet() -> bool:
    """``--quiet`` was given: print nothing but errors (and JSON)."""
    ctx = click.get_current_context(silent=True)
    return bool(ctx is not None and ctx.meta.get(_QUIET))


def _status(message: str) -> Any:
    """A spinner with ``message`` on stderr while a long step runs, on a terminal only (not
    with ``--json`` or ``--quiet``); elsewhere a context that does nothing."""
    import contextlib

    ctx = click.get_current_context(silent=True)
    con = _console(err=True)
    if not con.is_terminal or _quiet() or (ctx is not None and ctx.meta.get(_JSON)):
        return contextlib.nullcontext()
    return con.status(message)


@contextlib.contextmanager
def _counted(label: str) -> Iterator[Callable[[int, int | None], None] | None]:
    """A counted progress bar ``label [bar] done/total elapsed`` on stderr while the block
    runs, on a terminal only (not with ``--json`` or ``--quiet``); it yields the
    ``progress(done, total)`` callback to hand to the API (``total`` ``None`` where it is
    not known beforehand: the count alone), or ``None`` elsewhere."""
    ctx = click.get_current_context(silent=True)
    con = _console(err=True)
    if not con.is_terminal or _quiet() or (ctx is not None and ctx.meta.get(_JSON)):
        yield None
        return
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    bar = Progress(label, BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                   console=con, transient=True)
    with bar:
        task = bar.add_task(label, total=None)
        yield lambda done, total: bar.update(task, completed=done, total=total)


def _make_out(out: Path) -> Path:
    """Create the output directory ``out``, remembering what was there before, so that a
    command that fails removes what it wrote (``_Group``): nothing half-written stays."""
    ctx = click.get_current_context(silent=True)
    existed = out.is_dir()
    before = {p.name for p in out.iterdir()} if existed else set()
    created = [] if existed else [d for d in (out, *out.parents) if not d.exists()]
    out.mkdir(parents=True, exist_ok=True)
    if ctx is not None:
        ctx.meta.setdefault(_OUTPUTS, []).append((out, before, created))
    return out


def _remove_outputs(ctx: click.Context) -> None:
    """Undo :func:`_make_out`: the files written since, then the directories it created."""
    for out, before, created in reversed(ctx.meta.pop(_OUTPUTS, [])):
        if not out.is_dir():
            continue
        for p in out.iterdir():
            if p.name not in before and (p.is_file() or p.is_symlink()):
                p.unlink(missing_ok=True)
        for d in created:
            try:
                d.rmdir()
            except OSError:
                break


def _console(err: bool = False) -> Any:
    from rich.console import Console

    stream = sys.stderr if err else sys.stdout
    width = None if stream.isatty() else TABLE_WIDTH
    return Console(stderr=err, highlight=False, width=width, emoji=False)


#: Columns of output when it is not a terminal (a terminal's own width otherwise); a table
#: wider than this is printed one row at a time, as field / value pairs.
TABLE_WIDTH = 100


#: Version of the layout of every ``--json`` output (``schema_version`` in it).
SCHEMA_VERSION = 1


def _echo_error_json(message: str, code: int) -> None:
    """The error object of ``--json`` on stdout (``railride schema error``)."""
    click.echo(json.dumps({"schema_version": SCHEMA_VERSION, "railride_version": __version__,
                           "error": {"message": message, "exit_code": code}}, indent=2))


def _fail(message: str, code: int = 1) -> NoReturn:
    """One line ``Error: ...`` on stderr, and under ``--json`` a JSON object on stdout."""
    from rich.markup import escape

    ctx = click.get_current_context(silent=True)
    if ctx is not None and ctx.meta.get(_JSON):
        _echo_error_json(message, code)
    _console(err=True).print(f"[bold red]Error:[/] {escape(message)}", markup=True,
                             soft_wrap=True)
    sys.exit(code)


#: One line for an exception that escaped a command (:func:`railride.cli.options.describe_error`).
_describe = describe_error


def _store_meta(key: str) -> Callable[[click.Context, click.Parameter, Any], Any]:
    def callback(ctx: click.Context, param: click.Parameter, value: Any) -> Any:
        ctx.meta[key] = value
        return value

    return callback


def _force(ctx: click.Context, param: click.Parameter, value: Any) -> Any:
    if value:
        from ..errors import _LONG_WORK

        _LONG_WORK.set(True)  # inside the copied context of _Group.invoke
    return value


#: Commands that reach no work limit (:func:`railride.errors.check_work`), by their path
#: below ``railride``: they have no ``--force``, which would do nothing there.
WITHOUT_WORK_LIMIT = frozenset({"app", "export", "modes", "plot", "schema", "track list",
                                "track show", "weighting"})


def _add_common_options(cmd: click.Command, path: str | None = None) -> None:
    """``--force`` (unless ``path`` is in :data:`WITHOUT_WORK_LIMIT`), ``--quiet`` and
    ``--debug`` on every command (not on groups: their commands have them); ``path`` is
    the command's path below ``railride`` (default its name)."""
    if isinstance(cmd, click.Group):
        return
    names = {p.name for p in cmd.params}
    if "force" not in names and (path or cmd.name) not in WITHOUT_WORK_LIMIT:
        cmd.params.append(click.Option(
            ["--force"], is_flag=True, expose_value=False, callback=_force,
            help="Run even where the estimated run time exceeds the limit (10 min); the "
            "memory limit stays (docs/reliability.md).",
        ))
    if "quiet" not in names:
        cmd.params.append(click.Option(
            ["--quiet", "-q"], is_flag=True, expose_value=False, callback=_store_meta(_QUIET),
            help="Print nothing but errors (and the JSON object with --json).",
        ))
    if "debug" not in names:
        cmd.params.append(click.Option(
            ["--debug"], is_flag=True, expose_value=False, callback=_store_meta(_DEBUG),
            help="Show the traceback of an unexpected error.",
        ))


#: ``err`` with the API's argument names replaced by the options that set them
#: (:func:`railride.cli.options.with_option_names`).
_with_option_names = with_option_names


class _SubGroup(click.Group):
    """A group of commands under ``railride`` (``track``, ``study``): its commands get the
    common options too."""

    def add_command(self, cmd: click.Command, name: str | None = None) -> None:
        _add_common_options(cmd, f"{self.name} {name or cmd.name}")
        super().add_command(cmd, name)


class _Group(click.Group):
    """Turns every error into one message and a non-zero exit, and every warning into one
    line ``warning: ...`` on stderr (each distinct one once).

    Input errors, refused work and non-convergence exit with status 1, click's usage errors
    with 2, an interrupt with 130. Anything else is one line naming the exception, with
    ``--debug`` for the traceback.
    """

    group_class = _SubGroup

    def add_command(self, cmd: click.Command, name: str | None = None) -> None:
        _add_common_options(cmd, name or cmd.name)
        super().add_command(cmd, name)

    def invoke(self, ctx: click.Context) -> Any:
        import contextvars

        return contextvars.copy_context().run(self._invoke, ctx)

    def _invoke(self, ctx: click.Context) -> Any:
        try:
            return self._invoke_once(ctx)
        except SystemExit as exit_:
            if exit_.code not in (0, None):
                _remove_outputs(ctx)
            raise

    def _invoke_once(self, ctx: click.Context) -> Any:
        from ..errors import ConvergenceWarning

        with warnings.catch_warnings():
            # railride's own warnings only: numpy's arithmetic warnings announce a NaN or
            # infinity that is refused where it reaches a result (_json_safe, _table), and
            # other libraries' deprecations are not the user's business
            warnings.simplefilter("ignore")
            warnings.simplefilter("always", RailrideWarning)
            warnings.simplefilter("error", ConvergenceWarning)
            warnings.showwarning = _show_warning
            # the command's own arguments, to answer a usage error under --json in JSON
            raw = [*getattr(ctx, "_protected_args", []), *ctx.args]
            try:
                return super().invoke(ctx)
            except click.exceptions.UsageError as err:
                if "--json" in raw:
                    _echo_error_json(err.format_message(), err.exit_code)
                raise
            except (click.exceptions.ClickException, click.exceptions.Exit,
                    click.exceptions.Abort, SystemExit):
                raise
            except InputError as err:
                _fail(str(_with_option_names(err)))
            except RailrideError as err:
                _fail(str(err))
            except ConvergenceWarning as err:
                _fail(str(err))
            except OSError as err:
                name = getattr(err, "filename", None)
                reason = err.strerror or str(err)
                _fail(f"{name}: {reason}" if name else reason)
            except KeyboardInterrupt:
                _fail("interrupted", code=130)
            except Exception as err:
                if ctx.meta.get(_DEBUG):
                    raise
                _fail(_describe(err))
            return None


def _show_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int,
                  file: Any = None, line: str | None = None) -> None:
    from rich.markup import escape

    text = str(message)  # railride's own warnings only reach here (_Group's filters)
    ctx = click.get_current_context(silent=True)
    seen: list[str] = ctx.meta.setdefault(_WARNINGS, []) if ctx is not None else []
    if text in seen:
        return
    seen.append(text)
    if ctx is not None and ctx.meta.get(_QUIET):
        return  # still listed in the JSON output's "warnings"
    _console(err=True).print(f"[yellow]warning:[/] {escape(text)}", markup=True,
                             soft_wrap=True)


def vehicle_argument(f: F) -> F:
    return click.argument(
        "vehicle", required=False, type=click.Path(dir_okay=False, path_type=Path)
    )(f)


def damping_options(f: F) -> F:
    f = click.option(
        "--zeta-secondary", type=float, default=None,
        help="Secondary damping ratio zeta_c [-] (default: from the vehicle).",
    )(f)
    f = click.option(
        "--zeta-primary", type=float, default=None,
        help="Primary damping ratio zeta_b [-] (default: from the vehicle).",
    )(f)
    return f


def band_options(f: F) -> F:
    f = click.option(
        "--strict-validity", is_flag=True, expose_value=False, callback=_store_meta(_STRICT),
        help="Clip the band to the wavelengths the track spectrum is stated for, instead of "
        "warning when it reaches outside them.",
    )(f)
    f = click.option("--lambda-max", type=float, default=None,
                     help="Longest wavelength [m] (replaces the named band's).")(f)
    f = click.option("--lambda-min", type=float, default=None,
                     help="Shortest wavelength [m] (replaces the named band's).")(f)
    f = click.option(
        "--f-max", type=float, default=None,
        help="Upper frequency of the band [Hz] (replaces the named band's).",
    )(f)
    f = click.option(
        "--f-min", type=float, default=None,
        help="Lower frequency of the band [Hz] (replaces the named band's).",
    )(f)
    f = click.option(
        "--band", "band_name", type=click.Choice(BAND_NAMES), default="default",
        show_default=True, expose_value=False, callback=_store_meta(_BAND_NAME),
        help="Named integration band: default 0.4-80 Hz; paper (f >= 0, wavelength >= 1.5 m, "
        "the reproduction's); iso2631 0.5-80 Hz; en12299 0.4-100 Hz; sperling 0.5-30 Hz "
        "(docs/band.md). The band at a speed V is the intersection of its frequency and "
        "wavelength limits.",
    )(f)
    return f


def track_options(f: F) -> F:
    f = click.option(
        "--track-param", "track_params", multiple=True, metavar="KEY=VALUE",
        help="A parameter of the --track spectrum (repeat); see `railride track list`.",
    )(f)
    f = click.option(
        "--track-file", type=click.Path(dir_okay=False, path_type=Path), default=None,
        help="CSV file of a measured spectrum (with --track measured).",
    )(f)
    f = click.option(
        "--track-b", type=float, default=None,
        help="B of the paper's A/(B+Omega)^3 [rad/m] (0.36).",
    )(f)
    f = click.option(
        "--track-a", type=float, default=None,
        help="A of the paper's A/(B+Omega)^3 [m^2 (rad/m)^2] (2.004e-6).",
    )(f)
    f = click.option(
        "--track", "track_name", default="dumitriu", show_default=True,
        help="Track spectrum by name (`railride track list`).",
    )(f)
    return f


def filter_options(f: F) -> F:
    f = click.option(
        "--filtering", type=click.Choice(FILTERING_MODES), default=None,
        help="Geometric filter (default); 'in-phase': all axles in phase; 'none': the "
        "paper's non-filtering case, with --band paper only.",
    )(f)
    f = click.option(
        "--no-filtering", is_flag=True,
        help="The paper's non-filtering case (= --filtering none), with --band paper only.",
    )(f)
    return f


def json_option(f: F) -> F:
    return click.option("--json", "as_json", is_flag=True, callback=_store_meta(_JSON),
                        help="Print one JSON object (an error too, with a non-zero exit).")(f)


def _vehicle(
    path: Path | None, zeta_primary: float | None, zeta_secondary: float | None
) -> Vehicle:
    from ..vehicle import load_vehicle, paper_vehicle

    v = paper_vehicle() if path is None else load_vehicle(path)
    for option, z in (("--zeta-primary", zeta_primary), ("--zeta-secondary", zeta_secondary)):
        if z is not None:
            damping_ratio(z, option)
    return v.with_damping_ratios(primary=zeta_primary, secondary=zeta_secondary)


def _band(f_min: float | None, f_max: float | None, lambda_min: float | None,
          lambda_max: float | None) -> Band:
    """The band of ``--band`` with the limits given explicitly replacing its own."""
    import dataclasses

    from ..spectra import get_band

    ctx = click.get_current_context(silent=True)
    meta = ctx.meta if ctx is not None else {}
    base = get_band(meta.get(_BAND_NAME) or "default")
    names = {"f_min": "--f-min", "f_max": "--f-max", "wavelength_min": "--lambda-min",
             "wavelength_max": "--lambda-max"}
    given = {k: v for k, v in (("f_min", f_min), ("f_max", f_max), ("wavelength_min", lambda_min),
                                ("wavelength_max", lambda_max)) if v is not None}
    changes: dict[str, Any] = dict(given)
    if given:
        changes["name"] = None
    if meta.get(_STRICT):
        changes["clip_to_validity"] = True
    try:
        band = dataclasses.replace(base, **changes)
    except InputError as err:
        problems = []
        for f, m in err.problems:
            partner = {"f_min": "f_max", "wavelength_min": "wavelength_max"}.get(f)
            if partner in given and f not in given:
                # the user's upper limit clashes with the named band's own lower one
                own = getattr(base, f)
                kind = "frequency" if f == "f_min" else "wavelength"
                unit = "Hz" if f == "f_min" else "m"
                m = (f"must be above the {base.name} band's lowest {kind} ({own:g} {unit}; "
                     f"lower it with {names[f]}), got {given[partner]!r}")
                f = partner
            problems.append((names.get(f, f), m))
        raise InputError(problems) from None
    meta[_BAND] = band
    return band


def _track(
    track_a: float | None,
    track_b: float | None,
    track_name: str = "dumitriu",
    track_file: Path | None = None,
    track_params: Sequence[str] = (),
) -> TrackSpectrum:
    """The spectrum of the track options (:func:`railride.cli.options.track_spectrum`)."""
    return track_spectrum(track_name, a=track_a, b=track_b, file=track_file,
                          params=track_params)


def _speed(speed_kmh: float) -> float:
    """``--speed-kmh`` in m/s (:func:`railride.cli.options.speed_from_kmh`)."""
    return speed_from_kmh(speed_kmh)


def _filtering(no_filtering: bool, filtering: str | None) -> str:
    """The filtering mode (:func:`railride.cli.options.filtering_mode`), with the band of the
    running command's ``--band``."""
    ctx = click.get_current_context(silent=True)
    return filtering_mode(
        filtering, no_filtering=no_filtering,
        band_name=None if ctx is None else ctx.meta.get(_BAND_NAME),
        band_option=ctx is not None and any(p.name == "band_name" for p in ctx.command.params),
    )


def _finite_x(xs: tuple[float, ...]) -> list[float]:
    """The positions of ``--x`` (:func:`railride.cli.options.positions`)."""
    return positions(xs)


#: Keys of descriptions whose values may be infinite (an unbounded validity range):
#: printed as ``null``. Anywhere else a non-finite number is an error.
_DESCRIPTIVE = frozenset({"track", "tracks", "band", "valid_wavelength_range_m",
                          "wavelength_band_m", "parameters"})


def _json_safe(value: Any, path: str = "", descriptive: bool = False) -> Any:
    """Plain JSON values; infinities in descriptions become ``null``.

    Raises :class:`NonFiniteResultError` for a NaN anywhere, or an infinity in a result.
    """
    import numpy as np

    if isinstance(value, (np.floating, np.integer, np.bool_)):
        value = value.item()
    if isinstance(value, float):
        if math.isfinite(value):
            return value
        if descriptive and not math.isnan(value):
            return None
        _non_finite(path, value)
    if isinstance(value, dict):
        return {k: _json_safe(v, f"{path}.{k}" if path else str(k),
                              descriptive or k in _DESCRIPTIVE) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v, f"{path}[{i}]", descriptive) for i, v in enumerate(value)]
    return value


def _non_finite(what: str, value: Any) -> None:
    """Raise :class:`NonFiniteResultError` for a result, naming the likely inputs."""
    from ..errors import NonFiniteResultError

    ctx = click.get_current_context(silent=True)
    suspects: list[str] = []
    if ctx is not None:
        options = {p.name: (p.opts[0] if p.opts else p.name) for p in ctx.command.params}
        for name, v in ctx.params.items():
            for item in v if isinstance(v, tuple) else (v,):
                if isinstance(item, float) and item != 0 and (
                        not math.isfinite(item) or not 1e-12 <= abs(item) <= 1e12):
                    suspects.append(f"{options.get(name, name)} {item!r}")
    cause = (f"; the likely cause: {', '.join(suspects)}" if suspects else
             "; an input is outside the range where the model's arithmetic holds")
    raise NonFiniteResultError(f"the result {what} is not finite ({value!r}){cause}")


def _emit(data: dict[str, Any]) -> None:
    """Print ``data`` as JSON, with the versions, the band used and any warnings given.

    The object is built through the command's output model (:mod:`.schemas`, the schema
    ``railride schema COMMAND`` prints); one that does not match it is an internal error.
    """
    data = {"schema_version": SCHEMA_VERSION, "railride_version": __version__, **data}
    ctx = click.get_current_context(silent=True)
    if ctx is not None:
        if _BAND in ctx.meta and "band" not in data:
            data = {**data, "band": ctx.meta[_BAND].describe()}
        if ctx.meta.get(_WARNINGS):
            data = {**data, "warnings": list(ctx.meta[_WARNINGS])}
    data = _json_safe(data)
    if ctx is not None:
        from .schemas import conform  # loads pydantic: with --json only

        data = conform(_command_path(ctx), data)
    click.echo(json.dumps(data, indent=2, allow_nan=False))


def _command_path(ctx: click.Context) -> str:
    """The running command's path below ``railride``: ``rms``, ``track show``."""
    names = []
    while ctx.parent is not None:
        names.append(ctx.command.name or "")
        ctx = ctx.parent
    return " ".join(reversed(names)) or (ctx.command.name or "")


def _table(
    title: str, columns: list[str], rows: list[list[str]], notes: Sequence[str] = (),
    *, results: bool = True,
) -> None:
    """Print a table; with ``results`` a non-finite number in a cell is an error."""
    import re

    from rich.markup import escape
    from rich.table import Table

    bad = re.compile(r"(?<![\w.])[-+]?(nan|inf)(?![\w.])", re.IGNORECASE)
    for r in rows if results else ():
        for c, cell in zip(columns, r, strict=False):
            if bad.search(str(cell)):
                _non_finite(repr(c), str(cell))
    ctx = click.get_current_context(silent=True)
    if ctx is not None and ctx.meta.get(_QUIET):
        return
    t = Table(title=escape(title), title_justify="left")
    for c in columns:
        t.add_column(escape(c), overflow="fold")
    for r in rows:
        t.add_row(*(escape(str(cell)) for cell in r))
    con = _console()
    natural = con.measure(t, options=con.options.update_width(10_000)).maximum
    if len(columns) <= 2 or natural <= con.width:
        con.print(t)
    elif (label := _label_wrapped(title, columns, rows, natural, con.width)) is not None:
        con.print(label)
    else:
        # too wide to read without wrapping numbers: one small table per row instead
        con.print(escape(title), soft_wrap=True)
        for r in rows:
            v = Table(title=escape(f"{columns[0]}: {r[0]}"), title_justify="left",
                      show_header=False)
            v.add_column(style="bold")
            v.add_column(overflow="fold")
            for c, cell in zip(columns[1:], r[1:], strict=False):
                v.add_row(escape(c), escape(str(cell)))
            con.print(v)
    for n in notes:
        con.print(f"note: {escape(n)}", soft_wrap=True)


def _label_wrapped(title: str, columns: list[str], rows: list[list[str]], natural: int,
                   width: int) -> Any:
    """The table of :func:`_table` in ``width`` columns with only its first column (the
    rows' names, text) wrapped at spaces, every other cell whole; ``None`` where that
    first column would be narrower than :data:`LABEL_MIN` or break a word."""
    from rich.markup import escape
    from rich.table import Table

    names = [str(c) for c in [columns[0], *(r[0] for r in rows)]]
    room = max(map(len, names)) - (natural - width)  # its width in ``width`` columns
    longest_word = max((len(w) for c in names for w in c.split()), default=0)
    if room < max(LABEL_MIN, longest_word):
        return None
    t = Table(title=escape(title), title_justify="left")
    t.add_column(escape(columns[0]), overflow="fold", max_width=room)
    for c in columns[1:]:
        t.add_column(escape(c), no_wrap=True)
    for r in rows:
        t.add_row(*(escape(str(cell)) for cell in r))
    return t


#: Narrowest first column [characters] of a table wrapped to fit (:func:`_table`); a table
#: that needs a narrower one is printed one row at a time.
LABEL_MIN = 24


@click.group(cls=_Group)
@click.version_option(__version__, prog_name="railride")
def main() -> None:
    """Vertical ride dynamics of railway vehicles (SI units; x from the car body centre,
    positive towards the leading end)."""


