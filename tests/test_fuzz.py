"""Fuzzing the command line: mutated vehicle files, extreme and malformed options.

Whatever the input, every command either succeeds with finite numbers in its JSON, or
refuses with one message on stderr, exit status 1 (2 for click's usage errors), no
traceback and nothing written (the contract in ``fuzz_helpers``). Examples are drawn
derandomised, in bounded numbers, and not shrunk (each one runs a command).

Four groups: vehicle-file mutants (``rms`` and ``modes``), options of every command, bounds
on work (subprocesses under a 2 GB address-space limit), divergent integrals and markup in
echoed user text.
"""

from __future__ import annotations

import copy
import tempfile
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, Phase, example, given, settings
from hypothesis import strategies as st

from fuzz_helpers import (
    ANSWER_WITHIN_S,
    EXTREME_FIELD_VALUES,
    EXTREME_FLOATS,
    FLEXIBLE_TOML,
    IN_PROCESS_TIMEOUT_S,
    MARKUP_TEXTS,
    PAPER_TOML,
    WRONG_TYPE_VALUES,
    Outcome,
    check,
    delete_path,
    dump_toml,
    leaves,
    load_example,
    run_in_process,
    run_subprocess,
    set_path,
    tables,
)


def fuzz_settings(n: int) -> settings:
    """``n`` derandomised examples, no deadline, no shrinking (each example runs a command)."""
    return settings(
        derandomize=True, max_examples=n, deadline=None,
        phases=[Phase.explicit, Phase.generate],
        suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
                               HealthCheck.data_too_large],
    )


def fresh_dir(tmp_path: Path) -> Path:
    """A new directory per example (tmp_path is shared by a test's examples)."""
    return Path(tempfile.mkdtemp(dir=tmp_path))


# -- 1. vehicle-file mutants -------------------------------------------------------------

BASES = {"paper": load_example(PAPER_TOML), "flexible": load_example(FLEXIBLE_TOML)}
UNKNOWN_KEYS = ("colour", "mass", "Mass_kg", "mass_kg ", "[bold]x[/bold]", "a.b", "", "rear",
                "flexibility", "damping")
SCALES = (1e-300, 1e-6, 0.1, 0.5, 0.9, 1.1, 2.0, 10.0, 1e6, 1e300)
FIELD_VALUES = st.one_of(
    st.sampled_from(EXTREME_FIELD_VALUES),
    st.sampled_from(WRONG_TYPE_VALUES),
    st.floats(-1e6, 1e7, allow_nan=False),
)


@st.composite
def vehicle_mutants(draw: st.DrawFn) -> tuple[str, dict[str, Any], list[str]]:
    """One of the example files with one or two fields changed, added or deleted."""
    base = draw(st.sampled_from(sorted(BASES)))
    data = copy.deepcopy(BASES[base])
    log: list[str] = []
    for _ in range(draw(st.integers(1, 2))):
        kind = draw(st.sampled_from(["scale", "scale", "extreme", "extreme", "wrong_type",
                                     "unknown_key", "delete", "delete_table",
                                     "table_to_value"]))
        paths = sorted(leaves(data))
        sections = [t for t in tables(data) if t]
        numbers = [p for p in paths if isinstance(_table_at(data, p[:-1])[p[-1]], float)]
        if kind == "scale" and numbers:  # a valid value far from the usual one
            path = draw(st.sampled_from(numbers))
            factor = draw(st.sampled_from(SCALES))
            set_path(data, path, _table_at(data, path[:-1])[path[-1]] * factor)
            log.append(f"{'.'.join(path)} *= {factor!r}")
            continue
        if kind in ("extreme", "wrong_type", "delete") and paths:
            path = draw(st.sampled_from(paths))
            if kind == "delete":
                delete_path(data, path)
                log.append(f"del {'.'.join(path)}")
                continue
            pool = EXTREME_FIELD_VALUES if kind == "extreme" else WRONG_TYPE_VALUES
            value = draw(st.one_of(st.sampled_from(pool), FIELD_VALUES))
            set_path(data, path, value)
            log.append(f"{'.'.join(path)} = {value!r}")
        elif kind == "unknown_key":
            where = draw(st.sampled_from(tables(data)))
            key = draw(st.sampled_from(UNKNOWN_KEYS))
            value = draw(FIELD_VALUES)
            table = _table_at(data, where)
            if key in table:
                continue
            table[key] = value
            log.append(f"{'.'.join((*where, key))!r} = {value!r} (added)")
        elif sections:
            path = draw(st.sampled_from(sections))
            if kind == "delete_table":
                delete_path(data, path)
                log.append(f"del [{'.'.join(path)}]")
            else:
                value = draw(FIELD_VALUES)
                set_path(data, path, value)
                log.append(f"[{'.'.join(path)}] replaced by {value!r}")
    return base, data, log


def _table_at(data: dict[str, Any], path: tuple[str, ...]) -> dict[str, Any]:
    for k in path:
        data = data[k]
    return data


def mutant(base: str, field: str, value: Any) -> tuple[str, dict[str, Any], list[str]]:
    """An explicit mutant: ``field`` (dotted) of example ``base`` set to ``value``."""
    data = copy.deepcopy(BASES[base])
    set_path(data, tuple(field.split(".")), value)
    return base, data, [f"{field} = {value!r}"]


@fuzz_settings(80)
@given(mutant=vehicle_mutants())
@example(mutant=mutant("paper", "geometry.bogie_distance_m", 10**30))
@example(mutant=mutant("paper", "geometry.bogie_distance_m", 1e300))
@example(mutant=mutant("paper", "primary.stiffness_n_per_m", 1e300))
@example(mutant=mutant("flexible", "carbody.flexibility.first_bending_frequency_hz", 1e300))
@example(mutant=mutant("flexible", "carbody.flexibility.bending_modes", 10**30))
def test_vehicle_mutant_rms_and_modes(tmp_path, mutant):
    base, data, log = mutant
    path = fresh_dir(tmp_path) / "vehicle.toml"
    path.write_text(dump_toml(data), encoding="utf-8")
    note = f"{base}_vehicle.toml with {'; '.join(log)}"
    for args in (["rms", path, "--speed-kmh", "120", "--x", "0", "--x", "9.6", "--json"],
                 ["modes", path, "--json"]):
        o = run_in_process(args)
        o.args = [note if a == str(path) else a for a in o.args]
        check(o)


def test_toml_writer_round_trips():
    import tomllib

    for data in BASES.values():
        assert tomllib.loads(dump_toml(data)) == data
    odd = {"a": {"[b]": [1, 2.5, "x\"y"], "c": {"d": True}}, "e": 10**30}
    assert tomllib.loads(dump_toml(odd)) == odd


# -- 2. options of every command ---------------------------------------------------------

TRACKS = ("dumitriu", "fra-1", "fra-6", "german-high", "ore-b176-low", "sncf", "measured")
WEIGHTINGS = ("Wb", "Wb-en12299", "Wc", "Wd", "Wk", "sperling-vertical", "sperling-lateral")
BANDS = ("default", "paper", "iso2631", "en12299", "sperling")
EXTREME = st.sampled_from(EXTREME_FLOATS)
MARKUP = st.sampled_from(MARKUP_TEXTS)
#: Placeholders replaced by paths under the example's directory.
VEHICLE_PATHS = ("@DIR@/[red]x[/red].toml", "@DIR@", "@DIR@/empty.toml", str(FLEXIBLE_TOML),
                 str(FLEXIBLE_TOML), str(PAPER_TOML))


def num(lo: float, hi: float) -> st.SearchStrategy[str]:
    """A plausible float in [lo, hi], as typed."""
    return st.floats(lo, hi, allow_nan=False).map(lambda v: f"{v:.6g}")


def weighted(*choices: tuple[int, st.SearchStrategy[Any]]) -> st.SearchStrategy[Any]:
    """One of the strategies, drawn in proportion to its weight."""
    return st.sampled_from([s for w, s in choices for _ in range(w)]).flatmap(lambda s: s)


def fuzz_float(lo: float, hi: float, plausible: bool = True) -> st.SearchStrategy[str]:
    """An extreme value (2 in 5), a plausible one (2 in 5) or a markup string (1 in 5)."""
    if not plausible:
        return weighted((4, EXTREME), (1, MARKUP))
    return weighted((2, EXTREME), (2, num(lo, hi)), (1, MARKUP))


def fuzz_int(lo: int, hi: int) -> st.SearchStrategy[str]:
    return st.one_of(
        st.sampled_from(("0", "-1", "1", "2", "nan", "1e3", "99999999999999999999999", "")),
        st.integers(lo, hi).map(str), MARKUP,
    )


def ranges(lo: float, hi: float, n_max: int) -> st.SearchStrategy[str]:
    """``A:B:N`` with plausible or extreme ends and a small N; or malformed text."""
    end = st.one_of(num(lo, hi), EXTREME)

    def text(parts: tuple[str, str, int]) -> str:
        a, b, n = parts
        return f"{a}:{b}:{n}"

    plausible = st.tuples(num(lo, (lo + hi) / 2), num((lo + hi) / 2, hi),
                          st.integers(1, n_max)).map(
        lambda p: f"{p[0]}:{p[0]}:1" if p[2] == 1 else text(p))
    return st.one_of(plausible, st.tuples(end, end, st.integers(-1, n_max)).map(text), MARKUP)


def plain_range(lo: float, hi: float, n: int) -> st.SearchStrategy[str]:
    return st.just(f"{lo:g}:{hi:g}:{n}")


class Opt:
    """An option (or with ``name=None`` the positional argument) and its values."""

    def __init__(self, name: str | None, plausible: st.SearchStrategy[str] | None = None,
                 fuzz: st.SearchStrategy[Any] | None = None, *, flag: bool = False,
                 nargs: int = 1, required: bool = False, repeat: bool = False):
        self.name = name
        self.plausible = plausible
        self.fuzz = fuzz if fuzz is not None else plausible
        self.flag, self.nargs, self.required, self.repeat = flag, nargs, required, repeat

    def tokens(self, draw: st.DrawFn, fuzzed: bool) -> list[str]:
        if self.flag:
            return [self.name] if fuzzed else []
        strategy = self.fuzz if fuzzed else self.plausible
        assert strategy is not None
        count = draw(st.integers(1, 3)) if self.repeat and fuzzed else 1
        out: list[str] = []
        for _ in range(count):
            values = [draw(strategy) for _ in range(self.nargs)]
            out += values if self.name is None else [self.name, *values]
        return out


def band_opts(plausible: bool = True) -> list[Opt]:
    return [
        Opt("--band", fuzz=st.one_of(st.sampled_from(BANDS), MARKUP)),
        Opt("--f-min", fuzz=fuzz_float(0.0, 5.0, plausible)),
        Opt("--f-max", fuzz=fuzz_float(1.0, 100.0, plausible)),
        Opt("--lambda-min", fuzz=fuzz_float(0.1, 5.0, plausible)),
        Opt("--lambda-max", fuzz=fuzz_float(10.0, 300.0, plausible)),
        Opt("--strict-validity", flag=True),
    ]


def track_opts() -> list[Opt]:
    return [
        Opt("--track", fuzz=st.one_of(st.sampled_from(TRACKS), MARKUP)),
        Opt("--track-a", fuzz=fuzz_float(1e-7, 1e-5)),
        Opt("--track-b", fuzz=fuzz_float(0.01, 2.0)),
        Opt("--track-param", fuzz=st.one_of(
            MARKUP, st.tuples(st.sampled_from(("a", "b", "A", "track_class", "[bold]", "")),
                              st.one_of(EXTREME, MARKUP)).map("=".join))),
        Opt("--track-file", fuzz=st.sampled_from(("@DIR@/[red]x[/red].csv", "@DIR@",
                                                  "@DIR@/empty.toml"))),
    ]


def common(speed: bool = True, plausible: bool = True) -> list[Opt]:
    out = [Opt(None, fuzz=st.sampled_from(VEHICLE_PATHS))]
    if speed:
        out.append(Opt("--speed-kmh", num(40.0, 300.0), fuzz_float(1.0, 600.0, plausible),
                       required=True))
    return out


DAMPING = [Opt("--zeta-primary", fuzz=fuzz_float(0.01, 1.0)),
           Opt("--zeta-secondary", fuzz=fuzz_float(0.01, 1.0))]
FILTERING = [Opt("--filtering", fuzz=st.one_of(st.sampled_from(("geometric", "none",
                                                                 "in-phase")), MARKUP)),
             Opt("--no-filtering", flag=True)]
X = Opt("--x", fuzz=fuzz_float(-15.0, 15.0), repeat=True)
BOGIE_PITCH = Opt("--bogie-pitch", flag=True)

COMMANDS: dict[str, tuple[list[str], list[Opt], str | None]] = {
    # name: (leading words, options, how --out is given: "dir", "file" or None)
    "rms": (["rms"], [*common(), X, BOGIE_PITCH, *FILTERING, *DAMPING, *band_opts(),
                      *track_opts()], None),
    "optimize": (["optimize"], [
        *common(),
        Opt("--target", st.sampled_from(("centre", "above-bogie", "primary")),
            st.one_of(st.sampled_from(("centre", "primary", "x=3", "x=nan", "x=1e300", "x=",
                                       "x=-20")), MARKUP), required=True),
        Opt("--bounds", fuzz=fuzz_float(0.0, 1.0), nargs=2),
        Opt("--criterion", fuzz=st.sampled_from(("rms", "wb", "comfort", "[bold]"))),
        *FILTERING, *DAMPING, *band_opts(), Opt("--track-a", fuzz=fuzz_float(1e-7, 1e-5)),
    ], "dir"),
    "frf": (["frf"], [*common(), X, BOGIE_PITCH,
                      Opt("--f-max", fuzz=fuzz_float(1.0, 100.0)),
                      Opt("--points", st.just("101"), fuzz_int(2, 500), required=True),
                      *FILTERING, *DAMPING], "dir"),
    "modes": (["modes"], [*common(speed=False), *DAMPING, Opt("--shapes", flag=True)], "dir"),
    "comfort": (["comfort"], [
        *common(), X, *FILTERING, *DAMPING, *band_opts(), *track_opts(),
        Opt("--wb", fuzz=st.sampled_from(("Wb", "Wb-en12299", "[bold]"))),
        Opt("--sperling-form", fuzz=st.sampled_from(("amplitude", "rms", ""))),
        Opt("--sperling-band", fuzz=st.sampled_from(("analysis", "classic", ":"))),
    ], None),
    "weighting": (["weighting"], [
        Opt(None, st.sampled_from(WEIGHTINGS), st.one_of(st.sampled_from(WEIGHTINGS), MARKUP),
            required=True),
        Opt("--f", num(0.1, 80.0), fuzz_float(0.01, 1e4), required=True, repeat=True),
    ], None),
    "simulate": (["simulate"], [
        *common(),
        Opt("--length-m", num(20.0, 200.0), fuzz_float(1.0, 400.0), required=True),
        Opt("--seed", st.integers(0, 10).map(str), fuzz_int(-5, 2**40), required=True),
        X, *DAMPING, *band_opts(), *track_opts(),
        Opt("--format", fuzz=st.sampled_from(("csv", "netcdf", "[bold]"))),
        Opt("--comfort", flag=True),
    ], "dir"),
    "track generate": (["track", "generate"], [
        Opt(None, st.just("dumitriu"), st.one_of(st.sampled_from(TRACKS), MARKUP),
            required=True),
        Opt("--length-m", num(20.0, 500.0), fuzz_float(1.0, 1000.0), required=True),
        Opt("--seed", st.integers(0, 10).map(str), fuzz_int(-5, 2**40), required=True),
        Opt("--lambda-min", num(1.0, 5.0), fuzz_float(0.1, 5.0), required=True),
        Opt("--lambda-max", fuzz=fuzz_float(10.0, 300.0)),
        Opt("--spacing-m", fuzz=fuzz_float(0.05, 1.0)),
        Opt("--track-a", fuzz=fuzz_float(1e-7, 1e-5)),
        Opt("--track-b", fuzz=fuzz_float(0.01, 2.0)),
        Opt("--track-param", fuzz=st.one_of(MARKUP, st.just("a=1e300"))),
    ], "dir"),
    "sweep": (["sweep"], [
        Opt(None, fuzz=st.sampled_from(VEHICLE_PATHS)),
        Opt("--speed-kmh", plain_range(100, 140, 2), ranges(20.0, 400.0, 2), required=True),
        Opt("--zeta-primary", plain_range(0.2, 0.4, 2), ranges(0.01, 1.0, 2), required=True),
        Opt("--zeta-secondary", plain_range(0.1, 0.3, 2), ranges(0.01, 1.0, 2),
            required=True),
        X, *band_opts(), Opt("--track-a", fuzz=fuzz_float(1e-7, 1e-5)),
        Opt("--workers", fuzz=fuzz_int(-2, 2)), Opt("--block", fuzz=fuzz_int(-2, 100)),
        Opt("--rtol", fuzz=fuzz_float(1e-8, 1e-2)),
    ], "file"),
    "robust": (["robust"], [
        Opt(None, fuzz=st.sampled_from(VEHICLE_PATHS)),
        Opt("--speed-kmh", plain_range(100, 140, 2), ranges(20.0, 400.0, 2), required=True),
        Opt("--x", fuzz=fuzz_float(-15.0, 15.0)),
        Opt("--objective", fuzz=st.sampled_from(("worst", "mean", "[bold]"))),
        Opt("--weights", fuzz=st.one_of(MARKUP, st.sampled_from(("1,2", "1", "nan,1",
                                                                  "inf,inf", "-1,1", "0,0")))),
        Opt("--criterion", fuzz=st.sampled_from(("rms", "comfort"))),
        Opt("--bogie-pitch-cap", fuzz=fuzz_float(0.01, 5.0)),
        Opt("--tracks", fuzz=st.one_of(MARKUP, st.sampled_from(("dumitriu,fra-6", "sncf",
                                                                 "dumitriu,,", "measured")))),
        Opt("--track-a", fuzz=fuzz_float(1e-7, 1e-5)),
        Opt("--bounds-primary", fuzz=fuzz_float(0.0, 1.0), nargs=2),
        Opt("--bounds-secondary", fuzz=fuzz_float(0.0, 1.0), nargs=2),
        *band_opts(),
    ], "dir"),
    "pareto": (["pareto"], [
        *common(),
        Opt("--x", fuzz=fuzz_float(-15.0, 15.0)),
        Opt("--zeta-primary", plain_range(0.1, 0.6, 3), ranges(0.01, 1.0, 3), required=True),
        Opt("--zeta-secondary", plain_range(0.05, 0.4, 3), ranges(0.01, 1.0, 3),
            required=True),
        Opt("--criterion", fuzz=st.sampled_from(("rms", "comfort", "[bold]"))),
        *band_opts(),
    ], "dir"),
    # an accepted run takes 10-30 s (48 optimisations): extreme values only, and no
    # vehicle files (a good one is a plain run)
    "sensitivity": (["sensitivity"], [
        *common(plausible=False)[1:],
        Opt("--target", fuzz=st.one_of(st.sampled_from(("centre", "x=nan", "primary")),
                                       MARKUP)),
        Opt("--spread", fuzz=st.sampled_from((*EXTREME_FLOATS, "1", "2", "[bold]"))),
        Opt("--samples", st.just("8"), st.sampled_from(("0", "-1", "7", "nan", "[bold]")),
            required=True),
        Opt("--seed", fuzz=st.sampled_from(("-1", "nan", "", "99999999999999999999999"))),
        *band_opts(plausible=False),
    ], "dir"),
}

EXAMPLES = {"rms": 60, "optimize": 12, "frf": 40, "modes": 20, "comfort": 30, "weighting": 30,
            "simulate": 30, "track generate": 25, "sweep": 10, "robust": 10, "pareto": 12,
            "sensitivity": 5}
#: In-process time limits [s] above the default (fuzz_helpers.IN_PROCESS_TIMEOUT_S).
TIMEOUTS = {"sensitivity": 60.0}


@st.composite
def command_lines(draw: st.DrawFn, command: str) -> list[str]:
    """The command with its required options plausible and one to three options fuzzed."""
    words, opts, _ = COMMANDS[command]
    fuzzed = set(draw(st.lists(st.sampled_from(range(len(opts))), min_size=1, max_size=3,
                               unique=True)))
    args = list(words)
    for i, opt in enumerate(opts):
        if i in fuzzed or opt.required:
            args += opt.tokens(draw, i in fuzzed)
    return args


def _materialise(args: list[str], where: Path) -> list[str]:
    (where / "empty.toml").write_text("", encoding="utf-8")
    return [a.replace("@DIR@", str(where)) for a in args]


def run_fuzzed(command: str, args: list[str], tmp_path: Path) -> None:
    where = fresh_dir(tmp_path)
    args = _materialise(args, where)
    out_kind = COMMANDS[command][2]
    out = where / "out"
    if out_kind == "dir":
        args += ["--out", str(out)]
    elif out_kind == "file":
        args += ["--out", str(out / "sweep.nc")]
    o = run_in_process([*args, "--json"], timeout=TIMEOUTS.get(command, IN_PROCESS_TIMEOUT_S))
    check(o, out if out_kind else None)


def _fuzz_test(command: str) -> Any:
    @fuzz_settings(EXAMPLES[command])
    @given(args=command_lines(command))
    def test(tmp_path, args):
        run_fuzzed(command, args, tmp_path)

    test.__name__ = test.__qualname__ = f"test_fuzz_{command.replace(' ', '_')}"
    test.__doc__ = f"``railride {command}`` with fuzzed options keeps the contract."
    return test


for _command in COMMANDS:
    _t = _fuzz_test(_command)
    globals()[_t.__name__] = _t
del _command, _t


# -- 3. bounds on work -------------------------------------------------------------------

BOUNDS = [
    pytest.param(["rms", "--speed-kmh", "1e9"], "--speed-kmh", id="rms-speed-1e9"),
    pytest.param(["rms", "--speed-kmh", "120", "--f-max", "1e9"], "--f-max", id="rms-fmax-1e9"),
    pytest.param(["rms", "--speed-kmh", "120", "--f-max", "1e6"], "--f-max", id="rms-fmax-1e6"),
    # with the default band's f_max (80 Hz) a short --lambda-min costs nothing: any answer
    # within the time, by the contract; the paper band has no f_max, so it must be refused
    pytest.param(["rms", "--speed-kmh", "120", "--lambda-min", "1e-9"], None,
                 id="rms-lambda-min-1e-9"),
    pytest.param(["rms", "--speed-kmh", "120", "--band", "paper", "--lambda-min", "1e-9"],
                 "--lambda-min", id="rms-paper-band-lambda-min-1e-9"),
    pytest.param(["frf", "--speed-kmh", "120", "--points", str(10**12), "--out", "@OUT@"],
                 "--points", id="frf-points-1e12"),
    pytest.param(["simulate", "--speed-kmh", "120", "--length-m", "1e9", "--seed", "1",
                  "--out", "@OUT@"], "--length-m", id="simulate-length-1e9"),
    pytest.param(["track", "generate", "dumitriu", "--length-m", "1e300", "--seed", "1",
                  "--lambda-min", "1", "--out", "@OUT@"], "--length-m",
                 id="track-generate-length-1e300"),
    pytest.param(["sensitivity", "--speed-kmh", "120", "--samples", str(10**12), "--out",
                  "@OUT@"], "--samples", id="sensitivity-samples-1e12"),
    pytest.param(["sweep", "--speed-kmh", "5:400:1000000", "--zeta-primary", "0.3",
                  "--zeta-secondary", "0.1", "--out", "@OUT@/sweep.nc"], "--speed-kmh",
                 id="sweep-speeds-1e6"),
]


@pytest.mark.parametrize(("args", "option"), BOUNDS)
def test_too_much_work_refused_quickly(tmp_path, args, option):
    """A 2 GB address space, an answer within 5 s of processor time (the wall time of a
    loaded machine says nothing about the work); refused naming ``option`` (if given)."""
    out = tmp_path / "out"
    o = run_subprocess([a.replace("@OUT@", str(out)) for a in args] + ["--json"])
    check(o, out)
    assert o.cpu_seconds is not None and o.cpu_seconds <= ANSWER_WITHIN_S, o.describe()
    if option is None:
        return
    assert o.exit_code == 1, o.describe()
    assert option in o.stderr, (option, o.describe())
    assert len([ln for ln in o.stderr.splitlines() if ln.strip()]) == 1, o.describe()


# -- 4. divergent integrals --------------------------------------------------------------


@pytest.mark.parametrize("damping", [
    ["--zeta-secondary", "0"], ["--zeta-primary", "0"], ["--zeta-secondary", "1e-6"],
    ["--zeta-primary", "1e-6"], ["--zeta-primary", "0", "--zeta-secondary", "0"],
], ids=" ".join)
def test_undamped_suspension_refused_or_warned(damping):
    o = run_in_process(["rms", "--speed-kmh", "120", "--x", "0", "--x", "9.6",
                        "--bogie-pitch", *damping, "--json"])
    check(o)
    if o.exit_code == 0:
        # accepted only where the integral converged: an undamped stage alone is damped
        # through the other (docs/reliability.md); the same value from the API, converged
        import json

        from railride import paper_vehicle, rms

        zeta = dict(zip(damping[::2], map(float, damping[1::2]), strict=True))
        v = paper_vehicle().with_damping_ratios(primary=zeta.get("--zeta-primary"),
                                                secondary=zeta.get("--zeta-secondary"))
        r = rms(v, 120 / 3.6, [0.0, 9.6], bogie_pitch=True)
        assert r.converged, o.describe()
        got = json.loads(o.stdout)["rms_m_s2"]
        assert got == pytest.approx(r.carbody.tolist(), rel=1e-12), o.describe()
    else:
        assert o.exit_code == 1, o.describe()
        assert "converge" in o.stderr, o.describe()


# -- 5. markup in echoed user text -------------------------------------------------------


def _echoed(o: Outcome, text: str) -> None:
    check(o, as_json=False)
    assert o.exit_code in (1, 2), o.describe()
    assert text in o.stderr, (text, o.describe())


@pytest.mark.parametrize(("args", "text"), [
    (["sweep", "--speed-kmh", "a:b:3", "--zeta-primary", "0.3", "--zeta-secondary", "0.1",
      "--out", "@DIR@/out/s.nc"], "a:b:3"),
    (["sweep", "--speed-kmh", "[bold]1:2:3", "--zeta-primary", "0.3", "--zeta-secondary",
      "0.1", "--out", "@DIR@/out/s.nc"], "[bold]1:2:3"),
    (["rms", "@DIR@/[red]x[/red].toml", "--speed-kmh", "120"], "[red]x[/red]"),
    (["rms", "--speed-kmh", "120", "--track", "[bold]rail[/bold]"], "[bold]rail[/bold]"),
    (["rms", "--speed-kmh", "120", "--track-param", "[i]=1"], "[i]"),
    (["rms", "--speed-kmh", "120", "--track-param", "[b]x"], "[b]x"),
    (["optimize", "--speed-kmh", "120", "--target", "[red]x[/red]"], "[red]x[/red]"),
    (["optimize", "--speed-kmh", "120", "--target", "x=[b]"], "x=[b]"),
    (["weighting", "[bold]Wb", "--f", "1"], "[bold]Wb"),
    (["robust", "--speed-kmh", "100:120:2", "--weights", "[b]1,2"], "[b]1,2"),
    (["robust", "--speed-kmh", "100:120:2", "--tracks", "[red]t[/red]"], "[red]t[/red]"),
    (["pareto", "--speed-kmh", "120", "--zeta-primary", "[b]:1:2"], "[b]:1:2"),
    (["track", "generate", "[red]t[/red]", "--length-m", "100", "--seed", "1", "--out",
      "@DIR@/out"], "[red]t[/red]"),
], ids=lambda v: v if isinstance(v, str) else None)
def test_markup_in_errors_is_literal(tmp_path, args, text):
    o = run_in_process([a.replace("@DIR@", str(tmp_path)) for a in args])
    _echoed(o, text)


@pytest.mark.parametrize("key", ["[bold]colour[/bold]", "[red]"])
def test_markup_in_unknown_vehicle_key_is_literal(tmp_path, key):
    data = copy.deepcopy(BASES["paper"])
    data["carbody"][key] = 1.0
    path = tmp_path / "[red]car.toml"
    path.write_text(dump_toml(data), encoding="utf-8")
    o = run_in_process(["rms", path, "--speed-kmh", "120"])
    _echoed(o, key)
    assert "[red]car.toml" in o.stderr, o.describe()


def test_markup_in_vehicle_name_is_literal(tmp_path):
    data = copy.deepcopy(BASES["paper"])
    data["name"] = "[red]car[/red] [link=x]y[/link]"
    path = tmp_path / "v.toml"
    path.write_text(dump_toml(data), encoding="utf-8")
    o = run_in_process(["modes", path])
    check(o, as_json=False)
    assert o.exit_code == 0, o.describe()
    assert data["name"] in o.stdout, o.describe()
