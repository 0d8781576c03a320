// Samplers: Latin-hypercube strata, Sobol' points (Joe-Kuo / scipy first points), scramble
// quality, extension stability, grid and one-at-a-time layouts.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <vector>
#include <set>

#include "core/random/random_stream.h"
#include "dispersions/samplers.h"

namespace rotorsweep::dispersions {
namespace {

std::vector<UniformDimension> Dims(int n) {
  std::vector<UniformDimension> d;
  for (int i = 0; i < n; ++i) d.push_back({"dispersion:/x" + std::to_string(i), 0});
  return d;
}

TEST_CASE("monte_carlo: column d is UniformAt(index) of the dimension's stream keyed by the run") {
  const auto dims = std::vector<UniformDimension>{{"dispersion:/a", 0}, {"dispersion:/b", 2}};
  const Eigen::MatrixXd u = MonteCarloSample(42, 10, dims);
  for (int i = 0; i < 10; ++i) {
    CHECK(u(i, 0) == random::RandomStream(42, i, "dispersion:/a").UniformAt(0));
    CHECK(u(i, 1) == random::RandomStream(42, i, "dispersion:/b").UniformAt(2));
  }
  // N -> 2N keeps rows 0..N-1; a removed dimension leaves the other column unchanged.
  const Eigen::MatrixXd u2 = MonteCarloSample(42, 20, dims);
  CHECK(u2.topRows(10) == u);
  CHECK(MonteCarloSample(42, 10, {dims[1]}).col(0) == u.col(1));
  CHECK(MonteCarloSample(43, 10, dims) != u);
}

TEST_CASE("latin_hypercube: exactly one point per stratum in every dimension, deterministic") {
  for (int n : {1, 7, 64, 101}) {
    const Eigen::MatrixXd u = LatinHypercubeSample(3, n, Dims(4));
    for (int d = 0; d < 4; ++d) {
      std::set<int> strata;
      for (int i = 0; i < n; ++i) {
        REQUIRE(u(i, d) > 0);
        REQUIRE(u(i, d) < 1);
        strata.insert(static_cast<int>(std::floor(u(i, d) * n)));
      }
      CHECK(static_cast<int>(strata.size()) == n);
    }
    CHECK(LatinHypercubeSample(3, n, Dims(4)) == u);
  }
  // Dimensions are permuted independently: the strata of two columns are not aligned.
  const Eigen::MatrixXd u = LatinHypercubeSample(3, 50, Dims(2));
  int same = 0;
  for (int i = 0; i < 50; ++i) same += std::floor(u(i, 0) * 50) == std::floor(u(i, 1) * 50);
  CHECK(same < 10);
}

// How many points of column d fall in each of n equal strata.
std::vector<int> StratumCounts(const Eigen::MatrixXd& u, Eigen::Index d, std::int64_t n) {
  std::vector<int> counts(static_cast<std::size_t>(n), 0);
  for (Eigen::Index i = 0; i < u.rows(); ++i) {
    REQUIRE(u(i, d) > 0);
    REQUIRE(u(i, d) < 1);
    ++counts[static_cast<std::size_t>(std::floor(u(i, d) * static_cast<double>(n)))];
  }
  return counts;
}

TEST_CASE("latin_hypercube grown by integer factors: the union is a Latin hypercube of the new size, "
          "the first runs bit for bit (Tong 2006; Sallaberry, Helton & Hora 2008)") {
  const std::vector<std::vector<std::int64_t>> histories = {
      {1, 2}, {1, 5}, {7, 14}, {7, 21}, {10, 40}, {48, 96}, {48, 144}, {5, 10, 30}, {3, 6, 12, 48}};
  for (const auto& gens : histories) {
    CAPTURE(gens);
    const Eigen::MatrixXd u = ExtendedLatinHypercubeSample(11, gens, Dims(5));
    REQUIRE(u.rows() == gens.back());
    for (std::size_t g = 0; g < gens.size(); ++g) {
      const std::int64_t n = gens[g];
      // Every generation's union is a hypercube of its size: each stratum exactly once.
      const Eigen::MatrixXd head = u.topRows(n);
      for (Eigen::Index d = 0; d < 5; ++d)
        CHECK(StratumCounts(head, d, n) == std::vector<int>(static_cast<std::size_t>(n), 1));
      // ... and is exactly what the shorter history gives (grown runs are never recomputed).
      const std::vector<std::int64_t> prefix(gens.begin(), gens.begin() + static_cast<std::ptrdiff_t>(g) + 1);
      const Eigen::MatrixXd shorter = ExtendedLatinHypercubeSample(11, prefix, Dims(5));
      CHECK(std::memcmp(shorter.data(), u.topRows(n).eval().data(), sizeof(double) * shorter.size()) == 0);
    }
    // Generation 0 is the plain hypercube bit for bit.
    CHECK(u.topRows(gens.front()) == LatinHypercubeSample(11, gens.front(), Dims(5)));
    // Deterministic, and another seed another design.
    CHECK(ExtendedLatinHypercubeSample(11, gens, Dims(5)) == u);
    if (gens.back() > 2) CHECK(ExtendedLatinHypercubeSample(12, gens, Dims(5)) != u);
  }
}

TEST_CASE("latin_hypercube growth pairs the new strata at random across dimensions") {
  // 50 -> 200: the 150 new points of two columns, by fine stratum, are not aligned, and the new
  // points of one column are not sorted by run (the empty strata are permuted).
  const Eigen::MatrixXd u = ExtendedLatinHypercubeSample(3, {50, 200}, Dims(2));
  int same = 0, ascending = 0;
  for (int i = 50; i < 200; ++i) {
    same += std::floor(u(i, 0) * 200) == std::floor(u(i, 1) * 200);
    if (i > 50) ascending += u(i, 0) > u(i - 1, 0);
  }
  CHECK(same < 15);
  CHECK(ascending > 50);
  CHECK(ascending < 100);
  // Each dimension's new points use their own stream: dropping a column leaves the other unchanged.
  CHECK(ExtendedLatinHypercubeSample(3, {50, 200}, {Dims(2)[1]}).col(0) == u.col(1));
}

TEST_CASE("latin_hypercube growth refuses a count that is not an integer multiple of the one before") {
  CHECK_THROWS_WITH(ExtendedLatinHypercubeSample(1, {10, 25}, Dims(2)),
                    Catch::Contains("generation 1 has 25 runs, not an integer multiple (k >= 2) of the 10"));
  CHECK_THROWS_WITH(ExtendedLatinHypercubeSample(1, {10, 10}, Dims(2)), Catch::Contains("not an integer multiple"));
  CHECK_THROWS_AS(ExtendedLatinHypercubeSample(1, {}, Dims(2)), std::invalid_argument);
  CHECK_THROWS_AS(ExtendedLatinHypercubeSample(1, {0, 10}, Dims(2)), std::invalid_argument);
}

TEST_CASE("sobol: unscrambled first points are (0,0), (.5,.5), (.75,.25), (.25,.75) (Joe & Kuo 2008)") {
  const Eigen::MatrixXd p = SobolPoints(8, 2);
  const double expected[8][2] = {{0, 0},         {0.5, 0.5},     {0.75, 0.25},  {0.25, 0.75},
                                 {0.375, 0.375}, {0.875, 0.875}, {0.625, 0.125}, {0.125, 0.625}};
  for (int i = 0; i < 8; ++i) {
    CHECK(p(i, 0) == expected[i][0]);
    CHECK(p(i, 1) == expected[i][1]);
  }
  CHECK(SobolPoints(16, 2).topRows(8) == p);
  CHECK(MaxSobolDimensions() >= 1000);
  CHECK_THROWS_WITH(SobolPoints(4, MaxSobolDimensions() + 1), Catch::Contains("dimensions requested"));
}

TEST_CASE("scrambled sobol: inside (0,1), stratified, extension-stable, lower discrepancy than Monte Carlo") {
  const auto dims = Dims(4);
  const Eigen::MatrixXd s = SobolSample(5, 256, dims, true);
  CHECK((s.array() > 0).all());
  CHECK((s.array() < 1).all());
  // The linear scramble + digital shift keeps the net property: 1-D projections of 2^m points
  // hold one point per elementary interval.
  for (int d = 0; d < 4; ++d) {
    std::set<int> cells;
    for (int i = 0; i < 256; ++i) cells.insert(static_cast<int>(std::floor(s(i, d) * 256)));
    CHECK(cells.size() == 256);
  }
  CHECK(SobolSample(5, 512, dims, true).topRows(256) == s);
  CHECK(SobolSample(6, 256, dims, true) != s);
  // Unscrambled sample = cell centres of the raw points.
  CHECK((SobolSample(5, 8, Dims(2), false).array() - SobolPoints(8, 2).array() - std::ldexp(0.5, -32))
            .abs()
            .maxCoeff() < 1e-15);
  // L2-star discrepancy (Warnock): mean over 5 seeds, scrambled Sobol' vs Monte Carlo.
  double sobol = 0, mc = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    sobol += StarL2Discrepancy(SobolSample(seed, 256, dims, true));
    mc += StarL2Discrepancy(MonteCarloSample(seed, 256, dims));
  }
  INFO("mean L2* discrepancy: sobol " << sobol / 5 << ", monte carlo " << mc / 5);
  CHECK(sobol < 0.5 * mc);
}

TEST_CASE("star discrepancy formula: one point at the centre in 1-D gives sqrt(1/12)") {
  // D2*^2 = 1/3 - (1 - x^2) + (1 - x) for N = 1, x = 0.5: 1/3 - 3/4 + 1/2 = 1/12.
  Eigen::MatrixXd p(1, 1);
  p(0, 0) = 0.5;
  CHECK(StarL2Discrepancy(p) == Approx(std::sqrt(1.0 / 12)).epsilon(1e-12));
}

TEST_CASE("grid: full factorial, last dimension fastest; one_at_a_time: 1 + 2D rows") {
  const Eigen::MatrixXd g = GridSample({{0.25, 0.75}, {0.1, 0.5, 0.9}});
  REQUIRE(g.rows() == 6);
  CHECK(g(0, 0) == 0.25);
  CHECK(g(0, 1) == 0.1);
  CHECK(g(1, 1) == 0.5);
  CHECK(g(3, 0) == 0.75);
  CHECK(g(5, 1) == 0.9);
  CHECK_THROWS_WITH(GridSample({{0.5}, {}}), Catch::Contains("has no levels"));
  const Eigen::MatrixXd o = OneAtATimeSample(3, 0.05, 0.95);
  REQUIRE(o.rows() == 7);
  CHECK((o.row(0).array() == 0.5).all());
  CHECK(o(3, 1) == 0.05);
  CHECK(o(4, 1) == 0.95);
  CHECK(o(3, 0) == 0.5);
  CHECK(o(4, 2) == 0.5);
  CHECK_THROWS(OneAtATimeSample(2, 0.9, 0.1));
  CHECK_THROWS_WITH(MonteCarloSample(1, 0, Dims(1)), Catch::Contains("runs must be >= 1"));
}

}  // namespace
}  // namespace rotorsweep::dispersions
