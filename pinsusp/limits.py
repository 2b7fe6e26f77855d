"""The limits and fixed settings that both the library and the command line state.

Each is defined here once: the library's checks
(:func:`pinsusp.dynamics.integrators.validate_times`,
:func:`pinsusp.ride.simulate.check_ride_times`, :func:`pinsusp.analysis.kc.run_kc`)
and the command line's parser and ``--help`` read them from this module, which
imports only :mod:`math` (no numpy), so that building the parser stays quick.
"""

from __future__ import annotations

import math

__all__ = [
    "COMPLIANCE_FRICTION",
    "COMPLIANCE_TRAIL",
    "CORNER_LOAD_MAX",
    "ENERGY_BALANCE_BOUND_PERCENT",
    "KC_MAX_POINTS",
    "KC_RACK_DEFAULT",
    "KC_TRAVEL_DEFAULT",
    "MASSLESS_ARMATURE",
    "MAX_EVERY",
    "MAX_HALF_TRACK",
    "MAX_PLAUSIBLE_TYRE_DAMPING",
    "MAX_STEPS",
    "MAX_STUDY_RUNS",
    "MAX_TYRE_DAMPING",
    "MIN_DT_FRACTION",
    "MJCF_MIN_TIMESTEP",
    "RIDE_DEFAULT_TYRE",
    "RIDE_KEEP_ROWS",
    "RIDE_MAX_DEFAULT_DT",
    "RIDE_MAX_ROWS",
    "RIDE_TYRE_DAMPING",
    "ROAD_MAX_HEIGHT",
    "ROAD_MAX_SPEED",
    "ROAD_MIN_STEPS",
    "SENSITIVITY_STEP_RANGE",
    "SIMULATE_KEEP_ROWS",
    "SPRUNG_MASS_MIN",
    "STEP_POLE_PRODUCT",
    "STOP_LENGTH_MAX",
    "TYRE_RATE_MIN",
    "UNILATERAL_STEP_POLE_PRODUCT",
    "VIEW_SPEED_RANGE",
    "step_for_pole",
]

# --- compliance tests (pinsusp.analysis.compliance) --------------------------------------

#: Friction coefficient of the default load ranges (a dry road's): a tyre passes at most
#: mu F_z at its contact patch, so the forces sweep -mu F_z .. +mu F_z (F_z the static tyre
#: force held as the pad force).
COMPLIANCE_FRICTION = 0.8
#: Pneumatic trail (m) of the default aligning-torque range: -mu F_z t .. +mu F_z t.
COMPLIANCE_TRAIL = 0.03

# --- massless links (pinsusp.model.massless) --------------------------------------------

#: Armature (kg m^2 on a hinge, kg on a slide) given to every coordinate that carries no
#: inertia (a massless tie rod's or spring leg's joints, a massless rack behind a massless
#: tie rod) so that M is positive definite for Pinocchio's ``constraintDynamics``.
#: Small against the smallest real inertia it stands beside: 1/1500 of the 0.1 kg
#: converted Chrono tie rod's 1.5e-3 kg m^2, so it acts as a link of well under 0.1 g; and
#: large enough that the 1/armature pivots keep rounding below it (the error of q'' against
#: the exact KKT solve is linear in the armature down to a rounding floor near 1e-8, which
#: grows as 1/armature below).  docs/model.md ("Massless links") gives the measurements.
MASSLESS_ARMATURE = 1e-6

# --- time stepping (pinsusp.dynamics.integrators) ---------------------------------------

#: The most steps (or adaptive output intervals) a run may have.
MAX_STEPS = 10**9
#: dt below duration x this is refused (more steps than a float time can tell apart).
MIN_DT_FRACTION = 1e-12
#: The largest recording stride ``every`` (steps): a stride beyond the step count
#: records the last state only, so no larger one can be meant.
MAX_EVERY = MAX_STEPS

#: A recorded state whose energy balance error |H + W - H(0) - W(0)| exceeds this
#: percentage of |H(0)| ends a run as diverged (:func:`pinsusp.dynamics.recorder.divergence`;
#: ``simulate --energy-bound`` moves it; docs/validation.md gives the normal runs' values).
ENERGY_BALANCE_BOUND_PERCENT = 1.0

#: Rows ``pinsusp simulate`` keeps in memory for the summary's final state and ``--plots``
#: (evenly thinned; the CSV gets every row, streamed).
SIMULATE_KEEP_ROWS = 20_000

# --- the ride (pinsusp.ride.simulate) ---------------------------------------------------

#: The most rows a ride may record (duration / (dt x every)): its time histories are
#: kept for the metrics, about 100 bytes a row (1e7 rows: 1 GB).
RIDE_MAX_ROWS = 10**7
#: Rows of the ride driver's trajectory kept in memory (evenly thinned; the series keep all).
RIDE_KEEP_ROWS = 20_000
#: The longest default ride step (s): an explicit ``dt`` may be longer.
RIDE_MAX_DEFAULT_DT = 1e-3
#: |lambda| h of the fastest pole at the default ride step.
STEP_POLE_PRODUCT = 0.5
#: |lambda| h of the fastest pole at the default ride step with the unilateral tyre
#: (each landing starts a transient of the tyre mode with the full damper force).
UNILATERAL_STEP_POLE_PRODUCT = 0.25

#: The ride's tyre when none is named: one-sided (a real tyre does not pull the wheel
#: down); ``"bilateral"`` is the report's two-way spring-damper.
RIDE_DEFAULT_TYRE = "unilateral"
#: The rig's tyre damper ct (N s/m) when the model's is above
#: :data:`MAX_PLAUSIBLE_TYRE_DAMPING` (the report's MPS: 8e4 N s/m).  A tyre's own
#: damping is small: its damping ratio on the wheel is about 0.05 (a lecture of the
#: Euromotor course on suspension, "tire damping": "a damping rate of 0.05 is not
#: sufficient for the damping of the wheel masses"), i.e. ct = 0.05 x 2 sqrt(kt m_u) =
#: 283 N s/m for the MPS (kt 2e5 N/m, m_u 40.2 kg) and 344 N s/m for the DWB; Project
#: Chrono's passenger-car tyre data give 2000-3900 N s/m (docs/ride.md cites the files).
#: 500 N s/m is at the low end of that range: damping ratio 0.09 on the MPS wheel.
RIDE_TYRE_DAMPING = 500.0
#: The largest tyre damping (N s/m) the rig takes without a warning.  Above the
#: largest passenger-car value of the data cited at :data:`RIDE_TYRE_DAMPING` (3900 N
#: s/m), and where the tyre alone would damp the wheel hop of a 40 kg wheel near
#: critically (ct / (2 sqrt(kt m_u)) = 0.88 on a 2e5 N/m tyre, 0.72 on 3e5 N/m) while a
#: tyre's own damping ratio is about 0.05; the report's 8e4 N s/m is 16 times this.
MAX_PLAUSIBLE_TYRE_DAMPING = 5000.0

#: The smallest sprung mass (kg) a post rig takes (``--sprung-mass``, ``[rig] sprung_mass``):
#: a quarter of a Formula Student car is about 60 kg, of a passenger car 250-500 kg; below
#: 1 kg the rig is a wheel on a massless body (``--fixed-body`` is the rig without one).
SPRUNG_MASS_MIN = 1.0

#: The largest tyre damping ct (N s/m) a rig accepts: 200 times the plausible bound of
#: :data:`MAX_PLAUSIBLE_TYRE_DAMPING` (above which a warning is given),
#: 12.5 times the report's 8e4 N s/m.  On a 40 kg wheel it is a pole at ct / m_u = 2.5e4
#: 1/s, a default step of 2e-5 s; larger values only shrink the step towards nothing.
MAX_TYRE_DAMPING = 1e6

#: The longest travel-stop length (m, ``--bump-stop``, ``--rebound-stop``, ``[rig]
#: bump_stop_length``/``rebound_stop_length``: a spring's or a damper's length): a passenger
#: car's strut or spring leg is 0.3-0.6 m long, a heavy truck's about 1 m; at 5 m no road
#: vehicle's (at 1e300 m the stop force k d^2 overflowed to inf and the statics met NaN).
STOP_LENGTH_MAX = 5.0

#: The largest road height (m): a step's or bump's height, a sine's or chirp's amplitude.
#: A kerb is 0.1-0.15 m and a test-track pothole well under 0.3 m; beyond 1 m a corner's
#: wheel travel (0.1-0.3 m) and tyre (0.1 m section height) have long run out.
ROAD_MAX_HEIGHT = 1.0
#: The fastest road crossing speed (m/s): 150 m/s is 540 km/h, above any road car's top speed.
ROAD_MAX_SPEED = 150.0
#: The fewest steps a road's shortest feature (a bump's passage, a step's rise, the period
#: of a sine or a chirp's highest frequency) may span: at fewer the step cannot follow the
#: road (2 steps a period is the Nyquist rate of the sampled input).
ROAD_MIN_STEPS = 2

# --- other engines and files (pinsusp.export, pinsusp.corner.chrono, pinsusp.viz) ------

#: The shortest MuJoCo time step ``pinsusp export --timestep`` writes (s): 1/333 of the
#: bushed MacPherson corner's default RK4 step (1/3 ms, ``pinsusp simulate``) and 1/2000
#: of the default connect time constant (solref 0.002 s); a shorter step resolves
#: no faster motion of a corner, only makes a simulated second cost more than 1e6 steps
#: (1e-300 s would make it 1e300 steps).
MJCF_MIN_TIMESTEP = 1e-6
#: The smallest tyre vertical rate ``pinsusp convert --tyre-rate`` takes (N/m): a
#: passenger car's is 1.5e5-3e5 N/m (Chrono's Fiala tyre 3.1e5); below 1e4 N/m a 1 kN
#: wheel load, a light vehicle's, would deflect it more than 0.1 m, a tyre's section height.
TYRE_RATE_MIN = 1e4
#: The playback speeds ``pinsusp view --speed`` takes (a factor of real time): at 1e-3 the
#: default 2 s free fall plays for 33 min, at 1e3 it is over in 2 ms, within one frame of
#: a 60 Hz display; beyond either no motion can be watched.
VIEW_SPEED_RANGE = (1e-3, 1e3)

# --- K&C sweeps (pinsusp.analysis.kc) ---------------------------------------------------

#: The most points a K&C sweep may have (a few kB and up to 1 ms each: at most ~10 s);
#: every caller (kc, compliance, sensitivity, optimise, study) gets this bound.
KC_MAX_POINTS = 10_000
#: The largest half-track (m, centreline to contact point) of the roll-centre height: a
#: passenger car's is 0.7-0.85 m, a heavy truck's about 1.25 m; beyond 5 m no vehicle.
MAX_HALF_TRACK = 5.0
#: The default wheel-travel range of a K&C sweep (m, from the start pose's y).
KC_TRAVEL_DEFAULT = (-0.08, 0.08)
#: The default rack-travel range of a K&C sweep (m, absolute s).
KC_RACK_DEFAULT = (-0.05, 0.05)

# --- the corner load (pinsusp.analysis.corner_load) -------------------------------------

#: The largest corner load ``--corner-load`` takes (N, the static tyre force at the design
#: ride height; it must be positive): 1e5 N is 10.2 t on one wheel, twice the wheel load of
#: a heavy truck's 10 t single axle (5 t a wheel); a passenger car's is 2.5-7 kN.
CORNER_LOAD_MAX = 1e5


# --- design studies (pinsusp.study.design) ----------------------------------------------

#: The central-difference step h of ``pinsusp sensitivity`` (m; scalars: relative): at least
#: 1e-7 m (1e-4 mm), where the K&C solves' residuals (~1e-12 m) are 1e-5 of h and h is still
#: a billion ulps of a 0.5 m coordinate (at 1e-300 mm every derivative came out 0.0: x + h
#: == x), and below 1e-2 m (10 mm), beyond which it is no local derivative.
SENSITIVITY_STEP_RANGE = (1e-7, 1e-2)

#: The most runs a design study may have (samples, or Sobol' N (2 D + 2), Morris N (D + 1)):
#: its design matrix and table are held in memory, and at a few ms a run 1e7 runs are
#: already days on a workstation's cores.
MAX_STUDY_RUNS = 10**7


def step_for_pole(fastest: float, product: float, longest: float = RIDE_MAX_DEFAULT_DT) -> float:
    """The longest step ``longest / n`` (n = 1, 2, ...) with ``|lambda| h <= product``.

    Args:
        fastest: |lambda| of the fastest pole (1/s).
        product: the largest |lambda| h allowed (:data:`STEP_POLE_PRODUCT`, ...).
        longest: the step when the pole allows it (s); a divisor of it keeps the time grid
            on its multiples.
    """
    return longest / max(1, math.ceil(longest * fastest / product - 1e-9))
