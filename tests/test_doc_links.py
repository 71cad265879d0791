"""The user documentation holds together: every relative Markdown link in README.md,
CHANGELOG.md and docs/*.md points to a file that exists and, with '#anchor', to a heading of
that file (GitHub's slugs); the README stays short and carries no issue numbers (the history
with its issue numbers is CHANGELOG.md)."""
import re
from pathlib import Path
from urllib.parse import unquote

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").glob("*.md"))]
USER_PAGES = [p for p in PAGES if p.name != "CHANGELOG.md"]

FENCE = re.compile(r"^(```|~~~).*?^\1[^\S\n]*$", re.M | re.S)
INLINE_CODE = re.compile(r"`[^`\n]*`")
# [text](target) and ![alt](target); the target ends at whitespace or ')'
LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
REFDEF = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*(\S+)", re.M)
HTML_SRC = re.compile(r"""<(?:img|a)\b[^>]*?\b(?:src|href)=["']([^"']+)["']""", re.I)


def _strip_code(text: str) -> str:
    return INLINE_CODE.sub("", FENCE.sub("", text))


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: the rendered text lower-cased, everything but letters,
    digits, '_', '-' and spaces removed (emphasis marks * go with the punctuation), each
    space a '-'."""
    t = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)    # links: their text
    t = re.sub(r"<[^>]+>", "", t).replace("`", "")            # inline HTML, code marks
    t = t.strip().lower()
    t = "".join(ch for ch in t if ch.isalnum() or ch in "_- ")
    return t.replace(" ", "-")


def anchors(path: Path) -> set[str]:
    seen: dict[str, int] = {}
    out = set()
    for line in FENCE.sub("", path.read_text()).splitlines():
        m = re.match(r"^\s{0,3}(#{1,6})\s+(.*?)\s*#*\s*$", line)
        if not m:
            continue
        s = slug(m.group(2))
        n = seen.get(s, 0)
        seen[s] = n + 1
        out.add(s if n == 0 else f"{s}-{n}")
    for m in re.finditer(r"""<a\s+(?:name|id)=["']([^"']+)["']""", path.read_text()):
        out.add(m.group(1))
    return out


def links(path: Path) -> list[str]:
    text = _strip_code(path.read_text())
    found = LINK.findall(text) + REFDEF.findall(text) + HTML_SRC.findall(text)
    return [t for t in found if not re.match(r"^[a-z][a-z0-9+.-]*:", t, re.I)]  # relative only


def test_the_pages_exist():
    names = {p.relative_to(ROOT).as_posix() for p in PAGES}
    for need in ("README.md", "CHANGELOG.md", "docs/USER_GUIDE.md", "docs/MODEL.md",
                 "docs/VALIDATION.md", "docs/PERFORMANCE.md", "docs/PAPER_COMPARISON.md",
                 "docs/EQUATIONS.md", "docs/SETTINGS.md"):
        assert need in names, need


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_relative_link_reaches_a_file_and_a_heading(page):
    bad = []
    for target in links(page):
        file_part, _, anchor = target.partition("#")
        dest = (page.parent / unquote(file_part)).resolve() if file_part else page
        if not dest.exists():
            bad.append(f"{target}: no file {dest.relative_to(ROOT) if ROOT in dest.parents else dest}")
            continue
        if anchor:
            if dest.suffix.lower() != ".md":
                bad.append(f"{target}: an anchor into a file that is not Markdown")
            elif unquote(anchor) not in anchors(dest):
                bad.append(f"{target}: no heading #{anchor} in {dest.name}")
    assert bad == [], "\n".join(bad)


def test_the_link_checker_sees_links_and_slugs():
    """The checker itself: it finds inline, image and reference links outside code, and makes
    GitHub's slugs (punctuation dropped, en dashes too, spaces to '-', repeats numbered)."""
    assert slug("Figs. 5–6: FSI on and off") == "figs-56-fsi-on-and-off"
    assert slug("Where the paper's regime could come from") == "where-the-papers-regime-could-come-from"
    assert slug("Wings from an FE tool (Matrix Market import)") == \
        "wings-from-an-fe-tool-matrix-market-import"
    assert slug("The main job: `run`") == "the-main-job-run"
    assert slug("**`main_wing`** (B)") == "main_wing-b"
    text = "[a](x.md#h) ![i](img/p.png) `[no](code.md)`\n```\n[no](fence.md)\n```\n[r]: ref.md\n"
    found = LINK.findall(_strip_code(text)) + REFDEF.findall(_strip_code(text))
    assert found == ["x.md#h", "img/p.png", "ref.md"]


def test_the_readme_is_short():
    n = len((ROOT / "README.md").read_text().splitlines())
    assert n <= 300, f"README.md has {n} lines; move detail to docs/"


@pytest.mark.parametrize("page", USER_PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_no_issue_numbers_in_the_user_documentation(page):
    hits = [ln for ln in page.read_text().splitlines() if re.search(r"issue\s*#\s*\d", ln, re.I)]
    assert hits == [], f"{page.name}: issue numbers belong in CHANGELOG.md: {hits[:3]}"


def test_the_readme_keeps_the_commands_ci_runs():
    """.ci/run runs the test command of the README; the install and main-job commands stay."""
    readme = (ROOT / "README.md").read_text()
    assert 'python -m pip install ".[test]" && python -m pytest -q' in readme
    assert 'python -m pip install ".[fast]" && orni-exudyn run --out results' in readme
    assert "python -m pytest -q" in (ROOT / ".ci" / "run").read_text()


def test_the_images_the_docs_show_are_small():
    for page in PAGES:
        for target in links(page):
            if target.lower().endswith((".png", ".gif", ".jpg", ".svg")):
                f = (page.parent / target.partition("#")[0]).resolve()
                assert f.stat().st_size < 300_000, (page.name, target)


#: a page and section named in code, help texts and design files: docs/PAGE.md#anchor
CODE_REF = re.compile(r"\b((?:docs/)?[A-Z_]+\.md)#([a-z0-9_-]+)")
CODE_FOLDERS = ("orni_exudyn", "studies", "tests", "benchmarks", "fem_models")
#: the issue's grep pattern, written in pieces so that these lines do not match it
_R = "READ" "ME"
HISTORY = re.compile("|".join((_R + r"""[ ,]*['"]""", "earlier " + _R, "first" " release",
                               "issue" " #")))


def _code_files():
    for folder in CODE_FOLDERS:
        for p in sorted((ROOT / folder).rglob("*")):
            if p.suffix in (".py", ".toml") and "__pycache__" not in p.parts:
                yield p


def test_every_section_named_in_the_code_exists():
    """Every docs/PAGE.md#anchor named in the package, studies, tests, benchmarks and designs
    is a heading of that page (the help texts and docs/SETTINGS.md carry them)."""
    bad, n = [], 0
    for p in _code_files():
        if p.name == "test_doc_links.py":
            continue
        for page, anchor in CODE_REF.findall(p.read_text()):
            target = ROOT / page if page.startswith("docs/") or page == "AXES.md" else \
                ROOT / "docs" / page
            n += 1
            if not target.is_file() or anchor not in anchors(target):
                bad.append(f"{p.relative_to(ROOT)}: {page}#{anchor}")
    assert n > 10 and not bad, bad


def test_no_history_words_or_readme_sections_in_the_code():
    """The code says what it does now: no README section names, no release history words, no issue
    numbers (the history is CHANGELOG.md)."""
    bad = [f"{p.relative_to(ROOT)}:{i}" for p in _code_files()
           for i, line in enumerate(p.read_text().splitlines(), 1)
           if HISTORY.search(line) and p.name != "test_doc_links.py"]
    assert not bad, bad


def _python_blocks():
    """(page, number, code) of every ```python block of README.md and docs/USER_GUIDE.md."""
    out = []
    for page in ("README.md", "docs/USER_GUIDE.md"):
        for k, m in enumerate(re.finditer(r"```python\n(.*?)```", (ROOT / page).read_text(),
                                          re.S), 1):
            out.append((page, k, m.group(1)))
    return out


def test_the_pages_have_their_python_blocks():
    assert [(p, k) for p, k, _ in _python_blocks()] == [
        ("README.md", 1), ("docs/USER_GUIDE.md", 1), ("docs/USER_GUIDE.md", 2)]


@pytest.mark.slow
@pytest.mark.parametrize("page,k,code", _python_blocks(), ids=lambda v: str(v)[:24])
def test_every_python_block_runs_as_a_script(tmp_path, page, k, code):
    """Each ```python block of README.md and docs/USER_GUIDE.md, saved as a file and run with
    `python FILE` in an empty folder, exits 0 (it creates what it uses)."""
    import subprocess
    import sys

    from subprocess_env import checkout_env

    (tmp_path / "snippet.py").write_text(code)
    p = subprocess.run([sys.executable, "snippet.py"], cwd=tmp_path, capture_output=True,
                       text=True, env=checkout_env(), timeout=900)
    assert p.returncode == 0, f"{page} block {k}: {p.stderr[-2000:]}"
    if page == "README.md":
        assert (tmp_path / "my_wing.toml").is_file() and (tmp_path / "my_sweep").is_dir()
