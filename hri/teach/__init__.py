"""``hri teach``: a person teaches the robot in the browser (see docs/teaching.md).

:mod:`hri.teach.live` runs the session without any web code (tests drive it directly);
:mod:`hri.teach.app` serves it (Starlette + uvicorn, optional extra ``teach``), imported
only by the ``hri teach`` command.
"""
