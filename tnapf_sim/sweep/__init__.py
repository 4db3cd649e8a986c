"""The engine that runs many jobs, here or on a Dask cluster (``runner``), the kinds of job it
can run (``jobs``: a registry the experiments fill), and the folder a study's results live in
(``store``). It imports no experiment. Only this package imports dask, and only when jobs are
sent to a cluster."""
