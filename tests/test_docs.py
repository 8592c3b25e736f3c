"""docs/: every `docs/<file>.md#<anchor>` reference in the repository and every link between
the pages resolves to an existing page and heading (GitHub heading slugs)."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
FOLDERS = ("cfcore", "mps", "fem_reference", "verification", "reports", "tests", "docs", "tools",
           "examples")
SOURCES = sorted({p for pattern in ("*.py", "*.md", "*.sh", "*.toml")
                  for p in [*ROOT.glob(pattern),
                            *(q for f in FOLDERS for q in (ROOT / f).rglob(pattern))]})
REF = re.compile(r"docs/([a-z0-9-]+\.md)(?:#([a-z0-9-]+))?")
LINK = re.compile(r"\]\(([a-z0-9-]+\.md)(?:#([a-z0-9-]+))?\)")


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def anchors(page: Path) -> set[str]:
    lines = page.read_text(encoding="utf-8").splitlines()
    return {slug(line.lstrip("#")) for line in lines if line.startswith("#")}


def _references():
    for path in SOURCES:
        text = path.read_text(encoding="utf-8", errors="replace")
        pattern = LINK if path.parent == DOCS else REF
        for m in pattern.finditer(text):
            yield str(path.relative_to(ROOT)), m.group(1), m.group(2) or ""


REFERENCES = sorted(set(_references()))


def test_there_are_references():
    assert len(REFERENCES) > 20, REFERENCES


@pytest.mark.parametrize("where,page,anchor", REFERENCES)
def test_reference_resolves(where, page, anchor):
    target = DOCS / page
    assert target.is_file(), f"{where}: no page docs/{page}"
    if anchor:
        assert anchor in anchors(target), f"{where}: docs/{page} has no heading #{anchor}"


def test_every_page_is_in_the_index():
    index = (DOCS / "README.md").read_text(encoding="utf-8")
    missing = [p.name for p in DOCS.glob("*.md") if p.name != "README.md"
               and f"({p.name})" not in index]
    assert not missing, missing
