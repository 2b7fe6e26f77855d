// Configuration space: RK4 on x = [q, v, W] with pinocchio::constraintDynamics and the
// projection of pinsusp.dynamics.project; the checks of recorded states (see kernel.hpp).

#include <cmath>
#include <stdexcept>

#include "kernel.hpp"
#include "rk4.hpp"

#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/energy.hpp>
#include <pinocchio/algorithm/constrained-dynamics.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>

namespace pinsusp_native
{

  // The tree KKT solve of acceleration() needs every cut a CONTACT_3D in LOCAL with no
  // Baumgarte terms and no desired acceleration (what pin::constraintDynamics then solves
  // is exactly M a = tau - b + J^T lambda, J a = -gamma); per cut the columns of J it fills.
  // It serves the four-post ride (several unilateral tyres, vehicle.cpp): the other
  // formulations keep pin::constraintDynamics, whose rounding their Python twins share (an
  // adaptive run of a corner amplifies a last-bit difference past its tests' 1e-11 m).
  void Solver::init_kkt()
  {
    kkt_ = nc_ > 0 && unilateral_tyres().size() > 1;
    for (const auto & cm : m_.cuts)
      kkt_ = kkt_ && cm.type == pin::CONTACT_3D && cm.reference_frame == pin::LOCAL
             && cm.m_baumgarte_parameters.Kp == 0.0 && cm.m_baumgarte_parameters.Kd == 0.0
             && cm.desired_contact_acceleration.toVector().isZero(0.0);
    auto support = [&](pin::JointIndex j) {
      std::vector<bool> in(static_cast<size_t>(nv_), false);
      for (; j > 0; j = model_.parents[j])
        for (int c = 0; c < model_.joints[j].nv(); ++c)
          in[static_cast<size_t>(model_.joints[j].idx_v() + c)] = true;
      return in;
    };
    cut_cols_.clear();
    for (const auto & cm : m_.cuts)
    {
      const auto s1 = support(cm.joint1_id), s2 = support(cm.joint2_id);
      std::vector<CutColumn> cols;
      for (Eigen::Index c = 0; c < nv_; ++c)
      {
        const bool a = s1[static_cast<size_t>(c)], b = s2[static_cast<size_t>(c)];
        if (a || b)
          cols.push_back({c, a && b ? 0 : (a ? 1 : -1)});
      }
      cut_cols_.push_back(cols);
    }
    // a column of L^-T J^T fills only its cut's columns (its joints' supports, closed
    // under the tree's ancestors, where L^-T passes a row's part)
    kkt_pairs_.clear();
    for (size_t k = 0; k < cut_cols_.size(); ++k)
      for (size_t l = k; l < cut_cols_.size(); ++l)
      {
        CutPair pair{static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(l), {}};
        for (const auto & a : cut_cols_[k])
          for (const auto & b : cut_cols_[l])
            if (a.col == b.col)
              pair.rows.push_back(a.col);
        if (!pair.rows.empty())
          kkt_pairs_.push_back(std::move(pair));
      }
    kkt_par_.assign(static_cast<size_t>(nv_), -1);
    for (pin::JointIndex j = 1; j < static_cast<pin::JointIndex>(model_.njoints); ++j)
    {
      const int first = model_.joints[j].idx_v(), n = model_.joints[j].nv();
      const pin::JointIndex parent = model_.parents[j];
      kkt_par_[static_cast<size_t>(first)] =
        parent > 0 ? model_.joints[parent].idx_v() + model_.joints[parent].nv() - 1 : -1;
      for (int r = 1; r < n; ++r)
        kkt_par_[static_cast<size_t>(first + r)] = first + r - 1;
    }
    kkt_l_ = MatrixXd::Zero(nv_, nv_);
    kkt_jt_ = MatrixXd::Zero(nv_, nc_);
    kkt_d_ = MatrixXd::Zero(nc_, nc_);
    kkt_f_ = VectorXd::Zero(nv_);
    kkt_rhs_ = VectorXd::Zero(nc_);
    lambda_ = VectorXd::Zero(nc_);
  }

  namespace
  {
    // The classical acceleration (world axes) at a = 0 of the world point p on joint j, from
    // the world spatial velocity and bias acceleration of world_bias() (data.ov, data.oa).
    Vector3d bias_point_acceleration(const pin::Data & d, pin::JointIndex j, const Vector3d & p)
    {
      if (j == 0)
        return Vector3d::Zero();
      const pin::Motion & vj = d.ov[j];
      const pin::Motion & aj = d.oa[j];
      const Vector3d w = vj.angular();
      return aj.linear() + aj.angular().cross(p) + w.cross(vj.linear() + w.cross(p));
    }
  } // namespace

  // b = C(q, v) v + g (into kkt_f_ as -b) by RNEA in world axes from CRBA's (WORLD)
  // placements and joint Jacobians: per 1-DOF joint i with column S_i = data.J.col(idx_v),
  // ov_i = ov_parent + S_i v_i, oa_i = oa_parent + ov_parent x S_i v_i (S_i is fixed in its
  // body), f_i = I_i (oa_i - g) + ov_i x* I_i ov_i; b_i = S_i . (f_i + its subtree's).
  void Solver::world_bias(const VectorXd & v)
  {
    data_.ov[0].setZero();
    data_.oa[0].setZero();
    const pin::Motion gravity = model_.gravity;
    for (pin::JointIndex i = 1; i < static_cast<pin::JointIndex>(model_.njoints); ++i)
    {
      const pin::JointIndex p = model_.parents[i];
      const int k = model_.joints[i].idx_v();
      const pin::Motion vs = pin::Motion(data_.J.col(k)) * v[k];
      data_.ov[i] = data_.ov[p] + vs;
      data_.oa[i] = data_.oa[p] + data_.ov[p].cross(vs);
      const pin::Inertia oi = data_.oMi[i].act(model_.inertias[i]);
      data_.of[i] = oi * (data_.oa[i] - gravity) + data_.ov[i].cross(oi * data_.ov[i]);
    }
    for (pin::JointIndex i = static_cast<pin::JointIndex>(model_.njoints) - 1; i > 0; --i)
    {
      const int k = model_.joints[i].idx_v();
      kkt_f_[k] = -data_.J.col(k).dot(data_.of[i].toVector());
      const pin::JointIndex p = model_.parents[i];
      if (p > 0)
        data_.of[p] += data_.of[i];
    }
  }

  void Solver::frame_jacobian(const VectorXd & q, pin::FrameIndex f, pin::Data::Matrix6x & jac)
  {
    if (jacobians_at_q_)
      pin::getFrameJacobian(model_, data_, f, pin::LOCAL_WORLD_ALIGNED, jac);
    else
      pin::computeFrameJacobian(model_, data_, q, f, pin::LOCAL_WORLD_ALIGNED, jac);
  }

  double Solver::acceleration(const VectorXd & q, const VectorXd & v, VectorXd & a, double t)
  {
    if (!kkt_)
    {
      const double power = forces(q, v, tau_, m_.damper, t);
      a = pin::constraintDynamics(model_, data_, q, v, tau_, m_.cuts, cdatas_);
      lambda_ = data_.lambda_c;
      return power;
    }
    // M (upper triangle), the world joint Jacobians and placements (the force elements'
    // frame Jacobians read from them); then b = C(q, v) v + g
    pin::crba(model_, data_, q, pin::Convention::WORLD);
    jacobians_at_q_ = true;
    const double power = forces(q, v, tau_, m_.damper, t);
    jacobians_at_q_ = false;
    world_bias(v); // kkt_f_ = -b
    // per cut k: J_k = R1^T (J_p1 - J_p2) and J_k a = R1^T (a_p2 - a_p1) at a = 0
    for (size_t k = 0; k < m_.cuts.size(); ++k)
    {
      const auto & cm = m_.cuts[k];
      const Eigen::Index row = 3 * static_cast<Eigen::Index>(k);
      const pin::SE3 o1 = cm.joint1_id > 0 ? data_.oMi[cm.joint1_id] * cm.joint1_placement
                                           : cm.joint1_placement;
      const pin::SE3 o2 = cm.joint2_id > 0 ? data_.oMi[cm.joint2_id] * cm.joint2_placement
                                           : cm.joint2_placement;
      const Matrix3d r1t = o1.rotation().transpose();
      const Vector3d p1 = o1.translation(), p2 = o2.translation();
      kkt_jt_.middleCols<3>(row).setZero();
      for (const auto & cc : cut_cols_[k])
      {
        const auto col = data_.J.col(cc.col);
        const Vector3d lin = col.head<3>(), ang = col.tail<3>();
        Vector3d u;
        if (cc.sign == 0)
          u = ang.cross(p1 - p2);
        else if (cc.sign > 0)
          u = lin + ang.cross(p1);
        else
          u = -(lin + ang.cross(p2));
        kkt_jt_.block<1, 3>(cc.col, row) = (r1t * u).transpose();
      }
      kkt_rhs_.segment<3>(row) = r1t
                                 * (bias_point_acceleration(data_, cm.joint2_id, p2)
                                    - bias_point_acceleration(data_, cm.joint1_id, p1));
    }
    // M = L^T L (Featherstone's LTL, no fill-in on the tree); Y = L^-T J^T, z = L^-T f;
    // (Y^T Y) lambda = rhs - Y^T z; a = L^-1 (z + Y lambda)
    if (!tree_factor())
    {
      a = pin::constraintDynamics(model_, data_, q, v, tau_, m_.cuts, cdatas_);
      lambda_ = data_.lambda_c;
      return power;
    }
    kkt_f_ += tau_;
    tree_solve_lt(kkt_f_.data());
    for (Eigen::Index c = 0; c < nc_; ++c)
      tree_solve_lt(kkt_jt_.col(c).data());
    // D = Y^T Y (lower triangle), cut pair by cut pair on the rows both may fill
    kkt_d_.setZero();
    pair_products(
      kkt_pairs_, [this](Eigen::Index c, Eigen::Index row) { return kkt_jt_(row, c); }, kkt_d_);
    kkt_dl_.compute(kkt_d_);
    kkt_rhs_.noalias() -= kkt_jt_.transpose() * kkt_f_;
    lambda_ = kkt_dl_.solve(kkt_rhs_);
    kkt_f_.noalias() += kkt_jt_ * lambda_;
    tree_solve_l(kkt_f_.data());
    a = kkt_f_;
    return power;
  }

  // M = L^T L in place on a copy of crba's upper triangle (RBDA 6.5): L_kk in (k, k), L_ki
  // (i an ancestor row of k) in (i, k); false if M is not positive definite.
  bool Solver::tree_factor()
  {
    kkt_l_.triangularView<Eigen::Upper>() = data_.M.triangularView<Eigen::Upper>();
    double * h = kkt_l_.data();
    const Eigen::Index n = nv_;
    auto at = [&](int i, int k) -> double & { return h[i + k * n]; };
    for (int k = nv_ - 1; k >= 0; --k)
    {
      if (!(at(k, k) > 0.0))
        return false;
      const double d = std::sqrt(at(k, k));
      at(k, k) = d;
      for (int i = kkt_par_[static_cast<size_t>(k)]; i >= 0; i = kkt_par_[static_cast<size_t>(i)])
        at(i, k) /= d;
      for (int i = kkt_par_[static_cast<size_t>(k)]; i >= 0; i = kkt_par_[static_cast<size_t>(i)])
      {
        const double lki = at(i, k);
        for (int j = i; j >= 0; j = kkt_par_[static_cast<size_t>(j)])
          at(j, i) -= lki * at(j, k);
      }
    }
    return true;
  }

  // b <- L^-T b (leaves first, each row's part passed to its ancestors).
  void Solver::tree_solve_lt(double * b) const
  {
    const double * h = kkt_l_.data();
    const Eigen::Index n = nv_;
    for (int i = nv_ - 1; i >= 0; --i)
    {
      if (b[i] == 0.0)
        continue;
      b[i] /= h[i + i * n];
      const double bi = b[i];
      for (int j = kkt_par_[static_cast<size_t>(i)]; j >= 0; j = kkt_par_[static_cast<size_t>(j)])
        b[j] -= h[j + i * n] * bi;
    }
  }

  // x <- L^-1 x (the root first).
  void Solver::tree_solve_l(double * x) const
  {
    const double * h = kkt_l_.data();
    const Eigen::Index n = nv_;
    for (int i = 0; i < nv_; ++i)
    {
      double xi = x[i];
      for (int j = kkt_par_[static_cast<size_t>(i)]; j >= 0; j = kkt_par_[static_cast<size_t>(j)])
        xi -= h[j + i * n] * x[j];
      x[i] = xi / h[i + i * n];
    }
  }

  void Solver::state_rate(const VectorXd & x, double t, VectorXd & a, VectorXd & out)
  {
    rate_q_ = x.head(nv_);
    rate_v_ = x.segment(nv_, nv_);
    const VectorXd &q = rate_q_, &v = rate_v_;
    const double power = acceleration(q, v, a, t);
    out.head(nv_) = v;
    out.segment(nv_, nv_) = a;
    out[2 * nv_] = power;
    if (m_.road_state)
    {
      out[2 * nv_ + 1] = road_power_;
      out[2 * nv_ + 2] = 1.0;
    }
  }

  VectorXd Solver::rhs(double t, const VectorXd & x)
  {
    if (x.size() != m_.configuration_size())
      throw std::invalid_argument("state has the wrong size");
    VectorXd out(m_.configuration_size()), a(nv_);
    state_rate(x, t, a, out);
    return out;
  }

  // The landing time tolerances and iteration cap (pinsusp.ride.formulation: LANDING_*).
  constexpr double LANDING_DEFLECTION_TOL = 1e-12; // m
  constexpr double LANDING_TIME_TOL = 1e-12;       // s
  constexpr int LANDING_MAX_ITER = 60;

  template<class Rhs>
  bool Solver::landing_step(
    const Element & el, VectorXd & x, double t0, double t1, double dt, Rhs && f, VectorXd & k1,
    VectorXd & k2, VectorXd & k3, VectorXd & k4, VectorXd & xs)
  {
    const int n = nv_;
    double a = 0.0, b = dt;
    double fa = tyre_deflection(el, x.head(n), t0);
    const int before = fa > 0.0 ? -1 : 1; // held airborne (landing) / in contact (lift-off)
    contact_mode = before;
    VectorXd xa = x, xc = x;
    rk4_step(xa, t0, t1, dt, f, k1, k2, k3, k4, xs);
    double fb = tyre_deflection(el, xa.head(n), t1);
    if (!((fa > 0.0 && fb < 0.0) || (fa < 0.0 && fb > 0.0)))
    {
      contact_mode = 0;
      return false;
    }
    // Illinois: regula falsi, halving the kept end's value when one end is kept twice
    double tau = b, fc = fb;
    int side = 0;
    for (int it = 0; it < LANDING_MAX_ITER; ++it)
    {
      tau = (a * fb - b * fa) / (fb - fa);
      xc = x;
      rk4_step(xc, t0, t0 + tau, tau, f, k1, k2, k3, k4, xs);
      fc = tyre_deflection(el, xc.head(n), t0 + tau);
      if (fc != 0.0 && (fc > 0.0) == (fa > 0.0))
      {
        a = tau;
        fa = fc;
        if (side == 1)
          fb *= 0.5;
        side = 1;
      }
      else if (fc != 0.0)
      {
        b = tau;
        fb = fc;
        if (side == -1)
          fa *= 0.5;
        side = -1;
      }
      if (!(std::abs(fc) >= LANDING_DEFLECTION_TOL) || b - a < LANDING_TIME_TOL)
        break;
    }
    contact_mode = -before;
    x = xc;
    rk4_step(x, t0 + tau, t1, dt - tau, f, k1, k2, k3, k4, xs);
    contact_mode = 0;
    return true;
  }

  RunResult Solver::run_configuration(
    const VectorXd & x0, int n_steps, double dt, int every, bool projection,
    double position_tol, double velocity_tol, long first_step)
  {
    const int n = nv_;
    const auto nx = m_.configuration_size();
    if (x0.size() != nx)
      throw std::invalid_argument("state has the wrong size");
    RunResult res;
    std::vector<VectorXd> rec;
    VectorXd x = x0, k1(nx), k2(nx), k3(nx), k4(nx), xs(nx), a(n);
    // several unilateral tyres (the four-post ride): pinsusp.vehicle.landing's split
    const bool several = unilateral_tyres().size() > 1;
    StageCache * cache = several ? stage_cache : nullptr;
    if (cache)
    {
      std::lock_guard<std::mutex> lock(cache->mutex);
      if (first_step == 0 || cache->dt != dt)
        cache->entries.clear();
      cache->dt = dt;
    }
    long stage_step = -1; // >= 0: the next right-hand side is that step's first stage
    auto f = [&](const VectorXd & s, double t, VectorXd & out) {
      state_rate(s, t, a, out);
      if (stage_step >= 0)
      {
        const std::uint64_t key = StageCache::hash(s.head(n), s.segment(n, n));
        std::lock_guard<std::mutex> lock(cache->mutex);
        if (StageCache::Entry * e = cache->slot(stage_step, key, t))
        {
          e->a = a;
          e->tyre_forces = tyre_forces_;
        }
        stage_step = -1;
      }
      return true;
    };
    const Element * tyre = several ? nullptr : unilateral_tyre();
    VectorXd x_start;
    std::vector<double> dv0, dv1;
    bool placed = false; // data_.oMi at x's q: the last projection's Jacobians were there
    for (int k = 1; k <= n_steps; ++k)
    {
      const double t0 = static_cast<double>(first_step + k - 1) * dt;
      const double t = static_cast<double>(first_step + k) * dt;
      if (several)
      {
        x_start = x;
        tyre_deflections(x.head(n), t0, dv0, placed);
        if (cache)
          stage_step = first_step + k - 1;
        rk4_step(x, t0, t, dt, f, k1, k2, k3, k4, xs);
        tyre_deflections(x.head(n), t, dv1);
        bool crossed = false;
        for (size_t i = 0; i < dv0.size(); ++i)
          crossed = crossed || ((dv0[i] < 0.0) != (dv1[i] < 0.0));
        if (crossed)
        {
          x = x_start;
          split_step(x, t0, dt, dv0);
        }
      }
      // a unilateral tyre landing or lifting off in the step: the step split at d = 0
      const double d0 = tyre ? tyre_deflection(*tyre, x.head(n), t0) : 0.0;
      if (d0 != 0.0)
        x_start = x;
      if (!several)
        rk4_step(x, t0, t, dt, f, k1, k2, k3, k4, xs);
      double d1 = 0.0;
      if (d0 != 0.0)
        d1 = tyre_deflection(*tyre, x.head(n), t);
      if ((d0 > 0.0 && d1 < 0.0) || (d0 < 0.0 && d1 > 0.0))
      {
        VectorXd xl = x_start;
        if (landing_step(*tyre, xl, t0, t, dt, f, k1, k2, k3, k4, xs))
          x = xl;
      }
      // the clock is the step's time (first_step + k) dt, not the RK4 sum of its stages
      // (whose last bit follows a landing split): RideFormulation.end_step does the same
      if (m_.road_state)
        x[nx - 1] = t;
      if (projection && !std::isfinite(x.sum())) // as the Python end_step: before projecting
      {
        res.code = DIVERGED;
        res.t = t;
        res.reason = NOT_FINITE;
        break;
      }
      if (projection)
      {
        VectorXd & q = proj_q_;
        VectorXd & v = proj_v_;
        q = x.head(n);
        v = x.segment(n, n);
        int reason = NO_REASON;
        double value = 0.0;
        placed = false;
        if (!project(q, v, position_tol, velocity_tol, 10, reason, value))
        {
          res.code = DIVERGED;
          res.t = t;
          res.reason = reason;
          if (reason == PROJECTION_FAILED)
            res.values = {value};
          break;
        }
        x.head(n) = q;
        x.segment(n, n) = v;
        placed = true;
        if (cache) // e_ and jc_ are at the projected q: the checks pass's |eta|, |J v|
        {
          const std::uint64_t key = StageCache::hash(q, v);
          const double jv = (jc_ * v).norm();
          std::lock_guard<std::mutex> lock(cache->mutex);
          if (StageCache::Entry * e = cache->slot(first_step + k, key, t))
          {
            e->has_checks = true;
            e->e_norm = e_.norm();
            e->jv_norm = jv;
          }
        }
      }
      else if (!std::isfinite(x.sum()))
      {
        res.code = DIVERGED;
        res.t = t;
        res.reason = NOT_FINITE;
        break;
      }
      res.done = k;
      if (k % every == 0 || k == n_steps)
      {
        rec.push_back(x);
        res.steps.push_back(k);
      }
    }
    res.states = stack_rows(rec, nx);
    return res;
  }

  // ---- checks of recorded states (pinsusp.dynamics.configuration checks) -----------------
  // Per row of (Q, V): |eta| (m), |J v| (m/s), H = T + V (J), T (J), then p8 in the world
  // (3, m) and the world rotation of joint `knuckle_joint` (9, row-major) for the report
  // coordinates.  V = gravity potential + the force elements' (Solver::potential; for the
  // default elements 1/2 ks (q_slide - rest)^2 + 1/2 kt (z_p8 - y_free)^2,
  // pinsusp.model.forces.potential_energy).
  RowMatrixXd Solver::dynamics_records(
    const RowMatrixXd & qs, const RowMatrixXd & vs, const std::vector<double> & ts)
  {
    if (static_cast<Eigen::Index>(ts.size()) != qs.rows())
      throw std::invalid_argument("dynamics_records: one time per row");
    if (qs.cols() != model_.nq || vs.cols() != nv_ || qs.rows() != vs.rows())
      throw std::invalid_argument("dynamics_records: Q must be n x nq and V n x nv");
    RowMatrixXd out(qs.rows(), 1 + nv_);
    VectorXd q(model_.nq), v(nv_), a(nv_);
    for (Eigen::Index i = 0; i < qs.rows(); ++i)
    {
      q = qs.row(i).transpose();
      v = vs.row(i).transpose();
      acceleration(q, v, a, ts[static_cast<size_t>(i)]);
      out(i, 0) = tyre_force_;
      out.block(i, 1, 1, nv_) = a.transpose();
    }
    return out;
  }

  RowMatrixXd Solver::records(
    const RowMatrixXd & qs, const RowMatrixXd & vs, int knuckle_joint,
    const std::vector<double> & ts)
  {
    if (!ts.empty() && static_cast<Eigen::Index>(ts.size()) != qs.rows())
      throw std::invalid_argument("records: one time per row");
    if (qs.cols() != model_.nq || vs.cols() != nv_ || qs.rows() != vs.rows())
      throw std::invalid_argument("records: Q must be n x nq and V n x nv");
    if (knuckle_joint < 1 || knuckle_joint >= model_.njoints)
      throw std::invalid_argument("records: no joint " + std::to_string(knuckle_joint));
    RowMatrixXd out(qs.rows(), 16);
    VectorXd q(model_.nq), v(nv_);
    for (Eigen::Index i = 0; i < qs.rows(); ++i)
    {
      q = qs.row(i).transpose();
      v = vs.row(i).transpose();
      // the projection's |eta| and |J v| at this state in a four-post run (StageCache)
      bool have_checks = false;
      if (stage_cache && !ts.empty())
      {
        const double t = ts[static_cast<size_t>(i)];
        const std::uint64_t key = StageCache::hash(q, v);
        std::lock_guard<std::mutex> lock(stage_cache->mutex);
        const StageCache::Entry * e = stage_cache->find(t, key, stage_cache->time_tol(t));
        if (e && e->has_checks)
        {
          have_checks = true;
          out(i, 0) = e->e_norm;
          out(i, 1) = e->jv_norm;
        }
      }
      if (!have_checks)
      {
        closure_error(q, e_, jc_);
        out(i, 0) = e_.norm();
        out(i, 1) = (jc_ * v).norm();
      }
      // computeKineticEnergy(q, v) and computePotentialEnergy(q) on one forward kinematics
      pin::forwardKinematics(model_, data_, q, v);
      const double kinetic = pin::computeKineticEnergy(model_, data_);
      const double gravity = pin::computePotentialEnergy(model_, data_);
      const Vector3d p8 = pin::updateFramePlacement(model_, data_, m_.p8).translation();
      out(i, 2) = potential(q, ts.empty() ? 0.0 : ts[static_cast<size_t>(i)], kinetic + gravity);
      if (stage_cache && !ts.empty()) // the four-post record pass reads this row's H
      {
        const double t = ts[static_cast<size_t>(i)];
        const std::uint64_t key = StageCache::hash(q, v);
        std::lock_guard<std::mutex> lock(stage_cache->mutex);
        if (StageCache::Entry * e = stage_cache->find(t, key, stage_cache->time_tol(t)))
        {
          e->has_h = true;
          e->h_t = t;
          e->h = out(i, 2);
        }
      }
      out(i, 3) = kinetic;
      out.block<1, 3>(i, 4) = p8.transpose();
      const Matrix3d & rot = data_.oMi[static_cast<size_t>(knuckle_joint)].rotation();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          out(i, 7 + 3 * r + c) = rot(r, c);
    }
    return out;
  }

} // namespace pinsusp_native
