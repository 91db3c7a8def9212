# @package _global_
# A small, fast configuration of the same code paths (tests, quick looks).
data:
  sizes:
    train: {complex: 400, combinations: 300, compound: 150, none: 60, navigation: 60, unsure: 30}
    unsure: 20
    none: 40
    navigation: 40
    compound: 80
    complex: 300
    combinations: 150
    heldout: {complex: 60, combinations: 30, compound: 20, none: 10, navigation: 10, unsure: 5}
