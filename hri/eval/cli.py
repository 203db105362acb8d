"""The functions behind ``hri eval`` and ``hri report`` (the parser lives in :mod:`hri.cli`).

Exit codes: 0 every run done, 1 some runs failed (or were interrupted),
2 a user error (invalid or changed spec, bad option), 130 interrupted.
"""

from __future__ import annotations

import sqlite3
import sys
from pathlib import Path

from hri.errors import HRIError, interrupt_status

__all__ = ["cli_eval", "cli_report"]

#: what the report imports (matplotlib): imported while the pool runs (run_study's prefetch)
REPORT_IMPORTS = (
    "hri.eval.report",
    "matplotlib.figure",
    "matplotlib.backends.backend_agg",
    "matplotlib.style",
)


def cli_eval(
    spec_path: str | Path,
    out_dir: str | Path | None,
    workers: int = 1,
    backend: str = "local",
    address: str | None = None,
    force: bool = False,
    *,
    yes: bool = False,
    check: bool = False,
    log_steps: str | None = None,
) -> int:
    """``hri eval``: run (or resume) the study, then write its report; return the exit code.

    ``out_dir`` None: the spec's ``output`` key, or ``runs/studies/<name>``. ``yes``
    runs a study larger than :data:`~hri.eval.spec.CONFIRM_RUNS` runs; ``check`` only
    checks the store (exit 0 if every done run has all its episodes, else 1).
    """
    from hri.eval.report import build_report
    from hri.eval.spec import load_study
    from hri.eval.study import check_study, run_study

    try:
        if out_dir is None:
            out_dir = load_study(spec_path)[0].default_out_dir()
        if check:
            bad = check_study(out_dir)
            for run_id, want, got in bad:
                print(f"{run_id}: {got} of {want} episodes stored")
            print(
                f"{out_dir}: {len(bad)} done run(s) with missing episodes"
                + ("; 'hri eval' without --check runs them again" if bad else "")
            )
            return 1 if bad else 0
        extra: dict = {}
        if log_steps is not None:  # the arguments travel with each task to its worker
            from hri.steplog import parse_episodes

            parse_episodes(log_steps)
            extra["run_fn"] = "hri.steplog:run_scenario_logged"
            extra["run_kwargs"] = {
                "step_log_dir": str(Path(out_dir) / "steps"),
                "step_log_episodes": log_steps,
            }
        result = run_study(
            spec_path,
            out_dir,
            workers,
            backend,
            address,
            force,
            progress=True,
            yes=yes,
            prefetch=REPORT_IMPORTS,
            **extra,
        )
        paths = build_report(out_dir)
    except HRIError as err:
        print(f"hri eval: error: {err}", file=sys.stderr)
        return err.exit_code
    except sqlite3.DatabaseError as err:  # a store of another schema, damaged mid-way
        print(f"hri eval: error: {_store_error(out_dir, err)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        print(
            f"hri eval: interrupted; finished runs are saved in {out_dir}; "
            "run the same command again to resume",
            file=sys.stderr,
        )
        return interrupt_status(exc)
    print(f"report: {paths[0]} and {paths[1]}")
    return result.exit_code


def cli_report(out_dir: str | Path) -> int:
    """``hri report``: rebuild DIR/report.html and DIR/report.md from the store."""
    from hri.eval.report import build_report
    from hri.eval.study import check_study

    try:
        bad = check_study(out_dir)  # the report must not pass off a run's part as the whole
        for run_id, want, got in bad[:5]:
            print(
                f"hri report: warning: {run_id}: {got} of {want} episodes stored", file=sys.stderr
            )
        if bad:
            print(
                f"hri report: warning: {len(bad)} done run(s) lack episodes; the report uses "
                "what is stored ('hri eval' on the study runs them again)",
                file=sys.stderr,
            )
        paths = build_report(out_dir)
    except HRIError as err:
        print(f"hri report: error: {err}", file=sys.stderr)
        return err.exit_code
    except sqlite3.DatabaseError as err:
        print(f"hri report: error: {_store_error(out_dir, err)}", file=sys.stderr)
        return 2
    print(f"wrote {paths[0]} and {paths[1]}")
    return 0


def _store_error(out_dir: str | Path | None, err: sqlite3.DatabaseError) -> str:
    from hri.eval.store import DB_NAME

    return (
        f"{Path(out_dir or '.') / DB_NAME}: cannot be read as a study store ({err}); move it "
        "away (or choose another --out) to start the study over"
    )
