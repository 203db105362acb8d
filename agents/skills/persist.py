"""Saving and loading a skill learner: one JSON document, no pickle.

Format ``hri.skill-learner`` version 1::

    {"format": "hri.skill-learner", "version": 1,
     "params": {...},                      # the learner's parameters, as given
     "skills": [{"name", "referent_kind", "end_action", "needs", "learned"}, ...],
     "q": [[state, option, value], ...],   # state and option as nested lists (tuples in memory)
     "q_local": [[about, option, value], ...],  # values by what the option is about (backoff)
     "advice": [[state, option, delta], ...],
     "walls": {"size": n, "blocked": [[y, x, action], ...]},
     "q_shared": [[about without the task, option, value], ...],  # transfer across tasks
     "task": [[object, place], ...] | null,  # the current task: the goal relations shown
     "relations": [[task, [[object, place], ...]], ...],  # per task, for shaping
     "carried": [[task, [object, ...]], ...],
     "episodes": n, "n_demos": n}

A state is ``[held, at, relations, task]`` and an option ``[skill name, referent]`` with
referents as ``["object", colour, shape]`` or ``["place", k]``
(:mod:`agents.skills.symbols`). Loading checks the format, the version and every
field's type, and raises :class:`LearnerFileError` naming the file and the field.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Self

import numpy as np

from agents.skills.library import Skill
from agents.skills.values import OptionValues
from hri.errors import HRIError

__all__ = [
    "FORMAT",
    "VERSION",
    "LearnerFileError",
    "SavedLearner",
    "read_document",
    "to_tuples",
    "write_document",
]

FORMAT = "hri.skill-learner"
VERSION = 1
_REQUIRED = {
    "params": dict,
    "skills": list,
    "q": list,
    "q_local": list,
    "q_shared": list,
    "advice": list,
    "walls": dict,
    "relations": list,
    "carried": list,
    "episodes": int,
}


class LearnerFileError(HRIError, ValueError):
    """A learner file that cannot be read: not JSON, another format or version, or a bad field."""


def to_tuples(value: Any) -> Any:
    """Lists (from JSON) back to the tuples the learner keys its tables on."""
    if isinstance(value, list):
        return tuple(to_tuples(v) for v in value)
    return value


def write_document(path: str | Path, doc: dict[str, Any]) -> None:
    """Write atomically: a reader never sees half a file."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps({"format": FORMAT, "version": VERSION, **doc}))
    tmp.replace(path)


def read_document(path: str | Path) -> dict[str, Any]:
    """The checked document of a learner file (see the module docstring)."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise LearnerFileError(f"{path}: no such learner file") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise LearnerFileError(
            f"{path}: not a learner file (expected JSON of format {FORMAT!r}): {exc}"
        ) from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        found = doc.get("format") if isinstance(doc, dict) else type(doc).__name__
        raise LearnerFileError(f"{path}: format is {found!r}, expected {FORMAT!r}")
    if doc.get("version") != VERSION:
        raise LearnerFileError(
            f"{path}: version {doc.get('version')!r} of {FORMAT!r}; this hri reads version {VERSION}"
        )
    for key, kind in _REQUIRED.items():
        if not isinstance(doc.get(key), kind):
            raise LearnerFileError(
                f"{path}: key {key!r} must be a {kind.__name__}, got {type(doc.get(key)).__name__}"
            )
    for key in ("q", "q_local", "q_shared", "advice"):
        for i, entry in enumerate(doc[key]):
            if not (
                isinstance(entry, list)
                and len(entry) == 3
                and isinstance(entry[2], int | float)
                and not isinstance(entry[2], bool)
            ):
                raise LearnerFileError(
                    f"{path}: {key}[{i}] must be [state, option, number], got {entry!r:.80}"
                )
    return doc


class SavedLearner:
    """``save`` / ``load`` for :class:`~agents.skills.learner.SkillLearner` (a mixin over its
    tables), in the document format above."""

    def save(self, path: str | Path) -> None:
        """Write everything learned to ``path`` (JSON, :mod:`agents.skills.persist`)."""
        blocked = np.argwhere(self.walls_.blocked).tolist()
        write_document(
            path,
            {
                "params": self.params.model_dump(),
                "skills": [s.to_dict() for s in self.skills_],
                **{
                    name: [[s, o, v] for (s, o), v in table.items()]
                    for name, table in self.values_.tables().items()
                },
                "advice": [[s, o, v] for (s, o), v in self.advice_.items()],
                "walls": {"size": self.walls_.size, "blocked": blocked},
                "task": self.task_,
                "relations": [[t, sorted(r)] for t, r in self.relations_.items()],
                "carried": [[t, sorted(c)] for t, c in self.carried_.items()],
                "episodes": self.episode_ + 1,
                "n_demos": self.n_demos_loaded_ + len(self.demos_),
                "cue_agreement": list(self.grounding_.agreement),
            },
        )

    def load(self, path: str | Path) -> Self:
        """Restore what :meth:`save` wrote into this (set-up) learner; the parameters stay this one's."""
        doc = read_document(path)
        size = doc["walls"].get("size")
        if size != self.walls_.size:
            raise LearnerFileError(
                f"{path}: key 'walls.size' is {size!r}, this scene's floor is {self.walls_.size}"
            )
        try:
            skills = [Skill(**s) for s in doc["skills"]]
            values = OptionValues(self.params.q_init, self.params.transfer)
            for name, table in values.tables().items():
                table.update({(to_tuples(s), to_tuples(o)): float(v) for s, o, v in doc[name]})
            relations = {to_tuples(t): {to_tuples(r) for r in rs} for t, rs in doc["relations"]}
            carried = {to_tuples(t): {to_tuples(c) for c in cs} for t, cs in doc["carried"]}
            advice = {(to_tuples(s), to_tuples(o)): float(v) for s, o, v in doc["advice"]}
            blocked = np.zeros_like(self.walls_.blocked)
            n = self.walls_.size
            for y, x, a in doc["walls"]["blocked"]:
                if not (0 <= int(y) < n and 0 <= int(x) < n and 0 <= int(a) < blocked.shape[2]):
                    raise IndexError(f"walls.blocked entry {[y, x, a]} lies outside the floor")
                blocked[y, x, a] = True
            # everything is read before anything is set: a bad entry leaves the learner as it was
            episode = int(doc["episodes"]) - 1
            n_demos = int(doc.get("n_demos", 0))
            agreement = [float(v) for v in doc.get("cue_agreement", (2.0, 1.0))]
            task = to_tuples(doc.get("task"))
            if task is not None and not (
                isinstance(task, tuple) and all(isinstance(r, tuple) and len(r) == 2 for r in task)
            ):  # a dict failed later, on use, as unhashable; a string was taken as a task
                raise ValueError(
                    f"key 'task' is {str(doc.get('task'))[:80]}, expected null or a list of "
                    "[object, place] pairs"
                )
            hash(task)
        except (TypeError, ValueError, IndexError) as exc:
            raise LearnerFileError(f"{path}: a malformed entry: {exc}") from None
        self.skills_, self.values_, self.advice_ = skills, values, advice
        self.relations_, self.carried_ = relations, carried
        self.task_ = task
        self.walls_.restore(blocked)
        self.episode_ = episode
        self.n_demos_loaded_ = n_demos
        self.grounding_.agreement = agreement
        return self
