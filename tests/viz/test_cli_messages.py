"""Bad input gets one line that names what is wrong and says what to do, exit code 2, and nothing written; no
traceback reaches the user, and no message advises a command that does not exist."""

import re

import pytest

from viz.cli import build_parser, main


def _main(capsys, *arguments):
    code = main([str(a) for a in arguments])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _error(capsys, *arguments) -> str:
    code, _, stderr = _main(capsys, *arguments)
    assert code == 2, stderr
    assert len(stderr.splitlines()) == 1 and stderr.startswith("whirl: error: ") and "Traceback" not in stderr, stderr
    return stderr


def _config(tmp_path, text, name="user.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_a_binary_or_non_utf8_config_is_a_config_error(tmp_path, capsys):
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe")
    assert "not a TOML configuration" in _error(capsys, "sweep", "--config", binary, "--out", tmp_path / "o")
    latin = tmp_path / "latin.toml"
    latin.write_bytes('[wing]\n# Fl\xfcgel\ntorsion_stiffness_factor = 0.8\n'.encode("latin-1"))
    assert "UTF-8" in _error(capsys, "sweep", "--config", latin, "--out", tmp_path / "o")
    assert not (tmp_path / "o").exists()


def test_an_empty_config_is_refused(tmp_path, capsys):
    message = _error(capsys, "sweep", "--config", _config(tmp_path, "# nothing\n"), "--out", tmp_path / "o")
    assert "sets no parameter" in message and "user.toml" in message


def test_consistency_errors_blame_the_users_file(tmp_path, capsys):
    three = _config(tmp_path, "[rotor]\nblade_count = 3\n")
    message = _error(capsys, "sweep", "--config", three, "--out", tmp_path / "o")
    assert message.startswith(f"whirl: error: {three}") and "hingeless" in message
    radius = _config(tmp_path, '[rotor]\nradius = "13 ft"\n', "radius.toml")
    message = _error(capsys, "sweep", "--config", radius, "--out", tmp_path / "o")
    assert message.startswith(f"whirl: error: {radius}") and "rotor.radius" in message and "tip_speed" in message


def test_a_non_physical_value_is_shown_in_the_users_units(tmp_path, capsys):
    path = _config(tmp_path, '[wing]\nbeam_bending_stiffness = "-3.13e7 lb*ft^2"\n')
    message = _error(capsys, "sweep", "--config", path, "--out", tmp_path / "o")
    assert "'-3.13e7 lb*ft^2'" in message and "positive" in message and "-1.29" not in message


def test_a_damaged_rrd_gives_one_line_without_a_traceback(tmp_path, capsys):
    from pathlib import Path

    shipped = Path(__file__).resolve().parents[2] / "recordings" / "rigid-flutter-onset.rrd"
    damaged = tmp_path / "damaged.rrd"
    damaged.write_bytes(shipped.read_bytes()[:3000])
    message = _error(capsys, "identify", damaged)
    assert "is not a readable whirlflutter .rrd recording" in message and "Traceback" not in message
    _assert_advised_commands_exist(message)


def test_a_damaged_mcap_advises_a_command_that_exists(tmp_path, capsys):
    from pathlib import Path

    shipped = Path(__file__).resolve().parents[2] / "recordings" / "rigid-flutter-onset.mcap"
    damaged = tmp_path / "damaged.mcap"
    data = bytearray(shipped.read_bytes())
    data[len(data) // 2] ^= 0xFF
    damaged.write_bytes(bytes(data))
    _assert_advised_commands_exist(_error(capsys, "identify", damaged))


def _assert_advised_commands_exist(message: str) -> None:
    commands = set(build_parser()._subparsers._group_actions[0].choices)
    advised = re.findall(r"whirl ([a-z]+)", message)
    assert advised and set(advised) <= commands, advised


@pytest.mark.parametrize("arguments, words", [
    (["study", "--parameter", "wing.torsion_stiffness_factor", "--values", "1:0:1"], ["--values", "start:stop:step"]),
    (["study", "--parameter", "wing.torsion_stiffness_factor", "--values", "1,1"], ["--values", "more than once"]),
    (["study", "--parameter", "pylon.mast_height", "--values", "4,5"], ["pylon.mast_height", "--unit"]),
    (["study", "--parameter", "wing.torsion_stiffness_factor", "--values", "1", "--unit", "ft"], ["pure number"]),
    (["study", "--parameter", "wing.gj", "--values", "1"], ["wing.gj", "unknown key"]),
    (["sweep", "--inflow", "1.2,1.1"], ["--inflow", "ascending"]),
    (["sweep", "--inflow", "0,1"], ["--inflow", "positive"]),
    (["sweep", "--inflow", "1.2", "--wing-elements", "0"], ["--wing-elements 0", "at least one element"]),
    (["simulate", "--inflow", "1.2", "--wing-elements", "-1"], ["--wing-elements -1", "at least one element"]),
    (["simulate", "--inflow", "1.0", "--revs", "5", "--change", "6:wing.torsion_stiffness_factor=0.8"],
     ["--change", "revolution 6", "--revs 5"]),
    (["simulate", "--inflow", "1.0", "--change", "x:wing.torsion_stiffness_factor=0.8"], ["--change", "REV"]),
    (["identify", "nothing.mcap", "--method", "control-era"], ["control-era needs --order"]),
    (["reproduce", "--configurations", "baseline,paper"], ["--configurations", "'paper'", "control-system"]),
    (["reproduce", "--configurations", "baseline,baseline"], ["--configurations", "distinct"]),
])
def test_argument_errors_name_the_option(arguments, words, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    message = _error(capsys, *arguments, *([] if arguments[0] == "identify" else ["--out", tmp_path / "o"]))
    for word in words:
        assert word in message, message
    assert not (tmp_path / "o").exists()


def test_study_values_may_be_zero_or_negative_and_dimensional_keys_take_units(tmp_path, capsys):
    """The precone study includes 0 deg (and negative precone); a dimensional key takes its values in --unit: the
    mast height at 4.28 ft is the baseline (Table 1), so its critical inflow ratios equal the baseline study's."""
    code, _, stderr = _main(capsys, "study", "--parameter", "rotor.precone_deg", "--values=-1,0",
                            "--inflow", "1.2:1.3:0.05", "--out", tmp_path / "precone")
    assert code == 0, stderr
    assert "study: 2/2 (rotor.precone_deg = 0," in stderr and "lambda" not in stderr
    import json

    precone = json.loads((tmp_path / "precone" / "study.json").read_text())
    assert precone["values"] == [-1.0, 0.0]
    code, _, stderr = _main(capsys, "study", "--parameter", "pylon.mast_height", "--values", "4.28", "--unit", "ft",
                            "--inflow", "1.2:1.3:0.05", "--out", tmp_path / "mast")
    assert code == 0, stderr
    mast = json.loads((tmp_path / "mast" / "study.json").read_text())
    assert mast["unit"] == "ft"
    assert (mast["models"]["rigid"]["critical_inflow_ratio"]["t"][0]
            == precone["models"]["rigid"]["critical_inflow_ratio"]["t"][1])


def test_view_without_a_display_says_what_to_do(tmp_path, capsys, monkeypatch):
    from pathlib import Path

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    shipped = Path(__file__).resolve().parents[2] / "recordings" / "rigid-flutter-onset.rrd"
    message = _error(capsys, "view", shipped)
    assert "no display" in message and "--screenshot" in message
    _assert_advised_commands_exist(message)
