# The action x object mask: every pair not listed here is impossible and gets zero probability.
# Entries are symbols or group names from objects.yaml.
affordances:
  goto: [fixture, movable, previous]
  pickup: [movable, none]
  place: [receptacle, none]
  open: [openable, none]
  close: [openable, none]
  toggle: [toggleable, none]
  pour: [pour_target, none]
  fill: [sink]
  clean: [sink]
  rotate: [rotation]
  move: [translation]
  look_around: [none]
  unsure: [none]
