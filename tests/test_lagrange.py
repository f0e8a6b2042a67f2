"""The generic Lagrange engine on textbook systems, against their closed-form equations."""

import pytest
import sympy as sp
from pipsym.derive.lagrange import lagrange, solve_linear_blocks

t = sp.Symbol("t", real=True)


def _zero(expr) -> bool:
    return sp.simplify(sp.expand(expr)) == 0


def test_pendulum():
    """m l^2 th'' + m g l sin th = 0 (nonlinear: the sine's remainder goes into Q)."""
    th, dth, ddth = sp.symbols("theta dtheta ddtheta", real=True)
    m, g, l = sp.symbols("m g l", positive=True)
    sys_ = lagrange([th], [dth], [ddth], t, T=m * l**2 * dth**2 / 2, U=-m * g * l * sp.cos(th))
    assert _zero(sys_.M[0, 0] - m * l**2)
    assert _zero(sys_.K[0, 0] - m * g * l)  # linear stiffness at theta = 0
    assert _zero(sys_.residual()[0] - (m * l**2 * ddth + m * g * l * sp.sin(th)))


def test_two_mass_spring_chain():
    """wall -k1- m1 -k2- m2, dampers c1 (to wall) and c2 (between), a force F on m2."""
    x1, x2, v1, v2, a1, a2 = sp.symbols("x1 x2 v1 v2 a1 a2", real=True)
    m1, m2, k1, k2, c1, c2, F = sp.symbols("m1 m2 k1 k2 c1 c2 F", positive=True)
    sys_ = lagrange(
        [x1, x2], [v1, v2], [a1, a2], t,
        T=(m1 * v1**2 + m2 * v2**2) / 2,
        U=(k1 * x1**2 + k2 * (x2 - x1) ** 2) / 2,
        D=(c1 * v1**2 + c2 * (v2 - v1) ** 2) / 2,
        forces=[0, F],
    )
    assert sys_.M == sp.diag(m1, m2)
    assert sys_.K == sp.Matrix([[k1 + k2, -k2], [-k2, k2]])
    assert sys_.C == sp.Matrix([[c1 + c2, -c2], [-c2, c2]])
    assert sys_.Q == sp.Matrix([0, F])


def test_jeffcott_rotor_with_eccentric_mass():
    """Jeffcott rotor: disc centre (x, y), rotation phi, unbalance m e.

    Closed form: m x'' - m e (phi'' sin phi + phi'^2 cos phi) + c x' + k x = 0,
    m y'' + m e (phi'' cos phi - phi'^2 sin phi) + c y' + k y = 0,
    (J + m e^2) phi'' - m e (x'' sin phi - y'' cos phi) = torque.
    """
    x, y, ph, vx, vy, w, ax, ay, al = sp.symbols("x y phi vx vy w ax ay al", real=True)
    m, e, J, k, c, Tq = sp.symbols("m e J k c T_q", positive=True)
    T = (m * ((vx - e * w * sp.sin(ph)) ** 2 + (vy + e * w * sp.cos(ph)) ** 2) + J * w**2) / 2
    sys_ = lagrange([x, y, ph], [vx, vy, w], [ax, ay, al], t, T=T,
                    U=k * (x**2 + y**2) / 2, D=c * (vx**2 + vy**2) / 2, forces=[0, 0, Tq])
    r = sys_.residual()
    assert _zero(r[0] - (m * ax - m * e * (al * sp.sin(ph) + w**2 * sp.cos(ph)) + c * vx + k * x))
    assert _zero(r[1] - (m * ay + m * e * (al * sp.cos(ph) - w**2 * sp.sin(ph)) + c * vy + k * y))
    assert _zero(r[2] - ((J + m * e**2) * al - m * e * (ax * sp.sin(ph) - ay * sp.cos(ph)) - Tq))
    # The centrifugal terms are the velocity-dependent part of Q.
    assert _zero(sys_.Q[0] - m * e * w**2 * sp.cos(ph))
    assert _zero(sys_.Q[1] - m * e * w**2 * sp.sin(ph))
    # The blockwise solve agrees with a general inverse, and its determinant has no trig left.
    acc = sys_.accelerations()
    qv, wv = sp.Matrix([x, y, ph]), sp.Matrix([vx, vy, w])
    general = sys_.M.inv() * (sys_.Q - sys_.C * wv - sys_.K * qv)
    for a, b in zip(acc, general, strict=True):
        assert _zero(sp.trigsimp(a - b))


def test_block_solve_splits_decoupled_blocks():
    a, b, c, d = sp.symbols("a b c d", positive=True)
    M = sp.Matrix([[a, 0, 0], [0, b, c], [0, c, d]])
    rhs = sp.Matrix(sp.symbols("r0:3"))
    sol = solve_linear_blocks(M, rhs)
    assert _zero(sol[0] - rhs[0] / a)
    assert all(_zero(e) for e in (M * sol - rhs))


def test_bad_input_is_named():
    q, v, a = sp.symbols("q v a")
    with pytest.raises(ValueError, match="same length"):
        lagrange([q], [v, a], [a], t, T=v**2)
    with pytest.raises(ValueError, match="distinct"):
        lagrange([q], [q], [a], t, T=q**2)
    with pytest.raises(ValueError, match="generalized forces"):
        lagrange([q], [v], [a], t, T=v**2, forces=[1, 2])
    with pytest.raises(ValueError, match="accelerations"):
        lagrange([q], [v], [a], t, T=v * a)
