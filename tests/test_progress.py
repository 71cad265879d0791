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
