import copy
import tomllib

import pytest

from orni_exudyn.design import design_dir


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
