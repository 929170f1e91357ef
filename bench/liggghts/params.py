# PROVENANCE: verbatim copy of ../shared/bench/liggghts-pile/params.py (the project's shared benchmark inputs), copied 2026-12-13; everything after this first line is byte-identical to the original, sha256 0f5b9efc15ef374354497f5914cbf711d7a0f13912a5dce282aff39a115aa053. Do not edit; add variants as new files.
"""Shared material / numerical parameters for the anchor scenarios (S1-S3)."""
import math
G = 3.0e6          # shear modulus [Pa]
NU = 0.4           # Poisson ratio
E = 2.0 * G * (1.0 + NU)   # Young's modulus = 8.4e6 Pa
RHO = 1100.0       # density [kg/m3]
E_REST = 0.534     # restitution (beet-beet)
MU_S = 0.728       # sliding friction
MU_R = 0.08        # rolling friction (constant-torque / cdt style)
RMIN, RMAX = 0.020, 0.056
GRAV = 9.81

def rayleigh_time(R, rho=RHO, G=G, nu=NU):
    return math.pi * R * math.sqrt(rho / G) / (0.1631 * nu + 0.8766)

DT = 0.2 * rayleigh_time(RMIN)   # 20 % of Rayleigh time of the smallest sphere

# S3 drop test
S3_R = 0.04164
S3_H0 = 0.450                    # drop height of the sphere bottom [m]
S3_E_REST = 0.508
S3_MU = 0.757
STEEL_G, STEEL_NU, STEEL_RHO = 7.7e10, 0.3, 7850.0
STEEL_E = 2.0 * STEEL_G * (1.0 + STEEL_NU)

if __name__ == "__main__":
    print("E = %.4g Pa" % E)
    print("T_R(Rmin) = %.6g s, dt = %.6g s" % (rayleigh_time(RMIN), DT))
    print("steel E = %.4g Pa" % STEEL_E)
