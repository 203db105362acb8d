"""The ``hri`` command line.

User errors (a bad scenario, an unknown plugin, a missing file) print one line,
``error: ...``, and exit with status 2, without a traceback. Results already
computed are written before the program stops, also on Ctrl-C or SIGTERM
(exit status 130 or 143), and the output directory's lock is released.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
import time
from pathlib import Path
from typing import Any

from hri import registry
from hri.errors import HRIError, Terminated, interrupt_status

EPILOG_RUN = """examples:
  hri run scenarios/default.toml                 # every seed of the file, results in runs/default/
  hri run scenarios/default.toml --seeds 2 --out /tmp/try
"""


def cmd_list(args: argparse.Namespace) -> int:
    from hri.listing import KINDS, list_json, list_text

    kinds = list(KINDS) if args.what == "all" else [args.what]
    print(list_json(kinds) if args.json else list_text(kinds, args.verbose))
    return 0


def _preflight(sc) -> None:
    """Build the scenario's scene once, so that an option only the scene can check (a
    ``target`` that is not one of its objects) fails before anything is written."""
    from hri.errors import ScenarioError
    from hri.make import scene_factory

    options = {**sc.scene.options, "n_tutors": len(sc.tutors)}
    if sc.budget.max_steps is not None:
        options["max_cycles"] = sc.budget.max_steps
    try:
        scene = scene_factory(sc.scene.id)(**options)
    except HRIError as exc:
        raise ScenarioError(f"{sc.source}: scene.options: {exc}") from None
    except (ValueError, TypeError, KeyError) as exc:
        raise ScenarioError(f"{sc.source}: scene.options: {type(exc).__name__}: {exc}") from None
    has_model = hasattr(scene, "model_arrays")
    scene.close()
    learner = registry.load("hri.learners", sc.learner.id)
    if getattr(learner, "requires_model", False) and not has_model:
        raise ScenarioError(
            f"{sc.source}: learner.id: learner {sc.learner.id!r} plans on an exact model, which "
            f"scene {sc.scene.id!r} does not have (the classic/ scenes do)"
        )


def cmd_run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from hri.results import RunDir, plot_metric, summarise
    from hri.runner import run_scenario
    from hri.scenario import MAX_SEED, MAX_SEEDS, load_scenario, read_toml

    if str(args.scenario).endswith(".toml") and "curriculum" in read_toml(args.scenario):
        return _run_curriculum(args)
    # everything is validated before the output directory is touched
    sc = load_scenario(args.scenario)
    seeds = sc.seeds.values()
    if args.seeds is not None:
        if not 1 <= args.seeds <= MAX_SEEDS:
            raise HRIError(f"--seeds {args.seeds}: expected 1..{MAX_SEEDS}")
        if sc.seeds.start + args.seeds - 1 > MAX_SEED:
            raise HRIError(f"--seeds {args.seeds}: the last seed would pass {MAX_SEED}")
        seeds = list(range(sc.seeds.start, sc.seeds.start + args.seeds))
    out = Path(args.out) if args.out else sc.out_dir()
    step_log = _step_log_plan(args, out)
    _preflight(sc)
    rundir = RunDir(out, sc, force=args.force)
    rundir.check()
    n_eps = sc.budget.demo_episodes + sc.budget.practice_episodes
    t0 = time.perf_counter()
    with rundir.lock():
        bar = None
        try:  # from the moment the lock is held: an interrupt always ends with the message below
            rundir.open()
            for note in rundir.notes:
                print(note, file=sys.stderr)
            todo = [s for s in seeds if not rundir.done(f"{sc.name}-s{s}")]
            print(
                f"running {sc.name}: scene {sc.scene.id}, tutors {sc.tutor_label()}, learner {sc.learner.id}, "
                f"{len(todo)} seed(s) x {n_eps} episodes (at most {len(todo) * n_eps} episodes) -> {out}/",
                file=sys.stderr,
            )
            bar = tqdm(
                total=len(todo) * n_eps, unit="ep", disable=args.quiet or None, file=sys.stderr
            )
            for seed in todo:

                def tick(row: dict[str, Any]) -> None:
                    bar.update(1)
                    bar.set_postfix(seed=row["seed"], success=row["success"])

                run_id = f"{sc.name}-s{seed}"
                result = run_scenario(sc, seed, run_id=run_id, on_episode=tick, step_log=step_log)
                rundir.add(run_id, seed, result.rows, result.summary)
        except KeyboardInterrupt as exc:
            if bar is not None:
                bar.close()
            print(
                f"interrupted: {len(rundir.per_run)} finished run(s) kept in {out}/; "
                "run the same command again to resume",
                file=sys.stderr,
            )
            return interrupt_status(exc)
        bar.close()
        summary = summarise(rundir.rows, rundir.per_run, sc.metric)
        summary["scenario"] = sc.name
        summary["seconds"] = round(time.perf_counter() - t0, 2)
        rundir.write_summary(summary)
        plot_metric(rundir.rows, sc.metric, out / "learning_curve.png")
    _print_summary(sc, summary, out, rundir.rows)
    return 0


def _step_log_plan(args: argparse.Namespace, out: Path):
    """``--log-steps [EPISODES]``: the episodes to log, into ``OUT/steps/`` (hri.steplog)."""
    if args.log_steps is None:
        return None
    from hri.steplog import StepLogPlan, parse_episodes

    return StepLogPlan(out / "steps", parse_episodes(args.log_steps))


def _run_curriculum(args: argparse.Namespace) -> int:
    """``hri run`` on a curriculum: each seed runs every stage with one learner
    (:mod:`hri.curriculum`); each stage's results go to ``OUT/STAGE/`` as a scenario's would.
    A seed whose stages are not all done reruns from the first stage (the same seed gives the
    same episodes), and only the missing stages' rows are added."""
    from hri.curriculum import load_curriculum, run_curriculum
    from hri.results import RunDir, plot_metric, summarise
    from hri.scenario import MAX_SEEDS

    stages = load_curriculum(args.scenario)
    if args.log_steps is not None:
        raise HRIError("--log-steps: not supported for curricula yet (run a stage's scenario)")
    first = stages[0].scenario
    if args.seeds is not None and not 1 <= args.seeds <= MAX_SEEDS:
        raise HRIError(f"--seeds {args.seeds}: expected 1..{MAX_SEEDS}")
    seeds = (
        first.seeds.values()
        if args.seeds is None
        else list(range(first.seeds.start, first.seeds.start + args.seeds))
    )
    name = first.name.rsplit("-", 1)[0]
    out = Path(args.out) if args.out else first.out_dir().parent / name
    for stage in stages:
        _preflight(stage.scenario)
    dirs = [RunDir(out / st.name, st.scenario, force=args.force) for st in stages]
    for d in dirs:
        d.check()
    print(
        f"running curriculum {name}: {' -> '.join(st.name for st in stages)}, "
        f"learner {first.learner.id}, {len(seeds)} seed(s) -> {out}/",
        file=sys.stderr,
    )
    t0 = time.perf_counter()
    with contextlib.ExitStack() as stack:
        for d in dirs:
            stack.enter_context(d.lock())
            d.open()
        try:
            for seed in seeds:
                ids = [f"{st.scenario.name}-s{seed}" for st in stages]
                if all(d.done(i) for d, i in zip(dirs, ids, strict=True)):
                    continue
                results = run_curriculum(stages, seed)
                for d, i, res in zip(dirs, ids, results, strict=True):
                    if not d.done(i):
                        d.add(i, seed, res.rows, res.summary)
                print(f"seed {seed}: done", file=sys.stderr)
        except KeyboardInterrupt as exc:
            print(
                f"interrupted: finished seeds kept in {out}/; run the same command again to resume",
                file=sys.stderr,
            )
            return interrupt_status(exc)
        for st, d in zip(stages, dirs, strict=True):
            summary = summarise(d.rows, d.per_run, st.scenario.metric)
            summary["scenario"] = st.scenario.name
            summary["seconds"] = round(time.perf_counter() - t0, 2)
            d.write_summary(summary)
            plot_metric(d.rows, st.scenario.metric, d.out / "learning_curve.png")
            _print_summary(st.scenario, summary, d.out, d.rows)
    return 0


def _print_summary(sc, summary: dict[str, Any], out: Path, rows: list[dict[str, Any]]) -> None:
    from hri.run_summary import print_summary

    print_summary(sc, summary, out, rows)


def cmd_render(args: argparse.Namespace) -> int:
    from hri.render_episode import render_episode
    from hri.scenario import MAX_SEED

    if args.fps is not None and not 1 <= args.fps <= 100:
        raise HRIError(f"--fps {args.fps}: expected 1..100 frames per second")
    if args.seed is not None and not 0 <= args.seed <= MAX_SEED:
        raise HRIError(f"--seed {args.seed}: expected 0..{MAX_SEED}")
    from hri.scenario import load_scenario

    _preflight(load_scenario(args.scenario))  # scene options the scene alone checks

    path = render_episode(
        args.scenario, Path(args.out), seed=args.seed, episode=args.episode, fps=args.fps
    )
    print(f"wrote {path}")
    return 0


def cmd_segment(args: argparse.Namespace) -> int:
    from hri.scenario import MAX_SEED
    from hri.segment import MAX_STATES, segment_file

    if args.n_states is not None and not 1 <= args.n_states <= MAX_STATES:
        raise HRIError(f"--n-states {args.n_states}: expected 1..{MAX_STATES}")
    if not 0 <= args.seed <= MAX_SEED:
        raise HRIError(f"--seed {args.seed}: expected 0..{MAX_SEED}")

    path = segment_file(
        Path(args.demos), Path(args.out), method=args.method, n_states=args.n_states, seed=args.seed
    )
    print(f"wrote {path}")
    return 0


def cmd_eval(args: argparse.Namespace) -> int:
    from hri import eval as hri_eval

    return hri_eval.cli_eval(
        args.spec,
        args.out,
        args.workers,
        args.backend,
        args.address,
        args.force,
        yes=args.yes,
        check=args.check,
        log_steps=args.log_steps,
    )


def cmd_report(args: argparse.Namespace) -> int:
    from hri import eval as hri_eval

    return hri_eval.cli_report(args.dir)


def cmd_export_minari(args: argparse.Namespace) -> int:
    from hri.steplog import KINDS, read_step_logs
    from hri.steplog_minari import export_minari

    kinds = KINDS if args.kind == "all" else (args.kind,)
    ds = export_minari(read_step_logs(args.logs), args.id, kinds=kinds)
    print(f"wrote Minari dataset {args.id!r}: {ds.total_episodes} episodes, {ds.total_steps} steps")
    return 0


def cmd_fit_tutor(args: argparse.Namespace) -> int:
    from hri.fit_tutor import fit_tutor, report_lines

    result = fit_tutor(
        args.logs,
        args.out,
        model=args.model,
        tutor=args.tutor,
        max_delay=args.max_delay,
        ppc=args.ppc,
    )
    print("\n".join(report_lines(result, Path(args.out))))
    if args.ppc:
        print(f"wrote {args.ppc}")
    return 0


def cmd_teach(args: argparse.Namespace) -> int:
    from hri.scenario import MAX_SEED, load_scenario

    if not 0 <= args.port <= 65535:
        raise HRIError(f"--port {args.port}: expected 0..65535 (0: any free port)")
    if not 10 <= args.step_ms <= 60_000:
        raise HRIError(f"--step-ms {args.step_ms}: expected 10..60000 milliseconds")
    if args.seed is not None and not 0 <= args.seed <= MAX_SEED:
        raise HRIError(f"--seed {args.seed}: expected 0..{MAX_SEED}")
    if args.episodes is not None and not 1 <= args.episodes <= 10_000:
        raise HRIError(f"--episodes {args.episodes}: expected 1..10000")
    sc = load_scenario(args.scenario)
    _preflight(sc)
    try:  # the web stack is an optional extra, imported only here
        from hri.teach.app import TeachServer, bind, url, uvicorn_server
    except ImportError as exc:
        raise HRIError(
            f"hri teach needs the optional extra: pip install 'hri-sim[teach]' ({exc.name} is missing)"
        ) from None
    from hri.teach.live import LiveTeaching

    out = Path(args.out) if args.out else sc.out_dir().parent / f"{sc.name}-teach"
    sock = bind(args.port)
    live = LiveTeaching(sc, out, seed=args.seed, episodes=args.episodes)
    server = TeachServer(live, step_seconds=args.step_ms / 1000)
    address = url(sock, server.token)
    print(f"teaching {sc.name}: open {address}", flush=True)
    print(f"(Ctrl-C stops; finished episodes are saved to {live.log_path} as they end)", flush=True)
    if args.open:
        import webbrowser

        webbrowser.open(address)
    import threading

    # the server runs in a thread, so Ctrl-C and SIGTERM reach this one and stop it cleanly
    uv = uvicorn_server(server)
    thread = threading.Thread(target=uv.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    status = 0
    try:
        while thread.is_alive() and not live.done:
            thread.join(0.5)
        if live.done:
            print("every episode is done", file=sys.stderr)
    except KeyboardInterrupt as exc:
        status = interrupt_status(exc)
    finally:
        uv.should_exit = True
        thread.join(10)
        sock.close()
        n = len(live.finished)
        saved = f"{n} finished episode(s) in {live.log_path}" if n else "no finished episode"
        print(f"stopped: {saved}", file=sys.stderr)
    return status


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
        "what", nargs="?", default="all", choices=["all", "scenes", "tutors", "learners"]
    )
    s.add_argument(
        "-v", "--verbose", action="store_true", help="also list every option with its default"
    )
    s.add_argument(
        "--json", action="store_true", help="print plugins and every option as JSON (for tools)"
    )
    s.set_defaults(func=cmd_list)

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
    s.set_defaults(func=cmd_run)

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
    s.set_defaults(func=cmd_render)

    s = sub.add_parser(
        "segment",
        help="segment recorded demonstrations into skills",
        description="Fit a segmenter to demonstrations (.npz, see docs/demonstrations.md) and "
        "write each demonstration's segments as JSON.",
    )
    s.add_argument("demos", help="demonstrations file (.npz)")
    s.add_argument("--out", required=True, help="output JSON file")
    s.add_argument(
        "--method", default="hmm", help="segmenter (entry-point group hri.segmenters; default hmm)"
    )
    s.add_argument(
        "--n-states",
        type=int,
        default=None,
        help="number of segments (default: chosen by ICL, a BIC with an assignment-entropy penalty)",
    )
    s.add_argument("--seed", type=int, default=0)
    _allow_import(s)
    s.set_defaults(func=cmd_segment)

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
        default=os.cpu_count() or 1,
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
    s.set_defaults(func=cmd_eval)

    s = sub.add_parser(
        "report",
        help="write the HTML/Markdown report of a study directory",
        description="Build DIR/report.html (self-contained) and DIR/report.md from a study's store.",
    )
    s.add_argument("dir")
    s.set_defaults(func=cmd_report)

    s = sub.add_parser(
        "export-minari",
        help="export step logs as a Minari dataset (the robot's view)",
        description="Write the episodes of step logs (hri run --log-steps, hri teach) as a Minari "
        "dataset in MINARI_DATASETS_PATH (default ~/.minari/datasets); needs hri-sim[minari].",
    )
    s.add_argument("logs", nargs="+", help="step log files (.npz) or directories of them")
    s.add_argument("--id", required=True, help="dataset id, e.g. hri/fetch/teach-v0")
    s.add_argument("--kind", choices=["all", "demo", "practice"], default="all")
    s.set_defaults(func=cmd_export_minari)

    s = sub.add_parser(
        "fit-tutor",
        help="fit a tutor model's parameters to step logs (maximum likelihood)",
        description="Estimate a tutor model's parameters from step logs (hri teach, hri run "
        "--log-steps) and write them as a table a scenario uses with params_file (docs/teaching.md).",
        epilog="example:\n  hri fit-tutor runs/teach/steps --model human --out params.toml --ppc ppc.png",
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
    s.set_defaults(func=cmd_fit_tutor)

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
    s.set_defaults(func=cmd_teach)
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
    except KeyboardInterrupt as exc:
        print("interrupted", file=sys.stderr)
        return interrupt_status(exc)
    finally:
        signal.signal(signal.SIGTERM, old)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
