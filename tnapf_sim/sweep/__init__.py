"""Studies of many runs: a spec (``spec``), the engine that runs its jobs here or on a Dask
cluster (``runner``), and the folder its results live in (``store``). Only this package imports
dask, and only when jobs are sent to a cluster."""
