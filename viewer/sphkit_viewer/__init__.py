"""sphkit_viewer: replay sphkit runs in the browser (viser); ``sphkit view RUN``.

Modules: ``app`` (``serve``, the handle), ``viewer`` (state, GUI behaviour, render loop),
``source`` (lazy, live-aware frame source over ``sphkit.io.open_run``), ``gui`` (widgets),
``fields`` and ``paint`` (what to colour by, masks), ``colors`` (colour maps, legends),
``gauges`` (time-series chart), ``camera``, ``walls`` (wall particles; hook for wall
geometry), ``memory`` (RSS).
"""
