# Colour detection (runtime/grounding.py): each mask pixel is converted to HSV (OpenCV units:
# H 0-180, S and V 0-255) and votes for the first colour whose ranges hold it; the winner needs
# `min_fraction` of the mask's pixels. Hue alone separates the saturated colours; white, gray and
# black are the unsaturated ones split by value. Shading changes V much more than H, hence the wide V.
min_fraction: 0.3
order: [black, white, gray, red, orange, brown, yellow, green, blue, purple, pink]
colours:
  black:  [{v: [0, 45]}]
  white:  [{s: [0, 50], v: [135, 255]}]
  gray:   [{s: [0, 50], v: [46, 134]}]
  red:    [{h: [0, 7], s: [90, 255], v: [46, 255]}, {h: [172, 180], s: [90, 255], v: [46, 255]}]
  orange: [{h: [8, 22], s: [90, 255], v: [180, 255]}]
  brown:  [{h: [8, 22], s: [90, 255], v: [46, 179]}]
  yellow: [{h: [23, 35], s: [90, 255], v: [46, 255]}]
  green:  [{h: [36, 85], s: [90, 255], v: [46, 255]}]
  blue:   [{h: [95, 130], s: [90, 255], v: [46, 255]}]
  purple: [{h: [131, 155], s: [60, 255], v: [46, 255]}]
  pink:   [{h: [156, 171], s: [51, 255], v: [46, 255]}]
