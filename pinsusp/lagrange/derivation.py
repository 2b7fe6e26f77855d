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


def derive(params: SuspensionParams):
    """Derive and compile the model of one suspension (sympy; 2-4 s)."""
    kind = params.kind
    names = report.coordinate_names(kind)
    n = len(names)
    q = sp.symbols(f"q0:{n}", real=True)
    qd = sp.symbols(f"qd0:{n}", real=True)
    w_sym = [[sp.Symbol(f"W{a}{b}", real=True) for b in range(3)] for a in range(3)]
    dw_sym = [
        [[sp.Symbol(f"DW{k}_{a}{b}", real=True) for b in range(3)] for a in range(3)]
        for k in range(3)
    ]
    d2w_sym = {
        (k, m): [[sp.Symbol(f"DDW{k}{m}_{a}{b}", real=True) for b in range(3)] for a in range(3)]
        for k, m in SYM_PAIRS
    }

    def d2w(k, m):
        return d2w_sym[(min(k, m), max(k, m))]

    w_index = {w_sym[a][b]: (a, b) for a in range(3) for b in range(3)}
    dw_index = {dw_sym[k][a][b]: (k, a, b) for k in range(3) for a in range(3) for b in range(3)}

    def dd(e, j):
        """Total derivative d e / d q_j, through W(c') by the chain rule."""
        e = sp.sympify(e)
        if e.is_Number:
            return sp.S.Zero
        fs = e.free_symbols
        out = e.diff(q[j]) if q[j] in fs else sp.S.Zero
        if 2 <= j <= 4:
            kc = j - 2
            for sym in fs:
                if sym in w_index:
                    a, b = w_index[sym]
                    out += e.diff(sym) * dw_sym[kc][a][b]
                elif sym in dw_index:
                    k, a, b = dw_index[sym]
                    out += e.diff(sym) * d2w(k, kc)[a][b]
        return out

    w_arr = np.array(w_sym, dtype=object)
    ops = SimpleNamespace(sin=sp.sin, cos=sp.cos)
    pts = report.points(params, list(q), ops, r2=w_arr)
    eta = [sp.expand(e) for e in report.eta(params, list(q), ops, r2=w_arr)]
    m_rows = len(eta)

    # design values
    q_design = report.design_q(params)
    pts_d = report.points(params, q_design)
    r2_d = pts_d["R2"]
    ey = np.array([0.0, 1.0, 0.0])
    x2 = w_arr[:, 0]

    # knuckle COM in {2}
    lk = params.knuckle_length
    l4 = np.array(params.l4, dtype=float)
    l4n = float(np.linalg.norm(l4))
    m_seg = params.m2 * lk / (lk + l4n)
    m_arm = params.m2 * l4n / (lk + l4n)
    r_len = params.r if kind == "macpherson" else params.r * params.l2
    b_k = (
        m_seg * 0.5 * lk * np.array([1.0, 0.0, 0.0])
        + m_arm * (r_len * np.array([1.0, 0, 0]) + 0.5 * l4)
    ) / params.m2
    knuckle_com = pts["p1"] + w_arr @ b_k
    wheel_offset = params.wheel_radius * (r2_d.T @ ey)  # in {2}
    p8_from_coords = np.array(
        [params.p8[0] + q[6], params.p8[1] + q[7], params.p8[2] + q[8]], dtype=object
    )
    wheel_com = p8_from_coords + w_arr @ wheel_offset
    tie_rod_com = (pts["p4"] + pts["p5"]) * sp.Rational(1, 2)
    lower_com = (np.array(params.o1, dtype=float) + pts["p1"]) * sp.Rational(1, 2)

    iso = inertia_diag_in_frame0
    zero_col = [0, 0, 0]

    def cols(mapping):
        out = [list(zero_col) for _ in range(n)]
        for j, v in mapping.items():
            out[j] = list(v)
        return out  # n columns of 3

    # knuckle angular velocity columns: vee(dW_k W^T)
    def vee_skew(s):
        return [(s[2][1] - s[1][2]) / 2, (s[0][2] - s[2][0]) / 2, (s[1][0] - s[0][1]) / 2]

    knuckle_cols = {}
    for k in range(3):
        s = [
            [sum(dw_sym[k][a][i] * w_sym[b][i] for i in range(3)) for b in range(3)]
            for a in range(3)
        ]
        knuckle_cols[2 + k] = vee_skew(s)
    beta = q[9]
    tie_rod_cols = {9: [0, 1, 0], 10: [sp.sin(beta), 0, sp.cos(beta)]}
    w_mat = sp.Matrix(w_sym)
    q2 = w_mat * sp.Matrix(r2_d.T)  # knuckle rotation relative to design

    def rz(a):
        return sp.Matrix([[sp.cos(a), -sp.sin(a), 0], [sp.sin(a), sp.cos(a), 0], [0, 0, 1]])

    if isinstance(params, MacPhersonParams):
        l2_d = float(q_design[1])
        strut_com = pts["p1"] + (q[1] - (l2_d - params.l7) / 2) * x2
        body = _Body(
            names=["lower_arm", "knuckle", "wheel", "tie_rod", "strut_tube"],
            masses=np.array([params.m1, params.m2, params.m5, params.m4, params.m3]),
            positions=[lower_com, knuckle_com, wheel_com, tie_rod_com, strut_com],
            rot_names=["lower_arm", "knuckle_wheel", "tie_rod"],
            inertia0=[
                np.diag(iso(params.inertia_lower_arm)),
                np.diag(iso(params.inertia_knuckle)) + np.diag(iso(params.inertia_wheel)),
                np.diag(iso(params.inertia_tie_rod)),
            ],
            omega_cols=[cols({0: [0, 0, 1]}), cols(knuckle_cols), cols(tie_rod_cols)],
            carried=[rz(q[0] - float(q_design[0])), q2, None],
        )
        spring_index = 1
    elif isinstance(params, DoubleWishboneParams):
        l8_d = float(q_design[11])
        u = pts["R_leg"][:, 0]
        r1 = report.euler_xyz(params.upper_arm_euler)
        upper_com = (np.array(params.o2, dtype=float) + pts["p2"]) * sp.Rational(1, 2)
        leg_lower = pts["p7"] + (params.l7 / 2) * u
        leg_upper = pts["p7"] + (q[11] - (l8_d - params.l7) / 2) * u
        r1m = sp.Matrix(r1)
        body = _Body(
            names=[
                "lower_arm",
                "upper_arm",
                "knuckle",
                "wheel",
                "tie_rod",
                "leg_lower",
                "leg_upper",
            ],
            masses=np.array(
                [params.m1, params.m1, params.m2, params.m5, params.m4, params.m3, params.m6]
            ),
            positions=[
                lower_com,
                upper_com,
                knuckle_com,
                wheel_com,
                tie_rod_com,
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
                cols({0: [0, 0, 1]}),
                cols({1: list(r1[:, 2])}),
                cols(knuckle_cols),
                cols(tie_rod_cols),
            ],
            carried=[
                rz(q[0] - float(q_design[0])),
                r1m * rz(q[1] - float(q_design[1])) * r1m.T,
                q2,
                None,
            ],
        )
        spring_index = 11
    else:  # pragma: no cover - guarded by build()
        raise TypeError(type(params).__name__)
    for i, i0 in enumerate(body.inertia0):
        if np.allclose(i0, i0[0, 0] * EYE3):
            body.carried[i] = None

    # ---- derivatives
    jeta = [[dd(e, j) for j in range(n)] for e in eta]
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

    def flat(x):
        return list(np.array(x, dtype=object).ravel())

    d2w_flat = [d2w_sym[pair][a][b] for pair in SYM_PAIRS for a in range(3) for b in range(3)]
    chart_args = [w_sym[a][b] for a in range(3) for b in range(3)]
    chart_args += [dw_sym[k][a][b] for k in range(3) for a in range(3) for b in range(3)]
    npt, nrot = len(pos), len(jw)
    kin = _Packed(
        sp,
        list(q) + chart_args,
        [("eta", (m_rows,), eta), ("J_eta", (m_rows, n), flat(jeta))],
    )
    outputs = [
        ("eta", (m_rows,), eta),
        ("J_eta", (m_rows, n), flat(jeta)),
        ("drift", (m_rows,), drift),
        ("pos", (npt, 3), flat(pos)),
        ("Jv", (npt, 3, n), flat(jv)),
        ("Hv", (npt, 3, n, n), flat(hv)),
        ("Jw", (nrot, 3, n), flat([[[sp.sympify(v) for v in row] for row in b] for b in jw])),
        ("dJw", (nrot, 3, n, n), flat(djw)),
    ]
    if carried:
        outputs.append(("Q", (len(carried), 3, 3), flat([list(cm) for cm in carried])))
    dyn = _Packed(sp, list(q) + list(qd) + chart_args + d2w_flat, outputs)
    carried_index = [i for i, cm in enumerate(body.carried) if cm is not None]
    # the Rodrigues map and its derivatives: [R, dR/dc_k (k = 0..2), d2R/dc_k dc_l (pairs)]
    # (in u = 1/(1 + c.c), du/dc_k = -2 c_k u^2, to keep the expressions polynomial)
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
    return SimpleNamespace(
        rod1=rod1,
        rod2=rod2,
        kind=kind,
        names=names,
        n=n,
        m=m_rows,
        q_design=q_design,
        body=body,
        spring_index=spring_index,
        kin=kin,
        dyn=dyn,
        carried_index=carried_index,
        n_exprs=kin.n_exprs + dyn.n_exprs,
    )
