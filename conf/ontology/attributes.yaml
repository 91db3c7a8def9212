# Attributes language may use but symbols do not encode.
colours: [red, green, blue, yellow, white, black, brown, orange, pink, purple, gray]
# Which colours each object plausibly has; objects not listed take any colour.
object_colours:
  apple: [red, green, yellow]
  lemon: [yellow, green]
  banana: [yellow, green, brown]
  bread: [brown, white]
  milk: [white, blue]
  cereal: [red, yellow, blue, orange]
  table: [brown, white, black]
  counter: [white, gray, black]
  sink: [white, gray]
  fridge: [white, gray, black]
  microwave: [white, black, gray]
  trash_can: [gray, black, green]
  button: [red, green, blue]
sizes: [small, big, large, tiny, little, huge]
# Directions relative to the robot and the rotation a target there implies.
robot_relative:
  left_45: [to your left, on your left, on the left of you, to the left of you]
  right_45: [to your right, on your right, on the right of you, to the right of you]
  null: [in front of you, right in front of you, ahead of you]
# Locations relative to another object: add nothing to the actions.
object_relative: ["on", next to, beside, near, behind, in front of, on the left side of, on the right side of, by]
