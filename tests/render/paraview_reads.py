"""Run by pvpython (tests/render/test_render.py): ParaView's own reader, vtkXMLPolyDataReader,
reads every dataset of a binary frame and of the same frame written as ASCII, and finds the
same points, cells and array values (as far as the binary encoding keeps them,
dembond_report.vtk.binary_matches_exact); and its PVD reader opens the
binary run's snapshots.pvd as the four named blocks at every frame's time.

Usage: pvpython paraview_reads.py BINARY_RUN ASCII_RUN FRAME
Prints one line per dataset and "ok", or the first difference and exits 1.
"""
import os
import sys

import numpy as np
from paraview import servermanager as sm
from paraview.simple import PVDReader, XMLPolyDataReader
from vtk.numpy_interface import dataset_adapter as dsa

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "report"))
from dembond_report.vtk import binary_matches_exact  # noqa: E402

binary_run, ascii_run, frame = sys.argv[1], sys.argv[2], int(sys.argv[3])
for kind in ("frame", "bonds", "contacts", "cell"):
    name = f"snapshots/{kind}_{frame:05d}.vtp"
    a, b = (dsa.WrapDataObject(sm.Fetch(XMLPolyDataReader(FileName=[os.path.join(run, name)])))
            for run in (binary_run, ascii_run))
    if a.GetNumberOfPoints() != b.GetNumberOfPoints() or a.GetNumberOfCells() != b.GetNumberOfCells() \
            or a.GetNumberOfPoints() == 0:
        print(f"{name}: {a.GetNumberOfPoints()} points, {a.GetNumberOfCells()} cells in binary, "
              f"{b.GetNumberOfPoints()} and {b.GetNumberOfCells()} in ASCII")
        sys.exit(1)
    pairs = [("points", a.Points, b.Points)]
    for data_a, data_b in ((a.PointData, b.PointData), (a.CellData, b.CellData)):
        if sorted(data_a.keys()) != sorted(data_b.keys()):
            print(f"{name}: arrays {sorted(data_a.keys())} and {sorted(data_b.keys())}")
            sys.exit(1)
        pairs += [(key, data_a[key], data_b[key]) for key in data_a.keys()]
    for key, x, y in pairs:
        if not binary_matches_exact(key, np.asarray(x, float), np.asarray(y, float)):
            print(f"{name}: {key} differs")
            sys.exit(1)
    print(f"{name}: {a.GetNumberOfPoints()} points, {a.GetNumberOfCells()} cells, {len(pairs) - 1} arrays agree")
collection = PVDReader(FileName=os.path.join(binary_run, "snapshots.pvd"))
times = list(collection.TimestepValues)
collection.UpdatePipeline(times[frame])
blocks = sm.Fetch(collection)
names = [blocks.GetMetaData(k).Get(blocks.NAME()) for k in range(blocks.GetNumberOfBlocks())]
if names != ["disks", "bonds", "contacts", "cell"] or len(times) <= frame:
    print(f"snapshots.pvd: blocks {names}, {len(times)} times")
    sys.exit(1)
print(f"snapshots.pvd: {len(times)} times, blocks {', '.join(names)}")
print("ok")
