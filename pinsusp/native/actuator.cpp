// Actuator space: RK4 on (theta, theta', W), theta the m driven coordinates, with the
// closed-loop kinematics solved at every stage (pinsusp.dynamics.actuator) or in m joint
// coordinates chosen again when the conditioning drops (pinsusp.dynamics.partition); see
// kernel.hpp.

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "kernel.hpp"
#include "rk4.hpp"

#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/rnea.hpp>

namespace pinsusp_native
{

  // r = [-e; q_rack - s*; y - y*] and A = d r / dv at q (pinsusp.model.kinematics); without a
  // rack (rack_index < 0) r = [-e; y - y*] and s is unused.  Square when Model::square().
  void Solver::closure_system(const VectorXd & q, double s, double y, VectorXd & r, MatrixXd & a)
  {
    closure_error(q, e_, jc_);
    a.resize(nv_, nv_);
    r.resize(nv_);
    a.topRows(nc_) = jc_;
    r.head(nc_) = -e_;
    Eigen::Index row = nc_;
    const int rack = m_.forces.rack_index;
    if (rack >= 0)
    {
      a.row(row).setZero();
      a(row, rack) = 1.0;
      r[row] = q[rack] - s;
      ++row;
    }
    jac6_.setZero();
    pin::getFrameJacobian(model_, data_, m_.p8, pin::LOCAL_WORLD_ALIGNED, jac6_);
    a.row(row) = jac6_.row(2);
    const double z = pin::updateFramePlacement(model_, data_, m_.p8).translation()[2];
    r[row] = z - m_.forces.p8_reference_z - y;
  }

  // [a_eta; 0; a_y] at q'' = 0 (pinsusp.dynamics.actuator.Reduction.drift): the wheel
  // travel's row is the last one (nv = nc + m); the rack's, if any, is a joint coordinate.
  void Solver::drift(const VectorXd & q, const VectorXd & v, VectorXd & out, bool p8_row)
  {
    pin::forwardKinematics(model_, data_, q, v, zero_);
    out.setZero(nv_);
    for (size_t k = 0; k < m_.cut_frames.size(); ++k)
    {
      const auto fa = m_.cut_frames[k].first, fb = m_.cut_frames[k].second;
      const Matrix3d rot = pin::updateFramePlacement(model_, data_, fa).rotation();
      const Vector3d acc =
        pin::getFrameClassicalAcceleration(model_, data_, fa, pin::LOCAL_WORLD_ALIGNED).linear()
        - pin::getFrameClassicalAcceleration(model_, data_, fb, pin::LOCAL_WORLD_ALIGNED).linear();
      out.segment<3>(3 * static_cast<Eigen::Index>(k)) = rot.transpose() * acc;
    }
    if (!driven_.empty())
    {
      for (size_t k = 0; k < driven_.size(); ++k)
      {
        const DrivenRow & row = driven_[k];
        if (row.index >= 0)
          continue; // a joint coordinate: its drift is zero
        // the point's classical acceleration at q'' = 0, world z
        // (pinsusp.dynamics.driven.DrivenRow.classical_z)
        const pin::SE3 place(Matrix3d::Identity(), row.point);
        const pin::Motion vel = place.actInv(data_.v[row.joint]);
        const pin::Motion acc = place.actInv(data_.a[row.joint]);
        const Vector3d local = acc.linear() + vel.angular().cross(vel.linear());
        out[nc_ + static_cast<Eigen::Index>(k)] =
          (data_.oMi[row.joint].rotation() * local)[2];
      }
    }
    else if (p8_row)
      out[nv_ - 1] =
        pin::getFrameClassicalAcceleration(model_, data_, m_.p8, pin::LOCAL_WORLD_ALIGNED)
          .linear()[2];
  }

  // [-e; rows(q) - theta] and A for the driven rows (pinsusp.dynamics.driven.driven_system).
  void Solver::driven_system(const VectorXd & q, const VectorXd & theta, VectorXd & r, MatrixXd & a)
  {
    closure_error(q, e_, jc_); // also the joint Jacobians and placements at q
    a.setZero(nv_, nv_);
    a.topRows(nc_) = jc_;
    r.resize(nv_);
    r.head(nc_) = -e_;
    for (size_t k = 0; k < driven_.size(); ++k)
    {
      const DrivenRow & row = driven_[k];
      const Eigen::Index i = nc_ + static_cast<Eigen::Index>(k);
      const double target = theta[static_cast<Eigen::Index>(k)];
      if (row.index >= 0)
      {
        a(i, row.index) = 1.0;
        r[i] = q[row.index] - target;
        continue;
      }
      jac6_.setZero();
      pin::getFrameJacobian(
        model_, data_, static_cast<pin::JointIndex>(row.joint),
        pin::SE3(Matrix3d::Identity(), row.point), pin::LOCAL_WORLD_ALIGNED, jac6_);
      a.row(i) = jac6_.row(2);
      r[i] = (data_.oMi[row.joint].act(row.point))[2] - row.offset - target;
    }
  }

  double Solver::smallest_singular_value(const MatrixXd & a)
  {
    ata_.noalias() = a.transpose() * a;
    eig_.compute(ata_, Eigen::EigenvaluesOnly);
    return std::sqrt(std::max(eig_.eigenvalues()[0], 0.0));
  }

  // pinsusp.dynamics.actuator.Reduction.terms (m = nv - nc driven or joint coordinates).
  // p8_row = false: the last m rows of A select joint coordinates (pinsusp.dynamics.partition).
  void Solver::terms(
    const VectorXd & q, const MatrixXd & a, const VectorXd & thetad, Terms & out, bool p8_row,
    double t)
  {
    const Eigen::Index m = nv_ - nc_;
    lu_.compute(a);
    out.jqt.resize(nv_, m);
    VectorXd unit = VectorXd::Zero(nv_);
    for (Eigen::Index k = 0; k < m; ++k)
    {
      unit.setZero();
      unit[nc_ + k] = 1.0;
      out.jqt.col(k) = lu_.solve(unit);
    }
    out.v = out.jqt * thetad;
    drift(q, out.v, drift_, p8_row);
    out.jdot = -lu_.solve(drift_);
    const VectorXd grav = pin::computeGeneralizedGravity(model_, data_, q);
    out.m_theta.resize(m, m);
    for (Eigen::Index k = 0; k < m; ++k)
    {
      const VectorXd ck = out.jqt.col(k);
      const VectorXd mjk = pin::rnea(model_, data_, q, zero_, ck) - grav;
      for (Eigen::Index i = 0; i <= k; ++i) // upper triangle, mirrored: symmetric to the bit
        out.m_theta(i, k) = out.m_theta(k, i) = out.jqt.col(i).dot(mjk);
    }
    out.vel_term = out.jqt.transpose() * (pin::rnea(model_, data_, q, out.v, out.jdot) - grav);
    VectorXd tau_k(nv_);
    forces(q, out.v, tau_k, false, t);
    out.g_theta = out.jqt.transpose() * (grav - tau_k);
    if (m_.damper)
    {
      VectorXd tau_all(nv_);
      out.power = forces(q, out.v, tau_all, true, t);
      out.tau_theta = out.jqt.transpose() * (tau_all - tau_k);
    }
    else
    {
      out.power = 0.0;
      out.tau_theta.setZero(m);
    }
    const VectorXd f = out.tau_theta - out.vel_term - out.g_theta;
    const MatrixXd & mt = out.m_theta;
    if (m == 1)
      out.theta_dd = f / mt(0, 0);
    else if (m == 2) // closed form (pinsusp.dynamics.actuator.solve_mass)
    {
      const double det = mt(0, 0) * mt(1, 1) - mt(0, 1) * mt(0, 1);
      out.theta_dd.resize(2);
      out.theta_dd << (mt(1, 1) * f[0] - mt(0, 1) * f[1]) / det,
        (mt(0, 0) * f[1] - mt(0, 1) * f[0]) / det;
    }
    else
      out.theta_dd = mt.partialPivLu().solve(f);
  }

  Terms Solver::terms_at(const VectorXd & q, const VectorXd & thetad, double t)
  {
    if (!m_.square())
      throw std::invalid_argument(
        "the actuator space needs nv = nc + its driven coordinates (a 2-DOF linkage with a "
        "rack, 1-DOF without)");
    if (thetad.size() != m_.mobility())
      throw std::invalid_argument("thetad has the wrong size");
    VectorXd r;
    MatrixXd a;
    closure_system(q, 0.0, 0.0, r, a);
    Terms out;
    terms(q, a, thetad, out, true, t);
    return out;
  }

  // [eta; q_i - theta_1; ...] and its A (pinsusp.dynamics.partition).
  void Solver::partition_system(
    const VectorXd & q, const std::vector<int> & pair, const VectorXd & theta, VectorXd & r,
    MatrixXd & a)
  {
    closure_error(q, e_, jc_);
    a.setZero(nv_, nv_);
    a.topRows(nc_) = jc_;
    r.resize(nv_);
    r.head(nc_) = -e_;
    for (size_t k = 0; k < pair.size(); ++k)
    {
      const Eigen::Index row = nc_ + static_cast<Eigen::Index>(k);
      a(row, pair[k]) = 1.0;
      r[row] = q[pair[k]] - theta[static_cast<Eigen::Index>(k)];
    }
  }

  namespace
  {
    // pinsusp.dynamics.partition.EXHAUSTIVE_LIMIT and TIE
    constexpr long long exhaustive_limit = 20000;
    constexpr double tie = 1e-9;

    // C(n, m) > limit (exact: C(n, k) grows for k up to min(m, n - m))
    bool more_subsets_than(int n, int m, long long limit)
    {
      long long b = 1;
      for (int k = 0; k < std::min(m, n - m); ++k)
      {
        b = b * (n - k) / (k + 1);
        if (b > limit)
          return true;
      }
      return false;
    }

    // pinsusp.dynamics.partition.greedy_partition: pivoted Cholesky of the projector onto
    // the null space of J_eta, a pivot within the tie band of the largest to the lowest index.
    std::vector<int> greedy_partition(const MatrixXd & jac, int m)
    {
      const Eigen::Index nv = jac.cols();
      const MatrixXd p = MatrixXd::Identity(nv, nv)
                         - jac.transpose() * (jac * jac.transpose()).partialPivLu().solve(jac);
      VectorXd d = p.diagonal();
      MatrixXd low = MatrixXd::Zero(nv, m);
      std::vector<bool> free(static_cast<size_t>(nv), true);
      for (int k = 0; k < m; ++k)
      {
        double top = -std::numeric_limits<double>::infinity();
        for (Eigen::Index i = 0; i < nv; ++i)
          if (free[i])
            top = std::max(top, d[i]);
        Eigen::Index pick = -1;
        if (!(top > 0.0)) // the closures lost rank: any joint left (sigma_min(A) will tell)
        {
          for (Eigen::Index i = 0; i < nv && pick < 0; ++i)
            if (free[i])
              pick = i;
          free[pick] = false;
          continue;
        }
        for (Eigen::Index i = 0; i < nv && pick < 0; ++i)
          if (free[i] && d[i] >= (1.0 - tie) * top)
            pick = i;
        VectorXd col = p.col(pick);
        if (k > 0)
          col -= low.leftCols(k) * low.row(pick).head(k).transpose();
        col /= std::sqrt(d[pick]);
        low.col(k) = col;
        d -= col.cwiseAbs2();
        free[pick] = false;
      }
      std::vector<int> out;
      for (Eigen::Index i = 0; i < nv; ++i)
        if (!free[i])
          out.push_back(static_cast<int>(i));
      return out;
    }
  } // namespace

  // The m joints with the largest sigma_min(A) at q, over every m-subset in lexicographic
  // order (itertools.combinations; pinsusp.dynamics.partition.best_partition), or the greedy
  // choice when there are more than exhaustive_limit subsets.
  double Solver::best_partition(const VectorXd & q, std::vector<int> & best_pair, MatrixXd & best_a)
  {
    const int m = nv_ - nc_;
    std::vector<int> pair(m);
    for (int k = 0; k < m; ++k)
      pair[k] = k;
    VectorXd r;
    MatrixXd a;
    partition_system(q, pair, VectorXd::Zero(m), r, a);
    if (more_subsets_than(static_cast<int>(nv_), m, exhaustive_limit))
    {
      best_pair = greedy_partition(a.topRows(nc_), m);
      a.bottomRows(m).setZero();
      for (int k = 0; k < m; ++k)
        a(nc_ + k, best_pair[k]) = 1.0;
      best_a = a;
      return smallest_singular_value(a);
    }
    double best = -1.0;
    while (true)
    {
      a.bottomRows(m).setZero();
      for (int k = 0; k < m; ++k)
        a(nc_ + k, pair[k]) = 1.0;
      const double sigma = smallest_singular_value(a);
      if (sigma > best)
      {
        best = sigma;
        best_pair = pair;
        best_a = a;
      }
      int k = m - 1; // the next combination
      while (k >= 0 && pair[k] == nv_ - m + k)
        --k;
      if (k < 0)
        break;
      ++pair[k];
      for (int l = k + 1; l < m; ++l)
        pair[l] = pair[l - 1] + 1;
    }
    return best;
  }

  void Solver::stage_system(
    const VectorXd & q, const Anchor & an, const VectorXd & theta, VectorXd & r, MatrixXd & a)
  {
    if (an.pair.empty() && !driven_.empty())
      driven_system(q, theta, r, a);
    else if (an.pair.empty())
    {
      // the driven coordinates: (s, y), or y alone without a rack (s unused)
      const bool rack = m_.forces.rack_index >= 0;
      closure_system(q, rack ? theta[0] : 0.0, theta[theta.size() - 1], r, a);
    }
    else
      partition_system(q, an.pair, theta, r, a);
  }

  // pinsusp.dynamics.actuator.PinocchioActuator.configuration: q and A at theta.
  bool Solver::configuration(
    const Anchor & an, const Head & head, double tol, VectorXd & q, MatrixXd & a)
  {
    const Eigen::Index m = an.theta.size();
    const VectorXd theta = head.head(m);
    const VectorXd dth = theta - an.theta;
    q = an.q + an.jqt * dth;
    const double speed2 = an.thetad.squaredNorm();
    if (speed2 > 0.0)
    {
      const double tau = dth.dot(an.thetad) / speed2;
      q += (0.5 * tau * tau) * an.jdot;
    }
    VectorXd r;
    for (int it = 0; it < 10; ++it)
    {
      stage_system(q, an, theta, r, a);
      const double err = r.norm();
      if (err < tol)
        return true;
      if (!std::isfinite(err))
        return false;
      lu_.compute(a);
      if (lu_.determinant() == 0.0)
        return false;
      q -= lu_.solve(r);
    }
    return false;
  }

  void Solver::make_anchor(
    const VectorXd & q, const MatrixXd & a, const Head & head, Anchor & an, double time)
  {
    const Eigen::Index m = nv_ - nc_;
    Terms t;
    terms(q, a, head.segment(m, m), t, an.pair.empty(), time);
    an.q = q;
    an.theta = head.head(m);
    an.thetad = head.segment(m, m);
    an.jqt = t.jqt;
    an.jdot = t.jdot;
    an.der.resize(m + 1);
    an.der << t.theta_dd, t.power;
  }

  VectorXd Solver::pack(const Head & head, const Anchor & an) const
  {
    const Eigen::Index m = nv_ - nc_;
    const auto l = m_.actuator_layout(!an.pair.empty());
    VectorXd x(l.size);
    x.segment(l.head, 2 * m + 1) = head;
    x.segment(l.q, nv_) = an.q;
    x.segment(l.theta, m) = an.theta;
    x.segment(l.thetad, m) = an.thetad;
    for (Eigen::Index i = 0; i < nv_; ++i)
      for (Eigen::Index k = 0; k < m; ++k)
        x[l.jqt + m * i + k] = an.jqt(i, k);
    x.segment(l.jdot, nv_) = an.jdot;
    x.segment(l.der, m + 1) = an.der;
    if (!an.pair.empty())
    {
      for (Eigen::Index k = 0; k < m; ++k)
        x[l.pair + k] = an.pair[k];
      x[l.pair + m] = an.sigma_ref;
    }
    return x;
  }

  void Solver::unpack(const VectorXd & x, Head & head, Anchor & an) const
  {
    const Eigen::Index m = nv_ - nc_;
    const bool partitioned = x.size() == m_.state_size(true);
    const auto l = m_.actuator_layout(partitioned);
    head = x.segment(l.head, 2 * m + 1);
    an.q = x.segment(l.q, nv_);
    an.theta = x.segment(l.theta, m);
    an.thetad = x.segment(l.thetad, m);
    an.jqt.resize(nv_, m);
    for (Eigen::Index i = 0; i < nv_; ++i)
      for (Eigen::Index k = 0; k < m; ++k)
        an.jqt(i, k) = x[l.jqt + m * i + k];
    an.jdot = x.segment(l.jdot, nv_);
    an.der = x.segment(l.der, m + 1);
    an.pair.clear();
    if (partitioned)
    {
      for (Eigen::Index k = 0; k < m; ++k)
        an.pair.push_back(static_cast<int>(x[l.pair + k]));
      an.sigma_ref = x[l.pair + m];
    }
  }

  // RK4 on (theta, theta', W), kinematics solved at every stage.  switch_ratio = 0:
  // theta = the driven coordinates ((s, y), or y without a rack), stop when
  // sigma_min(A) < min_singular_value (pinsusp.dynamics.actuator); switch_ratio > 0: theta = m
  // joint coordinates, chosen again when sigma_min(A) falls below switch_ratio times its value
  // at the last choice (pinsusp.dynamics.partition).
  RunResult Solver::run_actuator(
    const VectorXd & x0, int n_steps, double dt, int every, double tol,
    double min_singular_value, double switch_ratio, long first_step,
    const std::vector<DrivenRow> & driven)
  {
    const bool partitioned = switch_ratio > 0.0;
    if (partitioned && !driven.empty())
      throw std::invalid_argument("driven rows are for the actuator space, not a partition");
    if (!driven.empty() && static_cast<int>(driven.size()) != m_.mobility())
      throw std::invalid_argument("the actuator space needs as many driven rows as the mobility");
    for (const DrivenRow & row : driven)
      if (row.index >= nv_ || row.joint < 0 || row.joint >= model_.njoints)
        throw std::invalid_argument("a driven row's index or joint is out of range");
    driven_ = driven;
    // the driven coordinates must fix the linkage; m joint coordinates do for any mobility
    // (a bushed corner's: pinsusp.dynamics.partition), and so do m driven rows
    if (!partitioned && driven_.empty() && !m_.square())
      throw std::invalid_argument(
        "the actuator space needs nv = nc + its driven coordinates (a 2-DOF linkage with a "
        "rack, 1-DOF without)");
    if (m_.mobility() < 1)
      throw std::invalid_argument("the actuator spaces need a mobility of at least 1");
    if (x0.size() != m_.state_size(partitioned))
      throw std::invalid_argument("state has the wrong size");
    const Eigen::Index m = nv_ - nc_;
    Head head, k1, k2, k3, k4, hs;
    Anchor an;
    unpack(x0, head, an);
    RunResult res;
    std::vector<VectorXd> rec;
    VectorXd q;
    MatrixXd a;
    Terms tm;
    auto fail = [&](int c, double t, int reason, std::vector<double> values) {
      res.code = c;
      res.t = t;
      res.reason = reason;
      res.values = std::move(values);
    };
    // the state's coordinates, for the message: theta and its joints (-1: driven coordinates)
    auto where = [&](const Head & h) {
      std::vector<double> out(h.data(), h.data() + m);
      for (Eigen::Index k = 0; k < m; ++k)
        out.push_back(partitioned ? static_cast<double>(an.pair[k]) : -1.0);
      return out;
    };
    // dx/dt at stage state s (time t); false on a kinematics failure.
    auto f = [&](const Head & s, double t, Head & out) {
      out.setZero(2 * m + 1);
      out.head(m) = s.segment(m, m);
      if (s.head(m) == an.theta && s.segment(m, m) == an.thetad)
      {
        out.segment(m, m + 1) = an.der;
        return true;
      }
      if (!configuration(an, s, tol, q, a))
      {
        fail(KINEMATICS_FAILED, t, KINEMATICS, where(s));
        return false;
      }
      terms(q, a, s.segment(m, m), tm, !partitioned, t);
      out.segment(m, m) = tm.theta_dd;
      out[2 * m] = tm.power;
      return true;
    };
    for (int k = 1; k <= n_steps; ++k)
    {
      const double t0 = static_cast<double>(first_step + k - 1) * dt;
      const double t = static_cast<double>(first_step + k) * dt;
      if (!rk4_step(head, t0, t, dt, f, k1, k2, k3, k4, hs))
        break;
      // end_step: refresh the anchor, stop before A becomes singular
      if (!std::isfinite(head.sum()))
      {
        fail(DIVERGED, t, NOT_FINITE, {});
        break;
      }
      Anchor next;
      if (!configuration(an, head, tol, q, a))
      {
        fail(KINEMATICS_FAILED, t, KINEMATICS, where(head));
        break;
      }
      double sigma = smallest_singular_value(a);
      next.pair = an.pair;
      next.sigma_ref = an.sigma_ref;
      if (partitioned && sigma < switch_ratio * an.sigma_ref)
      {
        // the same state in the best-conditioned set of joint coordinates
        lu_.compute(a);
        VectorXd v = VectorXd::Zero(nv_);
        VectorXd unit = VectorXd::Zero(nv_);
        for (Eigen::Index c = 0; c < m; ++c)
        {
          unit.setZero();
          unit[nc_ + c] = 1.0;
          v += lu_.solve(unit) * head[m + c];
        }
        sigma = best_partition(q, next.pair, a);
        if (sigma < min_singular_value)
        {
          fail(SINGULAR, t, NO_INDEPENDENT_PAIR,
               {sigma, min_singular_value, static_cast<double>(m)});
          break;
        }
        next.sigma_ref = sigma;
        for (Eigen::Index c = 0; c < m; ++c)
        {
          head[c] = q[next.pair[c]];
          head[m + c] = v[next.pair[c]];
        }
      }
      else if (!partitioned && sigma < min_singular_value)
      {
        std::vector<double> values(head.data(), head.data() + m);
        values.push_back(sigma);
        values.push_back(min_singular_value);
        fail(SINGULAR, t, ACTUATOR_SINGULAR, values);
        break;
      }
      make_anchor(q, a, head, next, t);
      an = next;
      res.done = k;
      if (k % every == 0 || k == n_steps)
      {
        rec.push_back(pack(head, an));
        res.steps.push_back(k);
      }
    }
    res.states = stack_rows(rec, x0.size());
    return res;
  }

} // namespace pinsusp_native
