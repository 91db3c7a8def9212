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
  arm_level_qpos: [0.0, 0.3, 0.0, -1.5, 0.0, 3.37, 0.785]  # hand level, forward: the IK seed for a level carry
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
  # substeps per update of the robot's controllers (their torques held in between); 1 is robosuite's
  # env.step (an update every 2 ms substep). The controllers' Python is two thirds of a physics step:
  # 3 (167 Hz) makes the skills about 20% faster at the same success (docs/BENCHMARKS.md)
  control_every: 3
  # physics fidelity (sim.physics_motion): the robot's own controllers step physics
  base:                   # mobile base, velocity controller
    kp: 2.0               # 1/s, base-frame position error -> velocity
    kp_yaw: 2.5
    deadband_smooth: 0.03 # m/s: the friction feed-forward fades in over this speed
    max_speed: 0.6        # m/s (actuator range 1)
    max_turn: 1.2         # rad/s (actuator range 1.5)
    tolerance: 0.02       # m at the goal pose
    yaw_tolerance: 0.04   # rad at the goal pose
    waypoint_tolerance: 0.12
    blocked_tolerance: 0.3  # m: a base stopped by a fixture this close to the goal pose has arrived
    unstick: 0.08         # m: a drive that starts pressed against a fixture first backs off this far
    unstick_tries: 2      # times a drive that stalls against a fixture backs off it and plans again
    footprint: [-0.55, 0.45, -0.25, 0.25]  # base and carried arm, box in the base frame (x0, x1, y0, y1)
    door_margin: 0.08     # m kept between that box and an open door's leaf
    box_allowance: 0.0    # m that box may go into a fixture's box on a planned way (start and goal aside)
    arm_speed: 0.3        # m/s: base speed limit while the arm works
    hold_arm_within: [0.02, 3.0]  # m, deg: a drive holds the arm's joints once the hand is this near its
                          # carry pose (the OSC lagged a turning base by 0.23 m); null: the OSC all the way
    stall_steps: 15       # control steps without progress before the base gives up on a waypoint
    max_steps: 400        # control steps per drive
    stop_steps: 4         # control steps holding still after arriving
    check_step: 0.05      # m between footprint checks along a path
    grid: 0.3             # m between the planner's candidate waypoints
    clear_sight: 0.8      # m: goto / a viewpoint whose pose is in an open door's leaf stands the nearest pose this
                          # near that is clear of the leaves and sees the fixture's front past them
    clear_reach_tries: 40 # goto an object there: of the clear, sighted poses nearest first, this many are
                          # IK-checked for a reach down to its top (none reaches: the nearest clear one)
    clear_boxes: 0.5      # m: a goto whose pose puts the base's box into another fixture's (at a corner fixture,
                          # its neighbour along a wall) stands the nearest pose this near whose box is clear
    escape: 0.4           # m near the start / goal where touching the same fixture is allowed
  arm:                    # operational-space controller tracking a moving target
    speed: 0.5            # m/s of the target
    turn_speed: 1.5       # rad/s of the target
    tolerance: 0.01       # m
    max_steps: 120        # control steps per arm move
    torso_step: 0.05      # m per unit torso action (its controller's output_max)
    joint_speed: 1.2      # rad/s along a joint-space path to an IK posture (sideways approaches)
    joint_approach_speed: 0.4  # rad/s for the last leg onto a handle
    joint_settle_steps: 8 # control steps holding the posture at the end of that path
    joint_settle_max: 40  # ... and at most this many, until every arm joint is within joint_settle_tol
    joint_settle_tol: 0.005  # rad
    joint_kp: 150.0       # N m/rad of the joint tracking (plus gravity compensation)
    joint_kd: 20.0
  grasp:
    pre_height: 0.12      # m above the grasp point
    overhead_clearance: 0.25  # m kept between the pre-grasp pose and a board above the grasp point, so
                          # that the wrist and link 7 of a hand pointing down pass under the board
    min_pre_height: 0.03  # m: but never lower than this above the grasp point
    side_under: [shelf, microwave, time_machine]  # a grasp under a low board here comes from the side (cabinet,
                          # fridge: from above; the time machine's cup, from above, stopped 0.18 m short: Table 4 find_hidden-001)
    side_below: 0.42      # m: "low": less than this from the top-down grasp point to the board above
    side_pre: 0.08        # m short of the object, level, before the last leg in
    side_room: 0.09       # m the grip point keeps from the fixture's side panels (the hand is 0.2 m across)
    side_low: 0.03        # m: the side grip's height above the object's bottom, at least (the hand's
    side_high: 0.05       # half-thickness over the board) and at most
    side_min_lift: 0.012  # m the hand must rise in the side grasp's probe lift (the object then follows it)
    side_pitch: 15        # degrees the side grasp's hand points down from level (its forearm clears the board)
    box_pitch: 25         # ... in a box (place.regrasp_in), for a grip less than box_low over its floor: the
    box_low: 0.07         # forearm clears the box's floor at its front edge (m)
    box_top_pitch: 5      # ... for a grip less than box_top under the box's top: the wrist clears the top
    box_top: 0.14         # in the probe lift (m)
    low_pitch: {microwave: 30, time_machine: 40, turned: 30}  # ... per box, for a thing lower than twice
                          # side_low (a tape, a lemon), taken at half its height; turned: by a hand turned along it
    side_depth: 0.03      # m of a deep object behind the side grip at most (the palm is 4 cm behind it)
    side_yaw: 35          # degrees: in a box, a thing too wide across the opening for a side grasp (a banana or a
    side_yaw_step: 5      # spoon lying across) is taken by a hand turned up to this far, the least turn first
    rim_pinch: [bowl, mug]  # rings too wide for the open fingers, in a box: the wall pinched at the rim's
                          # side, where it runs along the approach (the hand in over the rim, then down)
    rim_pitch: [10, 30]   # degrees down for it, at least and at most: the steepest that keeps link 6 rim_headroom
                          # under the box's top (a mug in the microwave: 15; at 20 link 6 met the top, at 10 the palm
                          # its front wall; a bowl in the time machine at 20: the forearm on the box's floor, at 25-30 held)
    rim_headroom: 0.08    # m between link 6 and the board above (its collision radius and a margin)
    rim_hover: 0.04       # m above the grip point the hand comes in at, over the rim
    rim_depth: 0.01       # m below the rim's top where the pads close
    hand_half: 0.1        # m: half the hand's length along the fingers' closing line (a ring's wall is
    hand_clearance: 0.04  # pinched where nothing stands higher than this above the grip under either end)
    finger_reach: 0.05    # m from the grip to the outside of an open fingertip, along the closing line
    hand_height: 0.3      # m above the grip that the hand and wrist take up (link 6)
    side_carry: [0.45, 0.0, 1.2]  # m, base frame: where a side-held object is carried, hand level (upright)
    approach_speed: 0.15  # m/s descending and probing
    handle_tolerance: 0.006  # m: a reach to a drawer's knob that ends farther off is finished by the OSC
    depth: 0.03           # m below the object's top where the fingers close
    tilt_lower: [cereal]  # the grip goes lower by the far pad's rise where the
    tilt_half: 0.04       # IK tilts the hand (far out); m: half the open fingers' span
    top_of_geoms: [cereal]  # the depth is below the collision geometry's top, not robosuite's top_site
                          # (4.5 cm under the cereal's top; milk's 0.8, bottle's 2.0 cm: not changed)
    depth_of: {cereal: 0.012}  # ... for these: the cereal's 3 cm sides, gripped 3 cm deep, met the finger
                          # links above the pads first, the pads 3.7 cm apart on it, and it slipped (seed 62;
                          # both depths then counted from robosuite's top_site, 4.5 cm under the box's top)
    floor_clearance: 0.012  # m: the grip point stays this far above the object's bottom
    grip_height_of: {spoon: 0.002}  # m over the bottom the grip aims at for these (a spoon's handle: the
                          # fingertips press on the surface and the pads close on it)
    max_width: 0.072      # m: widest side the open fingers (0.08) go around
    ring_max_width: 0.078 # ... for a ring taken from the side in a box (a tape, an octagon 7.0 to 7.7 cm across)
    width_slack: 0.025    # m: a side this much wider than the narrowest is taken where the hand clears its neighbours
    min_opening: 0.004    # m: fingers closer than this have missed (nothing between them)
    stop_short: 0.08      # m: a hand this far from the grasp point when it stops is not closed (TargetOutOfRange):
                          # under a shelf's board it stalled 0.22 m short and closed on nothing (seed 39)
    close_steps: 12       # control steps closing / opening the gripper
    squeeze: 0.015        # m past the closed stop the closing fingers are driven to (grip force)
    front_entry: [shelf, cabinet, fridge]  # objects under an overhang: the hand comes in from the front
    joint_pre: true       # reach the pre-grasp pose along a joint-space path
    hover: 0.08           # m: that path ends this far above the pre-grasp pose, then straight down (its curve dips)
    equator: [apple]      # balls: pinched at their centre's height, not ``depth`` below the top
    entry_leg: 0.05       # m: under an overhang that path goes in legs this long along the straight line in
    joint_descent: true   # ... and descend onto the grasp point and lift along one too (not rings: the OSC descends)
    probe_lift: 0.03      # m lifted on friction alone before the weld assist engages
    attempts: 2           # grasp tries (each re-aimed at where the object is now) before ObjectNotPickedUp
    lift: 0.1             # m lifted after the assist engaged
  place:
    lift: 0.02            # m above the resting pose where the descent ends at the latest
    clearance: 0.08       # m above that for the carry over the spot
    speed: 0.15           # m/s lowering
    entry_out: 0.12       # m in front of a container's opening for the way in
    retract: 0.1          # m up after letting go
    side_back: 0.08       # m back along the approach before that, for a thing held from the side
    let_go_above: 0.04    # m: a hand stopped higher than this over lift, touching nothing, does not let go
    rest_steps: 10        # control steps before judging where it rests
    rest_tolerance: 0.06  # m between the resting pose and the chosen spot
    prefer_ahead: 0.7     # m: of the free spots, the one nearest this far in front of the base (not a
                          # far corner the hand then cannot take it from again, nor cramped at the edge)
    open_above: [drawer]  # spots in these need nothing over the thing (the tray's back is under the drawer's top)
    from_above: [drawer]  # containers open at the top: in and out over the rim, not through the front (in
                          # at the spot's height, the lemon pushed the free tray shut: insert_in_device-023)
    rim_clearance: 0.04   # m between the rim of such a container and the held thing's bottom on the way over it
    open_above_clearance: 0.3  # m over the thing's top that must be free there
    drop_tolerance: 0.05  # m (level) the hand may be from where it lets go over a bin; further, it keeps the thing
    drop_into: [trash_can]  # open bins: let go above the rim (the spot on the floor inside is out of
                          # the arm's reach); a success is the object coming to rest inside
    regrasp_in: [microwave, time_machine]  # a spot inside these: an object held from above is set down on
                          # the top and taken again from the side (the hand pointing down does not fit in)
    regrasp_front: 0.03   # m from the top's front edge (the opening's) to the object's front there
    regrasp_probe: 0.3    # m above the top where the ray down that finds it starts
    level_tolerance: 12   # degrees: a level-held object goes in with the hand this near its grasp's axis at most
    level_entry_out: 0.07 # m in front of the opening (its region: 3 cm inside the front) for the way in of a level-held object's front
    drop_height: 0.05     # m between the rim and the held object's bottom when it is let go
  articulation:           # open / close / lever: grasp the handle, follow its path
    waypoints: 8          # handle poses along the arc or line
    depth: 0.008          # m the grip point sits behind the handle site
    pre_distance: 0.1     # m in front of the handle before the grasp
    attempts: 2           # handle grasp tries before TargetOutOfRange
    max_steps: 30         # control steps per waypoint
    tolerance: 0.02       # m: a waypoint is reached within this
    approach_run: 0.6     # m of straight run back into the start pose after a door or drawer
    round_edge: 0.8       # m beyond an open leaf's free edge where the base goes round it
    back_off: 0.3         # m the base backs away from the leaf after letting go
    pass_edge: 0.5        # m past an open leaf's free edge the base goes along it, heading kept, before rounding it
    stop_past: 0.6        # of a door's or drawer's travel: opening, the base carried along stops where it would
                          # meet a neighbour once the part is this far open (a wall stops it anywhere)
    arm_only: [fuse_box, microwave]  # doors the arm opens alone from a stance clear of the leaf's sweep (small
                          # doors: carried, the base met the wall or a neighbour and stopped near 1 rad: the
                          # fuse box's; the microwave's at 0.96 of 1.6 rad by a table beside it, and the base
                          # coming back with the bread pushed the leaf shut); the base then goes back to
                          # where it started (or as near as the open leaf leaves room)
    push_lead: 0.02       # m the closed fingertips lead an arm-only door's handle along its arc, pushing it shut
    reach_stance: 0.45    # m: the lever (the base stands while the arm throws it) is taken from the nearest
                          # pose this far from the approach pose that is clear of leaves and reaches it
    stance_shift: 0.24    # m: to take an open part's handle again, where the pose its motion took the
                          # base is not clear (a neighbour beside the leaf), the nearest clear pose up to
                          # this far behind or beside it
    push_fractions: [1.0, 0.66]  # of the way shut the arm pushes a door whose carried stance is not clear
                          # (the first a stance reaches; the rest carried)
    open_shifts: [0.0, 0.15, 0.3, 0.45]  # m along a closed door's leaf, away from its hinge: the starts tried to
                          # carry it open from (the one the base goes furthest from; carried from the approach
                          # pose, a door hinged beside a neighbour stopped where the base met it: a fridge at 0.77 rad)
    open_far: 0.8         # of the travel: a door carried this far from the approach pose (the base's poses checked
                          # against the floor plan) is opened from there, as before (0.75 until session 42: the
                          # time machine's 1.21 of 1.6 rad, kinematic, was 1.17 carried, too little for the side
                          # grasp of the apple inside; a start aside took it to 1.56. benchmarks/door_starts.py
                          # --open-far: 69 of 1080 doors change start, none then goes less far)
    lag_stop: 0.08        # m: opening, a carried base this far off its pose (stopped by a neighbour) lets go
    lag_open: 0.4         # of the travel: ... once the part is open past this (the open threshold is a third)
  toggle:
    pre_distance: 0.08    # m before the button along the approach
    push: 0.05            # m past the button site the fingertip is sent (it stops when the joint travels)
    joint_speed: 0.3      # rad/s of the joint-space push
    stance_angle: 30      # degrees: a stance taken to press a button (the arm met a neighbour) faces along its travel within this
    touch_radius: 0.08    # m: a fingertip contact this near a switch point counts as a touch
    switch_rise: 0.06     # m above the lamp's switch point its pole may be touched (a reach out of the corner)
    travel_fraction: 0.5  # of the button's travel that counts as pressed
    hold_steps: 10        # control steps over a pour / fill / clean target
    over_tolerance: 0.05  # m: the held object is "over" the target within this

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
  # the top board 0.67 m over the middle one: at 1.2 m (0.37 m between the boards) a hand pointing down
  # had link 6 in the top board, and 8 of bench_physics' 9 pickup failures in 100 scenes were on the shelf
  shelf: {width: 0.8, depth: 0.35, height: 1.5, wall: 0.03, shelf_height: 0.8, surface_height: 0.2}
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

# open/close on a door or drawer already within this fraction of its travel from the goal: nothing
# to do, ActionSuccessful ("cabinet already open"); a scene may start with a door open
already_there: 0.1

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
  cup: {r: 0.05, h: 0.10, t: 0.005, foot_r: 0.025, foot_h: 0.02, scale_step: 0.3}  # cup_2 is 30% larger, so it
                             # can cover cup; the foot (on top: the cup is upside down) is what a gripper takes
  bowl: {r: 0.075, h: 0.06, t: 0.006}
  plate: {r: 0.1, h: 0.025, t: 0.005}  # a 2.5 cm rim round a floor, both t thick (0.09 kg): a gripper pinches
                                       # the rim; the flat 1.2 cm disc it was had nothing to take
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
  # a permutation is redrawn while two fixtures overlap, or one's door (its width out in front) or
  # drawer (its travel) would sweep into another, nearer than fixture_clearance: in a corner slot a
  # fixture turned to face the room sits across its neighbours' ends (57% of earlier draws clashed)
  fixture_clearance: 0.02    # m
  handle_out: 0.06           # m an open door's handle stands out to the side of the fixture
  layout_tries: 2000         # about 2% of permutations are clash-free
  surfaces: [table, counter, shelf, sink, color_changer]
  containers: [cabinet, drawer, fridge, microwave, time_machine]
  coverable: [apple, lemon, tape]
  placement_margin: 0.01     # clearance between placed footprints (m)
  placement_tries: 40
  max_fill: 0.4              # at most this fraction of a region's area is covered by sampled footprints
  redraws: 5                 # an unplaceable draw (rare) is redrawn this many times, deterministically
