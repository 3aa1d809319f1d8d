# The biaxial-bonded sample (dembond bench biaxial-bonded) in ESyS-Particle 2.3 (Debian's
# `esys-particle`), 2D, with breakable rotational bonds:
#   build/release/dembond bench biaxial-bonded --steps 0 --write-sample /tmp/biaxial
#   cd bench/peers && SAMPLE=/tmp/biaxial STEPS=1000 NW=1 \
#     mpirun --allow-run-as-root -x SAMPLE -x NW -x STEPS -np 2 esysparticle esys-biaxial.py
# ESyS runs one master rank plus NW workers (-np NW+1). Environment: SAMPLE (the folder that
# --write-sample wrote), WARM (100), STEPS (1000), NW (1), BINS (8), BREAK (1.0), BOND (thermal or
# rot), EXCLUDE (0): below. Prints
# "RESULT ... throughput=X particle-steps/s" (bench/vs-peers reads it) with the bonds at the
# start of the timing and those broken during it, then a CHECK line (no blow-up).
#
# What is the same as dembond's run: the disks (positions, radii, masses, velocities and spins
# as timed there), the bonded pairs, the contact law's constants (kn, ks, mu), the time step,
# local damping 0.7 of translation and rotation, the strain rates of the loading.
# What differs (bench/peers/README.md says why):
# - no periodic boundary: ESyS 2.3 needs two workers along a periodic axis (with one, a bond or a
#   contact across it sees the two disks a cell apart), so the sample is cut at the cell's edges
#   (the bonds across them are dropped) and boxed by four frictionless elastic walls that start
#   touching the outermost disks;
# - the loading: the walls move at constant speed, the x walls inward and the y walls outward at
#   the cell's strain rates (pure shear at constant rate), with the mean field L (x - centre)
#   added to the disks' velocities at the start; no servo on the mean stress;
# - the bonds: ESyS 2.3.5's RotBondPrms bond (BOND=rot) rests at the sum of the two radii, not at
#   the distance when made, so the cemented gaps (up to half the pair radius) and the overlaps of
#   the compacted sample start far from rest: 90 % of the bonds break in the first 10 steps. Its
#   thermal variant RotThermalBondPrms (BOND=thermal, the default: RotThermalSphere particles,
#   RotThermalFriction contacts, diffusivity 0 so that no heat flows) is the same rotational bond
#   resting at the distance when made, so the bonds start unstressed (dembond's carry the loads
#   of their 100 warm-up steps). Either way they are linear springs (normal, shear, bending;
#   torsion has no role in 2D) with one stiffness set per interaction group, and brittle: a bond
#   breaks at once when fn/Fn + (fs/Fs)^2 + m/M exceeds 1, with no crack that grows. The bonds
#   are split into BINS groups by the tensile strength that dembond's Griffith criterion gives
#   each with its present crack (bonds.csv's tension/shear/moment_strength columns); each group
#   gets its bin's median springs and strengths, the strengths times BREAK;
# - contacts act on every touching pair, bonded or not, as in dembond (EXCLUDE=1: not on the
#   bonded ones, ESyS's usual set-up);
# - ESyS's local damping acts on the absolute velocity, dembond's on the fluctuation about L x;
#   ESyS derives a particle's rotational inertia itself from its mass and radius (not checked
#   here whether it takes a disk's 1/2 m r^2 in 2D, as dembond does, or a sphere's 2/5 m r^2).
import csv
import math
import os
import statistics
import sys
import tempfile
import time

sys.dont_write_bytecode = True  # no __pycache__ left in the checkout
from esys.lsm import (LsmMpi, RotBondPrms, RotFrictionPrms, RotThermalBondPrms, RotThermalFrictionPrms,  # noqa: E402
                      LocalDampingPrms, RotLocalDampingPrms, NRotElasticWallPrms, InteractionScalarFieldSaverPrms)
from esys.lsm.util import Vec3, BoundingBox  # noqa: E402
from esys.lsm.geometry import SimpleSphere, TaggedIdConnection  # noqa: E402

env = lambda name, default: type(default)(os.environ.get(name, default))  # noqa: E731
SAMPLE = os.environ.get("SAMPLE", "")
NW, WARM, STEPS, BINS, BREAK = env("NW", 1), env("WARM", 100), env("STEPS", 1000), env("BINS", 8), env("BREAK", 1.0)
BOND = os.environ.get("BOND", "thermal")
if BOND not in ("thermal", "rot"):
    sys.exit("esys-biaxial.py: BOND is thermal or rot")
THERMAL = BOND == "thermal"
EXCLUDE = env("EXCLUDE", 0)  # 1: no contact force between bonded disks (ESyS's usual set-up; dembond has both)
if not SAMPLE:
    sys.exit("esys-biaxial.py: set SAMPLE to the folder of `dembond bench biaxial-bonded --write-sample`")


def rows(name):
    with open(os.path.join(SAMPLE, name), newline="") as f:
        return list(csv.DictReader(f))


start = time.time()
cell = {k: float(v) for k, v in rows("cell.csv")[0].items()}
if cell["hxy"] != 0.0 or cell["hyx"] != 0.0:
    sys.exit("esys-biaxial.py: the cell is sheared; only a rectangular cell can be boxed by walls")
LX, LY = cell["hxx"], cell["hyy"]
disks = [{k: float(v) for k, v in r.items()} for r in rows("disks.csv")]
for k, d in enumerate(disks):
    assert int(d["id"]) == k, "disks.csv: ids must be 0..N-1 in order"
bonds_all = [{k: float(v) for k, v in r.items()} for r in rows("bonds.csv")]

# the bonds across a periodic edge of the cell join disks a cell apart once the cell is cut
def inside(b):
    a, c = disks[int(b["i"])], disks[int(b["j"])]
    return abs(c["x"] - a["x"]) < 0.5 * LX and abs(c["y"] - a["y"]) < 0.5 * LY


bonds = [b for b in bonds_all if inside(b)]
dropped = len(bonds_all) - len(bonds)

# RotThermalBond scales in 2D what it is given by the pair's radii (per bond, in its constructor):
# springs by 2 r_min / (r_i + r_j), the bending spring by r_min^2 more, the breaking forces by
# r_min and the breaking moment by r_min^3; the values given are divided by the same factors
# (their medians over a group) so that each bond gets about its own. RotBondPrms with
# scaling=False takes them as they are.
for b in bonds:
    ri, rj = disks[int(b["i"])]["radius"], disks[int(b["j"])]["radius"]
    rmin = min(ri, rj) if THERMAL else 1.0
    b["rmin"] = rmin
    b["ratio"] = 2.0 * min(ri, rj) / (ri + rj) if THERMAL else 1.0
    b["bending_scale"] = b["ratio"] * rmin * rmin

# BINS groups of about equal size by the tensile strength; each gets its median springs and strengths
bonds.sort(key=lambda b: b["tension_strength"])
bins = [bonds[q * len(bonds) // BINS:(q + 1) * len(bonds) // BINS] for q in range(BINS)]
bins = [g for g in bins if g]
med = lambda g, key: statistics.median(b[key] for b in g)  # noqa: E731

xmin = min(d["x"] - d["radius"] for d in disks)
xmax = max(d["x"] + d["radius"] for d in disks)
ymin = min(d["y"] - d["radius"] for d in disks)
ymax = max(d["y"] + d["radius"] for d in disks)
cx, cy = 0.5 * (xmin + xmax), 0.5 * (ymin + ymax)
rmax = max(d["radius"] for d in disks)

sim = LsmMpi(numWorkerProcesses=NW, mpiDimList=[NW, 1, 1])
# grid cells of 2.5 r_max (ESyS wants them wider than the largest pair plus the Verlet distance);
# Verlet distance 0.1 r_max, as a fraction of the radius what dembond's skin is by default
sim.initNeighbourSearch(particleType="RotThermalSphere" if THERMAL else "RotSphere", gridSpacing=2.5 * rmax, verletDist=0.1 * rmax)
sim.setNumTimeSteps(WARM + STEPS)
sim.setTimeStepSize(cell["dt"])
sim.force2dComputations(True)
margin = 0.5 * max(xmax - xmin, ymax - ymin)  # room for the walls that move outward
sim.setSpatialDomain(bBox=BoundingBox(Vec3(xmin - margin, ymin - margin, 0), Vec3(xmax + margin, ymax + margin, 0)),
                     circDimList=[False, False, False])
# all particles in one call: one createParticle() per disk makes the set-up quadratic
sim.createParticles([SimpleSphere(centre=Vec3(d["x"], d["y"], 0), radius=d["radius"], id=k, tag=1, mass=d["mass"])
                     for k, d in enumerate(disks)])
for k, d in enumerate(disks):  # the fluctuation plus the mean field of the loading about the centre
    sim.setParticleVelocity(k, Vec3(d["vx"] + cell["Lxx"] * (d["x"] - cx) + cell["Lxy"] * (d["y"] - cy),
                                    d["vy"] + cell["Lyx"] * (d["x"] - cx) + cell["Lyy"] * (d["y"] - cy), 0))
    if d["omega"] != 0.0:
        sim.setParticleAngularVelocity(k, Vec3(0, 0, d["omega"]))

connections = []
for q, g in enumerate(bins):
    connections += [TaggedIdConnection(int(b["i"]), int(b["j"]), q + 1) for b in g]
sim.createConnections(connections)
friction = "friction"
contact = dict(name=friction, normalK=cell["kn"], dynamicMu=cell["friction"], staticMu=cell["friction"], shearK=cell["ks"])
sim.createInteractionGroup(RotThermalFrictionPrms(diffusivity=0.0, **contact) if THERMAL
                           else RotFrictionPrms(scaling=False, **contact))
for q, g in enumerate(bins):
    name = "bonds%d" % (q + 1)
    bond = dict(name=name, normalK=med(g, "kn0") / med(g, "ratio"), shearK=med(g, "ks0") / med(g, "ratio"),
                torsionK=med(g, "kr0") / med(g, "ratio"), bendingK=med(g, "kr0") / med(g, "bending_scale"),
                normalBrkForce=BREAK * med(g, "tension_strength") / med(g, "rmin"),
                shearBrkForce=BREAK * med(g, "shear_strength") / med(g, "rmin"), torsionBrkForce=1e30,
                bendingBrkForce=BREAK * med(g, "moment_strength") / med(g, "rmin") ** 3, tag=q + 1)
    sim.createInteractionGroup(RotThermalBondPrms(diffusivity=0.0, **bond) if THERMAL
                               else RotBondPrms(scaling=False, **bond))
    if EXCLUDE: sim.createExclusion(interactionName1=name, interactionName2=friction)
sim.createInteractionGroup(LocalDampingPrms(name="damping", viscosity=cell["local_damping"]))
sim.createInteractionGroup(RotLocalDampingPrms(name="spin_damping", viscosity=cell["local_damping"]))

# the box: frictionless walls touching the outermost disks, moved at the cell's strain rates
walls = {"left": (Vec3(xmin, 0, 0), Vec3(1, 0, 0), Vec3(-cell["Lxx"] * (cx - xmin), 0, 0)),
         "right": (Vec3(xmax, 0, 0), Vec3(-1, 0, 0), Vec3(cell["Lxx"] * (xmax - cx), 0, 0)),
         "bottom": (Vec3(0, ymin, 0), Vec3(0, 1, 0), Vec3(0, -cell["Lyy"] * (cy - ymin), 0)),
         "top": (Vec3(0, ymax, 0), Vec3(0, -1, 0), Vec3(0, cell["Lyy"] * (ymax - cy), 0))}
for name, (posn, normal, _) in walls.items():
    sim.createWall(name=name, posn=posn, normal=normal)
    sim.createInteractionGroup(NRotElasticWallPrms(name="w_" + name, wallName=name, normalK=cell["kn"]))

# the bonds left, summed over the groups, at the start and the end of the timing (ESyS counts
# them itself; the savers write at those two steps only)
counts = tempfile.mkdtemp(prefix="esys-biaxial-")
for q in range(len(bins)):
    sim.createFieldSaver(InteractionScalarFieldSaverPrms(
        interactionName="bonds%d" % (q + 1), fieldName="count", fileName=os.path.join(counts, "count%d.dat" % (q + 1)),
        fileFormat="SUM", beginTimeStep=WARM, endTimeStep=WARM + STEPS, timeStepIncr=max(STEPS, 1)))
n = sim.getNumParticles()
setup = time.time() - start

dt = cell["dt"]
moves = [(name, Vec3(v[0] * dt, v[1] * dt, 0)) for name, (_, _, v) in walls.items()]


def step():
    for name, d in moves:
        sim.moveWallBy(name, d)
    sim.runTimeStep()


for _ in range(WARM):
    step()
t0 = time.time()
for _ in range(STEPS):
    step()
wall = time.time() - t0


def count_at(line):
    total = 0
    for q in range(len(bins)):
        with open(os.path.join(counts, "count%d.dat" % (q + 1))) as f:
            values = [float(x) for x in f.read().split()]
        total += int(round(values[line])) if len(values) > line else 0
    return total


print("RESULT code=esys-biaxial workers=%d particles=%d bonds=%d steps=%d wall=%.3f s throughput=%.4g particle-steps/s "
      "setup=%.1f s bonds_at_start=%d bonds_broken=%d bonds_dropped_at_edges=%d bond=%s groups=%d break_scale=%g"
      % (NW, n, len(bonds), STEPS, wall, n * STEPS / wall, setup, count_at(0), count_at(0) - count_at(1),
         dropped, BOND, len(bins), BREAK))
sys.stdout.flush()

# after the timing: no blow-up (kinetic energy of the order of the start's, disks still in the
# box and in the plane, no displacement beyond what the loading gives)
mass = [d["mass"] for d in disks]
ke0 = 0.0
for k, d in enumerate(disks):
    vx = d["vx"] + cell["Lxx"] * (d["x"] - cx) + cell["Lxy"] * (d["y"] - cy)
    vy = d["vy"] + cell["Lyx"] * (d["x"] - cx) + cell["Lyy"] * (d["y"] - cy)
    ke0 += 0.5 * mass[k] * (vx * vx + vy * vy)
ke = dmax = zmax = 0.0
finite = True
for p in sim.getParticleList():
    v, x = (p.getLinearVelocity() if THERMAL else p.getVelocity()), p.getPosn()
    ke += 0.5 * p.getMass() * (v[0] ** 2 + v[1] ** 2)
    d = disks[p.getId()]
    dmax = max(dmax, math.hypot(x[0] - d["x"], x[1] - d["y"]))
    zmax = max(zmax, abs(x[2]))
    finite = finite and all(math.isfinite(c) for c in (x[0], x[1], v[0], v[1]))
strain = (WARM + STEPS) * dt * max(abs(cell["Lxx"]), abs(cell["Lyy"]))
print("CHECK ke0=%.4e ke=%.4e max_displacement=%.3e (mean-field bound %.3e) max_z=%.2e finite=%s"
      % (ke0, ke, dmax, strain * max(xmax - xmin, ymax - ymin), zmax, finite))
for q in range(len(bins)):
    os.remove(os.path.join(counts, "count%d.dat" % (q + 1)))
os.rmdir(counts)
sim.exit()
