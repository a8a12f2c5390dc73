"""mkdocs hook: the gallery's images are drawn by the docs build.

It runs ``examples/python/gallery.py`` (the package's own plotting functions on short runs) into
a temporary folder, adds each image to the site as ``gallery/NAME`` and writes their captions
into ``docs/gallery.md`` in place of its ``<!-- gallery -->`` marker. After the build it checks
that no page loads an asset from the network. Needs the package installed with matplotlib (the
``docs`` extra).
"""

from __future__ import annotations

import importlib.util
import logging
import re
import tempfile
import time
from pathlib import Path
from typing import Any, List, Tuple

from mkdocs.structure.files import File, Files

log = logging.getLogger("mkdocs.hooks.gallery")
ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "examples" / "python" / "gallery.py"
MARKER = "<!-- gallery -->"
_items: List[Tuple[str, str, str]] = []
_tmp: Any = None


def _script() -> Any:
    spec = importlib.util.spec_from_file_location("omnismc_gallery", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def on_files(files: Files, config: Any) -> Files:
    global _tmp
    _tmp = tempfile.TemporaryDirectory(prefix="omnismc-gallery-")
    out = Path(_tmp.name)
    t0 = time.perf_counter()
    _items[:] = _script().draw(out)
    log.info("gallery: %d images drawn in %.1f s", len(_items), time.perf_counter() - t0)
    for name, _, _ in _items:
        files.append(File.generated(config, f"gallery/{name}", abs_src_path=str(out / name)))
    return files


def on_page_markdown(markdown: str, page: Any, config: Any, files: Files) -> str:
    if page.file.src_uri != "gallery.md":
        return markdown
    if MARKER not in markdown:
        raise ValueError(f"docs/gallery.md has no {MARKER} marker")
    body = "\n".join(f"## {title}\n\n![{title}](gallery/{name})\n\n{caption}\n" for name, title, caption in _items)
    return markdown.replace(MARKER, body)


#: An asset a page loads (a script, a stylesheet, an image, a font), not a link a reader follows.
ASSET = re.compile(r"<(?:script|img|source|iframe)\b[^>]*\bsrc=\"(https?:)?//|<link\b[^>]*\bhref=\"(https?:)?//", re.I)


def on_post_build(config: Any) -> None:
    """Cleans up, then checks that the site works without a network: no page loads anything
    from another host (the offline plugin's promise, kept by the pages too)."""
    global _tmp
    if _tmp is not None:
        _tmp.cleanup()
        _tmp = None
    remote = []
    for page in Path(config["site_dir"]).rglob("*.html"):
        for m in ASSET.finditer(page.read_text(encoding="utf-8")):
            remote.append(f"{page.relative_to(config['site_dir'])}: {m.group(0)[:80]}")
    css = [p for p in Path(config["site_dir"]).rglob("*.css") if '@import url("http' in p.read_text(encoding="utf-8")]
    if remote or css:
        raise ValueError("the site loads assets from the network: " + "; ".join(remote + [str(p) for p in css]))
