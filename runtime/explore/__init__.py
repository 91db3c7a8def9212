"""RoboEXP in the BEAST kitchens: perception, memory, ACSG, decision, action stack, explorer, metrics.

Headless rendering needs ``MUJOCO_GL=egl`` before mujoco is first imported (DESIGN.md), so the
package sets it (unless the caller already chose a backend).
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
