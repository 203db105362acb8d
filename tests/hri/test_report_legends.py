"""Learning-curve legends under their panels fit however long the condition labels are."""

from __future__ import annotations

import io
import warnings

import pytest

from hri.eval.report.figures import _room_for_legends, _size
from hri.plots import new_figure, style

LONG = "graded feedback, 5 levels, intensity calibrated as confidence (C = 0.7, L = 0.3) | layout="


def _figure():
    fig = new_figure(figsize=(10.5, _size(1, 1.25)[1]), layout="constrained")
    axes = fig.subplots(1, 2, squeeze=False)[0]
    for ax in axes:
        for i in range(6):
            ax.plot([0, 1], [i, i + 1], label=f"{LONG}{'open two_rooms four_rooms'[i:]} (n=20)")
        ax.axhline(0.95, label="criterion 0.95")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncols=1)
    return fig, axes


def _draw(fig) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        fig.savefig(io.BytesIO(), format="png", dpi=50)


def test_six_long_labels_collapse_the_axes_without_the_fit():
    with style():
        fig, _ = _figure()
        with pytest.raises(UserWarning, match="axes sizes collapsed"):
            _draw(fig)


def test_long_labels_are_wrapped_and_the_figure_grows_to_hold_them():
    with style():
        fig, axes = _figure()
        h = fig.get_size_inches()[1]
        _room_for_legends(fig, axes)
        _draw(fig)
        texts = [t.get_text() for t in axes[0].get_legend().get_texts()]
        assert all(len(line) <= 80 for t in texts for line in t.split("\n"))
        assert any("\n" in t for t in texts)
        assert fig.get_size_inches()[1] > h
        # a legend that fits leaves the figure as it was
        small = new_figure(figsize=(10.5, h))
        small_axes = small.subplots(1, 2, squeeze=False)[0]
        for ax in small_axes:
            ax.plot([0, 1], [0, 1], label="plain Q")
            ax.legend()
        _room_for_legends(small, small_axes)
        assert small.get_size_inches()[1] == h
