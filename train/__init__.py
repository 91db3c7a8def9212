"""Learned models: the action predictor and the vision model, their training and bundles."""
