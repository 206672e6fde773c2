"""The code cites only documents the repository has."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CITED = re.compile(r"\b([\w/]+\.md)\b")


def test_every_markdown_file_the_code_cites_exists():
    missing = {}
    for path in [*ROOT.glob("multilift/**/*.py"), *ROOT.glob("conf/**/*.yaml"),
                 *ROOT.glob("tests/**/*.py"), *ROOT.glob("experiments/*.sh")]:
        for name in CITED.findall(path.read_text()):
            # Paths, and the upper-case project documents (README.md ...); not generated files.
            if "/" in name or name[:-3].isupper():
                found = (ROOT / name).exists() or any(ROOT.glob(f"**/{name}"))
                if not found:
                    missing.setdefault(name, []).append(str(path.relative_to(ROOT)))
    assert not missing, missing


README = ROOT / "README.md"
README_MAX_LINES = 160
PARAGRAPH_MAX_LINES = 8  # prose; a list item counts as its own paragraph
CODE_BLOCK_MAX_LINES = 12


def _readme_blocks(text: str) -> list[tuple[str, list[str]]]:
    """README.md split into ("code", lines) fenced blocks and ("prose", lines) paragraphs."""
    blocks, current, kind = [], [], "prose"
    for line in text.splitlines():
        if line.startswith("```"):
            if current:
                blocks.append((kind, current))
            current, kind = [], "prose" if kind == "code" else "code"
        elif kind == "code":
            current.append(line)
        elif not line.strip() or line.startswith(("- ", "#", "|")):
            if current:
                blocks.append((kind, current))
            current = [line] if line.startswith("- ") else []
        else:
            current.append(line)
    if current:
        blocks.append((kind, current))
    return blocks


def test_readme_links_every_docs_page():
    linked = set(re.findall(r"\]\((docs/[\w/]+\.md)\)", README.read_text()))
    pages = {str(p.relative_to(ROOT)) for p in (ROOT / "docs").glob("*.md")}
    assert pages - linked == set(), "docs pages the README does not link"
    assert {p for p in linked if not (ROOT / p).exists()} == set(), "README links to no page"


def test_readme_stays_short():
    text = README.read_text()
    assert len(text.splitlines()) <= README_MAX_LINES
    limits = {"prose": PARAGRAPH_MAX_LINES, "code": CODE_BLOCK_MAX_LINES}
    long = [lines[0] for kind, lines in _readme_blocks(text) if len(lines) > limits[kind]]
    assert long == [], f"README blocks longer than {limits} lines: move them to docs/"
