"""Under --json every failure is a JSON object on stdout, click's usage errors included;
the commands of the ``track`` and ``study`` groups take the common options."""

from __future__ import annotations

import json

import pytest

from cli_helpers import invoke

jsonschema = pytest.importorskip("jsonschema")


def _error_schema() -> dict:
    result = invoke("schema", "error")
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


@pytest.mark.parametrize("args, needle", [
    (["rms", "--speed-kmh", "abc", "--json"], "'abc' is not a valid float"),
    (["track", "show", "--bogus", "--json"], "--bogus"),
    (["optimize", "--json"], "Missing option '--speed-kmh'"),
])
def test_usage_error_is_json(args: list[str], needle: str) -> None:
    result = invoke(*args)
    assert result.exit_code == 2
    data = json.loads(result.stdout)
    jsonschema.Draft202012Validator(_error_schema()).validate(data)
    assert needle in data["error"]["message"]
    assert data["error"]["exit_code"] == 2


def test_usage_error_without_json_prints_no_json() -> None:
    result = invoke("rms", "--speed-kmh", "abc")
    assert result.exit_code == 2
    assert result.stdout == ""
    assert "is not a valid float" in result.stderr


@pytest.mark.parametrize("args", [["track", "list"], ["track", "show", "dumitriu"]])
def test_group_commands_take_quiet(args: list[str]) -> None:
    loud, quiet = invoke(*args), invoke(*args, "--quiet")
    assert loud.exit_code == 0 and quiet.exit_code == 0, quiet.output
    assert loud.stdout.strip() != ""
    assert quiet.stdout.strip() == ""
