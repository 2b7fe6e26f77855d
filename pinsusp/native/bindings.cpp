// The Python face of the kernel (pinsusp.native._native): argument conversion, the GIL, and
// the tuples pinsusp.native reads.  The numerics live in model.cpp, configuration.cpp and
// actuator.cpp (see kernel.hpp).

#include <limits>
#include <memory>
#include <stdexcept>

#include "axle_sweep.hpp"
#include "kernel.hpp"

#include <pinocchio/config.hpp>

#include <pybind11/pybind11.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

namespace py = pybind11;

namespace pinsusp_native
{
  namespace
  {
    // One Python Kernel: the immutable model and a workspace for the one-call methods
    // (called with the GIL held).  Every run_* and records call builds its own workspace
    // and releases the GIL, so two threads may run the same Kernel at once.
    class PyKernel
    {
    public:
      // joints: one tuple per joint after the universe, in model order:
      //   (parent, shortname, axis, placement rotation, placement translation,
      //    mass, lever, rotational inertia, name[, armature]) (armature: M's diagonal)
      // cuts: (joint1, R1, p1, joint2, R2, p2) per loop closure (CONTACT_3D, LOCAL)
      // p8: (joint, R, p) of the tyre contact point
      // forces: slide_index, spring_rest_q, ks, cs, kt, ct, y_free (p8 height at zero
      //   tyre force, world z), rack_index, p8_reference_z
      // road_state: configuration states are [q, v, W, W_road, t] (the ride's; Model)
      PyKernel(
        const py::list & joints,
        const py::list & cuts,
        const py::tuple & p8,
        const Vector3d & gravity,
        const py::dict & forces,
        bool damper,
        double baumgarte_kp,
        double baumgarte_kd,
        const py::object & elements,
        bool road_state)
      : model_(std::make_shared<const Model>(
          joint_specs(joints), cut_specs(cuts), frame_spec(p8), gravity, force_spec(forces),
          damper, baumgarte_kp, baumgarte_kd,
          elements.is_none() ? default_elements(force_spec(forces), frame_spec(p8))
                             : element_specs(elements.cast<py::list>()),
          road_state))
      , solver_(*model_)
      {
      }

      // (tau, power) of the force elements at (q, v, t), dampers included when `dampers`.
      py::tuple forces(const VectorXd & q, const VectorXd & v, double t, bool dampers)
      {
        VectorXd tau;
        const double power = solver_.forces(q, v, tau, dampers, t);
        return py::make_tuple(tau, power);
      }

      double potential(const VectorXd & q, double t) { return solver_.potential(q, t); }

      int nq() const { return model_->pin.nq; }
      int nv() const { return model_->nv; }
      bool two_dof() const { return model_->two_dof(); }
      bool square() const { return model_->square(); }
      Eigen::Index configuration_size() const { return model_->configuration_size(); }
      Eigen::Index actuator_size(bool partitioned) const
      {
        return model_->state_size(partitioned);
      }

      // {field: (start, stop)} of a state vector: space "configuration", "actuator" or
      // "partitioned" (the layouts of kernel.hpp; Python slices with them).
      py::dict layout(const std::string & space) const
      {
        py::dict d;
        const auto nv = static_cast<Eigen::Index>(model_->nv);
        auto seg = [](Eigen::Index a, Eigen::Index n) { return py::make_tuple(a, a + n); };
        if (space == "configuration")
        {
          d["q"] = seg(0, nv);
          d["v"] = seg(nv, nv);
          d["W"] = seg(2 * nv, 1);
          if (model_->road_state)
          {
            d["W_road"] = seg(2 * nv + 1, 1);
            d["t"] = seg(2 * nv + 2, 1);
          }
          return d;
        }
        if (space != "actuator" && space != "partitioned")
          throw std::invalid_argument("no state space " + space);
        const auto l = model_->actuator_layout(space == "partitioned");
        const Eigen::Index m = model_->mobility();
        d["head"] = seg(l.head, 2 * m + 1);
        d["q"] = seg(l.q, nv);
        d["theta"] = seg(l.theta, m);
        d["thetad"] = seg(l.thetad, m);
        d["J_qtheta"] = seg(l.jqt, m * nv);
        d["Jdot_thetadot"] = seg(l.jdot, nv);
        d["der"] = seg(l.der, m + 1);
        if (space == "partitioned")
          d["pair"] = seg(l.pair, m + 1);
        return d;
      }

      py::tuple acceleration(const VectorXd & q, const VectorXd & v, double t)
      {
        VectorXd a(model_->nv);
        const double power = solver_.acceleration(q, v, a, t);
        return py::make_tuple(a, power, VectorXd(solver_.lambda()));
      }

      py::dict terms(const VectorXd & q, const VectorXd & thetad, double time)
      {
        const Terms t = solver_.terms_at(q, thetad, time);
        py::dict d;
        d["J_qtheta"] = t.jqt;
        d["Jdot_thetadot"] = t.jdot;
        d["M_theta"] = MatrixXd(t.m_theta);
        d["velocity_term"] = VectorXd(t.vel_term);
        d["G_theta"] = VectorXd(t.g_theta);
        d["tau_theta"] = VectorXd(t.tau_theta);
        d["theta_dd"] = VectorXd(t.theta_dd);
        d["v"] = t.v;
        d["power"] = t.power;
        return d;
      }

      // dx/dt of x = [q, v, W] for the adaptive integrator: [v, q'', P].
      VectorXd rhs(double t, const VectorXd & x) { return solver_.rhs(t, x); }

      // pinsusp.dynamics.project on x = [q, v, W]: (x, changed, reason, values); reason 0: ok.
      py::tuple project(const VectorXd & x, double position_tol, double velocity_tol)
      {
        const int nv = model_->nv;
        if (x.size() != model_->configuration_size())
          throw std::invalid_argument("state has the wrong size");
        VectorXd q = x.head(nv), v = x.segment(nv, nv);
        int reason = pinsusp_native::NO_REASON;
        double value = 0.0;
        bool changed = false;
        solver_.project(q, v, position_tol, velocity_tol, 10, reason, value, &changed);
        std::vector<double> values;
        if (reason == pinsusp_native::PROJECTION_FAILED)
          values.push_back(value);
        VectorXd out = x;
        out.head(nv) = q;
        out.segment(nv, nv) = v;
        return py::make_tuple(out, changed, reason, values);
      }

      // RK4 on x = [q, v, W] with stabilisation after each step.
      // Returns (recorded states, recorded step numbers, steps done, status, t, (reason, values)).
      py::tuple run_configuration(
        const VectorXd & x0, int n_steps, double dt, int every,
        const std::string & stabilisation, double position_tol, double velocity_tol,
        long first_step)
      {
        RunResult r;
        {
          py::gil_scoped_release release;
          Solver solver(*model_);
          solver.stage_cache = stage_cache_.get();
          r = solver.run_configuration(
            x0, n_steps, dt, every, stabilisation == "projection", position_tol, velocity_tol,
            first_step);
        }
        return result(r);
      }

      RowMatrixXd records(
        const RowMatrixXd & qs, const RowMatrixXd & vs, int knuckle_joint,
        const std::vector<double> & ts)
      {
        py::gil_scoped_release release;
        Solver solver(*model_);
        solver.stage_cache = stage_cache_.get();
        return solver.records(qs, vs, knuckle_joint, ts);
      }

      // (accelerations, per tyre force, road, frame z in `joint`, H) per row:
      // Solver::vehicle_records.
      RowMatrixXd vehicle_records(
        const RowMatrixXd & qs, const RowMatrixXd & vs, const std::vector<double> & ts,
        int joint)
      {
        py::gil_scoped_release release;
        Solver solver(*model_);
        solver.stage_cache = stage_cache_.get();
        return solver.vehicle_records(qs, vs, ts, joint);
      }

      // (tyre force, accelerations) per row: Solver::dynamics_records.
      RowMatrixXd dynamics_records(
        const RowMatrixXd & qs, const RowMatrixXd & vs, const std::vector<double> & ts)
      {
        py::gil_scoped_release release;
        Solver solver(*model_);
        return solver.dynamics_records(qs, vs, ts);
      }

      // driven: (index, joint, point, offset) per driven coordinate (DrivenRow), or empty.
      py::tuple run_actuator(
        const VectorXd & x0, int n_steps, double dt, int every, double tol,
        double min_singular_value, double switch_ratio, long first_step, const py::list & driven)
      {
        std::vector<DrivenRow> rows;
        for (const auto & item : driven)
        {
          const auto t = item.cast<py::tuple>();
          rows.push_back(DrivenRow{
            t[0].cast<int>(), t[1].cast<int>(), t[2].cast<Vector3d>(), t[3].cast<double>()});
        }
        RunResult r;
        {
          py::gil_scoped_release release;
          Solver solver(*model_);
          r = solver.run_actuator(
            x0, n_steps, dt, every, tol, min_singular_value, switch_ratio, first_step, rows);
        }
        return result(r);
      }

      // Sweeper.run's continuation from target k0 (kernel.hpp, Solver::sweep) into the given
      // C-contiguous float64 arrays, in place.  Returns (status, next, sign0).
      py::tuple sweep(
        const RowMatrixXd & targets, int k0, const VectorXd & q_start, int sign0, int joint_id,
        double mass_g, double tol, double max_step, Eigen::Ref<RowMatrixXd> q,
        Eigen::Ref<RowMatrixXd> pose, Eigen::Ref<RowMatrixXd> jacobian, Eigen::Ref<RowMatrixXd> x,
        Eigen::Ref<VectorXd> rate)
      {
        SweepStop stop;
        {
          py::gil_scoped_release release;
          Solver solver(*model_);
          SweepRows rows{q, pose, jacobian, x, rate};
          stop = solver.sweep(
            targets, k0, q_start, sign0, SweepSpec{joint_id, mass_g, tol, max_step}, rows);
        }
        return py::make_tuple(stop.status, stop.next, stop.sign0);
      }

      // The chart sweep (axle_sweep.hpp) into the given C-contiguous float64 arrays, in place.
      // drivers: (0, q index) (a coordinate) or (1, (joint, R, p), reference z) (a point's
      // height) per driven row; frames: (joint, R, p) per recorded frame.
      // Returns (status, next, here, sign0).
      py::tuple chart_sweep(
        const py::list & drivers, const py::list & frames, const RowMatrixXd & targets,
        const VectorXd & q0, bool from_q0, double tol, double max_step, int max_iter,
        Eigen::Ref<RowMatrixXd> q, Eigen::Ref<RowMatrixXd> x, Eigen::Ref<VectorXd> residual,
        Eigen::Ref<RowMatrixXd> pose, Eigen::Ref<RowMatrixXd> jacobian)
      {
        ChartSpec spec;
        for (const auto & item : drivers)
        {
          const auto t = item.cast<py::tuple>();
          DriverSpec d;
          d.kind = t[0].cast<int>();
          if (d.kind == DriverSpec::HEIGHT)
          {
            d.frame = frame_spec(t[1].cast<py::tuple>());
            d.reference = t[2].cast<double>();
          }
          else
            d.index = t[1].cast<int>();
          spec.drivers.push_back(d);
        }
        for (const auto & item : frames)
          spec.frames.push_back(frame_spec(item.cast<py::tuple>()));
        spec.tol = tol;
        spec.max_step = max_step;
        spec.max_iter = max_iter;
        ChartStop stop;
        {
          py::gil_scoped_release release;
          ChartRows rows{q, x, pose, jacobian, residual};
          stop = pinsusp_native::chart_sweep(*model_, spec, targets, q0, from_q0, rows);
        }
        return py::make_tuple(stop.status, stop.next, stop.here, stop.sign0);
      }

    private:
      static py::tuple result(const RunResult & r)
      {
        return py::make_tuple(
          r.states, r.steps, r.done, r.code, r.t, py::make_tuple(r.reason, r.values));
      }

      static std::vector<JointSpec> joint_specs(const py::list & joints)
      {
        std::vector<JointSpec> out;
        for (const auto & item : joints)
        {
          auto j = item.cast<py::tuple>();
          out.push_back(JointSpec{
            j[0].cast<int>(), j[1].cast<std::string>(), j[2].cast<Vector3d>(),
            j[3].cast<Matrix3d>(), j[4].cast<Vector3d>(), j[5].cast<double>(),
            j[6].cast<Vector3d>(), j[7].cast<Matrix3d>(), j[8].cast<std::string>(),
            j.size() > 9 ? j[9].cast<double>() : 0.0});
        }
        return out;
      }

      static std::vector<CutSpec> cut_specs(const py::list & cuts)
      {
        std::vector<CutSpec> out;
        for (const auto & item : cuts)
        {
          auto c = item.cast<py::tuple>();
          out.push_back(CutSpec{
            c[0].cast<int>(), c[1].cast<Matrix3d>(), c[2].cast<Vector3d>(), c[3].cast<int>(),
            c[4].cast<Matrix3d>(), c[5].cast<Vector3d>()});
        }
        return out;
      }

      // One dict per element: {"kind": "joint_spring_damper", "index", "k", "c", "rest",
      // "preload"}, {"kind": "frame_spring_damper", "frame_a", "frame_b", "k", "c", "rest",
      // "preload"}, {"kind": "vertical_tyre", "frame", "k", "c", "free_height", "road_dt",
      // "road_z", "road_zdot", "unilateral"}, {"kind": "bushing", "frame_a", "frame_b",
      // "stiffness" (6), "damping" (6)}, {"kind": "joint_torsion", "index", "index_b", "k",
      // "c", "rest"}, {"kind": "joint_stop", "index", "offset", "k",
      // "bump_length", "rebound_length" (None or absent: no such stop)}, {"kind":
      // "frame_stop", "frame_a", "frame_b", "offset", "k", "bump_length",
      // "rebound_length"}; frames as
      // (joint, R, p).  Absent numbers are 0.
      static std::vector<ElementSpec> element_specs(const py::list & items)
      {
        std::vector<ElementSpec> out;
        for (const auto & item : items)
        {
          const auto d = item.cast<py::dict>();
          auto num = [&](const char * key) {
            return d.contains(key) ? d[key].cast<double>() : 0.0;
          };
          const auto kind = d["kind"].cast<std::string>();
          ElementSpec e;
          e.k = num("k");
          e.c = num("c");
          e.preload = num("preload");
          e.rest = num("rest");
          if (kind == "joint_spring_damper")
          {
            e.kind = ElementSpec::JOINT_SPRING_DAMPER;
            e.index = d["index"].cast<int>();
          }
          else if (kind == "joint_torsion")
          {
            e.kind = ElementSpec::JOINT_TORSION;
            e.index = d["index"].cast<int>();
            e.index_b = d["index_b"].cast<int>();
          }
          else if (kind == "frame_spring_damper")
          {
            e.kind = ElementSpec::FRAME_SPRING_DAMPER;
            e.frame_a = frame_spec(d["frame_a"].cast<py::tuple>());
            e.frame_b = frame_spec(d["frame_b"].cast<py::tuple>());
          }
          else if (kind == "vertical_tyre")
          {
            e.kind = ElementSpec::VERTICAL_TYRE;
            e.frame_a = frame_spec(d["frame"].cast<py::tuple>());
            e.rest = num("free_height");
            e.road_dt = num("road_dt");
            if (d.contains("road_z"))
              e.road_z = d["road_z"].cast<std::vector<double>>();
            if (d.contains("road_zdot"))
              e.road_zdot = d["road_zdot"].cast<std::vector<double>>();
            e.unilateral = d.contains("unilateral") && d["unilateral"].cast<bool>();
          }
          else if (kind == "joint_stop" || kind == "frame_stop")
          {
            if (kind == "joint_stop")
            {
              e.kind = ElementSpec::JOINT_STOP;
              e.index = d["index"].cast<int>();
            }
            else
            {
              e.kind = ElementSpec::FRAME_STOP;
              e.frame_a = frame_spec(d["frame_a"].cast<py::tuple>());
              e.frame_b = frame_spec(d["frame_b"].cast<py::tuple>());
            }
            e.rest = num("offset");
            auto length = [&](const char * key) {
              return d.contains(key) && !d[key].is_none()
                       ? d[key].cast<double>()
                       : std::numeric_limits<double>::quiet_NaN();
            };
            e.bump = length("bump_length");
            e.rebound = length("rebound_length");
          }
          else if (kind == "joint_mount")
          {
            e.kind = ElementSpec::JOINT_MOUNT;
            e.mount = mount_spec(d);
          }
          else if (kind == "bushing")
          {
            e.kind = ElementSpec::BUSHING;
            e.frame_a = frame_spec(d["frame_a"].cast<py::tuple>());
            e.frame_b = frame_spec(d["frame_b"].cast<py::tuple>());
            e.stiffness = d["stiffness"].cast<Eigen::Matrix<double, 6, 1>>();
            e.damping = d["damping"].cast<Eigen::Matrix<double, 6, 1>>();
          }
          else
            throw std::invalid_argument("unknown force element kind " + kind);
          out.push_back(e);
        }
        return out;
      }

      // {"kind": "joint_mount", "index" (n <= 6 ints), "stiffness", "damping" (n x n),
      // "bushings": [{"map" (6 x n), "k" (6), "table": None or {"x" (n), "c" (4 x (n - 1)), "wc"
      // (5 x (n - 1)), "dmax", "fmax", "kend", "w0", "wmax"}}, ...]}
      // (pinsusp.model.bushings.MountElement.native; kernel.hpp MountSpec, RadialTable).
      static MountSpec mount_spec(const py::dict & d)
      {
        auto flat = [](const py::handle & h) {
          const RowMatrixXd a = h.cast<RowMatrixXd>();
          return std::vector<double>(a.data(), a.data() + a.size());
        };
        MountSpec m;
        m.index = d["index"].cast<std::vector<int>>();
        m.stiffness = d["stiffness"].cast<MatrixXd>();
        m.damping = d["damping"].cast<MatrixXd>();
        for (const auto & item : d["bushings"].cast<py::list>())
        {
          const auto b = item.cast<py::dict>();
          MountBushing mb;
          const MatrixXd map = b["map"].cast<MatrixXd>();
          if (map.rows() != 6 || map.cols() > 6)
            throw std::invalid_argument("joint mount: each bushing's map 6 x n");
          mb.map = map;
          mb.k = b["k"].cast<Eigen::Matrix<double, 6, 1>>();
          if (b.contains("table") && !b["table"].is_none())
          {
            const auto t = b["table"].cast<py::dict>();
            RadialTable & tab = mb.table;
            tab.x = t["x"].cast<std::vector<double>>();
            tab.c = flat(t["c"]);
            tab.wc = flat(t["wc"]);
            tab.dmax = t["dmax"].cast<double>();
            tab.fmax = t["fmax"].cast<double>();
            tab.kend = t["kend"].cast<double>();
            tab.w0 = t["w0"].cast<double>();
            tab.wmax = t["wmax"].cast<double>();
            m.linear = false;
          }
          m.bushings.push_back(mb);
        }
        return m;
      }

      static FrameSpec frame_spec(const py::tuple & f)
      {
        return FrameSpec{f[0].cast<int>(), f[1].cast<Matrix3d>(), f[2].cast<Vector3d>()};
      }

      static ForceSpec force_spec(const py::dict & forces)
      {
        ForceSpec f;
        f.slide_index = forces["slide_index"].cast<int>();
        f.spring_rest_q = forces["spring_rest_q"].cast<double>();
        f.ks = forces["ks"].cast<double>();
        f.cs = forces["cs"].cast<double>();
        f.kt = forces["kt"].cast<double>();
        f.ct = forces["ct"].cast<double>();
        f.y_free = forces["y_free"].cast<double>();
        f.rack_index = forces["rack_index"].cast<int>();
        f.p8_reference_z = forces["p8_reference_z"].cast<double>();
        return f;
      }

      std::shared_ptr<const Model> model_;
      Solver solver_;
      // the four-post run's first stages, read by its checks and record passes (StageCache)
      std::shared_ptr<StageCache> stage_cache_ = std::make_shared<StageCache>();
    };
  } // namespace
} // namespace pinsusp_native

PYBIND11_MODULE(_native, m)
{
  using pinsusp_native::PyKernel;
  using pinsusp_native::Vector3d;
  m.doc() = "C++ RK4 loops of the Pinocchio formulations (see pinsusp.native)";
  m.attr("OK") = static_cast<int>(pinsusp_native::OK);
  m.attr("DIVERGED") = static_cast<int>(pinsusp_native::DIVERGED);
  m.attr("KINEMATICS_FAILED") = static_cast<int>(pinsusp_native::KINEMATICS_FAILED);
  m.attr("SINGULAR") = static_cast<int>(pinsusp_native::SINGULAR);
  m.attr("STATUS") = py::dict(
    py::arg("OK") = static_cast<int>(pinsusp_native::OK),
    py::arg("DIVERGED") = static_cast<int>(pinsusp_native::DIVERGED),
    py::arg("KINEMATICS_FAILED") = static_cast<int>(pinsusp_native::KINEMATICS_FAILED),
    py::arg("SINGULAR") = static_cast<int>(pinsusp_native::SINGULAR));
  m.attr("REASON") = py::dict(
    py::arg("NOT_FINITE") = static_cast<int>(pinsusp_native::NOT_FINITE),
    py::arg("PROJECTION_FAILED") = static_cast<int>(pinsusp_native::PROJECTION_FAILED),
    py::arg("JACOBIAN_RANK") = static_cast<int>(pinsusp_native::JACOBIAN_RANK),
    py::arg("KINEMATICS") = static_cast<int>(pinsusp_native::KINEMATICS),
    py::arg("ACTUATOR_SINGULAR") = static_cast<int>(pinsusp_native::ACTUATOR_SINGULAR),
    py::arg("NO_INDEPENDENT_PAIR") = static_cast<int>(pinsusp_native::NO_INDEPENDENT_PAIR));
  m.attr("SWEEP") = py::dict(
    py::arg("DONE") = static_cast<int>(pinsusp_native::SWEEP_DONE),
    py::arg("ROBUST") = static_cast<int>(pinsusp_native::SWEEP_ROBUST),
    py::arg("SINGULAR") = static_cast<int>(pinsusp_native::SWEEP_SINGULAR));
  m.attr("CHART") = py::dict(
    py::arg("DONE") = static_cast<int>(pinsusp_native::CHART_DONE),
    py::arg("START_FAILED") = static_cast<int>(pinsusp_native::CHART_START_FAILED),
    py::arg("UNREACHABLE") = static_cast<int>(pinsusp_native::CHART_UNREACHABLE));
  // the force element kinds Kernel(elements=...) takes ("unilateral_tyre": the vertical
  // tyre's "unilateral" flag), so that Python never hands an older build what it ignores
  m.attr("ELEMENT_KINDS") = py::make_tuple(
    "joint_spring_damper", "frame_spring_damper", "vertical_tyre", "bushing", "joint_stop",
    "unilateral_tyre", "joint_torsion", "several_unilateral_tyres", "frame_stop",
    "joint_mount");
  // the Pinocchio headers this was compiled against (the library is linked by soname)
  m.attr("PINOCCHIO_VERSION") = PINOCCHIO_VERSION;
  py::class_<PyKernel>(m, "Kernel")
    .def(
      py::init<
        const py::list &, const py::list &, const py::tuple &, const Vector3d &,
        const py::dict &, bool, double, double, const py::object &, bool>(),
      py::arg("joints"), py::arg("cuts"), py::arg("p8"), py::arg("gravity"), py::arg("forces"),
      py::arg("damper"), py::arg("baumgarte_kp"), py::arg("baumgarte_kd"),
      py::arg("elements") = py::none(), py::arg("road_state") = false)
    .def_property_readonly("nq", &PyKernel::nq)
    .def_property_readonly("nv", &PyKernel::nv)
    .def_property_readonly("two_dof", &PyKernel::two_dof)
    .def_property_readonly("square", &PyKernel::square)
    .def_property_readonly("configuration_size", &PyKernel::configuration_size)
    .def("actuator_size", &PyKernel::actuator_size, py::arg("partitioned") = false)
    .def("layout", &PyKernel::layout, py::arg("space"))
    .def("forces", &PyKernel::forces, py::arg("q"), py::arg("v"), py::arg("t") = 0.0,
         py::arg("dampers") = true)
    .def("potential", &PyKernel::potential, py::arg("q"), py::arg("t") = 0.0)
    .def("acceleration", &PyKernel::acceleration, py::arg("q"), py::arg("v"), py::arg("t") = 0.0)
    .def("terms", &PyKernel::terms, py::arg("q"), py::arg("thetad"), py::arg("t") = 0.0)
    .def("rhs", &PyKernel::rhs, py::arg("t"), py::arg("x"))
    .def(
      "project", &PyKernel::project, py::arg("x"), py::arg("position_tol"),
      py::arg("velocity_tol"))
    .def(
      "run_configuration", &PyKernel::run_configuration, py::arg("x0"), py::arg("n_steps"),
      py::arg("dt"), py::arg("every"), py::arg("stabilisation"), py::arg("position_tol"),
      py::arg("velocity_tol"), py::arg("first_step") = 0)
    .def(
      "records", &PyKernel::records, py::arg("qs"), py::arg("vs"), py::arg("knuckle_joint"),
      py::arg("ts") = std::vector<double>{})
    .def(
      "vehicle_records", &PyKernel::vehicle_records, py::arg("qs"), py::arg("vs"),
      py::arg("ts"), py::arg("joint"))
    .def(
      "dynamics_records", &PyKernel::dynamics_records, py::arg("qs"), py::arg("vs"),
      py::arg("ts"))
    .def(
      "run_actuator", &PyKernel::run_actuator, py::arg("x0"), py::arg("n_steps"), py::arg("dt"),
      py::arg("every"), py::arg("tol"), py::arg("min_singular_value"),
      py::arg("switch_ratio") = 0.0, py::arg("first_step") = 0, py::arg("driven") = py::list())
    .def(
      "sweep", &PyKernel::sweep, py::arg("targets"), py::arg("k0"), py::arg("q_start"),
      py::arg("sign0"), py::arg("joint_id"), py::arg("mass_g"), py::arg("tol"),
      py::arg("max_step"), py::arg("q").noconvert(), py::arg("pose").noconvert(),
      py::arg("jacobian").noconvert(), py::arg("x").noconvert(), py::arg("rate").noconvert())
    .def(
      "chart_sweep", &PyKernel::chart_sweep, py::arg("drivers"), py::arg("frames"),
      py::arg("targets"), py::arg("q0"), py::arg("from_q0"), py::arg("tol"),
      py::arg("max_step"), py::arg("max_iter"), py::arg("q").noconvert(),
      py::arg("x").noconvert(), py::arg("residual").noconvert(), py::arg("pose").noconvert(),
      py::arg("jacobian").noconvert());
}
