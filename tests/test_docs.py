"""The documentation stays inside the repository and says what the spec cites.

Every relative link in README.md and docs/ resolves to a file of this repository (and, for
a Markdown anchor, to a heading or an explicit anchor there); docs/math.md has every
equation 1-26 the spec cites; every spec entry has the formula its reference page shows.
(The reference pages being current is tests/test_generated_current.py.)
"""

import re
from pathlib import Path

import pytest

import spec

ROOT = Path(__file__).resolve().parent.parent
DOCS = [ROOT / "README.md", ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").rglob("*.md"))]
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


def _slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces as dashes."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def _anchors(path: Path) -> set:
    text = path.read_text()
    found = {_slug(m.group(1)) for m in re.finditer(r"^#+\s+(.*)$", text, re.M)}
    return found | set(re.findall(r'<a id="([^"]+)"', text))


def _links():
    for doc in DOCS:
        for m in LINK.finditer(doc.read_text()):
            yield doc, m.group(1)


def test_the_docs_have_links_to_check():
    assert len(list(_links())) > 50


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_link_points_inside_the_repository(doc):
    bad = []
    for src, target in _links():
        if src != doc or re.match(r"[a-z]+:", target):  # http:, https:, mailto: are not files
            continue
        file, _, anchor = target.partition("#")
        path = (doc.parent / file).resolve() if file else doc
        if ROOT not in path.parents and path != ROOT:
            bad.append(f"{target}: outside the repository")
        elif not path.exists():
            bad.append(f"{target}: no such file")
        elif anchor and path.suffix == ".md" and anchor not in _anchors(path):
            bad.append(f"{target}: no anchor #{anchor} in {path.relative_to(ROOT)}")
    assert not bad, f"{doc.relative_to(ROOT)}: " + "; ".join(bad)


def test_math_md_has_every_equation_the_spec_cites():
    text = (ROOT / "docs" / "math.md").read_text()
    for n in range(1, 27):
        assert f'<a id="eq-{n}"></a>' in text, n
        assert f"\\tag{{{n}}}" in text, n
    cited = {op.eq for op in spec.OPS.values() if op.eq}
    assert cited <= {str(n) for n in range(1, 27)}, cited


def test_every_spec_entry_states_its_formula():
    missing = [op.name for op in spec.OPS.values() if not (op.formula and op.formula.strip())]
    assert not missing
    for op in spec.OPS.values():  # LaTeX groups must close, or the page renders garbage
        f = op.formula.replace("\\{", "").replace("\\}", "")
        assert f.count("{") == f.count("}"), op.name
        assert f.count("\\left") == f.count("\\right"), op.name
        assert f.count("\\begin") == f.count("\\end"), op.name
