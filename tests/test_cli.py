"""The ``railride`` command line: JSON of every command, files written, bad input refused.

Most commands run in-process through click's CliRunner; two runs go through a real
subprocess to check the exit status and that no traceback reaches stderr.
"""

from __future__ import annotations

import csv
import itertools
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import Result

import railride
from cli_helpers import assert_nothing_written, assert_refused, invoke, run_json
from railride import Band, frequency_response, optimal_damping, paper_vehicle
from railride.optimize import Target
from railride.track import DumitriuSpectrum

REPO = Path(__file__).resolve().parents[1]
EXAMPLE = REPO / "examples" / "paper_vehicle.toml"

SAME_RTOL = 1e-12  # CLI vs API with the same arguments: the same computation
PROCESS_RTOL = 1e-9  # the same computation in another process
SCALE_RTOL = 1e-9  # RMS proportional to sqrt(A): exact up to rounding
FRF_STATIC_TOL = 1e-9  # |H(0)| = 1 (quasi-static)
FREQ_TOL = 1e-3  # Hz, natural frequency vs the value printed by railride
TRACK_RMS_TOL_MM = 5e-4  # mm, eq. (18) sqrt(A)/(sqrt(2 pi) B) = 1.5688 mm
CHANGE_MIN = 1e-3  # an option that must change a result changes it by more than this (rel)

SPEED_KMH = 120.0
SPEED = SPEED_KMH / 3.6
A_PAPER = 2.004e-6
#: The CLI's band without --band or explicit limits: 0.4-80 Hz (docs/band.md).
CLI_DEFAULT_BAND = Band(f_min=0.4, f_max=80.0)
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
PAPER_GROUPS = (
    "primary",
    "secondary_centre_filtering",
    "secondary_centre_no_filtering",
    "secondary_above_bogie_filtering",
    "secondary_above_bogie_no_filtering",
)
#: Keys of the comparison table: every number the paper prints.
PAPER_TABLE_KEYS = {
    "track_rms_mm", "bounce_hz", "pitch_hz", "bogie_hz", "wheelbase_first_minimum_hz",
    "wheelbase_minimum_spacing_hz", "bogie_spacing_first_minimum_hz",
    "bogie_spacing_minimum_spacing_hz", "figure8_local_maximum_kmh",
} | {f"{g}_{kmh}" for g in PAPER_GROUPS for kmh in (120, 180, 240)}






def rel(a: float, b: float) -> float:
    return abs(a - b) / abs(b)




# -- paper -----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def paper_json() -> dict:
    """``railride paper --json --no-figures`` through a real subprocess (once).

    ``--no-band-study`` leaves out the optional band study (about 15 s)."""
    proc = subprocess.run(
        [sys.executable, "-m", "railride.cli", "paper", "--json", "--no-figures",
         "--no-band-study"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    return json.loads(proc.stdout)


@pytest.fixture(scope="session")
def paper_out(tmp_path_factory, reproduction) -> tuple[Result, Path]:
    """``railride paper --out DIR`` (figures), run once per session.

    The reproduction itself is the session's (``paper_json`` runs the whole command)."""
    import railride.reproduction

    out = tmp_path_factory.mktemp("paper") / "figures"
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(railride.reproduction, "reproduce", lambda *a, **k: reproduction)
        result = invoke("paper", "--out", out, "--no-band-study")
    return result, out


def test_paper_json_natural_frequencies_ascending(paper_json):
    f = paper_json["natural_frequencies_hz"]
    assert len(f) == 6
    assert all(isinstance(v, float) for v in f)
    assert all(b >= a for a, b in itertools.pairwise(f))
    assert abs(f[0] - 1.058) < FREQ_TOL


def test_paper_json_track_rms(paper_json):
    expected = math.sqrt(A_PAPER) / (math.sqrt(2 * math.pi) * 0.36) * 1e3  # eq. (18), mm
    assert abs(paper_json["track_rms_mm"] - 1.569) < TRACK_RMS_TOL_MM
    assert math.isclose(paper_json["track_rms_mm"], expected, rel_tol=1e-9)


def test_paper_json_optimal_damping_groups(paper_json):
    opt = paper_json["optimal_damping"]
    assert set(opt) == set(PAPER_GROUPS)
    for group in PAPER_GROUPS:
        assert set(opt[group]) == {"120", "180", "240"}, group
        for value in opt[group].values():
            assert isinstance(value, float)
            assert 0.05 < value < 0.5, (group, value)


def test_paper_json_equals_reproduce(paper_json, reproduction):
    for group, by_speed in reproduction.optimal_damping.items():
        for kmh, value in by_speed.items():
            assert math.isclose(paper_json["optimal_damping"][group][str(kmh)], value,
                                rel_tol=PROCESS_RTOL), (group, kmh)
    np.testing.assert_allclose(paper_json["natural_frequencies_hz"],
                               reproduction.natural_frequencies_hz, rtol=PROCESS_RTOL)


def test_paper_json_table_and_no_files(paper_json):
    assert paper_json["files"] == []
    assert "band_study" not in paper_json
    table = paper_json["table"]
    keys = {row["key"] for row in table}
    assert keys >= PAPER_TABLE_KEYS, PAPER_TABLE_KEYS - keys
    for row in table:
        assert set(row) >= {"key", "published", "computed", "difference", "ok"}
        assert math.isclose(row["difference"], row["computed"] - row["published"],
                            rel_tol=1e-12, abs_tol=1e-15)
        assert row["ok"] is True, row


def test_paper_out_writes_figures(paper_out):
    result, out = paper_out
    assert result.exit_code == 0, result.output
    for n in range(2, 9):
        p = out / f"fig{n}.png"
        assert p.is_file(), p
        assert p.read_bytes()[:8] == PNG_MAGIC, p
        assert p.stat().st_size > 10_000, p  # a drawn figure, not an empty canvas
    assert (out / "table.csv").read_text().startswith("key,quantity,published,computed")
    data = json.loads((out / "reproduction.json").read_text())
    assert {row["key"] for row in data["table"]} >= PAPER_TABLE_KEYS
    assert not list(out.glob("*.part")), "temporary files left behind"


# -- modes -----------------------------------------------------------------------------


def test_modes_json():
    data = run_json("modes")
    f = data["natural_frequencies_hz"]
    assert len(f) == 6
    assert all(b >= a for a, b in itertools.pairwise(f))
    assert abs(f[0] - 1.058) < FREQ_TOL
    assert abs(f[1] - 1.448) < FREQ_TOL  # the paper's car body pitch at 1.45 Hz
    assert data["mode_labels"][:2] == ["carbody.bounce", "carbody.pitch"]
    assert len(data["damped_frequencies_hz"]) == 6
    assert len(data["damping_ratios"]) == 6
    # damped frequencies are below the undamped ones, damping ratios in (0, 1)
    for fd, fn in zip(sorted(data["damped_frequencies_hz"]), f, strict=True):
        assert fd < fn
    assert all(0 < z < 1 for z in data["damping_ratios"])


def test_modes_of_vehicle_file_equal_default():
    assert run_json("modes", EXAMPLE) == run_json("modes")


def test_modes_damping_changes_only_damped_modes():
    base = run_json("modes")
    more = run_json("modes", "--zeta-primary", "0.6", "--zeta-secondary", "0.3")
    np.testing.assert_allclose(more["natural_frequencies_hz"], base["natural_frequencies_hz"],
                               rtol=SAME_RTOL)
    assert more["damping_ratios"][0] > base["damping_ratios"][0] * (1 + CHANGE_MIN)


def test_modes_table_output():
    result = invoke("modes")
    assert result.exit_code == 0
    assert "carbody.bounce" in result.stdout
    assert "1.0584" in result.stdout


# -- rms -------------------------------------------------------------------------------


def api_rms(x, band=CLI_DEFAULT_BAND, vehicle=None, **kwargs) -> railride.RmsResult:
    v = paper_vehicle() if vehicle is None else vehicle
    return railride.rms(v, SPEED, x, band=band, **kwargs)


def test_rms_json_two_positions_with_bogie_pitch():
    data = run_json("rms", "--speed-kmh", "120", "--x", "0", "--x", "9.6", "--bogie-pitch")
    assert data["x_m"] == [0.0, 9.6]
    assert len(data["rms_m_s2"]) == 2
    ref = api_rms([0.0, 9.6], bogie_pitch=True)
    for got, want in zip(data["rms_m_s2"], ref.carbody, strict=True):
        assert math.isclose(got, float(want), rel_tol=SAME_RTOL)
    assert math.isclose(data["bogie_pitch_rms_m_s2"], float(ref.bogie_pitch), rel_tol=SAME_RTOL)
    # above the bogie is rougher than the centre (Fig. 7 vs Fig. 6 of the paper)
    assert data["rms_m_s2"][1] > data["rms_m_s2"][0]
    notes = " ".join(data["notes"])
    assert "band" in notes and "f_max" in notes
    assert data["band_hz"] == [0.4, 80.0]
    assert data["band"]["name"] == "default"
    assert data["filtering"] == "geometric"
    assert data["zeta_primary"] == pytest.approx(0.30, rel=1e-12)
    assert data["zeta_secondary"] == pytest.approx(0.10, rel=1e-12)


def test_rms_positions_in_the_order_given():
    forward = run_json("rms", "--speed-kmh", "120", "--x", "0", "--x", "9.6")
    backward = run_json("rms", "--speed-kmh", "120", "--x", "9.6", "--x", "0")
    assert backward["x_m"] == [9.6, 0.0]
    assert backward["rms_m_s2"] == forward["rms_m_s2"][::-1]
    assert "bogie_pitch_rms_m_s2" not in forward


def test_rms_without_x_is_the_centre():
    data = run_json("rms", "--speed-kmh", "120")
    assert data["x_m"] == [0.0]
    assert len(data["rms_m_s2"]) == 1
    ref = api_rms(0.0)
    assert math.isclose(data["rms_m_s2"][0], float(ref.carbody[0]), rel_tol=SAME_RTOL)


def test_rms_default_band_is_0p4_to_80_hz():
    # the same band written out explicitly, and --band default
    default = run_json("rms", "--speed-kmh", "120")
    explicit = run_json("rms", "--speed-kmh", "120", "--f-min", "0.4", "--f-max", "80")
    named = run_json("rms", "--speed-kmh", "120", "--band", "default")
    assert math.isclose(default["rms_m_s2"][0], explicit["rms_m_s2"][0], rel_tol=SAME_RTOL)
    assert named["rms_m_s2"] == default["rms_m_s2"]
    assert explicit["band"]["name"] is None


@pytest.mark.parametrize("kmh", [40.0, 120.0, 240.0])
def test_default_band_at_speed(kmh):
    # 0.4-80 Hz at every speed: no wavelength limit in the default band
    data = run_json("rms", "--speed-kmh", repr(kmh), "--x", "9.6")
    assert data["band_hz"] == [0.4, 80.0]
    ref = railride.rms(paper_vehicle(), kmh / 3.6, 9.6, band=Band(f_min=0.4, f_max=80.0))
    assert math.isclose(data["rms_m_s2"][0], float(ref.carbody[0]), rel_tol=SAME_RTOL)


def test_band_paper_is_the_reproductions():
    from railride.reproduction import PAPER_BAND

    data = run_json("rms", "--speed-kmh", "120", "--band", "paper")
    assert data["band_hz"][0] == 0.0
    assert math.isclose(data["band_hz"][1], SPEED / 1.5, rel_tol=SAME_RTOL)
    assert data["band"]["name"] == "paper"
    ref = api_rms(0.0, band=PAPER_BAND)
    assert math.isclose(data["rms_m_s2"][0], float(ref.carbody[0]), rel_tol=SAME_RTOL)
    # an explicit limit replaces the named band's own
    capped = run_json("rms", "--speed-kmh", "120", "--band", "paper", "--f-max", "10")
    assert capped["band_hz"] == [0.0, 10.0]


@pytest.mark.parametrize(("name", "limits"), [("iso2631", [0.5, 80.0]),
                                              ("en12299", [0.4, 100.0]),
                                              ("sperling", [0.5, 30.0])])
def test_named_bands(name, limits):
    data = run_json("rms", "--speed-kmh", "120", "--band", name)
    assert data["band_hz"] == limits
    assert data["band"]["name"] == name


def test_rms_no_filtering_changes_the_value():
    from railride.reproduction import PAPER_BAND

    filt = run_json("rms", "--speed-kmh", "120", "--band", "paper")
    none = run_json("rms", "--speed-kmh", "120", "--no-filtering", "--band", "paper")
    assert none["filtering"] == "none"
    assert rel(none["rms_m_s2"][0], filt["rms_m_s2"][0]) > CHANGE_MIN
    ref = api_rms(0.0, filtering="none", band=PAPER_BAND)
    assert math.isclose(none["rms_m_s2"][0], float(ref.carbody[0]), rel_tol=SAME_RTOL)
    # the paper: neglecting the filter overestimates the acceleration (Fig. 6)
    assert none["rms_m_s2"][0] > filt["rms_m_s2"][0]


def test_rms_in_phase_is_the_same_everywhere():
    data = run_json("rms", "--speed-kmh", "120", "--filtering", "in-phase", "--x", "0",
                    "--x", "9.6", "--x", "-5")
    assert data["filtering"] == "in-phase"
    assert data["rms_m_s2"][1] == pytest.approx(data["rms_m_s2"][0], rel=1e-9)
    assert data["rms_m_s2"][2] == pytest.approx(data["rms_m_s2"][0], rel=1e-9)


@pytest.mark.parametrize(
    ("options", "band"),
    [
        (["--f-max", "20"], Band(f_min=0.4, f_max=20.0)),
        (["--f-max", "15", "--f-min", "0.5"], Band(f_min=0.5, f_max=15.0)),
        (["--lambda-min", "3"], Band(f_min=0.4, f_max=80.0, wavelength_min=3.0)),
        (["--lambda-max", "50"], Band(f_min=0.4, f_max=80.0, wavelength_max=50.0)),
        (["--lambda-min", "2", "--lambda-max", "80"], Band(f_min=0.4, f_max=80.0,
                                                           wavelength_min=2.0,
                                                           wavelength_max=80.0)),
    ],
    ids=["f-max", "f-min+f-max", "lambda-min", "lambda-max", "lambda-min+max"],
)
def test_rms_band_options_honoured(options, band):
    data = run_json("rms", "--speed-kmh", "120", "--x", "9.6", *options)
    lo, hi = band.limits(SPEED)
    assert data["band_hz"][0] == pytest.approx(lo, rel=SAME_RTOL, abs=1e-15)
    assert data["band_hz"][1] == pytest.approx(hi, rel=SAME_RTOL)
    ref = api_rms(9.6, band=band)
    assert math.isclose(data["rms_m_s2"][0], float(ref.carbody[0]), rel_tol=SAME_RTOL)
    default = run_json("rms", "--speed-kmh", "120", "--x", "9.6")
    assert rel(data["rms_m_s2"][0], default["rms_m_s2"][0]) > 1e-6


def test_rms_scales_with_sqrt_track_a():
    base = run_json("rms", "--speed-kmh", "120", "--x", "0", "--x", "9.6", "--bogie-pitch")
    four = run_json("rms", "--speed-kmh", "120", "--x", "0", "--x", "9.6", "--bogie-pitch",
                    "--track-a", repr(4 * A_PAPER))
    assert four["track"]["A"] == pytest.approx(4 * A_PAPER, rel=1e-15)
    for a, b in zip(four["rms_m_s2"], base["rms_m_s2"], strict=True):
        assert math.isclose(a, 2 * b, rel_tol=SCALE_RTOL)
    assert math.isclose(four["bogie_pitch_rms_m_s2"], 2 * base["bogie_pitch_rms_m_s2"],
                        rel_tol=SCALE_RTOL)


def test_rms_track_b_honoured():
    data = run_json("rms", "--speed-kmh", "120", "--track-b", "0.5")
    assert data["track"]["B"] == 0.5
    ref = api_rms(0.0, track=DumitriuSpectrum(b=0.5))
    assert math.isclose(data["rms_m_s2"][0], float(ref.carbody[0]), rel_tol=SAME_RTOL)
    default = run_json("rms", "--speed-kmh", "120")
    assert rel(data["rms_m_s2"][0], default["rms_m_s2"][0]) > CHANGE_MIN


def test_rms_damping_options_honoured():
    data = run_json("rms", "--speed-kmh", "120", "--zeta-primary", "0.25",
                    "--zeta-secondary", "0.2")
    assert data["zeta_primary"] == pytest.approx(0.25, rel=1e-12)
    assert data["zeta_secondary"] == pytest.approx(0.2, rel=1e-12)
    v = paper_vehicle().with_damping_ratios(primary=0.25, secondary=0.2)
    ref = api_rms(0.0, vehicle=v)
    assert math.isclose(data["rms_m_s2"][0], float(ref.carbody[0]), rel_tol=SAME_RTOL)


def test_rms_vehicle_file_equals_default():
    assert run_json("rms", EXAMPLE, "--speed-kmh", "180")["rms_m_s2"] == run_json(
        "rms", "--speed-kmh", "180")["rms_m_s2"]


def test_rms_table_output():
    result = invoke("rms", "--speed-kmh", "120", "--x", "9.6", "--bogie-pitch")
    assert result.exit_code == 0
    value = float(api_rms(9.6).carbody[0])
    assert f"{value:.5f}" in result.stdout
    assert "bogie pitch" in result.stdout
    assert "note:" in result.stdout


# -- optimize --------------------------------------------------------------------------


def api_optimum(target, **kwargs) -> railride.OptimumResult:
    return optimal_damping(paper_vehicle(), SPEED, target, band=CLI_DEFAULT_BAND, **kwargs)


def test_optimize_centre_json():
    data = run_json("optimize", "--speed-kmh", "120", "--target", "centre")
    z = data["optimal_damping_ratio"]
    assert 0.0 < z < 1.0
    assert data["at_bound"] is False
    assert data["varies"] == "secondary"
    assert data["other_damping_ratio"] == pytest.approx(0.30, rel=1e-12)
    ref = api_optimum("centre")
    assert math.isclose(z, ref.damping_ratio, rel_tol=SAME_RTOL)
    assert math.isclose(data["rms_m_s2"], ref.rms, rel_tol=SAME_RTOL)
    # the minimum is no larger than any point of the curve behind it
    assert data["rms_m_s2"] <= min(data["curve"]["rms_m_s2"]) * (1 + 1e-12)
    assert len(data["curve"]["damping_ratio"]) == len(data["curve"]["rms_m_s2"])
    assert data["files"] == []


def test_optimize_target_x_honoured():
    data = run_json("optimize", "--speed-kmh", "120", "--target", "x=3.0")
    ref = api_optimum(Target("carbody", 3.0))
    assert math.isclose(data["optimal_damping_ratio"], ref.damping_ratio, rel_tol=SAME_RTOL)
    centre = run_json("optimize", "--speed-kmh", "120", "--target", "centre")
    assert rel(data["optimal_damping_ratio"], centre["optimal_damping_ratio"]) > CHANGE_MIN


def test_optimize_above_bogie_honoured():
    data = run_json("optimize", "--speed-kmh", "120", "--target", "above-bogie")
    ref = api_optimum(Target("carbody", 9.6))
    assert math.isclose(data["optimal_damping_ratio"], ref.damping_ratio, rel_tol=SAME_RTOL)
    assert math.isclose(data["rms_m_s2"], ref.rms, rel_tol=SAME_RTOL)


def test_optimize_primary_honoured():
    data = run_json("optimize", "--speed-kmh", "120", "--target", "primary")
    assert data["varies"] == "primary"
    assert data["other_damping_ratio"] == pytest.approx(0.10, rel=1e-12)
    ref = api_optimum("primary")
    assert math.isclose(data["optimal_damping_ratio"], ref.damping_ratio, rel_tol=SAME_RTOL)
    assert "band" in " ".join(data["notes"])


def test_optimize_bounds_honoured():
    data = run_json("optimize", "--speed-kmh", "120", "--target", "centre",
                    "--bounds", "0.05", "0.5")
    z = data["optimal_damping_ratio"]
    assert 0.05 <= z <= 0.5
    assert data["curve"]["damping_ratio"][0] == pytest.approx(0.05, rel=1e-12)
    assert data["curve"]["damping_ratio"][-1] == pytest.approx(0.5, rel=1e-12)
    ref = api_optimum("centre", bounds=(0.05, 0.5))
    assert math.isclose(z, ref.damping_ratio, rel_tol=SAME_RTOL)


def test_optimize_at_bound_flagged():
    data = run_json("optimize", "--speed-kmh", "120", "--target", "centre",
                    "--bounds", "0.01", "0.05")
    assert data["at_bound"] is True
    assert data["optimal_damping_ratio"] == pytest.approx(0.05, abs=1e-4)


def test_optimize_out_writes_curve(tmp_path):
    out = tmp_path / "opt"
    data = run_json("optimize", "--speed-kmh", "120", "--target", "centre", "--out", out)
    assert sorted(Path(p).name for p in data["files"]) == ["optimum_curve.csv",
                                                          "optimum_curve.png"]
    assert (out / "optimum_curve.png").read_bytes()[:8] == PNG_MAGIC
    rows = list(csv.reader((out / "optimum_curve.csv").open()))
    assert rows[0] == ["damping_ratio", "rms_m_s2"]
    values = np.array(rows[1:], dtype=float)
    np.testing.assert_allclose(values[:, 1], data["curve"]["rms_m_s2"], rtol=1e-9)


# -- frf -------------------------------------------------------------------------------


def test_frf_out_writes_csv_and_png(tmp_path):
    out = tmp_path / "frf"
    result = invoke("frf", "--speed-kmh", "120", "--x", "0", "--out", out)
    assert result.exit_code == 0, result.output
    rows = list(csv.reader((out / "frf.csv").open()))
    assert rows[0] == ["frequency_hz", "abs_x0", "phase_deg_x0"]
    data = np.array(rows[1:], dtype=float)
    assert data.shape == (2001, 3)
    assert np.all(np.isfinite(data))
    assert data[0, 0] == 0.0
    assert data[-1, 0] == pytest.approx(20.0, rel=1e-12)
    assert abs(data[0, 1] - 1.0) < FRF_STATIC_TOL
    ref = frequency_response(paper_vehicle(), data[:, 0], SPEED, [0.0])
    np.testing.assert_allclose(data[:, 1], np.abs(ref.carbody[:, 0]), rtol=1e-9, atol=1e-12)
    assert (out / "frf.png").read_bytes()[:8] == PNG_MAGIC
    assert not list(out.glob("*.part"))


def test_frf_json():
    data = run_json("frf", "--speed-kmh", "120", "--x", "0", "--x", "9.6", "--bogie-pitch",
                    "--points", "101", "--f-max", "10")
    f = np.array(data["frequency_hz"])
    np.testing.assert_allclose(f, np.linspace(0.0, 10.0, 101), rtol=1e-12)
    assert data["x_m"] == [0.0, 9.6]
    assert len(data["abs"]) == 2
    assert abs(data["abs"][0][0] - 1.0) < FRF_STATIC_TOL
    assert abs(data["abs"][1][0] - 1.0) < FRF_STATIC_TOL
    ref = frequency_response(paper_vehicle(), f, SPEED, [0.0, 9.6], bogie_pitch=True)
    np.testing.assert_allclose(data["abs"][1], np.abs(ref.carbody[:, 1]), rtol=1e-12)
    np.testing.assert_allclose(data["abs_bogie_pitch"], np.abs(ref.bogie_pitch), rtol=1e-12)
    assert data["files"] == []


# -- bad input -------------------------------------------------------------------------

#: command prefix of each command, with a speed and target where they are required
COMMANDS = {
    "rms": ["rms", "--speed-kmh", "120"],
    "optimize": ["optimize", "--speed-kmh", "120", "--target", "centre"],
    "frf": ["frf", "--speed-kmh", "120"],
    "modes": ["modes"],
}
HAS_OUT = {"optimize", "frf"}


def run_bad(tmp_path: Path, command: str, *args: str, vehicle: Path | None = None):
    """Run a command with bad input; with --out for the commands that write files."""
    out = tmp_path / "out"
    argv = [COMMANDS[command][0]]
    if vehicle is not None:
        argv.append(str(vehicle))
    argv += COMMANDS[command][1:]
    argv += list(args)
    if command in HAS_OUT:
        argv += ["--out", str(out)]
    return invoke(*argv), out




@pytest.mark.parametrize("command", list(COMMANDS))
def test_bad_vehicle_file_refused_by_cli(bad_vehicle, command, tmp_path):
    path, case = bad_vehicle
    result, out = run_bad(tmp_path, command, vehicle=path)
    assert_refused(result, case.path, case.value, path.name, exit_code=1)
    assert_nothing_written(out)


@pytest.mark.parametrize("command", list(COMMANDS))
def test_missing_vehicle_file_refused_by_cli(command, tmp_path):
    missing = tmp_path / "nowhere.toml"
    result, out = run_bad(tmp_path, command, vehicle=missing)
    assert_refused(result, "vehicle", "not found", "nowhere.toml", exit_code=1)
    assert_nothing_written(out)


def test_directory_as_vehicle_refused_by_cli(tmp_path):
    result = invoke("modes", tmp_path)
    assert_refused(result, "VEHICLE", "is a directory", exit_code=2)


BAD_OPTIONS = [
    # (commands, options, needles)
    (("rms", "optimize", "frf"), ["--speed-kmh", "0"], ["--speed-kmh", "0.0"]),
    (("rms", "optimize", "frf"), ["--speed-kmh", "-10"], ["--speed-kmh", "-10"]),
    (("rms", "optimize", "frf"), ["--speed-kmh", "nan"], ["--speed-kmh", "nan"]),
    (("rms", "optimize"), ["--f-min", "30", "--f-max", "10"], ["--f-min", "30", "10"]),
    (("rms", "optimize"), ["--lambda-min", "100", "--lambda-max", "1"],
     ["--lambda-min", "100", "1.0"]),
    (("rms", "optimize"), ["--f-min", "85"], ["--f-min", "85", "80"]),
    (("rms", "optimize"), ["--band", "paper", "--f-min", "25"], ["band", "empty", "25"]),
    (("rms", "optimize"), ["--no-filtering"], ["--no-filtering", "--band paper", "in-phase"]),
    (("frf",), ["--no-filtering"], ["--no-filtering", "railride paper", "in-phase"]),
    (("rms", "optimize"), ["--filtering", "none"], ["--filtering none", "--band paper"]),
    (("rms", "optimize"), ["--f-max", "nan"], ["--f-max", "nan"]),
    (("rms", "optimize", "frf", "modes"), ["--zeta-primary", "nan"], ["--zeta-primary", "nan"]),
    (("rms", "optimize", "frf", "modes"), ["--zeta-secondary", "-0.1"],
     ["--zeta-secondary", "-0.1"]),
    (("optimize",), ["--bounds", "0.5", "0.1"], ["--bounds", "0.5", "0.1"]),
    (("optimize",), ["--bounds", "-0.1", "0.5"], ["--bounds", "-0.1"]),
    (("optimize",), ["--target", "bogus"], ["target", "bogus"]),
    (("optimize",), ["--target", "x=nan"], ["target", "x=nan"]),
    (("rms", "frf"), ["--x", "nan"], ["--x", "nan"]),
    (("rms", "optimize"), ["--track-a", "-1"], ["--track-a", "-1"]),
    (("rms", "optimize"), ["--track-b", "0"], ["--track-b", "0"]),
    (("rms", "optimize", "frf"), ["--no-filtering", "--filtering", "geometric"],
     ["--no-filtering", "geometric"]),
    (("frf",), ["--points", "1"], ["--points", "1"]),
    (("frf",), ["--f-max", "0"], ["--f-max", "0"]),
]
BAD_CASES = [
    pytest.param(cmd, opts, needles, id=f"{cmd}:{' '.join(opts)}")
    for cmds, opts, needles in BAD_OPTIONS
    for cmd in cmds
]


@pytest.mark.parametrize(("command", "options", "needles"), BAD_CASES)
def test_bad_option_refused(command, options, needles, tmp_path):
    # a repeated option (--speed-kmh, --target) overrides the one in COMMANDS: the last wins
    result, out = run_bad(tmp_path, command, *options)
    assert_refused(result, *needles, exit_code=1)
    assert_nothing_written(out)


def test_unknown_band_name_refused(tmp_path):
    result, out = run_bad(tmp_path, "rms", "--band", "bogus")
    assert_refused(result, "--band", "bogus", "default", "paper", exit_code=2)
    assert_nothing_written(out)


def test_bad_option_message_is_one_line():
    result = invoke("rms", "--speed-kmh", "-10")
    assert_refused(result, exit_code=1)
    assert result.stdout == ""
    assert result.stderr.strip().count("\n") == 0
    assert result.stderr.startswith("Error:")


def test_bad_x_message_keeps_its_unit():
    result = invoke("rms", "--speed-kmh", "120", "--x", "nan")
    assert_refused(result, "must be a finite position [m], got nan", exit_code=1)


def test_vehicle_file_name_with_brackets_reported(tmp_path):
    missing = tmp_path / "[/x]car.toml"
    result = invoke("modes", missing)
    assert_refused(result, "not found", "[/x]car.toml", exit_code=1)


def test_bad_target_names_the_option():
    result = invoke("optimize", "--speed-kmh", "120", "--target", "bogus")
    assert_refused(result, "--target: ", exit_code=1)


# -- the real console script -----------------------------------------------------------


def _console_script() -> list[str]:
    script = Path(sys.executable).with_name("railride")
    if script.is_file() and os.access(script, os.X_OK):
        return [str(script)]
    return [sys.executable, "-m", "railride.cli"]


def test_console_script_bad_input_exit_status(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(EXAMPLE.read_text().replace("mass_kg = 30000.0", "mass_kg = -30000.0"))
    out = tmp_path / "out"
    proc = subprocess.run(
        [*_console_script(), "frf", str(bad), "--speed-kmh", "120", "--out", str(out)],
        capture_output=True, text=True, timeout=60, check=False,
    )
    assert proc.returncode == 1
    assert "Traceback" not in proc.stderr
    assert "carbody.mass_kg" in proc.stderr
    assert "-30000.0" in proc.stderr
    assert proc.stdout == ""
    assert not out.exists()


def test_console_script_modes_json():
    proc = subprocess.run(
        [*_console_script(), "modes", "--json"],
        capture_output=True, text=True, timeout=60, check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    f = json.loads(proc.stdout)["natural_frequencies_hz"]
    assert abs(f[0] - 1.058) < FREQ_TOL


def test_failed_figure_leaves_no_partial_files(tmp_path, monkeypatch):
    # the CSV is written before the PNG; a failing PNG write must take the CSV with it
    import railride.plots

    def broken(fig, path, **kwargs):
        raise OSError(28, "No space left on device", str(path))

    monkeypatch.setattr(railride.plots, "save", broken)
    out = tmp_path / "new" / "frf"
    result = invoke("frf", "--speed-kmh", "120", "--out", out)
    assert_refused(result, "frf.png", "No space left on device", exit_code=1)
    assert not (tmp_path / "new").exists()
    # into a directory that already holds a file: that file stays, nothing else does
    keep = tmp_path / "kept"
    keep.mkdir()
    (keep / "mine.txt").write_text("user data")
    result = invoke("frf", "--speed-kmh", "120", "--out", keep)
    assert result.exit_code == 1
    assert sorted(p.name for p in keep.iterdir()) == ["mine.txt"]


@pytest.mark.parametrize("text", ["a:b:3", "[bold]x[/bold]", ":b:"])
def test_user_text_echoed_literally(text):
    result = invoke("optimize", "--speed-kmh", "120", "--target", text)
    assert_refused(result, text, exit_code=1)


def test_unexpected_error_is_one_line_and_debug_shows_it(monkeypatch):
    import railride.spectra

    def boom(*args, **kwargs):
        raise KeyError("surprise")

    monkeypatch.setattr(railride.spectra, "converged_mean_square", boom)
    result = invoke("rms", "--speed-kmh", "120")
    assert_refused(result, "internal error (KeyError", "please report", "--debug",
                   exit_code=1)
    assert result.stderr.strip().count("\n") == 0
    debug = invoke("rms", "--speed-kmh", "120", "--debug")
    assert isinstance(debug.exception, KeyError)


def test_divergent_integral_exits_1_with_the_band_limited_value():
    result = invoke("rms", "--speed-kmh", "120", "--zeta-primary", "0", "--zeta-secondary", "0")
    assert_refused(result, "did not converge", "band-limited value", "damping", exit_code=1)
    assert "RuntimeWarning" not in result.output
    with pytest.warns(railride.errors.ConvergenceWarning):
        r = railride.rms(paper_vehicle().with_damping_ratios(primary=0.0, secondary=0.0),
                         SPEED, 0.0)
    assert r.converged is False
    assert railride.rms(paper_vehicle(), SPEED, 0.0).converged is True


@pytest.mark.parametrize(("args", "needles"), [
    (["rms", "--speed-kmh", "1e9"], ["speed", "600 km/h"]),
    (["rms", "--speed-kmh", "120", "--f-max", "1e6"], ["--f-max", "1000 Hz"]),
    (["rms", "--speed-kmh", "120", "--band", "paper", "--lambda-min", "1e-9"],
     ["band", "1000 Hz", "--lambda-min"]),
    (["frf", "--speed-kmh", "120", "--points", "1000000000000"], ["--points", "memory"]),
    (["simulate", "--speed-kmh", "120", "--length-m", "1e9", "--seed", "1"],
     ["--length-m", "memory"]),
    (["sensitivity", "--speed-kmh", "160", "--samples", "1000000000000"],
     ["--samples", "--force"]),
])
def test_work_beyond_the_limits_refused_up_front(args, needles, tmp_path):
    import time

    t0 = time.perf_counter()
    result = invoke(*args)
    assert time.perf_counter() - t0 < 5.0
    assert_refused(result, *needles, exit_code=1)


def test_cli_import_is_light():
    # building the command line imports none of the heavy numerical modules (start-up time)
    import subprocess
    import sys

    code = ("import sys, railride.cli; heavy = ['numpy', 'scipy', 'scipy.stats', 'matplotlib', "
            "'xarray', 'numba', 'pydantic', 'dask', 'panel', 'bokeh']; "
            "print(','.join(m for m in heavy if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == ""


@pytest.mark.parametrize(("argv", "module", "code"), [
    # scipy.signal (about a second to import) is loaded by the time-domain integration
    # itself: a simulation refused for its size is answered without it
    (["simulate", "--speed-kmh", "120", "--length-m", "1e9", "--out", "@OUT@"],
     "scipy.signal", 1),
    # np.unique of NumPy 2.3 and later imports numpy.ma at its first call (a few
    # hundredths of a second); older NumPy imports it with numpy itself
    (["rms", "--speed-kmh", "120", "--x", "0", "--json"], "numpy.ma", 0),
], ids=["refused-simulation-scipy-signal", "rms-numpy-ma"])
def test_command_answers_without_a_heavy_module(tmp_path, argv, module, code):
    import subprocess
    import sys

    args = [a.replace("@OUT@", str(tmp_path / "out")) for a in argv]
    script = ("import sys, numpy; from railride.cli import main\n"
              f"if {module!r} in sys.modules:\n"
              "    print('with-numpy'); sys.exit()\n"
              "try:\n"
              f"    main({args!r})\n"
              "except SystemExit as e:\n"
              f"    print(e.code, {module!r} in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         check=True)
    if out.stdout.strip() == "with-numpy":
        pytest.skip(f"this NumPy imports {module} with itself")
    assert out.stdout.split()[-2:] == [str(code), "False"], out.stdout + out.stderr


@pytest.mark.parametrize("values", [[], [3.0], [2, 2, 2], [5, 1, 3, 1, 5, 0],
                                    [0.1, -0.0, 0.0, 1e-300, -1e300, 0.1]])
def test_sorted_unique_is_np_unique(values):
    from railride.response import _sorted_unique

    rng = np.random.default_rng(len(values))
    for x in (np.asarray(values), rng.integers(0, 5, 40), rng.normal(size=(6, 5)).round(1)):
        np.testing.assert_array_equal(_sorted_unique(x), np.unique(x))
        assert _sorted_unique(x).dtype == np.unique(x).dtype
        # the same element of a run of equal values kept: -0.0 or 0.0 as np.unique keeps
        np.testing.assert_array_equal(np.signbit(_sorted_unique(x)), np.signbit(np.unique(x)))


@pytest.mark.parametrize("given, expected, numpy_first", [
    (None, "4", False), ("20", "20", False), (None, "None", True)],
    ids=["default", "user-value-kept", "numpy-loaded-first"])
def test_commands_set_the_blas_thread_timeout_before_numpy(given, expected, numpy_first):
    """The command line sets OpenBLAS's spin of idle threads to its least before NumPy
    loads (OpenBLAS reads it then), keeps a value the user set, and leaves the
    environment of a program that loaded NumPy before it alone."""
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_THREAD_TIMEOUT"}
    if given is not None:
        env["OPENBLAS_THREAD_TIMEOUT"] = given
    script = ("import os, sys\n"
              + ("import numpy\n" if numpy_first else "")
              + "from railride.cli import main\n"
              "print(os.environ.get('OPENBLAS_THREAD_TIMEOUT'), 'numpy' in sys.modules)\n"
              "import numpy\n"
              "print(os.environ.get('OPENBLAS_THREAD_TIMEOUT'))\n")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         env=env, check=True)
    assert out.stdout.split() == [expected, str(numpy_first), expected], out.stdout + out.stderr


def test_cli_constants_agree_with_the_library():
    from railride.cli import _common
    from railride.response import FILTERING_MODES
    from railride.spectra import BANDS

    assert tuple(_common.FILTERING_MODES) == tuple(FILTERING_MODES)
    assert tuple(_common.BAND_NAMES) == tuple(BANDS)


def test_lazy_package_exports_every_name():
    import railride

    for name in railride.__all__:
        assert getattr(railride, name) is not None, name
    assert callable(railride.simulate.simulate)
    with pytest.raises(AttributeError, match="no attribute 'bogus'"):
        railride.bogus  # noqa: B018


def test_rounded_length_is_stated(tmp_path):
    data = run_json("track", "generate", "ore-b176-low", "--length-m", "20000", "--seed", "3",
                    "--out", tmp_path / "tg")
    assert data["requested_length_m"] == 20000.0
    assert data["length_m"] >= 20000.0
    table = invoke("track", "generate", "ore-b176-low", "--length-m", "20000", "--seed", "3",
                   "--out", tmp_path / "tg2")
    if data["length_m"] > 20000.0 * (1 + 1e-9):
        assert f"length rounded up from 20000 m to {data['length_m']:.6g} m" in table.stdout


@pytest.mark.parametrize(("args", "needles"), [
    (["sweep", "--speed-kmh", "100:120:2", "--zeta-primary", "0.3", "--zeta-secondary", "0.1",
      "--rtol", "inf"], ["--rtol", "inf"]),
    (["comfort", "--speed-kmh", "120", "--track-a", "1e-300"], ["--track-a", "plausible"]),
    (["rms", "--speed-kmh", "120", "--track-a", "1e300"], ["--track-a", "plausible"]),
    (["rms", "--speed-kmh", "120", "--track-b", "1e300"], ["--track-b", "plausible"]),
    (["robust", "--speed-kmh", "120:160:2", "--weights", "1,2"], ["--weights", "mean"]),
    (["sensitivity", "--speed-kmh", "120", "--target", "primary", "--samples", "8"],
     ["--target", "secondary"]),
    (["sensitivity", "--speed-kmh", "120", "--seed", "-5", "--samples", "8"], ["--seed", "-5"]),
    (["optimize", "--speed-kmh", "120", "--target", "centre", "--bounds", "1e-300", "2e-300"],
     ["--bounds", "HI - LO"]),
])
def test_accepted_before_now_refused(args, needles, tmp_path):
    result = invoke(*args, "--out", tmp_path / "o.nc") if args[0] == "sweep" else invoke(*args)
    assert_refused(result, *needles, exit_code=1)


def test_json_outputs_carry_the_versions_and_errors_are_json_too():
    data = run_json("rms", "--speed-kmh", "120")
    assert data["schema_version"] == 1
    assert data["railride_version"] == railride.__version__
    result = invoke("rms", "--speed-kmh", "-5", "--json")
    assert result.exit_code == 1
    error = json.loads(result.stdout)
    assert error["error"]["exit_code"] == 1
    assert "--speed-kmh" in error["error"]["message"] and "-5" in error["error"]["message"]
    assert result.stderr.startswith("Error:")


def test_optimize_states_the_position_and_the_other_end():
    data = run_json("optimize", "--speed-kmh", "160", "--target", "above-bogie")
    assert data["x_m"] == pytest.approx(9.6, rel=1e-12)
    best = paper_vehicle().with_damping_ratios(secondary=data["optimal_damping_ratio"])
    ref = railride.rms(best, 160 / 3.6, [-9.6]).carbody[0]
    assert data["rms_at_minus_x_m_s2"] == pytest.approx(float(ref), rel=1e-9)
    table = invoke("optimize", "--speed-kmh", "160", "--target", "above-bogie")
    assert "optimised at x = 9.6 m" in table.stdout and "x = -9.6 m" in table.stdout


def test_quiet_prints_nothing_but_errors(tmp_path):
    quiet = invoke("rms", "--speed-kmh", "40", "--track", "ore-b176-low", "--quiet")
    assert quiet.exit_code == 0 and quiet.stdout == "" and quiet.stderr == ""
    loud = invoke("rms", "--speed-kmh", "40", "--track", "ore-b176-low")
    assert "warning: track 'ore-b176-low'" in loud.stderr and "RMS" in loud.stdout
    data = run_json("rms", "--speed-kmh", "40", "--track", "ore-b176-low", "-q")
    assert any("ore-b176-low" in w for w in data["warnings"])  # JSON still lists them
    bad = invoke("rms", "--speed-kmh", "-4", "--quiet")
    assert_refused(bad, "--speed-kmh", exit_code=1)
    out = tmp_path / "frf"
    files = invoke("frf", "--speed-kmh", "120", "--out", out, "-q")
    assert files.exit_code == 0 and files.stdout == ""
    assert sorted(p.name for p in out.iterdir()) == ["frf.csv", "frf.png"]


def _commands(group=None, prefix=""):
    """Every command below ``railride`` by its path (``track show``)."""
    import click

    from railride.cli import main

    group = main if group is None else group
    for name, cmd in sorted(group.commands.items()):
        if isinstance(cmd, click.Group):
            yield from _commands(cmd, f"{prefix}{name} ")
        else:
            yield f"{prefix}{name}", cmd


def test_force_only_where_there_is_a_work_limit():
    from railride.cli._common import WITHOUT_WORK_LIMIT

    paths = dict(_commands())
    assert WITHOUT_WORK_LIMIT <= set(paths), sorted(WITHOUT_WORK_LIMIT - set(paths))
    for path, cmd in paths.items():
        options = {o for p in cmd.params for o in getattr(p, "opts", [])}
        assert ("--force" in options) == (path not in WITHOUT_WORK_LIMIT), path
        assert {"--quiet", "--debug"} <= options, path  # these stay everywhere
    for path in ("schema", "app", "track show"):
        helped = invoke(*path.split(), "--help")
        assert helped.exit_code == 0 and "--force" not in helped.stdout, path
        assert "--quiet" in helped.stdout
        refused = invoke(*path.split(), "--force")
        assert_refused(refused, "No such option", "--force", exit_code=2)
    for path in ("rms", "sweep", "study flexible", "track generate"):
        helped = invoke(*path.split(), "--help")
        assert "--force" in helped.stdout, path
