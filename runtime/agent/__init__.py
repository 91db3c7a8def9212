"""The BEAST agent at run time: screening, dialog, action queue, grounding, history, find, errors, belief."""
