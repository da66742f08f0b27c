#!/usr/bin/env python3
"""The verdict's distances against coal's (Pinocchio's collision library), on the same URDF.

For a scenario, at random configurations inside the joint limits, `harness scene SCENARIO
--q ... --layout L` prints every distance the verdict checks: each moving link to each
obstacle box and each fixed link of the robot's body, and each pair of moving links not
allowed to touch. Pinocchio loads the same URDF and meshes (`buildGeomFromUrdf` with the same
package folders), every mesh is replaced by its convex hull (coal's `buildConvexHull`, qhull),
the joints off the arm's chain are set to the values `harness robot` reports, and coal's
distance between the same pairs of links (the nearest of their shapes) is compared with the
harness's. A pair nearer than 50 mm, which the harness measures on the meshes themselves, is
compared with coal's distance between the meshes (its BVHs), and a contact there must be one of
the meshes (`near_pairs_on_the_meshes`: the largest difference, the worst pessimism, contacts
reported on meshes more than 1 mm apart; a mesh inside another, which coal's distance between
the surfaces does not see, is confirmed by its winding number and counted as `contained`). A farther link whose mesh the harness decomposed into
convex parts (a concave mesh) is checked to lie between coal's hull distance and its distance to
the mesh itself. Contact must be contact in both.

`--coal-urdf FILE` gives coal another description of the same robot (the same links, the same
solids in other files) to read instead: the Collada check (scripts/geometry/collada_robot.py)
compares the harness on the .dae robot with coal on the STL robot it was written from, because
coal 3's assimp loader indexes the triangles of a mesh under a nested `<node>` against the wrong
vertices (on that robot's link1 the mesh coal builds has 4.3 times the STL's surface area, its
vertices right), so its mesh distances there are not a reference.

Usage: python3 scripts/geometry_check.py SCENARIO [--layout L] [--configs 200] [--seed 1]
       [--tol-m 1e-4] [--harness target/release/harness] [--coal-urdf FILE [--coal-package-path DIR ...]]
Needs `pip install pin` (Pinocchio 3 with coal). Exit 1 when a distance differs by more than
the tolerance (a separated pair) or a pair is in contact in one and not the other.
"""

import argparse
import json
import os
import subprocess
import sys
import tomllib

import numpy as np
import pinocchio as pin
import coal


# The harness measures a pair nearer than this on the meshes (robot::geometry::exact).
REFINE_M = 0.05


def harness_json(cmd):
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def scenario_robot(path):
    with open(path, "rb") as f:
        sc = tomllib.load(f)
    d = os.path.dirname(os.path.abspath(path))
    urdf = os.path.join(d, sc["robot"]["urdf"])
    packages = [os.path.join(d, p) for p in sc["robot"].get("package_paths", [])]
    settings = sc["robot"].get("settings")
    return sc, urdf, packages, settings and os.path.join(d, settings)


def collada_unit(path):
    """A Collada document's `<asset><unit meter>` (1 without one)."""
    import xml.etree.ElementTree as ET
    for e in ET.parse(path).getroot().iter():
        if e.tag.rsplit("}", 1)[-1] == "unit" and "meter" in e.attrib:
            return float(e.attrib["meter"])
    return 1.0


def build(urdf, packages, hulls=True):
    """Pinocchio's model and collision geometry; every mesh as its convex hull (`hulls`) or as
    the mesh itself (a BVH). coal reads a Collada mesh without its `<unit meter>` (it skips the
    document's root transform, where assimp puts it): such a mesh is read again at the unit as
    its scale, as MoveIt and RViz read it (and the harness)."""
    model = pin.buildModelFromUrdf(urdf)
    geom = pin.buildGeomFromUrdf(model, urdf, pin.GeometryType.COLLISION, package_dirs=packages)
    for go in geom.geometryObjects:
        if go.meshPath.lower().endswith(".dae") and collada_unit(go.meshPath) != 1.0:
            scale = np.asarray(go.meshScale, dtype=float) * collada_unit(go.meshPath)
            go.geometry = coal.MeshLoader().load(go.meshPath, scale)
        g = go.geometry
        if hulls and isinstance(g, coal.BVHModelBase):
            g.buildConvexHull(True, "Qt")
            go.geometry = g.convex
    return model, geom


def link_of(model, go):
    return model.frames[go.parentFrame].name


def configuration(model, values):
    """Pinocchio's q with every named joint at its value (continuous joints as cos, sin)."""
    q = pin.neutral(model)
    for name, v in values.items():
        if not model.existJointName(name):
            continue
        j = model.joints[model.getJointId(name)]
        if j.nq == 1:
            q[j.idx_q] = v
        elif j.nq == 2:
            q[j.idx_q], q[j.idx_q + 1] = np.cos(v), np.sin(v)
    return q


def bounds(lim):
    """A joint's sampling range: its limits, one turn for a continuous joint."""
    lo, hi = lim.get("lower_rad"), lim.get("upper_rad")
    lo = -np.pi if lo is None or not np.isfinite(lo) else max(lo, -2 * np.pi)
    hi = np.pi if hi is None or not np.isfinite(hi) else min(hi, 2 * np.pi)
    return lo, hi


def box_objects(sc, layout, world_from_base):
    out = []
    spec = sc.get("layouts", {}).get(layout, {})
    for b in spec.get("boxes", []):
        rpy = b.get("rpy_rad", [0.0, 0.0, 0.0])
        base_from_box = pin.SE3(pin.rpy.rpyToMatrix(*rpy), np.array(b["centre_m"], dtype=float))
        out.append((b["name"], coal.Box(*[float(s) for s in b["size_m"]]), world_from_base * base_from_box))
    return out


def mesh_arrays(g):
    """A coal BVH's vertices (n, 3) and triangles (m, 3), or None for another shape."""
    if not isinstance(g, coal.BVHModelBase):
        return None
    v = np.asarray(g.vertices())
    t = np.array([[g.tri_indices(i)[k] for k in range(3)] for i in range(g.num_tris)], dtype=int)
    return v, t


def winding_number(v, t, p):
    """The winding number of the mesh (v, t) about p (1 inside a closed mesh, 0 outside)."""
    a, b, c = v[t[:, 0]] - p, v[t[:, 1]] - p, v[t[:, 2]] - p
    la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
    num = np.einsum("ij,ij->i", a, np.cross(b, c))
    den = la * lb * lc + np.einsum("ij,ij->i", a, b) * lc + np.einsum("ij,ij->i", a, c) * lb + np.einsum("ij,ij->i", b, c) * la
    return float(np.sum(2 * np.arctan2(num, den)) / (4 * np.pi))


def coal_distance(s1, m1, s2, m2):
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    req.enable_signed_distance = True
    return coal.distance(s1, coal.Transform3s(m1.rotation, m1.translation),
                         s2, coal.Transform3s(m2.rotation, m2.translation), req, res)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenario")
    ap.add_argument("--layout", default=None)
    ap.add_argument("--configs", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--tol-m", type=float, default=1e-4)
    ap.add_argument("--harness", default="target/release/harness")
    ap.add_argument("--coal-urdf", default=None, help="the same robot in other files, for coal to read")
    ap.add_argument("--coal-package-path", action="append", default=[], help="a package folder of --coal-urdf")
    a = ap.parse_args()

    sc, urdf, packages, settings = scenario_robot(a.scenario)
    layout = a.layout or sorted(sc["layouts"])[0]
    robot = harness_json([a.harness, "robot", "--robot", urdf] + sum((["--package-path", p] for p in packages), [])
                         + (["--settings", settings] if settings else []))
    chain = robot["joints"]
    limits = robot["limits"]
    off_chain = {j["joint"]: j["value"] for j in robot["collision"]["off_chain_joints"]}
    reference = a.coal_urdf or urdf
    model, geom = build(reference, packages + a.coal_package_path)
    _, mesh_geom = build(reference, packages + a.coal_package_path, hulls=False)
    data, gdata, mesh_gdata = model.createData(), pin.GeometryData(geom), pin.GeometryData(mesh_geom)
    # Links whose meshes the harness decomposed into convex parts: their distance lies between
    # coal's hull distance and its mesh distance.
    decomposed = {l["link"] for l in robot["collision"]["links"]
                  if any(s.get("parts", 1) > 1 for s in l["shapes"])}
    by_link = {}
    for i, go in enumerate(geom.geometryObjects):
        by_link.setdefault(link_of(model, go), []).append(i)
    base = model.getFrameId(robot["base_link"])
    rng = np.random.default_rng(a.seed)
    worst = {"obstacle": 0.0, "self": 0.0}
    contacts = {"agree": 0, "disagree": 0}
    bracketed = {"compared": 0, "outside": 0}
    near = {"compared": 0, "max_abs_diff_m": 0.0, "pessimism_m": 0.0, "contacts_on_meshes_apart": 0, "contained": 0}
    compared = 0
    failures = []
    for k in range(a.configs):
        q7 = [float(rng.uniform(*bounds(lim))) for lim in limits]
        ours = harness_json([a.harness, "scene", a.scenario, "--layout", layout, "--q", ",".join(repr(v) for v in q7)])
        values = dict(off_chain)
        values.update(dict(zip(chain, q7)))
        q = configuration(model, values)
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        pin.updateGeometryPlacements(model, data, geom, gdata)
        pin.updateGeometryPlacements(model, data, mesh_geom, mesh_gdata)
        boxes = {name: (shape, m) for name, shape, m in box_objects(sc, layout, data.oMf[base])}

        def link_to(link, other, g=geom, gd=gdata):
            best = np.inf
            for i in by_link[link]:
                s1, m1 = g.geometryObjects[i].geometry, gd.oMg[i]
                targets = [boxes[other]] if other in boxes else [
                    (g.geometryObjects[j].geometry, gd.oMg[j]) for j in by_link[other]]
                for s2, m2 in targets:
                    best = min(best, coal_distance(s1, m1, s2, m2))
            return best

        def contained(link, other, g=mesh_geom, gd=mesh_gdata):
            """Whether a mesh of `link` lies inside one of `other`'s (a vertex of it, by the
            winding number): a contact that coal's distance between the surfaces does not see."""
            if other in boxes:
                return False
            for i in by_link[link]:
                mi = mesh_arrays(g.geometryObjects[i].geometry)
                if mi is None:
                    continue
                p = gd.oMg[i].act(mi[0][0])
                for j in by_link[other]:
                    mj = mesh_arrays(g.geometryObjects[j].geometry)
                    m = gd.oMg[j]
                    if mj is not None and abs(winding_number(mj[0] @ m.rotation.T + m.translation, mj[1], p)) >= 0.5:
                        return True
            return False

        pairs = [("obstacle", e["link"], e["obstacle"], e["distance_m"]) for e in ours["distances"]]
        pairs += [("self", e["links"][0], e["links"][1], e["distance_m"]) for e in ours["self"]]
        for kind, l1, l2, d_ours in pairs:
            d_coal = link_to(l1, l2)
            compared += 1
            decomposed_pair = l1 in decomposed or l2 in decomposed
            # The harness measures a pair whose convex distance is below REFINE_M on the meshes
            # themselves: such a pair is compared with coal's distance between the meshes.
            # (a decomposed link's pieces are farther than coal's hull: its pair was measured
            # on the meshes when the harness reports less than REFINE_M, else it may or may not
            # have been, and lies between coal's hull and mesh distances either way).
            refined = d_ours < REFINE_M if decomposed_pair else d_coal < REFINE_M - 1e-5
            if refined or decomposed_pair:
                d_mesh = link_to(l1, l2, mesh_geom, mesh_gdata)
            if refined:
                near["compared"] += 1
                if d_ours <= 0.0 or d_mesh <= 0.0:
                    agree = (d_ours <= 0.0 and d_mesh <= 1e-9) or (d_mesh <= 0.0 and d_ours <= 1e-9)
                    if not agree and d_ours <= 0.0 and (contained(l1, l2) or contained(l2, l1)):
                        near["contained"] += 1
                        agree = True
                    contacts["agree" if agree else "disagree"] += 1
                    if not agree and d_ours <= 0.0 and d_mesh > 1e-3:
                        near["contacts_on_meshes_apart"] += 1
                    if not agree:
                        failures.append(f"config {k}: {l1}-{l2}: contact in one only (harness {d_ours:.6f} m, coal's meshes {d_mesh:.6f} m)")
                    continue
                err = abs(d_ours - d_mesh)
                near["max_abs_diff_m"] = max(near["max_abs_diff_m"], err)
                near["pessimism_m"] = max(near["pessimism_m"], d_mesh - d_ours)
                if err > a.tol_m:
                    failures.append(f"config {k}: {l1}-{l2} (near, on the meshes): harness {d_ours:.6f} m, coal's meshes {d_mesh:.6f} m, hulls {d_coal:.6f} m")
                continue
            if decomposed_pair:
                bracketed["compared"] += 1
                if not (d_coal - a.tol_m <= d_ours <= max(d_mesh, 0.0) + a.tol_m):
                    bracketed["outside"] += 1
                    failures.append(f"config {k}: {l1}-{l2} (decomposed): harness {d_ours:.6f} m, coal hull {d_coal:.6f} m, mesh {d_mesh:.6f} m")
                continue
            if d_ours <= 0.0 or d_coal <= 0.0:
                agree = d_ours <= 0.0 and d_coal <= 1e-9 or d_coal <= 0.0 and d_ours <= 1e-9
                contacts["agree" if agree else "disagree"] += 1
                if not agree:
                    failures.append(f"config {k}: {l1}-{l2}: contact in one only (harness {d_ours:.6f} m, coal {d_coal:.6f} m)")
                continue
            err = abs(d_ours - d_coal)
            worst[kind] = max(worst[kind], err)
            if err > a.tol_m:
                failures.append(f"config {k} q={q7}: {l1}-{l2}: harness {d_ours:.6f} m, coal {d_coal:.6f} m")
    print(json.dumps({
        "scenario": a.scenario, "layout": layout, "configs": a.configs, "pairs_compared": compared,
        "max_abs_diff_m": worst, "contacts": contacts, "decomposed_pairs": bracketed,
        "near_pairs_on_the_meshes": near, "tolerance_m": a.tol_m, "failures": failures[:20],
    }, indent=1))
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
