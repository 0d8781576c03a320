#pragma once
// The ground under the landings: the scenario's terrain (a GDAL DEM, a grid, a plane, a sinusoid,
// or their sum) sampled on a square grid around a cell's landings, airfield and ellipses, for the
// report's landing plot to draw as a hillshade under the scatter (docs/reduce.md "Report").
//
// Hillshade (the GIS convention, e.g. GDAL's gdaldem hillshade): with the terrain's upward unit
// normal n_W in W (NED) and the direction to the sun s_W = (cos e cos a, cos e sin a, −sin e) for
// an azimuth a clockwise from North and an elevation e, shade = max(0, n_W · s_W); flat ground
// gives sin e. The page stretches the contrast between the grid's own minimum and maximum.
//
// Heights are h(N, E) [m] up, as core/environment/terrain.h evaluates them (the interpolation the
// flights used). Cells whose terrain and target are equal share one underlay covering all of them.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace rotorsweep::environment {
class TerrainModel;
}

namespace rotorsweep::reduce {

struct ReduceResult;

struct TerrainUnderlay {
  std::vector<int> cells;              // the trade cells it serves
  std::string source;                  // what the terrain is ("dem jezero_like_dem.tif, bicubic")
  Eigen::Vector2d target_W = Eigen::Vector2d::Zero();  // North/East of the local origin [m]
  double north0 = 0, east0 = 0;        // local North/East of the grid's south-west corner [m]
  double step = 0;                     // side of a grid cell [m]
  int n_north = 0, n_east = 0;         // grid cells; sample (i, j) at the cell centre
  std::vector<float> height;           // h [m] up, row i (north) major: index i * n_east + j
  std::vector<float> shade;            // hillshade in [0, 1], same layout
  double sun_azimuth = 0, sun_elevation = 0;  // [rad]
  double min_height = 0, max_height = 0;      // [m]
};

inline constexpr int kUnderlayCells = 128;            // grid cells along each side
inline constexpr double kSunAzimuthDeg = 315.0;       // from the North-West, as GIS does
inline constexpr double kSunElevationDeg = 45.0;

// Samples `terrain` on n × n cells covering the local square [e0, e1] × [n0, n1] around target_W.
TerrainUnderlay SampleUnderlay(const environment::TerrainModel& terrain, const Eigen::Vector2d& target_W,
                               double e0, double e1, double n0, double n1, int n = kUnderlayCells);

// The underlays of a reduced campaign: for each group of cells with the same terrain block (read
// from the first done run's scenario) and target, one grid over the union of their landing plots.
// Flat terrain gives none. A terrain that cannot be opened any more (a DEM moved since the runs)
// gives none and a warning in `warnings`.
std::vector<TerrainUnderlay> TerrainUnderlays(const ReduceResult& result, std::vector<std::string>& warnings);

nlohmann::json UnderlayJson(const TerrainUnderlay& u);

}  // namespace rotorsweep::reduce
