# Wording of the trajectory-dataset instructions (augment/trajectory.py). Separate from the
# augmentation templates (templates.yaml) on purpose: the trajectory splits test whether a
# predictor trained on template data transfers to other wording.
#
# Placeholders: {X} the target (with its colour and, where the style says so, where it is),
# {R} the destination, {P} its preposition ("on"/"in"), {D} the device, {C} the colour to paint,
# {Y} the container poured into, {O} the object of one step.
# A mission type's entry is a list of alternatives; one is drawn per episode.

# the chance that an object is named by another synonym than its first (canonical) one
p_synonym: 0.25
# the chance that the target's colour is said ("the red apple")
p_colour: 0.5

# where the target starts, for {X} when a style says where it is
where:
  "on": ["on the {S}", "from the {S}", "that is on the {S}"]
  inside: ["in the {S}", "from the {S}", "inside the {S}"]
  under: ["under the {S}"]

goal:
  pickup_deliver: ["the {X} should be {P} the {R}", "i want the {X} {P} the {R}", "the {X} belongs {P} the {R}",
                   "the {X} ought to end up {P} the {R}"]
  insert_in_device: ["the {X} should be in the {R}, with it closed", "the {X} belongs in the {R}, shut the door after",
                     "i want the {X} stored in the {R}"]
  toggle_device:
    lamp: ["the lamp should be on", "it is too dark in here, the light should be on", "i want the lamp lit"]
    sink: ["the water in the sink should be running", "the tap should be on", "i want water running in the sink"]
  heat_deliver: ["the {X} should be warm and {P} the {R}", "the {X} is cold, it should be hot and end up {P} the {R}",
                 "i want the {X} heated, then {P} the {R}"]
  chill_deliver: ["the {X} should be cold and {P} the {R}", "i want a chilled {X} {P} the {R}",
                  "the {X} is too warm, it should be cool and end up {P} the {R}"]
  repair_deliver: ["the {X} should work again and be {P} the {R}", "the {X} is broken, it should be fixed and {P} the {R}",
                   "i want the {X} repaired, then {P} the {R}"]
  color_deliver: ["the {X} should be {C} and {P} the {R}", "i want the {X} to be {C}, then {P} the {R}",
                  "the {X} needs to turn {C} and end up {P} the {R}"]
  fill_deliver: ["the {X} should be full of water and {P} the {R}", "i want the {X} filled with water, {P} the {R}",
                 "the {X} is empty, it should hold water and be {P} the {R}"]
  clean_deliver: ["the {X} should be clean and {P} the {R}", "the {X} is dirty, it should be washed and end up {P} the {R}",
                  "i want a clean {X} {P} the {R}"]
  pour_container: ["the {Y} should be full of water from the {X}", "the water should go from the {X} into the {Y}",
                   "i want the {Y} filled using the {X}"]
  power_restore: ["the power should be back on", "the kitchen has no electricity, that should be fixed",
                  "the breaker should be on again"]
  find_hidden: ["the {X} is hidden somewhere, it should end up {P} the {R}",
                "somewhere there is a {X}, i want it {P} the {R}", "the {X} is out of sight, it should be {P} the {R}"]

high_level:
  pickup_deliver: ["move the {X} to the {R}", "take the {X} and put it {P} the {R}", "bring the {X} over to the {R}"]
  insert_in_device: ["store the {X} in the {R}", "stow the {X} away in the {R}", "load the {X} into the {R} and close it"]
  toggle_device:
    lamp: ["switch the lamp on", "light the lamp", "turn the light on"]
    sink: ["start the water in the sink", "run the tap", "turn the faucet on"]
  heat_deliver: ["warm the {X} and leave it {P} the {R}", "heat up the {X}, then set it {P} the {R}",
                 "make the {X} hot and put it {P} the {R}"]
  chill_deliver: ["cool the {X} in the fridge and leave it {P} the {R}", "chill the {X}, then set it {P} the {R}",
                  "make the {X} cold and put it {P} the {R}"]
  repair_deliver: ["fix the {X} and leave it {P} the {R}", "mend the {X}, then put it {P} the {R}",
                   "get the {X} working again and set it {P} the {R}"]
  color_deliver: ["paint the {X} {C} and put it {P} the {R}", "turn the {X} {C}, then leave it {P} the {R}",
                  "recolour the {X} to {C} and set it {P} the {R}"]
  fill_deliver: ["fill the {X} with water and put it {P} the {R}", "get water into the {X}, then set it {P} the {R}"]
  clean_deliver: ["wash the {X} and put it {P} the {R}", "give the {X} a rinse, then leave it {P} the {R}",
                  "clean up the {X} and set it {P} the {R}"]
  pour_container: ["fill the {Y} using the {X}", "pour water from the {X} into the {Y}",
                   "use the {X} to fill the {Y} with water"]
  power_restore: ["restore the power", "reset the breaker", "bring the electricity back"]
  find_hidden: ["find the {X} and put it {P} the {R}", "look for the {X}, then set it {P} the {R}",
                "search for the {X} and leave it {P} the {R}"]

# Step by step: one phrase per executed action, joined by a connector.
steps:
  goto: ["go to the {O}", "head over to the {O}", "drive to the {O}"]
  pickup: ["pick up the {O}", "take the {O}", "grab the {O}"]
  place: ["put it {P} the {O}", "set it down {P} the {O}", "leave it {P} the {O}"]
  open: ["open the {O}", "pull the {O} open"]
  close: ["close the {O}", "shut the {O}"]
  toggle:
    lever: ["flip the lever", "push the breaker lever up"]
    button: ["press the {C} button", "push the {C} button"]
    microwave: ["start the microwave", "switch the microwave on"]
    time_machine: ["start the time machine", "run the time machine"]
    lamp: ["turn on the lamp", "switch the light on"]
    sink: ["turn on the tap", "start the water"]
  pour: ["pour it into the {O}", "empty it into the {O}"]
  fill: ["fill it at the sink", "fill it with water"]
  clean: ["wash it in the sink", "rinse it"]
connectors: [", then ", ", ", " and then ", ", after that "]
