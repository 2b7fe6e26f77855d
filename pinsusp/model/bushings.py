"""Bushing force elements: the restoring wrench of rubber bushings (docs/model.md#bushings).

A bushed mount frees one body with 6 DOF relative to the chassis through a
chain of three prismatic and three revolute joints (:mod:`pinsusp.model.urdf`):
q_m = (t1, t2, t3, a, b, g), translations of the chain origin along the
mount's axes (radial 1, radial 2, axial), then rotations R = R1(a) R2(b) R3(g)
about the same axes; the last one is the mount's ideal rotation (arm hinge
angle, strut spin).  A bushed universal joint (a link's chassis end, the inner
tie-rod joint) has five, q_m = (t1, t2, t3, a, b) along and about its bushing's
axes (the universal's two axes and their cross product): the third rotation stays
locked as the ideal universal locks it (on a two-ball link nearly the link's own
spin, which moves no mass: a coordinate for it would make M singular).  A
bushing at r (from the chain origin, mount axes) has the generalised deflection

    delta = T q_m,   T = [[I, -[r]x], [0, I]]

(translation of the body point at r to first order in the small rotations, then
the rotation angles: conical 1, conical 2, torsional), potential
sum_i W_i(delta_i) with W_i = 1/2 k_i delta_i^2 (or the integral of the
progressive radial table) and damping force -T^T diag(c) T v_m.  Bushings on the
hinge axis (r along the axis) see no translation from the large hinge rotation
g, so the linearisation is in the small conical angles only.  The rack mounting
is an axial spring on the rack joint towards the commanded rack travel.

Everything here is a function of the joint coordinates alone (no kinematics),
so the potential, its gradient and Hessian are exact and cheap.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pinsusp.corner.assembly import skew
from pinsusp.corner.topologies import topology
from pinsusp.model.elements import JointSpringDamper
from pinsusp.model.tree import spanning_tree
from pinsusp.model.urdf import bushing_joint_names

__all__ = ["BushingForces", "MountElement", "bushing_forces"]


class _Table:
    """A progressive rate: force F(delta), odd, C1 (PCHIP), linear beyond the table."""

    def __init__(self, pts) -> None:
        from scipy.interpolate import PchipInterpolator

        d = np.array([p[0] for p in pts])
        f = np.array([p[1] for p in pts])
        x = np.concatenate([-d[:0:-1], d])
        y = np.concatenate([-f[:0:-1], f])
        self.f = PchipInterpolator(x, y)
        self.df = self.f.derivative()
        self.w = self.f.antiderivative()
        self.dmax, self.fmax = float(d[-1]), float(f[-1])
        self.kend = float(self.df(self.dmax))
        self.wmax = float(self.w(self.dmax) - self.w(0.0))

    def force(self, x: float) -> float:
        a = abs(x)
        if a <= self.dmax:
            return float(self.f(x))
        return float(np.sign(x) * (self.fmax + self.kend * (a - self.dmax)))

    def rate(self, x: float) -> float:
        return float(self.df(x)) if abs(x) <= self.dmax else self.kend

    def energy(self, x: float) -> float:
        a = abs(x)
        if a <= self.dmax:
            return float(self.w(a) - self.w(0.0))
        e = a - self.dmax
        return self.wmax + self.fmax * e + 0.5 * self.kend * e * e

    def native(self) -> dict:
        """The kernel's ``RadialTable``: the PCHIP and its antiderivative as scipy's PPoly.

        Breakpoints ``x``, coefficients ``c`` (4 x (n - 1)) of F and ``wc`` (5 x (n - 1)) of
        its antiderivative W, so that the kernel evaluates the very same polynomials, and the
        constants of the linear extension beyond the table.
        """
        return {"x": np.array(self.f.x, dtype=float), "c": np.array(self.f.c, dtype=float),
                "wc": np.array(self.w.c, dtype=float), "dmax": self.dmax, "fmax": self.fmax,
                "kend": self.kend, "w0": float(self.w(0.0)), "wmax": self.wmax}  # fmt: skip


@dataclass
class MountElement:
    """One bushed mount: its chain's joint indices and its bushings.

    Attributes:
        mount: the description's :attr:`Joint.mount` (``"lower_arm"``, ``"strut_top"``, ...).
        index: the indices in q and v of (t1, t2, t3, a, b, g): 6, or 5 for a bushed
            universal joint (its third rotation stays locked: no ``g``).
        maps: per bushing, T (6 x n, n = len(index)).
        k, c: per bushing, the 6 stiffnesses and dampings.
        tables: per bushing, the radial table or None.
        stiffness: sum T^T diag(k) T (6 x 6; the linear part).
        damping: sum T^T diag(c) T (6 x 6).
    """

    mount: str
    index: np.ndarray
    maps: list
    k: list
    c: list
    tables: list
    stiffness: np.ndarray
    damping: np.ndarray

    @property
    def linear(self) -> bool:
        """No progressive table: V = 1/2 q_m^T K q_m exactly."""
        return all(t is None for t in self.tables)

    kind = "joint_mount"

    def native(self) -> dict:
        """The kernel's description of this mount (``joint_mount``, ``MountSpec`` in kernel.hpp).

        The C++ element does this class's arithmetic in its order (``joint_mount.hpp``): the
        linear mount's ``stiffness`` times q_m, else per bushing T^T F(T q_m) with the radial
        tables' PCHIP (:meth:`_Table.native`), then ``damping`` times v_m.
        """
        bushings = [{"map": np.array(t, dtype=float), "k": np.array(k, dtype=float),
                     "table": None if tab is None else tab.native()}
                    for t, k, tab in zip(self.maps, self.k, self.tables, strict=True)]  # fmt: skip
        return {"kind": self.kind, "index": [int(i) for i in self.index],
                "stiffness": np.array(self.stiffness, dtype=float),
                "damping": np.array(self.damping, dtype=float), "bushings": bushings}  # fmt: skip

    def _nonlinear(self, qm: np.ndarray):
        """(V, dV/dq_m, d2V/dq_m2) with the radial tables."""
        n = len(qm)
        v, g, h = 0.0, np.zeros(n), np.zeros((n, n))
        for t, k, tab in zip(self.maps, self.k, self.tables, strict=True):
            d = t @ qm
            f = k * d
            kk = k.copy()
            e = 0.5 * k * d * d
            if tab is not None:
                for i in (0, 1):
                    f[i], kk[i], e[i] = tab.force(d[i]), tab.rate(d[i]), tab.energy(d[i])
            v += float(e.sum())
            g += t.T @ f
            h += t.T @ (kk[:, None] * t)
        return v, g, h


class BushingForces:
    """Every bushing of a suspension as one force element on the joint coordinates.

    Args:
        mounts: the :class:`MountElement` list.
        rack: (index of the rack joint, stiffness N/m, damping N s/m) or None.
        nv: size of q and v.
    """

    def __init__(self, mounts: list, rack, nv: int) -> None:
        self.mounts = mounts
        self.rack = rack
        self.nv = nv
        #: commanded rack travel s (m): the rack mounting pulls the rack joint towards it.
        self.rack_command = 0.0
        #: the constant Hessian when every bushing is linear (else None)
        self._k_full = None
        if all(m.linear for m in mounts):
            k = np.zeros((nv, nv))
            for m in mounts:
                k[np.ix_(m.index, m.index)] += m.stiffness
            if rack is not None:
                k[rack[0], rack[0]] += rack[1]
            self._k_full = k

    def potential(self, q: np.ndarray, rack_command: float | None = None) -> float:
        """Bushing potential (J) at q."""
        v = 0.0
        for m in self.mounts:
            qm = q[m.index]
            v += 0.5 * float(qm @ m.stiffness @ qm) if m.linear else m._nonlinear(qm)[0]
        if self.rack is not None:
            i, k, _ = self.rack
            s = self.rack_command if rack_command is None else rack_command
            v += 0.5 * k * (q[i] - s) ** 2
        return v

    def gradient_hessian(
        self, q: np.ndarray, rack_command: float | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """dV/dq (N, N m) and d2V/dq2 of the bushing potential, nv and nv x nv."""
        if self._k_full is not None:  # linear: V = 1/2 q^T K q - k_rack s q_rack + const
            g = self._k_full @ q
            if self.rack is not None:
                s = self.rack_command if rack_command is None else rack_command
                g[self.rack[0]] -= self.rack[1] * s
            return g, self._k_full.copy()
        g = np.zeros(self.nv)
        h = np.zeros((self.nv, self.nv))
        for m in self.mounts:
            qm = q[m.index]
            if m.linear:
                gm, hm = m.stiffness @ qm, m.stiffness
            else:
                _, gm, hm = m._nonlinear(qm)
            g[m.index] += gm
            h[np.ix_(m.index, m.index)] += hm
        if self.rack is not None:
            i, k, _ = self.rack
            s = self.rack_command if rack_command is None else rack_command
            g[i] += k * (q[i] - s)
            h[i, i] += k
        return g, h

    def largest_deflection(self, q: np.ndarray) -> tuple[str, float]:
        """(mount, largest translational deflection (m)) over the arm and top-mount bushings."""
        name, big = "", 0.0
        for m in self.mounts:
            qm = q[m.index]
            for t in m.maps:
                d = float(np.max(np.abs((t @ qm)[:3])))
                if d > big:
                    name, big = m.mount, d
        return name, big

    def __call__(self, q: np.ndarray, v: np.ndarray, damper: bool) -> tuple[np.ndarray, float]:
        """Applied joint forces -dV/dq (- damping) and the dissipated power (W)."""
        tau = np.zeros(self.nv)
        power = 0.0
        for m in self.mounts:
            qm = q[m.index]
            gm = m.stiffness @ qm if m.linear else m._nonlinear(qm)[1]
            if damper:
                vm = v[m.index]
                fd = m.damping @ vm
                gm = gm + fd
                power += float(vm @ fd)
            tau[m.index] -= gm
        if self.rack is not None:
            i, k, c = self.rack
            f = k * (q[i] - self.rack_command)
            if damper:
                f += c * v[i]
                power += c * v[i] * v[i]
            tau[i] -= f
        return tau, power

    def rack_element(self) -> JointSpringDamper | None:
        """The rack mounting as the spring-damper on the rack joint towards ``rack_command``.

        The law of :meth:`__call__`'s rack term: f = k (s - q_i) - c q_i' on q_i,
        potential 1/2 k (q_i - s)^2.  None without a rack mounting.
        """
        if self.rack is None:
            return None
        i, k, c = self.rack
        return JointSpringDamper(index=int(i), rate=float(k), damping=float(c),
                                 rest=float(self.rack_command), length_offset=0.0)  # fmt: skip

    def native(self) -> list[dict]:
        """The kernel's descriptions, in this element's summation order.

        One ``joint_mount`` per mount (:meth:`MountElement.native`), then the rack mounting
        as a ``joint_spring_damper`` at the current ``rack_command`` (:meth:`rack_element`).
        A kernel built from them holds that command: build it after setting it.
        """
        out = [m.native() for m in self.mounts]
        rack = self.rack_element()
        if rack is not None:
            out.append(rack.native())
        return out


def _chains(susp):
    """(mount, its chain's joint names, the chain origin's point) of each bushed mount.

    From the description: each tree joint with a :attr:`Joint.mount` that the file
    bushes, in the description's joint order; the chain is the compliant joints
    the URDF adds (:func:`pinsusp.model.urdf.bushing_joint_names`) and then the
    joint's own (ideal) coordinates, the last the torsional rotation; its origin is
    the joint's point, where the URDF puts the chain's links.
    """
    topo = topology(susp.kind)
    points = spanning_tree(topo).points  # tree joint -> its point's internal name
    for j in topo.joints:
        names = bushing_joint_names(j)
        if names and j.name in points and susp.geometry.mount_bushings(j.mount):
            yield j.mount, names + j.coordinates, points[j.name]


def _slider_mount(susp):
    """(index, axial stiffness, axial damping) of a bushed slider (the rack), or None.

    A slider's bushing is an axial spring on its coordinate; None also when a rig
    has locked the joint away (the rack held).
    """
    out = None
    for j in topology(susp.kind).joints:
        if j.type != "slider" or not j.mount or j.coordinates[0] not in susp.joint_q:
            continue
        for b in susp.geometry.mount_bushings(j.mount):
            out = (susp.joint_q[j.coordinates[0]], float(b.stiffness[2]), float(b.damping[2]))
    return out


def bushing_forces(susp) -> BushingForces | None:
    """The bushing force element of a suspension, or None for an ideal-joint model (cached)."""
    cached = susp.__dict__.get("_bushing_forces", False)
    if cached is not False:
        return cached
    g = susp.geometry
    out = None
    if g.bushings:
        mounts = []
        for mount, names, point in _chains(susp):
            bushes = g.mount_bushings(mount)
            index = np.array([susp.joint_q[n] for n in names])
            origin = np.array(g.hardpoints[point])
            axes = np.array(bushes[0].axes)  # rows: radial 1, radial 2, axial ({0})
            maps, ks, cs, tabs = [], [], [], []
            n = len(names)  # 6; 5 for a universal joint (rotations about axes rows 0, 1)
            kk = np.zeros((n, n))
            cc = np.zeros((n, n))
            for b in bushes:
                r = axes @ (np.array(b.point) - origin)
                t = np.eye(6)[:, :n]
                t[:3, 3:] = -skew(r)[:, : n - 3]
                k, c = np.array(b.stiffness), np.array(b.damping)
                tab = _Table(b.radial_table) if b.radial_table else None
                lin_k = k.copy()
                if tab is not None:
                    lin_k[:2] = tab.rate(0.0)
                maps.append(t)
                ks.append(k)
                cs.append(c)
                tabs.append(tab)
                kk += t.T @ (lin_k[:, None] * t)
                cc += t.T @ (c[:, None] * t)
            mounts.append(MountElement(mount, index, maps, ks, cs, tabs, kk, cc))
        out = BushingForces(mounts, _slider_mount(susp), susp.model.nv)
    object.__setattr__(susp, "_bushing_forces", out)
    return out
