"""Parameter sweeps: the sweep file and its points (:mod:`.spec`), which point to solve next
(:mod:`.planner`) and the solves on a Dask cluster or in this process (:mod:`.runner`)."""
