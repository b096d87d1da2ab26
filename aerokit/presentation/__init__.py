"""What aerokit shows of results: tables for the console, the HTML report and JSON, and figures.

Each table is built once as data (:mod:`~aerokit.presentation.table`, by the builders of
:mod:`~aerokit.presentation.lap_tables`, :mod:`~aerokit.presentation.analysis_tables` and
:mod:`~aerokit.presentation.run_tables`) and rendered three ways
(:mod:`~aerokit.presentation.render`): a rich table, an HTML table, a dict for ``--json``.
The figures are matplotlib (:mod:`~aerokit.presentation.plots`) and Bokeh
(:mod:`~aerokit.presentation.interactive`, for the HTML report), each imported only when used:
importing this package imports neither. The presentation reads results and their analysis; it
imports no driver (it neither builds nor solves) and nothing of the command line.
"""
