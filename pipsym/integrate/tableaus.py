"""The methods as records: Butcher tableaus (explicit Runge-Kutta, DOP853) and Rosenbrock methods.

A :class:`Method` holds a Butcher tableau (A, b, c), an optional embedded weight vector
``b_hat`` for the error estimate, the orders, and the dense-output coefficients. Adding a
method is one entry in :data:`METHODS`; the driver, the event locator, the observers and the
tangent (variational) integration read everything from the packed tableau
(:meth:`Method.packed`), so nothing else changes. The compiled stage loop that runs them is
:mod:`pipsym.integrate.methods`.

Conventions
-----------
A method has ``s`` stages k_1..k_s (``k_1 = f(t, y)``); the step's end derivative
``k_{s+1} = f(t + h, y_new)`` is always evaluated: it is the next step's ``k_1`` (for an FSAL
method such as Dormand-Prince it *is* the last stage), the end slope of the Hermite dense
output, and, after a located switch, the state's derivative on the old side. The error
estimate ``y_new - y_hat = h sum_j (b_j - b_hat_j) k_j`` runs over the s + 1 derivatives (an
FSAL pair weights k_{s+1}). The step size controller uses the exponent
``1 / (q + 1)`` with ``q = min(order, error_order)``: the order of the *lower-order*
solution of the pair, whose error the estimate measures (Hairer, Norsett & Wanner, Solving
ODEs I, Sec. II.4; for DOPRI5 q = 4, the 0.2 of dopri5.f).

Dense output: ``y(t + theta h) = r0 + theta (r1 + (1 - theta) (r2 + theta (r3 + (1 - theta)
r4)))`` with ``r0 = y``, ``r1 = y_new - y``, ``r2 = h k_1 - r1``, ``r3 = r1 - h k_{s+1} - r2``
and ``r4 = h sum_j d_j k_j``. With the DOPRI5 coefficients d (Hairer's CONTD5) this is its
4th-order continuous extension; with d = 0 it is the cubic Hermite interpolant on
(y, f(y)), (y_new, f(y_new)), 3rd order, which serves every method without its own.

Packed layout (a float64 (s + 4, s + 1) array, what compiled code receives): rows 0..s-1 the
matrix A (row i: a_ij, j < i), row s the weights b, row s + 1 the error weights b - b_hat
(zero without an embedded pair), row s + 2 the nodes c, row s + 3 the dense coefficients d.
Row 0 of A is empty; its last entry T[0, s] tags a built-in method whose stage sums are
unrolled (:data:`UNROLLED`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from fractions import Fraction as F

import numpy as np

from .dop853 import method_fields
from .rosenbrock import DENSE_ROWS

__all__ = ["METHODS", "UNROLLED", "Method", "RosenbrockMethod", "rosenbrock", "step_budget"]


@dataclass(frozen=True)
class Method:
    """An explicit Runge-Kutta method.

    Attributes
    ----------
    name : str
    A : tuple of tuple of float
        The s x s Butcher matrix (strictly lower triangular).
    b : tuple of float
        The s weights of the propagated solution.
    c : tuple of float
        The s nodes.
    order : int
        Order of the propagated solution.
    b_hat : tuple of float or None
        The s + 1 weights of the embedded solution (the last weights k_{s+1} = f(t + h,
        y_new): FSAL), or None for a fixed-step-only method.
    error_order : int or None
        Order of the embedded solution.
    dense : tuple of float or None
        The s + 1 dense-output coefficients d (see the module docstring); None: the cubic
        Hermite interpolant.
    dense_order : int
        Order of the dense output (3 for Hermite).
    fsal : bool
        Whether the last stage equals f(t + h, y_new) (first same as last). Informational:
        the driver evaluates f at the step end for every method and reuses it.
    extra_A, extra_c : tuple
        Extra stages of the dense output (DOP853: 3), evaluated only when the dense output is
        wanted: row q holds a_(q, j) over k_0 .. k_s and then the extra stages before q.
        They select the *extended* packed layout (dop853.py).
    dense_ext : tuple of tuple of float
        With extra stages: the dense rows r4, r5, ... over the s + 1 + e derivatives.
    b_low : tuple of float or None
        With extra stages: the s + 1 weights of a second, lower-order embedded solution,
        combined with the first into one estimate (:func:`pipsym.integrate.dop853.mixed_error`).
    estimate_order : int or None
        q of the controller exponent 1 / (q + 1) when the estimate is not the plain
        difference of the pair (DOP853's combined estimate is O(h^8): 7).
    """

    name: str
    A: tuple[tuple[float, ...], ...]
    b: tuple[float, ...]
    c: tuple[float, ...]
    order: int
    b_hat: tuple[float, ...] | None = None
    error_order: int | None = None
    dense: tuple[float, ...] | None = None
    dense_order: int = 3
    fsal: bool = False
    extra_A: tuple[tuple[float, ...], ...] = ()
    extra_c: tuple[float, ...] = ()
    dense_ext: tuple[tuple[float, ...], ...] = ()
    b_low: tuple[float, ...] | None = None
    estimate_order: int | None = None

    @property
    def stages(self) -> int:
        """Number of stages s (right-hand-side evaluations per step)."""
        return len(self.b)

    @property
    def embedded(self) -> bool:
        """Whether the method has an error estimate (can run with step control)."""
        return self.b_hat is not None

    @property
    def error_exponent(self) -> float:
        """The step controller's exponent 1 / (q + 1), q = the lower order of the pair."""
        if self.b_hat is None:
            return 1.0 / (self.order + 1)
        if self.estimate_order is not None:
            return 1.0 / (self.estimate_order + 1)
        return 1.0 / (min(self.order, self.error_order or self.order) + 1)

    def __hash__(self) -> int:
        """The fields' hash, computed once (hashing the exact Fractions costs ~0.1 ms, and the
        per-method caches look the method up on every run)."""
        h = self.__dict__.get("_hash")
        if h is None:
            h = hash(tuple(getattr(self, f.name) for f in fields(self)))
            object.__setattr__(self, "_hash", h)
        return h

    def packed(self) -> np.ndarray:
        """The tableau in the packed (s + 4, s + 1) layout the compiled code reads: built once
        per method (the exact Fraction differences cost 0.1-0.2 ms, which every run would pay
        again), a fresh copy per call."""
        T = self.__dict__.get("_packed")
        if T is None:
            T = self._pack()
            object.__setattr__(self, "_packed", T)  # a cache, not a field (frozen dataclass)
        return T.copy()

    def _pack(self) -> np.ndarray:
        s = self.stages
        T = np.zeros((s + 4, s + 1))
        for i, row in enumerate(self.A):
            T[i, :len(row)] = [float(a) for a in row]
        T[s, :s] = [float(b) for b in self.b]
        if self.b_hat is not None:
            # exactly (floats convert to Fraction exactly), then rounded once
            b = [*self.b, 0.0]
            T[s + 1] = [float(F(bj) - F(bh)) for bj, bh in zip(b, self.b_hat, strict=True)]
        T[s + 2, :s] = [float(c) for c in self.c]
        # row 0 of A is empty: T[0, s] tags a built-in method's unrolled stage sums
        T[0, s] = next((i for i, m in enumerate(UNROLLED, start=1) if m == self), 0)
        if self.dense is not None:
            T[s + 3] = [float(d) for d in self.dense]
        return np.vstack([T, self._extended_rows(T)]) if self.extra_A else T

    @property
    def dense_rows(self) -> int:
        """Rows of dense-output coefficients the compiled code needs (the driver's rc)."""
        return 4 + len(self.dense_ext) if self.extra_A else 5

    def _extended_rows(self, T: np.ndarray) -> np.ndarray:
        """The rows after the standard ones in the extended layout (dop853.py), and its
        header in row 0 of T."""
        s = self.stages
        e, nd = len(self.extra_A), len(self.dense_ext)
        X = np.zeros((3 + e + nd, s + 1))
        T[0, :3] = 1.0, e, nd
        for q, row in enumerate(self.extra_A):
            X[q, :min(len(row), s + 1)] = row[:s + 1]
            X[e, q] = self.extra_c[q]
            X[e, e + q * (q - 1) // 2:e + q * (q + 1) // 2] = row[s + 1:]
        for r, row in enumerate(self.dense_ext):
            X[e + 1 + r] = row[:s + 1]
            X[e + 1 + nd, r * e:(r + 1) * e] = row[s + 1:]
        b = [*self.b, 0.0]
        X[e + 2 + nd] = [float(F(bj) - F(bl)) for bj, bl in zip(b, self.b_low, strict=True)]
        return X

    def check(self) -> None:
        """Check the tableau's shape and the order-1 conditions (c_i = sum_j a_ij, sum b = 1)."""
        s = self.stages
        if len(self.A) != s or len(self.c) != s:
            raise ValueError(f"method {self.name!r}: A and c must have {s} rows")
        A = np.zeros((s, s))
        for i, row in enumerate(self.A):
            if len(row) > i:
                raise ValueError(f"method {self.name!r}: A row {i} must have at most {i} "
                                 "entries (explicit method)")
            A[i, :len(row)] = [float(a) for a in row]
        if not np.allclose(A.sum(axis=1), [float(c) for c in self.c], atol=1e-14):
            raise ValueError(f"method {self.name!r}: c must equal the row sums of A")
        if not math.isclose(float(sum(self.b)), 1.0, abs_tol=1e-14):
            raise ValueError(f"method {self.name!r}: the weights b must sum to 1")
        for name, v in (("b_hat", self.b_hat), ("dense", self.dense), ("b_low", self.b_low)):
            if v is not None and len(v) != s + 1:
                raise ValueError(f"method {self.name!r}: {name} must have {s + 1} entries")
        e = len(self.extra_A)
        if e and not (e <= 3 and len(self.dense_ext) == e + 1 and len(self.extra_c) == e
                      and self.b_low is not None and self.dense is None
                      and all(len(r) <= s + 1 + q for q, r in enumerate(self.extra_A))
                      and all(len(r) == s + 1 + e for r in self.dense_ext)):
            raise ValueError(f"method {self.name!r}: extra dense stages need 1 .. 3 stages "
                             "(row q over the s + 1 derivatives and the extra stages before "
                             "q), e + 1 dense rows over all of them and b_low")


RK4 = Method(
    name="rk4",
    A=((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0)),
    b=(1 / 6, 1 / 3, 1 / 3, 1 / 6),
    c=(0.0, 0.5, 0.5, 1.0),
    order=4,
)

# Dormand-Prince 5(4) (Hairer, Norsett, Wanner; dopri5.f), FSAL, CONTD5 dense output. Exact
# rationals: the error weights b - b_hat are formed exactly and rounded once (packed()).
DOPRI5 = Method(
    name="dopri5",
    A=((),
       (F(1, 5),),
       (F(3, 40), F(9, 40)),
       (F(44, 45), F(-56, 15), F(32, 9)),
       (F(19372, 6561), F(-25360, 2187), F(64448, 6561), F(-212, 729)),
       (F(9017, 3168), F(-355, 33), F(46732, 5247), F(49, 176), F(-5103, 18656))),
    b=(F(35, 384), F(0), F(500, 1113), F(125, 192), F(-2187, 6784), F(11, 84)),
    c=(F(0), F(1, 5), F(3, 10), F(4, 5), F(8, 9), F(1)),
    order=5,
    b_hat=(F(5179, 57600), F(0), F(7571, 16695), F(393, 640), F(-92097, 339200),
           F(187, 2100), F(1, 40)),
    error_order=4,
    dense=(F(-12715105075, 11282082432), F(0), F(87487479700, 32700410799),
           F(-10690763975, 1880347072), F(701980252875, 199316789632),
           F(-1453857185, 822651844), F(69997945, 29380423)),
    dense_order=4,
    fsal=True,
)

# Hairer's DOP853 (dop853.py): order 8, estimators of orders 5 and 3, 7th-order dense output
# with 3 extra stages.
DOP853 = Method(**method_fields())


@dataclass(frozen=True)
class RosenbrockMethod(Method):
    """A Rosenbrock (linearly implicit) method: it uses the kernel's Jacobian (rosenbrock.py).

    Built by :func:`rosenbrock` from the coefficients in Hairer & Wanner's transformed form.
    The inherited fields follow the packed explicit layout shifted by one stage, so that the
    driver, the event locator and the dense output read it like an explicit method: stage 0
    is ``f(t, y)``, stages 1..s hold ``u_i / h``, ``A`` holds the a_ij (stage states), ``c``
    the nodes alpha_i, ``b`` the weights m_i and ``b - b_hat`` the error weights e_i. The
    extra fields are the c_ij (``gamma_matrix``), ``gamma``, the d_i (``gamma_sums``) and the
    method's own dense output (``dense_rows``, rosenbrock.rosenbrock_rc).
    """

    gamma_matrix: tuple[tuple[float, ...], ...] = field(default=(), kw_only=True)
    gamma: float = field(default=0.0, kw_only=True)
    gamma_sums: tuple[float, ...] = field(default=(), kw_only=True)
    dense_rows: tuple[tuple[float, ...], ...] = field(default=(), kw_only=True)

    def packed(self) -> np.ndarray:
        """The explicit packed layout plus rows S + 4 .. S + 3 + s (the c_ij, row i - 1 for
        stage i), S + 4 + s (gamma, then d_1 .. d_s) and the last rosenbrock.DENSE_ROWS rows
        (the dense-output rows H_r, columns 1 .. s), S = s + 1. The driver tells the two
        kinds apart by the number of rows (an explicit method has S + 4)."""
        T = super().packed()
        S = self.stages
        s = S - 1
        R = np.zeros((s + 1 + DENSE_ROWS, S + 1))
        for i, row in enumerate(self.gamma_matrix):
            R[i, 1:1 + len(row)] = [float(c) for c in row]
        R[s, 0] = float(self.gamma)
        R[s, 1:1 + s] = [float(d) for d in self.gamma_sums]
        for i, row in enumerate(self.dense_rows):
            R[s + 1 + i, 1:1 + len(row)] = [float(h) for h in row]
        return np.vstack([T, R])

    def check(self) -> None:
        """Shapes (the explicit order conditions do not apply to the transformed form)."""
        S = self.stages
        s = S - 1
        if len(self.gamma_matrix) != s or len(self.gamma_sums) != s or not self.gamma > 0:
            raise ValueError(f"method {self.name!r}: needs {s} rows of c_ij, {s} d_i and "
                             "gamma > 0")
        if not 0 < len(self.dense_rows) <= DENSE_ROWS or any(len(r) > s for r in self.dense_rows):
            raise ValueError(f"method {self.name!r}: needs 1 .. {DENSE_ROWS} dense-output rows "
                             f"of at most {s} entries")
        for i, row in enumerate(self.A):
            if len(row) > max(i, 1) or len(self.gamma_matrix[i - 1] if i else ()) >= max(i, 1):
                raise ValueError(f"method {self.name!r}: stage {i} may use stages < {i} only")


def rosenbrock(name: str, *, gamma: float, a: tuple, c_ij: tuple, alpha: tuple, d: tuple,
               m: tuple, e: tuple, order: int, error_order: int, dense: tuple,
               dense_order: int) -> RosenbrockMethod:
    """A :class:`RosenbrockMethod` from Hairer & Wanner's transformed coefficients (s stages:
    ``a``, ``c_ij`` lower triangular, row i listing j < i; ``alpha``, ``d``, ``m``, ``e``
    length s; ``dense`` the rows H_r of the continuous extension, rosenbrock.rosenbrock_rc)."""
    s = len(m)
    A = ((),) + tuple((0.0, *row) for row in a)
    b = (0.0, *m)
    b_hat = tuple(F(bj) - F(ej) for bj, ej in zip((*b, 0.0), (0.0, *e, 0.0), strict=True))
    return RosenbrockMethod(
        name=name, A=A, b=b, c=(0.0, *alpha), order=order, b_hat=b_hat,
        error_order=error_order, gamma_matrix=tuple(tuple(r) for r in c_ij), gamma=gamma,
        gamma_sums=tuple(d) + (0.0,) * (s - len(d)), dense_rows=tuple(tuple(r) for r in dense),
        dense_order=dense_order)


# RODAS4 (Hairer & Wanner, Solving ODEs II, Sec. VI.4; coefficients of rodas.f, METH = 1):
# 6 stages, order 4 with an embedded order-3 solution, stiffly accurate, L-stable. Stage 6's
# state is the embedded solution, y_new = Y_6 + u_6, so the error estimate is u_6.
_A51, _A52, _A53, _A54 = (0.1221224509226641e01, 0.6019134481288629e01,
                          0.1253708332932087e02, -0.6878860361058950e00)
RODAS4 = rosenbrock(
    "rodas4", gamma=0.25,
    a=((), (0.1544000000000000e01,),
       (0.9466785280815826e00, 0.2557011698983284e00),
       (0.3314825187068521e01, 0.2896124015972201e01, 0.9986419139977817e00),
       (_A51, _A52, _A53, _A54),
       (_A51, _A52, _A53, _A54, 1.0)),
    c_ij=((),
          (-0.5668800000000000e01,),
          (-0.2430093356833875e01, -0.2063599157091915e00),
          (-0.1073529058151375e00, -0.9594562251023355e01, -0.2047028614809616e02),
          (0.7496443313967647e01, -0.1024680431464352e02, -0.3399990352819905e02,
           0.1170890893206160e02),
          (0.8083246795921522e01, -0.7981132988064893e01, -0.3152159432874371e02,
           0.1631930543123136e02, -0.6058818238834054e01)),
    alpha=(0.0, 0.386, 0.21, 0.63, 1.0, 1.0),
    d=(0.25, -0.1043, 0.1035, -0.3620000000000023e-01),
    m=(_A51, _A52, _A53, _A54, 1.0, 1.0),
    e=(0.0, 0.0, 0.0, 0.0, 0.0, 1.0),
    order=4, error_order=3,
    dense=((0.1012623508344586e02, -0.7487995877610167e01, -0.3480091861555747e02,
            -0.7992771707568823e01, 0.1025137723295662e01),
           (-0.6762803392801253e00, 0.6087714651680015e01, 0.1643084320892478e02,
            0.2476722511418386e02, -0.6594389125716872e01)),
    dense_order=3,
)

# RODAS5P (Steinebach, BIT Numer. Math. 63:27, 2023; the tableau published with Julia's
# OrdinaryDiffEq): 8 stages, order 5 with an embedded order-4 solution, stiffly accurate,
# L-stable, and it satisfies the Prothero-Robinson conditions (no order reduction when a stiff
# component follows a moving quasi-static value, as the slip velocity does in the stick band;
# RODAS4 drops to about order 2 there, benchmarks/results/stiff.md). Stages 7 and 8 are
# at a_ij = the weights so far plus 1, y_new = Y_8 + u_8, error estimate u_8; 4th-order dense
# output with three rows.
_A6 = (-7.502846399306121, 2.561846144803919, -11.627539656261098, -0.18268767659942256,
       0.030198172008377946)
RODAS5P = rosenbrock(
    "rodas5p", gamma=0.21193756319429014,
    a=((), (3.0,),
       (2.849394379747939, 0.45842242204463923),
       (-6.954028509809101, 2.489845061869568, -10.358996098473584),
       (2.8029986275628964, 0.5072464736228206, -0.3988312541770524, -0.04721187230404641),
       _A6, (*_A6, 1.0), (*_A6, 1.0, 1.0)),
    c_ij=((),
          (-14.155112264123755,),
          (-17.97296035885952, -2.859693295451294),
          (147.12150275711716, -1.41221402718213, 71.68940251302358),
          (165.43517024871676, -0.4592823456491126, 42.90938336958603, -5.961986721573306),
          (24.854864614690072, -3.0009227002832186, 47.4931110020768, 5.5814197821558125,
           -0.6610691825249471),
          (30.91273214028599, -3.1208243349937974, 77.79954646070892, 34.28646028294783,
           -19.097331116725623, -28.087943162872662),
          (37.80277123390563, -3.2571969029072276, 112.26918849496327, 66.9347231244047,
           -40.06618937091002, -54.66780262877968, -9.48861652309627)),
    alpha=(0.0, 0.6358126895828704, 0.4095798393397535, 0.9769306725060716,
           0.4288403609558664, 1.0, 1.0, 1.0),
    d=(0.21193756319429014, -0.42387512638858027, -0.3384627126235924, 1.8046452872882734,
       2.325825639765069),
    m=(*_A6, 1.0, 1.0, 1.0),
    e=(0.0,) * 7 + (1.0,),
    order=5, error_order=4,
    dense=((25.948786856663858, -2.5579724845846235, 10.433815404888879, -2.3679251022685204,
            0.524948541321073, 1.1241088310450404, 0.4272876194431874, -0.17202221070155493),
           (-9.91568850695171, -0.9689944594115154, 3.0438037242978453, -24.495224566215796,
            20.176138334709044, 15.98066361424651, -6.789040303419874, -6.710236069923372),
           (11.419903575922262, 2.8879645146136994, 72.92137995996029, 80.12511834622643,
            -52.072871366152654, -59.78993625266729, -0.15582684282751913, 4.883087185713722)),
    dense_order=4,
)

#: The default step budget allows a mean step down to this fraction of the span.
MEAN_STEP_FLOOR = 1e-8


def step_budget(span: float, dt: float | None, h_min: float = 0.0) -> int:
    """The default ``max_steps`` of a run over ``span``: a finite budget instead of a hang.

    Adaptive (``dt`` None): ``span / max(h_min, MEAN_STEP_FLOOR span)`` = 10^8 steps, a mean
    step of 1e-8 of the span (a run that needs more is crawling: a step size collapsed at a
    singularity or on a switching surface). Fixed step ``dt``: 10 times the grid's steps (each
    located switch adds a short step and restarts the grid), at least the adaptive budget.
    """
    span = abs(float(span))
    adaptive = math.ceil(span / max(h_min, MEAN_STEP_FLOOR * span)) if span > 0 else 1
    if dt is None:
        return adaptive
    return max(adaptive, 10 * math.ceil(span / dt) + 1000)


#: The built-in explicit methods whose stage sums are generated unrolled
#: (:mod:`pipsym.integrate.stage_sums`); their packed tableaus carry the position + 1 in
#: T[0, s]. A method added to the registry runs the generic loops.
UNROLLED: tuple[Method, ...] = (RK4, DOPRI5, DOP853)

#: The registry: name -> :class:`Method`. Adding a method is one entry here.
METHODS: dict[str, Method] = {m.name: m for m in (RK4, DOPRI5, DOP853, RODAS4, RODAS5P)}

for _m in METHODS.values():
    _m.check()
