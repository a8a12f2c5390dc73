"""Nothing clipped in the figures ``omnismc paper`` writes (issue 36: Figure 8's title was cut):
every text drawn lies inside its picture, as the file is made (laid out at the files'
resolution, then drawn once)."""

from pathlib import Path
from typing import Any, List

import pytest

matplotlib = pytest.importorskip("matplotlib")
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.text import Text  # noqa: E402

from omnismc._figure import _settle  # noqa: E402
from omnismc.studies import paper  # noqa: E402
from omnismc.studies.paper import paper_figures, validate_paper, write_figures  # noqa: E402


@pytest.fixture(scope="module")
def report() -> Any:
    return validate_paper()  # what `omnismc paper` runs (its default t_end)


def _drawn_texts(fig: Any) -> List[Text]:
    """The texts a drawing shows: visible, not empty, and for tick labels those of ticks in
    view (matplotlib keeps labels of ticks outside the view, undrawn)."""
    hidden = set()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            slack = 1e-9 * (hi - lo)
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                loc = tick.get_loc()
                if loc is None or not lo - slack <= loc <= hi + slack:
                    hidden.update({id(tick.label1), id(tick.label2)})
    return [t for t in fig.findobj(Text) if id(t) not in hidden and t.get_visible() and t.get_text()]


def _outside(fig: Any) -> List[Any]:
    """The texts of ``fig``, drawn as its file is, that reach outside the picture (in pixels)."""
    _settle(fig)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    box = fig.bbox
    out = []
    for t in _drawn_texts(fig):
        e = t.get_window_extent(renderer)
        if e.x0 < box.x0 or e.y0 < box.y0 or e.x1 > box.x1 or e.y1 > box.y1:
            out.append((t.get_text(), [round(v, 1) for v in e.extents], list(box.extents)))
    return out


def test_omnismc_paper_writes_these_figures(report: Any, tmp_path: Path, monkeypatch: Any) -> None:
    stems = [stem for stem, _ in paper_figures(report)]
    assert stems == [f"fig{n}" for n in ("5_states", "6_errors", "7_sliding", "8_path", "9_path_zoom", "10_path_noise")]
    # write_figures (the command's) saves those, each through _save (which settles it first).
    saved: List[str] = []
    monkeypatch.setattr(paper, "_save", lambda fig, path, paths: (saved.append(path.name), paths.append(path)))
    assert [p.name for p in write_figures(report, tmp_path)] == saved == [f"{s}.png" for s in stems]


def test_every_text_of_every_figure_lies_inside_its_picture(report: Any) -> None:
    for stem, fig in paper_figures(report):
        texts = _drawn_texts(fig)
        assert any(t.get_text().startswith("Figure") for t in texts), stem  # a title, drawn
        assert _outside(fig) == [], stem


def test_figure_9_says_its_reference_point_without_a_negative_zero(report: Any) -> None:
    fig = dict(paper_figures(report))["fig9_path_zoom"]
    label = fig.axes[0].get_xlabel()
    assert "(0.300, 0.000) m" in label and "-0.000" not in label, label
