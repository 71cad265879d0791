"""Flight results as plain data: the time series, cycle statistics, summary, the files
written by ``--out`` (``FlightResult.write``) and read back (``load_run``). No Exudyn and no
model here: ``recording.flight_result`` fills a FlightResult from a model's sensors."""
from __future__ import annotations

import contextlib
import csv
import errno
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from orni_exudyn.versions import versions
from orni_exudyn.errors import InputError
from orni_exudyn.dynamics.kinematics import Flapping


@dataclass
class FlightResult:
    t: np.ndarray
    series: dict                 # name -> (values array, unit)
    config: dict
    status: dict
    wall_time_s: float
    frequency_hz: float
    cycle_starts: list = field(default_factory=list)
    extra: dict = field(default_factory=dict)

    # ---------------------------------------------------------------- analysis
    def __getitem__(self, name):
        return self.series[name][0]

    @property
    def system_com(self) -> np.ndarray:
        return self._com

    @property
    def linear_momentum(self) -> np.ndarray:
        return self._mom

    def window_last_cycles(self, n_cycles: int = 10) -> np.ndarray:
        """Boolean mask of the samples in the last n complete flapping cycles (the whole run
        if it has fewer cycles, or if the frequency is 0)."""
        cs = [c for c in self.cycle_starts if c <= self.t[-1] + 1e-12]
        if self.frequency_hz <= 0:  # steady: the second half of the run
            return self.t >= 0.5 * self.t[-1]
        if len(cs) < 2:
            return np.ones_like(self.t, bool)
        k = min(n_cycles, len(cs) - 1)
        return (self.t >= cs[-1 - k] - 1e-12) & (self.t <= cs[-1] + 1e-12)

    def stats(self, name: str, n_cycles: int = 10) -> dict:
        w = self.window_last_cycles(n_cycles)
        x = self[name][w]
        return {"mean": float(np.mean(x)), "rms": float(np.sqrt(np.mean(x * x))),
                "p2p": float(np.ptp(x))}

    def summary(self) -> dict:
        def v3(a):
            return [float(c) for c in a]

        out = {
            "frequency_hz": self.frequency_hz,
            "duration_s": float(self.t[-1]) if len(self.t) else 0.0,
            "requested_duration_s": self.config["duration"],
            "dt_s": self.config["dt"],
            "steps": int(len(self.t) - 1),
            "wall_time_s": self.wall_time_s,
            "status": self.status,
            "dof": self.config["dof"],
            "initial_position_m": v3([self["x_m"][0], self["y_m"][0], self["z_m"][0]]),
            "final_position_m": v3([self["x_m"][-1], self["y_m"][-1], self["z_m"][-1]]),
            "initial_velocity_mps": v3([self["vx_mps"][0], self["vy_mps"][0], self["vz_mps"][0]]),
            "final_velocity_mps": v3([self["vx_mps"][-1], self["vy_mps"][-1], self["vz_mps"][-1]]),
            "final_pitch_deg": float(self["pitch_deg"][-1]),
            "total_mass_kg": self.extra.get("total_mass_kg"),
            "designs": self.extra.get("designs"),
            "vehicle": self.extra.get("vehicle"),
            "system_com_initial_m": v3(self.system_com[0]),
            "system_com_final_m": v3(self.system_com[-1]),
        }
        for name, key in (("pitch_deg", "pitch_deg"), ("vx_mps", "speed_mps"),
                          ("vz_mps", "climb_rate_mps")):
            s = self.stats(name)
            out[f"mean_{key}"] = s["mean"]
            out[f"rms_{key}"] = s["rms"]
            out[f"p2p_{key}"] = s["p2p"]
        s = self.stats("tip_P1_left_dz_m")
        out["p2p_tip_P1_m"] = s["p2p"]
        out["p2p_tail_tip_m"] = self.stats("tail_tip_dz_m")["p2p"]
        out["mean_flapping_power_W"] = self.stats("flapping_power_W")["mean"]
        for name in ("lift_N", "thrust_N", "moment_cg_Nm", "tail_lift_N", "aero_power_W",
                     "separated_strips"):
            if f"aero_{name}" in self.series:
                out[f"mean_aero_{name}"] = self.stats(f"aero_{name}")["mean"]
        out["stats_window_cycles"] = 10
        out["versions"] = versions()
        return out

    # ---------------------------------------------------------------- files
    def write(self, out_dir) -> list[str]:
        """timeseries.csv, run.json (parameters, summary, status) and frames.npz; each file
        is written to a temporary name and renamed, so a killed run never leaves half a file.
        (The figure, flight.png, is drawn by the CLI: ``plots.plot_flight``.)"""
        d = Path(out_dir)
        d.mkdir(parents=True, exist_ok=True)
        names = list(self.series)
        p_csv = d / "timeseries.csv"
        tmp = d / ".timeseries.csv.tmp"
        with open(tmp, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["time [s]"] + [f"{k} [{self.series[k][1]}]" for k in names])
            cols = np.column_stack([self.t] + [self.series[k][0] for k in names])
            for row in cols:
                w.writerow([f"{x:.9g}" for x in row])
        os.replace(tmp, p_csv)
        p_json = d / "run.json"
        write_json_atomic(p_json, {"parameters": self.config, "summary": self.summary(),
                                   "cycle_starts_s": [float(c) for c in self.cycle_starts]})
        files = [str(p_csv), str(p_json)]
        fr = self.extra.get("frames")
        if fr:   # the bodies' floating frames: `orni-exudyn animate RUN_DIR` redraws the flight
            p_npz = d / "frames.npz"
            tmp = d / ".frames.tmp.npz"
            np.savez_compressed(tmp, t=self.t, **{f"{k}__{q}": np.asarray(v[q]) for k, v in
                                                 fr.items() for q in ("pos", "A")})
            os.replace(tmp, p_npz)
            files.append(str(p_npz))
        return files


def load_run(run_dir) -> FlightResult:
    """A flight written by ``FlightResult.write`` (``fly/tethered --out DIR``): time series,
    parameters, summary (``extra``: designs, vehicle) and, when saved, the body frames.
    Raises InputError naming RUN_DIR when a file is missing or unreadable."""
    d = Path(run_dir)
    try:
        run = json.loads((d / "run.json").read_text())
        with open(d / "timeseries.csv", newline="") as f:
            r = csv.reader(f)
            header = next(r)
            data = np.array([[float(x) for x in row] for row in r], float)
    except (OSError, ValueError, StopIteration, json.JSONDecodeError) as e:
        raise InputError(f"{str(d)!r} is not a readable run folder (run.json and "
                         f"timeseries.csv of `fly --out`): {e}", "RUN_DIR") from None
    data = data.reshape(-1, len(header))
    series = {}
    for j, h in enumerate(header[1:], 1):
        name, _, unit = h.partition(" [")
        series[name] = (data[:, j], unit.rstrip("]"))
    summ = run.get("summary", {})
    res = FlightResult(t=data[:, 0], series=series, config=run.get("parameters", {}),
                       status=summ.get("status", {}), wall_time_s=summ.get("wall_time_s", 0.0),
                       frequency_hz=float(run.get("parameters", {}).get("frequency_hz", 0.0)),
                       extra={"designs": summ.get("designs"), "vehicle": summ.get("vehicle"),
                              "total_mass_kg": summ.get("total_mass_kg")})
    res.cycle_starts = list(run.get("cycle_starts_s", []))
    v = res.config.get("vehicle") or {}
    if not res.cycle_starts and res.frequency_hz > 0 and len(res.t) > 1 and v:
        import math

        res.cycle_starts = Flapping(res.frequency_hz, math.radians(v["kappa_mean_deg"]),
                                    math.radians(v["kappa_amplitude_deg"]),
                                    v["ramp_time"]).cycle_start_times(float(res.t[-1]))
    fz = d / "frames.npz"
    if fz.is_file():
        try:
            z = np.load(fz, allow_pickle=False)
            fr = {}
            for k in z.files:
                if "__" in k:
                    body, q = k.split("__")
                    fr.setdefault(body, {})[q] = z[k]
        except Exception as e:  # noqa: BLE001 - truncated or damaged file
            raise InputError(f"{fz} is unreadable ({type(e).__name__}: {e})", "RUN_DIR") \
                from None
        n = len(res.t)
        if any(len(v["pos"]) != n for v in fr.values()):
            raise InputError(f"{fz} does not match the time series ({n} samples)", "RUN_DIR")
        res.extra["frames"] = fr
    return res


@contextlib.contextmanager
def written(folder, field: str = "out"):
    """Turn a failed write under ``folder`` (a full disk, a lost permission, a quota) into one
    InputError naming the file and the cause: the run stops, and what it saved before (each
    file complete or absent) is kept."""
    try:
        yield
    except OSError as e:
        full = e.errno in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS)
        inside = e.filename is not None and Path(os.path.abspath(e.filename)).is_relative_to(
            Path(os.path.abspath(folder)))
        if isinstance(e, (ConnectionError, TimeoutError)) or not (full or inside):
            raise
        raise InputError(f"cannot write {e.filename}: {e.strerror or e}; the run stopped, the "
                         f"files it finished in {str(folder)!r} are kept", field) from None


def write_json_atomic(path, obj) -> Path:
    """JSON to ``path`` through a temporary file and a rename (complete or absent)."""
    p = Path(path)
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(json.dumps(obj, indent=1, default=_jsonable))
        os.replace(tmp, p)
    except BaseException:
        tmp.unlink(missing_ok=True)       # a full disk or an interrupt leaves no partial file
        raise
    return p


def write_json_stream(path, head: dict, key: str, items) -> Path:
    """A JSON object of ``head`` plus ``key``: the list of ``items`` (an iterable), written one
    item at a time (so a large list is never held whole), atomically as write_json_atomic."""
    p = Path(path)
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "w") as fh:
            body = json.dumps(head, indent=1, default=_jsonable)[:-1].rstrip()
            fh.write(body + ("," if head else "") + f'\n "{key}": [')
            for i, it in enumerate(items):
                fh.write(("," if i else "") + "\n  " + json.dumps(it, default=_jsonable))
            fh.write("\n ]\n}")
        os.replace(tmp, p)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return p


def write_rows_csv(path, rows: list[dict], comment: str | None) -> Path:
    """Write dict rows as CSV (union of keys, first-seen order) after a '# comment; versions'
    line, so every study table carries the parameters and versions that made it; ``comment``
    None: a plain CSV, header first (the caller keeps the metadata elsewhere)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fields = list(dict.fromkeys(k for r in rows for k in r))
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")   # complete or absent
    try:
        with open(tmp, "w", newline="") as fh:
            if comment is not None:
                fh.write(f"# {comment}; versions {json.dumps(versions())}\n")
            w = csv.DictWriter(fh, fieldnames=fields)
            w.writeheader()
            w.writerows(rows)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def _jsonable(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, tuple):
        return list(o)
    return str(o)
