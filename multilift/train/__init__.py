"""MAPPO trainer: config, networks, losses, the jitted update, the run loop, checkpoints, logs.

Importing the package imports no JAX (the report reads run folders through `run_folder`); the
trainer is `multilift.train.runner.train`, its algorithm `multilift.train.mappo.MAPPO`.
"""
