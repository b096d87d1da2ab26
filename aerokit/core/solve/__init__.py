"""IPOPT on a transcribed problem (options, progress, signals), the stages a run solves, and
the native libraries' settings. Imports ocp and below."""
