"""The orchestration layer between `eval` and the entry points: the one place a composed Hydra
config becomes typed configs (`config`), the folders and their file names (`layout`), one run
or seed set trained into its folder (`training`, `seeds`), one scenario evaluated
(`evaluation`). Plain functions that return results and raise ValueError naming the key;
`multilift.run`, `multilift.eval`, ablation cells and tuning trials call them.

Importing the package (and `layout`) imports no JAX.
"""
