"""The ``meshcurv`` command: ``compute``, ``info``, ``render``, ``demo`` and the tool verbs.

The entry point is :func:`meshcurv.cli.main.main`.
"""
