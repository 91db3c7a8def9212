"""Template-augmented instruction data: grammar, ASR noise, splits and summaries."""
