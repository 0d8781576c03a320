// Rank correlation: Iman-Conover and Gaussian copula reach the target Spearman ρ; Iman-Conover
// keeps marginals exactly; the copula is row-wise; the positive-definiteness error.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "core/math/constants.h"
#include "dispersions/correlation.h"
#include "dispersions/samplers.h"

namespace rotorsweep::dispersions {
namespace {

using rotorsweep::math::kPi;

std::vector<UniformDimension> Dims(int n) {
  std::vector<UniformDimension> d;
  for (int i = 0; i < n; ++i) d.push_back({"dispersion:/c" + std::to_string(i), 0});
  return d;
}

Eigen::MatrixXd Target() {
  Eigen::MatrixXd c(3, 3);
  c << 1, 0.7, -0.4,
       0.7, 1, 0.2,
       -0.4, 0.2, 1;
  return c;
}

TEST_CASE("Spearman <-> Pearson for normal scores: r = 2 sin(pi rho/6) (Pearson 1907)") {
  CHECK(SpearmanToPearson(0) == 0);
  CHECK(SpearmanToPearson(1) == Approx(1.0).epsilon(1e-15));
  CHECK(SpearmanToPearson(0.5) == Approx(2 * std::sin(kPi / 12)).epsilon(1e-15));
  Eigen::VectorXd a(5), b(5);
  a << 1, 2, 3, 4, 5;
  b << 5, 6, 7, 8, 7;  // ranks 1 2 3.5 5 3.5: ρ = 0.8208
  CHECK(SpearmanRho(a, a) == Approx(1.0));
  CHECK(SpearmanRho(a, -a) == Approx(-1.0));
  CHECK(SpearmanRho(a, b) == Approx(0.82078).epsilon(1e-4));
}

TEST_CASE("Iman-Conover reaches the target Spearman rho within 0.05 at N = 1000 and preserves marginals exactly") {
  const Eigen::MatrixXd u = LatinHypercubeSample(9, 1000, Dims(3));
  const Eigen::MatrixXd c = ImanConover(u, Target());
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < i; ++j) {
      INFO("pair " << i << "," << j);
      CHECK(std::abs(SpearmanRho(c.col(i), c.col(j)) - Target()(i, j)) < 0.05);
    }
    std::vector<double> a(u.col(i).data(), u.col(i).data() + 1000), b(c.col(i).data(), c.col(i).data() + 1000);
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    CHECK(a == b);
  }
  // Before: independent columns.
  CHECK(std::abs(SpearmanRho(u.col(0), u.col(1))) < 0.1);
  CHECK(ImanConover(u, Target()) == c);
}

TEST_CASE("Gaussian copula reaches the target Spearman rho within 0.05 at N = 1000, row by row") {
  const Eigen::MatrixXd u = MonteCarloSample(9, 1000, Dims(3));
  const Eigen::MatrixXd c = GaussianCopula(u, Target());
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < i; ++j) {
      INFO("pair " << i << "," << j);
      CHECK(std::abs(SpearmanRho(c.col(i), c.col(j)) - Target()(i, j)) < 0.05);
    }
    // Marginal stays uniform: mean 1/2, variance 1/12.
    CHECK(c.col(i).mean() == Approx(0.5).margin(0.03));
    CHECK((c.col(i).array() > 0).all());
    CHECK((c.col(i).array() < 1).all());
  }
  // Extension-stable: row i depends on row i only.
  CHECK(GaussianCopula(u.topRows(300), Target()) == c.topRows(300));
  // The first column is untouched (L's first row is e_1).
  CHECK((c.col(0) - u.col(0)).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("a non-positive-definite rank correlation set is refused naming the correlations") {
  Eigen::MatrixXd c(3, 3);
  c << 1, 0.9, -0.9,
       0.9, 1, 0.9,
       -0.9, 0.9, 1;
  const auto msg = CheckPositiveDefinite(c, {"/a", "/b", "/c"});
  REQUIRE(msg);
  CHECK_THAT(*msg, Catch::Contains("/a, /b and /c") && Catch::Contains("not positive definite") &&
                       Catch::Contains("/a-/b 0.9") && Catch::Contains("/a-/c -0.9"));
  CHECK(!CheckPositiveDefinite(Target(), {"/a", "/b", "/c"}));
  const Eigen::MatrixXd u = MonteCarloSample(1, 50, Dims(3));
  CHECK_THROWS_WITH(GaussianCopula(u, c), Catch::Contains("not positive definite"));
  CHECK_THROWS_WITH(ImanConover(u, c), Catch::Contains("not positive definite"));
}

}  // namespace
}  // namespace rotorsweep::dispersions
