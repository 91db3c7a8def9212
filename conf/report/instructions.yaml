# Table 2-style rows of beast-report: the predictor's output on tricky instructions. `expected`
# is the label the augmentation recipes give (conf/grammar/templates.yaml, conf/ontology/recipes.yaml);
# the share of exact matches is the metric qualitative.paired_acc.
instructions:
  - {kind: correction, text: "go to the fridge, no wait, the microwave", expected: [[goto, microwave]]}
  - {kind: correction, text: "open the cabinet, sorry, i meant the drawer", expected: [[open, drawer]]}
  - {kind: negation, text: "pick up the mug, not the bowl", expected: [[pickup, mug]]}
  - {kind: negation, text: "don't open the fridge, open the microwave instead", expected: [[open, microwave]]}
  - {kind: multiple objects, text: "pick up the apple and then put it on the table", expected: [[pickup, apple], [place, table]]}
  - {kind: multiple objects, text: "close the drawer and then go to the sink", expected: [[close, drawer], [goto, sink]]}
  - {kind: multiple objects, text: "put the milk away in the fridge", expected: [[pickup, milk], [goto, fridge], [open, fridge], [place, fridge], [close, fridge]]}
  - {kind: implicit steps, text: "could you heat up the bread", expected: [[pickup, bread], [goto, microwave], [open, microwave], [place, microwave], [close, microwave], [toggle, microwave]]}
  - {kind: none, text: "pick that up", expected: [[pickup, none]]}
  - {kind: none, text: "put it down please", expected: [[place, none]]}
  - {kind: unknown verb, text: "vaccinate the table", expected: [[unsure, none]]}
  - {kind: navigation, text: "turn left a bit", expected: [[rotate, left_45]]}
