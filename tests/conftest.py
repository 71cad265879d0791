import copy
import tomllib

import pytest

from orni_exudyn.fem.design import design_dir


@pytest.fixture(autouse=True, scope="session")
def _isolated_cache(tmp_path_factory):
    """Every test session uses its own reduced-model cache folder."""
    import os

    d = tmp_path_factory.mktemp("cache")
    old = os.environ.get("ORNI_EXUDYN_CACHE_DIR")
    os.environ["ORNI_EXUDYN_CACHE_DIR"] = str(d)
    yield d
    if old is None:
        os.environ.pop("ORNI_EXUDYN_CACHE_DIR", None)
    else:
        os.environ["ORNI_EXUDYN_CACHE_DIR"] = old


@pytest.fixture
def raw_design():
    """Parsed TOML of a shipped design, to modify in a test: raw_design('tail_wing')."""
    def _load(name):
        return copy.deepcopy(tomllib.loads((design_dir() / f"{name}.toml").read_text()))
    return _load


@pytest.fixture(scope="session")
def main_wing():
    from orni_exudyn import reduce_wing

    return reduce_wing("main_wing")


@pytest.fixture(scope="session")
def tail_wing():
    from orni_exudyn import reduce_wing

    return reduce_wing("tail_wing")


class ComputationStarted(BaseException):
    """Raised by ``no_computation``; a BaseException, so no ``except Exception`` hides it."""


@pytest.fixture
def no_computation(monkeypatch):
    """A refusal must come before any computation: building a flight model (its Exudyn
    system; FlightModel's own check of the config comes first and may refuse), making a wing
    mesh or reduced wing (computed or from the cache), or starting a worker pool fails the
    test. The machine-independent fact behind "refused at once" (a wall-clock limit fails on
    a loaded machine). Yields the list of what was attempted."""
    import concurrent.futures

    from orni_exudyn.fem.mesh import Mesh
    from orni_exudyn.multibody.flight import FlightModel
    from orni_exudyn.multibody.wingmodel import ReducedWing

    started = []

    def guard(name):
        def method(self, *args, **kwargs):
            started.append(name)
            raise ComputationStarted(f"{name} was called: the input was not refused before "
                                     "computing")
        return method

    for cls, attr in ((FlightModel, "_build"), (Mesh, "__init__"), (ReducedWing, "__init__"),
                      (concurrent.futures.ProcessPoolExecutor, "__init__")):
        monkeypatch.setattr(cls, attr, guard(f"{cls.__name__}.{attr}"))
    yield started
