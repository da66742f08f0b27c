"""Forward kinematics and the geometric Jacobian of a serial chain read from its URDF, with
the standard library only (xml.etree), for planners that need their own kinematics (a plan-mode
planner has no `state` to read them from).

    chain = Chain(hello["robot"]["urdf"], hello["robot"]["base_link"], hello["robot"]["tip_link"])
    position, rotation = chain.fk(q)          # [m], rows of the rotation matrix
    j = chain.jacobian(q)                      # 6 rows (linear, angular) x 7, base frame
"""

import math
import xml.etree.ElementTree as ET


def _matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def _origin(element):
    """The 4x4 transform of a URDF <origin xyz rpy>."""
    if element is None:
        xyz, rpy = [0.0] * 3, [0.0] * 3
    else:
        xyz = [float(v) for v in element.get("xyz", "0 0 0").split()]
        rpy = [float(v) for v in element.get("rpy", "0 0 0").split()]
    cr, sr = math.cos(rpy[0]), math.sin(rpy[0])
    cp, sp = math.cos(rpy[1]), math.sin(rpy[1])
    cy, sy = math.cos(rpy[2]), math.sin(rpy[2])
    # R = Rz(yaw) Ry(pitch) Rx(roll), as URDF defines it.
    r = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    return [r[0] + [xyz[0]], r[1] + [xyz[1]], r[2] + [xyz[2]], [0.0, 0.0, 0.0, 1.0]]


def _axis_rotation(axis, angle):
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    t = 1.0 - c
    return [
        [t * x * x + c, t * x * y - s * z, t * x * z + s * y, 0.0],
        [t * x * y + s * z, t * y * y + c, t * y * z - s * x, 0.0],
        [t * x * z - s * y, t * y * z + s * x, t * z * z + c, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]


class Chain:
    """The joints from `base_link` to `tip_link`; revolute and continuous joints move."""

    def __init__(self, urdf_path, base_link, tip_link):
        root = ET.parse(urdf_path).getroot()
        by_child = {j.find("child").get("link"): j for j in root.findall("joint")}
        path = []
        link = tip_link
        while link != base_link:
            if link not in by_child:
                raise ValueError("no chain from %s to %s in %s" % (base_link, tip_link, urdf_path))
            joint = by_child[link]
            path.append(joint)
            link = joint.find("parent").get("link")
        path.reverse()
        self.steps = []  # (origin transform, axis or None for a fixed joint)
        for joint in path:
            moving = joint.get("type") in ("revolute", "continuous")
            if joint.get("type") not in ("revolute", "continuous", "fixed"):
                raise ValueError("joint %s: type %s is not supported" % (joint.get("name"), joint.get("type")))
            axis = None
            if moving:
                a = joint.find("axis")
                v = [float(x) for x in (a.get("xyz") if a is not None else "1 0 0").split()]
                n = math.sqrt(sum(x * x for x in v))
                axis = [x / n for x in v]
            self.steps.append((_origin(joint.find("origin")), axis))
        self.dof = sum(1 for _, a in self.steps if a is not None)

    def frames(self, q):
        """The tip transform and, per moving joint, (origin, axis) in the base frame."""
        t = [[1.0 if i == j else 0.0 for j in range(4)] for i in range(4)]
        joints = []
        k = 0
        for origin, axis in self.steps:
            t = _matmul(t, origin)
            if axis is not None:
                world_axis = [sum(t[i][c] * axis[c] for c in range(3)) for i in range(3)]
                joints.append(([t[0][3], t[1][3], t[2][3]], world_axis))
                t = _matmul(t, _axis_rotation(axis, q[k]))
                k += 1
        return t, joints

    def fk(self, q):
        t, _ = self.frames(q)
        return [t[0][3], t[1][3], t[2][3]], [row[:3] for row in t[:3]]

    def jacobian(self, q):
        t, joints = self.frames(q)
        tip = [t[0][3], t[1][3], t[2][3]]
        cols = []
        for o, a in joints:
            r = [tip[i] - o[i] for i in range(3)]
            cols.append([a[1] * r[2] - a[2] * r[1], a[2] * r[0] - a[0] * r[2], a[0] * r[1] - a[1] * r[0]] + a)
        return [[cols[c][r] for c in range(len(cols))] for r in range(6)]
