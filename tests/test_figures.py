"""Figure details a reader relies on: failed sweep points are marked, not
dropped; not-converged points are hollow."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from orni_exudyn.io.plots import mark_unconverged  # noqa: E402


def test_failed_and_unconverged_sweep_points_are_marked_apart():
    pts = [{"frequency_hz": 8.0, "converged": True, "x": 1.0},
           {"frequency_hz": 9.0, "converged": False, "x": 2.0},
           {"frequency_hz": 10.0, "converged": False, "reason": "no orbit"},
           {"frequency_hz": 11.0, "converged": False, "x": float("nan")}]
    fig, ax = plt.subplots()
    mark_unconverged(ax, pts, "x")
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    assert list(lines["not converged (last window)"].get_xdata()) == [9.0]
    assert list(lines["failed (no value)"].get_xdata()) == [10.0, 11.0]
    plt.close(fig)
