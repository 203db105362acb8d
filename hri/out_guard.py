"""An output path must not destroy what the command reads, nor a file some other tool wrote.

``hri segment DEMOS --out DEMOS`` replaced the recordings with their segments, and
``hri fit-tutor LOG.npz --out scenario.toml`` a scenario file with fitted parameters, both
with exit status 0. Commands that write one file check their ``--out`` here first.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path

from hri.errors import HRIError

__all__ = ["check_out", "starts_with"]


def check_out(
    out: str | Path,
    inputs: Iterable[str | Path],
    *,
    flag: str = "--out",
    read_suffixes: Iterable[str] = (),
    ours: Callable[[Path], bool] | None = None,
    what: str = "this command",
) -> None:
    """Refuse ``out`` when it is one of ``inputs``, when it lies in an input directory with a
    suffix read from there (``read_suffixes``: it would be read as an input next time), or
    when it exists and ``ours(path)`` says ``what`` did not write it."""
    target = Path(out).resolve()
    suffixes = {s.lower() for s in read_suffixes}
    for given in inputs:
        source = Path(given).resolve()
        if source == target:
            raise HRIError(
                f"{flag} {out}: is the input {given}; writing it would replace what is read; "
                f"choose another {flag}"
            )
        if source.is_dir() and source in target.parents and target.suffix.lower() in suffixes:
            raise HRIError(
                f"{flag} {out}: lies in the input directory {given}, whose {target.suffix} "
                f"files are read as inputs; choose another {flag}"
            )
    if ours is not None and target.is_file() and not ours(target):
        raise HRIError(
            f"{flag} {out}: exists and was not written by {what}; choose another {flag} or "
            "remove it first"
        )


def starts_with(prefix: bytes) -> Callable[[Path], bool]:
    """``ours`` for files whose first bytes are ``prefix`` (an empty file counts as ours)."""

    def check(path: Path) -> bool:
        try:
            with path.open("rb") as fh:
                head = fh.read(len(prefix))
        except OSError:
            return False
        return head == b"" or head == prefix

    return check
