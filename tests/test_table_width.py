"""Tables fit 100 columns (railride.cli._common.TABLE_WIDTH) when the output is not a
terminal: a table that would be wider is printed one row at a time, and keeps every cell."""

from __future__ import annotations

import re

import pytest

from cli_helpers import invoke
from railride.cli._common import TABLE_WIDTH

BOX = re.compile("[\u2500-\u257f]")  # rich's box-drawing characters

COMMANDS = [
    ["rms", "--speed-kmh", "120", "--x", "0", "--x", "9.6", "--bogie-pitch"],
    ["comfort", "--speed-kmh", "200", "--track", "fra-4", "--x", "0", "--x", "9.6", "--x",
     "-9.6"],
    ["modes"],
    ["track", "list"],
    ["optimize", "--speed-kmh", "160", "--target", "centre"],
]


@pytest.mark.parametrize("args", COMMANDS, ids=lambda a: " ".join(a[:2]))
def test_table_lines_fit(args: list[str]) -> None:
    result = invoke(*args)
    assert result.exit_code == 0, result.output
    table_lines = [ln for ln in result.stdout.splitlines() if BOX.search(ln)]
    assert table_lines, result.stdout
    widest = max(len(ln) for ln in table_lines)
    assert widest <= TABLE_WIDTH, (widest, result.stdout)


def test_wide_table_is_printed_by_row_with_every_cell() -> None:
    result = invoke(*COMMANDS[1])
    out = result.stdout
    # one small table per position, each with every column of the wide table
    for x in ("0", "9.6", "-9.6"):
        assert f"x [m]: {x}" in out
    for label in ("a_wb [m/s^2]", "a_wk [m/s^2]", "Sperling Wz", "EN 12299 N (6 a_wb)",
                  "EN 12299 N (Gaussian P95)"):
        assert out.count(label) == 3, label
