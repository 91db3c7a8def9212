# What an implicit instruction expands to (../shared/ONTOLOGY.md, "Recipes").
# Slots are placeholders (X the object, R a receptacle, Y a pour target) with the group
# (or list) of symbols they may take. A slot bound to `none` (a pronoun with no antecedent)
# keeps `none`; a step whose object is `none` but whose action does not afford `none`
# (goto none) is dropped.
recipes:
  heat:
    slots: {X: movable}
    steps: [[pickup, X], [goto, microwave], [open, microwave], [place, microwave], [close, microwave], [toggle, microwave]]
  chill:
    slots: {X: movable}
    steps: [[pickup, X], [goto, fridge], [open, fridge], [place, fridge], [close, fridge]]
  repair:
    slots: {X: movable}
    steps: [[pickup, X], [goto, time_machine], [open, time_machine], [place, time_machine], [close, time_machine], [toggle, time_machine]]
  recolour:
    slots: {X: movable}
    steps: [[pickup, X], [goto, color_changer], [place, color_changer], [toggle, button]]
  power_on:
    slots: {}
    steps: [[goto, fuse_box], [open, fuse_box], [toggle, lever], [close, fuse_box]]
  fill:
    slots: {X: liquid_container}
    steps: [[pickup, X], [goto, sink], [fill, sink]]
  clean:
    slots: {X: movable}
    steps: [[pickup, X], [goto, sink], [clean, sink]]
  put_away:
    slots: {X: movable, R: openable_receptacle}
    steps: [[pickup, X], [goto, R], [open, R], [place, R], [close, R]]
  put_on:
    slots: {X: movable, R: open_receptacle}
    steps: [[pickup, X], [goto, R], [place, R]]
  throw_away:
    slots: {X: movable}
    steps: [[pickup, X], [goto, trash_can], [place, trash_can]]
  pour_into:
    slots: {X: liquid_container, Y: pour_target}
    steps: [[pickup, X], [goto, Y], [pour, Y]]
  bring_from:
    slots: {X: movable, R: openable_receptacle}
    steps: [[goto, R], [open, R], [pickup, X], [close, R], [goto, previous]]
  bring_me:
    slots: {X: movable}
    steps: [[goto, X], [pickup, X], [goto, previous]]
  light:
    slots: {}
    steps: [[toggle, lamp]]
