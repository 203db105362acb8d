"""``hri run``'s learning curve: PNG at 200 dpi and SVG beside it, a seeded bootstrap
band across seeds, the criterion line and the end of the demonstrations marked."""

from __future__ import annotations

import struct

import matplotlib
import numpy as np
import pytest

from hri.plots import STYLE
from hri.results import bootstrap_band, plot_learning_curve

#: the style file every figure is drawn with (hri/styles/hri.mplstyle)
PLOT_STYLE = matplotlib.rc_params_from_file(str(STYLE), use_default_template=False)

SEED = 3


def make_rows(n_seeds=5, n_eps=100, n_demo=3, seed=SEED):
    print(f"rows drawn with seed {seed}")
    rng = np.random.default_rng(seed)
    rows = []
    for s in range(n_seeds):
        for e in range(n_eps):
            p = 1.0 if e < n_demo else min(0.99, 0.8 + e / 500)
            rows.append(
                {
                    "run_id": f"tiny-s{s}",
                    "scenario": "tiny",
                    "learner": "bc",
                    "tutor": "demonstrator+pointer",
                    "seed": s,
                    "episode": e,
                    "kind": "demo" if e < n_demo else "practice",
                    "success": int(rng.random() < p),
                }
            )
    return rows


def png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def test_band_of_identical_seeds_has_width_zero():
    mean, low, high = bootstrap_band(np.ones((5, 7)))
    np.testing.assert_array_equal(mean, np.ones(7))
    np.testing.assert_array_equal(low, np.ones(7))
    np.testing.assert_array_equal(high, np.ones(7))


def test_band_numbers():
    # two seeds, 0 and 1: resampled means are 0, 0.5 or 1; the mean is 0.5
    x = np.array([[0.0, 1.0], [1.0, 1.0]])
    mean, low, high = bootstrap_band(x, n_boot=4000, rng=0)
    np.testing.assert_allclose(mean, [0.5, 1.0])
    assert low[0] == 0.0 and high[0] == 1.0
    assert low[1] == high[1] == 1.0
    # many seeds: the band is narrow around the mean and brackets it
    rng = np.random.default_rng(SEED)
    y = rng.normal(0.8, 0.1, size=(200, 3))
    m, lo, hi = bootstrap_band(y, rng=1)
    assert np.all(lo < m) and np.all(m < hi)
    np.testing.assert_allclose(hi - lo, 2 * 1.96 * 0.1 / np.sqrt(200), rtol=0.25)


def test_band_is_deterministic():
    x = np.random.default_rng(SEED).random((5, 50))
    a = bootstrap_band(x, rng=7)
    b = bootstrap_band(x, rng=np.random.default_rng(7))
    c = bootstrap_band(x, rng=8)
    for u, v in zip(a, b, strict=True):
        np.testing.assert_array_equal(u, v)
    assert not np.array_equal(a[1], c[1])


@pytest.mark.parametrize("bad", [np.ones(3), np.ones((0, 3))])
def test_band_refuses_a_wrong_shape(bad):
    with pytest.raises(ValueError, match=r"expected shape \(n_runs, n_points\)"):
        bootstrap_band(bad)


def test_png_and_svg_at_200_dpi(tmp_path):
    path = tmp_path / "learning_curve.png"
    fig = plot_learning_curve(make_rows(), path, "tiny: bc with demonstrator+pointer")
    w, h = PLOT_STYLE["figure.figsize"]  # from the style file, not set by hand
    assert PLOT_STYLE["savefig.dpi"] == 200
    assert png_size(path.read_bytes()) == (round(w * 200), round(h * 200)) == (1280, 800)
    svg = (tmp_path / "learning_curve.svg").read_text()
    assert svg.lstrip().startswith("<?xml") and "<svg" in svg
    assert "criterion 0.95" in svg and "tiny: bc with demonstrator+pointer" in svg
    assert fig.get_size_inches().tolist() == [w, h]


def test_figure_has_criterion_band_demo_marker_and_fitted_axis(tmp_path):
    rows = make_rows()
    fig = plot_learning_curve(rows, tmp_path / "lc.png")
    ax = fig.axes[0]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    crit = lines["criterion 0.95"]
    assert crit.get_linestyle() == "--" and list(crit.get_ydata()) == [0.95, 0.95]
    demo = next(ln for k, ln in lines.items() if k.startswith("demonstrations end"))
    assert list(demo.get_xdata()) == [2.5, 2.5]  # between episodes 2 (demo) and 3 (practice)
    assert any("bootstrap band" in c.get_label() for c in ax.collections)
    mean = next(ln for k, ln in lines.items() if k.startswith("mean success"))
    assert mean.get_xdata()[0] == 19  # episodes from 0: the first full 20-episode window
    lo, hi = ax.get_ylim()
    assert 0.3 < lo < 0.95 < hi <= 1.01  # fitted to the data, not 0-1, criterion in view
    assert fig.legends and len(fig.legends[0].get_texts()) == 5
    assert lines["ceiling: every episode succeeds"].get_ydata()[0] == 1.0
    title = ax.get_title()
    assert "tiny" in title and "bc" in title and "demonstrator+pointer" in title
    assert "5 seed(s) x 100 episodes" in title


def test_same_rows_give_the_same_figure(tmp_path):
    rows = make_rows()
    plot_learning_curve(rows, tmp_path / "a.png", "t")
    plot_learning_curve(rows, tmp_path / "b.png", "t")
    assert (tmp_path / "a.svg").read_bytes() == (tmp_path / "b.svg").read_bytes()
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()


def test_rows_read_back_from_csv_plot(tmp_path):
    # resumed runs come back from episodes.csv as strings
    rows = [{k: str(v) for k, v in r.items()} for r in make_rows(n_seeds=2, n_eps=10)]
    fig = plot_learning_curve(rows, tmp_path / "lc.png", "t")
    assert (tmp_path / "lc.svg").exists()
    mean = next(ln for ln in fig.axes[0].get_lines() if ln.get_label().startswith("mean"))
    assert mean.get_xdata()[0] == 9  # fewer episodes than the window: one window of all
