#pragma once
// Samplers: the matrix U (runs x dimensions) of points in the open unit cube (0, 1)^D that the
// distributions' quantile functions map to values. Row i is run i (within a trade cell), column d
// is uniform dimension d. Every random number comes from core/random's counter-based streams:
// dimension d is (stream name, draw index), e.g. ("dispersion:/environment/wind/speed", 0), so
//
//   monte_carlo      U(i, d) = RandomStream(seed, i, name_d).UniformAt(index_d)
//                    Extension-stable (rows 0..N-1 do not change when N grows), independent of
//                    the other dimensions (adding a dispersion changes no other column).
//   latin_hypercube  U(i, d) = (pi_d(i) + J(i, d)) / N, pi_d a permutation of 0..N-1 drawn by
//                    Fisher-Yates from RandomStream(seed, 0, name_d + ":lhs:" + index_d) and the
//                    jitter J(i, d) the Monte Carlo draw above (McKay, Beckman, Conover 1979).
//                    Exactly one point per stratum [k/N, (k+1)/N) in every dimension. NOT
//                    extension-stable: the strata depend on N, so a campaign of 2N runs is a new
//                    design. Columns stay independent of other dimensions.
//   latin_hypercube, grown by integer factors (ExtendedLatinHypercubeSample; `rotorsweep extend`):
//                    Tong 2006, "Refinement strategies for stratified sampling methods" (RESS 91,
//                    1257-1265) and Sallaberry, Helton & Hora 2008, "Extension of Latin hypercube
//                    samples with correlated variables" (RESS 93, 1047-1059). Generation 0 is the
//                    hypercube above of N_0 runs, bit for bit. Generation g grows N_{g-1} runs to
//                    N_g = k N_{g-1}: in every dimension each existing point lies in one of the N_g
//                    fine strata [m/N_g, (m+1)/N_g) (exactly one per fine stratum, since each coarse
//                    stratum splits into k fine ones); the N_g - N_{g-1} new runs take exactly the
//                    fine strata left empty, in the order of a Fisher-Yates permutation drawn from
//                    RandomStream(seed, g, name_d + ":lhs:" + index_d) (so pairing across dimensions
//                    is random and independent per dimension), each jittered inside its stratum by
//                    its own Monte Carlo draw J(i, d) as in generation 0. The union is a Latin
//                    hypercube of N_g runs, and rows 0..N_{g-1}-1 are the previous generation's
//                    rows bit for bit (they are never recomputed differently).
//   sobol            Sobol' points (Boost.Random sobol: Joe-Kuo direction numbers), point 0 the
//                    origin, point i the i-th of the sequence; scrambled by a random linear matrix
//                    scramble and a digital shift (Matousek 1998; Owen 2003's "LMS + shift"): for
//                    each dimension a lower-triangular binary 32x32 matrix M with unit diagonal and
//                    a 32-bit shift s, both drawn from RandomStream(seed, 0, "sobol:" + name_d + ":"
//                    + index_d), give x' = M x XOR s on the 32-bit integer coordinate x. It keeps
//                    the (t, m, s)-net property, so discrepancy stays low, and U = (x' + 1/2) 2^-32.
//                    Index-based, so extension-stable; but column d is the d-th Sobol' dimension,
//                    so adding or reordering dispersions changes which Sobol' dimension a column
//                    gets. Balance is best for N a power of two.
//   grid             full factorial over per-dimension level lists (last dimension fastest).
//   one_at_a_time    row 0 all dimensions at the median 0.5; rows 2d+1 and 2d+2 dimension d at
//                    `low` and `high`, every other dimension at 0.5 (tornado diagrams).
// Throw std::invalid_argument for runs < 1, bad levels, or more Sobol' dimensions than Boost has.
#include <Eigen/Dense>

#include <cstdint>
#include <string>
#include <vector>

namespace rotorsweep::dispersions {

/// One uniform dimension: the stream it is drawn from and the draw index in that stream.
struct UniformDimension {
  std::string stream;        // e.g. "dispersion:/environment/wind/speed"
  std::uint64_t index = 0;   // draw index within the stream (vector dispersions: 0, 1, 2)
};

Eigen::MatrixXd MonteCarloSample(std::uint64_t seed, std::int64_t runs,
                                 const std::vector<UniformDimension>& dims);

Eigen::MatrixXd LatinHypercubeSample(std::uint64_t seed, std::int64_t runs,
                                     const std::vector<UniformDimension>& dims);

/// The Latin hypercube of `generation_runs.back()` runs grown through the run counts
/// `generation_runs` = {N_0, N_1, ...} (each a multiple of the one before; see above). A single
/// count is LatinHypercubeSample. Rows N_{g-1}..N_g-1 are generation g. Throws
/// std::invalid_argument when the list is empty, a count is < 1, or a count is not a multiple
/// (> 1 times) of the one before.
Eigen::MatrixXd ExtendedLatinHypercubeSample(std::uint64_t seed,
                                             const std::vector<std::int64_t>& generation_runs,
                                             const std::vector<UniformDimension>& dims);

/// The unscrambled Sobol' points 0..runs-1 in [0, 1)^dims (point 0 is the origin).
Eigen::MatrixXd SobolPoints(std::int64_t runs, int dims);

/// Sobol' sample in (0, 1)^D; scramble = false gives SobolPoints + 2^-33 (cell centres).
Eigen::MatrixXd SobolSample(std::uint64_t seed, std::int64_t runs,
                            const std::vector<UniformDimension>& dims, bool scramble);

/// Largest number of Sobol' dimensions supported.
int MaxSobolDimensions();

/// Full factorial: rows = product of level counts; levels[d] are u values in (0, 1).
Eigen::MatrixXd GridSample(const std::vector<std::vector<double>>& levels);

/// 1 + 2 dims rows, as described above; 0 < low < high < 1.
Eigen::MatrixXd OneAtATimeSample(int dims, double low, double high);

/// L2-star discrepancy of points in [0, 1]^D (Warnock's formula, O(N^2 D)), for tests and design
/// diagnostics.
double StarL2Discrepancy(const Eigen::MatrixXd& points);

}  // namespace rotorsweep::dispersions
