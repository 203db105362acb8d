"""Fitting the human-teacher model (:mod:`tutors.human`) to step logs (``hri fit-tutor``)."""

from tutors.fit.human import fit_human

__all__ = ["fit_human"]
