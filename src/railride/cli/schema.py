"""``railride schema``: the JSON Schemas of the vehicle file and of every ``--json`` output."""

from __future__ import annotations

import json
from pathlib import Path

import click

from ..errors import InputError
from ._common import _console, _make_out, _quiet, main

#: The schemas that are not a command's output.
_OTHERS = ("vehicle", "error")


def _names() -> list[str]:
    from .schemas import OUTPUTS

    return [*_OTHERS, *OUTPUTS]


@main.command()
@click.argument("name", nargs=-1)
@click.option("--list", "list_names", is_flag=True, help="List the names, one a line.")
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Write the schema to this file instead of printing it.")
def schema(name: tuple[str, ...], list_names: bool, out: Path | None) -> None:
    """The JSON Schema (draft 2020-12) of NAME: 'vehicle' (the vehicle TOML file), a
    command's --json output (its name: 'rms', 'track show', 'study flexible', ...) or
    'error' (the object printed under --json when a command fails); see docs/json.md."""
    names = _names()
    wanted = " ".join(name)
    if list_names:
        if wanted or out is not None:
            raise InputError([("--list", "takes neither NAME nor --out, got "
                                         + (repr(wanted) if wanted else "--out"))])
        click.echo("\n".join(names))
        return
    if wanted not in names:
        got = f"got {wanted!r}" if wanted else "got none"
        raise InputError([("NAME", f"must be one of {', '.join(names)}; {got}")])
    from .schemas import output_schema, vehicle_schema

    body = vehicle_schema() if wanted == "vehicle" else output_schema(wanted)
    text = json.dumps(body, indent=2) + "\n"
    if out is None:
        click.echo(text, nl=False)
        return
    from ..io import write_text_atomic

    _make_out(out.parent)
    write_text_atomic(out, text)
    if not _quiet():
        _console().print(f"wrote {out}", soft_wrap=True, markup=False)
