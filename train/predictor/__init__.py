"""The text-only action predictor (BEAST Section 3.4): configuration, model, processor, training, evaluation."""
