"""The drivers: one run end to end, sensitivities, studies, grid convergence and sweeps.
Imports everything below; only the command line imports it."""
