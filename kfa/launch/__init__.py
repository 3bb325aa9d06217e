"""The run layer: the Hydra app (``kfa.run``), the ``kfa.eval`` command, the typed config schema and its
validation, run folders, sweeps and their jobs, the run context algorithms get, and the resolvers."""
