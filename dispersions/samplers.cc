#include "dispersions/samplers.h"

#include <boost/random/sobol.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/random/random_stream.h"

namespace rotorsweep::dispersions {
namespace {

void RequireRuns(std::int64_t runs, const char* who) {
  if (runs < 1) {
    throw std::invalid_argument(std::string(who) + ": runs must be >= 1, got " +
                                std::to_string(runs));
  }
}

// Bounded integer in [0, n) from 64 random bits: floor(n * bits / 2^64), via the 53-bit uniform
// (bias below 2^-53 * n, far below any test's resolution for n < 2^31).
std::uint64_t Bounded(std::uint64_t bits, std::uint64_t n) {
  const double u = std::ldexp(static_cast<double>(bits >> 11), -53);
  return std::min<std::uint64_t>(static_cast<std::uint64_t>(u * static_cast<double>(n)), n - 1);
}

// Boost's sobol engine starts at point 1 (it skips the origin); we prepend the origin so that
// point i of our sequence is the textbook point i.
std::vector<std::uint32_t> SobolIntegers(std::int64_t runs, int dims) {
  if (dims > MaxSobolDimensions()) {
    throw std::invalid_argument("sobol: " + std::to_string(dims) +
                                " dimensions requested, at most " +
                                std::to_string(MaxSobolDimensions()) + " are available");
  }
  std::vector<std::uint32_t> x(static_cast<std::size_t>(runs) * dims, 0u);
  if (dims == 0 || runs <= 1) return x;
  boost::random::sobol engine(static_cast<std::size_t>(dims));
  for (std::int64_t i = 1; i < runs; ++i) {
    for (int d = 0; d < dims; ++d) {
      // Boost's coordinates are 64-bit fractions; 32 bits resolve 2^32 points.
      x[static_cast<std::size_t>(i) * dims + d] = static_cast<std::uint32_t>(engine() >> 32);
    }
  }
  return x;
}

}  // namespace

Eigen::MatrixXd MonteCarloSample(std::uint64_t seed, std::int64_t runs,
                                 const std::vector<UniformDimension>& dims) {
  RequireRuns(runs, "monte_carlo");
  Eigen::MatrixXd u(runs, static_cast<Eigen::Index>(dims.size()));
  for (std::size_t d = 0; d < dims.size(); ++d) {
    for (std::int64_t i = 0; i < runs; ++i) {
      const random::RandomStream s(seed, static_cast<std::uint64_t>(i), dims[d].stream);
      u(i, static_cast<Eigen::Index>(d)) = s.UniformAt(dims[d].index);
    }
  }
  return u;
}

namespace {

// The generation-0 hypercube; `strata` (when given) receives the stratum of run i in dimension d at
// [d * stride + i].
Eigen::MatrixXd LatinHypercube(std::uint64_t seed, std::int64_t runs, const std::vector<UniformDimension>& dims,
                               std::vector<std::int64_t>* strata, std::int64_t stride) {
  RequireRuns(runs, "latin_hypercube");
  Eigen::MatrixXd u = MonteCarloSample(seed, runs, dims);  // the jitter within each stratum
  std::vector<std::int64_t> perm(static_cast<std::size_t>(runs));
  for (std::size_t d = 0; d < dims.size(); ++d) {
    const random::RandomStream s(seed, 0,
                                 dims[d].stream + ":lhs:" + std::to_string(dims[d].index));
    std::iota(perm.begin(), perm.end(), std::int64_t{0});
    // Fisher-Yates, draw k for the k-th swap.
    for (std::int64_t k = runs - 1; k > 0; --k) {
      const auto j = static_cast<std::int64_t>(
          Bounded(s.U64At(static_cast<std::uint64_t>(k)), static_cast<std::uint64_t>(k + 1)));
      std::swap(perm[k], perm[j]);
    }
    for (std::int64_t i = 0; i < runs; ++i) {
      const auto c = static_cast<Eigen::Index>(d);
      u(i, c) = (static_cast<double>(perm[i]) + u(i, c)) / static_cast<double>(runs);
      if (strata) (*strata)[d * static_cast<std::size_t>(stride) + static_cast<std::size_t>(i)] = perm[i];
    }
  }
  return u;
}

// floor(v * n) as an integer, clamped to [0, n - 1].
std::int64_t StratumOf(double v, std::int64_t n) {
  const double m = std::floor(v * static_cast<double>(n));
  return std::clamp<std::int64_t>(static_cast<std::int64_t>(m), 0, n - 1);
}

}  // namespace

Eigen::MatrixXd LatinHypercubeSample(std::uint64_t seed, std::int64_t runs,
                                     const std::vector<UniformDimension>& dims) {
  return LatinHypercube(seed, runs, dims, nullptr, 0);
}

Eigen::MatrixXd ExtendedLatinHypercubeSample(std::uint64_t seed,
                                             const std::vector<std::int64_t>& generation_runs,
                                             const std::vector<UniformDimension>& dims) {
  if (generation_runs.empty()) throw std::invalid_argument("latin_hypercube: no generation run counts");
  RequireRuns(generation_runs.front(), "latin_hypercube");
  for (std::size_t g = 1; g < generation_runs.size(); ++g) {
    const std::int64_t before = generation_runs[g - 1], n = generation_runs[g];
    if (n <= before || n % before != 0) {
      throw std::invalid_argument("latin_hypercube: generation " + std::to_string(g) + " has " +
                                  std::to_string(n) + " runs, not an integer multiple (k >= 2) of the " +
                                  std::to_string(before) + " before it");
    }
  }
  const std::int64_t total = generation_runs.back();
  const auto n_dims = static_cast<Eigen::Index>(dims.size());
  // strata[d * total + i]: the stratum of run i in dimension d at the current generation's level.
  std::vector<std::int64_t> strata(static_cast<std::size_t>(total) * dims.size(), 0);
  Eigen::MatrixXd u(total, n_dims);
  u.topRows(generation_runs.front()) = LatinHypercube(seed, generation_runs.front(), dims, &strata, total);
  std::vector<char> occupied;
  std::vector<std::int64_t> empty;
  for (std::size_t g = 1; g < generation_runs.size(); ++g) {
    const std::int64_t before = generation_runs[g - 1], n = generation_runs[g], k = n / before;
    for (Eigen::Index d = 0; d < n_dims; ++d) {
      const UniformDimension& dim = dims[static_cast<std::size_t>(d)];
      std::int64_t* st = strata.data() + static_cast<std::size_t>(d) * static_cast<std::size_t>(total);
      // Each existing point's fine stratum, inside the k fine strata of its coarse one.
      occupied.assign(static_cast<std::size_t>(n), 0);
      for (std::int64_t i = 0; i < before; ++i) {
        st[i] = std::clamp(StratumOf(u(i, d), n), st[i] * k, st[i] * k + k - 1);
        occupied[static_cast<std::size_t>(st[i])] = 1;
      }
      empty.clear();
      for (std::int64_t m = 0; m < n; ++m)
        if (!occupied[static_cast<std::size_t>(m)]) empty.push_back(m);
      // The empty strata in random order (Fisher-Yates keyed by seed, generation, dimension).
      const random::RandomStream s(seed, static_cast<std::uint64_t>(g),
                                   dim.stream + ":lhs:" + std::to_string(dim.index));
      for (auto j = static_cast<std::int64_t>(empty.size()) - 1; j > 0; --j) {
        const auto r = static_cast<std::int64_t>(
            Bounded(s.U64At(static_cast<std::uint64_t>(j)), static_cast<std::uint64_t>(j + 1)));
        std::swap(empty[static_cast<std::size_t>(j)], empty[static_cast<std::size_t>(r)]);
      }
      for (std::int64_t i = before; i < n; ++i) {
        const std::int64_t m = empty[static_cast<std::size_t>(i - before)];
        const double jitter = random::RandomStream(seed, static_cast<std::uint64_t>(i), dim.stream).UniformAt(dim.index);
        double v = (static_cast<double>(m) + jitter) / static_cast<double>(n);
        // Round-off must not carry a point across its stratum's edge.
        while (StratumOf(v, n) > m || !(v < 1)) v = std::nextafter(v, 0.0);
        while (StratumOf(v, n) < m || !(v > 0)) v = std::nextafter(v, 1.0);
        u(i, d) = v;
        st[i] = m;
      }
    }
  }
  return u;
}

int MaxSobolDimensions() {
  return static_cast<int>(boost::random::detail::qrng_tables::sobol::max_dimension);
}

Eigen::MatrixXd SobolPoints(std::int64_t runs, int dims) {
  RequireRuns(runs, "sobol");
  const std::vector<std::uint32_t> x = SobolIntegers(runs, dims);
  Eigen::MatrixXd p(runs, dims);
  for (std::int64_t i = 0; i < runs; ++i) {
    for (int d = 0; d < dims; ++d) {
      p(i, d) = std::ldexp(static_cast<double>(x[static_cast<std::size_t>(i) * dims + d]), -32);
    }
  }
  return p;
}

Eigen::MatrixXd SobolSample(std::uint64_t seed, std::int64_t runs,
                            const std::vector<UniformDimension>& dims, bool scramble) {
  RequireRuns(runs, "sobol");
  const int n_dims = static_cast<int>(dims.size());
  const std::vector<std::uint32_t> x = SobolIntegers(runs, n_dims);
  Eigen::MatrixXd u(runs, n_dims);
  for (int d = 0; d < n_dims; ++d) {
    // Row k of M (k = 0 the most significant output bit): bit 31-k set (unit diagonal) and
    // random bits above it (more significant input bits), none below.
    std::uint32_t rows[32];
    std::uint32_t shift = 0;
    if (scramble) {
      const random::RandomStream s(
          seed, 0, "sobol:" + dims[d].stream + ":" + std::to_string(dims[d].index));
      for (int k = 0; k < 32; ++k) {
        const std::uint32_t diag = 1u << (31 - k);
        const std::uint32_t above = k == 0 ? 0u : ~((diag << 1) - 1u);  // bits more significant
        rows[k] = diag | (static_cast<std::uint32_t>(s.U64At(static_cast<std::uint64_t>(k))) &
                          above);
      }
      shift = static_cast<std::uint32_t>(s.U64At(32) >> 32);
    }
    for (std::int64_t i = 0; i < runs; ++i) {
      std::uint32_t v = x[static_cast<std::size_t>(i) * n_dims + d];
      if (scramble) {
        std::uint32_t y = 0;
        for (int k = 0; k < 32; ++k) {
          y |= static_cast<std::uint32_t>(std::popcount(rows[k] & v) & 1) << (31 - k);
        }
        v = y ^ shift;
      }
      u(i, d) = std::ldexp(static_cast<double>(v) + 0.5, -32);
    }
  }
  return u;
}

Eigen::MatrixXd GridSample(const std::vector<std::vector<double>>& levels) {
  std::int64_t rows = 1;
  for (std::size_t d = 0; d < levels.size(); ++d) {
    if (levels[d].empty()) {
      throw std::invalid_argument("grid: dimension " + std::to_string(d) + " has no levels");
    }
    for (double u : levels[d]) {
      if (!(u > 0 && u < 1)) {
        throw std::invalid_argument("grid: level " + std::to_string(u) + " of dimension " +
                                    std::to_string(d) + " is outside (0, 1)");
      }
    }
    rows *= static_cast<std::int64_t>(levels[d].size());
    if (rows > 100'000'000) throw std::invalid_argument("grid: more than 1e8 points");
  }
  Eigen::MatrixXd u(rows, static_cast<Eigen::Index>(levels.size()));
  for (std::int64_t i = 0; i < rows; ++i) {
    std::int64_t rest = i;
    for (std::size_t d = levels.size(); d-- > 0;) {
      const auto n = static_cast<std::int64_t>(levels[d].size());
      u(i, static_cast<Eigen::Index>(d)) = levels[d][static_cast<std::size_t>(rest % n)];
      rest /= n;
    }
  }
  return u;
}

Eigen::MatrixXd OneAtATimeSample(int dims, double low, double high) {
  if (!(low > 0 && low < high && high < 1)) {
    throw std::invalid_argument("one_at_a_time: need 0 < low < high < 1, got low " +
                                std::to_string(low) + ", high " + std::to_string(high));
  }
  Eigen::MatrixXd u = Eigen::MatrixXd::Constant(1 + 2 * dims, dims, 0.5);
  for (int d = 0; d < dims; ++d) {
    u(1 + 2 * d, d) = low;
    u(2 + 2 * d, d) = high;
  }
  return u;
}

double StarL2Discrepancy(const Eigen::MatrixXd& p) {
  const Eigen::Index n = p.rows(), dims = p.cols();
  double t1 = 0.0, t2 = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    double prod = 1.0;
    for (Eigen::Index d = 0; d < dims; ++d) prod *= 1.0 - p(i, d) * p(i, d);
    t1 += prod;
    for (Eigen::Index j = 0; j < n; ++j) {
      double q = 1.0;
      for (Eigen::Index d = 0; d < dims; ++d) q *= 1.0 - std::max(p(i, d), p(j, d));
      t2 += q;
    }
  }
  const double nn = static_cast<double>(n);
  const double d2 = std::pow(3.0, -static_cast<double>(dims)) -
                    std::pow(2.0, 1.0 - static_cast<double>(dims)) / nn * t1 + t2 / (nn * nn);
  return std::sqrt(std::max(d2, 0.0));
}

}  // namespace rotorsweep::dispersions
