"""The files one command writes: checked before the computation, written all together or not at all.

Every ``whirl`` command that writes files declares them first (``OutputFiles(targets, force=...)``): the output
place is checked at once, before anything is computed (a file where a directory should be, a directory that cannot
be created, an unwritable directory, an existing file without ``--force``), so a long run never dies at the end
with its results lost. The directories the command needs are created then, and removed again if the command writes
nothing. At the end the command stages each file's content (bytes, text, or a writer that fills a temporary path;
a streaming writer fills its :meth:`OutputFiles.temporary_path` while the command computes) and
:meth:`OutputFiles.commit` renames all of them into place; if any staging or renaming fails, every temporary
file is removed and no target is touched. One overwrite rule for every command: an existing target is replaced only
with ``--force``.
"""

from __future__ import annotations

import os
import secrets
from pathlib import Path
from typing import Callable, Mapping

from sim.errors import WhirlflutterError
from viz.output_file import PendingOutputFile


class OutputError(WhirlflutterError):
    """An output file cannot be written where the command was told to write it."""


class OutputFiles:
    """Reserve ``targets`` ({name: path}) for one command; see the module docstring.

    ``option`` names the command-line option the paths came from, for the messages (``--out``, ``--json`` ...).
    """

    def __init__(self, targets: Mapping[str, Path], *, force: bool, option: str = "--out") -> None:
        self.targets = {name: Path(path) for name, path in targets.items()}
        self.force = force
        self.option = option
        self._created: list[Path] = []
        self._pending: dict[str, PendingOutputFile] = {}
        self._committed = False
        try:
            self._check_and_prepare()
        except BaseException:
            self._remove_created_directories()
            raise

    def path(self, name: str) -> Path:
        return self.targets[name]

    def _check_and_prepare(self) -> None:
        existing = []
        for path in self.targets.values():
            if path.is_dir():
                raise OutputError(f"{self.option}: {path} is a directory; it must be free for a file of that name")
            if path.exists() or path.is_symlink():
                existing.append(str(path))
        if existing and not self.force:
            raise OutputError(f"{', '.join(existing)} already exist(s): pass --force to overwrite")
        for directory in sorted({path.parent for path in self.targets.values()}, key=lambda p: len(p.parts)):
            self._make_directory(directory)
            self._probe(directory)

    def _make_directory(self, directory: Path) -> None:
        missing = []
        for candidate in [directory, *directory.parents]:
            if candidate.exists() or candidate.is_symlink():
                if not candidate.is_dir():
                    raise OutputError(f"{self.option}: {candidate} exists and is not a directory, so {directory} "
                                      "cannot be created: choose another output place")
                break
            missing.append(candidate)
        for candidate in reversed(missing):
            try:
                candidate.mkdir()
            except OSError as error:
                raise OutputError(f"{self.option}: cannot create the directory {candidate} "
                                  f"({error.strerror or error}): choose a writable place") from None
            self._created.append(candidate)

    def _probe(self, directory: Path) -> None:
        probe = directory / f".whirl-probe-{os.getpid()}-{secrets.token_hex(4)}"
        try:
            descriptor = os.open(probe, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600)
            os.close(descriptor)
            probe.unlink()
        except OSError as error:
            raise OutputError(f"{self.option}: cannot write files in {directory} ({error.strerror or error}): "
                              "choose a writable place") from None

    def _pending_file(self, name: str) -> PendingOutputFile:
        if self._committed:
            raise RuntimeError("the outputs were already committed")
        if name not in self._pending:
            target = self.targets[name]
            self._pending[name] = PendingOutputFile(target, force=self.force, suffix=".partial" + target.suffix)
        return self._pending[name]

    def stage_bytes(self, name: str, content: bytes) -> None:
        self._pending_file(name).temporary.write_bytes(content)

    def stage_text(self, name: str, content: str) -> None:
        self._pending_file(name).temporary.write_text(content, encoding="utf-8")

    def temporary_path(self, name: str) -> Path:
        """The staged temporary path of ``name``, for a writer that streams into it while the command computes
        (the recordings of ``whirl simulate``); :meth:`commit` renames it into place with the others, and an
        abandoned command removes it."""
        return self._pending_file(name).temporary

    def stage_with(self, name: str, writer: Callable[[Path], object]) -> None:
        """Stage a file that ``writer(temporary_path)`` writes itself (recordings, numpy archives)."""
        writer(self._pending_file(name).temporary)

    def commit(self) -> list[Path]:
        """Rename every staged file into place (only staged names; all of them, or none on failure); directories
        created for targets that were not staged are removed again."""
        written: list[Path] = []
        try:
            for pending in self._pending.values():
                written.append(pending.commit())
        except BaseException:
            for path in written:  # no mixed set: the files of this run that were already renamed go too
                path.unlink(missing_ok=True)
            self.abandon()
            raise
        self._committed = True
        self._remove_created_directories()  # those left empty: a partial result need not fill every directory
        return written

    def abandon(self) -> None:
        """Remove every temporary file, and the directories created for the outputs if nothing was written."""
        for pending in self._pending.values():
            pending.discard()
        self._pending.clear()
        if not self._committed:
            self._remove_created_directories()

    def _remove_created_directories(self) -> None:
        for directory in reversed(self._created):
            try:
                directory.rmdir()
            except OSError:
                pass
        self._created.clear()

    def __enter__(self) -> OutputFiles:
        return self

    def __exit__(self, exc_type, exc, traceback) -> bool:
        if exc_type is not None or not self._committed:
            self.abandon()
        return False
