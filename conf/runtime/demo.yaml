# `beast demo`: a scripted session with the BEAST agent (runtime/agent/cli.py). The scene is the
# sampled scene of `seed` with the power off and the objects below put where the script needs them.
seed: 11
powered: false
empty: [cabinet]       # sampled objects in these are removed first
objects:
  - {id: bread, "on": counter}
  - {id: apple, "on": counter, colour: green}
  - {id: mug, "on": cabinet, colour: white}     # inside the closed cabinet: found by exploring
image_size: 128
fps: 3
hold_frames: 2
utterances:
  - "pick up the apple, no, the bread"        # a correction
  - "heat it up"                              # the microwave has no power: an explained error
  - "restore the power"
  - "turn on the microwave"
  - "open the microwave"
  - "pick up the bread"
  - "put it on the table"                     # out of reach: recovered without asking
  - "paint the apple red"                     # recolouring (the apple is out of view: it asks to search)
  - "yes"
  - "find the mug"                            # hidden in the cabinet: the agent asks, then explores
  - "yes"
  - "pick it up"
  - "put it on the counter"
