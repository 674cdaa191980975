"""The coefficients of a parameter set, derived from its geometry in this one place (docs/model.md).

Rigid-body mass and inertia (CC a solid ellipsoid, each HD a solid cylinder), added mass (CC a
prolate spheroid after Imlay 1961; each HD by strip theory), quadratic drag derivatives (paper
eqs. 8-15 with corrections 1 and 2 of docs/model.md) and actuator limits. Hydrodynamic derivatives
follow Fossen's sign convention: all <= 0. The comments name the sections of docs/model.md.
A parameter set's `coefficients` (calibrated values, by name) replace the derived ones here, and
nowhere else: every model built from the set sees them.
"""

from __future__ import annotations

import dataclasses
import math

from maarco_sim.model.coefficients import ADDED_MASS, QUADRATIC_DRAG, BodyHydrodynamics, Coefficients
from maarco_sim.model.params import VehicleParams


def body_heights(p: VehicleParams) -> tuple[float, float]:
    """(console, drives): the heights [m] in base_link of the console's centre and the drive axes.
    The hull's volume centroid stays at z_b (the centre of buoyancy, z_b above the CM at the
    origin) wherever drive_mount_z puts the drives: they sit drive_mount_z from the console's
    centre, and both move so that the volumes balance. With drive_mount_z = 0 both are at z_b."""
    drives_volume = 2.0 * math.pi * p.r_hd**2 * p.l_hd
    hull_volume = 4.0 / 3.0 * math.pi * p.a_cc * p.b_cc**2 + drives_volume
    console = p.z_b - p.drive_mount_z * drives_volume / hull_volume
    return console, console + p.drive_mount_z


def body_hydrodynamics(p: VehicleParams) -> tuple[BodyHydrodynamics, BodyHydrodynamics]:
    """(console, one drive): each body's share of the added mass and drag (docs/model.md). Where
    `p.coefficients` replaces a total, both shares scale to it (all on the console where the
    geometry gives none)."""
    console, drive = _geometric_body_hydrodynamics(p)
    if not p.coefficients:
        return console, drive
    shares = []
    for names, c_terms, d_terms in (
        (ADDED_MASS, console.added_mass, drive.added_mass),
        (QUADRATIC_DRAG, console.quadratic_drag, drive.quadratic_drag),
    ):
        c_new, d_new = list(c_terms), list(d_terms)
        for i, name in enumerate(names):
            if name in p.coefficients:
                total = c_terms[i] + 2.0 * d_terms[i]
                wanted = p.coefficients[name]
                if total == 0.0:
                    c_new[i], d_new[i] = wanted, 0.0
                else:
                    c_new[i], d_new[i] = c_terms[i] * wanted / total, d_terms[i] * wanted / total
        shares.append((tuple(c_new), tuple(d_new)))
    (c_added, d_added), (c_drag, d_drag) = shares
    return BodyHydrodynamics(c_added, c_drag), BodyHydrodynamics(d_added, d_drag)  # type: ignore[arg-type]


def _geometric_body_hydrodynamics(p: VehicleParams) -> tuple[BodyHydrodynamics, BodyHydrodynamics]:
    """(console, one drive) from the geometry alone: the terms `derive` sums."""
    rho = p.rho
    a, b = p.a_cc, p.b_cc
    r, l, d = p.r_hd, p.l_hd, p.d_hd

    # "Added mass" (M_A of paper eq. 6): the CC, a prolate spheroid (Fossen 2011 ch. 6, after Imlay 1961).
    e = math.sqrt(1.0 - (b / a) ** 2)
    m_f = rho * 4.0 / 3.0 * math.pi * a * b**2
    log_term = math.log((1.0 + e) / (1.0 - e))
    alpha0 = 2.0 * (1.0 - e**2) / e**3 * (0.5 * log_term - e)
    beta0 = 1.0 / e**2 - (1.0 - e**2) / (2.0 * e**3) * log_term
    X_udot_cc = -alpha0 / (2.0 - alpha0) * m_f
    Y_vdot_cc = -beta0 / (2.0 - beta0) * m_f
    M_qdot_cc = (
        -0.2 * (b**2 - a**2) ** 2 * (alpha0 - beta0) / (2.0 * (b**2 - a**2) + (b**2 + a**2) * (beta0 - alpha0)) * m_f
    )

    # Added mass of each HD by strip theory: 2-D added mass of a circle, rho pi r^2 per length.
    hd_line_mass = rho * math.pi * r**2  # [kg/m]
    Y_vdot_hd = -hd_line_mass * l
    M_qdot_hd = -hd_line_mass * l**3 / 12.0
    K_pdot_hd = -hd_line_mass * l * d**2  # rolling sweeps each HD sideways at d p

    # "Quadratic drag": X_u|u| from eqs. 9-10 at alpha = 0 (correction 1), Y_v|v| = Z_w|w| from
    # eqs. 8, 10 at alpha = 90 deg plus eq. 12 for each HD, K_p|p| from the HDs sweeping at d p.
    area_frontal_cc = math.pi * b**2
    area_planform_cc = math.pi * a * b
    area_planform_hd = 2.0 * r * l
    hd_cross_flow = 0.5 * rho * p.c_d_hd  # [kg/m^3]
    X_uu_cc = -0.5 * rho * area_frontal_cc * p.c_ao
    Y_vv_cc = -0.5 * rho * area_planform_cc * p.c_dn
    Y_vv_hd = -(hd_cross_flow * area_planform_hd)
    # M_q|q| = N_r|r|: eq. 13 with v_norm = c q (eq. 14) over strips of full local width w (eq. 15,
    # correction 2): the integrals of w(c) |c|^3 dc over each body's length.
    strip_cc = 2.0 * b * 4.0 * a**4 / 15.0
    strip_hd = 2.0 * r * 2.0 * (l / 2.0) ** 4 / 4.0
    M_qq_cc = -0.5 * rho * p.c_dn * strip_cc
    M_qq_hd = -(hd_cross_flow * strip_hd)
    K_pp_hd = -(hd_cross_flow * area_planform_hd * d**3)
    console = BodyHydrodynamics(
        (X_udot_cc, Y_vdot_cc, Y_vdot_cc, 0.0, M_qdot_cc, M_qdot_cc), (X_uu_cc, Y_vv_cc, Y_vv_cc, 0.0, M_qq_cc, M_qq_cc)
    )
    drive = BodyHydrodynamics(
        (0.0, Y_vdot_hd, Y_vdot_hd, K_pdot_hd, M_qdot_hd, M_qdot_hd), (0.0, Y_vv_hd, Y_vv_hd, K_pp_hd, M_qq_hd, M_qq_hd)
    )
    return console, drive


def derive(p: VehicleParams) -> Coefficients:
    """All coefficients of the parameter set `p`: derived from its geometry, then those named in
    `p.coefficients` replaced (the weight follows an overridden m_T unless it is given too)."""
    geometric = _derive_geometric(p)
    if not p.coefficients:
        return geometric
    changes = dict(p.coefficients)
    if "m_T" in changes and "weight" not in changes:
        changes["weight"] = changes["m_T"] * p.g
    return dataclasses.replace(geometric, **changes)


def _derive_geometric(p: VehicleParams) -> Coefficients:
    """The coefficients from the geometry alone (docs/model.md)."""
    rho = p.rho
    a, b = p.a_cc, p.b_cc
    r, l, d = p.r_hd, p.l_hd, p.d_hd

    # "Geometry and mass": M_RB of paper eq. 3. CC a uniform solid ellipsoid, HDs uniform solid
    # cylinders along body x, moved to the CM by parallel axes.
    m_T = p.m_cc + 2.0 * p.m_hd
    I_xx = p.m_cc * 2.0 * b**2 / 5.0 + 2.0 * (p.m_hd * r**2 / 2.0 + p.m_hd * d**2)
    I_yy = p.m_cc * (a**2 + b**2) / 5.0 + 2.0 * p.m_hd * (3.0 * r**2 + l**2) / 12.0
    I_zz = I_yy + 2.0 * p.m_hd * d**2

    console, drive = _geometric_body_hydrodynamics(p)
    added = [cc + 2.0 * hd for cc, hd in zip(console.added_mass, drive.added_mass, strict=True)]
    drag = [cc + 2.0 * hd for cc, hd in zip(console.quadratic_drag, drive.quadratic_drag, strict=True)]

    return Coefficients(
        m_T=m_T,
        I_xx=I_xx,
        I_yy=I_yy,
        I_zz=I_zz,
        X_udot=added[0],
        Y_vdot=added[1],
        Z_wdot=added[2],
        K_pdot=added[3],
        M_qdot=added[4],
        N_rdot=added[5],
        X_uu=drag[0],
        Y_vv=drag[1],
        Z_ww=drag[2],
        K_pp=drag[3],
        M_qq=drag[4],
        N_rr=drag[5],
        weight=m_T * p.g,
        thrust_max=p.thrust_max,
        ballast_max=0.5 * rho * p.g * math.pi * r**2 * l,
    )
