// The model rebuilt from the Python pin.Model, the force elements and the loop closures
// (see kernel.hpp).

#include <cmath>
#include <stdexcept>

#include "joint_mount.hpp"
#include "kernel.hpp"
#include "vehicle.hpp"

#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/constrained-dynamics.hpp>
#include <pinocchio/algorithm/kinematics.hpp>

namespace pinsusp_native
{

  RowMatrixXd stack_rows(const std::vector<VectorXd> & rows, Eigen::Index cols)
  {
    RowMatrixXd out(static_cast<Eigen::Index>(rows.size()), cols);
    for (size_t i = 0; i < rows.size(); ++i)
      out.row(static_cast<Eigen::Index>(i)) = rows[i].transpose();
    return out;
  }

  namespace
  {
    pin::SE3 se3(const Matrix3d & rotation, const Vector3d & translation)
    {
      return pin::SE3(rotation, translation);
    }

    pin::JointModel joint_model(const JointSpec & j)
    {
      const std::string & kind = j.kind;
      if (kind == "JointModelRX")
        return pin::JointModelRX();
      if (kind == "JointModelRY")
        return pin::JointModelRY();
      if (kind == "JointModelRZ")
        return pin::JointModelRZ();
      if (kind == "JointModelPX")
        return pin::JointModelPX();
      if (kind == "JointModelPY")
        return pin::JointModelPY();
      if (kind == "JointModelPZ")
        return pin::JointModelPZ();
      if (kind == "JointModelRevoluteUnaligned")
        return pin::JointModelRevoluteUnaligned(j.axis);
      if (kind == "JointModelPrismaticUnaligned")
        return pin::JointModelPrismaticUnaligned(j.axis);
      throw std::invalid_argument("unsupported joint type " + kind);
    }

    // The travel stops' law on a length L (JOINT_STOP, FRAME_STOP; kernel.hpp): the force
    // along +L, k (bump - L)^2 below bump minus k (L - rebound)^2 above rebound (a NaN
    // limit is no stop: the comparisons are false), and its potential k d^3 / 3.
    double stop_force(const ElementSpec & s, double length)
    {
      double f = 0.0;
      if (length < s.bump)
        f += s.k * ((s.bump - length) * (s.bump - length));
      if (length > s.rebound)
        f -= s.k * ((length - s.rebound) * (length - s.rebound));
      return f;
    }

    double stop_potential(const ElementSpec & s, double length)
    {
      double energy = 0.0;
      if (length < s.bump)
        energy += s.k * std::pow(s.bump - length, 3) / 3.0;
      if (length > s.rebound)
        energy += s.k * std::pow(length - s.rebound, 3) / 3.0;
      return energy;
    }
  } // namespace

  Model::Model(
    const std::vector<JointSpec> & joints,
    const std::vector<CutSpec> & cut_specs,
    const FrameSpec & p8_spec,
    const Vector3d & gravity,
    const ForceSpec & force_spec,
    bool with_damper,
    double baumgarte_kp,
    double baumgarte_kd,
    const std::vector<ElementSpec> & element_specs,
    bool with_road_state)
  : forces(force_spec)
  , damper(with_damper)
  , road_state(with_road_state)
  {
    for (const auto & j : joints)
    {
      const pin::JointIndex id = pin.addJoint(
        static_cast<pin::JointIndex>(j.parent), joint_model(j), se3(j.rotation, j.translation),
        j.name);
      pin.appendBodyToJoint(id, pin::Inertia(j.mass, j.lever, j.inertia), pin::SE3::Identity());
      pin.armature[pin.joints[id].idx_v()] = j.armature; // every joint here is 1-DOF
    }
    pin.gravity = pin::Motion(gravity, Vector3d::Zero());
    for (const auto & c : cut_specs)
    {
      const auto j1 = static_cast<pin::JointIndex>(c.joint1);
      const auto j2 = static_cast<pin::JointIndex>(c.joint2);
      const pin::SE3 m1 = se3(c.rotation1, c.translation1);
      const pin::SE3 m2 = se3(c.rotation2, c.translation2);
      pin::RigidConstraintModel cm(pin::CONTACT_3D, pin, j1, m1, j2, m2, pin::LOCAL);
      if (baumgarte_kp != 0.0 || baumgarte_kd != 0.0)
        cm.setBaumgarteCorrectorParameters(
          pin::BaumgarteCorrectorParametersTpl<double>(baumgarte_kp, baumgarte_kd));
      cuts.push_back(cm);
      const auto n = std::to_string(cut_frames.size());
      const auto fa = pin.addFrame(pin::Frame("cut" + n + "a", j1, m1, pin::OP_FRAME));
      const auto fb = pin.addFrame(pin::Frame("cut" + n + "b", j2, m2, pin::OP_FRAME));
      cut_frames.emplace_back(fa, fb);
    }
    p8 = pin.addFrame(pin::Frame(
      "p8", static_cast<pin::JointIndex>(p8_spec.joint),
      se3(p8_spec.rotation, p8_spec.translation), pin::OP_FRAME));
    nv = pin.nv;
    nc = 3 * static_cast<int>(cuts.size());
    if (pin.nq != nv)
      throw std::invalid_argument("model has a joint with nq != nv");
    auto add = [&](const FrameSpec & f, const std::string & name) {
      return pin.addFrame(pin::Frame(
        name, static_cast<pin::JointIndex>(f.joint), se3(f.rotation, f.translation),
        pin::OP_FRAME));
    };
    for (const auto & spec : element_specs)
    {
      Element el{spec, 0, 0};
      const auto n = "element" + std::to_string(elements.size());
      switch (spec.kind)
      {
      case ElementSpec::JOINT_SPRING_DAMPER:
      case ElementSpec::JOINT_STOP:
        if (spec.index < 0 || spec.index >= nv)
          throw std::invalid_argument("joint element on no joint coordinate");
        break;
      case ElementSpec::JOINT_TORSION:
        if (spec.index < 0 || spec.index >= nv || spec.index_b < 0 || spec.index_b >= nv)
          throw std::invalid_argument("joint torsion on no joint coordinate");
        break;
      case ElementSpec::JOINT_MOUNT:
        joint_mount::validate(spec.mount, nv);
        break;
      case ElementSpec::FRAME_SPRING_DAMPER:
      case ElementSpec::FRAME_STOP:
      case ElementSpec::BUSHING:
        el.a = add(spec.frame_a, n + "a");
        el.b = add(spec.frame_b, n + "b");
        break;
      case ElementSpec::VERTICAL_TYRE:
        el.a = add(spec.frame_a, n + "a");
        if (spec.road_z.size() != spec.road_zdot.size()
            || (!spec.road_z.empty() && !(spec.road_dt > 0.0)))
          throw std::invalid_argument("road table: road_z and road_zdot of one length, road_dt > 0");
        break;
      default:
        throw std::invalid_argument("unknown force element kind " + std::to_string(spec.kind));
      }
      elements.push_back(el);
    }
  }

  std::vector<ElementSpec> default_elements(const ForceSpec & f, const FrameSpec & p8)
  {
    ElementSpec spring;
    spring.kind = ElementSpec::JOINT_SPRING_DAMPER;
    spring.index = f.slide_index;
    spring.k = f.ks;
    spring.c = f.cs;
    spring.rest = f.spring_rest_q;
    ElementSpec tyre;
    tyre.kind = ElementSpec::VERTICAL_TYRE;
    tyre.frame_a = p8;
    tyre.k = f.kt;
    tyre.c = f.ct;
    tyre.rest = f.y_free;
    return {spring, tyre};
  }

  Solver::Solver(const Model & model)
  : m_(model)
  , model_(model.pin)
  , data_(model.pin)
  , nv_(model.nv)
  , nc_(model.nc)
  {
    for (const auto & cm : m_.cuts)
      cdatas_.push_back(pin::RigidConstraintData(cm));
    pin::initConstraintDynamics(model_, data_, m_.cuts, cdatas_);
    jac6_ = pin::Data::Matrix6x::Zero(6, nv_);
    jac6b_ = pin::Data::Matrix6x::Zero(6, nv_);
    jc_ = MatrixXd::Zero(nc_, nv_);
    zero_ = VectorXd::Zero(nv_);
    tyre_forces_.assign(m_.elements.size(), 0.0);
    init_kkt();
    e_ = VectorXd::Zero(nc_);
    gram_m_ = MatrixXd::Zero(nc_, nc_);
    gram_x_ = VectorXd::Zero(nc_);
    jv_ = VectorXd::Zero(nc_);
    rate_q_ = VectorXd::Zero(nv_);
    rate_v_ = VectorXd::Zero(nv_);
    jz_ = VectorXd::Zero(nv_);
    g_ = VectorXd::Zero(nv_);
  }

  // ---- force elements (pinsusp.model.forces) ----------------------------------------------
  // r(t), r'(t) of a tabulated road: the sample when t is one (to 1e-6 of a sample
  // interval), else the cubic Hermite interpolant of the (r, r') samples either side and
  // its derivative (so that int F r' dt is the work of the interpolated road); the first
  // sample before t = 0, the last after the end (pinsusp.ride.formulation.road_at).
  // Off-grid times occur only in the landing split of a unilateral tyre.
  void road(const ElementSpec & s, double t, double & r, double & rdot)
  {
    r = rdot = 0.0;
    if (s.road_z.empty())
      return;
    const double x = t / s.road_dt;
    const auto last = static_cast<double>(s.road_z.size() - 1);
    if (!(x > 0.0))
    {
      r = s.road_z.front();
      rdot = s.road_zdot.front();
      return;
    }
    if (x >= last)
    {
      r = s.road_z.back();
      rdot = s.road_zdot.back();
      return;
    }
    const double i = std::floor(x + 1e-6);
    const auto k = static_cast<size_t>(i);
    const double w = x - i;
    if (std::abs(w) <= 1e-6)
    {
      r = s.road_z[k];
      rdot = s.road_zdot[k];
      return;
    }
    const double dt = s.road_dt, z0 = s.road_z[k], z1 = s.road_z[k + 1];
    const double d0 = s.road_zdot[k], d1 = s.road_zdot[k + 1];
    const double u = 1.0 - w;
    r = (1.0 + 2.0 * w) * u * u * z0 + w * u * u * dt * d0 + w * w * (3.0 - 2.0 * w) * z1
      + w * w * (w - 1.0) * dt * d1;
    rdot = 6.0 * w * (w - 1.0) * (z0 - z1) / dt + (3.0 * w * w - 4.0 * w + 1.0) * d0
         + (3.0 * w * w - 2.0 * w) * d1;
  }

  // The tyre frame's world z and, in jz_, the z row of its LOCAL_WORLD_ALIGNED Jacobian (a
  // contiguous copy: jz_.dot(v) then sums in Eigen's vectorised order).  With the world joint
  // Jacobians at q (jacobians_at_q_) that row alone on the frame joint's support, as
  // getFrameJacobian's translateJointJacobian computes it (J_z - (p x omega)_z, the same
  // operations); else from the whole Jacobian.
  double Solver::tyre_row(const VectorXd & q, const Element & el)
  {
    if (!jacobians_at_q_)
    {
      jac6_.setZero();
      frame_jacobian(q, el.a, jac6_);
      jz_ = jac6_.row(2).transpose();
      return pin::updateFramePlacement(model_, data_, el.a).translation()[2];
    }
    const pin::Frame & frame = model_.frames[el.a];
    const pin::JointIndex j = frame.parentJoint;
    data_.oMf[el.a] = data_.oMi[j] * frame.placement;
    const Vector3d & p = data_.oMf[el.a].translation();
    jz_.setZero();
    for (int c = j > 0 ? model_.joints[j].idx_v() + model_.joints[j].nv() - 1 : -1; c >= 0;
         c = kkt_par_[static_cast<size_t>(c)])
    {
      const auto col = data_.J.col(c);
      jz_[c] = col[2] - (p[0] * col[4] - p[1] * col[3]);
    }
    return p[2];
  }

  // With the world joint Jacobians at q (jacobians_at_q_) only the linear rows the line
  // elements read, on each frame joint's support, as translateJointJacobian computes them
  // (lin - p x omega); the angular rows are left as they were.
  void Solver::frame_linear_rows(pin::FrameIndex f, pin::Data::Matrix6x & jac)
  {
    const pin::Frame & frame = model_.frames[f];
    const pin::JointIndex j = frame.parentJoint;
    data_.oMf[f] = data_.oMi[j] * frame.placement;
    const Vector3d & p = data_.oMf[f].translation();
    jac.topRows<3>().setZero();
    for (int c = j > 0 ? model_.joints[j].idx_v() + model_.joints[j].nv() - 1 : -1; c >= 0;
         c = kkt_par_[static_cast<size_t>(c)])
    {
      const auto col = data_.J.col(c);
      const Vector3d lin = col.head<3>(), ang = col.tail<3>();
      jac.block<3, 1>(0, c) = lin - p.cross(ang);
    }
  }

  Vector3d Solver::line_vector(const VectorXd & q, const Element & el)
  {
    if (jacobians_at_q_)
    {
      frame_linear_rows(el.a, jac6_);
      frame_linear_rows(el.b, jac6b_);
      return data_.oMf[el.b].translation() - data_.oMf[el.a].translation();
    }
    jac6_.setZero();
    jac6b_.setZero();
    frame_jacobian(q, el.a, jac6_);
    frame_jacobian(q, el.b, jac6b_);
    const Vector3d pa = pin::updateFramePlacement(model_, data_, el.a).translation();
    const Vector3d pb = pin::updateFramePlacement(model_, data_, el.b).translation();
    return pb - pa;
  }

  double Solver::element_force(
    const Element & el, const VectorXd & q, const VectorXd & v, VectorXd & tau, bool dampers,
    double t)
  {
    const ElementSpec & s = el.spec;
    switch (s.kind)
    {
    case ElementSpec::JOINT_SPRING_DAMPER:
    {
      double f = s.k * (s.rest - q[s.index]);
      if (s.preload != 0.0)
        f += s.preload;
      double power = 0.0;
      if (dampers)
      {
        const double rate = v[s.index];
        f -= s.c * rate;
        power = s.c * rate * rate;
      }
      tau[s.index] += f;
      return power;
    }
    case ElementSpec::VERTICAL_TYRE:
    {
      const double z = tyre_row(q, el);
      double r, rdot;
      road(s, t, r, rdot);
      const VectorXd & jz = jz_;
      if (s.unilateral) // the arithmetic of pinsusp.ride.forces, operation by operation
      {
        const double d = z - r - s.rest;
        const double rate = jz.dot(v) - rdot;
        double f_spring = -s.k * d;
        double f = dampers ? f_spring - s.c * rate : f_spring;
        const int mode =
          tyre_modes.empty() ? contact_mode : tyre_modes[static_cast<size_t>(&el - m_.elements.data())];
        if (mode == 0 ? d >= 0.0 : mode < 0)
          f_spring = f = 0.0;
        else if (f < 0.0)
          f = 0.0;
        tau += jz * f;
        road_power_ += f * rdot;
        tyre_force_ += f;
        tyre_forces_[static_cast<size_t>(&el - m_.elements.data())] = f;
        return (f_spring - f) * rate;
      }
      double f = s.k * ((s.rest + r) - z);
      double power = 0.0;
      if (dampers)
      {
        const double rate = jz.dot(v) - rdot;
        f -= s.c * rate;
        power = s.c * rate * rate;
      }
      tau += jz * f;
      road_power_ += f * rdot;
      tyre_force_ += f;
      tyre_forces_[static_cast<size_t>(&el - m_.elements.data())] = f;
      return power;
    }
    case ElementSpec::JOINT_STOP:
    {
      const double length = s.rest + q[s.index];
      tau[s.index] += stop_force(s, length);
      return 0.0;
    }
    case ElementSpec::JOINT_TORSION:
      return torsion_force(s, q, v, tau, dampers);
    case ElementSpec::JOINT_MOUNT:
      return joint_mount::force(s.mount, q, v, tau, dampers);
    case ElementSpec::FRAME_STOP:
    {
      const Vector3d d = line_vector(q, el);
      const double distance = d.norm();
      const double length = distance + s.rest;
      const double f = stop_force(s, length);
      if (f != 0.0)
        tau += (jac6b_.topRows<3>() - jac6_.topRows<3>()).transpose() * (d / distance) * f;
      return 0.0;
    }
    case ElementSpec::FRAME_SPRING_DAMPER:
    {
      const Vector3d d = line_vector(q, el);
      const double length = d.norm();
      const Vector3d u = d / length;
      g_.noalias() = (jac6b_.topRows<3>() - jac6_.topRows<3>()).transpose() * u; // dL/dq
      const VectorXd & g = g_;
      double f = s.k * (s.rest - length) + s.preload;
      double power = 0.0;
      if (dampers)
      {
        const double rate = g.dot(v);
        f -= s.c * rate;
        power = s.c * rate * rate;
      }
      tau += g * f;
      return power;
    }
    case ElementSpec::BUSHING:
    {
      jac6_.setZero();
      jac6b_.setZero();
      frame_jacobian(q, el.a, jac6_);
      frame_jacobian(q, el.b, jac6b_);
      const pin::SE3 oma = pin::updateFramePlacement(model_, data_, el.a);
      const pin::SE3 omb = pin::updateFramePlacement(model_, data_, el.b);
      const Matrix3d ra = oma.rotation();
      const Vector3d r = omb.translation() - oma.translation();
      // the point of body A at b's origin: v = v_a + omega_a x r
      pin::Data::Matrix6x ja = jac6_;
      for (Eigen::Index col = 0; col < nv_; ++col)
        ja.block<3, 1>(0, col) += jac6_.block<3, 1>(3, col).cross(r);
      const pin::Data::Matrix6x jrel = jac6b_ - ja; // relative twist of b, world axes
      Eigen::Matrix<double, 6, 1> disp;
      disp.head<3>() = ra.transpose() * r;
      disp.tail<3>() = pin::log3(Matrix3d(ra.transpose() * omb.rotation()));
      Eigen::Matrix<double, 6, 1> w = -s.stiffness.cwiseProduct(disp);
      double power = 0.0;
      if (dampers)
      {
        const Eigen::Matrix<double, 6, 1> vw = jrel * v;
        Eigen::Matrix<double, 6, 1> rate;
        rate.head<3>() = ra.transpose() * vw.head<3>();
        rate.tail<3>() = ra.transpose() * vw.tail<3>();
        w -= s.damping.cwiseProduct(rate);
        power = rate.dot(s.damping.cwiseProduct(rate));
      }
      Eigen::Matrix<double, 6, 1> ww; // the wrench on b at its origin, world axes
      ww.head<3>() = ra * w.head<3>();
      ww.tail<3>() = ra * w.tail<3>();
      tau += jrel.transpose() * ww;
      return power;
    }
    default:
      return 0.0;
    }
  }

  const Element * Solver::unilateral_tyre() const
  {
    for (const auto & el : m_.elements)
      if (el.spec.kind == ElementSpec::VERTICAL_TYRE && el.spec.unilateral)
        return &el;
    return nullptr;
  }

  double Solver::tyre_deflection(const Element & el, const VectorXd & q, double t)
  {
    pin::forwardKinematics(model_, data_, q);
    const double z = pin::updateFramePlacement(model_, data_, el.a).translation()[2];
    double r, rdot;
    road(el.spec, t, r, rdot);
    return z - r - el.spec.rest;
  }

  double Solver::forces(
    const VectorXd & q, const VectorXd & v, VectorXd & tau, bool dampers, double t)
  {
    tau.setZero(nv_);
    road_power_ = 0.0;
    tyre_force_ = 0.0;
    double power = 0.0;
    for (const auto & el : m_.elements)
      power += element_force(el, q, v, tau, dampers, t);
    return power;
  }

  double Solver::potential(const VectorXd & q, double t, double energy)
  {
    bool at_q = false; // one forward kinematics at q for every element that needs it
    auto kinematics = [&]() {
      if (!at_q)
        pin::forwardKinematics(model_, data_, q);
      at_q = true;
    };
    for (const auto & el : m_.elements)
    {
      const ElementSpec & s = el.spec;
      switch (s.kind)
      {
      case ElementSpec::JOINT_SPRING_DAMPER:
      {
        const double stretch = q[s.index] - s.rest;
        energy += 0.5 * s.k * stretch * stretch;
        if (s.preload != 0.0)
          energy -= s.preload * stretch;
        break;
      }
      case ElementSpec::VERTICAL_TYRE:
      {
        kinematics();
        const double z = pin::updateFramePlacement(model_, data_, el.a).translation()[2];
        double r, rdot;
        road(s, t, r, rdot);
        double deflection = z - (s.rest + r);
        if (s.unilateral && deflection > 0.0)
          deflection = 0.0;
        energy += 0.5 * s.k * deflection * deflection;
        break;
      }
      case ElementSpec::JOINT_STOP:
      {
        const double length = s.rest + q[s.index];
        energy += stop_potential(s, length);
        break;
      }
      case ElementSpec::JOINT_TORSION:
        energy += torsion_potential(s, q);
        break;
      case ElementSpec::JOINT_MOUNT:
        energy += joint_mount::potential(s.mount, q);
        break;
      case ElementSpec::FRAME_STOP:
      {
        kinematics();
        const Vector3d pa = pin::updateFramePlacement(model_, data_, el.a).translation();
        const Vector3d pb = pin::updateFramePlacement(model_, data_, el.b).translation();
        const double length = (pb - pa).norm() + s.rest;
        energy += stop_potential(s, length);
        break;
      }
      case ElementSpec::FRAME_SPRING_DAMPER:
      {
        if (s.k == 0.0 && s.preload == 0.0)
          break; // a damper alone: no potential
        kinematics();
        const Vector3d pa = pin::updateFramePlacement(model_, data_, el.a).translation();
        const Vector3d pb = pin::updateFramePlacement(model_, data_, el.b).translation();
        const double stretch = (pb - pa).norm() - s.rest;
        energy += 0.5 * s.k * stretch * stretch - s.preload * stretch;
        break;
      }
      case ElementSpec::BUSHING:
      {
        kinematics();
        const pin::SE3 oma = pin::updateFramePlacement(model_, data_, el.a);
        const pin::SE3 omb = pin::updateFramePlacement(model_, data_, el.b);
        Eigen::Matrix<double, 6, 1> disp;
        disp.head<3>() = oma.rotation().transpose() * (omb.translation() - oma.translation());
        disp.tail<3>() = pin::log3(Matrix3d(oma.rotation().transpose() * omb.rotation()));
        energy += 0.5 * disp.dot(s.stiffness.cwiseProduct(disp));
        break;
      }
      default:
        break;
      }
    }
    return energy;
  }

  void Solver::closure_error(const VectorXd & q, VectorXd & e, MatrixXd & jac)
  {
    pin::computeJointJacobians(model_, data_, q);
    e.resize(nc_);
    for (size_t k = 0; k < m_.cuts.size(); ++k)
    {
      m_.cuts[k].calc(model_, data_, cdatas_[k]);
      e.segment<3>(3 * static_cast<Eigen::Index>(k)) = cdatas_[k].c1Mc2.translation();
    }
    jac.setZero(nc_, nv_);
    pin::getConstraintsJacobian(model_, data_, m_.cuts, cdatas_, jac);
  }

  // The closure error e_ and its Jacobian jc_ at q: on a four-post model each cut's columns
  // on its own support (cut_system), else every cut's over the whole tree (closure_error).
  void Solver::closure_at(const VectorXd & q)
  {
    if (kkt_)
      cut_system(q);
    else
      closure_error(q, e_, jc_);
  }

  // The Cholesky of J J^T at the last closure_at: cut pair by cut pair on shared columns on
  // a four-post model (gram_cuts), else the dense product; false if J lost rank.
  bool Solver::factor_gram()
  {
    if (kkt_)
      return gram_cuts();
    gram_.compute(jc_ * jc_.transpose());
    return gram_.info() == Eigen::Success;
  }

  bool Solver::project(
    VectorXd & q, VectorXd & v, double position_tol, double velocity_tol, int max_iter,
    int & reason, double & value, bool * changed)
  {
    if (changed)
      *changed = false;
    closure_at(q);
    double err = e_.norm();
    bool have_chol = false;
    int it = 0;
    while (!(err <= position_tol))
    {
      if (it == max_iter || !std::isfinite(err))
      {
        reason = PROJECTION_FAILED;
        value = err;
        return false;
      }
      if (!factor_gram())
      {
        reason = JACOBIAN_RANK;
        return false;
      }
      have_chol = true;
      gram_x_ = e_;
      gram_.solveInPlace(gram_x_);
      q.noalias() += jc_.transpose() * gram_x_;
      if (changed)
        *changed = true;
      ++it;
      closure_at(q); // the Jacobian at the new point (in the quadratic zone e is not used)
      if (err < QUADRATIC_ZONE)
        break;
      err = e_.norm();
    }
    jv_.noalias() = jc_ * v;
    if (!(jv_.norm() <= velocity_tol))
    {
      if (!have_chol && !factor_gram())
      {
        reason = JACOBIAN_RANK;
        return false;
      }
      gram_.solveInPlace(jv_);
      v.noalias() -= jc_.transpose() * jv_;
      if (changed)
        *changed = true;
    }
    return true;
  }

  void Solver::cut_system(const VectorXd & q)
  {
    pin::computeJointJacobians(model_, data_, q);
    for (size_t k = 0; k < m_.cuts.size(); ++k)
    {
      const auto & cm = m_.cuts[k];
      auto & cd = cdatas_[k];
      cm.calc(model_, data_, cd);
      const Eigen::Index row = 3 * static_cast<Eigen::Index>(k);
      e_.segment<3>(row) = cd.c1Mc2.translation();
      // RigidConstraintModel::jacobianImpl (CONTACT_3D, LOCAL), column by column: the
      // column's linear velocity of c1 (and c2) in c1's axes
      const pin::SE3 &o1 = cd.oMc1, &o2 = cd.oMc2;
      const Matrix3d & r12 = cd.c1Mc2.rotation();
      for (const auto & cc : cut_cols_[k])
      {
        const auto col = data_.J.col(cc.col);
        const Vector3d lin = col.head<3>(), ang = col.tail<3>();
        if (cc.sign == 0)
        {
          const Vector3d l1 = o1.rotation().transpose() * (lin - o1.translation().cross(ang));
          const Vector3d l2 = o2.rotation().transpose() * (lin - o2.translation().cross(ang));
          jc_.block<3, 1>(row, cc.col) = l1 - r12 * l2;
        }
        else if (cc.sign > 0)
          jc_.block<3, 1>(row, cc.col) =
            o1.rotation().transpose() * (lin - o1.translation().cross(ang));
        else
        {
          const Vector3d l2 = o2.rotation().transpose() * (lin - o2.translation().cross(ang));
          const Vector3d w = r12 * l2;
          jc_.block<3, 1>(row, cc.col) = -w;
        }
      }
    }
  }

  // J J^T (lower triangle) on the columns each pair of cuts shares, then its Cholesky.
  bool Solver::gram_cuts()
  {
    pair_products(kkt_pairs_, [this](Eigen::Index r, Eigen::Index col) { return jc_(r, col); },
                  gram_m_);
    gram_.compute(gram_m_);
    return gram_.info() == Eigen::Success;
  }

} // namespace pinsusp_native
