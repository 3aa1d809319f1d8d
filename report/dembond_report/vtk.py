"""Reading dembond's VTK XML PolyData snapshots (docs/output-format.md) without VTK.

Both encodings the writer makes: ASCII arrays inline, and binary arrays in the raw appended
section, each compressed with zlib under a UInt64 block header (number of blocks, block
size, size of the last partial block, the compressed size of each block). Needs numpy only,
so that the tests' checker (tests/data/check_vtk.py) and the report share it.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET  # noqa: F401 (check_vtk.py parses the .pvd with it)
import zlib
from pathlib import Path

import numpy as np

_DTYPES = {"Float32": "<f4", "Float64": "<f8", "Int8": "i1", "UInt8": "u1", "Int32": "<i4", "Int64": "<i8",
           "UInt32": "<u4", "UInt64": "<u8"}


class VtkError(ValueError):
    """A file that is not a snapshot as dembond writes them."""


class VtkFile:
    """One .vtp file: its XML tree (`root`) and the decoded values of any DataArray."""

    def __init__(self, path):
        self.path = Path(path)
        data = self.path.read_bytes()
        marker = data.find(b"<AppendedData")
        self._appended = b""
        if marker >= 0:
            start = data.index(b"_", marker) + 1  # the raw bytes start after the '_'
            self._appended = data[start:data.rindex(b"</AppendedData>")]
            data = data[:marker] + b"</VTKFile>"
        try:
            self.root = ET.fromstring(data)
        except ET.ParseError as exc:
            raise VtkError(f"{self.path.name}: {exc}") from None
        if self._appended and (self.root.get("header_type") != "UInt64"
                               or self.root.get("compressor") != "vtkZLibDataCompressor"):
            raise VtkError(f"{self.path.name}: appended data without the UInt64 zlib header dembond writes")

    def values(self, array) -> np.ndarray:
        """The flat values of a DataArray element, as its type's numpy dtype."""
        kind = array.get("type")
        if kind not in _DTYPES:
            raise VtkError(f"{self.path.name}: DataArray type {kind}")
        if array.get("format") != "appended":
            text = array.text or ""
            return np.array(text.split(), dtype=float).astype(_DTYPES[kind]) if text.strip() else np.zeros(0, _DTYPES[kind])
        at = int(array.get("offset"))
        blocks = int(np.frombuffer(self._appended, "<u8", 1, at)[0])
        sizes = np.frombuffer(self._appended, "<u8", blocks, at + 24).astype(int)
        pos = at + 24 + 8 * blocks
        raw = bytearray()
        for size in sizes:
            raw += zlib.decompress(self._appended[pos:pos + size])
            pos += size
        return np.frombuffer(bytes(raw), _DTYPES[kind])

    def piece(self):
        piece = self.root.find("PolyData/Piece")
        if piece is None:
            raise VtkError(f"{self.path.name}: no PolyData Piece")
        return piece

    def arrays(self, section: str) -> dict:
        """{Name: DataArray element} of a section of the piece ("PointData", "CellData", "Lines", ...)
        or of "FieldData"."""
        parent = self.root.find("PolyData/FieldData") if section == "FieldData" else self.piece().find(section)
        return {} if parent is None else {a.get("Name"): a for a in parent.findall("DataArray")}

    def named(self, section: str, name: str, components: int = 1) -> np.ndarray:
        """A named array of a section, one row per tuple when it has several components."""
        arrays = self.arrays(section)
        if name not in arrays:
            raise VtkError(f"{self.path.name}: {section} has no {name}")
        v = self.values(arrays[name])
        return v.reshape(-1, components) if components > 1 else v

    def points(self) -> np.ndarray:
        """The points, (N, 3)."""
        a = self.piece().find("Points/DataArray")
        return np.zeros((0, 3)) if a is None else self.values(a).reshape(-1, 3)

    def lines(self) -> list:
        """The line cells, each a list of point indices."""
        arrays = self.arrays("Lines")
        if "connectivity" not in arrays:
            return []
        conn = self.values(arrays["connectivity"]).astype(int)
        ends = self.values(arrays["offsets"]).astype(int)
        starts = np.concatenate([[0], ends[:-1]])
        return [list(conn[a:b]) for a, b in zip(starts, ends)]


def companion(frame_path, kind: str) -> Path:
    """The file of dataset `kind` (bonds, contacts, cell) written with the disks' frame_NNNNN.vtp."""
    frame_path = Path(frame_path)
    return frame_path.with_name(frame_path.name.replace("frame_", kind + "_", 1))


# Binary frames store Float32; every array but the points and the radius is also rounded to
# FIELD_BITS significant bits (src/output/vtk_writer.cpp, docs/output-format.md).
FIELD_BITS = 12
GEOMETRY = ("points", "radius")


def binary_matches_exact(name, binary, exact) -> bool:
    """Whether the values of array `name` of a binary frame are those of the ASCII (Float64)
    frame of the same state, as far as the binary encoding keeps them: to Float32 (2e-7 of the
    array's largest value), and for the field arrays each value within 2^-FIELD_BITS of its own
    size on top."""
    binary, exact = np.asarray(binary, float), np.asarray(exact, float)
    if binary.shape != exact.shape:
        return False
    if not len(exact):
        return True
    own = 0.0 if name in GEOMETRY else 2.0 ** -FIELD_BITS * (1 + 2.0 ** -10)
    return bool(np.all(np.abs(binary - exact) <= own * np.abs(exact) + 2e-7 * np.abs(exact).max()))
