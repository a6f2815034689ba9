"""The first compilation of a residual on a machine (tracing its source: seconds to a minute) is announced as a note
on a terminal, once: a second compiled residual of the same function and shapes loads the traced form from disk and
says nothing; a pipe or a log file gets no note."""

from __future__ import annotations

import io
from typing import NamedTuple

import numpy as np

from sim.system.compiled_residual import CompiledResidual, PackedData
from viz.cli.console import compile_notes


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


class _OscillatorData(NamedTuple):
    stiffness: np.ndarray


def oscillator_residual(structure, data, t, q, qd, qdd):
    """R = q'' + k q: a unit-mass spring, the smallest residual of the compiled form."""
    return qdd + data.stiffness * q


def _evaluate_once():
    compiled = CompiledResidual(oscillator_residual, ("oscillator",), batch_sizes=(1,))
    packed = PackedData(_OscillatorData(np.array([4.0])))
    state = np.array([[0.5]])
    return compiled, compiled.evaluate(packed, np.zeros(1), state, np.zeros((1, 1)), np.array([[1.0]]))


def test_a_first_compilation_is_announced_once_on_a_terminal(tmp_path, monkeypatch):
    monkeypatch.setenv("WHIRLFLUTTER_JAX_CACHE", str(tmp_path / "cache"))
    terminal = _Terminal()
    with compile_notes(terminal):
        first, value = _evaluate_once()
        second, again = _evaluate_once()
    assert value[0, 0] == again[0, 0] == 1.0 + 4.0 * 0.5
    assert (first.traced, second.traced) == (1, 0)
    notes = terminal.getvalue().splitlines()
    assert notes == [f"whirl: note: compiling the oscillator residual for batches of 1: once per machine and code "
                     f"version, kept in {tmp_path / 'cache'}"], notes


def test_a_pipe_gets_no_compile_note(tmp_path, monkeypatch):
    monkeypatch.setenv("WHIRLFLUTTER_JAX_CACHE", str(tmp_path / "cache"))
    pipe = io.StringIO()
    with compile_notes(pipe):
        compiled, _ = _evaluate_once()
    assert compiled.traced == 1 and pipe.getvalue() == ""
