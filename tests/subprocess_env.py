"""The environment of a separately started process in a test (the CLI, a dask scheduler or
worker): this checkout's package first on PYTHONPATH, so that it runs the code under test
whatever is installed."""
import os
from pathlib import Path

import orni_exudyn


def child_pids(pid: int) -> list:
    """The processes whose parent is ``pid`` (from /proc; Linux)."""
    out = []
    for st in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = st.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(st.parent.name))
    return out


def checkout_env() -> dict:
    env = dict(os.environ)
    root = str(Path(orni_exudyn.__file__).resolve().parents[1])
    env["PYTHONPATH"] = root + os.pathsep + env.get("PYTHONPATH", "")
    return env
