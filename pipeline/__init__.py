"""Predict how hominins walked from body proportions (Sellers, Dennis & Crompton 2003, and beyond).

Data flows one way: morphology → model → simulate → optimise → gait → report.
"""
import hashlib as _hashlib
import os as _os
from pathlib import Path as _Path


def _numba_cache_dir() -> str:
    # numba's on-disk cache does not notice edits to functions a kernel calls from another
    # file; keying the cache folder on the compiled modules' sources makes edits safe.
    here = _Path(__file__).parent
    digest = _hashlib.sha256()
    for name in ("muscle.py", "muscle_tendon.py", "muscle_tendon_model.py", "reflex.py", "neuromuscular.py",
                 "controller.py", "controller_layout.py", "model.py", "simulate.py"):
        path = here / name
        if path.exists():
            digest.update(path.read_bytes())
    base = _os.environ.get("XDG_CACHE_HOME", str(_Path.home() / ".cache"))
    return str(_Path(base) / "hominin-gait-numba" / digest.hexdigest()[:16])


_os.environ.setdefault("NUMBA_CACHE_DIR", _numba_cache_dir())
