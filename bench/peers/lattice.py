"""The bonded benchmark problem, shared by the peer codes (bench/peers/README.md).

A triangular lattice of touching disks: rows of NX disks of radius 0.5 at spacing 1, odd rows
shifted by half a spacing, rows sqrt(3)/2 apart; every nearest-neighbour pair is bonded. Each
disk gets a random velocity, each component uniform in [-V0, V0]. `dembond bench
lattice-bonded` (src/bench/bench.cpp) builds the same lattice with the same bond order; only
its random velocities come from another generator.

Run alone it checks the lattice, or writes a LAMMPS data file for lammps-lattice.in:
    python3 lattice.py [NX] [--lammps-data FILE]
"""
import math
import random
import sys

RADIUS = 0.5
SPACING = 1.0
DENSITY = 1.0     # per unit area: a disk's mass is pi r^2
V0 = 0.01         # velocity amplitude
KN = 1000.0       # normal spring of bonds and contacts
KS = 500.0        # shear spring of bonds and contacts
DT = 0.002        # time step; sqrt(m / kn) = 0.028
ROW = math.sqrt(3.0) / 2.0 * SPACING


def lattice(nx, ny, seed=12345):
    """Positions, velocities and bonds (pairs of 0-based indices, in dembond's order)."""
    rng = random.Random(seed)
    positions, velocities = [], []
    for j in range(ny):
        shift = 0.5 * SPACING if j % 2 else 0.0
        for i in range(nx):
            positions.append((i * SPACING + shift, j * ROW))
            velocities.append((rng.uniform(-V0, V0), rng.uniform(-V0, V0)))
    bonds = []
    for j in range(ny):
        for i in range(nx):
            k = j * nx + i
            if i + 1 < nx:                      # right neighbour in the same row
                bonds.append((k, k + 1))
            if j + 1 < ny:                      # the two neighbours in the row above
                above = (i, i + 1) if j % 2 else (i - 1, i)
                bonds.extend((k, (j + 1) * nx + a) for a in above if 0 <= a < nx)
    return positions, velocities, bonds


def write_lammps_data(path, nx, ny):
    """A data file for atom_style hybrid sphere bond (columns: id type x y z diameter density molecule)."""
    positions, velocities, bonds = lattice(nx, ny)
    with open(path, "w") as f:
        f.write(f"triangular lattice {nx} x {ny}, radius {RADIUS}, spacing {SPACING}\n\n")
        f.write(f"{len(positions)} atoms\n1 atom types\n{len(bonds)} bonds\n1 bond types\n\n")
        f.write(f"-3 {nx + 3} xlo xhi\n-3 {ny * ROW + 3:.12g} ylo yhi\n-0.5 0.5 zlo zhi\n\n")
        f.write("Atoms # hybrid\n\n")
        for k, (x, y) in enumerate(positions):
            f.write(f"{k + 1} 1 {x:.12g} {y:.12g} 0 {2 * RADIUS} {DENSITY} 1\n")
        f.write("\nVelocities\n\n")
        for k, (vx, vy) in enumerate(velocities):
            f.write(f"{k + 1} {vx:.12g} {vy:.12g} 0 0 0 0\n")
        f.write("\nBonds\n\n")
        for q, (a, b) in enumerate(bonds):
            f.write(f"{q + 1} 1 {a + 1} {b + 1}\n")


if __name__ == "__main__":
    args = sys.argv[1:]
    nx = int(args[0]) if args and not args[0].startswith("-") else 200
    if "--lammps-data" in args:
        write_lammps_data(args[args.index("--lammps-data") + 1], nx, nx)
    p, _, b = lattice(nx, nx)
    lengths = [math.dist(p[a], p[c]) for a, c in b]
    print(f"{len(p)} disks, {len(b)} bonds, bond lengths {min(lengths):.12g} .. {max(lengths):.12g}")
