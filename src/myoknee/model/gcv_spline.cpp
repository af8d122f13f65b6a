#include "myoknee/model/gcv_spline.h"

#include "myoknee/error.h"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseLU>

#include <algorithm>
#include <cmath>
#include <string>

namespace myoknee::model {
namespace {

constexpr int kMaxOrder = 8;  // 2m for the heptic spline

// Falling factorial k!/(k-r)! (0 when r > k): the factor of u^(k-r) in d^r/du^r u^k.
constexpr double fallingFactorial(int k, int r) {
  if (r > k) return 0.0;
  double f = 1.0;
  for (int i = 0; i < r; ++i) f *= static_cast<double>(k - i);
  return f;
}

// Row vector c with q^(r)(u0) = c . b for q(u) = sum_k b_k u^k (u0 is 0 or 1).
Eigen::RowVectorXd derivativeRow(int order2m, int r, double u0) {
  Eigen::RowVectorXd c = Eigen::RowVectorXd::Zero(order2m);
  for (int k = r; k < order2m; ++k) c[k] = fallingFactorial(k, r) * (k == r ? 1.0 : std::pow(u0, k - r));
  return c;
}

}  // namespace

GCVSpline::GCVSpline(int degree, const std::vector<double>& x, const std::vector<double>& y) {
  if (degree != 1 && degree != 3 && degree != 5 && degree != 7)
    throw InputError("GCVSpline: degree must be 1, 3, 5 or 7, got " + std::to_string(degree));
  const int m = (degree + 1) / 2;
  const int order2m = 2 * m;
  const int n = static_cast<int>(x.size());
  if (y.size() != x.size())
    throw InputError("GCVSpline: x has " + std::to_string(x.size()) + " values but y has " + std::to_string(y.size()));
  // OpenSim/GCVSPL need at least 2m = degree + 1 points.
  if (n < order2m)
    throw InputError("GCVSpline: a degree-" + std::to_string(degree) + " spline needs at least " +
                     std::to_string(order2m) + " points, got " + std::to_string(n));
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
      throw InputError("GCVSpline: point " + std::to_string(i) + " is not finite");
    if (i > 0 && !(x[i] > x[i - 1]))
      throw InputError("GCVSpline: x must be strictly increasing (x[" + std::to_string(i) + "] <= x[" +
                       std::to_string(i - 1) + "])");
  }
  m_ = m;
  x_.assign(x.begin(), x.end());

  // Hermite form on one interval in the unit variable u = (t - x_i)/h: q(u) = sum_k b_k u^k is
  // fixed by e = [q^(j)(0), q^(j)(1)], j = 0..m-1, through b = Hinv e, where q^(j) = h^j f^(j).
  Eigen::MatrixXd hermite = Eigen::MatrixXd::Zero(order2m, order2m);
  for (int j = 0; j < m; ++j) {
    hermite.row(j) = derivativeRow(order2m, j, 0.0);
    hermite.row(m + j) = derivativeRow(order2m, j, 1.0);
  }
  const Eigen::MatrixXd hinv = hermite.fullPivLu().inverse();

  // Unknowns: D(i, j) = H^j f^(j)(x_i), j = 1..m-1, with H the mean spacing (keeps them O(y)).
  const int nd = m - 1;
  const double hMean = (x_[n - 1] - x_[0]) / (n - 1);
  std::vector<double> h(n - 1);
  for (int i = 0; i + 1 < n; ++i) h[i] = x_[i + 1] - x_[i];
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n * nd);

  if (nd > 0) {
    // G(r, u0) = c(r, u0) Hinv gives q^(r)(u0) as a combination of the end data e.
    std::vector<Eigen::RowVectorXd> g0(order2m), g1(order2m);
    for (int r = m; r <= order2m - 2; ++r) {
      g0[r] = derivativeRow(order2m, r, 0.0) * hinv;
      g1[r] = derivativeRow(order2m, r, 1.0) * hinv;
    }
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(static_cast<size_t>(n) * nd * 2 * order2m);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n * nd);
    // Adds s * q_i^(r)(u0) of interval i to equation `row`, the y terms going to the right side.
    auto addInterval = [&](int row, int i, const Eigen::RowVectorXd& g, double s) {
      const double w = h[i] / hMean;
      rhs[row] -= s * (g[0] * y[i] + g[m] * y[i + 1]);
      double wj = 1.0;
      for (int j = 1; j < m; ++j) {
        wj *= w;
        triplets.emplace_back(row, i * nd + (j - 1), s * g[j] * wj);
        triplets.emplace_back(row, (i + 1) * nd + (j - 1), s * g[m + j] * wj);
      }
    };
    for (int i = 0; i < n; ++i) {
      for (int r = m; r <= order2m - 2; ++r) {
        const int row = i * nd + (r - m);
        if (i == 0) {
          // Natural end: f^(r)(x_0) = 0 for r = m..2m-2.
          addInterval(row, 0, g0[r], std::pow(hMean / h[0], r));
        } else if (i == n - 1) {
          addInterval(row, n - 2, g1[r], std::pow(hMean / h[n - 2], r));
        } else {
          // Continuity of f^(r) at the interior knot x_i: (H/h_{i-1})^r q_{i-1}^(r)(1) = (H/h_i)^r q_i^(r)(0).
          addInterval(row, i - 1, g1[r], std::pow(hMean / h[i - 1], r));
          addInterval(row, i, g0[r], -std::pow(hMean / h[i], r));
        }
      }
    }
    Eigen::SparseMatrix<double> a(n * nd, n * nd);
    a.setFromTriplets(triplets.begin(), triplets.end());
    Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
    lu.compute(a);
    if (lu.info() != Eigen::Success) throw InputError("GCVSpline: the spline system is singular");
    d = lu.solve(rhs);
  }

  // Segment polynomials: extensions at both ends and b = Hinv e on each interval.
  anchor_.assign(n + 1, 0.0);
  invH_.assign(n + 1, 0.0);
  coef_.assign(static_cast<size_t>(n + 1) * order2m, 0.0);
  Eigen::VectorXd e(order2m);
  for (int i = 0; i + 1 < n; ++i) {
    const double w = h[i] / hMean;
    e[0] = y[i];
    e[m] = y[i + 1];
    double wj = 1.0;
    for (int j = 1; j < m; ++j) {
      wj *= w;
      e[j] = wj * d[i * nd + (j - 1)];
      e[m + j] = wj * d[(i + 1) * nd + (j - 1)];
    }
    const Eigen::VectorXd b = hinv * e;
    anchor_[i + 1] = x_[i];
    invH_[i + 1] = 1.0 / h[i];
    for (int k = 0; k < order2m; ++k) coef_[(i + 1) * order2m + k] = b[k];
  }
  // Left extension: the Taylor polynomial of degree m-1 of the first interval at x_0 (same u scale).
  anchor_[0] = x_[0];
  invH_[0] = invH_[1];
  for (int k = 0; k < m; ++k) coef_[k] = coef_[order2m + k];
  // Right extension: q_{n-2}^(k)(1)/k! for k < m, in the last interval's u scale.
  anchor_[n] = x_[n - 1];
  invH_[n] = invH_[n - 1];
  const double* last = &coef_[static_cast<size_t>(n - 1) * order2m];
  for (int k = 0; k < m; ++k) {
    double sum = 0.0;
    for (int l = k; l < order2m; ++l) sum += fallingFactorial(l, k) * last[l];
    coef_[static_cast<size_t>(n) * order2m + k] = sum / fallingFactorial(k, k);
  }
}

int GCVSpline::segmentOf(double t) const {
  const int n = static_cast<int>(x_.size());
  if (t < x_[0]) return 0;
  if (t >= x_[n - 1]) return n;
  // x[k] <= t < x[k+1] (SPLDER's interval convention) is segment k+1.
  const auto it = std::upper_bound(x_.begin(), x_.end(), t);
  return static_cast<int>(it - x_.begin());
}

double GCVSpline::calc(double t, int order) const {
  const int order2m = 2 * m_;
  if (order >= order2m) return 0.0;  // SPLDER: derivatives of order >= 2m are zero
  const int s = segmentOf(t);
  const double invH = invH_[s];
  const double u = (t - anchor_[s]) * invH;
  const double* b = &coef_[static_cast<size_t>(s) * order2m];
  // Horner sum of d^r/du^r sum_k b_k u^k = sum_{k>=r} k!/(k-r)! b_k u^(k-r), then d/dt = invH d/du.
  double acc = 0.0;
  for (int k = order2m - 1; k >= order; --k) acc = acc * u + fallingFactorial(k, order) * b[k];
  for (int r = 0; r < order; ++r) acc *= invH;
  return acc;
}

static_assert(fallingFactorial(5, 2) == 20.0);
static_assert(kMaxOrder == 8);

}  // namespace myoknee::model
