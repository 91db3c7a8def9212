# Sizes, probabilities and held-out wording of the augmented instruction data.
# Validation sub-splits follow the BEAST paper's scale (Section 3.4.1).
sizes:
  train: {complex: 11000, combinations: 7500, compound: 7000, none: 2000, navigation: 1800, unsure: 700}
  unsure: 150
  none: 725
  navigation: 725
  compound: 2450
  complex: 18450
  combinations: 5850
  heldout: {complex: 1500, combinations: 700, compound: 400, none: 200, navigation: 150, unsure: 50}
p_intro: 0.45          # an intro ("can you", "uh") before the instruction
p_ending: 0.3          # an ending ("thanks") after it
p_colour: 0.3          # a colour before the noun
p_size: 0.12           # a size before the noun
p_object_relative: 0.15  # "on the table", "next to the plate": adds no action
p_robot_relative: 0.08   # "to your left": a rotate before the rest
p_determiner_other: 0.15 # "a", "that", "this", "my" instead of "the"
p_split_particle: 0.3    # "pick the mug up" instead of "pick up the mug"
p_pronoun_back_reference: 0.35  # in a compound, B refers to A's object with "it"
p_correction: 0.18     # in combinations, a correction or negation
max_attempts_per_example: 40    # resampling budget when an example is a duplicate
asr:
  fraction: 0.08       # share of examples given ASR noise
  splits: [train]      # splits that get it
  p_confusion: 0.6     # per noisy example: substitute a misheard word
  p_drop: 0.3          # drop a function word
  p_disfluency: 0.4    # insert a filler or repeat a word
heldout:
  # The last listed surface form of every object, verb and recipe verb with two or more
  # forms is held out, plus these intros, endings and patterns (ids "<section>.<intent>.<n>").
  synonyms_last: true
  intros: ["be a dear and", "kindly", "time to", "if you could"]
  endings: ["thanks a lot", "asap", "quickly"]
  patterns: ["simple.goto.3", "simple.pickup.3", "simple.place.8", "simple.open.2",
             "simple.close.2", "simple.toggle.4", "none.place.9", "none.pickup.6",
             "navigation.left_45.5", "navigation.around.4", "complex.heat.5", "complex.chill.4",
             "complex.repair.4", "complex.recolour.6", "complex.fill.4", "complex.clean.4",
             "complex.put_away.5", "complex.put_on.6", "complex.throw_away.4",
             "complex.pour_into.4", "complex.bring_from.5", "complex.bring_me.4",
             "complex.power_on.3", "unknown.4"]
  min_heldout_elements: 1
