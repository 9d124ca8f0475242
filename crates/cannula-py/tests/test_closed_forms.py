"""Closed forms through the Python API (docs/python.md, "The model"): one circular tube and
coplanar pairs, whose shapes are circular arcs joined end to end."""

import math

import numpy as np
import pytest

import cannula

POS_TOL = 1e-11  # m, along the dense solution (as the library's own closed-form tests)
ROT_TOL = 1e-10


def rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def planar_chain(theta, pieces, s):
    """Position and frame at arc length s of arcs (length, κ) bending in the plane of
    R(0) = Rz(θ): R(s) = Rz(θ) Rx(φ(s)), p' = R e3, φ = ∫ κ."""
    p = np.zeros(3)
    phi = 0.0
    left = s
    for length, kappa in pieces:
        h = min(left, length)
        if h <= 0.0:
            break
        # ∫ Rx(φ + κ t) e3 dt over [0, h] = (0, −∫ sin, ∫ cos)
        w = (math.cos(phi) - math.cos(phi + kappa * h)) / kappa
        z = (math.sin(phi + kappa * h) - math.sin(phi)) / kappa
        p += rz(theta) @ np.array([0.0, -w, z])
        phi += kappa * h
        left -= h
    return p, rz(theta) @ rx(phi)


@pytest.mark.parametrize("theta", [0.0, 0.7, math.pi / 2, -2.5, math.pi, 7.0])
@pytest.mark.parametrize("kappa,length", [(12.0, 0.1), (4.0, 0.25), (30.0, 0.05)])
def test_single_arc_sign_check(theta, kappa, length):
    robot = cannula.Robot([cannula.Tube(length=0.3, curvature=kappa, bending_stiffness=1.0,
                                        torsional_stiffness=0.77)])
    sol = robot.solve([length], rotation=[theta])
    k, L = kappa, length
    want = np.array([
        (1 - math.cos(k * L)) / k * math.sin(theta),
        -(1 - math.cos(k * L)) / k * math.cos(theta),
        math.sin(k * L) / k,
    ])
    assert np.max(np.abs(sol.tip_position - want)) < 1e-13
    assert np.max(np.abs(sol.tip_rotation - rz(theta) @ rx(k * L))) < ROT_TOL
    assert sol.length == L
    # The dense solution everywhere, and the frames.
    s = np.linspace(0.0, L, 41)
    for si, p, r in zip(s, sol.positions(s), sol.frames(s)):
        pw, rw = planar_chain(theta, [(L, k)], si)
        assert np.max(np.abs(p - pw)) < POS_TOL
        assert np.max(np.abs(r - rw)) < ROT_TOL
    # One tube does not twist.
    assert abs(sol.base_twist[0]) < 1e-12


def test_single_arc_actuator_rotation_is_base_rotation():
    """One circular tube carries no torsional moment, so ψ(0) = α."""
    robot = cannula.Robot([cannula.Tube(length=0.3, curvature=12.0, bending_stiffness=1.0,
                                        torsional_stiffness=0.77)])
    a = robot.solve([0.1], actuator_rotation=[0.9])
    b = robot.solve([0.1], rotation=[0.9])
    assert np.max(np.abs(a.tip_position - b.tip_position)) < 1e-13


@pytest.mark.parametrize("delta", [0.0, math.pi])
@pytest.mark.parametrize("e1,e2", [(0.08, 0.08), (0.10, 0.05), (0.05, 0.09)])
def test_coplanar_pair(delta, e1, e2):
    """Curvatures in one plane (Δ = 0 or π): nothing twists; where both tubes are present the
    curvature is (EI₁κ₁ + EI₂κ₂ cos Δ)/(EI₁ + EI₂) (eq. 9), beyond it the longer tube's own
    (tube 2's seen in tube 1's plane: κ₂ cos Δ)."""
    k1, k2, ei1, ei2 = 12.0, 8.0, 1.0, 2.0
    robot = cannula.Robot([
        cannula.Tube(length=0.3, curvature=k1, bending_stiffness=ei1, torsional_stiffness=0.7),
        cannula.Tube(length=0.3, curvature=k2, bending_stiffness=ei2, torsional_stiffness=1.9),
    ])
    theta = 0.3
    sol = robot.solve([e1, e2], rotation=[theta, theta + delta])
    both = (ei1 * k1 + ei2 * k2 * math.cos(delta)) / (ei1 + ei2)
    alone = k1 if e1 > e2 else k2 * math.cos(delta)
    pieces = [(min(e1, e2), both), (abs(e1 - e2), alone)]
    L = max(e1, e2)
    assert sol.length == L
    s = np.linspace(0.0, L, 81)
    worst_p = worst_r = 0.0
    for si, p, r in zip(s, sol.positions(s), sol.frames(s)):
        pw, rw = planar_chain(theta, pieces, si)
        worst_p = max(worst_p, np.max(np.abs(p - pw)))
        # Beyond tube 1's end the frame is tube 2's material frame, turned by Δ about z.
        if si > e1:
            rw = rw @ rz(delta)
        worst_r = max(worst_r, np.max(np.abs(r - rw)))
    assert worst_p < POS_TOL
    assert worst_r < ROT_TOL
    pw, _ = planar_chain(theta, pieces, L)
    assert np.max(np.abs(sol.tip_position - pw)) < POS_TOL
    assert np.all(np.abs(sol.base_twist) < 1e-12)


def test_bifurcation_parameter_eq13(paper_pair):
    # λ = L² κ₁κ₂ EI₁EI₂(GJ₁+GJ₂) / (GJ₁GJ₂(EI₁+EI₂)) = 0.01·144·(2/1.3)/((1/1.69)·2)
    gj = 1.0 / 1.3
    want = 0.1**2 * 144.0 * (2 * gj) / (gj * gj * 2.0)
    assert abs(paper_pair.bifurcation_parameter(0.1) - want) < 1e-14
    single = cannula.Robot([paper_pair.tubes[0]])
    assert single.bifurcation_parameter(0.1) is None


def test_absent_tube_has_nan_base_twist(paper_pair):
    sol = paper_pair.solve([0.1, 0.0], rotation=[0.0, 1.0])
    assert math.isnan(sol.base_twist[1]) and not math.isnan(sol.base_twist[0])
    assert math.isnan(sol.tip_angles[1])
    # With only tube 1 present the shape is its arc.
    assert np.max(np.abs(sol.tip_position - planar_chain(0.0, [(0.1, 12.0)], 0.1)[0])) < 1e-13


def test_material_stiffness(paper_pair):
    """EI = E·π(OD⁴−ID⁴)/64, GJ = G·2I with G = E/(2(1+ν)); shear_modulus gives the same."""
    e, nu, od, i_d = 50e9, 0.33, 0.00092, 0.00064
    t = cannula.Tube(length=0.4, curvature=15.0, youngs_modulus=e, poisson_ratio=nu,
                     outer_diameter=od, inner_diameter=i_d)
    i = math.pi * (od**4 - i_d**4) / 64
    assert abs(t.bending_stiffness - e * i) <= 1e-15 * e * i
    assert abs(t.torsional_stiffness - e / (2 * (1 + nu)) * 2 * i) <= 1e-15 * e * i
    g = cannula.Tube(length=0.4, curvature=15.0, youngs_modulus=e, shear_modulus=e / (2 * (1 + nu)),
                     outer_diameter=od, inner_diameter=i_d)
    assert g.torsional_stiffness == t.torsional_stiffness
    assert (t.outer_diameter, t.inner_diameter) == (od, i_d)
