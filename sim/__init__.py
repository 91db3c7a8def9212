"""The symbolic world and its simulation; also the base layer's shared pieces (atomic file
writes, the Hydra stage runner) that every other package may import."""
