// The four-post ride in the kernel (see vehicle.hpp): the joint torsion element, the RK4 step
// split at every unilateral tyre's landing or lift-off, the records of recorded states.

#include <cmath>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <stdexcept>

#include "kernel.hpp"
#include "rk4.hpp"
#include "vehicle.hpp"

#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/energy.hpp>

namespace pinsusp_native
{
  double torsion_force(
    const ElementSpec & s, const VectorXd & q, const VectorXd & v, VectorXd & tau, bool dampers)
  {
    const double phi = q[s.index] - q[s.index_b];
    double f = s.k * (s.rest - phi);
    double power = 0.0;
    if (dampers && s.c != 0.0)
    {
      const double rate = v[s.index] - v[s.index_b];
      f -= s.c * rate;
      power = s.c * rate * rate;
    }
    tau[s.index] += f;
    tau[s.index_b] -= f;
    return power;
  }

  double torsion_potential(const ElementSpec & s, const VectorXd & q)
  {
    const double phi = q[s.index] - q[s.index_b] - s.rest;
    return 0.5 * s.k * phi * phi;
  }

  std::uint64_t StageCache::hash(const VectorXd & q, const VectorXd & v)
  {
    std::uint64_t h = 1469598103934665603ULL; // FNV-1a over the 64-bit words of q, then v
    for (const VectorXd * x : {&q, &v})
      for (Eigen::Index i = 0; i < x->size(); ++i)
      {
        std::uint64_t w;
        std::memcpy(&w, x->data() + i, sizeof w);
        h = (h ^ w) * 1099511628211ULL;
        h ^= h >> 29;
      }
    return h;
  }

  StageCache::Entry * StageCache::slot(long step, std::uint64_t key, double t)
  {
    auto it = entries.find(step);
    if (it == entries.end())
    {
      if (entries.size() >= MAX_ENTRIES)
        return nullptr;
      it = entries.emplace(step, Entry{}).first;
    }
    Entry & e = it->second;
    if (e.key != key || e.t != t)
      e = Entry{};
    e.key = key;
    e.t = t;
    return &e;
  }

  StageCache::Entry * StageCache::find(double t, std::uint64_t key, double t_tol)
  {
    if (!(dt > 0.0))
      return nullptr;
    const auto it = entries.find(std::lround(t / dt));
    if (it == entries.end() || it->second.key != key || !(std::abs(it->second.t - t) <= t_tol))
      return nullptr;
    return &it->second;
  }

  std::vector<const Element *> Solver::unilateral_tyres() const
  {
    std::vector<const Element *> out;
    for (const auto & el : m_.elements)
      if (el.spec.kind == ElementSpec::VERTICAL_TYRE && el.spec.unilateral)
        out.push_back(&el);
    return out;
  }

  namespace
  {
    // pinsusp.vehicle.landing: DEFLECTION_TOL, TIME_TOL, MAX_ITER, MAX_EVENTS
    constexpr double SPLIT_DEFLECTION_TOL = 1e-12; // m
    constexpr double SPLIT_TIME_TOL = 1e-12;       // s
    constexpr int SPLIT_MAX_ITER = 60;
    constexpr int SPLIT_MAX_EVENTS = 8;
  } // namespace

  void Solver::tyre_deflections(
    const VectorXd & q, double t, std::vector<double> & out, bool placed)
  {
    if (!placed)
      pin::forwardKinematics(model_, data_, q);
    out.clear();
    for (const auto & el : m_.elements)
      if (el.spec.kind == ElementSpec::VERTICAL_TYRE && el.spec.unilateral)
      {
        const double z = pin::updateFramePlacement(model_, data_, el.a).translation()[2];
        double r, rdot;
        road(el.spec, t, r, rdot);
        out.push_back(z - r - el.spec.rest);
      }
  }

  void Solver::split_step(VectorXd & x, double t0, double h, const std::vector<double> & d0)
  {
    const auto nx = x.size();
    const int n = nv_;
    VectorXd k1(nx), k2(nx), k3(nx), k4(nx), xs(nx), a(n);
    auto f = [&](const VectorXd & s, double t, VectorXd & out) {
      state_rate(s, t, a, out);
      return true;
    };
    auto rk4 = [&](const VectorXd & from, double t, double dt) {
      VectorXd y = from;
      rk4_step(y, t, t + dt, dt, f, k1, k2, k3, k4, xs);
      return y;
    };
    const auto tyres = unilateral_tyres();
    const size_t nt = tyres.size();
    std::vector<size_t> where(nt);
    for (size_t k = 0; k < nt; ++k)
      where[k] = static_cast<size_t>(tyres[k] - m_.elements.data());
    std::vector<bool> held(nt);
    for (size_t k = 0; k < nt; ++k)
      held[k] = d0[k] < 0.0;
    tyre_modes.assign(m_.elements.size(), 0);
    auto hold = [&]() {
      for (size_t k = 0; k < nt; ++k)
        tyre_modes[where[k]] = held[k] ? 1 : -1;
    };
    std::vector<double> ds, de, dc;
    double t = t0, rest = h;
    VectorXd xp = x, xe;
    bool done = false;
    for (int event = 0; event < SPLIT_MAX_EVENTS && !done; ++event)
    {
      hold();
      xe = rk4(xp, t, rest);
      tyre_deflections(xp.head(n), t, ds);
      tyre_deflections(xe.head(n), t + rest, de);
      std::vector<size_t> changed, ahead;
      for (size_t k = 0; k < nt; ++k)
        if ((de[k] < 0.0) != held[k])
        {
          changed.push_back(k);
          if ((ds[k] < 0.0) != held[k])
            ahead.push_back(k);
        }
      if (changed.empty())
      {
        x = xe;
        done = true;
        break;
      }
      if (!ahead.empty()) // already across at this part's start (the same event as the last)
      {
        for (size_t k : ahead)
          held[k] = !held[k];
        continue;
      }
      bool found = false;
      double best_tau = 0.0;
      size_t best_k = 0;
      VectorXd best_x;
      for (size_t k : changed)
      {
        if (ds[k] == 0.0)
          continue; // exactly on the post at the part's start: no bracket
        // Illinois on RK4 trials from the part's start (landing._crossing)
        double lo = 0.0, hi = rest, fa = ds[k], fb = de[k], tau = hi;
        int side = 0;
        VectorXd xc;
        for (int it = 0; it < SPLIT_MAX_ITER; ++it)
        {
          tau = (lo * fb - hi * fa) / (fb - fa);
          xc = rk4(xp, t, tau);
          tyre_deflections(xc.head(n), t + tau, dc);
          const double fc = dc[k];
          if (fc != 0.0 && (fc > 0.0) == (fa > 0.0))
          {
            lo = tau;
            fa = fc;
            if (side == 1)
              fb *= 0.5;
            side = 1;
          }
          else if (fc != 0.0)
          {
            hi = tau;
            fb = fc;
            if (side == -1)
              fa *= 0.5;
            side = -1;
          }
          if (!(std::abs(fc) >= SPLIT_DEFLECTION_TOL) || hi - lo < SPLIT_TIME_TOL)
            break;
        }
        if (!found || tau < best_tau)
        {
          found = true;
          best_tau = tau;
          best_k = k;
          best_x = xc;
        }
      }
      if (!found)
      {
        x = xe;
        done = true;
        break;
      }
      xp = best_x;
      t += best_tau;
      rest -= best_tau;
      held[best_k] = !held[best_k];
      if (!(rest > 0.0))
      {
        x = xp;
        done = true;
      }
    }
    if (!done)
    {
      hold();
      x = rk4(xp, t, rest);
    }
    tyre_modes.clear();
  }

  RowMatrixXd Solver::vehicle_records(
    const RowMatrixXd & qs, const RowMatrixXd & vs, const std::vector<double> & ts, int joint)
  {
    if (static_cast<Eigen::Index>(ts.size()) != qs.rows())
      throw std::invalid_argument("vehicle_records: one time per row");
    if (qs.cols() != model_.nq || vs.cols() != nv_ || qs.rows() != vs.rows())
      throw std::invalid_argument("vehicle_records: Q must be n x nq and V n x nv");
    if (joint < 0 || joint >= model_.njoints)
      throw std::invalid_argument("vehicle_records: no joint " + std::to_string(joint));
    std::vector<size_t> tyres;
    for (size_t k = 0; k < m_.elements.size(); ++k)
      if (m_.elements[k].spec.kind == ElementSpec::VERTICAL_TYRE)
        tyres.push_back(k);
    const auto nt = static_cast<Eigen::Index>(tyres.size());
    RowMatrixXd out(qs.rows(), nv_ + 3 * nt + 1);
    VectorXd q(model_.nq), v(nv_), a(nv_);
    for (Eigen::Index i = 0; i < qs.rows(); ++i)
    {
      const double t = ts[static_cast<size_t>(i)];
      q = qs.row(i).transpose();
      v = vs.row(i).transpose();
      // the run's first stage at this state (StageCache): the same arithmetic, not redone
      bool have_a = false, have_h = false;
      double h = 0.0;
      if (stage_cache)
      {
        const std::uint64_t key = StageCache::hash(q, v);
        std::lock_guard<std::mutex> lock(stage_cache->mutex);
        const StageCache::Entry * e = stage_cache->find(t, key, stage_cache->time_tol(t));
        if (e)
        {
          have_h = e->has_h && e->h_t == t;
          h = e->h;
        }
        if (e && e->a.size() == nv_)
        {
          have_a = true;
          out.block(i, 0, 1, nv_) = e->a.transpose();
          for (Eigen::Index k = 0; k < nt; ++k)
            out(i, nv_ + k) = e->tyre_forces[tyres[static_cast<size_t>(k)]];
        }
      }
      if (!have_a)
      {
        acceleration(q, v, a, t);
        out.block(i, 0, 1, nv_) = a.transpose();
        for (Eigen::Index k = 0; k < nt; ++k)
          out(i, nv_ + k) = tyre_forces_[tyres[static_cast<size_t>(k)]];
      }
      double kinetic = 0.0, gravity = 0.0;
      if (have_h)
        pin::forwardKinematics(model_, data_, q);
      else
      {
        kinetic = pin::computeKineticEnergy(model_, data_, q, v);
        gravity = pin::computePotentialEnergy(model_, data_, q);
      }
      const pin::SE3 & body = data_.oMi[static_cast<size_t>(joint)];
      for (Eigen::Index k = 0; k < nt; ++k)
      {
        const Element & el = m_.elements[tyres[static_cast<size_t>(k)]];
        double r, rdot;
        road(el.spec, t, r, rdot);
        const Vector3d p = pin::updateFramePlacement(model_, data_, el.a).translation();
        out(i, nv_ + nt + k) = r;
        out(i, nv_ + 2 * nt + k) = body.actInv(p)[2];
      }
      out(i, nv_ + 3 * nt) = have_h ? h : potential(q, t, kinetic + gravity);
    }
    return out;
  }
} // namespace pinsusp_native
