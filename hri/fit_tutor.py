"""``hri fit-tutor LOGS --model human --out params.toml``: a tutor model fitted to step logs.

The fitter of a model is a plugin (entry-point group ``hri.tutor_fitters``; the built-in
``human`` is :func:`tutors.fit.human.fit_human`): a function ``(logs, *, tutor,
max_delay) -> dict`` returning at least ``params`` (the tutor's parameters) and
``loglik`` (``fitted_total``, ``defaults_total``). The output file is a parameter table a
scenario uses as is::

    [[tutors]]
    id = "human"
    params_file = "params.toml"     # relative to the scenario; inline params override it
"""

from __future__ import annotations

import inspect
import math
from pathlib import Path
from typing import Any

from hri import registry
from hri.errors import HRIError, PluginLoadError
from hri.out_guard import check_out, starts_with

__all__ = ["fit_tutor", "plot_predictive_check", "toml_table", "validate_fitter"]


def validate_fitter(obj: Any, name: str) -> None:
    if not callable(obj) or "tutor" not in inspect.signature(obj).parameters:
        raise PluginLoadError(
            f"tutor fitter {name!r}: expected a function fit(logs, *, tutor, max_delay) -> dict"
        )


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if v is None:
        return "inf"  # the only None a tutor parameter takes here is fatigue_tau: no fatigue
    if isinstance(v, float):
        return "inf" if math.isinf(v) else repr(round(v, 6))
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def toml_table(name: str, values: dict[str, Any]) -> str:
    lines = [f"[{name}]"]
    for k, v in values.items():
        if isinstance(v, dict):
            continue
        lines.append(f"{k} = {_toml_value(v)}")
    return "\n".join(lines) + "\n"


def fit_tutor(
    log_paths: list[str],
    out: str | Path,
    *,
    model: str = "human",
    tutor: str | None = None,
    max_delay: int = 6,
    ppc: str | Path | None = None,
) -> dict[str, Any]:
    """Fit ``model`` to the tutor of the step logs, write ``out`` (and the predictive-check
    plot ``ppc``); returns the fitter's result."""
    from hri.steplog import read_step_logs

    if not 1 <= max_delay <= 30:
        raise HRIError(f"--max-delay {max_delay}: expected 1..30 steps")
    if Path(out).is_dir():
        raise HRIError(f"--out {out}: is a directory; expected the path of the .toml to write")
    check_out(
        out,
        log_paths,
        read_suffixes=(".npz",),
        ours=starts_with(b"# hri fit-tutor"),
        what="hri fit-tutor",
    )
    if ppc is not None:
        check_out(ppc, [*log_paths, out], flag="--ppc", read_suffixes=(".npz",))
    ppc = None if ppc is None else _ppc_path(ppc)  # before the fit: its plot must be writable
    fitter = registry.load("hri.tutor_fitters", model)
    logs = read_step_logs(log_paths)
    result = fitter(logs, tutor=tutor, max_delay=max_delay)
    ll = result["loglik"]
    header = [
        f"# hri fit-tutor --model {model}: maximum-likelihood parameters from",
        *[f"#   {p}" for p in log_paths],
        f"# log-likelihood: fitted {ll['fitted_total']:.2f}, defaults {ll['defaults_total']:.2f}",
        '# use it in a scenario: [[tutors]] id = "'
        + model
        + '" params_file = "'
        + Path(out).name
        + '"',
        "",
        f'model = "{model}"',
        "",
    ]
    text = "\n".join(header) + toml_table("params", result["params"])
    text += "\n# what was fitted (not read by scenarios)\n" + toml_table("fit", _flat_fit(result))
    if ppc is not None and "predict" not in result:  # refused before anything is written
        raise HRIError(f"tutor fitter {model!r} gives no predictive simulator: no --ppc plot")
    from hri.results import write_atomic

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(out, text)
    if ppc is not None:
        result["ppc_path"] = plot_predictive_check(
            result["feedback_data"], result["params"], result["predict"], ppc
        )
    return result


def _ppc_path(ppc: str | Path) -> Path:
    """The plot's path: a format matplotlib writes (``.png`` added to a bare name)."""
    from matplotlib.backend_bases import FigureCanvasBase

    path = Path(ppc)
    if path.is_dir():
        raise HRIError(f"--ppc {ppc}: is a directory; expected the path of the plot to write")
    if not path.suffix:
        return path.with_name(path.name + ".png")
    formats = FigureCanvasBase.get_supported_filetypes()
    if path.suffix[1:].lower() not in formats:
        raise HRIError(
            f"--ppc {ppc}: matplotlib does not write {path.suffix!r}; expected one of "
            + ", ".join(f".{f}" for f in sorted(formats))
        )
    return path


def _unfitted(estimates: dict[str, Any], key: str) -> str:
    """`` (default: no rays in the logs)`` where the logs held none of these rays (the
    value printed is then the default, not a fit)."""
    est = estimates.get(key)
    return " (default: no rays in the logs)" if isinstance(est, dict) and est.get("n") == 0 else ""


def _flat_fit(result: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for part, value in result["loglik"]["fitted"].items():
        out[f"loglik_{part}"] = value
    for part, value in result["loglik"]["defaults"].items():
        out[f"loglik_defaults_{part}"] = value
    for key, est in result.get("estimates", {}).items():
        if isinstance(est, dict) and "interval" in est and est["interval"] is not None:
            out[f"{key}_interval"] = [round(x, 6) for x in est["interval"]]
            out[f"{key}_n"] = est["n"]
    if result.get("not_estimated"):
        out["not_estimated"] = list(result["not_estimated"])
    delay = result.get("estimates", {}).get("delay", {})
    if "mean" in delay:
        out["delay_mean"] = delay["mean"]
        out["delay_free_pmf"] = delay["free_pmf"]
    for key, value in result.get("data", {}).items():
        if not isinstance(value, dict):
            out[f"data_{key}"] = value
    out["seconds"] = round(result.get("seconds", 0.0), 3)
    return out


def plot_predictive_check(
    data: Any,
    params: dict[str, Any],
    predict: Any,
    path: str | Path,
    n_sims: int = 200,
    seed: int = 0,
) -> Path:
    """Posterior-predictive check: per episode, the logged rates of positive and negative
    feedback (per step) against the fitted model replayed on the same judged actions
    (median and 90% band of ``n_sims`` simulations). ``predict(data, params, n, rng)``:
    the model's simulator, ``(n, T)`` sayings in {-1, 0, +1}."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    rng = np.random.default_rng(seed)
    sims = predict(data, params, n_sims, rng)
    episodes = np.unique(data.episode)
    counts = np.bincount(data.episode, minlength=len(episodes)).astype(float)
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4), sharex=True)
    for ax, sign, name in ((axes[0], 1, "positive"), (axes[1], -1, "negative")):
        logged = np.bincount(data.episode, data.said == sign, len(episodes)) / counts
        sim = np.stack([np.bincount(data.episode, s == sign, len(episodes)) / counts for s in sims])
        lo, med, hi = np.percentile(sim, [5, 50, 95], axis=0)
        ax.fill_between(episodes, lo, hi, color="tab:blue", alpha=0.25, label="fitted model, 90%")
        ax.plot(episodes, med, color="tab:blue", lw=1.2, label="fitted model, median")
        ax.plot(episodes, logged, "k.", ms=4, label="logged")
        ax.set_title(f"{name} feedback per step")
        ax.set_xlabel("episode of the session")
    axes[0].set_ylabel("rate")
    axes[0].legend(fontsize=7, frameon=False)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return path


#: the parameters the human model's summary lines show (another model's are listed by name)
_HUMAN_SUMMARY = frozenset(
    {
        "consistency", "likelihood", "positive_bias", "delay_distribution", "delay_min",
        "delay_max", "delay_p", "fatigue_tau", "attention_floor", "point_noise", "gaze_noise",
        "wrong_referent_rate",
    }
)  # fmt: skip


def report_lines(result: dict[str, Any], out: Path) -> list[str]:
    """What ``hri fit-tutor`` prints: the human model's parameters in groups, any other
    model's parameters one per line by name."""
    p, ll = result["params"], result["loglik"]
    est = result.get("estimates", {})
    data = result.get("data", {})
    lines = [
        f"fitted {data.get('episodes', '?')} episodes, {data.get('steps', '?')} steps, "
        f"{data.get('labels', '?')} labels in {result.get('seconds', 0.0):.2f} s"
    ]
    if _HUMAN_SUMMARY <= p.keys():
        lines += [
            f"  consistency C {p['consistency']:.3f}   likelihood L {p['likelihood']:.3f}   "
            f"positive bias {p['positive_bias']:.3f}",
            f"  delay {p['delay_distribution']} [{p['delay_min']}, {p['delay_max']}]"
            + (f" p={p['delay_p']:.3f}" if p["delay_distribution"] == "geometric" else "")
            + (
                f" (mean {est['delay']['mean']:.2f} steps)"
                if "delay" in est and "delay_min" not in result.get("not_estimated", ())
                else ""
            ),
            f"  fatigue tau {p['fatigue_tau'] if p['fatigue_tau'] is not None else 'none'}   "
            f"attention floor {p['attention_floor']:.3f}",
            f"  pointing noise {p['point_noise']:.4f} rad{_unfitted(est, 'point_noise')}   "
            f"gaze noise {p['gaze_noise']:.4f} rad{_unfitted(est, 'gaze_noise')}   "
            f"wrong referent {p['wrong_referent_rate']:.3f}",
        ]
    else:
        lines += [f"  {key} {_shown(value)}" for key, value in p.items()]
    if result.get("not_estimated"):
        lines.append(
            f"  warning: {data.get('labels', 0)} feedback labels: "
            f"{', '.join(result['not_estimated'])} not estimated (kept as logged, or the "
            "defaults); log a session with feedback to fit them"
        )
    parts = "".join(
        f"; {part} {ll['fitted'][part]:.2f} vs {ll['defaults'][part]:.2f}"
        for part in ll.get("fitted", {})
        if part in ll.get("defaults", {})
    )
    lines += [
        f"log-likelihood: fitted {ll['fitted_total']:.2f}, defaults {ll['defaults_total']:.2f}"
        + (f" ({parts[2:]})" if parts else ""),
        f"wrote {out}",
    ]
    return lines


def _shown(value: Any) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)
