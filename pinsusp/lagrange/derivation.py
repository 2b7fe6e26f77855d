"""The symbolic derivation of one suspension's Lagrangian model (sympy, compiled with lambdify).

The loop closures and the body positions are written in the report's coordinates
with the knuckle rotation as nine symbols W = R_ref rodrigues(c') and its
derivatives; the chain rule through the (numerical, exact) Rodrigues derivatives
of :mod:`pinsusp.lagrange.rodrigues` happens at evaluation time.  See the package
docstring (:mod:`pinsusp.lagrange`) for the bodies and forces.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
import sympy as sp

from pinsusp.corner import report
from pinsusp.corner.params import (
    DoubleWishboneParams,
    MacPhersonParams,
    SuspensionParams,
    inertia_diag_in_frame0,
)
from pinsusp.lagrange.rodrigues import EYE3, SYM_PAIRS

__all__ = ["derive"]


class _Packed:
    """A lambdified list of the non-zero entries of several arrays, scattered back."""

    def __init__(self, sp, args, outputs) -> None:
        exprs = []
        self.layout = []
        for name, shape, flat in outputs:
            idx = [i for i, e in enumerate(flat) if e != 0]
            self.layout.append(
                (
                    name,
                    shape,
                    int(np.prod(shape)),
                    np.array(idx, dtype=int),
                    len(exprs),
                    len(exprs) + len(idx),
                )
            )
            exprs += [flat[i] for i in idx]
        self.n_exprs = len(exprs)
        self.f = sp.lambdify(args, exprs, modules="math", cse=True)

    def __call__(self, args: list) -> dict:
        vals = np.array(self.f(*args), dtype=float)
        out = {}
        for name, shape, size, idx, a, b in self.layout:
            arr = np.zeros(size)
            arr[idx] = vals[a:b]
            out[name] = arr.reshape(shape)
        return out


@dataclass
class _Body:
    """Description of the mechanical model (numbers + sympy expressions)."""

    names: list  # point-mass names
    masses: np.ndarray
    positions: list  # sympy 3-vectors
    rot_names: list
    inertia0: list  # 3x3 numpy, {0} axes at the design pose
    omega_cols: list  # sympy 3 x n lists (angular-velocity Jacobians)
    carried: list  # sympy 3x3 rotation relative to design, or None if isotropic


class _Symbols:
    """The derivation's symbols and the total derivative through the knuckle rotation W(c').

    ``q``, ``qd``: the report coordinates and their rates; ``w[a][b]``: W = R_ref rodrigues(c');
    ``dw[k][a][b]``: dW/dc'_k; ``d2w_sym[(k, l)]``: d2W/(dc'_k dc'_l) for k <= l.
    """

    def __init__(self, n: int) -> None:
        self.q = sp.symbols(f"q0:{n}", real=True)
        self.qd = sp.symbols(f"qd0:{n}", real=True)
        self.w = [[sp.Symbol(f"W{a}{b}", real=True) for b in range(3)] for a in range(3)]
        self.dw = [
            [[sp.Symbol(f"DW{k}_{a}{b}", real=True) for b in range(3)] for a in range(3)]
            for k in range(3)
        ]
        self.d2w_sym = {
            (k, m): [
                [sp.Symbol(f"DDW{k}{m}_{a}{b}", real=True) for b in range(3)] for a in range(3)
            ]
            for k, m in SYM_PAIRS
        }
        self._w_index = {self.w[a][b]: (a, b) for a in range(3) for b in range(3)}
        self._dw_index = {
            self.dw[k][a][b]: (k, a, b) for k in range(3) for a in range(3) for b in range(3)
        }

    def d2w(self, k: int, m: int) -> list:
        """d2W/(dc'_k dc'_m) (3 x 3 symbols; symmetric in k, m)."""
        return self.d2w_sym[(min(k, m), max(k, m))]

    def dd(self, e, j: int):
        """Total derivative d e / d q_j, through W(c') by the chain rule."""
        e = sp.sympify(e)
        if e.is_Number:
            return sp.S.Zero
        fs = e.free_symbols
        out = e.diff(self.q[j]) if self.q[j] in fs else sp.S.Zero
        if 2 <= j <= 4:
            kc = j - 2
            for sym in fs:
                if sym in self._w_index:
                    a, b = self._w_index[sym]
                    out += e.diff(sym) * self.dw[kc][a][b]
                elif sym in self._dw_index:
                    k, a, b = self._dw_index[sym]
                    out += e.diff(sym) * self.d2w(k, kc)[a][b]
        return out

    def chart_args(self) -> list:
        """The chart's arguments of the compiled functions: W, then dW/dc'_k (k = 0..2)."""
        args = [self.w[a][b] for a in range(3) for b in range(3)]
        return args + [self.dw[k][a][b] for k in range(3) for a in range(3) for b in range(3)]

    def d2w_args(self) -> list:
        """The second derivatives of W, pair by pair (SYM_PAIRS order)."""
        return [self.d2w_sym[pair][a][b] for pair in SYM_PAIRS for a in range(3) for b in range(3)]


def _shared_positions(params: SuspensionParams, sy: _Symbols, pts: dict, r2_d) -> dict:
    """Centres of mass common to both suspensions (sympy 3-vectors in {0})."""
    q = sy.q
    w_arr = np.array(sy.w, dtype=object)
    ey = np.array([0.0, 1.0, 0.0])
    # knuckle COM in {2}: the knuckle segment and the arm to the tie-rod point, by length
    lk = params.knuckle_length
    l4 = np.array(params.l4, dtype=float)
    l4n = float(np.linalg.norm(l4))
    m_seg = params.m2 * lk / (lk + l4n)
    m_arm = params.m2 * l4n / (lk + l4n)
    r_len = params.r if params.kind == "macpherson" else params.r * params.l2
    b_k = (
        m_seg * 0.5 * lk * np.array([1.0, 0.0, 0.0])
        + m_arm * (r_len * np.array([1.0, 0, 0]) + 0.5 * l4)
    ) / params.m2
    wheel_offset = params.wheel_radius * (r2_d.T @ ey)  # in {2}
    p8_from_coords = np.array(
        [params.p8[0] + q[6], params.p8[1] + q[7], params.p8[2] + q[8]], dtype=object
    )
    return {
        "knuckle": pts["p1"] + w_arr @ b_k,
        "wheel": p8_from_coords + w_arr @ wheel_offset,
        "tie_rod": (pts["p4"] + pts["p5"]) * sp.Rational(1, 2),
        "lower_arm": (np.array(params.o1, dtype=float) + pts["p1"]) * sp.Rational(1, 2),
    }


def _columns(n: int, mapping: dict) -> list:
    """The n angular-velocity Jacobian columns (of 3), zero but for ``mapping`` (index: column)."""
    out = [[0, 0, 0] for _ in range(n)]
    for j, v in mapping.items():
        out[j] = list(v)
    return out


def _vee_skew(s) -> list:
    """The vector of the skew part of a 3 x 3 matrix."""
    return [(s[2][1] - s[1][2]) / 2, (s[0][2] - s[2][0]) / 2, (s[1][0] - s[0][1]) / 2]


def _knuckle_columns(sy: _Symbols) -> dict:
    """The knuckle's angular velocity per c'_k rate: vee(dW_k W^T), at q indices 2..4."""
    out = {}
    for k in range(3):
        s = [
            [sum(sy.dw[k][a][i] * sy.w[b][i] for i in range(3)) for b in range(3)] for a in range(3)
        ]
        out[2 + k] = _vee_skew(s)
    return out


def _rz(a):
    """Rotation about z by the (sympy) angle a."""
    return sp.Matrix([[sp.cos(a), -sp.sin(a), 0], [sp.sin(a), sp.cos(a), 0], [0, 0, 1]])


def _macpherson_body(params: MacPhersonParams, sy: _Symbols, pts: dict, q_design, shared, omega):
    """The MPS bodies (lower arm, knuckle + wheel, tie rod, strut tube); spring index 1."""
    q, n = sy.q, len(sy.q)
    x2 = np.array(sy.w, dtype=object)[:, 0]
    l2_d = float(q_design[1])
    strut_com = pts["p1"] + (q[1] - (l2_d - params.l7) / 2) * x2
    iso = inertia_diag_in_frame0
    body = _Body(
        names=["lower_arm", "knuckle", "wheel", "tie_rod", "strut_tube"],
        masses=np.array([params.m1, params.m2, params.m5, params.m4, params.m3]),
        positions=[
            shared["lower_arm"],
            shared["knuckle"],
            shared["wheel"],
            shared["tie_rod"],
            strut_com,
        ],
        rot_names=["lower_arm", "knuckle_wheel", "tie_rod"],
        inertia0=[
            np.diag(iso(params.inertia_lower_arm)),
            np.diag(iso(params.inertia_knuckle)) + np.diag(iso(params.inertia_wheel)),
            np.diag(iso(params.inertia_tie_rod)),
        ],
        omega_cols=[_columns(n, {0: [0, 0, 1]}), omega["knuckle"], omega["tie_rod"]],
        carried=[_rz(q[0] - float(q_design[0])), omega["knuckle_rotation"], None],
    )
    return body, 1


def _double_wishbone_body(
    params: DoubleWishboneParams, sy: _Symbols, pts: dict, q_design, shared, omega
):
    """The DWB bodies (two arms, knuckle + wheel, tie rod, two leg parts); spring index 11."""
    q, n = sy.q, len(sy.q)
    l8_d = float(q_design[11])
    u = pts["R_leg"][:, 0]
    r1 = report.euler_xyz(params.upper_arm_euler)
    upper_com = (np.array(params.o2, dtype=float) + pts["p2"]) * sp.Rational(1, 2)
    leg_lower = pts["p7"] + (params.l7 / 2) * u
    leg_upper = pts["p7"] + (q[11] - (l8_d - params.l7) / 2) * u
    r1m = sp.Matrix(r1)
    iso = inertia_diag_in_frame0
    body = _Body(
        names=["lower_arm", "upper_arm", "knuckle", "wheel", "tie_rod", "leg_lower", "leg_upper"],
        masses=np.array(
            [params.m1, params.m1, params.m2, params.m5, params.m4, params.m3, params.m6]
        ),
        positions=[
            shared["lower_arm"],
            upper_com,
            shared["knuckle"],
            shared["wheel"],
            shared["tie_rod"],
            leg_lower,
            leg_upper,
        ],
        rot_names=["lower_arm", "upper_arm", "knuckle_wheel", "tie_rod"],
        inertia0=[
            np.diag(iso(params.inertia_arm)),
            np.diag(iso(params.inertia_arm)),
            np.diag(iso(params.inertia_knuckle)) + np.diag(iso(params.inertia_wheel)),
            np.diag(iso(params.inertia_tie_rod)),
        ],
        omega_cols=[
            _columns(n, {0: [0, 0, 1]}),
            _columns(n, {1: list(r1[:, 2])}),
            omega["knuckle"],
            omega["tie_rod"],
        ],
        carried=[
            _rz(q[0] - float(q_design[0])),
            r1m * _rz(q[1] - float(q_design[1])) * r1m.T,
            omega["knuckle_rotation"],
            None,
        ],
    )
    return body, 11


def _body(params: SuspensionParams, sy: _Symbols, pts: dict, q_design) -> tuple[_Body, int]:
    """The suspension's bodies (positions, angular-velocity Jacobians) and its spring index.

    A body whose inertia is isotropic carries no rotation (``carried`` None): its inertia
    does not depend on its orientation.
    """
    r2_d = report.points(params, q_design)["R2"]
    shared = _shared_positions(params, sy, pts, r2_d)
    beta = sy.q[9]
    omega = {
        "knuckle": _columns(len(sy.q), _knuckle_columns(sy)),
        "tie_rod": _columns(len(sy.q), {9: [0, 1, 0], 10: [sp.sin(beta), 0, sp.cos(beta)]}),
        # knuckle rotation relative to design
        "knuckle_rotation": sp.Matrix(sy.w) * sp.Matrix(r2_d.T),
    }
    if isinstance(params, MacPhersonParams):
        body, spring_index = _macpherson_body(params, sy, pts, q_design, shared, omega)
    elif isinstance(params, DoubleWishboneParams):
        body, spring_index = _double_wishbone_body(params, sy, pts, q_design, shared, omega)
    else:  # pragma: no cover - guarded by build()
        raise TypeError(type(params).__name__)
    for i, i0 in enumerate(body.inertia0):
        if np.allclose(i0, i0[0, 0] * EYE3):
            body.carried[i] = None
    return body, spring_index


def _flat(x) -> list:
    return list(np.array(x, dtype=object).ravel())


def _dynamics_outputs(sy: _Symbols, eta: list, jeta: list, body: _Body) -> list:
    """The dynamics' compiled outputs: (name, shape, flat sympy entries).

    eta, J_eta, the drift dJ_eta/dt q', body positions with their Jacobians Jv and
    Hessians Hv, angular-velocity Jacobians Jw and dJw/dq, and the carried rotations Q.
    """
    q, qd, dd = sy.q, sy.qd, sy.dd
    n, m_rows = len(q), len(eta)
    jq = [sum(jeta[i][j] * qd[j] for j in range(n)) for i in range(m_rows)]
    drift = [sum(dd(jq[i], j) * qd[j] for j in range(n)) for i in range(m_rows)]
    pos = [list(p) for p in body.positions]
    jv = [[[dd(p[a], j) for j in range(n)] for a in range(3)] for p in pos]
    hv = [
        [[[dd(jv[b][a][i], j) for j in range(n)] for i in range(n)] for a in range(3)]
        for b in range(len(pos))
    ]
    jw = [[[colset[j][a] for j in range(n)] for a in range(3)] for colset in body.omega_cols]
    djw = [
        [[[dd(sp.sympify(jw[b][a][i]), j) for j in range(n)] for i in range(n)] for a in range(3)]
        for b in range(len(jw))
    ]
    carried = [cm for cm in body.carried if cm is not None]
    npt, nrot = len(pos), len(jw)
    outputs = [
        ("eta", (m_rows,), eta),
        ("J_eta", (m_rows, n), _flat(jeta)),
        ("drift", (m_rows,), drift),
        ("pos", (npt, 3), _flat(pos)),
        ("Jv", (npt, 3, n), _flat(jv)),
        ("Hv", (npt, 3, n, n), _flat(hv)),
        ("Jw", (nrot, 3, n), _flat([[[sp.sympify(v) for v in row] for row in b] for b in jw])),
        ("dJw", (nrot, 3, n, n), _flat(djw)),
    ]
    if carried:
        outputs.append(("Q", (len(carried), 3, 3), _flat([list(cm) for cm in carried])))
    return outputs


def _rodrigues_functions():
    """The compiled Rodrigues map and its derivatives, of (c0, c1, c2, u = 1/(1 + c.c)).

    ``rod1`` gives [R, dR/dc_k (k = 0..2)], ``rod2`` also d2R/dc_k dc_l (SYM_PAIRS), each
    flattened; in u, du/dc_k = -2 c_k u^2, which keeps the expressions polynomial.
    """
    cs = sp.symbols("c0:3", real=True)
    us = sp.Symbol("u", positive=True)

    def dc(e, k):
        return sp.diff(e, cs[k]) + sp.diff(e, us) * (-2 * cs[k] * us**2)

    rod = [us * e for e in report.rodrigues(cs).ravel() * (1 + sum(c * c for c in cs))]
    rod = [sp.expand(sp.cancel(e)) for e in rod]
    rod_d = [dc(e, k) for k in range(3) for e in rod]
    rod_dd = [dc(dc(e, k), m) for k, m in SYM_PAIRS for e in rod]
    rod1 = sp.lambdify([*cs, us], rod + rod_d, modules="math", cse=True)
    rod2 = sp.lambdify([*cs, us], rod + rod_d + rod_dd, modules="math", cse=True)
    return rod1, rod2


def derive(params: SuspensionParams) -> SimpleNamespace:
    """Derive and compile the model of one suspension (sympy; its cost: docs/development.md).

    Returns:
        A namespace with ``kind``, ``names``, ``n`` (coordinates), ``m`` (closure rows),
        ``q_design``, ``body`` (:class:`_Body`), ``spring_index``, the compiled ``kin``
        (eta, J_eta) and ``dyn`` (:func:`_dynamics_outputs`) of (q, q', W and its
        derivatives), ``carried_index`` (bodies with a carried rotation), ``rod1``/``rod2``
        (:func:`_rodrigues_functions`) and ``n_exprs`` (compiled non-zero expressions).
    """
    names = report.coordinate_names(params.kind)
    n = len(names)
    sy = _Symbols(n)
    q = sy.q
    w_arr = np.array(sy.w, dtype=object)
    ops = SimpleNamespace(sin=sp.sin, cos=sp.cos)
    pts = report.points(params, list(q), ops, r2=w_arr)
    eta = [sp.expand(e) for e in report.eta(params, list(q), ops, r2=w_arr)]
    q_design = report.design_q(params)
    body, spring_index = _body(params, sy, pts, q_design)
    jeta = [[sy.dd(e, j) for j in range(n)] for e in eta]
    chart_args = sy.chart_args()
    kin = _Packed(
        sp, list(q) + chart_args, [("eta", (len(eta),), eta), ("J_eta", (len(eta), n), _flat(jeta))]
    )
    dyn = _Packed(
        sp,
        list(q) + list(sy.qd) + chart_args + sy.d2w_args(),
        _dynamics_outputs(sy, eta, jeta, body),
    )
    rod1, rod2 = _rodrigues_functions()
    return SimpleNamespace(
        rod1=rod1,
        rod2=rod2,
        kind=params.kind,
        names=names,
        n=n,
        m=len(eta),
        q_design=q_design,
        body=body,
        spring_index=spring_index,
        kin=kin,
        dyn=dyn,
        carried_index=[i for i, cm in enumerate(body.carried) if cm is not None],
        n_exprs=kin.n_exprs + dyn.n_exprs,
    )
