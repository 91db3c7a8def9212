# Colour detection (runtime/grounding.py): each mask pixel is converted to HSV (OpenCV units:
# H 0-180, S and V 0-255) and votes for the first colour whose ranges hold it; the winner needs
# `min_fraction` of the mask's pixels. Hue alone separates the saturated colours; white, gray and
# black are the unsaturated ones split by value. Shading changes V much more than H, hence the wide V.
# Black needs low saturation above V 30 (a brown shelf in shade is dark but still saturated).
# A white surface in shade has the V of a gray one, so per-pixel votes cannot tell them apart; its
# lit faces can: when most of the mask is unsaturated, `white_lit` calls it white if that
# percentile of the unsaturated pixels' V reaches min_value (gray fixtures stay below ~175 lit).
# Measured on the vision dataset's ground-truth masks (benchmarks/bench_vision.py): BENCHMARKS.md.
min_fraction: 0.3
white_lit: {percentile: 90, min_value: 190, max_saturation: 50, min_unsaturated: 0.5}
order: [black, white, gray, red, orange, brown, yellow, green, blue, purple, pink]
colours:
  black:  [{v: [0, 29]}, {s: [0, 89], v: [0, 45]}]
  white:  [{s: [0, 50], v: [135, 255]}]
  gray:   [{s: [0, 50], v: [46, 134]}]
  red:    [{h: [0, 7], s: [90, 255], v: [30, 255]}, {h: [172, 180], s: [90, 255], v: [30, 255]}]
  orange: [{h: [8, 22], s: [90, 255], v: [180, 255]}]
  brown:  [{h: [8, 22], s: [90, 255], v: [30, 179]}]
  yellow: [{h: [23, 35], s: [90, 255], v: [30, 255]}]
  green:  [{h: [36, 85], s: [90, 255], v: [30, 255]}]
  blue:   [{h: [95, 130], s: [90, 255], v: [30, 255]}]
  purple: [{h: [131, 155], s: [60, 255], v: [30, 255]}]
  pink:   [{h: [156, 171], s: [51, 255], v: [30, 255]}]
