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


def test_the_docs_state_the_pinned_12hz_orbit():
    """The 12 Hz orbit the README and PAPER_COMPARISON state is the pinned trim of
    tests/reference_values.py, to the digits printed (a re-pin without the docs fails here)."""
    import re

    from reference_values import VALUES

    root = Path(__file__).resolve().parents[1]
    de, U, th = (VALUES[f"trim_12Hz_{k}"]["value"] for k in
                 ("tail_angle_deg", "mean_speed_mps", "mean_pitch_deg"))
    readme = (root / "README.md").read_text()
    assert re.search(rf"δe = {de:.2f}°, {U:.2f} m/s and {th:.2f}° mean pitch", readme)
    pc = (root / "docs" / "PAPER_COMPARISON.md").read_text()
    assert f"orbit at δe {de:.2f}°, {U:.2f} m/s, {th:.2f}° mean pitch" in pc
