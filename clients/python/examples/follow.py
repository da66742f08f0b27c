"""The smallest useful planner: the tool follows the path by resolved-rate control, without
obstacle or joint-limit avoidance (README, "Your own planner")."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from harness_client import LeastSquares, Planner, rotation_error, serve  # noqa: E402


class Follow(Planner):
    name = "follow.py"

    def reset(self, hello):
        self.kp = min(10.0, 1.0 / hello["timing"]["servo_tick_s"])  # position gain [1/s]

    def step(self, s):
        tool, target, twist = s["tool"], s["target"], s["target_twist"]
        e_pos = [a - b for a, b in zip(target["position_m"], tool["position_m"])]
        e_rot = rotation_error(target["rotation"], tool["rotation"])
        v = [x + self.kp * e for x, e in zip(twist["linear_m_s"] + twist["angular_rad_s"], e_pos + e_rot)]
        return LeastSquares(s["jacobian"]).apply(v)  # joint velocities [rad/s]


serve(Follow())
