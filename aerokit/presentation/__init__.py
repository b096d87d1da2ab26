"""What aerokit shows of results: tables for the console, the HTML report and JSON, and figures.

The figures are matplotlib (:mod:`~aerokit.presentation.plots`) and Bokeh
(:mod:`~aerokit.presentation.interactive`, for the HTML report), each imported only when used:
importing this package imports neither. The presentation reads results and their analysis; it
imports no driver (it neither builds nor solves) and nothing of the command line.
"""
