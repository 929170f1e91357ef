# PROVENANCE: verbatim copy of ../shared/bench/liggghts-pile/gen_pack.py (the project's shared benchmark inputs), copied 2026-12-13; everything after this first line is byte-identical to the original, sha256 90698e576f87d496b3aed43bd83e4c5782b05b67cac8261a17c8c6334385f34d. Do not edit; add variants as new files.
"""Generate the S1 initial configuration: N spheres, radii uniform in [20,56] mm,
on a non-overlapping cubic lattice (spacing 115 mm, 13x13 per layer) inside a
1.5 m x 1.5 m box.  Writes pack_N.txt (x y z r) and pack_N.data (LIGGGHTS
read_data, atom_style granular: id type diameter density x y z).
Usage: python3 gen_pack.py N [seed]"""
import sys, os, random, math
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from params import RMIN, RMAX, RHO

N = int(sys.argv[1]); seed = int(sys.argv[2]) if len(sys.argv) > 2 else 12345
rng = random.Random(seed)
L, a, nx = 1.5, 0.115, 13
x0 = (L - (nx - 1) * a) / 2.0
pts = []
k = 0
while len(pts) < N:
    iz, rem = divmod(k, nx * nx); iy, ix = divmod(rem, nx); k += 1
    r = rng.uniform(RMIN, RMAX)
    jit = 0.5 * (a - 2 * RMAX)          # small lateral jitter, still overlap-free
    x = x0 + ix * a + rng.uniform(-jit, jit)
    y = x0 + iy * a + rng.uniform(-jit, jit)
    z = 0.06 + iz * a
    pts.append((x, y, z, r))
zmax = max(p[2] for p in pts) + RMAX
here = os.path.dirname(os.path.abspath(__file__))
with open(os.path.join(here, "pack_%d.txt" % N), "w") as f:
    for p in pts: f.write("%.9f %.9f %.9f %.9f\n" % p)
with open(os.path.join(here, "pack_%d.data" % N), "w") as f:
    f.write("S1 pile N=%d seed=%d\n\n%d atoms\n1 atom types\n\n" % (N, seed, N))
    f.write("0.0 %.6f xlo xhi\n0.0 %.6f ylo yhi\n0.0 %.6f zlo zhi\n\nAtoms\n\n" % (L, L, zmax + 1.0))
    for i, (x, y, z, r) in enumerate(pts):
        f.write("%d 1 %.9f %.3f %.9f %.9f %.9f\n" % (i + 1, 2 * r, RHO, x, y, z))
print("N=%d  top z=%.3f m  fall time ~%.2f s" % (N, zmax, math.sqrt(2 * zmax / 9.81)))
