"""What a run leaves: the result record, HDF5 files, atomic files, the checks record, comparisons
of results and the sweep index. Imports only :mod:`..contract`."""
