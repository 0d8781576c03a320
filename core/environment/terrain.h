#pragma once
// Terrain: elevation h(N, E) above the datum (metres, up positive; the surface point in W is
// (N, E, -h)) and the unit surface normal pointing up, expressed in W (North-East-Down):
//
//   n_W = (-dh/dN, -dh/dE, -1) / sqrt(1 + (dh/dN)^2 + (dh/dE)^2)      (so n_W.z < 0)
//
// Components (summed; a TerrainModel is a sum of one or more):
//   FlatTerrain       h = elevation
//   PlaneTerrain      h = elevation - tan(slope) (N cos(psi_d) + E sin(psi_d)), psi_d the downhill
//                     azimuth clockwise from North; MakePlaneFromGradient builds one from
//                     (dh/dN, dh/dE).
//   SinusoidTerrain   h = A sin(2 pi s / lambda + phase), s = N cos(psi) + E sin(psi)
//   GridTerrain       bilinear interpolation of a regular grid of heights; row i lies at
//                     N = origin_north + i spacing_north, column j at E = origin_east +
//                     j spacing_east; the gradient is the analytic gradient of the bilinear patch
//                     (discontinuous across cell edges). Outside the grid, coordinates are
//                     clamped to the edge: the height continues flat and the gradient component
//                     along a clamped axis is zero.
//   DemTerrain        a digital elevation model read through GDAL (core/environment/dem.h):
//                     bilinear or bicubic on pixel centres, clamped outside, NaN on no-data.
//
// Grid text file (LoadGridTerrain): '#' starts a comment (to end of line), blank lines ignored.
// Header: five "key value" lines, any order, before the data:
//     origin_north <m>   origin_east <m>   spacing <m> (or spacing_north and spacing_east)
//     rows <int >= 2>    cols <int >= 2>
// then rows x cols elevations in metres, row-major (row 0 first, i.e. southernmost row first,
// each row from west to east), whitespace separated, over any number of lines. Errors throw
// std::runtime_error "FILE:LINE: message" (unknown key, bad number, missing header, too few or
// too many values). templates/terrain/ holds an example.
//
// Evaluation (CalcTerrainHeight, CalcTerrain) does not throw, and allocates nothing (a DEM reads a
// tile into its preallocated cache when the vehicle reaches a new one).
#include <Eigen/Core>

#include <memory>
#include <string>
#include <variant>
#include <vector>

namespace rotorsweep::environment {

class DemRaster;

struct FlatTerrain {
  double elevation = 0.0;  ///< [m] above the datum
};

struct PlaneTerrain {
  double elevation = 0.0;         ///< height at N = E = 0 [m]
  double slope = 0.0;             ///< slope angle [rad], in [0, pi/2)
  double downhill_azimuth = 0.0;  ///< direction of steepest descent, clockwise from North [rad]
};

struct SinusoidTerrain {
  double amplitude = 0.0;   ///< A [m]
  double wavelength = 1.0;  ///< lambda [m], > 0
  double direction = 0.0;   ///< azimuth of the wave vector, clockwise from North [rad]
  double phase = 0.0;       ///< [rad]
};

struct GridTerrain {
  double origin_north = 0.0;   ///< N of row 0 [m]
  double origin_east = 0.0;    ///< E of column 0 [m]
  double spacing_north = 1.0;  ///< row spacing [m], > 0
  double spacing_east = 1.0;   ///< column spacing [m], > 0
  int rows = 0;                ///< >= 2
  int cols = 0;                ///< >= 2
  std::vector<double> heights; ///< rows * cols, row-major [m]
};

struct DemTerrain {
  std::shared_ptr<const DemRaster> raster;  ///< opened once (core/environment/dem.h); copies share it
};

using TerrainComponent = std::variant<FlatTerrain, PlaneTerrain, SinusoidTerrain, GridTerrain, DemTerrain>;

/// Height, gradient and upward unit normal at one (N, E) point.
struct TerrainPoint {
  double height = 0.0;                                   ///< h [m], up positive
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();    ///< (dh/dN, dh/dE) [-]
  Eigen::Vector3d normal_W = Eigen::Vector3d(0, 0, -1);  ///< unit normal, up, in W (NED)
};

class TerrainModel {
 public:
  /// Flat terrain at the datum.
  TerrainModel() : TerrainModel(FlatTerrain{}) {}
  /// Sum of the given components (at least one). Throws std::invalid_argument naming the
  /// component index and field on a bad parameter.
  explicit TerrainModel(std::vector<TerrainComponent> components);
  explicit TerrainModel(TerrainComponent component)
      : TerrainModel(std::vector<TerrainComponent>{std::move(component)}) {}

  const std::vector<TerrainComponent>& components() const { return components_; }

 private:
  std::vector<TerrainComponent> components_;
};

/// Plane through h(0,0) = elevation with gradient (dh/dN, dh/dE).
PlaneTerrain MakePlaneFromGradient(double elevation, double dh_dn, double dh_de);

/// Read a grid file in the format above. Throws std::runtime_error "path:line: ...".
GridTerrain LoadGridTerrain(const std::string& path);
/// Same, from text already in memory; `source_name` is used in error messages.
GridTerrain ParseGridTerrain(const std::string& text, const std::string& source_name);

/// The ground under a footprint: the least-squares plane through the heights sampled on a disk of
/// `radius` about (N, E) (the centre and 6 rings of 8k points, k = 1..6: 169 points), its slope
/// atan |∇h| [rad], and the roughness: the peak-to-valley departure of the sampled heights from that
/// plane [m] (rocks and holes under the feet). NaN when a height is NaN (DEM no-data). For landing-
/// site checks after a flight, not per-step code (it does not allocate either).
struct TerrainSite {
  double slope = 0.0;      ///< [rad]
  double roughness = 0.0;  ///< [m]
};
TerrainSite CalcTerrainSite(const TerrainModel& model, double north, double east, double radius);

double CalcTerrainHeight(const TerrainModel& model, double north, double east);
/// A value no lower than CalcTerrainHeight anywhere in the disk of `radius` [m] about (N, E): the
/// sum of each component's bound (flat: its elevation; plane: the centre's height plus
/// tan(slope) radius; sinusoid: |A|; grid: the largest height of the cells the disk touches; DEM:
/// DemRaster::UpperBound; +inf on no-data). A foot above it cannot touch the ground.
double CalcTerrainUpperBound(const TerrainModel& model, double north, double east, double radius);
TerrainPoint CalcTerrain(const TerrainModel& model, double north, double east);

}  // namespace rotorsweep::environment
