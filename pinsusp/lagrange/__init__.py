"""The report's Lagrangian formulation in its own coordinates, independent of Pinocchio.

This module implements Chapter 2 of the report (Eqs. 2.2-2.18) for the two
suspensions with the bodies and force elements of ``docs/model.md``, in the
report's coordinates (:mod:`pinsusp.corner.report`):

- MPS, 11: ``q = [theta, l2, c1, c2, c3, s, x, y, z, beta, gamma]``
- DWB, 14: ``q = [theta, psi, c1, c2, c3, s, x, y, z, beta, gamma, l8, delta1, delta2]``

except that the knuckle orientation is *re-centred* (``docs/model.md``, "A
singularity of the report's coordinates"): ``q[2:5]`` holds Rodrigues
parameters c' relative to a reference orientation ``R_ref`` (a constant 3x3
rotation, the *chart*), so that the knuckle rotation is
``0_2R = R_ref @ rodrigues(c')``.  With ``R_ref = I`` the chart coordinates
are exactly the report's.  :meth:`LagrangeModel.recentre` replaces R_ref by the
current orientation (c' = 0) and maps the velocities through the knuckle's
angular velocity; the time integrators call it between steps whenever
``|c'| > 1``.  Report coordinates for output: :meth:`LagrangeModel.to_report_q`
(c may be +-inf at 180 degrees; never clipped).

Bodies (``docs/model.md#bodies``; positions in {0}, COM = centre of mass):

- lower arm: m1 at p1/2, inertia carried by Rz(theta - theta_d);
- DWB upper arm: m1 at (o2 + p2)/2, inertia carried by R1 Rz(psi - psi_d) R1^T;
- knuckle with steering arm: m2 at the length-weighted COM of the knuckle
  segment and the steering arm, table inertia about that COM (no parallel-axis
  terms for the parts); the wheel: m5 at the wheel centre, rigidly fixed to the
  knuckle (same angular velocity, inertia carried by Q2 = R2 R2_d^T);
- tie rod: m4 at (p4 + p5)/2, rotation Ry(beta) Rz(gamma);
- MPS strut tube: m3 point mass fixed to the upper strut body (pivots about o2,
  does not slide): o2 - ((l2_d - l7)/2) X2;
- DWB spring leg: m3 point mass at p7 + (l7/2) u and m6 point mass at
  o3 - ((l8_d - l7)/2) u.

The COM of each body is written through the report's coordinates of its own
kinematic chain, as the report's potentials (Eqs. 3.7-3.11) do: the wheel
centre is ``p8_table + (x, y, z) + R Q2 e_Y`` (p8 from the coordinates x, y, z),
the MPS strut tube ``p1 + (l2 - (l2_d - l7)/2) X2`` (o2 = p1 + l2 X2 on the
constraint manifold), the DWB upper leg mass ``p7 + (l8 - (l8_d - l7)/2) u``
(o3 = p7 + l8 u).  On the constraint manifold these are the points above; off
it they make every coordinate carry inertia, so M is positive definite in all
n coordinates (the constrained motion depends only on the Lagrangian restricted
to the manifold, Hamilton's principle on it, so this choice does not change the
motion, only the multipliers).

Forces: gravity (g along -Y0), spring V = 1/2 ks (L - l0)^2 with L = l2 - l7
(MPS) or l8 - l7 (DWB), tyre V = 1/2 kt (y - m5 g / kt)^2; damped runs add
-cs dL/dt along the strut and -ct dy/dt on y.

Derivation.  The loop closures eta(q) are :func:`pinsusp.corner.report.eta` (Eqs.
3.2-3.6, 4.4-4.14, Appendix A), evaluated symbolically with sympy.  The knuckle
rotation enters every expression linearly through its nine entries
``W = R_ref rodrigues(c')``; the expressions are derived in the symbols
(q, W, dW/dc', d2W/dc'^2) with the chain rule, and the (small, exact)
derivatives of the Rodrigues map are evaluated numerically.  The angular
velocity of the knuckle is ``vee(dW/dt W^T)`` (equal to
``R_ref 2 (c'_dot + c' x c'_dot) / (1 + c'.c')``).  Everything is compiled with
``sympy.lambdify(..., cse=True)`` at :func:`build` time (seconds per
suspension: docs/development.md; no generated files; cached per parameter set in the process); M
(Eq. 2.6) and the Christoffel symbols of C (Eq. 2.7) are assembled
numerically from the exact body Jacobians and their exact derivatives.

Formulations for :func:`pinsusp.dynamics.integrators.run`: :class:`LagrangeConfiguration`
(Eq. 2.2 solved for q'' and lambda) and :class:`LagrangeActuator` (Eqs.
2.12-2.18, the report's Method 2 with the passive coordinates solved at every
Runge-Kutta stage).  The actuator formulation stops with a
:class:`~pinsusp.errors.SingularityError` when the smallest singular value
sigma_min of ``[J_eta; ds/dq; dy/dq]`` falls below ``min_singular_value``
(default :data:`DEFAULT_MIN_SINGULAR_VALUE` = 5e-3).  sigma_min is evaluated
in the report's coordinates with the knuckle chart centred at the current
orientation (:meth:`LagrangeModel.sigma_min`), so it depends on the
configuration only.  With 5e-3 the MPS actuator-space runs stop just before the
steering dead centre, before the stage solve can fail at the fold (which a threshold
of 1e-3 does not prevent in the damped run), and the DWB runs stay far above it
(docs/validation.md, "Actuator space at the MPS dead centre", measures sigma_min along the
free falls and the stops, with the script).
"""

from __future__ import annotations

from pinsusp.lagrange.formulations import LagrangeActuator, LagrangeConfiguration
from pinsusp.lagrange.model import (
    DEFAULT_MIN_SINGULAR_VALUE,
    KINDS,
    RECENTRE_THRESHOLD,
    STABILISATIONS,
    LagrangeModel,
    build,
)
from pinsusp.lagrange.rodrigues import knuckle_angular_velocity_matrix, rodrigues_derivatives

__all__ = [
    "DEFAULT_MIN_SINGULAR_VALUE",
    "KINDS",
    "RECENTRE_THRESHOLD",
    "STABILISATIONS",
    "LagrangeActuator",
    "LagrangeConfiguration",
    "LagrangeModel",
    "build",
    "knuckle_angular_velocity_matrix",
    "rodrigues_derivatives",
]
