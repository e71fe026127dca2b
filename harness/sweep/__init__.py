"""Parameter sweeps: grids, the worker that runs one case, the runner (in process or on Dask)."""
