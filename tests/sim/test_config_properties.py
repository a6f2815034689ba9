"""Property-based tests (hypothesis) of the configuration loader and of the command line on mutated configurations:
whatever a user file holds, the loader either returns parameters or raises ConfigError naming a key or the file,
and the command line answers with exit code 0 or 2 and one error line, never a traceback.

Mutations start from valid files (a table and key of the baseline) and replace a value by another type, a unit
string of another dimension, a non-finite or negative number, a list, a table; or rename a key or table.
"""

import math
import tempfile
import tomllib
from importlib import resources
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sim.config import load_config
from sim.errors import ConfigError
from viz.cli import main

BASELINE = tomllib.loads((resources.files("sim") / "data" / "xv15-two-blade.toml").read_text(encoding="utf-8"))
TABLES = sorted(k for k, v in BASELINE.items() if isinstance(v, dict))
KEYS = [(table, key) for table in TABLES for key in sorted(BASELINE[table])]

values = st.one_of(
    st.integers(-10**6, 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(),
    st.text(max_size=12),
    st.sampled_from(["12 ft", "-3 m", "0 slug", "5 rad/s", "1e9 lb*ft^2", "nan ft", "inf m", "3 parsec", "ft",
                     "0.5 slug*ft^2/ft", "2 deg", "", "momentum", "teetering", "hingeless", "none"]),
    st.lists(st.floats(-100, 100), max_size=4),
    st.dictionaries(st.sampled_from(["a", "b"]), st.integers(), max_size=2),
)


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return "{ " + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items()) + " }"


@st.composite
def mutated_files(draw) -> str:
    edits = draw(st.lists(st.tuples(st.sampled_from(KEYS), values, st.sampled_from(["set", "rename", "table"])),
                          min_size=1, max_size=3))
    tables: dict[str, list[str]] = {}
    for (table, key), value, how in edits:
        if how == "rename":
            key = key + draw(st.sampled_from(["x", "_", "2"]))
        if how == "table":
            table = table + "s"
        tables.setdefault(table, []).append(f"{key} = {_toml_value(value)}")
    header = draw(st.sampled_from(["", 'unit_system = "SI"\n', 'unit_system = "imperial"\n', 'base = "other"\n']))
    return header + "".join(f"[{table}]\n" + "\n".join(dict.fromkeys(lines)) + "\n" for table, lines in tables.items())


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=mutated_files())
def test_the_loader_accepts_or_names_what_is_wrong(text, tmp_path):
    path = tmp_path / "mutated.toml"
    path.write_text(text, encoding="utf-8")
    try:
        load_config(path)
    except ConfigError as error:
        message = str(error)
        assert str(path) in message or "<embedded" in message, message
        assert "\n" not in message.strip()


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=mutated_files())
def test_the_command_line_never_shows_a_traceback(text, tmp_path, capsys):
    path = tmp_path / "mutated.toml"
    path.write_text(text, encoding="utf-8")
    out = Path(tempfile.mkdtemp(dir=tmp_path)) / "out"  # tmp_path is shared by the examples
    code = main(["sweep", "--config", str(path), "--inflow", "0.3", "--out", str(out)])
    captured = capsys.readouterr()
    assert code in (0, 2), captured.err
    if code == 2:
        assert len(captured.err.strip().splitlines()) == 1 and captured.err.startswith("whirl: error: ")
        assert not out.exists()


@settings(max_examples=200, deadline=None)
@given(data=st.binary(max_size=64))
def test_arbitrary_bytes_load_or_are_a_config_error(data, tmp_path_factory):
    """Any other exception (UnicodeDecodeError, ValueError ...) fails the test."""
    path = tmp_path_factory.mktemp("bytes") / "random.toml"
    path.write_bytes(data)
    try:
        load_config(path)
    except ConfigError as error:
        assert str(path) in str(error)
