# Wording of the augmentation grammar (BEAST paper, 3.4.1):
#   (intro) VERB (desc) OBJ1 (sub clause) ((desc) OBJ2 (sub clause)) (end)
# Patterns use {V} for a verb phrase of the intent, {X} {R} {Y} for noun phrases of the slots
# (determiner, description, synonym, sub clause), {C} for a colour, and {P} for the
# preposition a receptacle takes ("in the fridge", "on the table"). A pattern's id is
# "<intent>.<n>"; heldout patterns (conf/data/augmented.yaml) never appear in train.
intros: ["please", "can you", "could you", "would you", "do you think you could", "uh", "um",
         "okay", "ok so", "hey robot", "robot", "now", "next", "alright", "i want you to",
         "i need you to", "go ahead and", "why don't you", "you should", "stop", "no", "ugh",
         "hmm", "so", "right", "be a dear and", "if you could", "time to", "kindly"]
endings: ["please", "thanks", "thank you", "now", "okay", "okay?", "for me", "right now",
          "when you can", "if you can", "real quick", "cheers", "quickly", "asap", "thanks a lot"]
compound_connectors: ["and", "and then", ", then", "then", "and after that", ", after that",
                      "and next", "and also", ", and then", "and afterwards", "followed by"]
corrections:
  - "{A}, no, {B}"
  - "{A}, sorry, i meant {B}"
  - "{A}, actually make that {B}"
  - "{A}, wait, {B}"
  - "{A} no wait {B}"
  - "{A}, i mean {B}"
negations:
  - "{V} {Y} not {X}"
  - "{V} {Y}, not {X}"
  - "not {X}, {V} {Y}"
  - "don't {V} {X}, {V} {Y} instead"
  - "do not {V} {X}, {V} {Y}"
  - "instead of {X}, {V} {Y}"
# Verbs outside the domain that still name a domain object: the label is `unsure none`.
unknown_verbs: [modify, juggle, sing to, dance with, tickle, fold, sharpen, decorate, photograph,
                sniff, calibrate, hug, tune, program, interview, upgrade, knit, serenade, charge,
                inflate, laminate, vaccinate, befriend, audit, stretch, encrypt, frame, tease]
unknown_patterns:
  - "{U} {X}"
  - "let's {U} {X}"
  - "i want you to {U} {X}"
  - "try to {U} {X}"
  - "go and {U} {X}"

# Simple actions (one verb, one object): label is the single pair, after any turn.
simple:
  goto: ["{V} {X}", "take me to {X}", "go over to {X}", "make your way to {X}"]
  pickup: ["{V} {X}", "pick {X} up", "get hold of {X}", "take hold of {X}"]
  # {X} named with "down", or a pronoun: a bare place on R
  place: ["put {X} down {P} {R}", "set it {P} {R}", "put it {P} {R}", "put it down {P} {R}",
          "drop it {P} {R}", "leave it {P} {R}", "place it {P} {R}", "set {X} down {P} {R}",
          "rest it {P} {R}"]
  open: ["{V} {X}", "get {X} open", "open up {X}"]
  close: ["{V} {X}", "shut {X} please", "close up {X}"]
  toggle: ["{V} {X}", "turn {X} on", "turn {X} off", "switch {X} on", "switch {X} off"]
  press: ["{V} {X}", "give {X} a push", "{V} down on {X}"]
  flip: ["{V} {X}", "throw {X}", "pull down {X}"]
# Pronouns and elided objects: the object is `none`.
none:
  place: ["put it down", "set it down", "drop it", "put that down", "put it down there",
          "leave it there", "set that down", "put down {X}", "put {X} down", "place it down"]
  pickup: ["pick it up", "grab it", "take it", "grab that", "pick that up", "lift it", "get it"]
  open: ["open it", "open that", "pull it open", "open it up"]
  close: ["close it", "shut it", "close that", "shut that"]
  toggle: ["turn it on", "turn it off", "switch it on", "switch that off", "press it", "toggle it",
           "hit it", "flip it"]
  recipe:
    heat: ["{V} it", "put it in the microwave and turn it on", "{V} it in the microwave"]
    chill: ["{V} it", "put it in the fridge to chill"]
    repair: ["{V} it", "put it in the time machine and fix it"]
    recolour: ["make it {C}", "paint it {C}", "change its color to {C}", "turn it {C}"]
    fill: ["{V} it", "fill it with water", "put some water in it"]
    clean: ["{V} it", "give it a wash"]
    throw_away: ["{V} it", "throw it in the trash", "put it in the bin"]
    pour_into: ["pour it into {Y}", "empty it into {Y}", "pour it into that", "pour it out into that"]
    bring_me: ["bring it to me", "bring it here", "bring it over to me"]
# Navigation without interaction: rules of thumb in ONTOLOGY.md (a turn with no angle is 45).
navigation:
  left_45: ["{T} left", "{T} to the left", "{T} left a bit", "{T} 45 degrees left",
            "{T} 45 degrees to the left", "face left"]
  right_45: ["{T} right", "{T} to the right", "{T} right a bit", "{T} 45 degrees right",
             "{T} 45 degrees to the right", "face right"]
  left_90: ["{T} 90 degrees left", "{T} 90 degrees to the left", "make a hard left",
            "{T} left 90 degrees", "make a quarter turn to the left"]
  right_90: ["{T} 90 degrees right", "{T} 90 degrees to the right", "make a hard right",
             "{T} right 90 degrees", "make a quarter turn to the right"]
  around: ["{T} around", "{T} 180 degrees", "do a u-turn", "face the other way", "{T} all the way around"]
  forward: ["{V}", "{V} a few steps", "{V} a bit", "{V} a little", "take a step forward"]
  backward: ["{V}", "{V} a few steps", "{V} a bit", "{V} a little", "take a step back"]
  look_around: ["{V}", "{V} the room", "look around you", "look all around"]
  previous: ["{V}", "go back where you came from", "return to your previous spot", "go back to the previous spot"]
  goto_relative: ["{V} {X}"]  # X carries a robot-relative sub clause: rotate, then goto
# Implicit multi-step recipes (recipes.yaml).
complex:
  heat: ["{V} {X}", "{V} {X} in the microwave", "put {X} in the microwave and turn it on",
         "make {X} warm", "get {X} hot", "{V} {X} for me in the microwave"]
  chill: ["{V} {X}", "{V} {X} in the fridge", "make {X} cold", "put {X} in the fridge to cool",
          "get {X} nice and cold"]
  repair: ["{V} {X}", "{V} the broken {N}", "use the time machine on {X}",
           "put {X} in the time machine and turn it on", "{V} {X} with the time machine"]
  recolour: ["{V} {X} {C}", "make {X} {C}", "change the color of {X} to {C}", "turn {X} {C}",
             "{V} {X}", "use the color changer to make {X} {C}", "change the colour of {X} to {C}"]
  power_on: ["{V}", "you should {V} first", "{V} in the room", "the power is out, {V}"]
  fill: ["{V} {X} with water", "{V} {X}", "put some water in {X}", "get water in {X}",
         "fill {X} at the sink"]
  clean: ["{V} {X}", "{V} {X} in the sink", "give {X} a wash", "wash {X} off", "{V} {X} at the sink"]
  put_away: ["put {X} away in {R}", "store {X} in {R}", "put {X} in {R}", "place {X} inside {R}",
             "stow {X} in {R}", "put {X} away inside {R}"]
  put_on: ["put {X} {P} {R}", "place {X} {P} {R}", "take {X} to {R}", "move {X} to {R}",
           "bring {X} over to {R}", "carry {X} to {R}", "set {X} {P} {R}"]
  throw_away: ["{V} {X}", "throw {X} in the trash", "put {X} in the bin", "throw {X} out",
               "toss {X} in the garbage"]
  pour_into: ["pour {X} into {Y}", "empty {X} into {Y}", "pour the contents of {X} into {Y}",
              "pour some water from {X} into {Y}", "tip {X} into {Y}"]
  bring_from: ["bring me {X} from {R}", "get {X} from {R} and come back", "fetch {X} out of {R}",
               "grab {X} from {R} and bring it back", "go get {X} from {R} and come back",
               "bring {X} from {R}"]
  bring_me: ["{V} {X}", "bring {X} to me", "can i have {X}", "fetch {X} for me", "bring {X} here"]
  light: ["{V}", "{V} in here", "can you {V}"]
