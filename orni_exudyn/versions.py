"""Versions and source hashes written with every result and keyed into every cache.

- :func:`versions`: the versions of everything that made a result (package, Exudyn, numpy,
  scipy, numba, Python) and a short hash of the wing-model code;
- :func:`source_hash`: one hash of a chosen set of the package's source files. The wing-model
  cache keys on the files that produce a reduced wing (:data:`WING_MODEL_FILES`), the sweep's
  saved points on every module that takes part in a trim (all but the CLI, the figures and
  the sweep's own bookkeeping, :data:`NOT_IN_A_TRIM`).
"""
from __future__ import annotations

import hashlib
from pathlib import Path

from orni_exudyn._version import __version__

#: the files whose content produces a reduced wing (the cache is keyed on them)
WING_MODEL_FILES = ("fem/assembly.py", "fem/beam.py", "fem/shell.py", "fem/mesh.py",
                    "fem/planform.py", "fem/model.py", "fem/exchange.py", "fem/reduction.py",
                    "multibody/wingmodel.py", "multibody/bridge.py", "fem/design.py",
                    "fem/design_schema.py", "fem/elastic_axis.py")
#: modules that do not take part in a trim (a sweep point made by other code of these is reused)
NOT_IN_A_TRIM = ("cli.py", "api.py", "plots.py", "sweep.py", "study.py", "versions.py",
                 "_version.py")
_ROOT = Path(__file__).resolve().parent


def source_hash(files=None, extra: str = "") -> str:
    """sha256 (hex) of the named package files (paths relative to the package; None: every
    module except :data:`NOT_IN_A_TRIM`), each with its path, and ``extra``."""
    if files is None:
        files = sorted(p.relative_to(_ROOT).as_posix() for p in _ROOT.rglob("*.py")
                       if p.name not in NOT_IN_A_TRIM and "__pycache__" not in p.parts)
    h = hashlib.sha256(extra.encode())
    for f in files:
        h.update(f.encode())
        h.update((_ROOT / f).read_bytes())
    return h.hexdigest()


def exudyn_version() -> str:
    try:
        from importlib.metadata import version

        return version("exudyn")
    except Exception:  # noqa: BLE001 - exudyn not installed: the reduction still works
        return "none"


def library_versions() -> str:
    import numpy as np
    import scipy

    return f"numpy={np.__version__}|scipy={scipy.__version__}|exudyn={exudyn_version()}"


def code_version_hash() -> str:
    """Hash of the wing-model code and the numerical libraries (the wing cache's key)."""
    return source_hash(WING_MODEL_FILES, f"{__version__}|{library_versions()}")


def versions() -> dict:
    """Versions of everything that made a result (written with every output)."""
    import platform
    from importlib.metadata import PackageNotFoundError, version

    import numpy as np
    import scipy

    try:   # the optional compiled coupling kernel (extra [fast])
        numba = version("numba")
    except PackageNotFoundError:
        numba = None
    return {"orni_exudyn": __version__, "exudyn": exudyn_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "numba": numba, "python": platform.python_version(),
            "code_hash": code_version_hash()[:16]}
