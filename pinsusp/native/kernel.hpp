// pinsusp.native._native: the fixed-step RK4 loops of the Pinocchio formulations in C++.
//
// The Python formulations (pinsusp.dynamics.configuration.PinocchioConfiguration and
// pinsusp.dynamics.actuator.PinocchioActuator) define the method; these files run the
// same arithmetic without Python between the Pinocchio calls:
//   - configuration space (configuration.cpp): RK4 on x = [q, v, W] with
//     pinocchio::constraintDynamics, then the projection of pinsusp.dynamics.project
//     (Newton on the cut errors with minimum-norm steps, then v onto the null space of J);
//   - actuator space (actuator.cpp): RK4 on (theta, theta', W), theta the m driven coordinates
//     ((s, y) with a rack, y alone without; m = nv - nc), with the closed-loop kinematics
//     solved at every stage from the step's anchor (second-order predictor, Newton on
//     [eta; s - s*; y - y*]) and the reduction of pinsusp.dynamics.actuator;
//   - the same with m joint coordinates instead, chosen again when the conditioning drops
//     (pinsusp.dynamics.partition);
//   - one-call right-hand side and projection for scipy's adaptive integrator, and the
//     checks of recorded states (residuals, energy, placements);
//   - the K&C sweep's continuation (sweep.cpp, pinsusp.analysis.sweeper.Sweeper.run):
//     predictor, Newton, fold check and the records of every point (pose, Jacobian,
//     J_q_theta, the rig's wheel rate); the robust solves stay in Python.
// The model is rebuilt here joint by joint (same order, so the same idx_q) from the arrays
// that pinsusp.native extracts from the Python pin.Model (model.cpp): any number of 1-DOF
// joints with nq = nv (q lives in R^nv); configuration space takes any mobility, the K&C sweep
// nv = nc + its driven coordinates ((s, y), or y alone without a rack: rack_index < 0), and so
// do the actuator space (theta = the driven coordinates) and the partitioned space.
// The forces are a list of elements described by data
// (ElementSpec: joint spring-damper, spring-damper between two frames with preload,
// vertical tyre against a tabulated road r(t), bilateral or unilateral, bushing, travel stops
// on a joint length or between two frames); the legacy description (ForceSpec) gives the
// slide spring-damper and the flat-road tyre (default_elements).
//
// Split: Model is immutable once built (shared by every run); Solver owns the mutable
// workspace (pin::Data, constraint datas, scratch), one per run, so two runs on two
// threads never share state.  One RK4 step (rk4.hpp) serves both spaces; runs take a
// first_step so Python may step in chunks.  bindings.cpp is the only file that sees Python.
//
// Pinocchio is linked, not compiled here: with PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION the
// algorithms below resolve to the explicit instantiations in the pin wheel's
// libpinocchio_default.so (setup.py).  Arguments are passed as Eigen::VectorXd so that
// the calls match those instantiations.
// SI units throughout (m, rad, kg, N, s).

#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include <pinocchio/multibody.hpp>
#include <pinocchio/constraints.hpp>

namespace pinsusp_native
{
  namespace pin = pinocchio;

  using VectorXd = Eigen::VectorXd;
  using MatrixXd = Eigen::MatrixXd;
  using Vector3d = Eigen::Vector3d;
  using Matrix3d = Eigen::Matrix3d;
  using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using ConstraintModels = PINOCCHIO_STD_VECTOR_WITH_EIGEN_ALLOCATOR(pin::RigidConstraintModel);
  using ConstraintDatas = PINOCCHIO_STD_VECTOR_WITH_EIGEN_ALLOCATOR(pin::RigidConstraintData);
  using Head = VectorXd; // actuator state (theta, theta', W): 2 m + 1

  // Status codes returned to Python (pinsusp.native maps them to exceptions).
  enum Status : int
  {
    OK = 0,
    DIVERGED = 1,          // DivergenceError
    KINEMATICS_FAILED = 2, // SimulationError
    SINGULAR = 3,          // SingularityError
  };

  // What stopped a run (RunResult::reason) and the details it carries (RunResult::values);
  // Python formats the message from them (pinsusp.native.status_error).
  enum Reason : int
  {
    NO_REASON = 0,
    NOT_FINITE = 1,          // {}
    PROJECTION_FAILED = 2,   // {|eta| (m)}
    JACOBIAN_RANK = 3,       // {}
    KINEMATICS = 4,          // {theta (m), joint indices (m)}; -1: theta = driven coordinates
    ACTUATOR_SINGULAR = 5,   // {theta (m), sigma_min, min_singular_value}
    NO_INDEPENDENT_PAIR = 6, // {best sigma_min, min_singular_value, m}
  };

  // Below this error (m) one Newton step is trusted to converge (see
  // pinsusp.dynamics._QUADRATIC_ZONE).
  constexpr double QUADRATIC_ZONE = 1e-8;

  // One joint after the universe, in model order.
  struct JointSpec
  {
    int parent;
    std::string kind; // Pinocchio's shortname(), e.g. "JointModelRX"
    Vector3d axis;    // unaligned joints only
    Matrix3d rotation;
    Vector3d translation; // placement in the parent joint frame
    double mass;
    Vector3d lever;
    Matrix3d inertia;
    std::string name;
    double armature = 0.0; // added to M's diagonal (a massless link: pinsusp.model.massless)
  };

  // A loop closure (CONTACT_3D, LOCAL): the points joint1_placement on joint1 and
  // joint2_placement on joint2 coincide.
  struct CutSpec
  {
    int joint1;
    Matrix3d rotation1;
    Vector3d translation1;
    int joint2;
    Matrix3d rotation2;
    Vector3d translation2;
  };

  // A frame on a joint.
  struct FrameSpec
  {
    int joint;
    Matrix3d rotation;
    Vector3d translation;
  };

  // The chart of the actuator space (pinsusp.model.coordinates): s = q[rack_index],
  // y = z(p8) - p8_reference_z; rack_index < 0: no rack (no steering), y is the only driven
  // coordinate.  The first six fields are the legacy force description
  // (pinsusp.model.forces): coil spring + strut damper on the slide joint, vertical tyre
  // spring + damper at p8; they give the default force elements (default_elements).
  struct ForceSpec
  {
    int slide_index = 0;
    double spring_rest_q = 0, ks = 0, cs = 0, kt = 0, ct = 0;
    double y_free = 0; // p8 height at zero tyre force (world z, m)
    int rack_index = 0;
    double p8_reference_z = 0;
  };

  // A progressive radial rate of a JOINT_MOUNT bushing (pinsusp.model.bushings._Table): the
  // odd force F(delta) as scipy's PPoly of the PCHIP (breakpoints x ascending, coefficients c:
  // 4 x (n - 1) row-major, highest power first, in delta - x_i) and its antiderivative W (wc:
  // 5 x (n - 1)), evaluated as scipy does (interval x_i <= delta < x_{i+1}, ascending powers);
  // beyond |delta| = dmax linear: F = sign(delta) (fmax + kend e), W - w0 = wmax + fmax e +
  // kend e^2 / 2 with e = |delta| - dmax (joint_mount.hpp).
  struct RadialTable
  {
    std::vector<double> x, c, wc;
    double dmax = 0, fmax = 0, kend = 0, w0 = 0, wmax = 0;
  };

  // One bushing of a JOINT_MOUNT: deflection delta = map q_m (6 x n), rates k (6), a radial
  // table for delta_0, delta_1 (empty x: the linear rates k_0, k_1).
  struct MountBushing
  {
    Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 6> map;
    Eigen::Matrix<double, 6, 1> k = Eigen::Matrix<double, 6, 1>::Zero();
    RadialTable table;
  };

  // A bushed mount on n = 6 joint coordinates q_m = q[index] (5: a bushed universal joint,
  // its third rotation locked; pinsusp.model.bushings.MountElement).
  struct MountSpec
  {
    using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
    std::vector<int> index;
    Matrix stiffness, damping; // n x n: sum T^T diag(k) T, sum T^T diag(c) T
    std::vector<MountBushing> bushings;
    bool linear = true; // no radial table: V = 1/2 q_m^T stiffness q_m exactly
  };

  // A force element described by data.  Forces are generalized forces tau (N or N m per joint
  // coordinate); "dampers" switches every c term off or on together.
  struct ElementSpec
  {
    enum Kind : int
    {
      // on joint coordinate `index`: f = k (rest - q_i) + preload - c q_i'
      JOINT_SPRING_DAMPER = 0,
      // between the origins of frames a and b, along the line joining them (L = |p_b - p_a|):
      // f = k (rest - L) + preload - c L' pushes them apart
      FRAME_SPRING_DAMPER = 1,
      // vertical tyre at frame a against a road of height r(t) (world z):
      // f_z = k (rest + r(t) - z_a) - c (z_a' - r'(t)), rest = free height on a flat road;
      // r, r' tabulated every road_dt from t = 0 (empty: flat road at 0), held after the end;
      // between samples the cubic Hermite interpolant of (r, r') and its derivative.
      // With road_dt = h/2 every RK4 stage time of a fixed step h is a sample (off-grid
      // times come only from the landing split of run_configuration).
      // unilateral (pinsusp.ride.forces): with d = z_a - r(t) - rest, in contact (d < 0)
      // f_z = max(0, -k d - c d'), else 0; it dissipates (-k d - f_z) d' (the clipped
      // damper force included), its potential is 1/2 k min(d, 0)^2.
      VERTICAL_TYRE = 2,
      // bushing between frames a and b: wrench on b, in the axes of a, of
      // -K [d; phi] - C [d'; omega] with d = p_b - p_a and phi = log3(R_a^T R_b) in a's axes;
      // stiffness = K diagonal (3 N/m, then 3 N m/rad), damping = C diagonal (N s/m,
      // N m s/rad); the wrench acts on b at its origin and its reaction on a at the same
      // point.  Conservative (tau = -dV/dq, V = 1/2 [d; phi]^T K [d; phi]) when the three
      // rotational stiffnesses are equal; unequal ones make the usual log-coordinate bushing.
      BUSHING = 3,
      // travel stops on the length L = rest + q_i of joint coordinate `index` (the spring
      // length: rest = slide length at q = 0 minus the strut's non-spring length):
      // f = k (bump - L)^2 for L < bump, - k (L - rebound)^2 for L > rebound (along +L, C1 at
      // contact, potential k d^3 / 3, no dissipation); a NaN length is no stop
      // (pinsusp.ride.forces.Stops).
      JOINT_STOP = 4,
      // torsion on the difference phi = q_i - q_j of joint coordinates i = `index` and
      // j = `index_b` (an anti-roll bar's halves, pinsusp.axle.bar.BarElement):
      // f = k (rest - phi) - c phi' on q_i and -f on q_j, potential 1/2 k (phi - rest)^2
      // (vehicle.cpp).
      JOINT_TORSION = 5,
      // JOINT_STOP's law on the length L = |p_b - p_a| + rest between the origins of frames
      // a and b (a spring line's stops: rest = -l7, pinsusp.model.elements.FrameStop):
      // f pushes them apart, tau = (dL/dq) f with dL/dq = (J_b - J_a)^T u; NaN: no stop.
      FRAME_STOP = 7,
      // a bushed mount on the coordinates q_m of its chain (3 prismatic + 3 revolute, or 2
      // revolute for a universal joint; pinsusp.model.bushings.MountElement):
      // tau[index] -= dV/dq_m + damping q_m', V = 1/2 q_m^T stiffness q_m when linear, else
      // the sum over its bushings of sum_j W_j(delta_j), delta = map q_m, W_j = 1/2 k_j
      // delta_j^2 or the radial table's integral for j = 0, 1; it dissipates
      // q_m'^T damping q_m' (joint_mount.hpp).
      JOINT_MOUNT = 8,
    };
    int kind = JOINT_SPRING_DAMPER;
    int index = 0;
    int index_b = 0; // JOINT_TORSION
    FrameSpec frame_a{}, frame_b{};
    double k = 0, c = 0, rest = 0, preload = 0;
    double road_dt = 0;
    std::vector<double> road_z, road_zdot;
    bool unilateral = false; // VERTICAL_TYRE
    double bump = std::numeric_limits<double>::quiet_NaN();    // JOINT_STOP, FRAME_STOP (m)
    double rebound = std::numeric_limits<double>::quiet_NaN(); // JOINT_STOP, FRAME_STOP (m)
    Eigen::Matrix<double, 6, 1> stiffness = Eigen::Matrix<double, 6, 1>::Zero();
    Eigen::Matrix<double, 6, 1> damping = Eigen::Matrix<double, 6, 1>::Zero();
    MountSpec mount; // JOINT_MOUNT
  };

  // r(t), r'(t) of an element's tabulated road (model.cpp; the vertical tyres' input)
  void road(const ElementSpec & s, double t, double & r, double & rdot);

  // The elements of the legacy description, in the order that keeps its arithmetic:
  // the slide spring-damper, then the tyre at p8 on a flat road.
  std::vector<ElementSpec> default_elements(const ForceSpec & forces, const FrameSpec & p8);

  // An element as built in the model (frames added to it).
  struct Element
  {
    ElementSpec spec;
    pin::FrameIndex a = 0, b = 0;
  };

  // The multibody system, immutable once built.
  struct Model
  {
    Model(
      const std::vector<JointSpec> & joints,
      const std::vector<CutSpec> & cuts,
      const FrameSpec & p8,
      const Vector3d & gravity,
      const ForceSpec & forces,
      bool damper,
      double baumgarte_kp,
      double baumgarte_kd,
      const std::vector<ElementSpec> & elements,
      bool road_state = false);

    pin::Model pin;
    ConstraintModels cuts;
    std::vector<std::pair<pin::FrameIndex, pin::FrameIndex>> cut_frames;
    pin::FrameIndex p8 = 0;
    ForceSpec forces;
    std::vector<Element> elements;
    bool damper;
    // The ride's configuration state (pinsusp.ride.simulate.RideFormulation):
    // x = [q, v, W, W_road, t] with W_road' = sum of the tyres' F r'(t) and t' = 1.
    bool road_state = false;
    int nv = 0, nc = 0;

    // The driven coordinates of the closure system: (s, y) with a rack, y alone without.
    int driven() const { return forces.rack_index >= 0 ? 2 : 1; }
    // nv = nc + driven(): the closure system [cuts; (rack); y] is square (the K&C sweep).
    bool square() const { return nc + driven() == nv; }
    // nv = nc + 2 with a rack (the report's corners).
    bool two_dof() const { return nc + 2 == nv && forces.rack_index >= 0; }
    // The mobility m = nv - nc: the size of theta in the actuator spaces (square() for them).
    int mobility() const { return nv - nc; }

    // The state layout of configuration space: x = [q, v, W] (road_state: [q, v, W, W_road, t]).
    Eigen::Index configuration_size() const { return 2 * nv + (road_state ? 3 : 1); }

    // The state layout of the actuator spaces, defined here only (pack/unpack and Python's
    // Kernel.layout read it), m = mobility(): [head (theta, theta', W: 2 m + 1) | anchor q_a,
    // theta_a (m), thetad_a (m), J (nv x m, row-major), Jdot, der (theta'', P: m + 1)],
    // partitioned states end with (the m joint indices, sigma_ref).  Each field is the segment
    // [start, start + size).
    struct ActuatorLayout
    {
      Eigen::Index head, q, theta, thetad, jqt, jdot, der, pair, size;
    };
    ActuatorLayout actuator_layout(bool partitioned) const
    {
      const Eigen::Index m = mobility();
      ActuatorLayout l;
      l.head = 0;
      l.q = 2 * m + 1;
      l.theta = l.q + nv;
      l.thetad = l.theta + m;
      l.jqt = l.thetad + m;
      l.jdot = l.jqt + m * nv;
      l.der = l.jdot + nv;
      l.pair = l.der + m + 1;
      l.size = l.pair + (partitioned ? m + 1 : 0);
      return l;
    }
    Eigen::Index state_size(bool partitioned) const { return actuator_layout(partitioned).size; }
  };

  // A fixed-step run: the recorded states (one per row), their step numbers, the steps done,
  // the status and, on failure, its time, reason and details.
  struct RunResult
  {
    RowMatrixXd states;
    std::vector<int> steps;
    int done = 0;
    int code = OK;
    double t = 0.0;
    int reason = NO_REASON;
    std::vector<double> values;
  };

  // pinsusp.dynamics.actuator.Reduction.terms at one state.
  struct Terms
  {
    MatrixXd jqt;  // nv x m
    VectorXd jdot; // nv
    VectorXd v;    // nv
    VectorXd theta_dd;
    double power = 0.0;
    MatrixXd m_theta;
    VectorXd vel_term, g_theta, tau_theta;
  };

  // One driven coordinate of the actuator space for any mobility
  // (pinsusp.dynamics.driven.DrivenRow): q[index] when index >= 0, else the world z of
  // `point` (in joint `joint`'s frame) less `offset`.
  struct DrivenRow
  {
    int index = -1;
    int joint = 0;
    Vector3d point = Vector3d::Zero();
    double offset = 0.0;
  };

  // The actuator-space anchor: the step's start and its first-order kinematics.
  struct Anchor
  {
    VectorXd q; // configuration at the step's start
    VectorXd theta, thetad;
    MatrixXd jqt; // nv x m
    VectorXd jdot;
    VectorXd der;            // theta'', P at the anchor
    std::vector<int> pair;   // partitioned: theta = q[pair]; empty: the driven coordinates
    double sigma_ref = 0.0;  // partitioned: sigma_min(A) when the pair was chosen
  };

  // ---- K&C sweep (sweep.cpp): the continuation of pinsusp.analysis.sweeper.Sweeper.run ----
  // The constants of one sweep: the knuckle joint whose pose and Jacobian are recorded, the
  // rig's M g (N, the Python model's total mass times -g_z), the residual tolerance (m) and
  // the largest target step the fast path takes (m).
  struct SweepSpec
  {
    int joint_id = 1;
    double mass_g = 0.0;
    double tol = 1e-12;
    double max_step = 0.01;
  };

  // Why Solver::sweep returned.
  enum SweepStatus : int
  {
    SWEEP_DONE = 0,     // every target recorded
    SWEEP_ROBUST = 1,   // the fast path failed at `next`: Python solves it and calls again
    SWEEP_SINGULAR = 2, // the closure system is singular at the given start point `next`
  };

  struct SweepStop
  {
    int status = SWEEP_DONE;
    int next = 0;  // first target not recorded
    int sign0 = 0; // sign of det A at the sweep's first point (+1 / -1)
  };

  // The rows Solver::sweep writes (views of Python's arrays, one row per target):
  // q (n x nq), knuckle pose (n x 16: the 4 x 4 homogeneous matrix, row-major), its
  // LOCAL_WORLD_ALIGNED joint Jacobian (n x 6 nv: 6 x nv row-major), J_q_theta
  // (n x 2 nv: nv x 2 row-major, columns d/ds and d/dy) and the rig's wheel rate (n, N/m).
  struct SweepRows
  {
    Eigen::Ref<RowMatrixXd> q, pose, jacobian, x;
    Eigen::Ref<VectorXd> rate;
  };

  // What a several-tyre run (the four-post ride) computed at each step's start, kept by the
  // Python Kernel between its calls so that vehicle_records reads it instead of redoing the
  // same arithmetic: a step starts at the state the last step recorded, at the same q, v and
  // t (to the rounding of the recorded times), so its first RK4 stage is that row's
  // acceleration and tyre forces, and the projection that ended the last step leaves its
  // |eta| and |J v| at it; the checks pass (records) adds that row's H.  Entries are
  // found by step number round(t / dt) and must match the bits of (q, v) (a 64-bit hash);
  // anything else is recomputed.
  struct StageCache
  {
    struct Entry
    {
      double t = 0.0;                  // the stage's time (s)
      std::uint64_t key = 0;           // StageCache::hash of (q, v)
      VectorXd a;                      // acceleration()
      std::vector<double> tyre_forces; // per element, as Solver::tyre_forces_
      bool has_h = false;              // the checks pass's H = T + V (J) at (q, v, h_t)
      double h_t = 0.0, h = 0.0;
      bool has_checks = false;         // the projection's |eta| (m) and |J v| (m/s) at (q, v)
      double e_norm = 0.0, jv_norm = 0.0;
    };
    static constexpr size_t MAX_ENTRIES = 200000; // ~0.5 kB each at nv 31: 200 s at 1 ms
    std::mutex mutex;
    double dt = 0.0;
    std::unordered_map<long, Entry> entries; // by step number
    static std::uint64_t hash(const VectorXd & q, const VectorXd & v);
    // The entry of step `step` for (q, v) (key) at time t, emptied when it held another
    // state, or nullptr when full; hold `mutex`.
    Entry * slot(long step, std::uint64_t key, double t);
    // The entry at time t (within t_tol) whose key is (q, v)'s, or nullptr; hold `mutex`.
    Entry * find(double t, std::uint64_t key, double t_tol);
    // How far a recorded time (k dt rounded to dt's decimals) may be from the run's k dt:
    // 16 ulp of max(|t|, dt).
    double time_tol(double t) const
    {
      return 16.0 * std::numeric_limits<double>::epsilon() * std::max(std::abs(t), dt);
    }
  };

  // The algorithms on one model with their own workspace.  Not thread safe itself: use one
  // Solver per thread (they are cheap: one pin::Data).
  class Solver
  {
  public:
    explicit Solver(const Model & model);

    // ---- forces and closure (model.cpp) -------------------------------------------------
    // tau of the force elements at time t (gravity excluded) and the power their dampers
    // dissipate (W).
    double forces(
      const VectorXd & q, const VectorXd & v, VectorXd & tau, bool dampers, double t = 0.0);
    // energy + their potential energy at time t (J), added element by element.
    double potential(const VectorXd & q, double t = 0.0, double energy = 0.0);
    // e (stacked c1Mc2.translation) and J (getConstraintsJacobian) at q.
    void closure_error(const VectorXd & q, VectorXd & e, MatrixXd & jac);
    // pinsusp.dynamics.project; returns false with a reason (and its |eta| value) on failure.
    bool project(
      VectorXd & q, VectorXd & v, double position_tol, double velocity_tol, int max_iter,
      int & reason, double & value, bool * changed = nullptr);

    // ---- configuration space (configuration.cpp) ---------------------------------------
    double acceleration(const VectorXd & q, const VectorXd & v, VectorXd & a, double t = 0.0);
    const VectorXd & lambda() const { return lambda_; }
    // sum over the tyres of F r'(t) (W) at the last forces() call: the road's power.
    double road_power() const { return road_power_; }
    // dx/dt of x = [q, v, W] (ride: [q, v, W, W_road, t]) at time t into out (sized), with
    // a (nv) the acceleration workspace: [v, q'', P] (ride: and the road's power, 1).
    void state_rate(const VectorXd & x, double t, VectorXd & a, VectorXd & out);
    // The same, allocated: what one-call rhs users (scipy's adaptive integrator) get.
    VectorXd rhs(double t, const VectorXd & x);
    // n_steps RK4 steps from x0 at t = first_step * dt (chunks: pass the steps already done).
    RunResult run_configuration(
      const VectorXd & x0, int n_steps, double dt, int every, bool projection,
      double position_tol, double velocity_tol, long first_step = 0);
    // The first unilateral VERTICAL_TYRE element, or nullptr.
    const Element * unilateral_tyre() const;
    // Its deflection d = z_a - r(t) - rest (m) at q, time t (forward kinematics included).
    double tyre_deflection(const Element & el, const VectorXd & q, double t);
    // The landing split of a step [t0, t1] whose deflection d of the unilateral tyre `el`
    // changes sign (a landing, d > 0 to d < 0, or a lift-off; pinsusp.ride.formulation
    // RideFormulation._landing_step, the same arithmetic): the time t0 + tau* of d = 0 by the
    // Illinois method on trial RK4 steps of size tau from x (the tyre held on the start's
    // side), then x advanced t0 -> t0 + tau* (held so) and t0 + tau* -> t1 (held on the
    // end's side).  Returns false (x unchanged) when the held trial over the whole step
    // shows no sign change.
    template<class Rhs>
    bool landing_step(
      const Element & el, VectorXd & x, double t0, double t1, double dt, Rhs && f,
      VectorXd & k1, VectorXd & k2, VectorXd & k3, VectorXd & k4, VectorXd & xs);
    // The unilateral tyre's contact override: 0 by the deflection's sign (d >= 0 airborne),
    // -1 held airborne, +1 held in contact (the landing split's sub-steps).
    int contact_mode = 0;
    // ---- several unilateral tyres (vehicle.cpp, pinsusp.vehicle.landing) ----------------
    // Per element (empty: contact_mode for every tyre): the override of each unilateral tyre.
    std::vector<int> tyre_modes;
    // The Python Kernel's cache of each step's first stage (nullptr: none; StageCache).
    StageCache * stage_cache = nullptr;
    // The unilateral VERTICAL_TYRE elements, in element order.
    std::vector<const Element *> unilateral_tyres() const;
    // Their deflections d = z_a - r(t) - rest (m) at q, time t (one forward kinematics;
    // placed: data_.oMi is already at q, e.g. the projection's last Jacobians were there).
    void tyre_deflections(
      const VectorXd & q, double t, std::vector<double> & out, bool placed = false);
    // The RK4 step [t0, t0 + dt] from x, whose plain step changed the sign of a unilateral
    // tyre's deflection (d0: at x, t0), split at every landing or lift-off
    // (pinsusp.vehicle.landing.split_step, the same arithmetic); x becomes the step's end.
    void split_step(VectorXd & x, double t0, double dt, const std::vector<double> & d0);
    // Per row of (Q, V) at time ts[i]: the accelerations (nv), then per VERTICAL_TYRE element
    // its force (N, up), its road height r(t) (m) and its frame's z in the frame of joint
    // `joint` (m), then H = T + V (J): n x (nv + 3 n_tyres + 1).
    RowMatrixXd vehicle_records(
      const RowMatrixXd & qs, const RowMatrixXd & vs, const std::vector<double> & ts,
      int joint);
    // ts: the time of each row (empty: t = 0), for time-dependent potentials.
    RowMatrixXd records(
      const RowMatrixXd & qs, const RowMatrixXd & vs, int knuckle_joint,
      const std::vector<double> & ts = {});
    // Per row of (Q, V) at time ts[i]: the tyres' force (N, up; the sum of the
    // VERTICAL_TYRE elements) and the accelerations a (nv) of acceleration(): n x (1 + nv).
    RowMatrixXd dynamics_records(
      const RowMatrixXd & qs, const RowMatrixXd & vs, const std::vector<double> & ts);

    // ---- actuator space (actuator.cpp) ---------------------------------------------------
    void closure_system(const VectorXd & q, double s, double y, VectorXd & r, MatrixXd & a);
    void terms(
      const VectorXd & q, const MatrixXd & a, const VectorXd & thetad, Terms & out,
      bool p8_row = true, double t = 0.0);
    Terms terms_at(const VectorXd & q, const VectorXd & thetad, double t = 0.0);
    // sigma_min of a square A: sqrt of the least eigenvalue of A^T A (the singularity check).
    double smallest_singular_value(const MatrixXd & a);
    RunResult run_actuator(
      const VectorXd & x0, int n_steps, double dt, int every, double tol,
      double min_singular_value, double switch_ratio, long first_step = 0,
      const std::vector<DrivenRow> & driven = {});

    // ---- K&C sweep (sweep.cpp) -----------------------------------------------------------
    // Records target k0 at q_start (a point on the manifold at that target) and continues
    // through targets k0 + 1 .. n - 1 (n x 2 of (s, y), m) as Sweeper.run: second-order
    // predictor from the recorded J_q_theta of the two previous points, at most 4 residual
    // evaluations (3 Newton steps) to spec.tol, the LU of A = d[cuts; rack; z_p8]/dv with the
    // fold check sign(det A) == sign0 (sign0 = 0: taken at k0).  Stops at the first target
    // the fast path cannot take (SWEEP_ROBUST): rows before `next` are written.
    SweepStop sweep(
      const RowMatrixXd & targets, int k0, const VectorXd & q_start, int sign0,
      const SweepSpec & spec, SweepRows & out);

  private:
    void sweep_record(
      int k, const VectorXd & q, const Eigen::PartialPivLU<MatrixXd> & lu,
      const SweepSpec & spec, SweepRows & out);
    void drift(const VectorXd & q, const VectorXd & v, VectorXd & out, bool p8_row);
    void partition_system(
      const VectorXd & q, const std::vector<int> & pair, const VectorXd & theta, VectorXd & r,
      MatrixXd & a);
    double best_partition(const VectorXd & q, std::vector<int> & best, MatrixXd & best_a);
    // [-e; rows(q) - theta] and A for the driven rows driven_ (actuator.cpp).
    void driven_system(const VectorXd & q, const VectorXd & theta, VectorXd & r, MatrixXd & a);
    std::vector<DrivenRow> driven_; // run_actuator's rows (empty: (s, y), or a partition)
    void stage_system(
      const VectorXd & q, const Anchor & an, const VectorXd & theta, VectorXd & r,
      MatrixXd & a);
    bool configuration(
      const Anchor & an, const Head & head, double tol, VectorXd & q, MatrixXd & a);
    void make_anchor(
      const VectorXd & q, const MatrixXd & a, const Head & head, Anchor & an, double t);
    double element_force(
      const Element & el, const VectorXd & q, const VectorXd & v, VectorXd & tau, bool dampers,
      double t);
    // project()'s closure error and J J^T (model.cpp): on a four-post model (kkt_)
    // closure_error's e_ and jc_ at q with each cut's columns on its own support only
    // (cut_system) and J J^T summed cut pair by cut pair on shared columns (gram_cuts,
    // kkt_pairs_), no allocation; else the dense forms.
    void closure_at(const VectorXd & q);
    bool factor_gram();
    void cut_system(const VectorXd & q);
    bool gram_cuts();
    MatrixXd gram_m_;
    VectorXd gram_x_, jv_, rate_q_, rate_v_, jz_, g_, proj_q_, proj_v_;
    // A VERTICAL_TYRE frame's world z, the z row of its Jacobian in jz_ (model.cpp).
    double tyre_row(const VectorXd & q, const Element & el);
    // frame f's LOCAL_WORLD_ALIGNED linear Jacobian rows into jac's top rows (model.cpp).
    void frame_linear_rows(pin::FrameIndex f, pin::Data::Matrix6x & jac);
    // p_b - p_a (world) of a line element's frames, with their Jacobians in jac6_, jac6b_
    // (with jacobians_at_q_ only their linear rows).
    Vector3d line_vector(const VectorXd & q, const Element & el);
    VectorXd pack(const Head & head, const Anchor & an) const;
    void unpack(const VectorXd & x, Head & head, Anchor & an) const;

    const Model & m_;
    const pin::Model & model_;
    pin::Data data_;
    ConstraintDatas cdatas_;
    int nv_, nc_;
    pin::Data::Matrix6x jac6_, jac6b_;
    MatrixXd jc_;
    VectorXd e_, tau_, zero_, drift_;
    Eigen::LLT<MatrixXd> gram_;
    Eigen::PartialPivLU<MatrixXd> lu_;
    Eigen::SelfAdjointEigenSolver<MatrixXd> eig_;
    MatrixXd ata_;
    double road_power_ = 0.0;
    double tyre_force_ = 0.0; // sum of the VERTICAL_TYRE forces at the last forces() call
    std::vector<double> tyre_forces_; // per element: its VERTICAL_TYRE force at that call
    // configuration.cpp: the closed-loop acceleration as a dense KKT solve (every cut a
    // CONTACT_3D in LOCAL without Baumgarte terms; else pin::constraintDynamics)
    void init_kkt();
    // The LOCAL_WORLD_ALIGNED Jacobian of frame f at q for the force elements: from data_.J
    // when jacobians_at_q_ (acceleration() after crba), else computed.
    void frame_jacobian(const VectorXd & q, pin::FrameIndex f, pin::Data::Matrix6x & jac);
    bool jacobians_at_q_ = false;
    bool tree_factor();
    void world_bias(const VectorXd & v);
    void tree_solve_lt(double * b) const;
    void tree_solve_l(double * x) const;
    bool kkt_ = false;
    struct CutColumn
    {
      Eigen::Index col;
      int sign; // +1: on joint1's support only, -1: joint2's only, 0: both
    };
    std::vector<std::vector<CutColumn>> cut_cols_;
    std::vector<int> kkt_par_; // per row of v: its parent row in the tree (-1: none)
    // per pair of cuts (k <= l) the rows of v both cuts' columns of L^-T J^T may fill (the
    // corners' cuts share only the body's rows): Y^T Y from these rows alone
    struct CutPair
    {
      Eigen::Index k, l;
      std::vector<Eigen::Index> rows;
    };
    // out(r, c) = sum over the pair's shared indices i of at(r, i) at(c, i), for the 3 x 3
    // block of each cut pair (l, k), lower triangle (r >= c) only: J J^T (at = J's entries)
    // and Y^T Y (at = Y's, transposed) on the entries two cuts may both fill.
    template <class At>
    static void pair_products(const std::vector<CutPair> & pairs, At at, MatrixXd & out)
    {
      for (const auto & pr : pairs)
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
          {
            const Eigen::Index r = 3 * pr.l + i, c = 3 * pr.k + j;
            if (r < c)
              continue;
            double sum = 0.0;
            for (const Eigen::Index shared : pr.rows)
              sum += at(r, shared) * at(c, shared);
            out(r, c) = sum;
          }
    }
    std::vector<CutPair> kkt_pairs_;
    MatrixXd kkt_l_, kkt_jt_, kkt_d_; // M = L^T L with L's tree sparsity, L_ki in (i, k)
    VectorXd kkt_f_, kkt_rhs_, lambda_;
    Eigen::LLT<MatrixXd> kkt_dl_;
  };

  RowMatrixXd stack_rows(const std::vector<VectorXd> & rows, Eigen::Index cols);

} // namespace pinsusp_native
