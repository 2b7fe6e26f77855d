// The JOINT_MOUNT force element (kernel.hpp): a bushed mount on its chain's n joint
// coordinates (6, or 5 for a universal joint), pinsusp.model.bushings.MountElement's arithmetic in its order (model.cpp calls
// these).  Everything is a function of the joint coordinates alone: no kinematics.

#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>

#include "kernel.hpp"

namespace pinsusp_native
{
  namespace joint_mount
  {
    using Vector6d = Eigen::Matrix<double, 6, 1>;
    using VectorM = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>; // n <= 6, no allocation

    // scipy's PPoly value (_ppoly.evaluate with nu = 0, evaluate_poly1): the interval
    // x_i <= v < x_{i+1} (the last one for v = x_{n-1}; clamped outside), then the powers of
    // s = v - x_i summed in ascending order.  c: k x (n - 1), row-major, highest power first.
    inline double ppoly(const std::vector<double> & x, const std::vector<double> & c, int k, double v)
    {
      const auto n = static_cast<std::ptrdiff_t>(x.size());
      std::ptrdiff_t i = std::upper_bound(x.begin(), x.end(), v) - x.begin() - 1;
      i = std::clamp<std::ptrdiff_t>(i, 0, n - 2);
      const double s = v - x[static_cast<size_t>(i)];
      double res = 0.0, z = 1.0;
      for (int kp = 0; kp < k; ++kp)
      {
        res = res + c[static_cast<size_t>((k - kp - 1) * (n - 1) + i)] * z;
        if (kp < k - 1)
          z *= s;
      }
      return res;
    }

    // _Table.force: the PCHIP within the table, linear with the last slope beyond it.
    inline double table_force(const RadialTable & t, double x)
    {
      const double a = std::abs(x);
      if (a <= t.dmax)
        return ppoly(t.x, t.c, 4, x);
      const double sign = x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0);
      return sign * (t.fmax + t.kend * (a - t.dmax));
    }

    // _Table.energy: W(|x|) - W(0) within the table, then the linear force's integral.
    inline double table_energy(const RadialTable & t, double x)
    {
      const double a = std::abs(x);
      if (a <= t.dmax)
        return ppoly(t.x, t.wc, 5, a) - t.w0;
      const double e = a - t.dmax;
      return t.wmax + t.fmax * e + 0.5 * t.kend * e * e;
    }

    inline VectorM gather(const MountSpec & m, const VectorXd & x)
    {
      const auto n = static_cast<Eigen::Index>(m.index.size());
      VectorM out(n);
      for (Eigen::Index j = 0; j < n; ++j)
        out[j] = x[m.index[static_cast<size_t>(j)]];
      return out;
    }

    // dV/dq_m: stiffness q_m when linear, else sum over the bushings of map^T F(map q_m).
    inline VectorM gradient(const MountSpec & m, const VectorM & qm)
    {
      if (m.linear)
        return m.stiffness * qm;
      VectorM g = VectorM::Zero(qm.size());
      for (const auto & b : m.bushings)
      {
        const Vector6d d = b.map * qm;
        Vector6d f = b.k.cwiseProduct(d);
        if (!b.table.x.empty())
          for (int i = 0; i < 2; ++i)
            f[i] = table_force(b.table, d[i]);
        g += b.map.transpose() * f;
      }
      return g;
    }

    // tau[index] -= dV/dq_m + damping q_m' (the damping only with `dampers`); returns the power
    // the damping dissipates (W).
    inline double force(
      const MountSpec & m, const VectorXd & q, const VectorXd & v, VectorXd & tau, bool dampers)
    {
      VectorM g = gradient(m, gather(m, q));
      double power = 0.0;
      if (dampers)
      {
        const VectorM vm = gather(m, v);
        const VectorM fd = m.damping * vm;
        g += fd;
        power = vm.dot(fd);
      }
      for (Eigen::Index j = 0; j < g.size(); ++j)
        tau[m.index[static_cast<size_t>(j)]] -= g[j];
      return power;
    }

    // V (J): 1/2 q_m^T stiffness q_m when linear, else the bushings' sum of W_j(delta_j).
    inline double potential(const MountSpec & m, const VectorXd & q)
    {
      const VectorM qm = gather(m, q);
      if (m.linear)
        return 0.5 * qm.dot(m.stiffness * qm);
      double v = 0.0;
      for (const auto & b : m.bushings)
      {
        const Vector6d d = b.map * qm;
        Vector6d e = (0.5 * b.k).cwiseProduct(d).cwiseProduct(d);
        if (!b.table.x.empty())
          for (int i = 0; i < 2; ++i)
            e[i] = table_energy(b.table, d[i]);
        v += e.sum();
      }
      return v;
    }

    // The constructor's check of a description (std::invalid_argument naming what is wrong).
    inline void validate(const MountSpec & m, int nv)
    {
      const auto n = static_cast<Eigen::Index>(m.index.size());
      if (n < 1 || n > 6 || m.stiffness.rows() != n || m.stiffness.cols() != n
          || m.damping.rows() != n || m.damping.cols() != n)
        throw std::invalid_argument(
          "joint mount: n <= 6 joint coordinates, n x n stiffness and damping");
      for (int i : m.index)
        if (i < 0 || i >= nv)
          throw std::invalid_argument("joint mount on no joint coordinate");
      for (const auto & b : m.bushings)
      {
        if (b.map.cols() != n)
          throw std::invalid_argument("joint mount: each bushing's map 6 x n");
        const auto & t = b.table;
        if (t.x.empty())
          continue;
        const size_t nx = t.x.size();
        if (nx < 2 || t.c.size() != 4 * (nx - 1) || t.wc.size() != 5 * (nx - 1)
            || !std::is_sorted(t.x.begin(), t.x.end()))
          throw std::invalid_argument(
            "joint mount radial table: x ascending (n >= 2), c 4 x (n - 1), wc 5 x (n - 1)");
      }
    }
  } // namespace joint_mount
} // namespace pinsusp_native
