"""The ``meshcurv`` command: ``compute``, ``info``, ``render``, ``demo``, ``sample``, tool verbs.

One module per verb (``geodesic``, ``flow``, ``features`` and ``segment`` together in
:mod:`meshcurv.cli.tools`), sharing :mod:`meshcurv.cli.common`. The entry point is
:func:`meshcurv.cli.main.main`.
"""
