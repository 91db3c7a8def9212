# @package _global_
# The BEAST paper's scale: ~30,000 train and ~28,000 validation instructions (the defaults).
data:
  sizes:
    unsure: 149
    none: 725
    navigation: 725
    compound: 2450
    complex: 18450
    combinations: 5847
