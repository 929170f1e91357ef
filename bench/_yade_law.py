"""The Yade side's materials and contact law, shared by the Yade benchmark scripts.

Plain Python (no Yade import at module level), so both ``yade_repose.py`` and
``yade_clump_pile.py`` — and tests under ``python3`` — can import it.  Table 1
materials and the paper's calibrated interactions; Yade's
``Ip2_FrictMat_FrictMat_MindlinPhys`` + ``Law2_ScGeom_MindlinPhys_Mindlin``
(Hertz normal, Mindlin no-slip tangential, Coulomb, moment law) and what it
cannot match of EDEM's (``DEVIATIONS``).
"""

from __future__ import annotations

import math

# Table 1 and the paper's calibrated interactions (section 3; beet–beet 3.4.5).
BEET = dict(G=3.0e6, nu=0.4, rho=1100.0)
STEEL = dict(G=7.7e10, nu=0.3, rho=7850.0)
BEET_BEET = dict(e=0.534, mu_s=0.728, mu_r=0.080)
BEET_STEEL = dict(e=0.508, mu_s=0.757, mu_r=0.099)
GRAVITY = 9.81
R_MIN_FOR_DT = 0.020   # [m] smallest element radius of the paper's clump

DEVIATIONS = [
    "rolling: Yade's Mindlin moment law is an elastic-plastic spring (kr = krot, cap eta*Rmean*|Fn|), "
    "not EDEM type A constant torque; krot is one constant for every contact (set from a representative "
    "contact, see krot_N_m_per_rad)",
    "rolling: eta is a single scalar for all pairs, so beet-steel uses the beet-beet mu_r = 0.08 instead of 0.099",
    "walls: Yade's Ip2 uses R* = r/2 for a sphere-facet/wall contact (the sphere's radius for both partners), "
    "not R* = r as for a plane; the wall contact is ~29 % softer than in EDEM",
    "damping: restitution -> damping ratio by Thornton et al. (2013) with the total normal force clipped at "
    "zero; m* is formed from the member spheres' own masses (Yade keeps them on clump members), not the clumps'",
]


def rayleigh_time(radius: float, rho: float, G: float, nu: float) -> float:
    """T_R = π R sqrt(ρ/G) / (0.1631 ν + 0.8766) [s] (EDEM's Rayleigh time)."""
    return math.pi * radius * math.sqrt(rho / G) / (0.1631 * nu + 0.8766)


def time_step() -> float:
    """20 % of the Rayleigh time of the 20 mm beet sphere [s] (2.55487e-4 s)."""
    return 0.2 * rayleigh_time(R_MIN_FOR_DT, BEET["rho"], BEET["G"], BEET["nu"])


def representative_krot(mu_r: float, radius: float, load: float) -> float:
    """Rolling stiffness kr = 2.25·kn·μr²·R*² (Ai et al. 2011; LIGGGHTS epsd) [N·m/rad].

    Evaluated for two element spheres of ``radius`` [m] (R* = radius/2) pressed by
    ``load`` [N]: Hertz δ = (F / (4/3·E*·√R*))^{2/3}, tangent kn = 2·E*·√(R*·δ).
    """
    E = 2 * BEET["G"] * (1 + BEET["nu"])
    e_star = E / (2 * (1 - BEET["nu"] ** 2))
    r_star = radius / 2
    delta = (load / (4.0 / 3.0 * e_star * math.sqrt(r_star))) ** (2.0 / 3.0)
    kn = 2 * e_star * math.sqrt(r_star * delta)
    return 2.25 * kn * mu_r ** 2 * r_star ** 2


def materials(O, FrictMat):
    """Append the beet and steel FrictMat to ``O.materials``; returns their ids."""
    E = lambda m: 2 * m["G"] * (1 + m["nu"])  # noqa: E731
    beet = O.materials.append(FrictMat(young=E(BEET), poisson=BEET["nu"], density=BEET["rho"],
                                       frictionAngle=math.atan(BEET_BEET["mu_s"]), label="beet"))
    steel = O.materials.append(FrictMat(young=E(STEEL), poisson=STEEL["nu"], density=STEEL["rho"],
                                        frictionAngle=math.atan(BEET_STEEL["mu_s"]), label="steel"))
    return beet, steel


def interaction_loop(w, beet, steel, krot):
    """The InteractionLoop (``w`` = yade.wrapper): sphere–sphere, facet–sphere and
    wall–sphere geometry, Mindlin physics with per-pair e and μs, moment law on."""
    pair = lambda bb, bs: w.MatchMaker(matches=((beet, beet, bb), (beet, steel, bs), (steel, steel, bs)))  # noqa: E731
    return w.InteractionLoop(
        [w.Ig2_Sphere_Sphere_ScGeom(), w.Ig2_Facet_Sphere_ScGeom(), w.Ig2_Wall_Sphere_ScGeom()],
        [w.Ip2_FrictMat_FrictMat_MindlinPhys(
            en=pair(BEET_BEET["e"], BEET_STEEL["e"]),
            frictAngle=pair(math.atan(BEET_BEET["mu_s"]), math.atan(BEET_STEEL["mu_s"])),
            eta=BEET_BEET["mu_r"], krot=krot, ktwist=0.0)],
        [w.Law2_ScGeom_MindlinPhys_Mindlin(includeMoment=True)])
