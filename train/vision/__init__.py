"""The vision model: Mask R-CNN trained from scratch on frames rendered in our kitchens."""
