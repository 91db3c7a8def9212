"""The PandaOmron's arm, moved kinematically: damped-least-squares IK on the grip site's Jacobian.

``fast`` fidelity poses the robot rather than controlling it. :class:`ArmIK` finds the values of
the torso lift, the seven arm joints and a roll of the base along its heading (bounded by the
caller, who knows the free space in front of and behind the base) that put the grip site
(``gripper0_right_grip_site``) on a world point, by damped least squares on
``mujoco.mj_jacSite``: first with the gripper's approach axis pulled towards a wanted direction
(down onto a surface, forward into a handle), then on position alone until the residual is
below the tolerance or the iterations run out. The base roll is weighted down so the arm does
the reaching and the base only makes up what the arm lacks. It writes only the joints it solves
for (``mj_kinematics`` is all it runs, no physics step), so a caller can keep the pose or put
the old one back.

Every setting lives in ``conf/scene/default.yaml`` under ``robot.ik``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

GRIP_SITE = "gripper0_right_grip_site"
BASE_JOINTS = ("mobilebase0_joint_mobile_forward", "mobilebase0_joint_mobile_side", "mobilebase0_joint_mobile_yaw")
TORSO_JOINT = "mobilebase0_joint_torso_height"
ARM_JOINTS = tuple(f"robot0_joint{i}" for i in range(1, 8))


@dataclass
class Reach:
    """One solved reach: where the grip site was sent, where it got to, and the pose that did it."""

    label: str
    target: np.ndarray
    reached: np.ndarray
    residual: float  # metres between grip site and target
    q: np.ndarray  # base roll (m), torso lift, seven arm joints
    iterations: int

    def ok(self, tolerance: float) -> bool:
        return self.residual <= tolerance


class ArmIK:
    """Position IK of the grip site over a base roll, the torso lift and the seven arm joints."""

    def __init__(self, m: mujoco.MjModel, d: mujoco.MjData, cfg: dict[str, Any]):
        self.m, self.d = m, d
        self.cfg = cfg
        ids = [m.joint(j).id for j in (TORSO_JOINT, *ARM_JOINTS)]
        self.qadr = np.array([m.jnt_qposadr[j] for j in ids])
        self.dadr = np.array([m.jnt_dofadr[j] for j in ids])
        self.lo, self.hi = m.jnt_range[ids, 0].copy(), m.jnt_range[ids, 1].copy()
        base = [m.joint(j).id for j in BASE_JOINTS]
        self.base_qadr = np.array([m.jnt_qposadr[j] for j in base])
        self.base_dadr = np.array([m.jnt_dofadr[j] for j in base])
        self.site = m.site(GRIP_SITE).id
        self._jp = np.zeros((3, m.nv))
        self._jr = np.zeros((3, m.nv))

    @property
    def tolerance(self) -> float:
        return float(self.cfg["tolerance"])

    def joints(self) -> np.ndarray:
        """Torso lift and arm joints as they are now."""
        return self.d.qpos[self.qadr].copy()

    def grip(self) -> np.ndarray:
        return self.d.site_xpos[self.site].copy()

    def solve(
        self,
        target: np.ndarray,
        axis: np.ndarray | None = None,
        roll: tuple[float, float] = (0.0, 0.0),
        label: str = "",
    ) -> Reach:
        """Pose the robot so the grip site is at ``target``, its z axis towards ``axis`` if given.

        ``roll`` bounds how far (metres, backwards negative) the base may roll along its heading
        from where it stands now; the solve starts from the current joints.
        """
        m, d, c = self.m, self.d, self.cfg
        target = np.asarray(target, dtype=float)
        lam2 = float(c["damping"]) ** 2
        step, w_axis, w_base = float(c["max_step"]), float(c["axis_weight"]), float(c["base_weight"])
        base0 = d.qpos[self.base_qadr[:2]].copy()
        yaw = float(d.qpos[self.base_qadr[2]])  # the slides are in the parent frame; the yaw turns the base
        heading = np.array([np.cos(yaw), np.sin(yaw)])
        lo, hi = np.concatenate([[roll[0]], self.lo]), np.concatenate([[roll[1]], self.hi])
        weight = np.concatenate([[w_base], np.ones(len(self.qadr))])
        q = np.concatenate([[0.0], self.joints()])
        it = 0
        for phase, iters in (("axis", int(c["axis_iterations"])), ("position", int(c["iterations"]))):
            if phase == "axis" and axis is None:
                continue
            for _ in range(iters):
                mujoco.mj_kinematics(m, d)
                err = target - d.site_xpos[self.site]
                dist = float(np.linalg.norm(err))
                z = d.site_xmat[self.site].reshape(3, 3)[:, 2]
                if phase == "position" and dist < 0.2 * self.tolerance:
                    break
                if phase == "axis" and dist < 0.2 * self.tolerance and float(np.linalg.norm(np.cross(z, axis))) < 0.05:
                    break
                mujoco.mj_comPos(m, d)
                mujoco.mj_jacSite(m, d, self._jp, self._jr, self.site)
                J = np.column_stack([self._jp[:, self.base_dadr[:2]] @ heading, self._jp[:, self.dadr]])
                if phase == "axis":
                    Jr = np.column_stack([self._jr[:, self.base_dadr[:2]] @ heading, self._jr[:, self.dadr]])
                    J = np.vstack([J, w_axis * Jr])
                    err = np.concatenate([err, w_axis * np.cross(z, axis)])
                Jw = J * weight
                dq = weight * (Jw.T @ np.linalg.solve(Jw @ Jw.T + lam2 * np.eye(len(err)), err))
                scale = float(np.max(np.abs(dq))) / step
                if scale > 1.0:
                    dq /= scale
                q = np.clip(q + dq, lo, hi)
                d.qpos[self.base_qadr[:2]] = base0 + q[0] * heading
                d.qpos[self.qadr] = q[1:]
                it += 1
        mujoco.mj_kinematics(m, d)
        reached = self.grip()
        return Reach(label, target, reached, float(np.linalg.norm(target - reached)), q.copy(), it)
