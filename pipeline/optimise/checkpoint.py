"""Checkpoints and fingerprints: a search survives being killed at any moment.

After every generation the whole search state is pickled and written atomically (a temporary
file in the same folder, flushed to disk, then renamed over the old checkpoint), so the file
on disk is always a complete checkpoint from some generation. Checkpoints live outside any
output folder Snakemake would delete (default ``results/checkpoints/``).

Each checkpoint stores the run's ``settings`` (plain data: optimiser settings, evaluator
factory and its settings, seed, start, and SHA-256 hashes of the morphology folder and any
start file). A restart with different settings, or against a morphology whose files differ,
is refused with a list of what differs. Settings that cannot change the result (workers,
output paths, number of generations still to run) are not part of them.
"""
from __future__ import annotations

import hashlib
import json
import pickle
from pathlib import Path

import numpy as np

from pipeline.errors import UserError
from pipeline.files import atomic_write_bytes, atomic_write_text  # noqa: F401 (atomic_write_text re-exported)
from pipeline.files import hash_file, hash_folder  # noqa: F401  (re-exported)

CHECKPOINT_VERSION = 1


class CheckpointError(UserError):
    """A checkpoint is unreadable or was made by a run with other settings."""


def _plain(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"not JSON-serialisable: {value!r}")


def canonical_json(data) -> str:
    """Deterministic JSON (sorted keys) of plain data."""
    return json.dumps(data, sort_keys=True, default=_plain, separators=(",", ":"))


def fingerprint(settings: dict) -> str:
    """SHA-256 of the canonical JSON of a settings mapping."""
    return hashlib.sha256(canonical_json(settings).encode()).hexdigest()


def _flatten(data, prefix: str = "") -> dict:
    if isinstance(data, dict):
        out = {}
        for key, value in data.items():
            out.update(_flatten(value, f"{prefix}{key}."))
        return out if out else {prefix.rstrip("."): {}}
    return {prefix.rstrip("."): data}


def checkpoint_file(root: str | Path, name: str, identity: dict) -> Path:
    """Where a run's checkpoint lives: ``root/<name>-<12 hex digits>.ckpt``, the digits the
    `fingerprint` of ``identity`` (plain data: everything the run's result depends on, files
    as their SHA-256 by `hash_folder` / `hash_file`). A changed setting gives a new file, so
    the run starts afresh instead of being refused. The workflow names its checkpoints with
    this (outside Snakemake's outputs, which a failed job loses)."""
    return Path(root) / f"{name}-{fingerprint(identity)[:12]}.ckpt"


def differences(saved: dict, current: dict) -> list[str]:
    """Human-readable differences between two settings mappings (dotted keys)."""
    a, b = _flatten(json.loads(canonical_json(saved))), _flatten(json.loads(canonical_json(current)))
    out = []
    for key in sorted(set(a) | set(b)):
        if a.get(key, "<absent>") != b.get(key, "<absent>"):
            if key.endswith("sha256"):
                out.append(f"{key}: the files differ (checkpoint {str(a.get(key))[:12]}, now {str(b.get(key))[:12]})")
            else:
                out.append(f"{key}: checkpoint {a.get(key, '<absent>')!r}, now {b.get(key, '<absent>')!r}")
    return out


def save_checkpoint(path: str | Path, settings: dict, state: dict) -> None:
    """Atomically write ``state`` with the run's ``settings`` to ``path``."""
    payload = {"version": CHECKPOINT_VERSION, "settings": json.loads(canonical_json(settings)),
               "fingerprint": fingerprint(settings), "state": state}
    atomic_write_bytes(path, pickle.dumps(payload, protocol=pickle.HIGHEST_PROTOCOL))


def read_checkpoint(path: str | Path) -> dict:
    """The raw payload of a checkpoint file (``version``, ``settings``, ``fingerprint``, ``state``)."""
    path = Path(path)
    try:
        payload = pickle.loads(path.read_bytes())
    except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError) as exc:
        raise CheckpointError(f"{path}: expected a search checkpoint, could not read it: {exc}") from exc
    if not isinstance(payload, dict) or payload.get("version") != CHECKPOINT_VERSION:
        raise CheckpointError(f"{path}: expected checkpoint version {CHECKPOINT_VERSION}, "
                              f"found {payload.get('version') if isinstance(payload, dict) else type(payload).__name__!r}")
    return payload


def load_checkpoint(path: str | Path, settings: dict) -> dict | None:
    """The saved state if ``path`` exists and was made with ``settings``; None if absent.

    Raises `CheckpointError` listing every difference otherwise.
    """
    path = Path(path)
    if not path.exists():
        return None
    payload = read_checkpoint(path)
    if payload["fingerprint"] != fingerprint(settings):
        diff = differences(payload["settings"], settings) or ["(settings encode differently)"]
        raise CheckpointError(f"{path}: refusing to resume, the checkpoint was made with other settings or "
                              f"another morphology: " + "; ".join(diff)
                              + ". Delete it, pass --no-resume, or give another --checkpoint.")
    return payload["state"]
