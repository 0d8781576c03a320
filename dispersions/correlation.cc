#include "dispersions/correlation.h"

#include <boost/math/distributions/normal.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "core/math/constants.h"
#include "core/random/random_stream.h"

namespace rotorsweep::dispersions {
namespace {

using rotorsweep::math::kPi;

void RequireCorrelationMatrix(const Eigen::MatrixXd& c, Eigen::Index k, const char* who) {
  if (c.rows() != k || c.cols() != k) {
    throw std::invalid_argument(std::string(who) + ": correlation matrix is " +
                                std::to_string(c.rows()) + "x" + std::to_string(c.cols()) +
                                " for " + std::to_string(k) + " columns");
  }
  for (Eigen::Index i = 0; i < k; ++i) {
    if (c(i, i) != 1.0) throw std::invalid_argument(std::string(who) + ": diagonal must be 1");
    for (Eigen::Index j = 0; j < i; ++j) {
      if (c(i, j) != c(j, i) || !(std::abs(c(i, j)) < 1.0)) {
        throw std::invalid_argument(std::string(who) +
                                    ": correlations must be symmetric with |rho| < 1");
      }
    }
  }
}

Eigen::MatrixXd ToPearson(const Eigen::MatrixXd& rank_corr) {
  Eigen::MatrixXd r = rank_corr;
  for (Eigen::Index i = 0; i < r.rows(); ++i) {
    for (Eigen::Index j = 0; j < r.cols(); ++j) r(i, j) = i == j ? 1.0 : SpearmanToPearson(r(i, j));
  }
  return r;
}

Eigen::MatrixXd Cholesky(const Eigen::MatrixXd& c, const char* who) {
  Eigen::LLT<Eigen::MatrixXd> llt(c);
  if (llt.info() != Eigen::Success) {
    throw std::invalid_argument(std::string(who) + ": correlation matrix is not positive definite");
  }
  return llt.matrixL();
}

// 0-based ranks (ties broken by position: U columns have no ties in practice).
std::vector<Eigen::Index> Ranks(const Eigen::VectorXd& v) {
  std::vector<Eigen::Index> order(static_cast<std::size_t>(v.size()));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return v(a) < v(b); });
  std::vector<Eigen::Index> rank(order.size());
  for (std::size_t r = 0; r < order.size(); ++r) rank[static_cast<std::size_t>(order[r])] = static_cast<Eigen::Index>(r);
  return rank;
}

Eigen::VectorXd AverageRanks(const Eigen::VectorXd& v) {
  const Eigen::Index n = v.size();
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return v(a) < v(b); });
  Eigen::VectorXd r(n);
  for (Eigen::Index i = 0; i < n;) {
    Eigen::Index j = i;
    while (j + 1 < n && v(order[j + 1]) == v(order[i])) ++j;
    const double avg = 0.5 * static_cast<double>(i + j);
    for (Eigen::Index k = i; k <= j; ++k) r(order[k]) = avg;
    i = j + 1;
  }
  return r;
}

std::string Num(double x) {
  std::ostringstream s;
  s.precision(4);
  s << x;
  return s.str();
}

}  // namespace

double SpearmanToPearson(double rho_s) { return 2.0 * std::sin(kPi * rho_s / 6.0); }

std::optional<std::string> CheckPositiveDefinite(const Eigen::MatrixXd& c,
                                                 const std::vector<std::string>& names) {
  const Eigen::Index k = c.rows();
  // The smallest leading block that fails names the variable that makes the set inconsistent.
  for (Eigen::Index m = 2; m <= k; ++m) {
    Eigen::LLT<Eigen::MatrixXd> llt(c.topLeftCorner(m, m));
    if (llt.info() == Eigen::Success &&
        (llt.matrixLLT().diagonal().array() > 1e-10).all()) {
      continue;
    }
    std::vector<std::string> involved;
    std::vector<std::string> pairs;
    for (Eigen::Index i = 0; i < m; ++i) {
      bool linked = i == m - 1;
      for (Eigen::Index j = 0; j < m && !linked; ++j) linked = j != i && c(i, j) != 0.0;
      if (linked) involved.push_back(names[static_cast<std::size_t>(i)]);
      for (Eigen::Index j = 0; j < i; ++j) {
        if (c(i, j) != 0.0) {
          pairs.push_back(names[static_cast<std::size_t>(j)] + "-" +
                          names[static_cast<std::size_t>(i)] + " " + Num(c(i, j)));
        }
      }
    }
    std::string list;
    for (std::size_t i = 0; i < involved.size(); ++i) {
      list += (i == 0 ? "" : i + 1 == involved.size() ? " and " : ", ") + involved[i];
    }
    std::string p;
    for (std::size_t i = 0; i < pairs.size(); ++i) p += (i ? ", " : "") + pairs[i];
    return "the rank correlations between " + list + " are not positive definite (" + p +
           "): no joint distribution has them; weaken one of them";
  }
  return std::nullopt;
}

Eigen::MatrixXd GaussianCopula(const Eigen::MatrixXd& u, const Eigen::MatrixXd& rank_corr) {
  RequireCorrelationMatrix(rank_corr, u.cols(), "gaussian_copula");
  const Eigen::MatrixXd l = Cholesky(ToPearson(rank_corr), "gaussian_copula");
  const boost::math::normal n01(0.0, 1.0);
  Eigen::MatrixXd out(u.rows(), u.cols());
  Eigen::VectorXd z(u.cols());
  for (Eigen::Index i = 0; i < u.rows(); ++i) {
    for (Eigen::Index d = 0; d < u.cols(); ++d) z(d) = random::InverseNormalCdf(u(i, d));
    const Eigen::VectorXd zc = l * z;
    for (Eigen::Index d = 0; d < u.cols(); ++d) {
      // Keep strictly inside (0, 1): the complement keeps the upper tail's precision.
      const double v = zc(d) > 0 ? 1.0 - boost::math::cdf(boost::math::complement(n01, zc(d)))
                                 : boost::math::cdf(n01, zc(d));
      out(i, d) = std::clamp(v, 1e-300, std::nextafter(1.0, 0.0));
    }
  }
  return out;
}

Eigen::MatrixXd ImanConover(const Eigen::MatrixXd& u, const Eigen::MatrixXd& rank_corr) {
  const Eigen::Index n = u.rows(), k = u.cols();
  RequireCorrelationMatrix(rank_corr, k, "iman_conover");
  if (n < 3) throw std::invalid_argument("iman_conover: needs at least 3 runs");
  const Eigen::MatrixXd p = Cholesky(ToPearson(rank_corr), "iman_conover");
  // Scores arranged by the ranks the sample already has (deterministic, no extra randomness).
  std::vector<std::vector<Eigen::Index>> ranks(static_cast<std::size_t>(k));
  Eigen::MatrixXd s(n, k);
  for (Eigen::Index d = 0; d < k; ++d) {
    ranks[static_cast<std::size_t>(d)] = Ranks(u.col(d));
    for (Eigen::Index i = 0; i < n; ++i) {
      const double q = static_cast<double>(ranks[static_cast<std::size_t>(d)][static_cast<std::size_t>(i)] + 1) /
                       static_cast<double>(n + 1);
      s(i, d) = random::InverseNormalCdf(q);
    }
  }
  // Sample correlation of the scores (their mean is 0 by symmetry).
  Eigen::MatrixXd centered = s.rowwise() - s.colwise().mean();
  Eigen::MatrixXd t = centered.transpose() * centered;
  const Eigen::VectorXd sd = t.diagonal().cwiseSqrt();
  t = sd.cwiseInverse().asDiagonal() * t * sd.cwiseInverse().asDiagonal();
  const Eigen::MatrixXd q = Cholesky(t, "iman_conover (sample score correlation)");
  // S* = S (P Q^-1)^T = S Q^-T P^T.
  const Eigen::MatrixXd m = p * q.triangularView<Eigen::Lower>().solve(
                                    Eigen::MatrixXd::Identity(k, k));
  const Eigen::MatrixXd s_star = s * m.transpose();
  Eigen::MatrixXd out(n, k);
  for (Eigen::Index d = 0; d < k; ++d) {
    std::vector<double> sorted(u.col(d).data(), u.col(d).data() + n);
    std::sort(sorted.begin(), sorted.end());
    const std::vector<Eigen::Index> target = Ranks(s_star.col(d));
    for (Eigen::Index i = 0; i < n; ++i) out(i, d) = sorted[static_cast<std::size_t>(target[static_cast<std::size_t>(i)])];
  }
  return out;
}

double SpearmanRho(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size() || a.size() < 2) {
    throw std::invalid_argument("SpearmanRho: need two samples of equal size >= 2");
  }
  const Eigen::VectorXd ra = AverageRanks(a), rb = AverageRanks(b);
  const Eigen::VectorXd ca = ra.array() - ra.mean(), cb = rb.array() - rb.mean();
  return ca.dot(cb) / std::sqrt(ca.squaredNorm() * cb.squaredNorm());
}

}  // namespace rotorsweep::dispersions
