#!/usr/bin/env python3
"""Writes a Collada robot for the geometry check (scripts/geometry_check.py, in CI): the bundled
Panda with every collision mesh converted from its STL to a Collada document that exercises
what a description package's .dae files do, each in a different way:

- a `<unit meter="0.001">` document whose coordinates are in millimetres;
- `<up_axis>Y_UP` and `Z_UP` headers (which no robot loader applies: the link frame is the
  document's frame);
- the triangles split over two `<geometry>` elements, each placed by its own `<node>` whose
  `<matrix>` (a turn and a shift) the coordinates were written under (its inverse applied);
- nested nodes (`<translate>` and `<rotate>` in a parent node);
- an upper-case `.DAE` extension (Baxter's).

The result is the same solid as the STL, so the harness and coal must agree on it as they do
on the STL robot; coal ignores `<unit>` (it skips the document's root transform), which the
check corrects by giving coal the unit as the mesh's scale, as MoveIt and RViz apply it.

Usage: python3 scripts/geometry/collada_robot.py OUT_DIR
Writes OUT_DIR/panda_dae.urdf, OUT_DIR/panda_dae.toml (its settings), the meshes in the package
folder OUT_DIR/pkg/panda_dae/meshes/ (found as `package://panda_dae/...` through the scenario's
`package_paths = ["pkg"]`) and OUT_DIR/collada_box.toml (the scenario). Needs numpy.
"""

import math
import os
import re
import struct
import sys

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
ROBOTS = os.path.join(ROOT, "scenarios", "robots")
MESHES = os.path.join(ROBOTS, "packages", "example-robot-data", "robots", "panda_description", "meshes", "collision")


def read_stl(path):
    """Triangles (n, 3, 3) of a binary or ASCII STL."""
    data = open(path, "rb").read()
    if data[:5] == b"solid" and b"facet" in data[:300]:
        v = [list(map(float, m.groups())) for m in re.finditer(rb"vertex\s+(\S+)\s+(\S+)\s+(\S+)", data)]
        return np.array(v).reshape(-1, 3, 3)
    (n,) = struct.unpack("<I", data[80:84])
    tris = []
    for k in range(n):
        rec = data[84 + 50 * k: 84 + 50 * (k + 1)]
        tris.append(struct.unpack("<12f", rec[:48])[3:])
    return np.array(tris).reshape(-1, 3, 3)


def rot(axis, deg):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    t = math.radians(deg)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(t) * k + (1 - math.cos(t)) * k @ k


def geometry(gid, tris):
    pts = tris.reshape(-1, 3)
    floats = " ".join(f"{x:.9g}" for x in pts.ravel())
    idx = " ".join(str(i) for i in range(len(pts)))
    return (f'<geometry id="{gid}"><mesh><source id="{gid}-p"><float_array id="{gid}-a" count="{pts.size}">{floats}'
            f'</float_array><technique_common><accessor source="#{gid}-a" count="{len(pts)}" stride="3">'
            '<param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>'
            f'</accessor></technique_common></source><vertices id="{gid}-v"><input semantic="POSITION" source="#{gid}-p"/>'
            f'</vertices><triangles count="{len(tris)}"><input semantic="VERTEX" source="#{gid}-v" offset="0"/>'
            f'<p>{idx}</p></triangles></mesh></geometry>')


def matrix_text(r, t):
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = r, t
    return " ".join(f"{x:.17g}" for x in m.ravel())


def document(tris, unit, up, variant):
    """The STL's triangles (metres) as a Collada document of `unit` metres per unit."""
    half = len(tris) // 2
    # The first half under a turned, shifted node; the second under a translated parent with a
    # rotated child (variant 1) or at the identity (variant 0).
    r1, t1 = rot([1, 2, 3], 37.0), np.array([0.03, -0.02, 0.05])
    local1 = (tris[:half] - t1) @ r1  # r1^T (p - t1), row vectors
    nodes = f'<node id="n1"><matrix>{matrix_text(r1, t1 / unit)}</matrix><instance_geometry url="#g1"/></node>'
    if variant:
        r2, t2 = rot([0, 0, 1], 90.0), np.array([0.0, 0.01, -0.02])
        local2 = (tris[half:] - t2) @ r2
        nodes += (f'<node id="p"><translate>{" ".join(f"{x:.17g}" for x in t2 / unit)}</translate>'
                  f'<node id="n2"><rotate>0 0 1 90</rotate><instance_geometry url="#g2"/></node></node>')
    else:
        local2 = tris[half:]
        nodes += '<node id="n2"><instance_geometry url="#g2"/></node>'
    return ('<?xml version="1.0" encoding="utf-8"?>\n'
            '<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">'
            f'<asset><unit name="u" meter="{unit}"/><up_axis>{up}</up_axis></asset>'
            f'<library_geometries>{geometry("g1", local1 / unit)}{geometry("g2", local2 / unit)}</library_geometries>'
            f'<library_visual_scenes><visual_scene id="s">{nodes}</visual_scene></library_visual_scenes>'
            '<scene><instance_visual_scene url="#s"/></scene></COLLADA>\n')


def main():
    out = sys.argv[1]
    meshes = os.path.join(out, "pkg", "panda_dae", "meshes")
    os.makedirs(meshes, exist_ok=True)
    urdf = open(os.path.join(ROBOTS, "franka_panda.urdf")).read()
    names = sorted(f[:-4] for f in os.listdir(MESHES) if f.endswith(".stl"))
    for k, name in enumerate(names):
        unit = 0.001 if k % 2 == 0 else 1.0
        up = "Y_UP" if k % 3 == 0 else "Z_UP"
        ext = ".DAE" if k % 4 == 1 else ".dae"
        text = document(read_stl(os.path.join(MESHES, name + ".stl")), unit, up, k % 2)
        open(os.path.join(meshes, name + ext), "w").write(text)
        urdf = urdf.replace(f"package://example-robot-data/robots/panda_description/meshes/collision/{name}.stl",
                            f"package://panda_dae/meshes/{name}{ext}")
    open(os.path.join(out, "panda_dae.urdf"), "w").write(urdf)
    settings = open(os.path.join(ROBOTS, "franka_panda.toml")).read()
    open(os.path.join(out, "panda_dae.toml"), "w").write(re.sub(r'(?m)^package_paths = .*$', "", settings))
    scenario = open(os.path.join(ROOT, "scripts", "geometry", "panda_box.toml")).read()
    scenario = scenario.replace('name = "geometry-panda"', 'name = "geometry-panda-collada"')
    scenario = scenario.replace('urdf = "../../scenarios/robots/franka_panda.urdf"', 'urdf = "panda_dae.urdf"')
    scenario = re.sub(r'(?m)^package_paths = .*$', 'package_paths = ["pkg"]', scenario)
    open(os.path.join(out, "collada_box.toml"), "w").write(scenario)
    print(os.path.join(out, "collada_box.toml"))


if __name__ == "__main__":
    main()
