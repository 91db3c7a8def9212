# BEAST paper, Table 1 (percent): parallel and full-sequence evaluation per split.
trajectory:
  parallel: {action_acc: 96.1, object_acc: 94.3, paired_acc: 93.7}
  full_sequence: {action_acc: 87.4, object_acc: 76.9, paired_acc: 76.1}
augmented:
  parallel: {action_acc: 98.7, object_acc: 98.1, paired_acc: 97.3}
  full_sequence: {action_acc: 90.0, object_acc: 86.8, paired_acc: 86.3}
compound:
  parallel: {action_acc: 97.2, object_acc: 96.8, paired_acc: 95.0}
  full_sequence: {action_acc: 56.7, object_acc: 51.0, paired_acc: 49.8}
complex:
  parallel: {action_acc: 87.0, object_acc: 83.5, paired_acc: 82.6}
  full_sequence: {action_acc: 53.8, object_acc: 43.3, paired_acc: 43.2}
