#!/usr/bin/env python3
"""The simulator's physics step against MuJoCo stepping the same arm, measured in one run.

Usage: python3 scripts/physics_bench.py [--skip-cargo] [--steps 20000] [--repeats 5]
       [--harness target/release/harness] [--out target/criterion/physics_vs_mujoco.md]
Needs `pip install mujoco` (4.0.1 measured) in the Python that runs it.

1. `cargo bench -p sim --bench physics` times our 1 ms step (criterion) for every bundled
   robot, drive (ideal, impedance, velocity_pi) and layout (free; a frame near the arm; the same
   frame 3 m away), and writes target/criterion/physics_scenes.json.
2. Each arm is built in MuJoCo from its URDF by MuJoCo's compiler: meshes stripped, the joints
   our chain leaves out (the Panda's fingers) fixed, and the inertials the simulator uses
   written in (the Panda's URDF has none); then, through MjSpec, the armature, the URDF's
   damping and friction (frictionloss), the link capsules (arm against obstacles only) and
   the obstacle boxes. Same physics step and gravity.
3. MuJoCo steps it from a Python loop that writes only the actuators' ctrl, each drive being
   one of MuJoCo's own actuators with our gains and the URDF effort as force limit: `ideal` a
   velocity servo (1e4 N m s/rad, implicitfast integrator, which a stiff servo needs);
   `impedance` K (q_ref - q) + D (cmd - qd) and `velocity_pi` Kv (cmd - qd) + Ki (integral of
   cmd - qd) as position servos on a precomputed reference, gravity compensated by MuJoCo
   (`gravcomp`), Euler integrator. That is MuJoCo at its fastest from Python: a harder
   baseline than computing the law in numpy each step.
4. The floor, alternately with our iiwa impedance step and MuJoCo's: rapier's multibody alone
   (`sim/examples/rapier_multibody_cost.rs`, seven revolute links with nothing of ours around
   them), which no change of ours can go below.
5. The whole run: `harness run scenarios/iiwa.toml --method cp-opt --layout frame --drive
   impedance` (planner, drive, recording and metrics included; best wall_time_s of the
   repeats; it touches nothing) against MuJoCo stepping the iiwa through the same 62,832 steps
   with the impedance law alone, with a frame out of reach (no contact, like for like) and in
   reach (touched by the exercise: contacts solved), and rapier alone stepping as long.
6. Before and after a change (`--before-examples DIR --before-harness PATH`: the step examples
   and the harness built from the commit before it, e.g. in a `git worktree` with its own
   CARGO_TARGET_DIR): items 4 and 5 measure the old binaries alternately with the new ones and
   MuJoCo, so one run gives the speed-up and both ratios. `--alternating-only` skips the
   criterion table (item 1).

Our time per step is the fastest of criterion's samples, MuJoCo's the fastest of the repeats:
on a shared machine the minimum is the figure that noise does not inflate.
"""

import argparse
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

import mujoco
import numpy as np

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), ".."))
CRITERION = os.path.join(ROOT, "target", "criterion")
DRIVES = ["ideal", "impedance", "velocity_pi"]
LAYOUTS = ["free", "near", "far"]
IDEAL_GAIN_NM_S_RAD = 1e4


def our_step_s(name):
    """Fastest per-iteration time over criterion's samples [s]."""
    path = os.path.join(CRITERION, "physics_step", name, "new", "sample.json")
    if not os.path.exists(path):
        return None
    s = json.load(open(path))
    return min(t / n for t, n in zip(s["times"], s["iters"])) * 1e-9


def urdf_for_mujoco(scene, tmpdir):
    """The robot's URDF without meshes, other joints fixed, the simulator's inertials in."""
    tree = ET.parse(scene["urdf"])
    root = tree.getroot()
    ours = {j["name"] for j in scene["joints"]}
    for joint in root.iter("joint"):
        if joint.get("name") not in ours and joint.get("type") != "fixed":
            joint.set("type", "fixed")
    bodies = {b["link"]: b for b in scene["bodies"]}
    for link in root.iter("link"):
        for tag in ("visual", "collision", "inertial"):
            for old in link.findall(tag):
                link.remove(old)
        b = bodies.get(link.get("name"))
        if b is None:
            continue
        inertial = ET.SubElement(link, "inertial")
        ET.SubElement(inertial, "origin", xyz=" ".join(repr(v) for v in b["com_m"]), rpy="0 0 0")
        ET.SubElement(inertial, "mass", value=repr(b["mass_kg"]))
        ixx, iyy, izz, ixy, ixz, iyz = b["inertia_kg_m2"]
        ET.SubElement(inertial, "inertia", ixx=repr(ixx), iyy=repr(iyy), izz=repr(izz),
                      ixy=repr(ixy), ixz=repr(ixz), iyz=repr(iyz))
    path = os.path.join(tmpdir, scene["robot"] + ".urdf")
    tree.write(path)
    return path


def build(scene, layout, drive, tmpdir):
    spec = mujoco.MjSpec.from_file(urdf_for_mujoco(scene, tmpdir))
    spec.option.timestep = scene["dt_s"]
    spec.option.gravity = [0.0, 0.0, -scene["gravity_m_s2"]]
    spec.option.integrator = (mujoco.mjtIntegrator.mjINT_IMPLICITFAST if drive == "ideal"
                              else mujoco.mjtIntegrator.mjINT_EULER)
    for j in scene["joints"]:
        joint = spec.joint(j["name"])
        joint.armature = scene["armature_kg_m2"]
        joint.damping = [j["damping_nm_s_rad"], 0.0, 0.0]
        joint.frictionloss = j["friction_nm"]
    r = scene["link_radius_m"]
    for c in scene["capsules"]:
        g = spec.body(c["link"]).add_geom()
        g.type = mujoco.mjtGeom.mjGEOM_CAPSULE
        g.fromto = c["start_m"] + c["end_m"]
        g.size = [r, 0.0, 0.0]
        g.contype, g.conaffinity = 1, 2
        g.mass = 0.0
    for p in scene["layouts"][layout]:
        g = spec.worldbody.add_geom()
        g.type = mujoco.mjtGeom.mjGEOM_BOX
        g.size = p["half_extents_m"]
        g.pos = p["centre_m"]
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, np.array(p["rotation"], dtype=float))
        g.quat = quat
        g.contype, g.conaffinity = 2, 1
    for j in scene["joints"]:
        # Every drive as MuJoCo's own actuator, so the Python loop only writes ctrl: ideal a
        # velocity servo; impedance K (q_ref - q) + D (cmd - qd) and velocity_pi
        # Kv (cmd - qd) + Ki (integral of cmd - q) both as a position servo gain * (ctrl - q) - kd qd
        # on a precomputed ctrl (`controls`); gravity compensated by MuJoCo (gravcomp).
        if drive == "ideal":
            gain, bias = IDEAL_GAIN_NM_S_RAD, [0.0, 0.0, -IDEAL_GAIN_NM_S_RAD]
        elif drive == "impedance":
            gain, bias = j["stiffness_nm_rad"], [0.0, -j["stiffness_nm_rad"], -j["drive_damping_nm_s_rad"]]
        else:
            gain, bias = j["integral_gain_nm_rad"], [0.0, -j["integral_gain_nm_rad"], -j["velocity_gain_nm_s_rad"]]
        a = spec.add_actuator()
        a.trntype = mujoco.mjtTrn.mjTRN_JOINT
        a.target = j["name"]
        a.gainprm[0] = gain
        a.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        a.biasprm[:3] = bias
        a.ctrllimited = False
        a.forcelimited = True
        a.forcerange = [-j["effort_nm"], j["effort_nm"]]
    if drive != "ideal":
        for j in scene["joints"]:
            spec.body(j["link"]).gravcomp = 1.0
    m = spec.compile()
    dofs = [m.jnt_dofadr[m.joint(j["name"]).id] for j in scene["joints"]]
    qpos = [m.jnt_qposadr[m.joint(j["name"]).id] for j in scene["joints"]]
    return m, dofs, qpos


def controls(scene, drive, steps):
    """The actuators' ctrl at every step: the command for ideal, the servo reference for the
    torque drives (start + integral of the command, plus the damping's feed-forward)."""
    js = scene["joints"]
    dt = scene["dt_s"]
    freq = 2.0 * np.pi * (0.1 + 0.03 * np.arange(len(js)))
    cmd = 0.3 * np.sin(np.outer(np.arange(steps) * dt, freq))
    if drive == "ideal":
        return cmd
    q_ref = np.array(scene["start_rad"]) + np.cumsum(cmd * dt, axis=0)
    if drive == "impedance":
        feed = np.array([j["drive_damping_nm_s_rad"] / j["stiffness_nm_rad"] for j in js])
    else:
        feed = np.array([j["velocity_gain_nm_s_rad"] / j["integral_gain_nm_rad"] for j in js])
    return q_ref + cmd * feed


def mujoco_run_s(scene, layout, drive, steps, tmpdir):
    """Wall time of `steps` MuJoCo steps from a Python loop [s], the data and the qpos indices."""
    m, dofs, qpos = build(scene, layout, drive, tmpdir)
    d = mujoco.MjData(m)
    d.qpos[qpos] = scene["start_rad"]
    mujoco.mj_forward(m, d)
    table = controls(scene, drive, steps)
    step, ctrl = mujoco.mj_step, d.ctrl
    started = time.perf_counter()
    for k in range(steps):
        ctrl[:] = table[k]
        step(m, d)
    return time.perf_counter() - started, d, qpos


def best(f, repeats):
    return min(f() for _ in range(repeats))


def us_per_step(cmd):
    """Runs one of the step examples and reads the time per step it prints [s]."""
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return float(re.search(r"([0-9.]+) us/step", out).group(1)) * 1e-6


EXAMPLES = os.path.join(ROOT, "target/release/examples")


def alternately(scene, drive, layout, steps, repeats, runs):
    """The step examples `runs` (name -> command) and MuJoCo's step of `scene` with `drive`
    on `layout`, measured one after the other `repeats` times, fastest of each [s per step]
    (key "mujoco" for MuJoCo's): the machine's slow minutes hit them all alike."""
    best_of = {name: [] for name in [*runs, "mujoco"]}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(repeats):
            for name, cmd in runs.items():
                best_of[name].append(us_per_step(cmd))
            best_of["mujoco"].append(mujoco_run_s(scene, layout, drive, steps, tmp)[0] / steps)
    return {name: min(times) for name, times in best_of.items()}


def floors(scene, steps, repeats, before=None):
    """rapier's multibody alone (`sim::exercise::bare_chain`: seven revolute links, no
    colliders, limits or motors), measured alternately with our iiwa impedance step and
    MuJoCo's [s per step]: what no change of ours can go below. With `before` (a folder of
    the old examples), the old binaries too (keys "rapier before", "impedance before")."""
    runs = {}
    for suffix, folder in [("", EXAMPLES)] + ([(" before", before)] if before else []):
        runs["rapier" + suffix] = [os.path.join(folder, "rapier_multibody_cost"), str(steps)]
        runs["impedance" + suffix] = [os.path.join(folder, "exercise_steps"), scene["robot"], "impedance",
                                      "free", str(steps)]
    return alternately(scene, "impedance", "free", steps, repeats, runs)


def interleaved(scene, drive, layout, steps, repeats, extra=()):
    """Our step and MuJoCo's, measured alternately `repeats` times (fastest of each) [s]."""
    cmd = [os.path.join(EXAMPLES, "exercise_steps"), scene["robot"], drive, layout, str(steps), *extra]
    best = alternately(scene, drive, layout, steps, repeats, {"ours": cmd})
    return best["ours"], best["mujoco"]


def harness_once_s(harness, tmpdir):
    out = os.path.join(tmpdir, "run")
    subprocess.run([harness, "run", os.path.join(ROOT, "scenarios/iiwa.toml"), "--method", "cp-opt",
                    "--layout", "frame", "--drive", "impedance", "--out", out],
                   check=True, capture_output=True)
    return json.load(open(os.path.join(out, "summary.json")))["wall_time_s"]


def whole_runs_s(harnesses, scene, steps, repeats, tmpdir):
    """The harness runs (name -> binary) and MuJoCo's 62,832 steps with the frame out of
    reach, one after the other `repeats` times, fastest of each [s] (key "mujoco")."""
    times = {name: [] for name in [*harnesses, "mujoco"]}
    for _ in range(repeats):
        for name, harness in harnesses.items():
            times[name].append(harness_once_s(harness, tmpdir))
        times["mujoco"].append(mujoco_run_s(scene, "far", "impedance", steps, tmpdir)[0])
    return {name: min(t) for name, t in times.items()}


def criterion_table(scenes, args, tmp):
    """Our criterion step times against MuJoCo's, every robot, drive and layout (item 1)."""
    lines = ["| robot | drive | layout | ours [us/step] | MuJoCo [us/step] | ours / MuJoCo |",
             "| --- | --- | --- | --- | --- | --- |"]
    for scene in scenes:
        for drive in DRIVES:
            for layout in LAYOUTS:
                ours = our_step_s(f"{scene['robot']}_{drive}_{layout}")
                theirs = best(lambda: mujoco_run_s(scene, layout, drive, args.steps, tmp)[0],
                              args.repeats) / args.steps
                ratio = f"{ours / theirs:.2f}x" if ours else "-"
                ours_text = f"{ours * 1e6:.1f}" if ours else "-"
                lines.append(f"| {scene['robot']} | {drive} | {layout} | {ours_text} | "
                             f"{theirs * 1e6:.1f} | {ratio} |")
                print(lines[-1], flush=True)
    iiwa = next(s for s in scenes if s["robot"] == "iiwa")
    lines += ["", "| measured alternately, 10 x 20,000 steps each (fastest) | ours [us/step] | "
              "MuJoCo [us/step] | ours / MuJoCo |", "| --- | --- | --- | --- |"]
    for drive, layout, extra in [("impedance", "free", ()), ("impedance", "free", ("everything_on",)),
                                 ("impedance", "far", ()), ("ideal", "free", ()),
                                 ("ideal", "free", ("everything_on",))]:
        ours, theirs = interleaved(iiwa, drive, layout, 20000, 10, extra)
        label = f"iiwa, {drive}, {layout}" + (", every limit on (as before)" if extra else "")
        lines.append(f"| {label} | {ours * 1e6:.1f} | {theirs * 1e6:.1f} | {ours / theirs:.2f}x |")
        print(lines[-1], flush=True)
    return lines + [""]


def floor_table(iiwa, before):
    """Item 4 (and 6): rapier alone and our iiwa impedance step against MuJoCo's."""
    f = floors(iiwa, 20000, 10, before)
    goal = 2.0 * f["mujoco"]
    lines = ["| floor: iiwa-sized multibodies, alternately x 10 (fastest) | us/step | / MuJoCo's "
             "iiwa impedance step |", "| --- | --- | --- |",
             f"| MuJoCo, iiwa, impedance, free | {f['mujoco'] * 1e6:.1f} | 1.00x |",
             f"| the goal (2x MuJoCo) | {goal * 1e6:.1f} | 2.00x |"]
    for suffix in [""] + ([" before"] if before else []):
        lines += [f"| rapier alone{suffix}: 7-link multibody, no colliders, limits or motors "
                  f"(rapier_multibody_cost) | {f['rapier' + suffix] * 1e6:.1f} | "
                  f"{f['rapier' + suffix] / f['mujoco']:.2f}x |",
                  f"| ours{suffix}, iiwa, impedance, free | {f['impedance' + suffix] * 1e6:.1f} | "
                  f"{f['impedance' + suffix] / f['mujoco']:.2f}x |"]
    if before:
        lines += [f"| speed-up, rapier alone (before / after) | {f['rapier before'] / f['rapier']:.2f}x | |",
                  f"| speed-up, our iiwa step (before / after) | "
                  f"{f['impedance before'] / f['impedance']:.2f}x | |"]
    print("\n".join(lines), flush=True)
    return lines + [""]


def whole_run_table(iiwa, args, tmp):
    """Item 5 (and 6): the whole run against MuJoCo's steps, measured alternately."""
    steps = 62832
    repeats = min(args.repeats, 3)
    harnesses = {"ours": args.harness}
    if args.before_harness:
        harnesses["ours before"] = args.before_harness
    t = whole_runs_s(harnesses, iiwa, steps, repeats, tmp)
    # The harness run touches nothing (contacts 0): MuJoCo with the frame out of reach is
    # the like-for-like figure, with the near frame (touched, contacts solved) beside it.
    mj_far = t["mujoco"]
    mj_near = best(lambda: mujoco_run_s(iiwa, "near", "impedance", steps, tmp)[0], repeats)
    bare = best(lambda: us_per_step([os.path.join(EXAMPLES, "rapier_multibody_cost"), str(steps)]),
                repeats) * steps
    command = "harness run scenarios/iiwa.toml --method cp-opt --layout frame --drive impedance"
    lines = ["| whole run (iiwa, impedance, 62,832 steps of 1 ms) | wall time [s] | / MuJoCo out of reach |",
             "| --- | --- | --- |"]
    for name, label in [("ours", "ours"), ("ours before", "ours before")]:
        if name in t:
            lines.append(f"| {label}: {command} (planner, recording and metrics included; no contact) | "
                         f"{t[name]:.3f} | {t[name] / mj_far:.2f}x |")
    lines += [f"| MuJoCo, a frame present but out of reach (no contact), measured alternately with the runs | "
              f"{mj_far:.3f} | 1.00x |",
              f"| MuJoCo, the frame in reach (touched, contacts solved) | {mj_near:.3f} | {mj_near / mj_far:.2f}x |",
              f"| rapier alone stepping a 7-link multibody as long (no colliders, drive or planner; "
              f"the floor) | {bare:.3f} | {bare / mj_far:.2f}x |"]
    print("\n".join(lines), flush=True)
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skip-cargo", action="store_true", help="use the criterion results already in target/")
    ap.add_argument("--steps", type=int, default=20000, help="MuJoCo steps per timing")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--harness", default=os.path.join(ROOT, "target/release/harness"))
    ap.add_argument("--before-examples", help="folder of the step examples built before a change")
    ap.add_argument("--before-harness", help="the harness built before a change")
    ap.add_argument("--alternating-only", action="store_true", help="skip the criterion table")
    ap.add_argument("--out", default=os.path.join(CRITERION, "physics_vs_mujoco.md"))
    args = ap.parse_args()
    if not args.skip_cargo:
        # With --alternating-only, a filter that matches no benchmark: the bench still writes
        # physics_scenes.json (the arms for MuJoCo) before it times anything.
        only_scenes = ["--", "physics_step/no-such-benchmark"] if args.alternating_only else []
        subprocess.run(["cargo", "bench", "-p", "sim", "--bench", "physics", *only_scenes], cwd=ROOT, check=True)
        subprocess.run(["cargo", "build", "--release", "-p", "harness"], cwd=ROOT, check=True)
        for example in ("exercise_steps", "rapier_multibody_cost"):
            subprocess.run(["cargo", "build", "--release", "-p", "sim", "--example", example], cwd=ROOT, check=True)
    scenes = json.load(open(os.path.join(CRITERION, "physics_scenes.json")))
    lines = [f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; MuJoCo "
             f"{mujoco.__version__} from Python {platform.python_version()}; 1 ms physics step; "
             f"ours: fastest criterion sample, MuJoCo: fastest of {args.repeats} x {args.steps} steps.", ""]
    with tempfile.TemporaryDirectory() as tmp:
        if not args.alternating_only:
            lines += criterion_table(scenes, args, tmp)
        iiwa = next(s for s in scenes if s["robot"] == "iiwa")
        lines += floor_table(iiwa, args.before_examples)
        lines += whole_run_table(iiwa, args, tmp)
    text = "\n".join(lines) + "\n"
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    open(args.out, "w").write(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
