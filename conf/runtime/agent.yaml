# The BEAST agent at run time (runtime/agent/): dialog, queue, find, error handling.
# Every phrase list is a set of alternatives; one is drawn at random (seeded per session).
# (yes/no words are quoted: YAML reads a bare yes, no, on, off as booleans.)
# Tags in braces are filled in by the agent: {object} {held} {colour} {place} {status} {example}.

seed: 0
vision: vision.yaml          # beside this file: the grounding backend (oracle | maskrcnn)
max_batches_per_utterance: 40   # the paper's K: batches the agent may run before it must listen again
recover_out_of_range: true   # TargetOutOfRange: go to the target and retry, without asking the user
max_recoveries: 2            # per action
regrasp_slipped: true        # a pickup that slipped (physics): go to the object again and retry (max_recoveries)
reopen_to_place: true        # a place refused because a box believed open is closed (physics: a door the base pushed
                             # to): open it again (a full hand sets the object down first) and place, then go on
initial_look_around: true    # look around once when a session starts, so belief knows what is in view
wrist_grounding: true        # no mask in the head camera: look with the wrist camera (scan and front views) first
map_check: true              # a fixture's mask must lie where the floor plan has that fixture (depth back-projection)
map_check_margin_m: 0.3      # ... within its footprint plus this margin
map_fixtures: true           # at a fixture with no mask of it in view: act on the floor plan's fixture (as goto does)
recover_wrong_target: true  # the world acted on another object than asked (a wrong learned mask): put a wrong
                             # pickup back, avoid that spot for the object, and try again (max_recoveries)
wrong_target_radius_m: 0.08  # ... masks of the object centred within this (plus that object's radius) are skipped
wrong_target_fixtures: [trash_can, lamp, fuse_box]  # ... a mask of a movable that the world named one of these
                             # fixtures (nothing is fetched from them) avoids that fixture's whole floor-plan
                             # footprint for the object, not a spot on it: a weak mug mask anywhere on the
                             # trash can is the trash can again (pour_container-010: 5 pickups of it)
set_down_tries: 3            # setting down what is in the hand: a full surface passes it on to the next nearest
set_down_avoid: [trash_can, sink, color_changer, time_machine, microwave]  # ... never on these (devices fill up)
set_down_surfaces: [counter, table]  # ... away from where it stands: the nearest of these first (a physical
                             # grasp from the high, crowded shelf often fails)
explore_on_find: true        # RoboEXP: build the ACSG when a find starts and reach hidden objects by its plan
explore_free_hand: [physics]  # fidelities where the hand must be free to open things: a find that explores with
                             # something in the hand sets it down first, and the plan takes it again (in physics
                             # every open of the exploration failed "the hand holds the bowl" and the graph never
                             # had the mug in the closed microwave: pour_container-007, -016, -029)
find:
  max_viewpoints: 13         # static viewpoints visited before giving up
  filler_every: 2            # "I'm still looking" at every other viewpoint
  plan_nodes: 3              # a learned graph's nodes of the asked-for object tried, most confident first, before grounding it by mask
tip_every_turns: 6           # the go-back-to tip, at most once per this many turns
parse_threshold: null        # predictor confidence below which a parse is `unsure none` (null: the bundle's)

yes_words: ["yes", "yeah", "yep", "sure", "ok", "okay", "correct", "right", "go ahead", "please do", "of course", "absolutely", "affirmative", "yes please"]
no_words: ["no", "nope", "nah", "no thanks", "don't", "do not", "stop", "negative", "not now", "never mind"]

# explicit navigation without objects, handled by rules before the predictor (regular expressions)
navigation:
  - {pattern: '^(please )?(turn|rotate|spin)( yourself)?( to( the| your)?)? left( 45)?( degrees)?$', actions: [[rotate, left_45]]}
  - {pattern: '^(please )?(turn|rotate|spin)( yourself)?( to( the| your)?)? right( 45)?( degrees)?$', actions: [[rotate, right_45]]}
  - {pattern: '^(please )?(turn|rotate)( yourself)? (hard |fully )?left 90( degrees)?$', actions: [[rotate, left_90]]}
  - {pattern: '^(please )?(turn|rotate)( yourself)? (hard |fully )?right 90( degrees)?$', actions: [[rotate, right_90]]}
  - {pattern: '^(please )?(turn|spin|rotate)( yourself)? around$', actions: [[rotate, around]]}
  - {pattern: '^(please )?(move|go|drive|step)( straight)? (forward|ahead|forwards)$', actions: [[move, forward]]}
  - {pattern: '^(please )?(move|go|drive|step|back) ?(backward|backwards|back|up)?$', actions: [[move, backward]]}
  - {pattern: '^(please )?(look|glance) around( you)?$', actions: [[look_around, none]]}
  - {pattern: '^(please )?(go|come|head) back( to where you were)?$', actions: [[goto, previous]]}
# "go back to the X": the pose where X was last seen or interacted with (action history)
go_back_pattern: '^(please )?(go|head|come|drive) back to (the |my |that )?(?P<object>[a-z ]+)$'

phrases:
  greeting:
    - "Hi! I'm ready. Tell me what to do."
    - "Hello! What should I do first?"
    - "Ready when you are. What can I do for you?"
  tip_go_back:
    - "Just a tip: if you want me to go back to something I already used, tell me to go back to it. For example, say go back to the {example}."
    - "By the way, I remember where things were. You can say go back to the {example}."
  ack_done:
    - "Done! What next?"
    - "All done. What should I do next?"
    - "Finished. Anything else?"
    - "There you go. What now?"
  ack_goto: ["I'm here!", "Made it.", "Here I am."]
  ack_pickup: ["Got it!", "I've got the {object}.", "Picked up the {object}."]
  ack_place: ["Put it down.", "The {held} is on the {object} now.", "Placed it."]
  filler_travel: ["Cool! Heading there now.", "On my way.", "Going there now."]
  regrasp: ["The {object} slipped, let me try that again.", "I lost my grip on the {object}. Trying once more."]
  filler_search: ["I'm still looking.", "Still searching...", "Not here either, I'll keep looking."]
  ask_find: ["I don't see a {object}. Would you like me to look for it? Please answer yes or no.",
             "I can't see any {object} from here. Should I search for it? Yes or no?"]
  find_found: ["Found the {object}!", "There it is, the {object}.", "I found a {object}."]
  search_on: ["On a closer look that isn't the {object}. I'll keep looking.", "Hmm, not the {object} after all. Searching on.",
              "That's something else, not the {object}. Let me look further."]
  find_failed: ["I haven't seen any {object} yet. If you've seen one, could you help me get to it?",
                "I looked everywhere I could and found no {object}. Can you tell me where it is?"]
  find_declined: ["Okay, I won't look for it. What should I do instead?", "Alright. Tell me where to go then."]
  plan_not_there: ["I'm at the {where}, where I saw the {object}, but I can't make it out from here.",
                   "This is the {where}, where the {object} should be, but I don't see it right now."]
  find_plan: ["I think the {object} is hidden. I'll get it out.", "From what I explored, the {object} should be {where}. Getting it."]
  yes_no_nothing_asked: ["I didn't ask anything just now. What should I do?", "Sorry, I wasn't asking a question. What would you like me to do?"]
  rephrase: ["Sorry, I didn't understand that. Could you say it another way?", "Hmm, I'm not sure what you mean. Can you rephrase?"]
  repeat: ["Sorry, I think I missed the end of that. Could you repeat it?", "You were cut off. Can you say that again?"]
  empty: ["I didn't hear anything. What should I do?", "Sorry, I didn't catch that."]
  harm: ["I can't help with that. Is there something in the kitchen I can do?", "That's not something I will do. Let's stick to kitchen tasks."]
  ood: ["I can only help with things in this kitchen, like picking up, heating or cleaning things.",
        "That's outside what I can do here. I can move things around, heat, cool, clean and paint them."]
  already_holding: ["Hmm, I'm already holding the {held}, so I can't pick up the {object}.",
                    "My hand is full with the {held}, so I can't take the {object}. Where should I put the {held}?"]
  wrong_object: ["Oops, that's the {held}, not the {object}. I'll put it back and look again.",
                 "Hmm, I picked up the {held} instead of the {object}. Putting it back."]
  already_have: ["I'm already holding the {object}.", "I have the {object} already."]
  free_hand: ["My hand is full, so I'll set the {held} down, {action} the {object} and take the {held} again.",
              "I'll put the {held} down for a moment to {action} the {object}."]
  lift_cover: ["The {object} is under a {cover}: I'll lift the {cover} off first.",
               "There's a {cover} over the {object}. Let me move it out of the way."]
  not_holding: ["I'm not holding anything. What should I pick up first?", "My hands are empty, so there is nothing to put down. What should I pick up?"]
  reopen: ["The {object} has closed again. I'll open it and try once more.", "The {object} is shut now, let me open it again."]
  already_open: ["The {object} is already open.", "It's open already."]
  already_closed: ["The {object} is already closed.", "It's closed already."]
  unsure_action: ["I'm not sure how to do that. Could you tell me step by step?", "I don't know that action. Can you break it down for me?"]
  not_in_world: ["There is no {object} in this kitchen as far as I know.", "I don't think there's a {object} here."]
  no_object_for_none: ["What should I {action}? I'm not sure which object you mean.", "Which object do you mean?"]
  correction: ["Okay, forget that.", "Got it, changing plans."]
  stopped: ["Okay, stopping.", "Alright, I stopped."]
  # one list per simulator status, for the errors the agent explains instead of fixing itself
  errors:
    TargetOutOfRange: ["The {object} is too far away, I couldn't reach it.", "I can't reach the {object} from here."]
    ObjectUnpowered: ["The {object} has no power. We need to turn the power on first, the fuse box may be off.",
                      "Nothing happens, the {object} seems unpowered. Maybe the breaker is off?"]
    AlreadyHoldingObject: ["I'm already holding something, so I can't pick that up.", "My hand is full."]
    ObjectNotPickedUp: ["I'm not holding anything to put there.", "I need to pick something up first."]
    "pickup:ObjectNotPickedUp": ["I couldn't pick up the {object}, it doesn't fit in my gripper.",
                                 "The {object} is too big for my hand, I can't pick it up."]
    "pickup:ObjectNotPickedUp:slipped": ["I couldn't get a grip on the {object}, it slipped out of my fingers.",
                                         "The {object} slipped out of my hand. I couldn't pick it up."]
    ReceptacleIsClosed: ["The {object} is closed. I need to open it first.", "I can't, the {object} is shut. Should I open it? Tell me to open it."]
    ReceptacleIsFull: ["There's no room in the {object}.", "The {object} is full already."]
    UnsupportedNavigation: ["Sorry, I can't get there. I think there's something blocking my way.", "I can't drive there from here."]
    TargetInaccessible: ["I can't get to the {object}. Something is blocking it or covering it.", "The {object} is blocked, I can't reach it."]
    InvalidCommand: ["I can't do that with the {object}.", "That doesn't work with the {object}."]
    UnsupportedAction: ["I don't know how to do that yet.", "That action isn't supported."]
