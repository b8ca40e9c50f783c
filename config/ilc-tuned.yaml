# The ILC study's best (docs/tuning.md (b), config/studies/ilc.yaml, trial 57 of 200) over the
# project's ILC: a config includes it in place of config/ilc-default.yaml.
include: ilc-default.yaml
joints:
  settings:
    learning:
      ilc:
        learning_gain: 0.6747118532869644
        harmonics: 1
        nodes: 81
        lead_ticks: 23
        rate_limit: 0.013750318166142193
