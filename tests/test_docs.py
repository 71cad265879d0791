"""docs/EQUATIONS.md maps every numbered equation of the paper to code that exists; the
notes the code cites are in docs/notes/."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = (ROOT / "docs" / "EQUATIONS.md").read_text()
ROWS = [ln for ln in DOC.splitlines() if ln.startswith("| ") and not ln.startswith("| paper")
        and not ln.startswith("|---")]


def test_every_numbered_equation_and_table_has_a_row():
    items = [re.split(r"(?<!\\)\|", r)[1].strip() for r in ROWS]
    for n in range(1, 17):
        assert f"Eq. ({n})" in items, n
    for n in range(1, 7):
        assert any(f"(A{n})" in it for it in items), f"A{n}"
    assert any("Table 1" in it for it in items) and any("Table 2" in it for it in items)


def test_every_row_names_files_and_functions_that_exist():
    for r in ROWS:
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", r)[1:-1]]
        files = re.findall(r"`([\w/.]+\.(?:py|toml|md))`", cells[2])
        assert files, r[:60]
        texts = {f: (ROOT / f).read_text() for f in files}   # raises if a file is missing
        names = re.findall(r"`([A-Za-z_][\w.]*)`", cells[3])
        for name in names:
            last = name.split(".")[-1]
            assert any(re.search(rf"\b{re.escape(last)}\b", t) for t in texts.values()), \
                (cells[0], name)


def test_the_cited_notes_exist():
    for p in list((ROOT / "orni_exudyn").rglob("*.py")):
        for m in re.finditer(r"docs/notes/(\w+\.md)", p.read_text()):
            assert (ROOT / "docs" / "notes" / m.group(1)).is_file(), (p, m.group(0))


def _docs_numbers():
    import importlib.util

    path = Path(__file__).resolve().parents[1] / "studies" / "docs_numbers.py"
    spec = importlib.util.spec_from_file_location("docs_numbers", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_docs_numbers_are_the_generators_and_the_12hz_orbit_is_the_pinned_trim():
    """Every quoted number of the user pages is a marker of studies/docs_numbers.py naming a
    number it knows; the 12 Hz orbit's markers print the pinned trim of
    tests/reference_values.py to their digits (a re-pin without regenerating the docs fails
    here); README, USER_GUIDE and PAPER_COMPARISON each state the orbit's delta_e, speed and
    pitch."""
    from reference_values import VALUES

    dn = _docs_numbers()
    root = Path(__file__).resolve().parents[1]
    seen = {}
    for page in dn.PAGES:
        text = (root / page).read_text()
        assert "<!--n:" not in dn.MARK.sub("", text), f"{page}: a marker not closed"
        for key, shown in dn.markers(text):
            assert dn.known(key), f"{page}: unknown number {key}"
            seen.setdefault(page, set()).add(key)
            pin = dn.NUMBERS.get(key, (None, None, None, None))[3]
            if pin is not None:
                run, path, fmt, _ = dn.NUMBERS[key]
                want = dn.lookup({run: {path: VALUES[pin]["value"]}}, key)
                assert shown == want, f"{page}: {key} shows {shown}, the pin {want}"
    for page in ("README.md", "docs/USER_GUIDE.md", "docs/PAPER_COMPARISON.md"):
        assert {"trim12.delta_e", "trim12.speed", "trim12.pitch"} <= seen.get(page, set()), page


def test_the_generator_rewrites_only_what_changed():
    dn = _docs_numbers()
    text = "a <!--n:trim12.speed-->12.29<!--/n--> b <!--n:trim12.mu-->0.996<!--/n-->"
    new, changes = dn.rewrite(text, {"trim12": {"mean_speed_mps": 12.3456,
                                                "max_floquet_modulus": 0.9964}})
    assert new == "a <!--n:trim12.speed-->12.35<!--/n--> b <!--n:trim12.mu-->0.996<!--/n-->"
    assert changes == [("trim12.speed", "12.29", "12.35")]
    # a number the runs do not give keeps its text
    assert dn.rewrite(text, {})[0] == text


def test_the_sweep_table_is_generated_from_the_sweep_points():
    """One row per frequency in order, a missing orbit with its classification and reason, the
    12 Hz row as the trim run's markers (the pages quote one 12 Hz orbit); the page's table
    sits between its markers and only it changes."""
    dn = _docs_numbers()
    pt = {"converged": True, "tail_angle_deg": 8.4394, "mean_speed_mps": 12.0975,
          "mean_pitch_deg": 3.3345, "p2p_pitch_deg": 5.58, "p2p_tail_tip_m": 0.0318,
          "p2p_tail_angle_deg": 15.3, "mean_flapping_power_W": 17.4, "stable": True,
          "floquet_modes": [{"modulus": 0.9975}, {"modulus": 0.74}]}
    gap = {"frequency_hz": 14.0, "converged": False, "reason": "stalled",
           "mean_speed_mps": 13.4, "mean_pitch_deg": 2.7, "classification": {"kind": "fold"}}
    pts = [dict(pt, frequency_hz=13.0, stable=False), gap, dict(pt, frequency_hz=12.0)]
    rows = dn.sweep_table(pts).splitlines()[2:]
    assert [r.split("|")[1].strip() for r in rows] == ["12", "13", "14"]
    assert "<!--n:trim12.speed-->12.10<!--/n-->" in rows[0] and "| 0.998 | stable |" in rows[0]
    assert rows[1].startswith("| 13 | yes | 8.44 | 12.10 | 3.33 | 5.58 | 32 | 15.3 | 17.4 |")
    assert rows[1].endswith("| unstable |")
    assert rows[2].startswith("| 14 | no (fold): stalled (last iterate 13.40 m/s, 2.70°)")
    page = "text\n<!--table:sweep-->\n| old |\n<!--/table-->\nmore"
    new, changed = dn.rewrite_table(page, pts)
    assert changed and new.startswith("text\n<!--table:sweep-->\n| f (Hz) |")
    assert new.endswith("\n<!--/table-->\nmore")
    assert dn.rewrite_table(new, pts) == (new, False)
