#!/usr/bin/env python3
"""Checks a run's snapshots against docs/output-format.md (ASCII or binary frames).

Usage: check_vtk.py RUN_DIR DISKS [REFERENCE_RUN_DIR]
Parses RUN_DIR/snapshots.pvd and every dataset it lists (the reader is the report's,
report/dembond_report/vtk.py: XML plus zlib-compressed appended arrays); checks the PolyData
structure, the DataArray names, types, component counts and value counts, that bonds join
disks of one cluster, that no bond or contact line crosses the periodic cell (each is
shorter than the pair's distance across the boundary allows) and that the cell outline is
the frame's cell; prints one JSON line {"frames": N, "times": [...], "lines": [...],
"bonds": [...], "contacts": [...], "steps": [...], "format": "binary"|"ascii"} and exits 0,
or prints the first problem and exits 1. With REFERENCE_RUN_DIR (the same run written in the
other encoding) every dataset's points and arrays must also match the reference's to the
precision of a binary frame: positions and radii as Float32 (7 significant digits), every other
array to 12 significant bits (each value within 2^-12 of its own size). Used by
tests/regression/test_cli.cpp.
"""
import json
import os
import sys
from collections import defaultdict

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "report"))
from dembond_report import vtk  # noqa: E402

PARTS = ("disks", "bonds", "contacts", "cell")


def fail(msg):
    print("check_vtk: " + msg)
    sys.exit(1)


def check_arrays(f, section, expected, count, real_type):
    arrays = f.arrays(section)
    for name, comps, integer in expected:
        if name not in arrays:
            fail(f"{f.path}: {section} has no {name}")
        typ = "Int32" if integer else real_type
        if arrays[name].get("type") != typ:
            fail(f"{f.path}: {section} {name} should be {typ}")
        if int(arrays[name].get("NumberOfComponents", "1")) != comps or len(f.values(arrays[name])) != comps * count:
            fail(f"{f.path}: {section} {name} should hold {comps} value(s) per item, {count} items")


def check_lines(f, disks, h, periodic):
    """Every line joins two points; none is longer than a pair of touching or bonded disks can be
    apart: a line across the cell would be about as long as the cell."""
    lines = f.lines()
    if len(lines) != int(f.piece().get("NumberOfLines")):
        fail(f"{f.path}: NumberOfLines differs from the lines")
    pts = f.points().astype(float)
    if len(pts) < disks:
        fail(f"{f.path}: its first points should be the {disks} disk centres")
    width = min(abs(np.linalg.det(h)) / np.linalg.norm(h[:, k]) for k in range(2) if periodic[k]) if any(periodic) else np.inf
    for c in lines:
        if len(c) != 2 or min(c) < 0 or max(c) >= len(pts):
            fail(f"{f.path}: a line should join two of its points")
        if np.linalg.norm(pts[c[1], :2] - pts[c[0], :2]) > 0.5 * width:
            fail(f"{f.path}: line {c} crosses the periodic cell")
    return lines, pts


def check_frame(paths, disks, time):
    frame = vtk.VtkFile(paths["disks"])
    root = frame.root
    if root.tag != "VTKFile" or root.get("type") != "PolyData":
        fail(f"{frame.path}: not a VTKFile of type PolyData")
    binary = root.get("compressor") == "vtkZLibDataCompressor"
    real = "Float32" if binary else "Float64"
    fields = frame.arrays("FieldData")
    for name, count in (("TimeValue", 1), ("cell_h", 4), ("periodic", 2), ("step", 1)):
        if name not in fields:
            fail(f"{frame.path}: FieldData has no {name}")
        if len(frame.values(fields[name])) != count or int(fields[name].get("NumberOfTuples")) != count:
            fail(f"{frame.path}: FieldData {name} should hold {count} values")
    t = float(frame.values(fields["TimeValue"])[0])
    if abs(t - time) > 1e-12 * max(1.0, abs(time)):
        fail(f"{frame.path}: TimeValue {t} differs from the .pvd timestep {time}")
    h = frame.values(fields["cell_h"]).astype(float).reshape(2, 2)
    periodic = tuple(bool(v) for v in frame.values(fields["periodic"]))
    piece = frame.piece()
    n, nv = int(piece.get("NumberOfPoints")), int(piece.get("NumberOfVerts"))
    if n != disks or nv != disks or int(piece.get("NumberOfLines")) != 0:
        fail(f"{frame.path}: {n} points and {nv} verts, expected {disks} disks and no lines")
    if piece.find("Points/DataArray").get("type") != real:
        fail(f"{frame.path}: points should be {real}")
    pts = frame.points()
    if np.any(pts[:, 2] != 0.0):
        fail(f"{frame.path}: points should lie in z = 0")
    check_arrays(frame, "PointData", [("radius", 1, False), ("velocity", 3, False), ("velocity_fluctuation", 3, False),
                                      ("omega", 1, False), ("force", 3, False), ("moment", 1, False),
                                      ("displacement", 3, False), ("cluster", 1, True), ("id", 1, True)], n, real)
    verts = frame.arrays("Verts")
    if list(frame.values(verts["connectivity"])) != list(range(n)) or \
            list(frame.values(verts["offsets"])) != list(range(1, n + 1)):
        fail(f"{frame.path}: one vertex per disk")
    if list(frame.named("PointData", "id")) != list(range(n)):
        fail(f"{frame.path}: id should number the disks 0..n-1")
    if np.any(frame.named("PointData", "radius") <= 0):
        fail(f"{frame.path}: radius should be > 0")
    cluster = frame.named("PointData", "cluster")
    if np.any(cluster < -1):
        fail(f"{frame.path}: cluster ids are >= -1")

    bonds = vtk.VtkFile(paths["bonds"])
    lines, bpts = check_lines(bonds, n, h, periodic)
    if np.abs(bpts[:n] - pts).max() > 0:
        fail(f"{bonds.path}: its first points should be the disk centres")
    check_arrays(bonds, "CellData", [("bond", 1, True), ("i", 1, True), ("j", 1, True), ("beta_over_alpha", 1, False),
                                     ("intact_fraction", 1, False), ("fn", 1, False), ("fs", 1, False),
                                     ("moment", 1, False)], len(lines), real)
    cells_of = defaultdict(list)
    bond_i, bond_j = bonds.named("CellData", "i"), bonds.named("CellData", "j")
    for c, b in enumerate(bonds.named("CellData", "bond")):
        cells_of[int(b)].append(c)
    if sorted(cells_of) != list(range(len(cells_of))):
        fail(f"{bonds.path}: bond numbers should run 0..bonds-1")
    for b, cells in cells_of.items():
        i, j = int(bond_i[cells[0]]), int(bond_j[cells[0]])
        ends = [p for c in cells for p in lines[c] if p < n]
        if len(cells) not in (1, 2) or sorted(ends) != sorted([i, j]):
            fail(f"{bonds.path}: bond {b} should be one line {i}-{j} or two halves from {i} and {j}")
        if cluster[i] < 0 or cluster[i] != cluster[j]:
            fail(f"{bonds.path}: bond {i}-{j} joins disks of clusters {cluster[i]} and {cluster[j]}")

    network = vtk.VtkFile(paths["contacts"])
    nlines, _ = check_lines(network, n, h, periodic)
    check_arrays(network, "CellData", [("bonded", 1, True), ("fn", 1, False), ("fs", 1, False), ("magnitude", 1, False)],
                 len(nlines), real)
    magnitude = np.hypot(network.named("CellData", "fn").astype(float), network.named("CellData", "fs").astype(float))
    # binary: fn, fs and magnitude each rounded to vtk.FIELD_BITS significant bits
    rounding = 3 * 2.0 ** -vtk.FIELD_BITS if real == "Float32" else 0.0
    if np.any(np.abs(network.named("CellData", "magnitude") - magnitude) > rounding * magnitude + 1e-6 * (1 + magnitude)):
        fail(f"{network.path}: magnitude should be |(fn, fs)|")

    outline = vtk.VtkFile(paths["cell"])
    corners = np.array([[0, 0], h[:, 0], h[:, 0] + h[:, 1], h[:, 1]])
    if outline.lines() != [[0, 1, 2, 3, 0]] or np.abs(outline.points()[:, :2] - corners).max() > 1e-6 * np.abs(h).max():
        fail(f"{outline.path}: the outline should be one closed line through the cell's corners")
    return {"lines": len(lines), "bonds": len(cells_of), "contacts": len(nlines),
            "step": int(frame.values(fields["step"])[0]), "format": "binary" if binary else "ascii"}


def compare(path, reference_path):
    """The points and every PointData and CellData array of two encodings of one dataset agree."""
    a, b = vtk.VtkFile(path), vtk.VtkFile(reference_path)
    pairs = [("points", a.points(), b.points())]
    if a.lines() != b.lines():
        fail(f"{path}: the lines differ from {reference_path}'s")
    for section in ("PointData", "CellData"):
        arrays, ref = a.arrays(section), b.arrays(section)
        if sorted(arrays) != sorted(ref):
            fail(f"{path}: {section} arrays {sorted(arrays)} differ from {sorted(ref)}")
        pairs += [(name, a.values(arrays[name]), b.values(ref[name])) for name in arrays]
    for name, x, y in pairs:
        binary, exact = (x, y) if a.root.get("compressor") else (y, x)
        if not vtk.binary_matches_exact(name, binary, exact):
            fail(f"{path}: {name} differs from {reference_path}'s")


def main():
    run_dir, disks = sys.argv[1], int(sys.argv[2])
    reference = sys.argv[3] if len(sys.argv) > 3 else None
    try:
        pvd = vtk.ET.parse(os.path.join(run_dir, "snapshots.pvd")).getroot()
    except (OSError, vtk.ET.ParseError) as exc:
        fail(f"snapshots.pvd: {exc}")
    if pvd.tag != "VTKFile" or pvd.get("type") != "Collection":
        fail("snapshots.pvd is not a VTK Collection")
    frames = defaultdict(dict)  # timestep -> part name -> file
    order = []
    for ds in pvd.find("Collection").findall("DataSet"):
        t = float(ds.get("timestep"))
        part = int(ds.get("part"))
        if part >= len(PARTS) or ds.get("name") != PARTS[part]:
            fail(f"snapshots.pvd: part {part} should be named {PARTS[min(part, len(PARTS) - 1)]}")
        path = os.path.join(run_dir, ds.get("file"))
        if not os.path.isfile(path):
            fail(f"{path} listed in snapshots.pvd is missing")
        if t not in frames:
            order.append(t)
        frames[t][PARTS[part]] = path
    if not order:
        fail("snapshots.pvd lists no frames")
    out = defaultdict(list)
    for t in order:
        if sorted(frames[t]) != sorted(PARTS):
            fail(f"snapshots.pvd: the frame at {t} should list the parts {PARTS}")
        try:
            info = check_frame(frames[t], disks, t)
        except (vtk.VtkError, OSError, ValueError, KeyError) as exc:
            fail(f"frame at {t}: {exc}")
        for key in ("lines", "bonds", "contacts", "format"):
            out[key].append(info[key])
        out["steps"].append(info["step"])
    if sorted(order) != order:
        fail("frames are not in time order")
    if reference:
        for files in frames.values():
            for path in files.values():
                compare(path, os.path.join(reference, os.path.relpath(path, run_dir)))
    on_disk = [f for f in os.listdir(os.path.join(run_dir, "snapshots")) if f.endswith(".vtp")]
    if len(on_disk) != len(PARTS) * len(order):
        fail(f"{len(on_disk)} .vtp files but {len(order)} frames of {len(PARTS)} datasets in snapshots.pvd")
    print(json.dumps({"frames": len(order), "times": order, **out}))


if __name__ == "__main__":
    main()
