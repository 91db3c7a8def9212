# Regression gate of beast-report (gate=true): how far a metric may fall below the reference
# (eval/reference/<scale>.json) before the gate fails. Rates and accuracies are fractions in
# [0, 1], so 0.02 is two percentage points. The first pattern (fnmatch glob over the dotted
# metric name) that matches decides; `default` covers the rest.
default: 0.02
tolerances:
  # predictor: one CI-scale training run (6000 examples, 4 epochs) against the reference run. Another
  # CPU (another float order) is another training run, and the per-split scores of such runs spread
  # widely (the unsure split: 0.75-0.99 over five runs; 150 examples of which training saw ~140).
  # Measured with `python benchmarks/predictor_seed_spread.py` (seeds 0-4, docs/BENCHMARKS.md):
  # each tolerance is the largest drop below the reference seen + one sd, rounded up. The pooled
  # `augmented` score (every split together) moves least and is held tightest.
  "predictor.augmented.*": 0.04
  "predictor.unsure.full_sequence.*": 0.20
  "predictor.unsure.*": 0.10
  "predictor.combinations.full_sequence.*": 0.13
  "predictor.combinations.*": 0.07
  "predictor.heldout.full_sequence.*": 0.13
  "predictor.heldout.*": 0.06
  "predictor.compound.full_sequence.*": 0.10
  "predictor.complex.full_sequence.*": 0.08
  "predictor.*": 0.05                # navigation, none, and the parallel scores of compound, complex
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
