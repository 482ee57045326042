"""The vehicle file and :class:`railride.Vehicle`: loading, damping ratios, refused input.

Damping ratios follow eq. (15) of Dumitriu: zeta_b = 4 c1 / (2 sqrt(4 k1 m_b)) =
c1 / sqrt(k1 m_b) and zeta_c = c2 / sqrt(k2 m_c).
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import pytest

from railride import InputError, Vehicle, load_vehicle, paper_vehicle, vehicle_from_mapping

REPO = Path(__file__).resolve().parents[1]
EXAMPLE = REPO / "examples" / "paper_vehicle.toml"

FIELD_RTOL = 1e-12  # parameters read from the file vs paper_vehicle(): rounding only
RATIO_RTOL = 1e-12  # damping ratio -> damping -> damping ratio

# The paper's numerical application (SI).
M_C, I_C, M_B, I_B = 30000.0, 7.0, 2600.0, 0.9
K1, K2 = 1.0e6, 4.0e5
WHEELBASE, BOGIE_DISTANCE = 2.6, 19.2


def example_text() -> str:
    return EXAMPLE.read_text(encoding="utf-8")


def assert_same_vehicle(a: Vehicle, b: Vehicle, rtol: float = FIELD_RTOL) -> None:
    for f in dataclasses.fields(Vehicle):
        va, vb = getattr(a, f.name), getattr(b, f.name)
        if isinstance(va, str) or va is None or vb is None:
            assert va == vb, f.name
        elif not isinstance(va, (int, float)):  # nested parameter objects
            assert va == vb, f.name
        else:
            assert math.isclose(va, vb, rel_tol=rtol, abs_tol=0.0), (f.name, va, vb)


# -- the example file is the paper's vehicle -------------------------------------------


def test_example_file_equals_paper_vehicle():
    assert_same_vehicle(load_vehicle(EXAMPLE), paper_vehicle())


def test_paper_vehicle_has_the_papers_parameters():
    v = paper_vehicle()
    expected = {
        "carbody_mass": M_C,
        "carbody_radius_of_gyration": I_C,
        "bogie_mass": M_B,
        "bogie_radius_of_gyration": I_B,
        "wheelbase": WHEELBASE,
        "bogie_distance": BOGIE_DISTANCE,
        "primary_stiffness": K1,
        "secondary_stiffness": K2,
    }
    for name, value in expected.items():
        assert math.isclose(getattr(v, name), value, rel_tol=FIELD_RTOL), name
    assert math.isclose(v.primary_damping_ratio, 0.30, rel_tol=RATIO_RTOL)
    assert math.isclose(v.secondary_damping_ratio, 0.10, rel_tol=RATIO_RTOL)
    assert math.isclose(v.a1, 1.3, rel_tol=FIELD_RTOL)
    assert math.isclose(v.a2, 9.6, rel_tol=FIELD_RTOL)
    assert math.isclose(v.carbody_pitch_inertia, M_C * I_C**2, rel_tol=FIELD_RTOL)
    assert math.isclose(v.bogie_pitch_inertia, M_B * I_B**2, rel_tol=FIELD_RTOL)


def test_load_vehicle_accepts_str_path():
    assert_same_vehicle(load_vehicle(str(EXAMPLE)), paper_vehicle())


# -- damping_ratio and damping_ns_per_m ----------------------------------------------


def test_damping_ratio_and_damping_ns_per_m_give_the_same_vehicle(write_vehicle):
    zeta_b, zeta_c = 0.30, 0.10
    c1 = zeta_b * math.sqrt(K1 * M_B)  # eq. (15)
    c2 = zeta_c * math.sqrt(K2 * M_C)
    text = re.sub(r"^damping_ratio = 0\.30.*$", f"damping_ns_per_m = {c1!r}", example_text(),
                  flags=re.MULTILINE)
    text = re.sub(r"^damping_ratio = 0\.10.*$", f"damping_ns_per_m = {c2!r}", text,
                  flags=re.MULTILINE)
    assert re.search(r"^damping_ratio", text, flags=re.MULTILINE) is None
    by_ns = load_vehicle(write_vehicle(text))
    by_ratio = load_vehicle(EXAMPLE)
    assert_same_vehicle(by_ns, by_ratio)
    assert math.isclose(by_ns.primary_damping, c1, rel_tol=FIELD_RTOL)
    assert math.isclose(by_ns.secondary_damping, c2, rel_tol=FIELD_RTOL)
    assert math.isclose(by_ns.primary_damping_ratio, zeta_b, rel_tol=RATIO_RTOL)
    assert math.isclose(by_ns.secondary_damping_ratio, zeta_c, rel_tol=RATIO_RTOL)


def test_damping_ratio_uses_eq15():
    # eq. (15) written out with the paper's factors 4 and 2
    v = dataclasses.replace(paper_vehicle(), primary_damping=12345.0, secondary_damping=6789.0)
    zeta_b = 4 * 12345.0 / (2 * math.sqrt(4 * K1 * M_B))
    zeta_c = 4 * 6789.0 / (2 * math.sqrt(4 * K2 * M_C))
    assert math.isclose(v.primary_damping_ratio, zeta_b, rel_tol=RATIO_RTOL)
    assert math.isclose(v.secondary_damping_ratio, zeta_c, rel_tol=RATIO_RTOL)


def test_figure4_damping_constants_are_the_paper_ratios():
    # Fig. 4: c1 = 15.3 kN s/m, c2 = 11 kN s/m, i.e. zeta_b = 0.300, zeta_c = 0.100
    v = dataclasses.replace(paper_vehicle(), primary_damping=15.3e3, secondary_damping=11.0e3)
    assert round(v.primary_damping_ratio, 3) == 0.300
    assert round(v.secondary_damping_ratio, 3) == 0.100
    # and the other way: the paper vehicle's damping rounds to the printed constants
    p = paper_vehicle()
    assert round(p.primary_damping / 1e3, 1) == 15.3
    assert round(p.secondary_damping / 1e3) == 11


@pytest.mark.parametrize(("zeta_b", "zeta_c"), [(0.0, 0.0), (0.365, 0.165), (1.2, 0.5)])
def test_with_damping_ratios_round_trip(zeta_b, zeta_c):
    base = paper_vehicle()
    v = base.with_damping_ratios(primary=zeta_b, secondary=zeta_c)
    assert math.isclose(v.primary_damping_ratio, zeta_b, rel_tol=RATIO_RTOL, abs_tol=1e-15)
    assert math.isclose(v.secondary_damping_ratio, zeta_c, rel_tol=RATIO_RTOL, abs_tol=1e-15)
    assert math.isclose(
        v.primary_damping, zeta_b * math.sqrt(K1 * M_B), rel_tol=RATIO_RTOL, abs_tol=1e-9
    )
    assert math.isclose(
        v.secondary_damping, zeta_c * math.sqrt(K2 * M_C), rel_tol=RATIO_RTOL, abs_tol=1e-9
    )
    # everything else unchanged
    for f in dataclasses.fields(Vehicle):
        if f.name not in ("primary_damping", "secondary_damping"):
            assert getattr(v, f.name) == getattr(base, f.name), f.name


def test_with_damping_ratios_none_keeps_the_damping():
    base = paper_vehicle().with_damping_ratios(primary=0.2, secondary=0.3)
    only_primary = base.with_damping_ratios(primary=0.4)
    assert only_primary.secondary_damping == base.secondary_damping
    assert math.isclose(only_primary.primary_damping_ratio, 0.4, rel_tol=RATIO_RTOL)
    only_secondary = base.with_damping_ratios(secondary=0.05)
    assert only_secondary.primary_damping == base.primary_damping
    assert math.isclose(only_secondary.secondary_damping_ratio, 0.05, rel_tol=RATIO_RTOL)
    assert base.with_damping_ratios() == base


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf, "0.3"])
@pytest.mark.parametrize("which", ["primary", "secondary"])
def test_with_damping_ratios_refuses_bad_ratio(which, bad):
    with pytest.raises(InputError) as info:
        paper_vehicle().with_damping_ratios(**{which: bad})
    assert info.value.problems[0][0] == f"zeta_{which}"
    assert repr(bad) in str(info.value)


def test_to_dict_round_trip():
    v = paper_vehicle().with_damping_ratios(primary=0.27, secondary=0.19)
    assert_same_vehicle(vehicle_from_mapping(v.to_dict()), v)


# -- refused input ---------------------------------------------------------------------


def test_bad_vehicle_file_is_refused(bad_vehicle):
    path, case = bad_vehicle
    with pytest.raises(InputError) as info:
        load_vehicle(path)
    message = str(info.value)
    assert case.path in message, message
    assert case.value in message, message
    assert str(path) in message, message  # the source file is named


def test_bad_value_reported_with_dotted_path(bad_vehicle):
    path, case = bad_vehicle
    with pytest.raises(InputError) as info:
        load_vehicle(path)
    fields = [f for f, _ in info.value.problems]
    if case.id == "broken_toml":
        assert fields == ["(file)"]
    elif case.id.startswith("wheelbase"):
        # 19.2 m and 25.5 m are also above the plausible wheelbase, 10 m: refused first
        assert fields == ["geometry.wheelbase_m"]
        assert "at most 10 m" in info.value.problems[0][1]
    else:
        assert fields == [case.path]


def test_wheelbase_not_shorter_than_bogie_distance_reported_on_geometry(write_vehicle):
    # both in their plausible ranges, but the bogies would overlap: a check across two
    # keys, reported on their section and naming both keys
    text = example_text().replace("bogie_distance_m = 19.2", "bogie_distance_m = 2.5")
    with pytest.raises(InputError) as info:
        load_vehicle(write_vehicle(text))
    assert [f for f, _ in info.value.problems] == ["geometry"]
    message = info.value.problems[0][1]
    assert "bogie_distance_m (2.5)" in message and "wheelbase_m (2.6)" in message


def test_all_problems_reported_at_once(write_vehicle):
    text = example_text()
    text = text.replace("mass_kg = 30000.0", "mass_kg = -1.0")
    text = text.replace("mass_kg = 2600.0", 'mass_kg = "heavy"')
    text = text.replace("wheelbase_m = 2.6 ", "wheelbase_m = 2.6\nlength_m = 26.0 ")
    text = text.replace("radius_of_gyration_m = 0.9", "radius_of_gyration_m = nan")
    text = re.sub(r"^(damping_ratio = 0\.10.*\n)", r"\1damping_ns_per_m = 1.0\n", text,
                  flags=re.MULTILINE)
    with pytest.raises(InputError) as info:
        load_vehicle(write_vehicle(text))
    fields = {f for f, _ in info.value.problems}
    assert fields == {
        "carbody.mass_kg",
        "bogie.mass_kg",
        "geometry.length_m",
        "bogie.radius_of_gyration_m",
        "secondary",
    }
    message = str(info.value)
    for value in ("-1.0", "'heavy'", "26.0", "nan"):
        assert value in message, value


def test_missing_file_is_refused(tmp_path):
    missing = tmp_path / "no_such_vehicle.toml"
    with pytest.raises(InputError) as info:
        load_vehicle(missing)
    assert info.value.problems[0][0] == "vehicle"
    assert "not found" in str(info.value)
    assert str(missing) in str(info.value)


def test_directory_is_refused(tmp_path):
    with pytest.raises(InputError) as info:
        load_vehicle(tmp_path)
    assert info.value.problems[0][0] == "vehicle"
    assert "directory" in str(info.value)
    assert str(tmp_path) in str(info.value)


def test_non_utf8_file_is_refused(tmp_path):
    p = tmp_path / "latin1.toml"
    p.write_bytes(example_text().replace("Passenger", "Voiture \xe9").encode("latin-1"))
    with pytest.raises(InputError) as info:
        load_vehicle(p)
    assert "UTF-8" in str(info.value)


def test_input_error_is_a_value_error():
    with pytest.raises(ValueError, match="carbody_mass"):
        dataclasses.replace(paper_vehicle(), carbody_mass=-1.0)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("carbody_mass", 0.0),
        ("bogie_mass", -5.0),
        ("primary_stiffness", math.nan),
        ("secondary_stiffness", math.inf),
        ("primary_damping", -1.0),
        ("bogie_radius_of_gyration", "0.9"),
    ],
)
def test_vehicle_dataclass_refuses_bad_field(field, value):
    with pytest.raises(InputError) as info:
        dataclasses.replace(paper_vehicle(), **{field: value})
    assert info.value.problems[0][0] == field
    assert repr(value) in str(info.value)


def test_vehicle_dataclass_accepts_zero_damping():
    v = dataclasses.replace(paper_vehicle(), primary_damping=0.0, secondary_damping=0.0)
    assert v.primary_damping_ratio == 0.0
    assert v.secondary_damping_ratio == 0.0


def test_vehicle_dataclass_refuses_wheelbase_not_shorter():
    with pytest.raises(InputError) as info:
        dataclasses.replace(paper_vehicle(), wheelbase=19.2)
    assert info.value.problems[0][0] == "wheelbase"
    assert "19.2" in str(info.value)


def test_numeric_string_for_number_is_refused(write_vehicle):
    text = example_text().replace("mass_kg = 30000.0", 'mass_kg = "30000"')
    with pytest.raises(InputError) as info:
        load_vehicle(write_vehicle(text))
    assert [f for f, _ in info.value.problems] == ["carbody.mass_kg"]


def test_boolean_for_number_is_refused(write_vehicle):
    text = example_text().replace("radius_of_gyration_m = 7.0", "radius_of_gyration_m = true")
    with pytest.raises(InputError) as info:
        load_vehicle(write_vehicle(text))
    assert [f for f, _ in info.value.problems] == ["carbody.radius_of_gyration_m"]


def test_paper_vehicle_does_not_load_the_file_schema() -> None:
    """Building and using a vehicle in Python loads pydantic only when a file is read."""
    import subprocess
    import sys

    code = (
        "import sys, railride\n"
        "r = railride.rms(railride.paper_vehicle(), 120 / 3.6, [0.0])\n"
        "print('pydantic' in sys.modules, 'railride.vehicle._file' in sys.modules)\n"
        "railride.vehicle_from_mapping(railride.paper_vehicle().to_dict())\n"
        "print('pydantic' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False", "False", "True"]
