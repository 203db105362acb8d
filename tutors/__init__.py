"""The built-in tutor policies: what a simulated teacher decides to show or say.

Each module holds one tutor, registered under the entry-point group
``hri.tutors`` with a stable id:

============  =========================================  =============================
id            class                                      channels
============  =========================================  =============================
demonstrator  :class:`tutors.demonstrator.Demonstrator`  demo
pointer       :class:`tutors.pointer.Pointer`            point
gazer         :class:`tutors.gazer.Gazer`                gaze
feedback      :class:`tutors.feedback.FeedbackTutor`     feedback
human         :class:`tutors.human.HumanTutor`           demo, point, gaze, feedback
silent        :class:`tutors.silent.Silent`              (none: the control condition)
============  =========================================  =============================

Tutors read only the scene-agnostic privileged observation documented in
:class:`hri.scenes.base.SocialScene`, so every tutor works on every scene.
This package imports none of its modules: the registry imports each one lazily.
"""
