"""Progress a person can follow : the flight's progress line names the
frequency and, during a time-marching trim, the search state."""
from orni_exudyn.trimming.time_marching import TrimSearch, trim_options


def test_the_trim_search_reports_its_state():
    s = TrimSearch(trim_options({}), 15.0)
    assert s.progress_text() == "trim searching: 0 evaluations, delta_e 15.00 deg"
    s.log.append({"t_s": 2.0, "tail_angle_deg": 15.0, "climb_residual_mps": -0.21,
                  "note": "secant"})
    s.tail_deg, s.phase = 16.5, "verify"
    assert s.progress_text() == ("trim verifying (delta_e frozen): 1 evaluations, delta_e "
                                 "16.50 deg, last residual -0.210 m/s at 15.00 deg")


def test_the_progress_line_names_the_frequency(capsys):
    from orni_exudyn.multibody.flight import FlightConfig, FlightModel

    class Hook:
        def __call__(self, model, t):
            pass

        def progress_text(self):
            return "hook state"

    m = FlightModel(FlightConfig(frequency_hz=9.5, duration=0.02, progress=True, aero=False))
    m.load_hooks.append(Hook())
    m.run()
    err = capsys.readouterr().err
    assert "9.5 Hz: t = " in err and "; hook state" in err


class _Clock:
    """A fake wall clock that advances ``step`` seconds per reading."""

    def __init__(self, step):
        self.now, self.step = 0.0, step

    def perf_counter(self):
        self.now += self.step
        return self.now


def test_a_flight_writes_a_line_at_least_every_few_seconds_of_wall_time(monkeypatch, capsys):
    """With a fake clock at 0.25 s per reading (a slow machine), a 0.1 s flight of 200 steps,
    whose tenths alone would give 10 lines, writes one line per PROGRESS_WALL_S of wall time:
    never more than that plus one step between two lines (a step reads the clock at most four
    times: the step's own check, the line's elapsed time and its next deadline)."""
    import types

    from orni_exudyn.multibody import flight as fl

    clock = _Clock(0.25)
    monkeypatch.setattr(fl, "time", types.SimpleNamespace(perf_counter=clock.perf_counter))
    m = fl.FlightModel(fl.FlightConfig(frequency_hz=12.0, duration=0.1, progress=True,
                                       aero=False))
    m.run()
    walls = [float(line.split("wall")[1].split("s")[0]) for line in
             capsys.readouterr().err.splitlines() if "wall" in line]
    assert len(walls) > 10
    gaps = [b - a for a, b in zip(walls, walls[1:])]
    assert max(gaps) <= fl.PROGRESS_WALL_S + 4 * clock.step


def test_the_evaluator_tells_each_finished_flight():
    """The shooting trim's progress inside a batch of flights (the first Jacobian's, the
    Floquet flights): Evaluator.map calls ``done(k, n)`` as each flight finishes, so no
    batch goes quiet for longer than one flight."""
    from orni_exudyn.trimming.shooting import Evaluator

    ev = Evaluator(1)
    seen = []
    import orni_exudyn.trimming.shooting as sh

    real = sh._run_task_local
    try:
        sh._run_task_local = lambda spec, *j: {"job": j}
        out = ev.map("spec", [(1,), (2,), (3,)], done=lambda k, n: seen.append((k, n)))
    finally:
        sh._run_task_local = real
    assert out == [{"job": (1,)}, {"job": (2,)}, {"job": (3,)}]
    assert seen == [(1, 3), (2, 3), (3, 3)]
