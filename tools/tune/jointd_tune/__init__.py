"""jointd-tune: Optuna studies of real lockstep jointd runs, locally or as Slurm job arrays.

A study is a YAML spec (docs/tuning.md); every trial runs the jointd binary on each motion of the
spec with the trial's parameters merged over the motion's config, and scores its report.json.
"""
