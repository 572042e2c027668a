# YADE CohFrict timing on a peer sample: the same particles that rockdem loads (`sample_N.txt`),
# bonded with cohesive-frictional contacts (normal, shear, rolling and twisting moment) between
# near pairs (YADE bonds by distance, see FACTOR; the number of cohesive bonds it holds is
# printed beside the number `bonds_N.txt` lists), the bottom clamp layer fixed and the top one
# moving down at the strain rate per step of the literal mode, timed over S steps on the intact
# sample.
#
#   yade -j1 -n -x bench/yade/cohfrict_timing.py PARTICLES_FILE BONDS_FILE [STEPS [FACTOR]]
#
# Prints "yade-cohfrict: N particles, B bonds, S steps: W s wall, C s CPU, X M particle-steps/s".
# Debian 12: `apt-get install yade` (2023.02a).
import math
import sys
import time

from yade import O, utils
from yade.wrapper import (CohFrictMat, ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb, InteractionLoop,
                          Ig2_Sphere_Sphere_ScGeom6D, Ip2_CohFrictMat_CohFrictMat_CohFrictPhys,
                          Law2_ScGeom6D_CohFrictPhys_CohesionMoment, NewtonIntegrator)

args = [a for a in sys.argv[1:] if not a.startswith('-')]
if len(args) < 2:
    sys.stderr.write("usage: yade -j1 -n -x cohfrict_timing.py PARTICLES_FILE BONDS_FILE [STEPS [FACTOR]]\n")
    sys.exit(2)
particles_file, bonds_file = args[0], args[1]
steps = int(args[2]) if len(args) > 2 else 200

centres, radii = [], []
with open(particles_file) as f:
    for line in f:
        line = line.strip()
        if not line or line.startswith('#'):
            continue
        _, x, y, z, r = line.split()[:5]
        centres.append((float(x), float(y), float(z)))
        radii.append(float(r))
bonds = []
with open(bonds_file) as f:
    for line in f:
        parts = line.split()
        if len(parts) >= 2:
            bonds.append((int(parts[0]), int(parts[1])))

# Sandstone-like grains and cement in SI units; the time step is YADE's p-wave estimate.
O.materials.append(CohFrictMat(young=1e9, poisson=0.3, density=2600, frictionAngle=math.atan(0.5),
                               normalCohesion=1e7, shearCohesion=1e7, momentRotationLaw=True, etaRoll=0.1,
                               etaTwist=0.1, isCohesive=True, label='rock'))
ids = [O.bodies.append(utils.sphere(c, r, material='rock')) for c, r in zip(centres, radii)]

z_lo = min(c[2] - r for c, r in zip(centres, radii))
z_hi = max(c[2] + r for c, r in zip(centres, radii))
r_min = min(radii)
clamp = 15 * r_min
height = z_hi - z_lo
for b, c, r in zip(ids, centres, radii):
    if c[2] - r < z_lo + clamp:
        O.bodies[b].state.blockedDOFs = 'xyzXYZ'
    elif c[2] + r > z_hi - clamp:
        O.bodies[b].state.blockedDOFs = 'xyzXYZ'
        O.bodies[b].state.vel = (0, 0, 0)

# YADE's own cohesive workflow: in the first step every pair closer than FACTOR (r_i + r_j)
# becomes a cohesive bond (setCohesionNow), then detection returns to touching spheres. FACTOR
# (default 1.08, the largest listed bond's d/(r_i + r_j) on the N = 2000 sample) is chosen so
# that YADE holds about as many bonds as the bonds file lists; the count is printed.
factor = float(args[3]) if len(args) > 3 else 1.08
bo1 = Bo1_Sphere_Aabb(aabbEnlargeFactor=factor)
ig2 = Ig2_Sphere_Sphere_ScGeom6D(interactionDetectionFactor=factor)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([bo1]),
    InteractionLoop([ig2],
                    [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=True, setCohesionOnNewContacts=False)],
                    [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(useIncrementalForm=True,
                                                               always_use_moment_law=True)]),
    NewtonIntegrator(damping=0.0),
]
O.dt = 0.3 * utils.PWaveTimeStep()
O.step()
bo1.aabbEnlargeFactor = 1.0
ig2.interactionDetectionFactor = 1.0
# Literal-mode platen speed: 1.8e-7 strain per step.
speed = 1.8e-7 * height / O.dt
for b, c, r in zip(ids, centres, radii):
    if c[2] + r > z_hi - clamp:
        O.bodies[b].state.vel = (0, 0, -speed)
O.run(20, True)  # warm-up

w0, c0 = time.time(), time.process_time()
O.run(steps, True)
wall, cpu = time.time() - w0, time.process_time() - c0
n = len(ids)
cohesive = sum(1 for i in O.interactions if i.isReal and i.phys.cohesionBroken is False)
print("yade-cohfrict: %d particles, %d bonds (%d cohesive now), %d steps: %.3f s wall, %.3f s CPU, "
      "%.3f M particle-steps/s wall, %.3f M per CPU-second" % (n, len(bonds), cohesive, steps, wall, cpu,
                                                               n * steps / wall / 1e6, n * steps / cpu / 1e6))
sys.stdout.flush()
