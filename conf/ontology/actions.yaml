# The 13 actions of ../shared/ONTOLOGY.md, in decoder order. The end-of-sequence symbol is
# not an action; the predictor adds it.
actions:
  - {name: goto, meaning: "drive the robot to the target's approach pose (previous: back to where it was before the last goto)"}
  - {name: pickup, meaning: "grasp and lift a movable object; fails if already holding something"}
  - {name: place, meaning: "put the held object in/on the receptacle"}
  - {name: open, meaning: "swing a door / slide a drawer via its handle"}
  - {name: close, meaning: "swing a door / slide a drawer shut via its handle"}
  - {name: toggle, meaning: "press it (device on/off, button, lever)"}
  - {name: pour, meaning: "pour the held container's contents into the target"}
  - {name: fill, meaning: "fill the held container with water"}
  - {name: clean, meaning: "wash the held object"}
  - {name: rotate, meaning: "turn the base in place; no angle said is 45 degrees, around is 180"}
  - {name: move, meaning: "drive the base a fixed step"}
  - {name: look_around, meaning: "rotate the camera through 4 views without changing the world"}
  - {name: unsure, meaning: "the instruction has a verb the system cannot map: ask the user"}
