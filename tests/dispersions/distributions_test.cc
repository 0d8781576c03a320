// Scalar distributions: quantiles against closed forms, sample moments, true truncation (KS test
// against the truncated density), parameter rules.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/math/constants.h"
#include "core/random/random_stream.h"
#include "dispersions/distributions.h"

namespace rotorsweep::dispersions {
namespace {

using rotorsweep::math::kPi;
using D = ScalarDistribution;

double Phi(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

// N Monte Carlo draws of d through its quantile (a stream, as in a campaign).
std::vector<double> Draw(const D& d, int n, std::uint64_t seed = 7) {
  const random::RandomStream s(seed, 0, "test:distributions");
  std::vector<double> x(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = d.Quantile(s.UniformAt(static_cast<std::uint64_t>(i)));
  return x;
}

double Mean(const std::vector<double>& x) {
  double s = 0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}
double Var(const std::vector<double>& x) {
  const double m = Mean(x);
  double s = 0;
  for (double v : x) s += (v - m) * (v - m);
  return s / static_cast<double>(x.size() - 1);
}

// Kolmogorov-Smirnov statistic of a sample against a CDF.
template <class F>
double KsStatistic(std::vector<double> x, F cdf) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double f = cdf(x[i]);
    d = std::max({d, f - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - f});
  }
  return d;
}

TEST_CASE("quantiles match closed forms (uniform, normal, lognormal, triangular, beta, weibull)") {
  CHECK(D::Uniform(2, 6).Quantile(0.25) == Approx(3.0).epsilon(1e-15));
  // Phi^-1(0.975) = 1.959963984540054 (Abramowitz & Stegun table 26.5).
  CHECK(D::Normal(10, 2).Quantile(0.975) == Approx(10 + 2 * 1.959963984540054).epsilon(1e-13));
  CHECK(D::Normal(10, 2).Quantile(0.5) == Approx(10.0).epsilon(1e-15));
  CHECK(D::Lognormal(3, 0.5).Quantile(0.975) ==
        Approx(3 * std::exp(0.5 * 1.959963984540054)).epsilon(1e-12));
  // Triangular (a, c, b): u < F(c) = (c-a)/(b-a) -> a + sqrt(u (b-a)(c-a)).
  const double a = 1, c = 2, b = 5;
  for (double u : {0.1, 0.2, 0.25}) {
    CHECK(D::Triangular(a, c, b).Quantile(u) == Approx(a + std::sqrt(u * (b - a) * (c - a))).epsilon(1e-12));
  }
  for (double u : {0.5, 0.9}) {
    CHECK(D::Triangular(a, c, b).Quantile(u) ==
          Approx(b - std::sqrt((1 - u) * (b - a) * (b - c))).epsilon(1e-12));
  }
  // Beta(alpha, 1): F(x) = x^alpha -> u^(1/alpha); scaled to [min, max].
  CHECK(D::Beta(3, 1, 2, 4).Quantile(0.3) == Approx(2 + 2 * std::pow(0.3, 1.0 / 3)).epsilon(1e-12));
  // Weibull: location + scale (-ln(1-u))^(1/shape).
  CHECK(D::Weibull(2, 3, 1).Quantile(0.7) == Approx(1 + 3 * std::pow(-std::log(0.3), 0.5)).epsilon(1e-12));
  // Quantile and Cdf are inverse.
  for (const D& d : {D::Normal(1, 2), D::Lognormal(2, 0.3), D::Triangular(0, 1, 3), D::Beta(2, 5),
                     D::Weibull(1.5, 2), D::TruncatedNormal(0, 1, -0.5, 2)}) {
    for (double u : {0.01, 0.3, 0.77, 0.999}) CHECK(d.Cdf(d.Quantile(u)) == Approx(u).epsilon(1e-9));
  }
}

TEST_CASE("sample moments of 20000 draws match the analytic moments") {
  const int n = 20000;
  const double tol = 4.0 / std::sqrt(static_cast<double>(n));  // ~4 standard errors (unit σ)
  {
    const auto x = Draw(D::Normal(5, 2), n);
    CHECK(std::abs(Mean(x) - 5) < 2 * tol);
    CHECK(std::abs(std::sqrt(Var(x)) - 2) < 2 * tol);
  }
  {
    // Lognormal: mean m exp(s^2/2), variance (exp(s^2) - 1) exp(2 ln m + s^2).
    const double m = 2, s = 0.25;
    const auto x = Draw(D::Lognormal(m, s), n);
    CHECK(Mean(x) == Approx(m * std::exp(s * s / 2)).epsilon(0.01));
    CHECK(Var(x) == Approx((std::exp(s * s) - 1) * m * m * std::exp(s * s)).epsilon(0.05));
  }
  {
    const auto x = Draw(D::Triangular(1, 2, 5), n);  // mean (a+b+c)/3, var (a²+b²+c²-ab-ac-bc)/18
    CHECK(Mean(x) == Approx(8.0 / 3).epsilon(0.01));
    CHECK(Var(x) == Approx((1 + 4 + 25 - 2 - 5 - 10) / 18.0).epsilon(0.05));
  }
  {
    const auto x = Draw(D::Beta(2, 5), n);  // mean a/(a+b), var ab/((a+b)^2(a+b+1))
    CHECK(Mean(x) == Approx(2.0 / 7).epsilon(0.01));
    CHECK(Var(x) == Approx(10.0 / (49 * 8)).epsilon(0.05));
  }
  {
    const auto x = Draw(D::Weibull(2, 3), n);  // mean λ Γ(1 + 1/k)
    CHECK(Mean(x) == Approx(3 * std::tgamma(1.5)).epsilon(0.01));
  }
  {
    // Truncated normal mean μ + σ (φ(α) − φ(β)) / (Φ(β) − Φ(α)).
    const double mu = 1, sd = 2, lo = 0, hi = 6, al = (lo - mu) / sd, be = (hi - mu) / sd;
    const auto phi = [](double z) { return std::exp(-z * z / 2) / std::sqrt(2 * kPi); };
    const auto x = Draw(D::TruncatedNormal(mu, sd, lo, hi), n);
    CHECK(Mean(x) == Approx(mu + sd * (phi(al) - phi(be)) / (Phi(be) - Phi(al))).epsilon(0.01));
  }
}

TEST_CASE("truncated normal: never outside [a, b], no mass piled at the bounds, KS vs the truncated density") {
  struct Case { double mu, sd, a, b; };
  // Central, one-sided, lower tail and far upper tail (6σ..7σ holds ~1e-9).
  for (const Case& c : {Case{0, 1, -1, 0.5}, Case{2, 0.5, 1.9, INFINITY}, Case{0, 1, -5, -4},
                        Case{0, 1, 6, 7}}) {
    const D d = D::TruncatedNormal(c.mu, c.sd, c.a, c.b);
    for (double u : {1e-300, 1e-17, 1e-9, 0.5, 1 - 1e-12, std::nextafter(1.0, 0.0), 0.0, 1.0}) {
      const double x = d.Quantile(u);
      CHECK(x >= c.a);
      CHECK(x <= c.b);
    }
    const auto x = Draw(d, 5000, 11);
    const long at_bounds = std::count_if(x.begin(), x.end(), [&](double v) { return v == c.a || v == c.b; });
    CHECK(at_bounds == 0);
    // Independent closed form of the truncated CDF (erfc), in the tail by the survival function.
    const auto cdf = [&](double v) {
      const double z = (v - c.mu) / c.sd, al = (c.a - c.mu) / c.sd, be = (c.b - c.mu) / c.sd;
      if (al > 0) {
        const auto q = [](double t) { return std::isinf(t) ? 0.0 : 0.5 * std::erfc(t / std::sqrt(2.0)); };
        return (q(al) - q(z)) / (q(al) - q(be));
      }
      return (Phi(z) - Phi(al)) / ((std::isinf(be) ? 1.0 : Phi(be)) - Phi(al));
    };
    // KS critical value at α = 0.01: 1.63/√N (Massey 1951).
    INFO("truncated normal " << c.mu << " " << c.sd << " [" << c.a << ", " << c.b << "]");
    CHECK(KsStatistic(x, cdf) < 1.63 / std::sqrt(5000.0));
  }
  // A clamped normal would put Φ(-1) = 16 % of the mass at a: the KS test would see it.
  const D clamped_like = D::Normal(0, 1);
  auto y = Draw(clamped_like, 5000, 11);
  for (double& v : y) v = std::clamp(v, -1.0, 0.5);
  const auto trunc_cdf = [](double v) { return (Phi(v) - Phi(-1)) / (Phi(0.5) - Phi(-1)); };
  CHECK(KsStatistic(y, trunc_cdf) > 0.1);
}

TEST_CASE("parameter rules throw naming the parameter") {
  CHECK_THROWS_WITH(D::Normal(0, 0), Catch::Contains("stddev must be > 0"));
  CHECK_THROWS_WITH(D::Uniform(2, 1), Catch::Contains("min must be < max"));
  CHECK_THROWS_WITH(D::TruncatedNormal(0, 1, 9, 10), Catch::Contains("must hold more than 1e-12"));
  CHECK_THROWS_WITH(D::TruncatedNormal(0, 1, -10, -9), Catch::Contains("must hold more than 1e-12"));
  CHECK_NOTHROW(D::TruncatedNormal(0, 1, 6, 7));
  CHECK_THROWS_WITH(D::Triangular(0, 3, 2), Catch::Contains("mode must lie in"));
  CHECK_THROWS_WITH(D::Choice({1, 2}, {0.5, 0.6}), Catch::Contains("sum to 1"));
  CHECK_THROWS_WITH(D::Choice({1, 2}, {1.5, -0.5}), Catch::Contains(">= 0"));
  CHECK_NOTHROW(D::Choice({1, 2}, {0.3, 0.7 + 5e-10}));
  CHECK_THROWS_WITH(D::UniformInteger(3, 2), Catch::Contains("min must be <= max"));
  CHECK_THROWS_WITH(D::Lognormal(-1, 0.1), Catch::Contains("median must be > 0"));
  CHECK_THROWS_WITH(D::Weibull(0, 1), Catch::Contains("shape must be > 0"));
}

TEST_CASE("choice and uniform_integer by inverse CDF: boundaries and frequencies") {
  const D c = D::Choice({10, 20, 30}, {0.2, 0.5, 0.3});
  CHECK(c.Quantile(0.19999) == 10);
  CHECK(c.Quantile(0.20001) == 20);
  CHECK(c.Quantile(0.69999) == 20);
  CHECK(c.Quantile(0.70001) == 30);
  const auto x = Draw(c, 20000);
  CHECK(std::count(x.begin(), x.end(), 20.0) / 20000.0 == Approx(0.5).margin(0.015));
  CHECK(std::count(x.begin(), x.end(), 30.0) / 20000.0 == Approx(0.3).margin(0.015));
  const auto mids = c.CategoryMidpoints();
  REQUIRE(mids.size() == 3);
  CHECK(c.Quantile(mids[1]) == 20);

  const D k = D::UniformInteger(-2, 3);
  const auto y = Draw(k, 12000);
  for (int v = -2; v <= 3; ++v) {
    CHECK(std::count(y.begin(), y.end(), double(v)) / 12000.0 == Approx(1.0 / 6).margin(0.015));
  }
  CHECK(*std::min_element(y.begin(), y.end()) == -2);
  CHECK(*std::max_element(y.begin(), y.end()) == 3);
  CHECK(k.Quantile(std::nextafter(1.0, 0.0)) == 3);
  CHECK(k.CategoryMidpoints().size() == 6);
}

}  // namespace
}  // namespace rotorsweep::dispersions
