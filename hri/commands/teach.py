"""``hri teach``: a person teaches the robot live in a browser page."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from hri.commands.preflight import preflight
from hri.errors import HRIError, interrupt_status


def main(args: argparse.Namespace) -> int:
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
    preflight(sc)
    try:  # the web stack is an optional extra, imported only here
        from hri.teach.app import TeachServer, bind, url, uvicorn_server
    except ImportError as exc:
        raise HRIError(
            f"hri teach needs the optional extra: pip install 'hri-sim[teach]' ({exc.name} is missing)"
        ) from None
    from hri.teach.live import LiveTeaching

    out = Path(args.out) if args.out else sc.out_dir().parent / f"{sc.name}-teach"
    _check_writable(out / "steps")  # before anyone teaches: an episode must have somewhere to go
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


def _check_writable(folder: Path) -> None:
    """Create ``folder`` and write a file in it, or say why not (``--out`` names it)."""
    import tempfile

    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise HRIError(
            f"--out: cannot write the step logs to {folder} ({exc.strerror or exc})"
        ) from None
