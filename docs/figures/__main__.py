"""Regenerates or checks the measured figures of docs/*.md (docs/figures/doc_doc_registry.py).

    python docs/figures [--write] [--only SOURCE ...]

Without ``--write`` it recomputes the figures and lists those a page prints differently (exit 1
if any); with it, it writes the fresh values, and the stamps of the sources it ran, into the
pages, and draws the images of those sources (``doc_registry.IMAGES``) into docs/. ``--only``
runs only those sources (e.g. ``robot_tuned``, ``switching``): the full set
takes several minutes.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import doc_markers  # noqa: E402
import doc_registry  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--write", action="store_true", help="write the fresh figures into the pages")
    parser.add_argument("--only", nargs="+", metavar="SOURCE", help="run only these sources")
    args = parser.parse_args(argv)
    try:
        chosen = [doc_registry.source_named(n) for n in args.only] if args.only else None
    except KeyError as e:
        parser.error(f"{e.args[0]} (the sources: {', '.join(doc_registry.source_names())})")
    fresh, stamps = {}, {}
    for name, figure in doc_registry.FIGURES.items():
        if chosen is None or figure.source in chosen:
            fresh[name] = figure.text(figure.source())
            stamps[figure.source.__name__] = doc_registry.stamp(figure.source)
    if args.write:
        for file, image in doc_registry.IMAGES.items():
            if chosen is None or image.source in chosen:
                image.draw(image.source(), doc_markers.ROOT / "docs" / file)
                print(f"wrote docs/{file}")
        for page in doc_markers.PAGES:
            path = doc_markers.ROOT / page
            text = path.read_text(encoding="utf-8")
            new = doc_markers.fill(text, lambda kind, name: (stamps if kind == "stamp" else fresh).get(name))
            if new != text:
                path.write_text(new, encoding="utf-8")
                print(f"wrote {page}")
        return 0
    checked = {n: t for n, t in fresh.items() if doc_registry.FIGURES[n].kind == "checked"}
    bad = doc_markers.disagreements(doc_markers.read_marks(), checked)
    print("\n".join(bad) or f"{len(checked)} figures agree with a fresh run")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
