// Airfoil section coefficients C_l, C_d, C_m over (Mach number x angle of attack).
//
// A table is loaded once (from CSV or built in code) and resampled onto a fine uniform grid in
// angle of attack covering the full circle [-180 deg, +180 deg]; each Mach row of the source data
// keeps its own row. Lookup is then one bilinear interpolation: O(1) in alpha (uniform grid), a
// short scan over the (few) Mach rows, no allocation, no exceptions.
//
// CSV format (see docs/physics/aerodynamics.md and templates/airfoils/*.csv):
//   - lines starting with '#' are comments; blank lines are ignored;
//   - directive comments "# @key = value" set extension parameters (keys below, ExtensionOptions);
//   - the first non-comment line is the header, exactly the columns mach,alpha_deg,cl,cd,cm
//     (any order, extra columns are ignored);
//   - the rows form a full rectangular grid: every Mach number has the same set of angles;
//     Mach numbers and angles strictly increasing in first appearance (rows sorted by Mach, then
//     alpha); finite numbers only; alpha range must contain 0 deg strictly inside (>= 1 deg margin).
// Loading throws std::runtime_error naming the file and line for: missing/unknown header columns,
// unparsable or non-finite numbers, duplicate or non-monotonic Mach/alpha, holes in the grid.
//
// Extension outside the measured alpha range [a_lo, a_hi] of each Mach row (done once at load):
//   1. optional linear extrapolation of C_l and C_d (slope of the last measured segment, C_d
//      floored at its edge value) out to alpha_stall_pos / alpha_stall_neg (directives; default:
//      the measured edge, i.e. no extrapolation);
//   2. Viterna-Corrigan post-stall (Viterna & Corrigan, NASA CP-2230, 1982) from the stall angle
//      a_s out to +-90 deg:
//        C_d = B1 sin^2(a) + B2 cos(a),              B1 = cd_max, B2 = (C_ds - cd_max sin^2 a_s)/cos a_s
//        C_l = A1 sin(2a) + A2 cos^2(a)/sin(a),      A1 = cd_max/2, A2 = (C_ls - cd_max sin a_s cos a_s) sin a_s / cos^2 a_s
//      which reaches the flat plate (C_l = 0, C_d = cd_max) at +-90 deg;
//   3. flat plate for |a| > 90 deg (reversed flow):
//        C_l = cd_max sin(a) cos(a),  C_d = cd_rev + (cd_max - cd_rev) sin^2(a);
//   C_m blends from its edge value to the flat-plate value C_m,fp = -cd_max sin(a) * 0.5|a|/pi
//   (centre of pressure moving from c/4 at 0 to c/2 at 90 deg and 3c/4 at 180 deg) with weight
//   (cos a / cos a_s)^2 up to +-90 deg, flat plate beyond. All pieces join continuously.
// Mach: lookups outside the tabulated Mach range are clamped to the nearest row (no extrapolation).
#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/math/constants.h"

namespace rotorsweep::aero {

/// Section coefficients at one (Mach, alpha).
struct AirfoilCoefficients {
  double cl = 0;  ///< lift coefficient
  double cd = 0;  ///< drag coefficient
  double cm = 0;  ///< quarter-chord pitching moment coefficient (nose up positive)
};

/// Parameters of the extension beyond the measured alpha range. Directives in a CSV override them.
struct AirfoilExtensionOptions {
  double cd_max = 1.8;             ///< flat-plate drag at 90 deg (directive @cd_max); 2.0 for AR->inf, ~1.2-1.8 for blades
  double cd_rev = 0.08;            ///< drag at 180 deg, reversed flow (directive @cd_rev)
  double alpha_stall_pos = 0;      ///< rad; extrapolate linearly to here before post-stall; <= a_hi: none (@alpha_stall_pos_deg)
  double alpha_stall_neg = 0;      ///< rad; same on the negative side; >= a_lo: none (@alpha_stall_neg_deg)
  double alpha_step = 0.25 * 3.14159265358979323846 / 180.0;  ///< rad; fine-grid step, must divide 2 pi (@alpha_step_deg)
  // Where the table rests on data (model-validity monitors only; they change no coefficient):
  double mach_measured_min = std::nan("");  ///< measured Mach range (@mach_measured_min); NaN: the Mach rows
  double mach_measured_max = std::nan("");  ///< (@mach_measured_max); NaN: the last Mach row
  double reynolds_min = 0;                  ///< Reynolds range of the data (@reynolds_min); 0: not stated
  double reynolds_max = std::numeric_limits<double>::infinity();  ///< (@reynolds_max); inf: not stated
};

/// Where a table's coefficients come from data and where from its extension: the alpha range
/// measured at every Mach row, the stall angles the extension starts from, the measured Mach and
/// Reynolds ranges (AirfoilExtensionOptions). The blade elements count evaluations outside them.
struct AirfoilValidity {
  double alpha_min = 0, alpha_max = 0;   ///< rad, intersection of the rows' measured ranges
  double stall_neg = 0, stall_pos = 0;   ///< rad, beyond: post-stall extension
  double mach_min = 0, mach_max = 0;
  double reynolds_min = 0, reynolds_max = std::numeric_limits<double>::infinity();
};

/// One Mach row of source data, angles in radians, strictly increasing.
struct AirfoilRow {
  double mach = 0;
  std::vector<double> alpha, cl, cd, cm;
};

class AirfoilTable {
 public:
  /// Loads a CSV (format above). Throws std::runtime_error "<path>:<line>: <what>".
  static AirfoilTable FromCsvFile(const std::string& path, AirfoilExtensionOptions options = {});
  /// Same from text in memory; `source_name` is used in messages in place of the file name.
  static AirfoilTable FromCsvText(const std::string& text, const std::string& source_name,
                                  AirfoilExtensionOptions options = {});
  /// From rows already parsed (one per Mach number, increasing). Throws std::invalid_argument.
  static AirfoilTable FromRows(std::vector<AirfoilRow> rows, const AirfoilExtensionOptions& options,
                               const std::string& name);
  /// Analytic table for tests and simple vehicles, Mach independent:
  ///   C_l = cl_alpha * (a - alpha0), C_d = cd0 + cd2 * (a - alpha0)^2, C_m = 0   for |a| <= alpha_max,
  /// extended beyond +-alpha_max as above. With alpha_max = pi the linear law holds everywhere
  /// (an idealised "linear lift" section). Throws std::invalid_argument on non-finite input.
  static AirfoilTable Linear(double cl_alpha, double cd0, double cd2 = 0, double alpha0 = 0,
                             double alpha_max = 3.14159265358979323846,
                             AirfoilExtensionOptions options = {});

  /// Grid cell of (mach, alpha): the first nodes p0, p1 of the two Mach rows and the bilinear weights.
  struct Cell {
    const double* p0;
    const double* p1;
    double u, w00, w01, w10, w11;
  };

  /// The resampled grid by value (pointers and sizes): a loop holding a Grid keeps its fields in
  /// registers instead of reloading them from the table after every store.
  struct Grid {
    const double* nodes;      // [mach][alpha][cl, cd, cm]
    const double* mach;       // Mach nodes
    const double* inv_dmach;  // 1 / (mach[j + 1] - mach[j])
    const int* bucket;        // Mach segment at the start of each uniform bucket
    double inv_bucket, inv_step;
    int n_bucket, n_mach, n_alpha;

    Cell Locate(double mach_number, double alpha) const noexcept {
      // wrap alpha into [-pi, pi)
      using rotorsweep::math::kPi;
      if (alpha >= kPi || alpha < -kPi) alpha -= 2 * kPi * std::floor((alpha + kPi) / (2 * kPi));
      double x = (alpha + kPi) * inv_step;
      if (!(x >= 0)) x = 0;  // also NaN: never cast a NaN to int; NaN inputs still give NaN loads
      int i = static_cast<int>(std::min(x, static_cast<double>(n_alpha)));
      if (i > n_alpha - 2) i = n_alpha - 2;
      if (i < 0) i = 0;
      const double t = x - i;
      // Mach row and weight (clamped)
      int j = 0;
      double u = 0;
      if (n_mach > 1) {
        if (!(mach_number > mach[0])) {  // also NaN
          j = 0;
        } else if (mach_number >= mach[n_mach - 1]) {
          j = n_mach - 2;
          u = 1;
        } else {
          // O(1): uniform buckets no wider than the narrowest Mach segment, then one step
          int b = static_cast<int>((mach_number - mach[0]) * inv_bucket);
          if (b > n_bucket - 1) b = n_bucket - 1;
          j = bucket[b];
          if (mach_number > mach[j + 1]) ++j;
          u = (mach_number - mach[j]) * inv_dmach[j];
        }
      }
      Cell k;
      k.p0 = nodes + 3 * (static_cast<size_t>(j) * n_alpha + i);
      k.p1 = u > 0 ? k.p0 + 3 * n_alpha : k.p0;  // row j + 1 exists (and is read) only when u > 0
      k.u = u;
      k.w00 = (1 - t) * (1 - u);
      k.w01 = t * (1 - u);
      k.w10 = (1 - t) * u;
      k.w11 = t * u;
      return k;
    }

    AirfoilCoefficients Lookup(double mach_number, double alpha) const noexcept {
      const Cell k = Locate(mach_number, alpha);
      AirfoilCoefficients c;
      c.cl = k.w00 * k.p0[0] + k.w01 * k.p0[3];
      c.cd = k.w00 * k.p0[1] + k.w01 * k.p0[4];
      c.cm = k.w00 * k.p0[2] + k.w01 * k.p0[5];
      if (k.u > 0) {
        c.cl += k.w10 * k.p1[0] + k.w11 * k.p1[3];
        c.cd += k.w10 * k.p1[1] + k.w11 * k.p1[4];
        c.cm += k.w10 * k.p1[2] + k.w11 * k.p1[5];
      }
      return c;
    }

    /// C_l and C_d only, the same values as Lookup: the blade-element loop has no use for C_m.
    void LookupLiftDrag(double mach_number, double alpha, double& cl, double& cd) const noexcept {
      const Cell k = Locate(mach_number, alpha);
      cl = k.w00 * k.p0[0] + k.w01 * k.p0[3];
      cd = k.w00 * k.p0[1] + k.w01 * k.p0[4];
      if (k.u > 0) {
        cl += k.w10 * k.p1[0] + k.w11 * k.p1[3];
        cd += k.w10 * k.p1[1] + k.w11 * k.p1[4];
      }
    }
  };

  Grid grid() const noexcept {
    return Grid{grid_.data(), mach_.data(), inv_dmach_.data(), bucket_.data(), inv_bucket_, inv_step_,
                n_bucket_, n_mach_, n_alpha_};
  }

  /// Bilinear lookup; alpha in rad (any value, wrapped to [-pi, pi)), mach clamped to the table.
  AirfoilCoefficients Lookup(double mach, double alpha) const noexcept { return grid().Lookup(mach, alpha); }

  /// Coefficients of the source (un-resampled, extended) model at one node-free point; slow
  /// (allocation-free but O(n)); used by tests to check the resampling.
  AirfoilCoefficients EvaluateSource(double mach, double alpha) const;

  const std::string& name() const { return name_; }
  const std::vector<double>& mach_nodes() const { return mach_; }
  /// Measured alpha range (rad) of Mach row j.
  double alpha_measured_min(int j) const { return rows_[j].alpha.front(); }
  double alpha_measured_max(int j) const { return rows_[j].alpha.back(); }
  const AirfoilExtensionOptions& options() const { return options_; }
  const AirfoilValidity& validity() const { return validity_; }

 private:
  AirfoilTable() = default;
  void Build();
  AirfoilCoefficients EvaluateRow(const AirfoilRow& row, double alpha) const;

  std::string name_;
  AirfoilExtensionOptions options_;
  AirfoilValidity validity_;
  std::vector<AirfoilRow> rows_;    // source data (measured range)
  std::vector<double> mach_;        // Mach nodes
  std::vector<double> inv_dmach_;   // 1/(mach_[j+1]-mach_[j])
  std::vector<double> grid_;        // [mach][alpha][cl,cd,cm]
  std::vector<int> bucket_;         // Mach segment index at the start of each uniform bucket
  double inv_bucket_ = 0;
  int n_bucket_ = 0;
  int n_mach_ = 0;
  int n_alpha_ = 0;
  double inv_step_ = 0;
};

}  // namespace rotorsweep::aero
