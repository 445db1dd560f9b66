"""Every "DESIGN x.y" citation in the code, the tests and the documents names a section that
docs/DESIGN.md has (the repository carries its own design document, DESIGN, first paragraph)."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SOURCES = ("components", "fmus", "orchestrator", "studies", "tests", "benchmarks", "docs", "README.md")
SUFFIXES = {".py", ".c", ".h", ".toml", ".md"}
#: "DESIGN 6.3", "DESIGN 6.3, 6.4", "DESIGN section 8.2", "docs/DESIGN.md section 8.2".
CITATION = re.compile(r"DESIGN(?:\.md)?(?: section)? (\d+(?:\.\d+)?(?:, \d+(?:\.\d+)?)*)")
HEADING = re.compile(r"^#{2,3} (\d+(?:\.\d+)?)\.? ", re.MULTILINE)


def _files():
    for name in SOURCES:
        path = ROOT / name
        if path.is_file():
            yield path
            continue
        for f in sorted(path.rglob("*")):
            if f.suffix in SUFFIXES and f.is_file() and "build" not in f.relative_to(ROOT).parts:
                yield f


def design_sections() -> set[str]:
    return set(HEADING.findall((ROOT / "docs" / "DESIGN.md").read_text()))


def citations() -> list[tuple[str, int, str]]:
    """(file, line, section) of every citation outside docs/DESIGN.md itself."""
    out = []
    for f in _files():
        if f == ROOT / "docs" / "DESIGN.md" or f == Path(__file__).resolve():
            continue
        for number, line in enumerate(f.read_text(errors="replace").splitlines(), 1):
            for match in CITATION.finditer(line):
                out += [(str(f.relative_to(ROOT)), number, s) for s in match.group(1).split(", ")]
    return out


def test_the_design_document_has_numbered_chapters_and_sections():
    sections = design_sections()
    assert {str(k) for k in range(1, 11)} <= sections
    assert {"6.1", "6.2", "6.3", "6.4", "6.5", "6.6"} <= sections  # the contact chapter


def test_every_design_citation_names_an_existing_section():
    sections = design_sections()
    found = citations()
    assert len(found) > 50  # the code cites the design throughout; a broken pattern finds none
    missing = [f"{f}:{n}: DESIGN {s}" for f, n, s in found if s not in sections]
    assert missing == []


def test_the_pattern_reads_every_citation_form():
    line = "see DESIGN 6.3, 6.4 and DESIGN section 8.2, docs/DESIGN.md section 9 and DESIGN 5"
    assert [s for m in CITATION.finditer(line) for s in m.group(1).split(", ")] == ["6.3", "6.4", "8.2", "9", "5"]


def test_nothing_refers_to_documents_outside_the_repository():
    outside = [str(f.relative_to(ROOT)) for f in _files() if re.search(r"\.\./shared|/work/shared", f.read_text(errors="replace"))
               and f != Path(__file__).resolve()]
    assert outside == []
