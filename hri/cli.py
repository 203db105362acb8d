"""The ``hri`` command line: the parser, and dispatch to one module per command
(:mod:`hri.commands`), imported only when that command runs.

User errors (a bad scenario, an unknown plugin, a missing file) print one line,
``error: ...``, and exit with status 2, without a traceback. Results already
computed are written before the program stops, also on Ctrl-C or SIGTERM
(exit status 130 or 143), and the output directory's lock is released.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import os
import signal
import sys
from typing import Any

from hri.errors import HRIError, Terminated, interrupt_status

EPILOG_RUN = """examples:
  hri run scenarios/default.toml                 # every seed of the file, results in runs/default/
  hri run scenarios/default.toml --seeds 2 --out /tmp/try
"""


#: command -> the module of hri.commands that runs it (imported only for that command)
COMMANDS = {
    "list": "list",
    "run": "run",
    "render": "render",
    "segment": "segment",
    "eval": "eval",
    "report": "report",
    "export-minari": "export_minari",
    "fit-tutor": "fit_tutor",
    "teach": "teach",
}


def _command(name: str):
    """The function that runs command ``name``; its module is imported when it runs."""

    def run(args: argparse.Namespace) -> int:
        module = importlib.import_module(f"hri.commands.{COMMANDS[name]}")
        return module.main(args)

    run.__name__ = run.__qualname__ = f"cmd_{COMMANDS[name]}"
    return run


def _allow_import(s: argparse.ArgumentParser) -> None:
    s.add_argument(
        "--allow-import",
        action="store_true",
        help="let files and flags name plugins as 'package.module:Class' (imports and runs that "
        "module; default: registered ids only; same as HRI_ALLOW_IMPORT=1; see docs/security.md)",
    )


def build_parser() -> argparse.ArgumentParser:
    from hri import __version__

    p = argparse.ArgumentParser(
        prog="hri",
        description="Simulate social human-robot interaction learning: tutors demonstrate, point, gaze "
        "and give feedback; robot learners learn from them.",
        epilog="run 'hri COMMAND --help' for each command's options",
    )
    p.add_argument("--version", action="version", version=f"hri {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    s = sub.add_parser(
        "list",
        help="list registered scenes, tutors and learners",
        description="List the registered plugins, each with one line of description.",
    )
    s.add_argument(
        "what",
        nargs="?",
        default="all",
        choices=["all", "scenes", "tutors", "learners"],
        help="which plugins to list (default all)",
    )
    s.add_argument(
        "-v", "--verbose", action="store_true", help="also list every option with its default"
    )
    s.add_argument(
        "--json", action="store_true", help="print plugins and every option as JSON (for tools)"
    )
    s.set_defaults(func=_command("list"))

    s = sub.add_parser(
        "run",
        help="run a scenario file",
        description="Run a scenario (TOML) for each seed and "
        "write episodes.csv, summary.json and learning_curve.png.",
        epilog=EPILOG_RUN,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    s.add_argument("scenario", help="a scenario TOML file (see docs/scenarios.md)")
    s.add_argument(
        "--seeds", type=int, help="run N seeds (start, start+1, ...) instead of the file's [seeds]"
    )
    s.add_argument("--out", help="output directory (default: the file's [output] dir)")
    s.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    s.add_argument(
        "--force",
        action="store_true",
        help="replace results of another scenario in the output directory (default: refuse; "
        "results of the same scenario are resumed)",
    )
    s.add_argument(
        "--log-steps",
        nargs="?",
        const="all",
        default=None,
        metavar="EPISODES",
        help="write every step of these episodes ('all', or e.g. '0-4,60') to OUT/steps/RUN.npz "
        "(docs/teaching.md)",
    )
    _allow_import(s)
    s.set_defaults(func=_command("run"))

    s = sub.add_parser(
        "render",
        help="film one episode of a scenario (GIF, or MP4 with the video extra)",
        description="Run a scenario up to one episode and film it: every frame with a caption, "
        "a step counter and a legend. The tabletop is filmed from its physics at FPS frames per "
        "simulated second (640x480 unless the scenario sets render_width/render_height).",
        epilog="examples:\n  hri render scenarios/default.toml --out runs/episode.gif --episode 10\n"
        "  hri render scenarios/tabletop/pick_place.toml --out runs/arm.mp4 --episode 3",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    s.add_argument("scenario", help="a scenario TOML file (see docs/scenarios.md)")
    s.add_argument(
        "--out",
        required=True,
        help="output file: .gif, or .mp4 (needs pip install 'hri-sim[video]')",
    )
    s.add_argument("--seed", type=int, default=None, help="seed (default: the scenario's first)")
    s.add_argument(
        "--episode", type=int, default=0, help="which episode of the run to film (0 = the first)"
    )
    s.add_argument(
        "--fps",
        type=int,
        default=None,
        help="1..100; tabletop: frames per simulated second (default 12); other scenes: steps "
        "shown per second (default 6)",
    )
    _allow_import(s)
    s.set_defaults(func=_command("render"))

    s = sub.add_parser(
        "segment",
        help="segment recorded demonstrations into skills",
        description="Fit a segmenter to demonstrations (.npz, or CSV tables from any recorder: "
        "a header row, numeric features, optional 'time' (s, resampled to a uniform step), "
        "'phase' and 'demo' columns, empty cells filled; see docs/demonstrations.md) and "
        "write each demonstration's segments as JSON.",
        epilog="examples:\n  hri segment demos.npz --out segments.json\n"
        "  hri segment recordings/ --out segments.json      # a directory: one table per demonstration\n"
        "  hri segment session.csv --out segments.json --n-states 4\n"
        "  hri segment arm.csv --out segments.json --position-columns x,y,z   # gripper is not\n"
        "  hri segment mocap/ --out segments.json --time-base   # 200 Hz motion capture",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    s.add_argument(
        "demos",
        help="demonstrations: an .npz file, a table (.csv, .tsv, .txt; comma, semicolon or tab), or a directory of tables",
    )
    s.add_argument("--out", required=True, help="output JSON file")
    s.add_argument(
        "--method", default="hmm", help="segmenter (entry-point group hri.segmenters; default hmm)"
    )
    s.add_argument(
        "--n-states",
        type=int,
        default=None,
        help="number of segments (default: chosen from the data: by the movement events on "
        "continuous data, by ICL, a BIC with an assignment-entropy penalty, on a lattice)",
    )
    s.add_argument(
        "--seed", type=int, default=0, help="seed of the HMM's initialisation (default 0)"
    )
    s.add_argument(
        "--time-base",
        action="store_true",
        help="resample every demonstration by one factor to a time base of the segmenter's own "
        "(the median one 200 samples) before segmenting: try it on recordings at 100-500 Hz "
        "or whose count looks wrong (docs/demonstrations.md, 'Rate')",
    )
    s.add_argument(
        "--position-columns",
        metavar="COLS",
        default=None,
        help="comma-separated indices or names (a CSV header's, or the file's feature_names) of "
        "the columns that are positions, modelled by their velocities; the others are state "
        "such as a gripper, modelled by their levels (default: the file's position_dims, else "
        "every column but the last, and the last too when it moves with the others: "
        "agents/imitation/columns.py)",
    )
    s.add_argument(
        "--tolerance",
        type=int,
        default=None,
        metavar="SAMPLES",
        help="with phases in the file: a boundary within this many samples of a true one is "
        "right in scores_vs_phases (default 2; at 100 Hz, 0.25 s is 25)",
    )
    _allow_import(s)
    s.set_defaults(func=_command("segment"))

    s = sub.add_parser(
        "eval",
        help="run a study: scenarios x tutors x learners x seeds",
        description="Expand a study spec (TOML) into runs, run them (resumably: rerun the same "
        "command after an interruption) and write DIR/report.html, DIR/report.md and DIR/episodes.csv.",
        epilog="examples:\n  hri eval scenarios/studies/small.toml --out runs/small --workers 2\n"
        "  hri eval scenarios/studies/small.toml --out runs/small --backend ray --workers 2\n"
        "  hri report runs/small",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    s.add_argument("spec", help="a study spec TOML file (see docs/studies.md)")
    s.add_argument(
        "--out",
        default=None,
        help="study directory: created, or resumed if it holds the same study "
        "(default: the spec's output key, else runs/studies/NAME)",
    )
    s.add_argument(
        "--workers",
        type=int,
        default=min(os.cpu_count() or 1, 256),  # hri.eval.study.MAX_WORKERS (not imported here)
        help="runs in parallel (default: the number of cores, %(default)s here; 1 runs them "
        "in this process)",
    )
    s.add_argument(
        "--backend",
        choices=["local", "ray"],
        default="local",
        help="local: a process pool on this machine; ray: a local Ray instance (num_cpus=WORKERS) "
        "or the cluster at --address",
    )
    s.add_argument(
        "--address",
        default=None,
        help="Ray cluster address to join, e.g. ray://host:10001 (with --backend ray)",
    )
    s.add_argument(
        "--force",
        action="store_true",
        help="accept a spec that plans different runs than the one stored in DIR",
    )
    s.add_argument(
        "--yes",
        action="store_true",
        help="run a study larger than the size that needs confirmation (see docs/studies.md)",
    )
    s.add_argument(
        "--check",
        action="store_true",
        help="check the store of DIR (every finished run has all its episodes), run nothing",
    )
    s.add_argument(
        "--log-steps",
        nargs="?",
        const="all",
        default=None,
        metavar="EPISODES",
        help="also write every step of these episodes of each run to DIR/steps/RUN.npz "
        "(docs/teaching.md; with --address the files are written on the cluster's machines)",
    )
    _allow_import(s)
    s.set_defaults(func=_command("eval"))

    s = sub.add_parser(
        "report",
        help="write the HTML/Markdown report of a study directory",
        description="Build DIR/report.html (self-contained) and DIR/report.md from a study's store.",
    )
    s.add_argument("dir", help="a study directory written by hri eval (holds study.sqlite)")
    s.set_defaults(func=_command("report"))

    s = sub.add_parser(
        "export-minari",
        help="export step logs as a Minari dataset (the robot's view)",
        description="Write the episodes of step logs (hri run --log-steps, hri teach) as a Minari "
        "dataset in MINARI_DATASETS_PATH (default ~/.minari/datasets); needs hri-sim[minari].",
    )
    s.add_argument("logs", nargs="+", help="step log files (.npz) or directories of them")
    s.add_argument("--id", required=True, help="dataset id, e.g. hri/fetch/teach-v0")
    s.add_argument(
        "--kind",
        choices=["all", "demo", "practice"],
        default="all",
        help="which episodes to export: demonstration, practice or all (default all)",
    )
    s.set_defaults(func=_command("export-minari"))

    s = sub.add_parser(
        "fit-tutor",
        help="fit a tutor model's parameters to step logs (maximum likelihood)",
        description="Estimate a tutor model's parameters from step logs (hri teach, hri run "
        "--log-steps) and write them as a table a scenario uses with params_file (docs/teaching.md).",
        epilog="example:\n  hri fit-tutor runs/default-teach/steps --model human --out params.toml --ppc ppc.png",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    s.add_argument("logs", nargs="+", help="step log files (.npz) or directories of them")
    s.add_argument(
        "--model", default="human", help="tutor model (group hri.tutor_fitters; default human)"
    )
    s.add_argument("--out", required=True, help="the parameter table to write (.toml)")
    s.add_argument(
        "--tutor",
        default=None,
        help="which tutor of the logs (id or tutor_N; default: the only one)",
    )
    s.add_argument(
        "--max-delay",
        type=int,
        default=6,
        help="longest reaction delay searched, steps (default 6)",
    )
    s.add_argument(
        "--ppc", default=None, help="also write a posterior-predictive check plot (.png)"
    )
    _allow_import(s)
    s.set_defaults(func=_command("fit-tutor"))

    s = sub.add_parser(
        "teach",
        help="teach the robot yourself in a browser page (needs hri-sim[teach])",
        description="Serve a local page (127.0.0.1, a random token in the URL) where you watch the "
        "robot practise the scenario, point at things by clicking them, give feedback with keys or "
        "buttons and take over to demonstrate; the robot learns live with the scenario's learner and "
        "every finished episode is written to a step log (docs/teaching.md).",
        epilog="example:\n  hri teach scenarios/default.toml --port 8765\n"
        "  hri fit-tutor runs/default-teach/steps --model human --out params.toml",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    s.add_argument("scenario", help="a scenario TOML file; you sit in its first tutor's seat")
    s.add_argument(
        "--port", type=int, default=8765, help="port on 127.0.0.1 (default 8765; 0: any free)"
    )
    s.add_argument("--out", default=None, help="where step logs go (default runs/NAME-teach/)")
    s.add_argument("--seed", type=int, default=None, help="seed (default: the scenario's first)")
    s.add_argument(
        "--episodes", type=int, default=None, help="episodes (default: the scenario's budget)"
    )
    s.add_argument(
        "--step-ms", type=int, default=500, help="ms between the robot's steps (default 500)"
    )
    s.add_argument("--open", action="store_true", help="open the page in the default browser")
    _allow_import(s)
    s.set_defaults(func=_command("teach"))
    return p


def _on_sigterm(signum: int, frame: Any) -> None:
    raise Terminated(signum)


#: the exit status when stdout is closed early (``hri list -v | head -2``): 128 + SIGPIPE,
#: what a tool killed by SIGPIPE reports, so ``set -o pipefail`` sees the output was cut
EXIT_BROKEN_PIPE = 141


def main(argv: list[str] | None = None) -> int:
    """Run the ``hri`` command; return its exit status.

    A reader that closes the pipe early (``| head``) ends the command quietly with
    status :data:`EXIT_BROKEN_PIPE` (141, as for any tool killed by SIGPIPE) and no
    traceback; stdout is pointed at ``os.devnull`` so the interpreter's final flush
    cannot fail again. What the command wrote to files (results, locks) is as after
    any other ending."""
    try:
        try:
            return _main(argv)
        finally:  # also after --help's SystemExit
            sys.stdout.flush()  # a buffered write to a closed pipe fails here, not at exit
    except BrokenPipeError:
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            os.close(devnull)
        except (OSError, ValueError):  # pragma: no cover - stdout without a descriptor
            pass
        return EXIT_BROKEN_PIPE


def os_error_message(exc: OSError) -> str:
    """``PATH: reason`` of a failed file-system call, on one line (the path shortened)."""
    name = exc.filename if exc.filename is not None else ""
    name = str(name)
    if len(name) > 120:
        name = f"{name[:60]}...{name[-40:]} ({len(name)} characters)"
    reason = exc.strerror or str(exc)
    if exc.errno == errno.ENOSPC and not name:  # a write's error names no file
        reason += (
            " while writing (what had finished is kept: free some space and run the same "
            "command again to resume)"
        )
    return f"{name}: {reason}" if name else reason


def _main(argv: list[str] | None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "allow_import", False):
        from hri.registry import ALLOW_IMPORT_ENV

        os.environ[ALLOW_IMPORT_ENV] = "1"  # also for the pool's worker processes
    # SIGTERM unwinds like Ctrl-C: pools are shut down, locks released, results kept
    Terminated.last_signum = None
    old = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        return int(args.func(args) or 0)
    except HRIError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_code
    except BrokenPipeError:
        raise  # main() ends quietly
    except OSError as exc:  # the file system refused a path the user gave (too long, denied...)
        print(f"error: {os_error_message(exc)}", file=sys.stderr)
        return HRIError.exit_code
    except KeyboardInterrupt as exc:
        print("interrupted", file=sys.stderr)
        return interrupt_status(exc)
    finally:
        signal.signal(signal.SIGTERM, old)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
