"""Resolved-rate control over the protocol: the built-in `diffik` method, in Python.

Every servo tick: qdot = J# (v + kp e_pos, w + kp e_rot) + (I - J# J) z, with J# the
least-squares inverse of the Jacobian the harness sends, z a joint velocity away from the
obstacles (from `state.proximity`) and from the joint limits, and the whole command scaled
down when a joint would pass its velocity limit. It reads the [method] tunables diffik reads
(declare them in [external.NAME] tunables) and falls back on diffik's defaults.
"""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from harness_client import LeastSquares, Planner, mat_vec, rotation_error, serve  # noqa: E402

LIMIT_REGION = 0.1  # share of a joint's range near each limit where the null task pushes back


class ResolvedRate(Planner):
    name = "rrc.py"
    version = "1"
    mode = "servo"

    def reset(self, hello):
        t = hello["tunables"]
        self.dt = hello["timing"]["servo_tick_s"]
        self.kp = min(t.get("diffik_kp_per_s", 10.0), 1.0 / self.dt)
        self.damping = t.get("diffik_damping", 0.04)
        self.influence = t.get("diffik_influence_m", 0.1)
        self.null_gain = t.get("diffik_null_gain", 0.5)
        robot = hello["robot"]
        self.lower, self.upper = robot["lower_rad"], robot["upper_rad"]
        self.vmax = robot["velocity_max_rad_s"]

    def avoidance(self, state):
        q, j = state["q_rad"], state["jacobian"]
        tip = state["tool"]["position_m"]
        z = [0.0] * 7
        if self.null_gain == 0.0:
            return z
        ax, ay, az = j[3], j[4], j[5]
        jx, jy, jz = j[0], j[1], j[2]
        for near in state["proximity"]:
            d = near["distance_m"]
            if d >= self.influence:
                continue
            p, (nx, ny, nz) = near["point_m"], near["normal"]
            lx, ly, lz = p[0] - tip[0], p[1] - tip[1], p[2] - tip[2]
            # d(distance)/dq_k = -n . (a_k x (p - o_k)), and a_k x (p - o_k) = a_k x (p - tip) + J_v[:, k]
            grad = []
            for k in range(near["body"] + 1):
                a0, a1, a2 = ax[k], ay[k], az[k]
                grad.append(-(nx * (a1 * lz - a2 * ly + jx[k]) + ny * (a2 * lx - a0 * lz + jy[k]) + nz * (a0 * ly - a1 * lx + jz[k])))
            norm = sum(g * g for g in grad) ** 0.5
            if norm > 1e-12:
                w = min(max((self.influence - max(d, 0.0)) / self.influence, 0.0), 1.0)
                f = self.null_gain * w * w / norm
                for k, g in enumerate(grad):
                    z[k] += g * f
        for i in range(7):
            region = LIMIT_REGION * (self.upper[i] - self.lower[i])
            low, high = q[i] - self.lower[i], self.upper[i] - q[i]
            if low < region:
                z[i] += self.null_gain * (region - low) / region
            elif high < region:
                z[i] -= self.null_gain * (region - high) / region
        return z

    def step(self, state):
        tool, target, twist = state["tool"], state["target"], state["target_twist"]
        j = state["jacobian"]
        e_rot = rotation_error(target["rotation"], tool["rotation"])
        v = [twist["linear_m_s"][i] + self.kp * (target["position_m"][i] - tool["position_m"][i]) for i in range(3)]
        w = [twist["angular_rad_s"][i] + self.kp * e_rot[i] for i in range(3)]
        singular = False
        try:
            inverse = LeastSquares(j)
        except ZeroDivisionError:  # at a singularity: the damped inverse
            singular = True
            inverse = LeastSquares(j, self.damping)
        qdot = inverse.apply(v + w)
        z = self.avoidance(state)
        if any(z):
            back = inverse.apply(mat_vec(j, z))
            qdot = [qdot[k] + z[k] - back[k] for k in range(7)]
        scale = min([1.0] + [self.vmax[k] / abs(qdot[k]) for k in range(7) if self.vmax[k] > 0 and abs(qdot[k]) > self.vmax[k]])
        return {"qdot_rad_s": [x * scale for x in qdot], "labels": {"singular": singular}}


if __name__ == "__main__":
    serve(ResolvedRate())
