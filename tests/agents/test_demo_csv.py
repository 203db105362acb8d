"""CSV demonstrations (agents.imitation.demo_csv): another recorder's tables, read as ours.

The grid recordings written as another lab's recorder would write them -- a jittered clock,
dropouts, a directory of files or one file with a ``demo`` column -- must segment as well as
the same recordings saved as ``.npz``; bad tables get one error line naming file, row, column.
"""

from __future__ import annotations

import csv
import json
import re
from pathlib import Path

import numpy as np
import pytest

from agents.imitation.demo_csv import load_csv_demos
from agents.imitation.demos import DemoFileError, record_grid_demos, save_demos
from hri.cli import main


@pytest.fixture(scope="module")
def grid_demos():
    return record_grid_demos(
        "grid/sort-v0", n=6, seed=0, scene_options={"max_cycles": 300}, noise=0.1
    )


def _write(path: Path, header: list[str], rows: list[list]) -> Path:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    return path


def _as_csv_dir(demos, out: Path, *, jitter: float, drop: float, seed: int = 0) -> Path:
    """One CSV per demonstration, at about 10 Hz with a jittered clock and dropouts."""
    rng = np.random.default_rng(seed)
    out.mkdir()
    for i, (x, p) in enumerate(zip(demos.features, demos.phases, strict=True)):
        t = np.cumsum(rng.uniform(0.1 - jitter, 0.1 + jitter, len(x)))
        rows = [
            [f"{t[k]:.4f}"]
            + ["" if rng.random() < drop else f"{v:.3f}" for v in x[k]]
            + [int(p[k])]
            for k in range(len(x))
        ]
        _write(out / f"demo_{i:02d}.csv", ["time", "x", "y", "holding", "phase"], rows)
    return out


def _segment(capsys, src: Path, out: Path) -> dict:
    assert main(["segment", str(src), "--out", str(out)]) == 0, capsys.readouterr().err
    return json.loads(out.read_text())


def test_a_jittered_clock_with_dropouts_segments_as_the_npz_does(grid_demos, tmp_path, capsys):
    npz = save_demos(tmp_path / "d.npz", grid_demos.features, grid_demos.phases)
    ref = _segment(capsys, npz, tmp_path / "ref.json")
    src = _as_csv_dir(grid_demos, tmp_path / "csv", jitter=0.02, drop=0.03)
    got = _segment(capsys, src, tmp_path / "got.json")
    assert ref["scores_vs_phases"]["f1"] >= 0.95
    assert got["n_states"] == ref["n_states"]
    assert got["scores_vs_phases"]["f1"] >= ref["scores_vs_phases"]["f1"] - 0.05
    assert got["scores_vs_phases"]["ari"] >= 0.9
    assert sum(got["source"]["meta"]["filled"]) > 0  # the dropouts were there and filled


def test_resampling_holds_discrete_columns_and_interpolates_continuous_ones(tmp_path):
    # samples at t = 0, 0.1, 0.3, 0.4: the median step 0.1 adds t = 0.2
    path = _write(
        tmp_path / "a.csv",
        ["t", "pos", "cell", "phase"],
        [[0.0, 0.0, 1, 0], [0.1, 1.0, 1, 0], [0.3, 3.0, 2, 1], [0.4, "", 2, 1]],
    )
    demos, phases, meta = load_csv_demos(path)
    np.testing.assert_allclose(demos[0][:, 0], [0.0, 1.0, 2.0, 3.0, 3.0])  # gap: nearest at the end
    np.testing.assert_array_equal(demos[0][:, 1], [1, 1, 1, 2, 2])  # held, never 1.5
    np.testing.assert_array_equal(phases[0], [0, 0, 0, 1, 1])
    assert meta["time_step"] == [pytest.approx(0.1)]
    assert meta["feature_names"] == ["pos", "cell"]
    assert meta["filled"] == [1]


@pytest.mark.parametrize(
    ("name", "scale"),
    [("timestamp_ms", 1e3), ("Time [us]", 1e6), ("%time", 1e9), ("t (s)", 1.0), ("secs", 1.0)],
)
def test_a_time_column_is_known_by_its_usual_names_and_read_in_its_unit(tmp_path, name, scale):
    # samples at 0, 0.1, 0.3, 0.4 s written in the column's unit: a time column, never a feature
    rows = [[round(t * scale, 6), v] for t, v in ((0.0, 0.0), (0.1, 1.0), (0.3, 3.0), (0.4, 4.0))]
    demos, _, meta = load_csv_demos(_write(tmp_path / "u.csv", [name, "pos"], rows))
    assert meta["feature_names"] == ["pos"]
    assert meta["time_step"] == [pytest.approx(0.1)]
    np.testing.assert_allclose(demos[0][:, 0], [0.0, 1.0, 2.0, 3.0, 4.0])


def test_a_column_that_only_starts_like_a_time_is_a_feature(tmp_path):
    rows = [[0, 5, 1.0], [1, 6, 2.0], [2, 7, 4.0]]
    _, _, meta = load_csv_demos(_write(tmp_path / "f.csv", ["time_zone", "tx", "pos"], rows))
    assert meta["feature_names"] == ["time_zone", "tx", "pos"]
    assert meta["time_step"] == [0.0]


def test_a_demo_column_splits_one_file_in_order_of_appearance(tmp_path):
    path = _write(
        tmp_path / "s.csv",
        ["demo", "a", "b"],
        [[7, 1, 1], [7, 2, 2], [3, 5, 5], [3, 6, 6], [3, 7, 7]],
    )
    demos, phases, _ = load_csv_demos(path)
    assert phases is None
    assert [d.shape for d in demos] == [(2, 2), (3, 2)]
    np.testing.assert_array_equal(demos[1][:, 0], [5, 6, 7])


BAD = {
    "no header": ("1,2,3\n4,5,6\n", r"row 1: the first row is numbers"),
    "a word": ("x,y\n1,2\n3,abc\n", r"row 3: column 'y': 'abc' is not a number"),
    "short row": ("x,y\n1,2\n3\n", r"row 3: 1 cells, but the header names 2"),
    "time backwards": (
        "time,x\n0,1\n0.2,2\n0.1,3\n",
        r"time does not increase \(from 0\.2 to 0\.1\)",
    ),
    "an empty feature": ("x,y\n1,\n2,\n", r"feature 'y' has no value at all"),
    "fractional phase": (
        "x,phase\n1,0\n2,0.5\n",
        r"row 3: column 'phase': phases must be integers",
    ),
    "only a time column": ("time\n0\n1\n", r"no feature column"),
    "header only": ("x,y\n", r"a header but no samples"),
    "infinite": ("x\n1\ninf\n", r"row 3: column 'x': an infinite value"),
    "repeated name": ("x,x\n1,2\n", r"repeated column name"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_tables_get_one_error_line_naming_file_row_and_column(case, tmp_path, capsys):
    text, pattern = BAD[case]
    path = tmp_path / "bad.csv"
    path.write_text(text)
    out = tmp_path / "o" / "s.json"
    rc = main(["segment", str(path), "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "bad.csv" in lines[0], err
    assert re.search(pattern, lines[0]), lines[0]
    assert not out.exists()


def test_files_of_one_directory_must_agree(tmp_path):
    d = tmp_path / "rec"
    d.mkdir()
    _write(d / "a.csv", ["x", "y"], [[1, 2]])
    _write(d / "b.csv", ["x", "z"], [[1, 2]])
    with pytest.raises(DemoFileError, match=r"b\.csv: feature columns \['x', 'z'\] differ"):
        load_csv_demos(d)
    with pytest.raises(DemoFileError, match=r"holds no \.csv, \.tsv or \.txt file"):
        (tmp_path / "empty").mkdir()
        load_csv_demos(tmp_path / "empty")


def test_naming_the_position_columns_mends_a_recording_of_positions_only(tmp_path, capsys):
    # every column of the via-point recordings is a position: the convention (all columns
    # but the last are positions, the last is state) models y as a level, misses boundaries
    from agents.imitation.synthetic import make_set

    ds = make_set("via_points", 6, 0)
    rec = tmp_path / "rec"
    rec.mkdir()
    for i, (x, p) in enumerate(zip(ds.demos, ds.phases, strict=True)):
        rows = [[f"{v:.5f}" for v in x[k]] + [int(p[k])] for k in range(len(x))]
        _write(rec / f"d{i}.csv", ["x", "y", "phase"], rows)
    n = str(int(ds.phases[0].max()) + 1)
    out = tmp_path / "s.json"
    # the convention (the last column is state), as a column of state would be named
    argv = ["segment", str(rec), "--out", str(out), "--n-states", n, "--position-columns", "x"]
    assert main(argv) == 0
    default = json.loads(out.read_text())["scores_vs_phases"]["ari"]
    assert main(argv[:-2]) == 0  # unnamed: the y column moves with x, so it is a position too
    inferred = json.loads(out.read_text())["scores_vs_phases"]["ari"]
    argv = ["segment", str(rec), "--out", str(out), "--n-states", n, "--position-columns", "x,y"]
    assert main(argv) == 0
    named = json.loads(out.read_text())["scores_vs_phases"]["ari"]
    assert main([*argv[:-1], "0,1"]) == 0  # indices name the same columns
    assert json.loads(out.read_text())["scores_vs_phases"]["ari"] == named
    # the agreement with the true phases (ARI; the boundary F1 within 2 steps is harsh at
    # 100 Hz): 0.04 by default, 0.94 with the columns named
    assert default < 0.2 and named > 0.9 and inferred == named, (default, named, inferred)


@pytest.mark.parametrize(
    ("columns", "error"),
    [
        ("x,z", r"position column 'z': expected one of the names \['x', 'y'\] or indices 0\.\.1"),
        ("x,x", r"name a column twice"),
        ("x,,y", r"--position-columns 'x,,y': expected comma-separated"),
        ("5", r"position column '5'"),
    ],
)
def test_bad_position_columns_are_named(tmp_path, capsys, columns, error):
    path = _write(tmp_path / "a.csv", ["x", "y"], [[0, 0], [1, 1], [2, 1], [3, 0]])
    out = tmp_path / "s.json"
    rc = main(["segment", str(path), "--out", str(out), "--position-columns", columns])
    err = capsys.readouterr().err
    assert rc == 2 and "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert re.search(error, err), err
    assert not out.exists()


def test_a_segmenter_plugin_without_position_columns_is_called_as_before(tmp_path, capsys):
    from hri import registry

    calls = []

    def plain(demos, out, *, n_states, seed):  # the plugin contract before --position-columns
        calls.append(demos)
        Path(out).write_text("{}")
        return out

    path = _write(tmp_path / "a.csv", ["x", "y"], [[0, 0], [1, 1]])
    registry.register("hri.segmenters", "plain", plain)
    try:
        assert (
            main(["segment", str(path), "--out", str(tmp_path / "s.json"), "--method", "plain"])
            == 0
        )
        argv = ["segment", str(path), "--out", str(tmp_path / "t.json"), "--method", "plain"]
        assert main([*argv, "--position-columns", "x"]) == 2
    finally:
        registry.unregister("hri.segmenters", "plain")
    assert "segmenter 'plain' does not take --position-columns" in capsys.readouterr().err
    assert len(calls) == 1 and not (tmp_path / "t.json").exists()


def test_a_spreadsheet_export_with_semicolons_and_decimal_commas_reads_as_the_dot_table(tmp_path):
    rng = np.random.default_rng(3)
    t = np.arange(40) * 0.05
    x = np.c_[np.sin(t), rng.normal(0, 0.1, 40).cumsum()]
    dots = _write(
        tmp_path / "dots.csv",
        ["time", "x", "y"],
        [[a, b, c] for a, b, c in zip(t, *x.T, strict=True)],
    )
    lines = ["time;x;y"] + [
        ";".join(repr(float(v)).replace(".", ",") for v in row) for row in np.c_[t, x]
    ]
    (tmp_path / "excel.csv").write_text("\n".join(lines) + "\n")
    got, _, meta = load_csv_demos(tmp_path / "excel.csv")
    want, _, _ = load_csv_demos(dots)
    assert meta["feature_names"] == ["x", "y"]
    np.testing.assert_array_equal(got[0], want[0])


def test_a_decimal_comma_is_not_read_where_the_comma_separates_cells(tmp_path, capsys):
    (tmp_path / "quoted.csv").write_text('time,x\n0.0,"0,5"\n0.1,"0,7"\n')
    with pytest.raises(
        DemoFileError, match=r"quoted.csv: row 2: column 'x': '0,5' is not a number"
    ):
        load_csv_demos(tmp_path / "quoted.csv")


@pytest.mark.parametrize("suffix", [".tsv", ".txt"])
def test_tab_separated_tables_are_read_as_tables_alone_and_in_a_directory(tmp_path, suffix, capsys):
    from agents.imitation.segments import read_demonstrations

    rows = [[0.1 * i, float(i > 10), 2.0 * (i > 20)] for i in range(30)]
    lines = ["t\tx\ty"] + ["\t".join(str(v) for v in r) for r in rows]
    folder = tmp_path / "recordings"
    folder.mkdir()
    for name in ("a", "b"):
        (folder / f"{name}{suffix}").write_text("\n".join(lines) + "\n")
    demos, _, meta = read_demonstrations(folder / f"a{suffix}")
    assert len(demos) == 1 and demos[0].shape == (30, 2) and meta["feature_names"] == ["x", "y"]
    demos, _, meta = read_demonstrations(folder)
    assert len(demos) == 2 and meta["files"] == [
        str(folder / f"a{suffix}"),
        str(folder / f"b{suffix}"),
    ]
    assert main(["segment", str(folder / f"a{suffix}"), "--out", str(tmp_path / "s.json")]) == 0


@pytest.mark.parametrize(
    ("text", "names", "first"),
    [
        ('"pos,x";"pos,y";phase\n0,5;1,5;0\n0,6;1,6;1\n', ["pos,x", "pos,y"], [0.5, 1.5]),
        ("force, N;b\n0,5;1\n0,6;2\n", ["force, N", "b"], [0.5, 1.0]),  # a tie: not the comma
        ("name with, comma\tb\n0,5\t1\n0,6\t2\n", ["name with, comma", "b"], [0.5, 1.0]),
        ("# x y\n1.0e+00 2.0e+00\n3.0e+00 4.0e+00\n", ["x", "y"], [1.0, 2.0]),  # numpy.savetxt
        ("x\n0,5\n0,7\n", ["x"], [0.5]),  # one column with decimal commas
        ("time_usec,x\n1000,1\n2000,2\n3000,3\n", ["x"], [1.0]),  # MAVLink's microseconds
    ],
)
def test_other_tools_tables_are_read_with_their_separator_and_names(tmp_path, text, names, first):
    path = tmp_path / "t.txt"
    path.write_text(text)
    demos, _, meta = load_csv_demos(path)
    assert meta["feature_names"] == names
    np.testing.assert_allclose(demos[0][0], first)


@pytest.mark.parametrize(
    ("text", "error"),
    [
        ("0,5;1,5\n0,6;1,6\n", r"row 1: the first row is numbers, not a header"),
        ("t,x\n0,1\n,2\n0.2,3\n", r"the time column has an empty cell \(row 3\)"),
    ],
)
def test_a_headerless_export_and_a_missing_time_are_named_where_they_are(tmp_path, text, error):
    (tmp_path / "t.csv").write_text(text)
    with pytest.raises(DemoFileError, match=error):
        load_csv_demos(tmp_path / "t.csv")


def test_two_time_columns_are_refused_and_a_clock_feature_is_warned_of(tmp_path):
    # 'time' and 't' both: 't' became a position feature; 'elapsed_time' (a clock under a
    # name that is not a time column's) too, silently, and it changed the segmentation
    import warnings

    clock = [f"{i * 0.1:.1f}" for i in range(40)]
    x = [f"{np.sin(i / 5):.4f}" for i in range(40)]
    (tmp_path / "two.csv").write_text(
        "time,t,x\n" + "".join(f"{c},{c},{v}\n" for c, v in zip(clock, x, strict=True))
    )
    with pytest.raises(DemoFileError, match=r"two\.csv: two time columns, 'time' and 't'"):
        load_csv_demos(tmp_path / "two.csv")
    (tmp_path / "el.csv").write_text(
        "elapsed_time,x\n" + "".join(f"{c},{v}\n" for c, v in zip(clock, x, strict=True))
    )
    with pytest.warns(UserWarning, match=r"column 'elapsed_time' only increases, like a clock"):
        _, _, meta = load_csv_demos(tmp_path / "el.csv")
    assert meta["feature_names"] == ["elapsed_time", "x"]  # still read, as before
    (tmp_path / "ok.csv").write_text(
        "time,x\n" + "".join(f"{c},{v}\n" for c, v in zip(clock, x, strict=True))
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_csv_demos(tmp_path / "ok.csv")  # a real time column: no warning
