# The runtime vision backend used for grounding: `maskrcnn` (the trained model, packaged by
# beast-train-vision at runtime_dir) or `oracle` (the world's ground-truth instance segmentation).
backend: oracle
checkpoint_dir: artifacts/runtime_vision   # maskrcnn: the packaged weights (relative to the working directory)
device: cpu
score_threshold: 0.5      # candidate masks below this confidence are ignored (the paper's threshold)
proposals: 300            # maskrcnn: region proposals kept after the RPN (the model's own: 1,000; Faster R-CNN
                          # tested with 300): box and mask heads run on fewer regions, about 1.6x faster
fallback_score_threshold: 0.1   # no mask of the asked-for class at score_threshold: its most confident one
                          # at this score or more (small movables score 0.3-0.5 from the fixture; null: off)
min_pixels: 4             # oracle: instances smaller than this are not candidates
colours: colours.yaml     # beside this file
on_tolerance_m: 0.06      # "the X on the Y": X's lowest points within this of Y's top, centre over Y
