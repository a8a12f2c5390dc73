"""The measured figures of docs/*.md agree with a fresh run (docs/figures: each page's numbers
sit between markers that ``python docs/figures --write`` fills from the code that computes them).

Deterministic figures (tracking errors, tuned gains, identification results, table rows) are
recomputed and compared at the digits the page prints; a slow source's only with
OMNISMC_DOC_FIGURES=all. Timing and size figures are not rechecked, but each page that prints
one must carry its source's stamp: the machine, the commit and the date.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "docs" / "figures"))

import doc_markers  # noqa: E402
import doc_registry  # noqa: E402

MARKS = doc_markers.read_marks()


def test_every_marker_names_a_figure_and_every_figure_is_on_a_page() -> None:
    stamps = {f.source.__name__ for f in doc_registry.FIGURES.values()}
    unknown = [
        f"{m.page}: {m.kind} {m.name}"
        for m in MARKS
        if m.name not in (stamps if m.kind == "stamp" else doc_registry.FIGURES)
    ]
    assert not unknown, f"markers naming no figure or source: {unknown}"
    shown = {m.name for m in MARKS if m.kind != "stamp"}
    assert not set(doc_registry.FIGURES) - shown, f"figures on no page: {sorted(set(doc_registry.FIGURES) - shown)}"


def test_every_timing_size_or_slow_figure_carries_its_stamp() -> None:
    for m in MARKS:
        if m.kind == "stamp":
            continue
        figure = doc_registry.FIGURES[m.name]
        if figure.kind == "checked" and figure.source not in doc_registry.SLOW:
            continue
        stamps = [s for s in MARKS if s.kind == "stamp" and s.page == m.page and s.name == figure.source.__name__]
        assert stamps, f"{m.page}: figure {m.name} ({figure.kind}) has no stamp: {figure.source.__name__}"
        assert all(doc_markers.STAMP.search(s.printed) for s in stamps), (
            f"{m.page}: {stamps[0].printed!r} lacks machine, commit or date"
        )
        if figure.source in doc_registry.SLOW:
            assert all(doc_registry.SLOW_ENV in s.printed for s in stamps), (
                f"{m.page}: the stamp of {m.name} does not say it is slow"
            )


def checked_sources() -> list:
    everything = os.environ.get(doc_registry.SLOW_ENV) == "all"
    found = {doc_registry.FIGURES[m.name].source for m in MARKS if m.kind != "stamp"}
    chosen = [s for s in found if any(f.source is s and f.kind == "checked" for f in doc_registry.FIGURES.values())]
    return sorted((s for s in chosen if everything or s not in doc_registry.SLOW), key=lambda s: s.__name__)


@pytest.mark.parametrize("source", checked_sources(), ids=lambda s: s.__name__)
def test_the_pages_print_what_a_fresh_run_gives(source) -> None:
    values = source()
    fresh = {n: f.text(values) for n, f in doc_registry.FIGURES.items() if f.source is source and f.kind == "checked"}
    bad = doc_markers.disagreements(MARKS, fresh)
    assert not bad, "stale figures (python docs/figures --write --only " + source.__name__ + "):\n" + "\n".join(bad)


def test_a_disagreement_names_page_figure_and_both_values() -> None:
    page = "docs/x.md"
    text = "error <!-- figure: a.b -->4.4e-5 m<!-- /figure --> and\n<!-- table: t -->\n\n| 1 |\n\n<!-- /table -->\n"
    found = doc_markers.marks(page, text)
    assert [(m.kind, m.name, m.printed) for m in found] == [("figure", "a.b", "4.4e-5 m"), ("table", "t", "| 1 |")]
    assert doc_markers.disagreements(found, {"a.b": "4.4e-5 m", "t": "| 1 |"}) == []
    (line,) = doc_markers.disagreements(found, {"a.b": "4.3e-5 m"})
    assert page in line and "a.b" in line and "'4.4e-5 m'" in line and "'4.3e-5 m'" in line
    (row,) = doc_markers.disagreements(found, {"t": "| 2 |"})
    assert row == f"{page}: table t: row 0: the page prints '| 1 |', a fresh run '| 2 |'"
    # Filling writes the fresh text between the markers and keeps them, so a second fill is a no-op.
    filled = doc_markers.fill(text, lambda kind, name: {"a.b": "4.3e-5 m", "t": "| 2 |"}.get(name))
    assert doc_markers.fill(filled, lambda kind, name: {"a.b": "4.3e-5 m", "t": "| 2 |"}.get(name)) == filled
    assert [m.printed for m in doc_markers.marks(page, filled)] == ["4.3e-5 m", "| 2 |"]
    assert "\n<!-- table: t -->\n\n| 2 |\n\n<!-- /table -->\n" in filled


def test_every_image_is_drawn_into_docs_and_shown_by_a_page() -> None:
    """The images ``python docs/figures --write`` draws (doc_registry.IMAGES) are in docs/, and a
    page whose source's figures they draw shows them."""
    for file, image in doc_registry.IMAGES.items():
        assert (doc_markers.ROOT / "docs" / file).is_file(), f"docs/{file}: python docs/figures --write"
        pages = {m.page for m in MARKS if m.kind != "stamp" and doc_registry.FIGURES[m.name].source is image.source}
        assert pages and all(f"]({file})" in (doc_markers.ROOT / p).read_text(encoding="utf-8") for p in pages), file
