"""The navigation stack in Nav2's shape, run end to end: mapping, the layered costmap, planning,
localisation and the drive (``pipeline``: a ``NavigationRequest`` in, a ``NavigationRun`` out);
the navigator and its state machine (``navigator``), the drive loop (``drive``), controllers,
goal and progress checkers (``controllers``) and behaviours (``behaviors``) chosen by name; what
watches a run (``observers``). It knows no paper: ``tnapf_sim.experiments`` does."""
