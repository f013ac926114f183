"""Atomic file writes: a reader (or a job killed half-way) sees the old file or the new one,
never a part of one.

Each write goes to a temporary file in the target's own folder (same file system), is flushed
to disk, then renamed over the target; the folder is synced so the rename survives a crash.
"""
from __future__ import annotations

import contextlib
import hashlib
import json
import os
from pathlib import Path


def _sync_folder(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_path(path: str | Path):
    """``with atomic_path(target) as tmp: write(tmp)``: for writers that take a file name
    (``DataFrame.to_csv``, ``Figure.savefig``). ``tmp`` keeps the target's suffix (writers that
    pick a format by it still do); it is renamed over ``target`` if the block succeeds and
    removed if it fails."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp-{os.getpid()}{path.suffix}")
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    _sync_folder(path.parent)


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (folders made as needed)."""
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(data)


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_json(path: str | Path, data, indent: int = 2) -> None:
    """Write ``data`` as indented JSON (numpy scalars as floats, non-ASCII kept) plus a newline."""
    atomic_write_text(path, json.dumps(data, indent=indent, default=float, ensure_ascii=False) + "\n")


def hash_folder(folder: str | Path) -> str:
    """SHA-256 of a morphology folder's body: its top-level tables and metadata (sorted names
    and bytes). Subfolders (e.g. ``genomes/``, where searches ship their results) and hidden
    files are left out, so shipping a genome does not invalidate every checkpoint."""
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"{folder}: expected a morphology folder, found none")
    digest = hashlib.sha256()
    files = sorted(p for p in folder.iterdir() if p.is_file() and not p.name.startswith(".")
                   and p.suffix in (".csv", ".yaml", ".yml"))
    for path in files:
        data = path.read_bytes()
        digest.update(path.relative_to(folder).as_posix().encode() + b"\0")
        digest.update(len(data).to_bytes(8, "little") + data)
    return digest.hexdigest()


def hash_file(path: str | Path) -> str:
    """SHA-256 of one file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()
