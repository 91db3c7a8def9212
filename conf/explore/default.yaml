# RoboEXP exploration (runtime/explore): every tunable number of the explorer lives here.

vision:
  backend: oracle            # oracle: ground-truth segmentation from the world's render; maskrcnn: the trained model
  min_pixels: 8              # an instance mask with fewer pixels is dropped
  checkpoint_dir: artifacts/runtime_vision   # maskrcnn: the packaged weights (beast-train-vision)
  score_threshold: 0.5       # maskrcnn: detections below this confidence are dropped
  proposals: 300             # maskrcnn: region proposals kept after the RPN (as conf/runtime/vision.yaml)

camera:                      # the virtual wrist camera ("move wrist camera to [position]")
  size: 128                  # square image, pixels
  fovy: 60                   # degrees
  max_reach: 1.25            # the wrist camera stays within this horizontal distance of the base
  scan_forward: 0.35         # scan view: camera this far ahead of the base ...
  scan_height: 1.55          # ... at this height ...
  scan_look_ahead: 0.95      # ... looking at a point this far ahead of the base ...
  scan_look_height: 0.7      # ... at this height
  front_forward: -0.3        # front view (under shelf boards, handles low on doors): camera this far ahead of the base ...
  front_height: 1.1          # ... at this height ...
  front_look_ahead: 0.9      # ... looking at a point this far ahead ...
  front_look_height: 0.6     # ... at this height (low enough to see cabinet handles)
  inspect_distance: 0.85     # inspect view of an opened fixture: camera this far out from its front face
  inspect_above: 0.45        # ... and this far above the region it looks at
  inspect_depth: 0.2         # ... looking this far behind the face (at most half the fixture's depth)
  inspect_from_map: true     # learned vision: aim the inspect view at the floor plan's inside region, not the estimated frame
  drawer_look_ahead: 0.13    # an open drawer: look at a point this far out from the closed handle ...
  drawer_look_below: 0.04    # ... and this far below it ...
  drawer_inspect_out: 0.45   # ... from this far further out ...
  drawer_inspect_above: 0.6  # ... and this far above
  spot_back: 0.3             # a lifted object's spot: camera this far toward the robot ...
  spot_above: 0.55           # ... and this far above the spot

memory:
  voxel_size: 0.02           # metres
  iou_threshold: 0.15        # a new instance merges into a node of the same label at this voxel IoU
  containment_threshold: 0.5 # ... or when this fraction of the smaller voxel set lies in the other
  move_tolerance: 0.04       # a re-observed movable whose centroid shifted less than this stayed put ...
  stay_overlap: 0.3          # ... as did one with this fraction of its voxels next to its old ones; else it moved
  carve_depth_tolerance: 0.04  # a node is seen through when the view's depth is beyond it by this much
  carve_fraction: 0.6        # ... for at least this fraction of its projected points -> removed
  carve_min_points: 8
  plan_slack: 1.5            # a learned fixture mask's points count within this x the floor plan's footprint radius of its centre ...
  plan_slack_open: 3.5       # ... this x while the fixture is open (a door swung out); the rest is a misdetection

relations:
  support_gap: 0.05          # an object's bottom within this of a support's top counts as "on"
  inside_margin: 0.01        # containment box shrink (metres)
  under_margin: 0.02         # a covered object's footprint lies inside the cup's by this margin
  part_distance: 0.06        # a part belongs to the fixture whose geometry is this close

decision:
  backend: commonsense       # commonsense (no network) | llm (OpenAI-compatible endpoint, off unless url set)
  door_open_angle: 1.6       # radians a revolute door swings (commonsense prior)
  door_margin: 0.06          # added to the hinge-to-handle radius
  door_past_open: 0.0        # m beyond the fully open leaf's plane that still counts as in its sweep
  drawer_travel: 0.36        # metres a drawer slides out (prior), incl. margin
  drawer_below_handle: 0.12  # the pull path spans this far below the handle ...
  drawer_above_handle: 0.12  # ... and above
  lateral_margin: 0.03
  min_blocking_points: 3     # memory points of an object inside a swept volume that make it a blocker
  llm:
    url: null                # e.g. http://localhost:8000/v1 ; null keeps the LLM module off
    model: gpt-4o
    api_key_env: OPENAI_API_KEY
    cache_dir: artifacts/explore/llm_cache
    timeout_s: 60
    temperature: 0.0

actions:
  idle_receptacles: [counter, table, shelf, sink]   # "idle space" for lifted covers and moved blockers
  max_steps: 200             # explorer loop guard (popped stack entries)
  obstruction_retries: 2     # an open is re-verified this often after moving blockers
  resolve_radius_m: 0.15     # learned vision: a node is acted on as the object within this of where it was seen

metrics:
  align_max_distance: 0.5    # learned vision: a node matches a ground-truth instance of its label this close (m)

suites:
  size: 8                    # scenes per suite (benchmark default; ~6 min for both methods on 2 cores)
  seed: 7000                 # suite scenes are seeded from here
  names: [drawers, doors, drawers_and_doors, recursive, obstruction, intervention]

render:
  png_dpi: 110
  frames: true               # cli: write the RGB frames it observed
