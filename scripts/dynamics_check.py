#!/usr/bin/env python3
"""The simulator's passive dynamics against Pinocchio's ABA, on every bundled robot.

For each robot, several starts and armature 0 and 0.1 kg m^2, `harness simcheck --passive`
releases the arm (drives off, gravity on, the URDF's joint damping on) and records the joints
every millisecond; Pinocchio integrates the same model with RK4 (its ABA, the same armature,
the URDF damping as a joint torque -D qd) and the two trajectories are compared at every
millisecond. The Panda's URDF has no inertials: the simulator's derived ones (reported by
simcheck) are written into a temporary copy of the URDF, so Pinocchio sees the same bodies.

Usage: python3 scripts/dynamics_check.py [--harness target/release/harness] [--tol-rad 1e-3]
       [--physics-step 1e-4] [--seconds 0.3]
Needs `pip install pin` (Pinocchio 3 or later). Exit code 1 when a joint differs by more than
the tolerance, 2 when a start came near a joint limit (the comparison would be meaningless,
since the simulator enforces limits and ABA does not).
"""

import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), ".."))
ROBOTS = ["cp7.urdf", "kuka_iiwa.urdf", "franka_panda.urdf"]
# Distance a joint must keep from its limits during a comparison [rad].
LIMIT_MARGIN_RAD = 0.05


def harness_passive(harness, urdf, q0, qd0, armature, step, seconds, gravity, out_csv):
    cmd = [harness, "simcheck", "--robot", urdf, "--passive", "--seconds", str(seconds),
           "--armature", str(armature), "--physics-step", str(step), "--out", out_csv,
           "--q0", ",".join(repr(float(v)) for v in q0), "--qdot0", ",".join(repr(float(v)) for v in qd0)]
    if not gravity:
        cmd.append("--no-gravity")
    report = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    with open(out_csv) as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array([[float(x) for x in r] for r in rows[1:]])
    return report, header[1:], data[:, 0], data[:, 1:]


def urdf_with_inertials(urdf, bodies, tmpdir):
    """The URDF, with the simulator's derived inertial written into every body link that has
    none (so that Pinocchio's model and the simulator's have the same masses)."""
    tree = ET.parse(urdf)
    links = {l.get("name"): l for l in tree.getroot().iter("link")}
    patched = False
    for b in bodies:
        if b["from_urdf"]:
            continue
        link = links[b["link"]]
        for old in link.findall("inertial"):
            link.remove(old)
        inertial = ET.SubElement(link, "inertial")
        ET.SubElement(inertial, "origin", xyz=" ".join(repr(float(v)) for v in b["com_m"]), rpy="0 0 0")
        ET.SubElement(inertial, "mass", value=repr(b["mass_kg"]))
        ET.SubElement(inertial, "inertia", **{k: repr(v) for k, v in b["inertia_kg_m2"].items()})
        patched = True
    if not patched:
        return urdf
    out = os.path.join(tmpdir, "derived_" + os.path.basename(urdf))
    tree.write(out)
    return out


class PinocchioArm:
    """The chain's joints in Pinocchio, the others (the Panda's fingers) locked at 0."""

    def __init__(self, urdf, joint_names, armature, damping):
        full = pin.buildModelFromUrdf(urdf)
        lock = [full.getJointId(n) for n in full.names[1:] if n not in joint_names]
        self.model = pin.buildReducedModel(full, lock, pin.neutral(full)) if lock else full
        self.data = self.model.createData()
        self.ids = [self.model.getJointId(n) for n in joint_names]
        assert all(i < self.model.njoints for i in self.ids), "a chain joint is missing in Pinocchio"
        self.idx_q = [self.model.joints[i].idx_q for i in self.ids]
        self.idx_v = [self.model.joints[i].idx_v for i in self.ids]
        assert all(self.model.joints[i].nq == 1 for i in self.ids), "only revolute joints"
        assert self.model.nv == len(joint_names)
        self.model.armature = np.full(self.model.nv, armature)
        self.damping = np.zeros(self.model.nv)
        for j, d in zip(self.idx_v, damping):
            self.damping[j] = d

    def accel(self, q, qd):
        qq = pin.neutral(self.model)
        vv = np.zeros(self.model.nv)
        qq[self.idx_q] = q
        vv[self.idx_v] = qd
        tau = -self.damping * vv
        a = pin.aba(self.model, self.data, qq, vv, tau)
        return a[self.idx_v]

    def accel_crba(self, q, qd):
        """The same through the mass matrix (CRBA, which adds `model.armature` to its
        diagonal itself) and the bias forces: checks that ABA and CRBA agree on the armature."""
        qq = pin.neutral(self.model)
        vv = np.zeros(self.model.nv)
        qq[self.idx_q] = q
        vv[self.idx_v] = qd
        m = pin.crba(self.model, self.data, qq)
        m = np.triu(m) + np.triu(m, 1).T
        b = pin.nonLinearEffects(self.model, self.data, qq, vv)
        a = np.linalg.solve(m, -self.damping * vv - b)
        return a[self.idx_v]

    def rk4(self, q0, qd0, times, h):
        q, qd = np.array(q0, float), np.array(qd0, float)
        out = [q.copy()]
        t = 0.0
        for target in times[1:]:
            while t < target - 1e-12:
                k1q, k1v = qd, self.accel(q, qd)
                k2q, k2v = qd + 0.5 * h * k1v, self.accel(q + 0.5 * h * k1q, qd + 0.5 * h * k1v)
                k3q, k3v = qd + 0.5 * h * k2v, self.accel(q + 0.5 * h * k2q, qd + 0.5 * h * k2v)
                k4q, k4v = qd + h * k3v, self.accel(q + h * k3q, qd + h * k3v)
                q = q + h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
                qd = qd + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
                t += h
            out.append(q.copy())
        return np.array(out)


def limits_of(harness, urdf):
    out = subprocess.run([harness, "robot", "--robot", urdf], check=True, capture_output=True, text=True)
    return [(j["lower_rad"], j["upper_rad"]) for j in json.loads(out.stdout)["limits"]]


def starts(limits, count, seed):
    """Deterministic starts: within the middle 40% of every joint's range, at rest, gravity
    on; and one in motion with gravity off (what the Coriolis terms do on their own)."""
    rng = np.random.RandomState(seed)
    lo, hi = np.array([l for l, _ in limits]), np.array([u for _, u in limits])
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    out = []
    for _ in range(count):
        out.append((mid + rng.uniform(-0.4, 0.4, size=7) * half, np.zeros(7), True))
    out.append((mid + rng.uniform(-0.3, 0.3, size=7) * half, rng.uniform(-0.8, 0.8, size=7), False))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--harness", default=os.path.join(ROOT, "target/release/harness"))
    ap.add_argument("--tol-rad", type=float, default=1e-3)
    ap.add_argument("--physics-step", type=float, default=1e-4)
    ap.add_argument("--rk4-step", type=float, default=1e-4)
    ap.add_argument("--seconds", type=float, default=0.3)
    ap.add_argument("--starts", type=int, default=3)
    args = ap.parse_args()
    worst_all, failures, near_limits = 0.0, [], []
    print(f"Pinocchio {pin.__version__}; rapier physics step {args.physics_step} s, RK4 step "
          f"{args.rk4_step} s, {args.seconds} s, tolerance {args.tol_rad} rad")
    print("| robot | start | gravity | armature [kg m^2] | largest joint difference [rad] | joint |")
    print("| --- | --- | --- | --- | --- | --- |")
    with tempfile.TemporaryDirectory() as tmp:
        for robot in ROBOTS:
            urdf = os.path.join(ROOT, "scenarios/robots", robot)
            limits = limits_of(args.harness, urdf)
            for k, (q0, qd0, gravity) in enumerate(starts(limits, args.starts, seed=7)):
                for armature in (0.0, 0.1):
                    out_csv = os.path.join(tmp, "run.csv")
                    report, names, t, q_sim = harness_passive(
                        args.harness, urdf, q0, qd0, armature, args.physics_step, args.seconds, gravity, out_csv)
                    bodies = report["bodies"]
                    model_urdf = urdf_with_inertials(urdf, bodies, tmp)
                    arm = PinocchioArm(model_urdf, names, armature, [b["damping_nm_s_rad"] for b in bodies])
                    if not gravity:
                        arm.model.gravity.linear[:] = 0.0
                    a1, a2 = arm.accel(q0, qd0), arm.accel_crba(q0, qd0)
                    assert np.max(np.abs(a1 - a2)) < 1e-8 * (1 + np.max(np.abs(a2))), (a1, a2)
                    q_pin = arm.rk4(q0, qd0, t, args.rk4_step)
                    for q in (q_sim, q_pin):
                        margin = min(min(q[:, i].min() - lo, hi - q[:, i].max()) for i, (lo, hi) in enumerate(limits))
                        if margin < LIMIT_MARGIN_RAD:
                            near_limits.append(f"{robot} start {k}: {margin:.3f} rad from a limit")
                    diff = np.abs(q_sim - q_pin)
                    worst = diff.max()
                    joint = names[int(np.argmax(diff.max(axis=0)))]
                    worst_all = max(worst_all, worst)
                    print(f"| {robot} | {k} | {'on' if gravity else 'off, moving'} | {armature} | {worst:.2e} | {joint} |")
                    if not worst <= args.tol_rad:
                        failures.append(f"{robot} start {k} armature {armature}: {joint} differs by {worst:.2e} rad")
    print(f"largest difference over every robot, start and armature: {worst_all:.2e} rad")
    if near_limits:
        print("starts too near a joint limit:\n  " + "\n  ".join(near_limits), file=sys.stderr)
        return 2
    if failures:
        print("FAILED:\n  " + "\n  ".join(failures), file=sys.stderr)
        return 1
    print("ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
