# The robosuite kitchen of sim/: fixture sizes, room layout, object pool, sampler and skill
# settings. Every tunable number of sim/ lives here (sim.scene.load_scene_config reads it).

room:
  half_size: 2.2          # the room is [-2.2, 2.2]^2 metres
  wall_height: 1.6
  wall_thickness: 0.05

robot:
  start: [0.0, 0.0, 0.0]  # base x, y, yaw at reset
  camera: beast_head      # the robot camera added to the mobile base
  camera_pos: [0.5, 0.0, 0.62]   # on the torso support, metres
  camera_pitch_deg: 32            # downwards tilt
  camera_fovy: 70
  reach: 1.25             # max horizontal distance from the base centre to a target it can handle
  approach_distance: 0.5 # base centre to a fixture's front face after goto
  object_approach: 0.75   # base centre to a movable object after goto an object not on a fixture
  move_step: 0.5          # metres per move forward/backward
  footprint_radius: 0.35  # base clearance used by move/goto collision checks
  carry_offset: [0.0, 0.0, -0.06]  # held object's centre relative to the grip site
  arm_carry_qpos: [0.0, -0.6, 0.0, -2.6, 0.0, 2.0, 0.785]  # tucked behind the head camera's view
  ik:                     # fast fidelity's kinematic reaches (sim.arm.ArmIK)
    tolerance: 0.02       # m; a reach that ends farther from its target is TargetOutOfRange
    damping: 0.05         # damped least squares lambda
    max_step: 0.25        # largest joint change per iteration (rad, m)
    axis_weight: 0.3      # pull of the gripper's approach axis (down / forward) against position
    axis_iterations: 40
    iterations: 150       # position-only iterations after the axis phase
    base_weight: 0.4      # the base roll counts less, so the arm reaches first
    base_roll: 0.35       # m the base may roll along its heading to extend a reach (it rolls back)
    follow_waypoints: 4   # handle poses the gripper follows along a door arc or drawer slide
    place_lift: 0.03      # m above the placement spot where the gripper lets go
    hover: 0.12           # m above a pour / fill / clean target for the reach over it
  gripper_open: 0.04
  gripper_closed: 0.0

physics:
  settle_steps: 60        # mj_step substeps after each skill
  control_freq: 20

render:
  camera_size: 128
  min_visible_pixels: 6   # an instance with fewer pixels is not "visible"

# Fixture slots: (x, y) of the footprint centre along the walls; the sampler assigns fixtures to
# slots. Fronts face the room centre.
slots:
  - [-1.1, 1.85]
  - [0.0, 1.85]
  - [1.1, 1.85]
  - [-1.1, -1.85]
  - [0.0, -1.85]
  - [1.1, -1.85]
  - [1.85, 1.05]
  - [1.85, 0.0]
  - [1.85, -1.05]
  - [-1.85, 1.05]
  - [-1.85, 0.0]
  - [-1.85, -1.05]
  - [1.85, 1.85]
  - [-1.85, 1.85]
  - [1.85, -1.85]
  - [-1.85, -1.85]

fixtures:
  table: {width: 0.9, depth: 0.6, height: 0.75, wall: 0.04, surface_height: 0.2}
  counter: {width: 0.9, depth: 0.6, height: 0.9, surface_height: 0.2}
  shelf: {width: 0.8, depth: 0.35, height: 1.2, wall: 0.03, shelf_height: 0.8, surface_height: 0.2}
  cabinet: {width: 0.6, depth: 0.5, height: 0.8, wall: 0.03, base_height: 0.4, open_angle: 1.6, door_damping: 2.0}
  drawer: {width: 0.6, depth: 0.5, height: 0.8, wall: 0.02, drawer_height: 0.18, travel: 0.32}
  microwave: {width: 0.42, depth: 0.4, height: 0.28, wall: 0.02, base_height: 0.8, panel: 0.14,
              open_angle: 1.6, button_radius: 0.02, button_travel: 0.01, door_damping: 1.0}
  fridge: {width: 0.7, depth: 0.6, height: 0.95, wall: 0.03, base_height: 0.45, open_angle: 1.6, door_damping: 2.0}
  sink: {width: 0.8, depth: 0.6, height: 0.9, wall: 0.02, basin_width: 0.45, basin_depth: 0.35, basin_height: 0.2}
  time_machine: {width: 0.42, depth: 0.42, height: 0.32, wall: 0.02, base_height: 0.75, panel: 0.14,
                 open_angle: 1.6, button_radius: 0.02, button_travel: 0.01, door_damping: 1.0}
  color_changer: {width: 0.6, depth: 0.5, height: 0.8, plate_radius: 0.14, button_radius: 0.022,
                  button_travel: 0.01, surface_height: 0.2}
  fuse_box: {width: 0.36, depth: 0.2, height: 0.36, wall: 0.02, post_height: 0.85, open_angle: 1.6,
             lever_length: 0.1, lever_off: -0.15, lever_on: 1.2}
  trash_can: {width: 0.4, height: 0.5, wall: 0.02}
  lamp: {height: 1.4, bulb_radius: 0.09}

# Which fixtures need mains power (the fuse box lever) to work.
powered_devices: [microwave, time_machine, color_changer, lamp, fridge]
lamp_on_emission: 1.0
lamp_on_rgba: [1.0, 0.95, 0.6, 1.0]
lamp_off_rgba: [0.35, 0.35, 0.3, 1.0]
display_on_rgba: [0.1, 0.9, 0.2, 1.0]
water_rgba: [0.3, 0.5, 1.0, 0.6]

# Receptacle capacity (objects at once); receptacles not listed hold what fits on their region.
capacity: {microwave: 1, time_machine: 1, color_changer: 1, bowl: 1, plate: 1, fuse_box: 0}

# Movable objects: the pool built into the env. `count` instances of each symbol; the first is
# named by the symbol, the others <symbol>_2, <symbol>_3 (a scene uses a subset; the rest are
# parked outside the room, so any scene over the same pool reuses the compiled model).
pool: {mug: 1, cup: 2, bowl: 1, plate: 1, bottle: 1, apple: 1, lemon: 1, banana: 1, bread: 1, can: 1,
       milk: 1, cereal: 1, tape: 1, spoon: 1}
park: [0.0, 0.0, -5.0]     # where unused pool objects wait (below the floor, collisions off)

# Procedural object sizes (metres): radius r, height h, wall t.
objects:
  mug: {r: 0.04, h: 0.09, t: 0.006}
  cup: {r: 0.05, h: 0.10, t: 0.005, scale_step: 0.3}  # cup_2 is 30% larger, so it can cover cup
  bowl: {r: 0.075, h: 0.06, t: 0.006}
  plate: {r: 0.1, h: 0.012}
  apple: {r: 0.035}
  banana: {r: 0.018, h: 0.16}
  tape: {r: 0.035, h: 0.03}
  spoon: {r: 0.01, h: 0.14}

colours:
  red: [0.85, 0.1, 0.1, 1.0]
  green: [0.1, 0.7, 0.15, 1.0]
  blue: [0.1, 0.25, 0.85, 1.0]
  yellow: [0.95, 0.85, 0.1, 1.0]
  white: [0.95, 0.95, 0.95, 1.0]
  black: [0.08, 0.08, 0.08, 1.0]
  brown: [0.45, 0.28, 0.12, 1.0]
  orange: [0.95, 0.5, 0.05, 1.0]
  pink: [0.95, 0.5, 0.7, 1.0]
  purple: [0.5, 0.15, 0.6, 1.0]
  gray: [0.5, 0.5, 0.5, 1.0]
# Default colours (when a scene does not say); robosuite mesh objects keep their texture then.
default_colours: {table: brown, counter: gray, shelf: brown, cabinet: white, drawer: white, microwave: black,
                  fridge: white, sink: white, time_machine: purple, color_changer: gray, fuse_box: gray,
                  trash_can: green, lamp: black}

sampler:
  n_objects: [5, 9]          # movable instances per scene (inclusive range)
  p_inside_closed: 0.25      # chance an object starts inside a closed container
  p_under_cup: 0.15          # chance a coverable object starts under a cup (nested cup under cup too)
  p_unpowered: 0.3           # chance the scene starts with the fuse box lever down
  p_broken: 0.2
  p_dirty: 0.2
  p_recolour: 0.5            # chance a procedural object gets a sampled colour
  p_door_open: 0.1           # chance an openable starts open
  shuffle_layout: true       # permute fixtures over slots
  surfaces: [table, counter, shelf, sink, color_changer]
  containers: [cabinet, drawer, fridge, microwave, time_machine]
  coverable: [apple, lemon, tape]
  placement_margin: 0.01     # clearance between placed footprints (m)
  placement_tries: 40
  max_fill: 0.4              # at most this fraction of a region's area is covered by sampled footprints
  redraws: 5                 # an unplaceable draw (rare) is redrawn this many times, deterministically
