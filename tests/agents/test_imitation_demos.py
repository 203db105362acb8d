"""Grid demonstration recorder, the .npz demonstrations format, segments_json."""

from __future__ import annotations

import json
import logging
import zipfile

import numpy as np
import pytest

from agents.imitation.demos import (
    GRID_FEATURES,
    DemoFileError,
    load_demos,
    record_grid_demos,
    save_demos,
)
from agents.imitation.segmentation import HMMSegmenter
from agents.imitation.segments import segments_json
from hri.errors import HRIError

logging.getLogger("hmmlearn").setLevel(logging.ERROR)


def test_recorder_is_deterministic_and_seeded():
    a = record_grid_demos(
        "grid/sort-v0", 3, seed=11, noise=0.2, hesitation=0.2, scene_options={"max_cycles": 300}
    )
    b = record_grid_demos(
        "grid/sort-v0", 3, seed=11, noise=0.2, hesitation=0.2, scene_options={"max_cycles": 300}
    )
    c = record_grid_demos(
        "grid/sort-v0", 3, seed=12, noise=0.2, hesitation=0.2, scene_options={"max_cycles": 300}
    )
    for x, y in zip(a.features, b.features, strict=True):
        np.testing.assert_array_equal(x, y)
    assert any(
        len(x) != len(z) or not np.array_equal(x, z)
        for x, z in zip(a.features, c.features, strict=True)
    )


def test_perfect_demonstrator_is_optimal_and_succeeds():
    d = record_grid_demos("grid/sequence-v0", 4, seed=0, scene_options={"sequence_length": 2})
    assert d.success.all()
    for acts, opt, feats, phases in zip(d.actions, d.optimal, d.features, d.phases, strict=True):
        assert opt[np.arange(len(acts)), acts].all()  # every action was optimal
        assert feats.shape == (len(acts), len(GRID_FEATURES))
        assert phases.tolist() == sorted(phases.tolist())  # 0, 1, 2, 3 in order
        assert set(phases.tolist()) == {0, 1, 2, 3}
        # a phase changes exactly where the holding flag changes
        assert np.array_equal(np.diff(phases) != 0, np.diff(feats[:, 2]) != 0)
    assert d.meta["scene_id"] == "grid/sequence-v0" and d.meta["feature_names"] == list(
        GRID_FEATURES
    )


def test_imperfections_lengthen_demonstrations():
    clean = record_grid_demos("grid/put-v0", 20, seed=3)
    messy = record_grid_demos("grid/put-v0", 20, seed=3, noise=0.1, hesitation=0.1)
    n_clean = np.mean([len(f) for f in clean.features])
    n_messy = np.mean([len(f) for f in messy.features])
    waits = np.mean(np.concatenate(messy.actions) == 0)
    print(f"steps per demo: clean {n_clean:.1f}, noisy {n_messy:.1f}; wait rate {waits:.3f}")
    assert n_messy > n_clean
    assert 0.05 < waits < 0.3
    assert not np.any(np.concatenate(clean.actions) == 0)  # the perfect demonstrator never waits


def test_recorder_rejects_bad_rates():
    with pytest.raises(ValueError, match="noise"):
        record_grid_demos("grid/fetch-v0", 1, 0, noise=1.5)
    with pytest.raises(ValueError, match="n must be"):
        record_grid_demos("grid/fetch-v0", 0, 0)


def test_save_load_round_trip(tmp_path):
    d = record_grid_demos("grid/fetch-v0", 3, seed=1, noise=0.1)
    path = save_demos(tmp_path / "demos", d.features, d.phases, d.meta)
    assert path.suffix == ".npz"
    feats, phases, meta = load_demos(path)
    assert meta == json.loads(json.dumps(d.meta))
    for a, b in zip(feats, d.features, strict=True):
        np.testing.assert_array_equal(a, b)
    for a, b in zip(phases, d.phases, strict=True):
        np.testing.assert_array_equal(a, b)
    # the archive holds plain arrays only
    with np.load(path, allow_pickle=False) as z:
        assert sorted(z.files) == sorted(
            ["meta"] + [f"features_{i}" for i in range(3)] + [f"phases_{i}" for i in range(3)]
        )


def test_a_recording_saved_whole_keeps_its_meta(tmp_path):
    # save_demos(path, record_grid_demos(...)) wrote "meta": {}, so hri segment could not
    # find the position columns the recording names ('x', 'y')
    d = record_grid_demos("grid/fetch-v0", 2, seed=1)
    feats, phases, meta = load_demos(save_demos(tmp_path / "whole", d))
    assert meta == json.loads(json.dumps(d.meta)) and meta["feature_names"][:2] == ["x", "y"]
    assert len(feats) == len(phases) == 2
    _, _, told = load_demos(save_demos(tmp_path / "told", d, meta={"who": "me"}))
    assert told == {"who": "me"}  # a meta given still wins


def test_save_without_phases(tmp_path):
    path = save_demos(tmp_path / "x.npz", [np.zeros((4, 3)), np.ones((2, 3))])
    feats, phases, meta = load_demos(path)
    assert phases is None and meta == {} and [f.shape for f in feats] == [(4, 3), (2, 3)]


def test_save_rejects_inconsistent_input(tmp_path):
    with pytest.raises(ValueError, match="n_features"):
        save_demos(tmp_path / "x.npz", [np.zeros((4, 3)), np.zeros((4, 2))])
    with pytest.raises(ValueError, match="phases 0"):
        save_demos(tmp_path / "x.npz", [np.zeros((4, 3))], [np.zeros(3, int)])
    with pytest.raises(ValueError, match="JSON"):
        save_demos(tmp_path / "x.npz", [np.zeros((4, 3))], meta={"bad": object()})


def _write_npz(path, **arrays):
    np.savez(path, **arrays)
    return path


def _meta_names(path, names):
    header = {"format": "hri-demonstrations", "version": 1, "n_demos": 1}
    header["meta"] = {"feature_names": names}
    return _write_npz(path, meta=np.array(json.dumps(header)), features_0=np.zeros((2, 3)))


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda p: p.write_bytes(b"not a zip at all"), "cannot be read as .npz"),
        (lambda p: _write_npz(p, features_0=np.zeros((2, 3))), "no 'meta'"),
        (lambda p: _write_npz(p, meta=np.array("{not json")), "not JSON"),
        (
            lambda p: _write_npz(p, meta=np.array(json.dumps({"format": "other"}))),
            "hri-demonstrations",
        ),
        (
            lambda p: _write_npz(
                p,
                meta=np.array(
                    json.dumps({"format": "hri-demonstrations", "version": 99, "n_demos": 1})
                ),
            ),
            "version 99",
        ),
        (
            lambda p: _write_npz(
                p,
                meta=np.array(
                    json.dumps({"format": "hri-demonstrations", "version": 1, "n_demos": 2})
                ),
                features_0=np.zeros((2, 3)),
            ),
            "features_1",
        ),
        (
            lambda p: _write_npz(
                p,
                meta=np.array(
                    json.dumps(
                        {
                            "format": "hri-demonstrations",
                            "version": 1,
                            "n_demos": 1,
                            "has_phases": True,
                        }
                    )
                ),
                features_0=np.zeros((2, 3)),
                phases_0=np.zeros(5, int),
            ),
            "phases_0",
        ),
        (lambda p: _write_npz(p, meta=np.array([object()], dtype=object)), "cannot be read"),
        # an int was a TypeError traceback in hri segment --position-columns
        (lambda p: _meta_names(p, 5), r"feature_names' is 5, expected a list of 3"),
        (lambda p: _meta_names(p, ["x"]), r"feature_names' is \['x'\], expected a list of 3"),
    ],
)
def test_corrupt_or_foreign_files_give_a_clear_error(tmp_path, make, match):
    path = tmp_path / "bad.npz"
    make(path)
    with pytest.raises(DemoFileError, match=match) as info:
        load_demos(path)
    assert str(path) in str(info.value) and "expected" in str(info.value)
    assert isinstance(info.value, ValueError) and isinstance(info.value, HRIError)


def test_missing_and_truncated_files(tmp_path):
    with pytest.raises(ValueError, match="no such file"):
        load_demos(tmp_path / "nope.npz")
    d = record_grid_demos("grid/fetch-v0", 2, seed=1)
    path = save_demos(tmp_path / "ok.npz", d.features, d.phases, d.meta)
    data = path.read_bytes()
    cut = tmp_path / "cut.npz"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match="cut.npz"):
        load_demos(cut)
    assert zipfile.is_zipfile(path)


def test_segments_json_is_json_and_consistent():
    d = record_grid_demos("grid/put-v0", 6, seed=2, noise=0.1)
    seg = HMMSegmenter(random_state=0)
    out = segments_json(seg, d.features, d.phases)
    text = json.dumps(out)  # serialisable
    back = json.loads(text)
    assert back["n_states"] == seg.n_states_ == 2
    assert back["format"] == "hri-segments"
    for demo, f in zip(back["demos"], d.features, strict=True):
        assert demo["n_steps"] == len(f) == len(demo["labels"])
        assert demo["boundaries"] == seg.boundaries(f)
        assert demo["segments"][0]["start"] == 0 and demo["segments"][-1]["end"] == len(f)
    assert back["scores_vs_phases"]["f1"] == 1.0


def test_segment_file_writes_json(tmp_path):
    from agents.imitation.segments import segment_file

    d = record_grid_demos("grid/sort-v0", 8, seed=4, scene_options={"max_cycles": 300}, noise=0.1)
    src = save_demos(tmp_path / "sort.npz", d.features, d.phases, d.meta)
    out = segment_file(src, tmp_path / "out" / "segments.json", seed=0)
    data = json.loads(out.read_text())
    print("segment_file:", data["n_states"], "states, F1", data["scores_vs_phases"]["f1"])
    assert data["n_states"] == 6 and data["scores_vs_phases"]["f1"] >= 0.9
    assert data["source"]["meta"]["scene_id"] == "grid/sort-v0"
    fixed = json.loads(segment_file(src, tmp_path / "three.json", n_states=3).read_text())
    assert fixed["n_states"] == 3
    with pytest.raises(DemoFileError):
        segment_file(tmp_path / "missing.npz", tmp_path / "x.json")


def test_imitation_never_imports_tutors():
    """Agents know only what they perceive: the recorder's oracle lives here, not in tutors/."""
    import subprocess
    import sys

    mods = "demos features gmr grid_study metrics segmentation segments".split()  # bc: torch only
    code = (
        "import sys\n"
        + "".join(f"import agents.imitation.{m}\n" for m in mods)
        + "from agents.imitation.demos import record_grid_demos\n"
        + "record_grid_demos('grid/fetch-v0', 1, 0)\n"
        + "bad = sorted(m for m in sys.modules if m == 'tutors' or m.startswith('tutors.'))\n"
        + "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
