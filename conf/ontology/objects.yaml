# Object symbols of ../shared/ONTOLOGY.md, grouped by kind. The order here is the decoder's
# object order. Colours are attributes (attributes.yaml), never symbols.
objects:
  fixture: [table, counter, shelf, cabinet, drawer, microwave, fridge, sink, time_machine,
            color_changer, fuse_box, trash_can, lamp]
  part: [button, lever]
  movable: [mug, cup, bowl, plate, bottle, apple, lemon, banana, bread, can, milk, cereal,
            tape, spoon]
  special: [none, previous]
  direction: [left_45, left_90, right_45, right_90, around, forward, backward]

# Named sets used by affordances.yaml and recipes.yaml (a group is a list of symbols or of
# other group names).
groups:
  openable: [cabinet, drawer, microwave, fridge, time_machine, fuse_box]
  receptacle: [table, counter, shelf, cabinet, drawer, microwave, fridge, sink, time_machine,
               color_changer, trash_can, bowl, plate]
  openable_receptacle: [cabinet, drawer, microwave, fridge, time_machine]
  open_receptacle: [table, counter, shelf, sink, color_changer, trash_can, bowl, plate]
  toggleable: [microwave, time_machine, button, lever, lamp, sink]
  pour_target: [mug, cup, bowl, bottle, sink]
  liquid_container: [mug, bowl, bottle]
  rotation: [left_45, left_90, right_45, right_90, around]
  translation: [forward, backward]
  no_bottom: [cup]
