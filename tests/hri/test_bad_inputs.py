"""A table of bad inputs (issue 14): scenario files, study specs, demonstration files,
CLI flags and the Python API.

Every CLI case asserts exit status 2, one ``error:`` line on stderr (no traceback)
that names the file and the key, and that nothing was written. The memory cases
run in one subprocess under ``resource.setrlimit(RLIMIT_AS)``, so a regression
fails the test instead of exhausting the machine.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import numpy as np
import pytest

from hri import registry
from hri.cli import main
from hri.errors import HRIError, PluginLoadError, ScenarioError, UnknownPluginError

SCENE = '[scene]\nid = "grid/fetch-v0"\n'
TINY = 'name = "tiny"\n' + SCENE + "[budget]\npractice_episodes = 2\nmax_steps = 5\n"


@pytest.fixture(autouse=True)
def _no_import_opt_in(monkeypatch):
    # main([..., "--allow-import"]) sets the variable in this process: setenv first, so
    # that monkeypatch records it as absent and removes it again after the test
    monkeypatch.setenv(registry.ALLOW_IMPORT_ENV, "0")
    monkeypatch.delenv(registry.ALLOW_IMPORT_ENV)


def one_error_line(capsys, rc: int, pattern: str, *, code: int = 2) -> str:
    err = capsys.readouterr().err
    assert rc == code, err
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert re.search(r"^(hri (eval|report): )?error: ", lines[0]), lines[0]
    assert re.search(pattern, lines[0]), lines[0]
    return lines[0]


# -- scenario files (hri run) ----------------------------------------------------------------

BIG = 10**12
SCENARIOS = {
    "name escapes": ('name = "../../escaped"\n' + SCENE, r"name: must be letters"),
    "name with NUL": ('name = "a\\u0000b"\n' + SCENE, r"name: must be letters"),
    "name 300 chars": (f'name = "{"x" * 300}"\n' + SCENE, r"name: must be letters"),
    "name empty": ('name = ""\n' + SCENE, r"name: must be letters"),
    "name with slash": ('name = "a/b"\n' + SCENE, r"name: must be letters"),
    "negative listed seed": (SCENE + "[seeds]\nlist = [-1]\n", r"seeds\.list: seeds must be in"),
    "empty seed list": (SCENE + "[seeds]\nlist = []\n", r"seeds\.list: "),
    "seed listed twice": (
        SCENE + "[seeds]\nlist = [1, 1]\n",
        r"seeds\.list: a seed is listed twice",
    ),
    "seed start 2**64": (SCENE + f"[seeds]\nstart = {2**64}\n", r"seeds\.start: .*less than"),
    "last seed past 2**32": (
        SCENE + f"[seeds]\nstart = {2**32 - 1}\nn = 2\n",
        r"seeds: start \+ n - 1 must be at most",
    ),
    "a million seeds": (SCENE + "[seeds]\nn = 1000000\n", r"seeds\.n: .*less than or equal"),
    "unknown placeholder": (
        SCENE + '[output]\ndir = "runs/{foo}"\n',
        r"output\.dir: unknown placeholder \{foo\}",
    ),
    "attribute placeholder": (
        SCENE + '[output]\ndir = "runs/{name.__class__}"\n',
        r"output\.dir: unknown placeholder",
    ),
    "lone brace": (SCENE + '[output]\ndir = "runs/{"\n', r"output\.dir: Single '\{'"),
    "empty output dir": (SCENE + '[output]\ndir = ""\n', r"output\.dir: "),
    "NUL in output dir": (SCENE + '[output]\ndir = "runs/a\\u0000b"\n', r"output\.dir: .*NUL"),
    "10**12 practice episodes": (
        SCENE + f"[budget]\npractice_episodes = {BIG}\n",
        r"budget\.practice_episodes: .*less than or equal to 100000",
    ),
    "10**9 demo episodes": (
        SCENE + "[budget]\ndemo_episodes = 1000000000\n",
        r"budget\.demo_episodes: .*less than or equal",
    ),
    "10**9 max steps": (
        SCENE + "[budget]\nmax_steps = 1000000000\n",
        r"budget\.max_steps: .*less than or equal",
    ),
    "no episodes": (
        SCENE + "[budget]\npractice_episodes = 0\n",
        r"budget: .*must be at least 1",
    ),
    "module id runs an import": (
        SCENE + '[[tutors]]\nid = "this:s"\n',
        r"tutors\.0\.id: tutor 'this:s' names a Python module.*--allow-import",
    ),
    "scene id os:system": (
        '[scene]\nid = "os:system"\n',
        r"scene\.id: scene 'os:system' names a Python module",
    ),
    "learner id os:getcwd": (
        SCENE + '[learner]\nid = "os:getcwd"\n',
        r"learner\.id: learner 'os:getcwd' names a Python module",
    ),
    "target not an object": (
        SCENE.replace("\n", '\noptions = { target = "purple unicorn" }\n', 1).replace(
            '"grid/fetch-v0"\n', '"grid/fetch-v0"', 1
        ),
        r"scene\.options: .*purple unicorn",
    ),
    "17 tutors": (SCENE + '[[tutors]]\nid = "silent"\n' * 17, r"tutors: .*at most 16"),
    "consistency 1.5": (
        SCENE + '[[tutors]]\nid = "human"\nparams = { consistency = 1.5 }\n',
        r"tutors\.0\.params\.consistency: ",
    ),
    "when sometimes": (
        SCENE + '[[tutors]]\nid = "silent"\nwhen = "sometimes"\n',
        r"tutors\.0\.when: ",
    ),
    "huge description": (f'description = "{"d" * 20000}"\n' + SCENE, r"description: "),
    "n_tutors given": (
        '[scene]\nid = "grid/fetch-v0"\noptions = { n_tutors = 3 }\n',
        r"scene\.options\.n_tutors: set by",
    ),
    "invalid TOML": ("[scene\n", r"invalid TOML"),
    "nested 100000 deep": (
        SCENE + "[learner]\nparams = { x = " + "[" * 100_000 + "]" * 100_000 + " }\n",
        r"s\.toml: nested more than 32 levels deep",
    ),
    "nested 40 deep": (
        SCENE + "[learner]\nparams = { x = " + "[" * 40 + "]" * 40 + " }\n",
        r"learner\.params\.x\.0\.0.*: nested more than 32 levels deep",
    ),
    "unknown key": (SCENE + "[budgett]\n", r"budgett: unknown key"),
    "a learner param misspelt": (
        SCENE + '[learner]\nid = "tabular"\nparams = { alhpa = 0.1 }\n',
        r"learner\.params\.alhpa: unknown parameter; allowed: .*alpha",
    ),
    "a param of a learner that takes none": (
        SCENE + '[learner]\nid = "random"\nparams = { eps = 0.1 }\n',
        r"learner\.params\.eps: unknown parameter; this takes no parameters$",
    ),
    "q_init nan": (
        SCENE + '[learner]\nid = "tabular"\nparams = { q_init = nan }\n',
        r"learner\.params\.q_init: expected a finite number, not nan",
    ),
    "beta inf": (
        SCENE + '[learner]\nid = "combined"\nparams = { beta = inf }\n',
        r"learner\.params\.beta: expected a finite number, not inf",
    ),
    "point_noise -inf": (
        SCENE + '[[tutors]]\nid = "human"\nparams = { point_noise = -inf }\n',
        r"tutors\.0\.params\.point_noise: expected a finite number, not -inf",
    ),
    "params_file /dev/zero": (
        SCENE + '[[tutors]]\nid = "human"\nparams_file = "/dev/zero"\n',
        r"tutors\.0\.params_file: /dev/zero is not a regular file",  # it said 'does not exist'
    ),
    "params_file empty": (
        SCENE + '[[tutors]]\nid = "human"\nparams_file = ""\n',
        r"tutors\.0\.params_file: expected a file name$",  # it said '.../s is a directory'
    ),
    "max_cycles 1e9": (
        SCENE.replace("\n", '\noptions = { max_cycles = 1000000000 }\n', 1).replace(
            '"grid/fetch-v0"\n', '"grid/fetch-v0"', 1
        ),
        r"scene\.options\.max_cycles: .*1000000",  # it planned ~138,889 hours without --yes
    ),
    "a scene option misspelt": (
        SCENE + "[scene.options]\nlayuot = 1\n",
        r"scene\.options\.layuot: unknown option; allowed: ",
    ),
}


@pytest.mark.parametrize("case", sorted(SCENARIOS))
def test_bad_scenario_file(case, tmp_path, capsys):
    text, pattern = SCENARIOS[case]
    path = tmp_path / "s.toml"
    path.write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    rc = main(["run", str(path), "--out", str(out), "-q"])
    line = one_error_line(capsys, rc, pattern)
    assert "s.toml" in line
    assert not out.exists()


def test_a_module_id_with_the_opt_in_must_still_be_of_the_right_kind(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(SCENE + '[learner]\nid = "os:getcwd"\n')
    rc = main(["run", str(path), "--out", str(tmp_path / "out"), "--allow-import"])
    one_error_line(capsys, rc, r"learner\.id: learner 'os:getcwd': expected a subclass of")
    path.write_text('[scene]\nid = "os:system"\n')
    rc = main(["run", str(path), "--out", str(tmp_path / "out"), "--allow-import"])
    one_error_line(capsys, rc, r"scene\.id: scene 'os:system': expected a hri\.scenes\.spec\.")
    assert not (tmp_path / "out").exists()


def test_file_level_problems(tmp_path, capsys):
    out = tmp_path / "out"
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbf" + (SCENE + "[budgett]\n").encode())
    one_error_line(
        capsys, main(["run", str(bom), "--out", str(out)]), r"bom\.toml: budgett: unknown key"
    )
    huge = tmp_path / "huge.toml"
    huge.write_text(SCENE + "#" * 2_000_000 + "\n")
    one_error_line(
        capsys, main(["run", str(huge), "--out", str(out)]), r"huge\.toml: \d+ bytes; .*at most"
    )
    stem = tmp_path / "my scenario.toml"
    stem.write_text(SCENE)
    one_error_line(
        capsys, main(["run", str(stem), "--out", str(out)]), r"name: the file name 'my scenario'"
    )
    binary = tmp_path / "b.toml"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    one_error_line(capsys, main(["run", str(binary), "--out", str(out)]), r"b\.toml: not a UTF-8")
    one_error_line(
        capsys,
        main(["run", str(tmp_path), "--out", str(out)]),
        r"no such file \(it is a directory\)",
    )
    assert not out.exists()


# -- study specs (hri eval) -------------------------------------------------------------------


def _study(tmp_path: Path, body: str, scenario: str = TINY) -> Path:
    (tmp_path / "tiny.toml").write_text(scenario)
    spec = tmp_path / "study.toml"
    spec.write_text('name = "st"\nscenarios = ["tiny.toml"]\n' + body, encoding="utf-8")
    return spec


def _values(n: int) -> str:
    return "[" + ", ".join(str(i) for i in range(n)) + "]"


STUDIES = {
    "n_bootstrap 10**9": (
        "seeds = { n = 1 }\n[report]\nn_bootstrap = 1000000000\n",
        r"report\.n_bootstrap: ",
    ),
    "criterion window 10**9": (
        "seeds = { n = 1 }\n[report]\ncriterion_window = 1000000000\n",
        r"report\.criterion_window: ",
    ),
    "1001 grid values": (
        f'seeds = {{ n = 1 }}\n[grid]\n"learner.params.x" = {_values(1001)}\n',
        r"grid: .*1001 values; at most 1000",
    ),
    "1000 x 1000 grid": (
        f'seeds = {{ n = 1 }}\n[grid]\n"a.b" = {_values(1000)}\n"c.d" = {_values(1000)}\n',
        r"grid: the study has 1000000 cells",
    ),
    "200000 runs": (
        'seeds = { n = 100000 }\n[grid]\n"budget.max_steps" = [5, 6]\n',
        r"the study has 200000 runs .*at most 100000",
    ),
    "6000 runs without --yes": (
        'seeds = { n = 3000 }\n[grid]\n"budget.max_steps" = [5, 6]\n',
        r"6000 runs .*give --yes",
    ),
    "20M episodes": (
        'seeds = { n = 200 }\n[overrides]\n"budget.practice_episodes" = 100000\n',
        r"the study's 200 runs allow 20000000 episodes; at most 10000000",
    ),
    "2M episodes without --yes": (
        'seeds = { n = 20 }\n[overrides]\n"budget.practice_episodes" = 100000\n',
        r"allow 2000000 episodes, more than 1000000: give --yes",
    ),
    "override nested 40 deep": (
        'seeds = { n = 1 }\n[overrides]\n"learner.params" = { x = ' + "[" * 40 + "]" * 40 + " }\n",
        r"study\.toml: overrides\.learner\.params\.x\.0.*: nested more than 32",
    ),
    "negative seed": ("seeds = { list = [-1] }\n", r"seeds: seeds must be in"),
    "seed 2**64": (f"seeds = {{ n = 1, start = {2**64} }}\n", r"seeds\.start: "),
    "name escapes": ("seeds = { n = 1 }\n", r"name: must be letters"),
    "no scenarios": ("seeds = { n = 1 }\n", r"scenarios: "),
    "missing scenario": ("seeds = { n = 1 }\n", r"scenarios: cannot read .*missing\.toml"),
    "bad key path": (
        'seeds = { n = 1 }\n[overrides]\n"budget..x" = 1\n',
        r"overrides: .*not a dotted key path",
    ),
    "override 10**12 episodes": (
        f'seeds = {{ n = 1 }}\n[overrides]\n"budget.practice_episodes" = {BIG}\n',
        r"budget\.practice_episodes: .*less than or equal",
    ),
    "override scene id os:system": (
        'seeds = { n = 1 }\n[overrides]\n"scene.id" = "os:system"\n',
        r"scene\.id: scene 'os:system' names a Python module",
    ),
    "NUL in output": ('seeds = { n = 1 }\noutput = "a\\u0000b"\n', r"output: .*NUL"),
    "typo in a condition": (
        'seeds = { n = 1 }\n[[conditions]]\nname = "a"\nsett = {}\n',
        r"conditions\.0\.sett: unknown key",
    ),
    "scenario name escapes": ("seeds = { n = 1 }\n", r"name: must be letters"),
}


@pytest.mark.parametrize("case", sorted(STUDIES))
def test_bad_study_spec(case, tmp_path, capsys):
    body, pattern = STUDIES[case]
    spec = _study(tmp_path, body)
    text = spec.read_text()
    if case == "name escapes":
        spec.write_text(text.replace('name = "st"', 'name = "../../st"'))
    elif case == "no scenarios":
        spec.write_text(text.replace('["tiny.toml"]', "[]"))
    elif case == "missing scenario":
        spec.write_text(text.replace("tiny.toml", "missing.toml"))
    elif case == "scenario name escapes":
        (tmp_path / "tiny.toml").write_text(TINY.replace('"tiny"', '"../../x"'))
    out = tmp_path / "out"
    rc = main(["eval", str(spec), "--out", str(out)])
    line = one_error_line(capsys, rc, pattern)
    assert "study.toml" in line or "tiny.toml" in line
    assert not out.exists()


# -- demonstration files (hri segment) --------------------------------------------------------


def _npy_bytes(shape: tuple[int, ...], dtype: str = "<f8", data: bytes = b"") -> bytes:
    """A .npy member whose header declares ``shape`` whatever ``data`` holds."""
    header = {"descr": dtype, "fortran_order": False, "shape": shape}
    import io

    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, header)
    return buf.getvalue() + data


def _meta(n: int = 1, phases: bool = False) -> np.ndarray:
    return np.array(
        json.dumps(
            {"format": "hri-demonstrations", "version": 1, "n_demos": n, "has_phases": phases}
        )
    )


def _zip(path: Path, members: dict[str, bytes | np.ndarray]) -> Path:
    import io

    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, value in members.items():
            if isinstance(value, np.ndarray):
                buf = io.BytesIO()
                np.lib.format.write_array(buf, value, allow_pickle=False)
                value = buf.getvalue()
            zf.writestr(name + ".npy", value)
    return path


DEMOS = {
    "zero rows": ({"features_0": np.zeros((0, 3))}, r"'features_0' has shape \(0, 3\)"),
    "one row gives NaN scores": (
        {"features_0": np.zeros((1, 3))},
        r"produced no valid JSON|segmenter 'hmm': .*fewer than",
    ),
    "unused extra member": (
        {"features_0": np.zeros((4, 3)), "extra": np.zeros(10)},
        r"unexpected member 'extra\.npy'",
    ),
    "header claims 333M x 3": (
        {"features_0": _npy_bytes((333_000_000, 3), data=b"\0" * 4096)},
        r"member 'features_0' cannot be read: declares shape \(333000000, 3\)",
    ),
    "5000 features": ({"features_0": np.zeros((1, 5000))}, r"'features_0' has shape \(1, 5000\)"),
    "n_demos 10**9": (
        {
            "meta": np.array(
                json.dumps({"format": "hri-demonstrations", "version": 1, "n_demos": 10**9})
            )
        },
        r"'n_demos' is 1000000000",
    ),
    "member beyond n_demos": (
        {"features_0": np.zeros((2, 3)), "features_1": np.zeros((2, 3))},
        r"unexpected member 'features_1'",
    ),
    "missing member": (
        {"meta": _meta(2), "features_0": np.zeros((2, 3))},
        r"missing array 'features_1'",
    ),
    "object member": (
        {"features_0": _npy_bytes((1, 1), "|O", b"\0" * 8)},
        r"features_0' cannot be read: .*Python objects",
    ),
    "phases of wrong length": (
        {"meta": _meta(1, True), "features_0": np.zeros((3, 2)), "phases_0": np.zeros(5, int)},
        r"'phases_0' has shape \(5,\)",
    ),
    "string features": (
        {"features_0": np.array([["a"]])},
        r"'features_0' has shape \(1, 1\) and dtype <U1",
    ),
}


@pytest.mark.parametrize("case", sorted(DEMOS))
def test_bad_demonstrations_file(case, tmp_path, capsys):
    members, pattern = DEMOS[case]
    members = {"meta": _meta(), **members}
    path = _zip(tmp_path / "d.npz", members)
    out = tmp_path / "seg" / "out.json"
    rc = main(["segment", str(path), "--out", str(out)])
    line = one_error_line(capsys, rc, pattern)
    assert "d.npz" in line
    assert not out.exists()


def test_dropouts_in_an_npz_are_filled_as_in_a_table(tmp_path, capsys):
    """save_demos wrote NaN that load_demos then refused, while the CSV reader and the
    Python API fill them as a tracker's dropouts: one file format now reads like the others."""
    from agents.imitation.demos import save_demos
    from agents.imitation.synthetic import make_set

    ds = make_set("pick_place", 6, 0)
    holed = [d.copy() for d in ds.demos]
    for d in holed:  # a lost sample here and there, and one glitch
        d[[7, len(d) // 2], 1] = np.nan
        d[len(d) // 3, 0] = np.inf
    meta = {"position_dims": list(ds.position_dims)}
    for name, data in (("clean", ds.demos), ("holed", holed)):
        save_demos(tmp_path / f"{name}.npz", data, meta=meta)
        out = tmp_path / f"{name}.json"
        assert main(["segment", str(tmp_path / f"{name}.npz"), "--out", str(out)]) == 0
    capsys.readouterr()
    clean, filled = (json.loads((tmp_path / f"{n}.json").read_text()) for n in ("clean", "holed"))
    assert filled["n_states"] == clean["n_states"] >= 3
    for c, f in zip(clean["demos"], filled["demos"], strict=True):
        assert len(c["boundaries"]) == len(f["boundaries"])
        assert max(abs(x - y) for x, y in zip(c["boundaries"], f["boundaries"], strict=True)) <= 2


def test_a_file_of_another_type_is_named_as_such(tmp_path, capsys):
    path = tmp_path / "demos.json"
    path.write_text("{}")
    line = one_error_line(
        capsys,
        main(["segment", str(path), "--out", str(tmp_path / "o.json")]),
        r"a '\.json' file is not read here; expected demonstrations as \.npz",
    )
    assert "BadZipFile" not in line


def test_files_that_are_not_npz(tmp_path, capsys):
    out = tmp_path / "out.json"
    text = tmp_path / "t.npz"
    text.write_text("hello")
    one_error_line(
        capsys, main(["segment", str(text), "--out", str(out)]), r"t\.npz: cannot be read as \.npz"
    )
    npy = tmp_path / "a.npz"
    np.save(tmp_path / "a.npy", np.zeros(3))
    (tmp_path / "a.npy").rename(npy)
    one_error_line(
        capsys, main(["segment", str(npy), "--out", str(out)]), r"a\.npz: a single \.npy array"
    )
    assert not out.exists()


# -- CLI flags --------------------------------------------------------------------------------


@pytest.fixture
def files(tmp_path):
    sc = tmp_path / "tiny.toml"
    sc.write_text(TINY)
    from agents.imitation.demos import save_demos

    demos = save_demos(tmp_path / "d.npz", [np.arange(30.0).reshape(10, 3)])
    spec = _study(tmp_path, "seeds = { n = 1 }\n")
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    bad_target = tmp_path / "bad_target.toml"
    bad_target.write_text(SCENE + '[scene.options]\ntarget = "purple unicorn"\n')
    return {
        "sc": str(sc),
        "demos": str(demos),
        "spec": str(spec),
        "file": str(blocker),
        "bad_target": str(bad_target),
        "tmp": tmp_path,
    }


FLAGS = {
    "run --seeds 0": (
        ["run", "{sc}", "--seeds", "0", "--out", "{tmp}/o"],
        r"--seeds 0: expected 1\.\.",
    ),
    "run --seeds 10**6": (
        ["run", "{sc}", "--seeds", "1000000", "--out", "{tmp}/o"],
        r"--seeds 1000000: expected",
    ),
    "run --out is a file": (
        ["run", "{sc}", "--out", "{file}"],
        r"a_file: output directory is a file",
    ),
    "run --out under a file": (
        ["run", "{sc}", "--out", "{file}/sub"],
        r"a_file is a file, not a directory",
    ),
    "run --out cannot be made": (
        ["run", "{sc}", "--out", "/proc/hri-no/out"],
        r"/proc/hri-no/out: cannot write there",
    ),
    "render --fps 0": (
        ["render", "{sc}", "--out", "{tmp}/o/x.gif", "--fps", "0"],
        r"--fps 0: expected 1\.\.100",
    ),
    "render --fps -5": (["render", "{sc}", "--out", "{tmp}/o/x.gif", "--fps", "-5"], r"--fps -5"),
    "render --seed -1": (
        ["render", "{sc}", "--out", "{tmp}/o/x.gif", "--seed", "-1"],
        r"--seed -1: expected 0\.\.",
    ),
    "render --out png": (
        ["render", "{sc}", "--out", "{tmp}/o/x.png"],
        r"expected a \.gif or \.mp4 file",
    ),
    "render --episode 99": (
        ["render", "{sc}", "--out", "{tmp}/o/x.gif", "--episode", "99"],
        r"--episode 99: the scenario has episodes 0\.\.1",
    ),
    "segment --n-states 0": (
        ["segment", "{demos}", "--out", "{tmp}/o/s.json", "--n-states", "0"],
        r"--n-states 0: expected 1\.\.100",
    ),
    "segment --seed -1": (
        ["segment", "{demos}", "--out", "{tmp}/o/s.json", "--seed", "-1"],
        r"--seed -1",
    ),
    "segment --method os:system": (
        ["segment", "{demos}", "--out", "{tmp}/o/s.json", "--method", "os:system"],
        r"segmenter 'os:system' names a Python module",
    ),
    "segment --method os:system --allow-import": (
        [
            "segment",
            "{demos}",
            "--out",
            "{tmp}/o/s.json",
            "--method",
            "os:system",
            "--allow-import",
        ],
        r"segmenter 'os:system': expected a function",
    ),
    "segment --method nope": (
        ["segment", "{demos}", "--out", "{tmp}/o/s.json", "--method", "nope"],
        r"unknown segmenter 'nope'",
    ),
    "eval --workers 0": (
        ["eval", "{spec}", "--out", "{tmp}/o", "--workers", "0"],
        r"workers must be a positive integer",
    ),
    "eval --workers 100000": (
        ["eval", "{spec}", "--out", "{tmp}/o", "--workers", "100000"],
        r"<= 256, got 100000",
    ),
    "eval --address not a host": (
        ["eval", "{spec}", "--out", "{tmp}/o", "--backend", "ray", "--address", "not a host"],
        r"--address 'not a host': expected HOST:PORT",
    ),
    "eval --address closed port": (
        ["eval", "{spec}", "--out", "{tmp}/o", "--backend", "ray", "--address", "127.0.0.1:9"],
        r"--address 127\.0\.0\.1:9: no Ray cluster answers there within",
    ),
    "eval --address without ray": (
        ["eval", "{spec}", "--out", "{tmp}/o", "--address", "127.0.0.1:9"],
        r"only used with backend 'ray'",
    ),
    "eval --out is a file": (
        ["eval", "{spec}", "--out", "{file}"],
        r"a_file: is a file, not a study",
    ),
    "eval --out under a file": (
        ["eval", "{spec}", "--out", "{file}/sub"],
        r"a_file/sub: cannot use it as the study directory",
    ),
    "eval --out cannot be made": (
        ["eval", "{spec}", "--out", "/proc/hri-no/x"],
        r"/proc/hri-no/x: cannot use it as the study directory",
    ),
    "report of a file": (["report", "{file}"], r"a_file: no study store"),
    "render target not an object": (
        ["render", "{bad_target}", "--out", "{tmp}/o/x.gif"],
        r"bad_target\.toml: scene\.options: .*purple unicorn",
    ),
    "eval --check without a store": (
        ["eval", "{spec}", "--out", "{tmp}/o", "--check"],
        r"no study store",
    ),
}


@pytest.mark.parametrize("case", sorted(FLAGS))
def test_bad_flag(case, files, capsys, monkeypatch):
    monkeypatch.setenv("HRI_RAY_CONNECT_TIMEOUT", "2")
    argv, pattern = FLAGS[case]
    argv = [a.format(**files) for a in argv]
    rc = main(argv)
    one_error_line(capsys, rc, pattern)
    assert not (files["tmp"] / "o").exists()


# -- the Python API ---------------------------------------------------------------------------


def _raises(exc: type[BaseException], pattern: str, fn, *args, **kwargs) -> None:
    with pytest.raises(exc, match=pattern) as info:
        fn(*args, **kwargs)
    assert isinstance(info.value, HRIError)


def test_plugin_objects_must_be_of_their_kind(capfd):
    import hri

    _raises(
        PluginLoadError,
        "expected a hri.scenes.spec.SceneFactory",
        hri.make,
        "os:system",
        command="echo PWNED",
    )
    assert "PWNED" not in capfd.readouterr().out  # validated before anything was called
    _raises(
        PluginLoadError,
        "expected a subclass of hri.learner_api.Learner",
        registry.load,
        "hri.learners",
        "os:getcwd",
    )
    _raises(
        PluginLoadError,
        "tutor 'os:getcwd': expected a class",
        registry.load,
        "hri.tutors",
        "os:getcwd",
    )
    _raises(
        PluginLoadError,
        "segmenter 'os:getcwd': expected a function",
        registry.load,
        "hri.segmenters",
        "os:getcwd",
    )


def test_module_ids_refused_without_the_opt_in():
    from hri.scenario import scenario_from_dict

    _raises(
        UnknownPluginError,
        "names a Python module",
        registry.load,
        "hri.scenes",
        "os:system",
        allow_import=False,
    )
    _raises(
        ScenarioError,
        r"<dict>: scene\.id: .*names a Python module",
        scenario_from_dict,
        {"scene": {"id": "os:system"}},
    )
    _raises(UnknownPluginError, "is not a plugin id", registry.load, "hri.scenes", "a\x00b")
    # the cache does not bypass the refusal: the built-in object loads under its module path
    registry.load("hri.scenes", "hri.scenes.grid:fetch_v0")
    _raises(
        UnknownPluginError,
        "names a Python module",
        registry.load,
        "hri.scenes",
        "hri.scenes.grid:fetch_v0",
        allow_import=False,
    )


def test_the_opt_in_by_environment(monkeypatch):
    from hri.scenario import scenario_from_dict

    monkeypatch.setenv(registry.ALLOW_IMPORT_ENV, "1")
    sc = scenario_from_dict({"scene": {"id": "hri.scenes.grid:fetch_v0"}})
    assert sc.scene.id == "hri.scenes.grid:fetch_v0"


def test_api_errors_for_files_and_stores(tmp_path):
    from agents.imitation.demos import DemoFileError, load_demos
    from hri.eval.store import Store

    path = _zip(tmp_path / "lie.npz", {"meta": _meta(), "features_0": _npy_bytes((333_000_000, 3))})
    _raises(
        DemoFileError,
        r"lie\.npz: member 'features_0' cannot be read: declares shape",
        load_demos,
        path,
    )
    (tmp_path / "empty").mkdir()
    (tmp_path / "empty" / "study.sqlite").write_bytes(b"")
    _raises(
        ScenarioError,
        r"study\.sqlite: is empty \(0 bytes\).*start the study over",
        Store(tmp_path / "empty").connect,
    )
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "study.sqlite").write_bytes(b"not a database at all" * 100)
    _raises(
        ScenarioError, r"study\.sqlite: is not an SQLite database", Store(tmp_path / "junk").connect
    )


# -- nothing written, nothing lost ------------------------------------------------------------


def _snapshot(d: Path) -> dict[str, bytes]:
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


def test_hri_run_refuses_a_changed_scenario_and_a_foreign_directory(tmp_path, capsys):
    sc = tmp_path / "tiny.toml"
    sc.write_text(TINY)
    out = tmp_path / "out"
    assert main(["run", str(sc), "--out", str(out), "-q"]) == 0
    capsys.readouterr()
    before = _snapshot(out)
    sc.write_text(TINY.replace("max_steps = 5", "max_steps = 6"))
    one_error_line(
        capsys,
        main(["run", str(sc), "--out", str(out), "-q"]),
        r"out: holds 1 run\(s\) of another version of scenario 'tiny'.*--force",
    )
    assert _snapshot(out) == before
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "episodes.csv").write_text("mine\n")
    one_error_line(
        capsys,
        main(["run", str(sc), "--out", str(foreign), "-q"]),
        r"holds episodes\.csv but no run\.json",
    )
    assert (foreign / "episodes.csv").read_text() == "mine\n"


def test_hri_run_refuses_a_directory_another_run_holds(tmp_path, capsys):
    import fcntl

    sc = tmp_path / "tiny.toml"
    sc.write_text(TINY)
    out = tmp_path / "out"
    out.mkdir()
    with (out / ".hri-run.lock").open("w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        one_error_line(
            capsys, main(["run", str(sc), "--out", str(out), "-q"]), r"another 'hri run' is writing"
        )
    assert sorted(p.name for p in out.iterdir()) == [".hri-run.lock"]


def _foreign_sqlite() -> bytes:
    import sqlite3
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        conn = sqlite3.connect(Path(d) / "x.sqlite")
        conn.execute("CREATE TABLE study (other TEXT)")
        conn.execute("INSERT INTO study VALUES ('x')")
        conn.commit()
        conn.close()
        return (Path(d) / "x.sqlite").read_bytes()


@pytest.mark.parametrize(
    "content",
    [b"", b"garbage" * 1000, _foreign_sqlite()],
    ids=["empty store", "garbage store", "store of another schema"],
)
@pytest.mark.parametrize("command", ["eval", "report"])
def test_unusable_stores_are_one_line_and_kept(content, command, tmp_path, capsys):
    spec = _study(tmp_path, "seeds = { n = 1 }\n")
    out = tmp_path / "out"
    out.mkdir()
    (out / "study.sqlite").write_bytes(content)
    argv = ["eval", str(spec), "--out", str(out)] if command == "eval" else ["report", str(out)]
    one_error_line(capsys, main(argv), r"study\.sqlite: .*move it away .* to start the study over")
    assert (out / "study.sqlite").read_bytes() == content


# -- memory: bounded under a resource limit ---------------------------------------------------

MEMORY_SCRIPT = textwrap.dedent(
    r"""
    import json, resource, sys, time
    import numpy as np
    from hri.cli import main
    import hri.eval.study, agents.imitation.demos  # noqa: F401  (imported before the limit)

    def vm_bytes():
        for line in open("/proc/self/status"):
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024

    limit = vm_bytes() + (1 << 30)  # 1 GiB above what the interpreter holds now
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    results = {}
    for name, argv in json.loads(sys.argv[1]).items():
        t0 = time.perf_counter()
        try:
            rc = main(argv)
        except BaseException as exc:  # MemoryError must be a failed case, not a crash
            rc = f"{type(exc).__name__}: {exc}"[:200]
        results[name] = {"rc": rc, "seconds": time.perf_counter() - t0}
    print(json.dumps(results))
    """
)


@pytest.fixture(scope="module")
def memory_results(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("memory")
    cases = {}
    spec = _study(tmp, "seeds = { n = 1 }\n[report]\nn_bootstrap = 1000000000\n")
    cases["n_bootstrap 10**9"] = ["eval", str(spec), "--out", str(tmp / "o1")]
    big = tmp / "big.toml"
    big.write_text(SCENE + f"[budget]\npractice_episodes = {BIG}\n")
    cases["practice_episodes 10**12"] = ["run", str(big), "--out", str(tmp / "o2")]
    lie = _zip(tmp / "lie.npz", {"meta": _meta(), "features_0": _npy_bytes((333_000_000, 3))})
    cases["npz header 333M x 3"] = ["segment", str(lie), "--out", str(tmp / "o3.json")]
    extra = _zip(
        tmp / "extra.npz",
        {"meta": _meta(), "features_0": np.zeros((4, 3)), "extra": _npy_bytes((500_000_000,))},
    )
    cases["npz unused 4 GB member"] = ["segment", str(extra), "--out", str(tmp / "o4.json")]
    grid = tmp / "grid"
    grid.mkdir()
    spec = _study(
        grid, f'seeds = {{ n = 1 }}\n[grid]\n"a.b" = {_values(1000)}\n"c.d" = {_values(1000)}\n'
    )
    cases["1000 x 1000 grid"] = ["eval", str(spec), "--out", str(tmp / "o5")]
    runs = tmp / "runs"
    runs.mkdir()
    spec = _study(runs, 'seeds = { n = 100000 }\n[grid]\n"budget.max_steps" = [5, 6, 7]\n')
    cases["300000 runs"] = ["eval", str(spec), "--out", str(tmp / "o6")]
    r = subprocess.run(
        [sys.executable, "-c", MEMORY_SCRIPT, json.dumps(cases)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(r.stdout.strip().splitlines()[-1]), r.stderr, tmp


MEMORY_CASES = [
    "n_bootstrap 10**9",
    "practice_episodes 10**12",
    "npz header 333M x 3",
    "npz unused 4 GB member",
    "1000 x 1000 grid",
    "300000 runs",
]


@pytest.mark.parametrize("case", MEMORY_CASES)
def test_memory_bounded_under_a_resource_limit(case, memory_results):
    results, stderr, tmp = memory_results
    assert results[case]["rc"] == 2, (results[case], stderr[-1500:])
    assert results[case]["seconds"] < 10  # refused at once, not after minutes of expansion
    assert "Traceback" not in stderr and "MemoryError" not in stderr
    assert not any(p.name.startswith("o") for p in tmp.iterdir())


def test_an_archive_of_too_many_members_is_refused_from_its_end_record(tmp_path, capsys):
    import struct

    # only the end records of a ZIP64 archive that declares 10**7 members (a real one would be
    # ~1 GB of central directory that zipfile.ZipFile reads into memory before anything else)
    n = 10**7
    record = struct.pack("<4sqhhLLqqqq", b"PK\x06\x06", 44, 45, 45, 0, 0, n, n, 46 * n, 0)
    locator = struct.pack("<4sLqL", b"PK\x06\x07", 0, 0, 1)
    end = struct.pack("<4s4H2LH", b"PK\x05\x06", 0, 0, 0xFFFF, 0xFFFF, 0xFFFFFFFF, 0xFFFFFFFF, 0)
    path = tmp_path / "many.npz"
    path.write_bytes(record + locator + end)
    out = tmp_path / "out.json"
    rc = main(["segment", str(path), "--out", str(out)])
    one_error_line(capsys, rc, r"many\.npz: the archive declares 10000000 members; at most 200001")
    assert not out.exists()


@pytest.mark.parametrize("dims", [[7], [-1], [0.5], "abc", [0, 0]])
def test_a_files_own_position_dims_are_checked(dims, tmp_path, capsys):
    """``--position-columns`` was checked, the same setting in the file's meta was not: [7]
    on 3 columns gave an IndexError traceback, [-1] and [0.5] passed silently."""
    meta = json.dumps(
        {
            "format": "hri-demonstrations",
            "version": 1,
            "n_demos": 1,
            "has_phases": False,
            "meta": {"position_dims": dims},
        }
    )
    path = _zip(tmp_path / "d.npz", {"meta": np.array(meta), "features_0": np.zeros((30, 3))})
    line = one_error_line(
        capsys,
        main(["segment", str(path), "--out", str(tmp_path / "o.json")]),
        r"key 'meta.position_dims' is .*; expected a list of distinct column indices 0..2",
    )
    assert "d.npz" in line


def test_the_boundary_tolerance_of_the_scores_is_the_users(tmp_path, capsys):
    """Fixed at 2 samples whatever the rate: a segmentation right within 0.25 s at 50 Hz was
    scored 0.32 and the CLI could not say otherwise."""
    from agents.imitation.demos import save_demos
    from agents.imitation.synthetic import make_set

    ds = make_set("pick_place", 4, 0)
    path = save_demos(tmp_path / "pp.npz", ds.demos, phases=ds.phases)
    scores = {}
    for tol in (0, 2, 10):
        out = tmp_path / f"t{tol}.json"
        assert main(["segment", str(path), "--out", str(out), "--tolerance", str(tol)]) == 0
        scores[tol] = json.loads(out.read_text())["scores_vs_phases"]
    assert [scores[t]["tol"] for t in (0, 2, 10)] == [0, 2, 10]
    assert scores[0]["f1"] < scores[2]["f1"] <= scores[10]["f1"]
    capsys.readouterr()
    one_error_line(
        capsys,
        main(["segment", str(path), "--out", str(tmp_path / "x.json"), "--tolerance", "-1"]),
        r"--tolerance -1: expected 0\.\.100000 samples",
    )


@pytest.mark.parametrize(
    "params, key",
    [
        ("{ batch_size = 100000000 }", "batch_size"),  # killed by the OOM killer, no message
        ("{ buffer_size = 100000000000000 }", "buffer_size"),
        ("{ hidden = [100000000000] }", r"hidden\.0"),
        ("{ hidden = [0] }", r"hidden\.0"),  # a RuntimeError inside the run
    ],
)
def test_network_and_buffer_sizes_are_bounded(params, key, tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(SCENE + f'[learner]\nid = "dqn"\nparams = {params}\n')
    rc = main(["run", str(path), "--out", str(tmp_path / "out"), "-q"])
    one_error_line(capsys, rc, rf"learner\.params\.{key}: ")
    assert not (tmp_path / "out").exists()
