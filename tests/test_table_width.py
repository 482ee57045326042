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


def test_table_too_wide_by_its_names_wraps_the_names_only(tmp_path) -> None:
    # the reproduction table is wider than 100 columns by its first column, the
    # quantities: one table, the quantities wrapped at spaces, every number whole
    result = invoke("paper", "--no-figures", "--no-band-study", "--out", str(tmp_path))
    assert result.exit_code == 0, result.output
    out = result.stdout
    lines = [ln for ln in out.splitlines() if BOX.search(ln)]
    assert max(len(ln) for ln in lines) <= TABLE_WIDTH
    assert "quantity:" not in out  # not one table per row
    heads = [j for j, ln in enumerate(lines) if "quantity" in ln and "railride" in ln]
    assert len(heads) == 1, out
    end = next(j for j, ln in enumerate(lines) if j > heads[0] and ln.startswith("└"))
    lines = lines[heads[0] + 2:end]  # the rows, under the header's rule
    from railride.reproduction import _reproduce

    rep, _ = _reproduce(comfort=False)
    # each row's cells, whole, on the row's first line; its name's words in order
    body = "\n".join(lines)
    cells = [[c.strip() for c in ln[1:-1].split("│")] for ln in lines]
    firsts = [c for c in cells if c[1]]
    assert len(firsts) == len(rep.rows) == 26
    for r, c in zip(rep.rows, firsts, strict=True):
        assert c[1:] == [r.published_text, r.computed_text, r.difference_text, r.verdict]
    names = " ".join(" ".join(c[0] for c in cells).split())
    assert names == " ".join(r.quantity for r in rep.rows), body
