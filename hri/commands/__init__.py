"""One module per ``hri`` command, each with ``main(args) -> int``.

:mod:`hri.cli` builds the parser and imports only the module of the command it runs, so
``hri --help`` and ``hri list`` import none of the others' dependencies.
"""
