"""The BEAST agent and the RoboEXP explorer at run time."""
