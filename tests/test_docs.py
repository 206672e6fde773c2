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
