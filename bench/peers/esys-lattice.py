# The bonded lattice (lattice.py) in ESyS-Particle 2.3 (Debian's `esys-particle`), 2D.
#   cd bench/peers && STEPS=2000 NW=1 mpirun --allow-run-as-root -x NW -x STEPS -np 2 esysparticle esys-lattice.py
# ESyS runs one master rank plus NW workers (-np NW+1). Environment: NX, NY (200), WARM (200),
# STEPS (2000), NW (1). Prints "RESULT ... throughput=X particle-steps/s" (bench/vs-peers reads
# it), then a check of the kinetic energy and the largest displacement.
#
# The bonds are ESyS's rotational bonds, unbreakable: normal kn and shear ks as the other codes,
# plus bending and torsion springs of 100 (ESyS has no way to leave them out). Unbonded pairs get
# frictional contacts (kn, ks, mu 0.5), and bonded pairs are excluded from them, so ESyS does
# less contact work than dembond (whose bonded disks also touch) and more bond work.
import math
import os
import sys
import time

sys.dont_write_bytecode = True  # no __pycache__ left in the checkout
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from lattice import lattice, RADIUS, DENSITY, KN, KS, DT, ROW  # noqa: E402
from esys.lsm import LsmMpi, RotBondPrms, RotFrictionPrms  # noqa: E402
from esys.lsm.util import Vec3, BoundingBox  # noqa: E402
from esys.lsm.geometry import SimpleSphere, TaggedIdConnection  # noqa: E402

env = lambda name, default: int(os.environ.get(name, default))  # noqa: E731
NX, NY, NW = env("NX", 200), env("NY", 200), env("NW", 1)
WARM, STEPS = env("WARM", 200), env("STEPS", 2000)

start = time.time()
sim = LsmMpi(numWorkerProcesses=NW, mpiDimList=[NW, 1, 1])
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=2.5, verletDist=0.2)
sim.setNumTimeSteps(WARM + STEPS)
sim.setTimeStepSize(DT)
sim.force2dComputations(True)
# free boundaries: a domain a few spacings larger than the lattice, nothing periodic
sim.setSpatialDomain(bBox=BoundingBox(Vec3(-3, -3, 0), Vec3(NX + 3, NY * ROW + 3, 0)),
                     circDimList=[False, False, False])

positions, velocities, bonds = lattice(NX, NY)
mass = DENSITY * math.pi * RADIUS ** 2  # a disk's mass, not a sphere's
# all particles in one call: one createParticle() per disk makes the set-up quadratic
sim.createParticles([SimpleSphere(centre=Vec3(x, y, 0), radius=RADIUS, id=k, tag=1, mass=mass)
                     for k, (x, y) in enumerate(positions)])
for k, (vx, vy) in enumerate(velocities):
    sim.setParticleVelocity(k, Vec3(vx, vy, 0))
sim.createConnections([TaggedIdConnection(a, b, 1) for a, b in bonds])
never = 1e20  # breaking forces: the bonds never break
sim.createInteractionGroup(RotBondPrms(
    name="bonds", normalK=KN, shearK=KS, torsionK=100.0, bendingK=100.0,
    normalBrkForce=never, shearBrkForce=never, torsionBrkForce=never, bendingBrkForce=never,
    tag=1, scaling=False))
sim.createInteractionGroup(RotFrictionPrms(
    name="friction", normalK=KN, dynamicMu=0.5, staticMu=0.6, shearK=KS, scaling=False))
sim.createExclusion(interactionName1="bonds", interactionName2="friction")
n = sim.getNumParticles()
setup = time.time() - start

for _ in range(WARM):
    sim.runTimeStep()
t0 = time.time()
for _ in range(STEPS):
    sim.runTimeStep()
wall = time.time() - t0
print("RESULT code=esys workers=%d particles=%d bonds=%d steps=%d wall=%.3f s throughput=%.4g particle-steps/s setup=%.1f s"
      % (NW, n, len(bonds), STEPS, wall, n * STEPS / wall, setup))
sys.stdout.flush()

# after the timing: the lattice must still be a lattice (no blow-up, no motion out of the plane)
ke0 = sum(0.5 * mass * (vx * vx + vy * vy) for vx, vy in velocities)
ke = dmax = zmax = 0.0
for p in sim.getParticleList():
    v, x = p.getVelocity(), p.getPosn()
    ke += 0.5 * p.getMass() * (v[0] ** 2 + v[1] ** 2)
    x0 = positions[p.getId()]
    dmax = max(dmax, math.hypot(x[0] - x0[0], x[1] - x0[1]))
    zmax = max(zmax, abs(x[2]))
print("CHECK ke0=%.4e ke=%.4e max_displacement=%.3e max_z=%.2e" % (ke0, ke, dmax, zmax))
sim.exit()
