"""Edits of a morphology folder's tables and what the loader says about them: the helpers the
morphology tests share (a copy of the human, a one-cell edit, a dropped row, the one problem an
edit must cause and where it is reported)."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from pipeline.morphology import MorphologyError, load_morphology

HUMAN = Path(__file__).resolve().parents[1] / "morphologies" / "human"


def copy_human(tmp_path: Path) -> Path:
    folder = tmp_path / "broken"
    shutil.copytree(HUMAN, folder)
    return folder


def replace_in(folder: Path, filename: str, old: str, new: str) -> None:
    """Edit one cell: replace the first occurrence of ``old`` (which must exist) by ``new``."""
    path = folder / filename
    text = path.read_text(encoding="utf-8")
    assert old in text, f"{old!r} not in {filename}"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")


def drop_rows(folder: Path, filename: str, first_cell: str) -> None:
    path = folder / filename
    lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
    kept = [line for line in lines if line.split(",", 1)[0] != first_cell]
    assert len(kept) < len(lines), f"no row {first_cell!r} in {filename}"
    path.write_text("".join(kept), encoding="utf-8")


def problems_of(folder: Path) -> list[str]:
    with pytest.raises(MorphologyError) as info:
        load_morphology(folder)
    return info.value.problems


def only_problem(folder: Path) -> str:
    """The single problem a one-cell edit must cause (no cascade of follow-on errors)."""
    problems = problems_of(folder)
    assert len(problems) == 1, "\n".join(problems)
    return problems[0]


def where(folder: Path, filename: str, row: int, column: str) -> str:
    return f"{folder / filename}:{row}:{column}: "
