"""Flight results: time series from the Exudyn sensors, derived states, cycle statistics,
system centre of mass and momentum, and the files written by ``--out``."""
from __future__ import annotations

import csv
import json
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .vehicle import pitch_from_rotation
from .wingmodel import versions


def _data(mbs, s):
    d = np.asarray(mbs.GetSensorStoredData(s))
    return d if d.ndim == 2 else d.reshape(1, -1)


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

    # ---------------------------------------------------------------- construction
    @classmethod
    def from_model(cls, m, wall: float) -> "FlightResult":
        mbs = m.mbs
        pos = _data(mbs, m.sFus["pos"])
        n = len(pos)
        t = pos[:, 0]
        vel = _data(mbs, m.sFus["vel"])[:n, 1:]
        A = _data(mbs, m.sFus["A"])[:n, 1:].reshape(-1, 3, 3)
        om = _data(mbs, m.sFus["omega"])[:n, 1:]
        pos = pos[:, 1:]
        pitch = np.array([pitch_from_rotation(a) for a in A])
        roll = np.arctan2(A[:, 2, 1], A[:, 2, 2])
        yaw = np.arctan2(A[:, 1, 0], A[:, 0, 0])
        S = {}
        S["kappa_cmd_deg"] = (np.degrees([m.flap.kappa(x) for x in t]), "deg")
        S["tail_angle_cmd_deg"] = (np.degrees([m.tail_angle(x) for x in t]), "deg")
        for k, u in (("x_m", 0), ("y_m", 1), ("z_m", 2)):
            S[k] = (pos[:, u], "m")
        for k, u in (("vx_mps", 0), ("vy_mps", 1), ("vz_mps", 2)):
            S[k] = (vel[:, u], "m/s")
        S["pitch_deg"] = (np.degrees(pitch), "deg")
        S["roll_deg"] = (np.degrees(roll), "deg")
        S["yaw_deg"] = (np.degrees(yaw), "deg")
        om_B = np.einsum("nji,nj->ni", A, om)
        S["pitch_rate_deg_s"] = (-np.degrees(om_B[:, 1]), "deg/s")
        wings = {}
        for key, wb in m.wings.items():
            d = {k: _data(mbs, s)[:n, 1:] for k, s in wb.sensors.items()}
            d["A"] = d["A"].reshape(-1, 3, 3)
            wings[key] = d
            A_rel = np.einsum("nji,njk->nik", A, d["A"])  # A_B_W
            if key == "tail":
                S["tail_angle_deg"] = (np.degrees(np.arctan2(A_rel[:, 0, 2], A_rel[:, 0, 0])),
                                       "deg")
                S["tail_tip_dz_m"] = (d["tip"][:, 2], "m")
                # aeroelastic tail angle: delta_e plus the tip deflection over its distance
                # behind J3 (trailing edge up positive, as delta_e)
                arm = abs(float(wb.rw.mesh.nodes[wb.tip_node, 0]))
                S["tail_elastic_angle_deg"] = (S["tail_angle_deg"][0] + np.degrees(
                    np.arctan2(d["tip"][:, 2], arm)), "deg")
                S["tail_hinge_torque_Nm"] = (d["torque"][:, 1], "N m")
            else:
                kap = np.arctan2(A_rel[:, 2, 1], A_rel[:, 1, 1]) * wb.side
                S[f"kappa_{key}_deg"] = (np.degrees(kap), "deg")
                S[f"tip_P1_{key}_dz_m"] = (d["tip"][:, 2], "m")
                S[f"hinge_torque_{key}_Nm"] = (d["torque"][:, 0], "N m")
        # flapping power: drive torque about x_B times the imposed rate, both wings.
        # Exudyn's TorqueLocal of the joint is the torque on marker 0 (the fuselage), so the
        # torque the drive applies to the wing is its negative.
        kd = np.array([m.flap.kappa_dot(x) for x in t])
        P = sum(-wings[k]["torque"][:, 0] * m.wings[k].side * kd for k in ("left", "right"))
        S["flapping_power_W"] = (P, "W")
        for key in ("left", "right", "tail"):
            q = wings[key]["q"]
            for j in range(q.shape[1]):
                S[f"q_{key}_{j + 1}"] = (q[:, j], "1")
        if m.aero is not None and m.aero.records["t"]:
            rec = m.aero.records
            units = {"lift_N": "N", "thrust_N": "N", "moment_cg_Nm": "N m", "tail_lift_N": "N",
                     "tail_drag_N": "N", "aero_power_W": "W", "separated_strips": "1",
                     "twist_max_deg": "deg", "fuselage_drag_N": "N"}
            tr = np.asarray(rec["t"])
            for k, u in units.items():
                S[f"aero_{k}"] = (np.interp(t, tr, np.asarray(rec[k], float)), u)
        status = {"ok": m.stop_reason is None, "reason": m.stop_reason,
                  "finished_early": m.finish_reason,
                  "stop_time_s": m.stop_time,
                  "t_end_s": float(t[-1]) if n else 0.0}
        cfgd = asdict(m.cfg)
        r = cls(t=t, series=S, config=cfgd, status=status, wall_time_s=wall,
                frequency_hz=m.cfg.frequency_hz,
                cycle_starts=m.flap.cycle_start_times(float(t[-1])) if n else [])
        r.extra = {"total_mass_kg": m.total_mass, "designs": designs_record(m),
                   "vehicle": getattr(m.cfg, "vehicle_record", None),
                   # floating frames of the bodies (G) at every sample: the animation
                   "frames": {"fuselage": {"pos": pos, "A": A},
                              **{k: {"pos": d["pos"], "A": d["A"]} for k, d in wings.items()}}}
        r._com, r._mom = _system_com_momentum(m, pos, vel, A, om, wings)
        return r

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
    def write(self, out_dir, figure: bool = True) -> list[str]:
        """timeseries.csv, run.json (parameters, summary, status) and flight.png; each file
        is written to a temporary name and renamed, so a killed run never leaves half a file."""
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
        if figure and len(self.t) > 1:
            from .plots import plot_flight

            files.append(str(plot_flight(self, d / "flight.png")))
        return files


def load_run(run_dir) -> FlightResult:
    """A flight written by ``FlightResult.write`` (``fly/tethered --out DIR``): time series,
    parameters, summary (``extra``: designs, vehicle) and, when saved, the body frames.
    Raises InputError naming RUN_DIR when a file is missing or unreadable."""
    from .errors import InputError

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

        from .kinematics import Flapping   # a run written before the cycle starts were saved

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


def run_wings(res: FlightResult) -> dict:
    """The reduced wings (left, right, tail) a saved run flew, from its recorded designs;
    refuses (InputError naming RUN_DIR) a design whose content changed since the run."""
    from .design import DesignError, load_design
    from .errors import InputError
    from .wingmodel import mirror_wing, reduce_wing

    rec = res.extra.get("designs") or {}
    out = {}
    for key, name in (("main_wing", "main_design"), ("tail_wing", "tail_design")):
        r = rec.get(key) or {}
        src = r.get("source") or res.config.get(name) or key
        try:
            d = load_design(src)
        except DesignError as e:
            raise InputError(f"the run's {key} cannot be loaded ({e})", "RUN_DIR") from None
        if r.get("content_hash") and d.content_hash() != r["content_hash"]:
            raise InputError(f"the {key} design {src} changed since the run (content hash "
                             f"{d.content_hash()[:12]}, the run's {r['content_hash'][:12]})",
                             "RUN_DIR")
        n = sum(1 for k in res.series if k.startswith(f"q_{'left' if key == 'main_wing' else 'tail'}_"))
        out[key] = reduce_wing(d, n_modes=n or None)
    return {"left": out["main_wing"], "right": mirror_wing(out["main_wing"]),
            "tail": out["tail_wing"]}


def write_json_atomic(path, obj) -> Path:
    """JSON to ``path`` through a temporary file and a rename (complete or absent)."""
    p = Path(path)
    tmp = p.with_name(f".{p.name}.tmp")
    tmp.write_text(json.dumps(obj, indent=1, default=_jsonable))
    os.replace(tmp, p)
    return p


def designs_record(m) -> dict:
    """The wing designs a model flew: name, source (built-in or file) and content hash."""
    return {k: {"name": rw.design.name, "source": rw.design.source,
                "content_hash": rw.design.content_hash()}
            for k, rw in (("main_wing", m.main), ("tail_wing", m.tail))}


def write_rows_csv(path, rows: list[dict], comment: str) -> Path:
    """Write dict rows as CSV (union of keys, first-seen order) after a '# comment; versions'
    line, so every study table carries the parameters and versions that made it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fields = list(dict.fromkeys(k for r in rows for k in r))
    with open(path, "w", newline="") as fh:
        fh.write(f"# {comment}; versions {json.dumps(versions())}\n")
        w = csv.DictWriter(fh, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    return path


def _jsonable(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, tuple):
        return list(o)
    return str(o)


def _system_com_momentum(m, pos, vel, A, om, wings):
    """Centre of mass and linear momentum of the whole vehicle (fuselage + 3 flexible bodies)
    from the stored states: a flexible body's COM is p + A (chi + S q / m) with the exact
    6-DOF first moment S = T_t^T M Phi (wing frame)."""
    mf = m.cfg.vehicle["fuselage_mass"]
    r = m.r_fus_com__B
    com = mf * (pos + np.einsum("nij,j->ni", A, r))
    mom = mf * (vel + np.cross(om, np.einsum("nij,j->ni", A, r)))
    for key, wb in m.wings.items():
        rw, d = wb.rw, wings[key]
        c_W = rw.com[None, :] * rw.mass + d["q"] @ rw.m_trans_flex.T      # (n, 3) mass-weighted
        cd_W = d["q_t"] @ rw.m_trans_flex.T
        c_G = np.einsum("nij,nj->ni", d["A"], c_W)
        com += rw.mass * d["pos"] + c_G
        mom += rw.mass * d["vel"] + np.cross(d["omega"], c_G) + np.einsum("nij,nj->ni", d["A"], cd_W)
    return com / m.total_mass, mom
