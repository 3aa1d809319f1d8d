#!/usr/bin/env python3
"""Checks a run's snapshots against docs/output-format.md with an XML parser.

Usage: check_vtk.py RUN_DIR DISKS
Parses RUN_DIR/snapshots.pvd and every frame it lists; checks the VTK PolyData structure,
the DataArray names, types, component counts and value counts; prints one JSON line
{"frames": N, "times": [...], "lines": [...], "steps": [...]} and exits 0, or prints the
first problem and exits 1. Used by tests/regression/test_cli.cpp.
"""
import json
import os
import sys
import xml.etree.ElementTree as ET


def fail(msg):
    print("check_vtk: " + msg)
    sys.exit(1)


def values(array):
    return (array.text or "").split()


def check_frame(path, disks, time):
    root = ET.parse(path).getroot()
    if root.tag != "VTKFile" or root.get("type") != "PolyData":
        fail(f"{path}: not a VTKFile of type PolyData")
    poly = root.find("PolyData")
    field = {a.get("Name"): a for a in poly.find("FieldData").findall("DataArray")}
    for name, count in (("TimeValue", 1), ("cell_h", 4), ("periodic", 2), ("step", 1)):
        if name not in field:
            fail(f"{path}: FieldData has no {name}")
        if len(values(field[name])) != count or int(field[name].get("NumberOfTuples")) != count:
            fail(f"{path}: FieldData {name} should hold {count} values")
    t = float(values(field["TimeValue"])[0])
    if abs(t - time) > 1e-12 * max(1.0, abs(time)):
        fail(f"{path}: TimeValue {t} differs from the .pvd timestep {time}")
    pieces = poly.findall("Piece")
    if len(pieces) != 1:
        fail(f"{path}: expected one Piece")
    piece = pieces[0]
    n = int(piece.get("NumberOfPoints"))
    nv = int(piece.get("NumberOfVerts"))
    nl = int(piece.get("NumberOfLines"))
    if n != disks or nv != disks:
        fail(f"{path}: {n} points and {nv} verts, expected {disks} disks")
    pts = piece.find("Points").find("DataArray")
    if pts.get("NumberOfComponents") != "3" or len(values(pts)) != 3 * n:
        fail(f"{path}: Points should be 3 components per disk")
    if any(float(z) != 0.0 for z in values(pts)[2::3]):
        fail(f"{path}: points should lie in z = 0")
    pd = {a.get("Name"): a for a in piece.find("PointData").findall("DataArray")}
    for name, comps, typ in (("radius", 1, "Float64"), ("velocity", 3, "Float64"), ("omega", 1, "Float64"),
                             ("cluster", 1, "Int32"), ("id", 1, "Int32")):
        if name not in pd:
            fail(f"{path}: PointData has no {name}")
        if pd[name].get("type") != typ:
            fail(f"{path}: PointData {name} should be {typ}")
        if int(pd[name].get("NumberOfComponents", "1")) != comps or len(values(pd[name])) != comps * n:
            fail(f"{path}: PointData {name} should hold {comps} value(s) per disk")
    if [int(v) for v in values(pd["id"])] != list(range(n)):
        fail(f"{path}: id should number the disks 0..n-1")
    if any(float(r) <= 0 for r in values(pd["radius"])):
        fail(f"{path}: radius should be > 0")
    cluster = [int(v) for v in values(pd["cluster"])]
    if any(c < -1 for c in cluster):
        fail(f"{path}: cluster ids are >= -1")
    cd = {a.get("Name"): a for a in piece.find("CellData").findall("DataArray")}
    for name in ("kind", "beta_over_alpha", "intact_fraction", "fn"):
        if name not in cd:
            fail(f"{path}: CellData has no {name}")
        if len(values(cd[name])) != n + nl:
            fail(f"{path}: CellData {name} should hold one value per vertex and per line")
    kind = [int(v) for v in values(cd["kind"])]
    if kind != [0] * n + [1] * nl:
        fail(f"{path}: kind should be 0 for the {n} disks, then 1 for the {nl} bonds")
    for topo, per in (("Verts", 1), ("Lines", 2)):
        arrays = {a.get("Name"): a for a in piece.find(topo).findall("DataArray")}
        cells = n if topo == "Verts" else nl
        conn = [int(v) for v in values(arrays["connectivity"])]
        offs = [int(v) for v in values(arrays["offsets"])]
        if len(conn) != per * cells or offs != [per * (k + 1) for k in range(cells)]:
            fail(f"{path}: {topo} should have {per} point(s) per cell")
        if any(c < 0 or c >= n for c in conn):
            fail(f"{path}: {topo} connectivity refers to a missing point")
    # a bond joins two disks of the same cluster
    lines = [int(v) for v in values({a.get("Name"): a for a in piece.find("Lines").findall("DataArray")}["connectivity"])]
    for a, b in zip(lines[0::2], lines[1::2]):
        if cluster[a] < 0 or cluster[a] != cluster[b]:
            fail(f"{path}: bond {a}-{b} joins disks of clusters {cluster[a]} and {cluster[b]}")
    return nl, int(values(field["step"])[0])


def main():
    run_dir, disks = sys.argv[1], int(sys.argv[2])
    pvd = ET.parse(os.path.join(run_dir, "snapshots.pvd")).getroot()
    if pvd.tag != "VTKFile" or pvd.get("type") != "Collection":
        fail("snapshots.pvd is not a VTK Collection")
    sets = pvd.find("Collection").findall("DataSet")
    if not sets:
        fail("snapshots.pvd lists no frames")
    times, lines, steps = [], [], []
    for ds in sets:
        path = os.path.join(run_dir, ds.get("file"))
        if not os.path.isfile(path):
            fail(f"{path} listed in snapshots.pvd is missing")
        t = float(ds.get("timestep"))
        nl, step = check_frame(path, disks, t)
        times.append(t)
        lines.append(nl)
        steps.append(step)
    if sorted(times) != times:
        fail("frames are not in time order")
    frames_on_disk = len([f for f in os.listdir(os.path.join(run_dir, "snapshots")) if f.endswith(".vtp")])
    if frames_on_disk != len(sets):
        fail(f"{frames_on_disk} .vtp files but {len(sets)} frames in snapshots.pvd")
    print(json.dumps({"frames": len(sets), "times": times, "lines": lines, "steps": steps}))


if __name__ == "__main__":
    main()
