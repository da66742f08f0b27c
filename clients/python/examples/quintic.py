"""A plan-mode planner: joint-space quintics through IK at the teaching points.

It solves the IK of every teaching point (and of P1 again at the end of the turn) by damped
Newton steps from the previous solution, starting at the harness's start configuration, with
its own kinematics from the URDF (urdf_chain.py); chooses each knot's joint velocity by central
differences (the path's velocity mapped by the pseudo-inverse at the ends) and zero
acceleration; and sends the quintics sampled every servo tick. The harness plays them through
the drive with `common`'s tracking law. Like `common`, it is exact at the knots only.
"""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from harness_client import LeastSquares, Planner, rotation_error, serve  # noqa: E402
from urdf_chain import Chain  # noqa: E402


def ik(chain, position, rotation, q, lower, upper, settle=100, iterations=50, tolerance=1e-10):
    """Joint positions reaching the pose, by least-squares steps from q: first `settle` steps
    with a self-motion in the null space away from the joint limits (the gradient of
    sum(((q - mid) / half)^8): weak in the middle of a range, strong near its ends), then plain
    steps until the pose error is below `tolerance`."""
    q = list(q)
    for k in range(settle + iterations):
        p, r = chain.fk(q)
        e = [position[i] - p[i] for i in range(3)] + rotation_error(rotation, r)
        if k >= settle and max(abs(x) for x in e) < tolerance:
            return q
        j = chain.jacobian(q)
        inverse = LeastSquares(j, 1e-6)
        step = inverse.apply(e)
        if k < settle:
            z = [-0.05 * ((x - (lo + hi) / 2) / ((hi - lo) / 2)) ** 7 for x, lo, hi in zip(q, lower, upper)]
            back = inverse.apply([sum(a * b for a, b in zip(row, z)) for row in j])
            step = [step[i] + z[i] - back[i] for i in range(len(q))]
        q = [q[i] + step[i] for i in range(len(q))]
    raise RuntimeError("IK did not converge at %s" % (position,))


def quintic(q0, v0, q1, v1, h, s):
    """A rest-to-rest-in-acceleration quintic between (q0, v0) and (q1, v1) over h, at s in [0, 1]:
    position and velocity."""
    a0, a1 = q0, v0 * h
    # Solve for a3, a4, a5 with q(1) = q1, q'(1) = v1 h, q''(0) = q''(1) = 0.
    d = q1 - q0 - v0 * h
    e = (v1 - v0) * h
    a3 = 10 * d - 4 * e
    a4 = -15 * d + 7 * e
    a5 = 6 * d - 3 * e
    q = a0 + a1 * s + a3 * s ** 3 + a4 * s ** 4 + a5 * s ** 5
    dq = a1 + 3 * a3 * s ** 2 + 4 * a4 * s ** 3 + 5 * a5 * s ** 4
    return q, dq / h


class Quintic(Planner):
    name = "quintic.py"
    version = "1"
    mode = "plan"

    def plan(self, hello):
        robot, task = hello["robot"], hello["task"]
        chain = Chain(robot["urdf"], robot["base_link"], robot["tip_link"])
        knots_t = [p["t_s"] for p in task["teaching_points"]] + [task["duration_s"]]
        poses = [p["pose"] for p in task["teaching_points"]] + [task["teaching_points"][0]["pose"]]
        q = [task["start_q_rad"]]
        for pose in poses[1:]:
            q.append(ik(chain, pose["position_m"], pose["rotation"], q[-1], robot["lower_rad"], robot["upper_rad"]))
        n, dof = len(q), len(q[0])
        # The path's velocity at P1 (start and end of the turn), in joint space.
        p1 = task["teaching_points"][0]["pose"]["position_m"]
        c, nrm, speed = task["centre_m"], task["normal"], task["speed_m_s"]
        radial = [p1[i] - c[i] for i in range(3)]
        r = sum(x * x for x in radial) ** 0.5
        tangent = [nrm[1] * radial[2] - nrm[2] * radial[1], nrm[2] * radial[0] - nrm[0] * radial[2],
                   nrm[0] * radial[1] - nrm[1] * radial[0]]
        v_path = [speed * x / r for x in tangent] + [0.0, 0.0, 0.0]
        if task["tool_axis"] == "radial":
            v_path[3:] = [speed / r * x for x in nrm]
        v = [LeastSquares(chain.jacobian(q[0])).apply(v_path)]
        for k in range(1, n - 1):
            h = knots_t[k + 1] - knots_t[k - 1]
            v.append([(q[k + 1][j] - q[k - 1][j]) / h for j in range(dof)])
        v.append(LeastSquares(chain.jacobian(q[-1])).apply(v_path))
        tick = hello["timing"]["servo_tick_s"]
        duration = task["duration_s"]
        times = [i * tick for i in range(int(duration / tick) + 1)]
        if times[-1] < duration:
            times.append(duration)
        t_s, q_rad, qdot_rad_s = [], [], []
        k = 0
        for t in times:
            while k < n - 2 and t > knots_t[k + 1]:
                k += 1
            h = knots_t[k + 1] - knots_t[k]
            s = min(max((t - knots_t[k]) / h, 0.0), 1.0)
            pos, vel = map(list, zip(*(quintic(q[k][j], v[k][j], q[k + 1][j], v[k + 1][j], h, s) for j in range(dof))))
            # A quintic between knots near a limit can overshoot it: held 1 mrad inside.
            for j in range(dof):
                lo, hi = robot["lower_rad"][j] + 1e-3, robot["upper_rad"][j] - 1e-3
                if not lo <= pos[j] <= hi:
                    pos[j], vel[j] = min(max(pos[j], lo), hi), 0.0
            t_s.append(t)
            q_rad.append(pos)
            qdot_rad_s.append(vel)
        return {"t_s": t_s, "q_rad": q_rad, "qdot_rad_s": qdot_rad_s}


if __name__ == "__main__":
    serve(Quintic())
