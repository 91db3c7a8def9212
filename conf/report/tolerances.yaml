# Regression gate of beast-report (gate=true): how far a metric may fall below the reference
# (eval/reference/<scale>.json) before the gate fails. Rates and accuracies are fractions in
# [0, 1], so 0.02 is two percentage points. The first pattern (fnmatch glob over the dotted
# metric name) that matches decides; `default` covers the rest.
default: 0.02
tolerances:
  "predictor.heldout.*": 0.06        # held-out wording: the noisiest split at CI scale
  "predictor.*": 0.05                # 300 examples per split (unsure has 150); float order can differ across CPUs,
                                     # and a fresh CI-scale run was never compared with the reference on a second machine
  "baselines.*": 0.005               # rule and nearest-neighbour code: deterministic
  "qualitative.*": 0.17              # two of the twelve tricky instructions
  "vision.oracle.*": 0.005           # ground truth as predictions: an exact bound
  "vision.maskrcnn.*": 0.02          # the committed detector (scale.vision.weights) on 380 seeded frames: inference
                                     # is deterministic up to float order across CPUs
  "missions.*.success_rate": 0.15    # the overall rate over every type (24 missions at CI scale)
  "missions.*.by_type.*": 1.0        # 2 missions per type at CI scale: one flip is 50 points, so per type is
                                     # reported, not gated (the overall rate above guards the agent)
  "missions.*": 0.10
  "exploration.*.median_ged": 1.0    # graph edits (a count, not a fraction)
  "exploration.*.actions_per_minimum": 0.15
  "exploration.*": 0.01              # seeded scenes, oracle vision: any lost scene fails
# higher is worse for these: a "drop" is a rise
lower_is_better: ["*.median_ged", "*.unexplored", "*.actions_per_minimum"]
# never gated (timings depend on the machine and its load; counts are not scores)
ungated: ["timing.*", "*.timing.*", "performance.*", "*_ms*", "*.seconds*", "*_s", "*.n"]
