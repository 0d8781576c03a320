#pragma once
// A digital elevation model read through GDAL (GeoTIFF, and every other raster format GDAL reads;
// HiRISE DTMs are distributed as GeoTIFF / PDS rasters in a projected Mars CRS).
//
// Georeferencing. The raster's affine geotransform GT maps pixel/line (p, l) to map coordinates
//   x = GT0 + p GT1 + l GT2,   y = GT3 + p GT4 + l GT5
// in a projected CRS whose linear unit is the metre (a geographic CRS in degrees is refused: warp
// it first, e.g. `gdalwarp -t_srs <local equirectangular>`). The local North-East-Down frame W has
// its origin at the reference point (x_ref, y_ref) (default: the raster's centre):
//   N = y - y_ref,   E = x - x_ref,
// i.e. grid north is taken as north and the projection's scale error is neglected — over the few
// kilometres of a rotorcraft flight both are far below a DEM's own error for the map projections
// such DTMs use near their centre (equirectangular, polar stereographic). Heights are the band's
// values times its scale plus offset (GDAL metadata) plus `height_offset`, in metres above the datum.
//
// Interpolation on pixel centres (pixel (p, l) holds the height at p + 1/2, l + 1/2):
//   bilinear  C0; exact for planes; the gradient is that of the bilinear patch.
//   bicubic   Keys (1981) cubic convolution, a = -1/2: C1, third-order accurate (exact for
//             quadratics away from the edge), gradient analytic.
// Outside the raster the coordinates are clamped to the outermost pixel centres (the height
// continues flat; the gradient along a clamped axis is zero), as GridTerrain does. A stencil that
// touches a no-data pixel gives a NaN height and gradient: the simulator reports the run as
// diverged ("non-finite state") rather than flying on invented ground.
//
// I/O. The file is opened once (GDALOpenEx, read-only) and read in tiles of the band's natural
// block size (at most 512 x 512 pixels) into a fixed cache of kTiles tiles allocated at open; a
// lookup that misses reads one tile through GDAL (its own block cache limited to
// kGdalCacheBytes unless GDAL_CACHEMAX is set), so a 1 GB DEM opens in milliseconds and costs a
// worker tens of megabytes (a tile keeps its float32 samples and their scaled heights as doubles,
// 12 bytes a pixel: 3 MiB for a 512 x 512 tile). Height lookups take a mutex (the cache is shared by copies of the model)
// and allocate nothing on a hit.
//
// Throws std::runtime_error at open: GDAL cannot read the file, band out of range, no
// geotransform, a geographic or non-metre CRS, a reference point outside the raster.
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace rotorsweep::environment {

enum class DemInterpolation { kBilinear, kBicubic };

struct DemOptions {
  std::string path;
  int band = 1;                                  ///< 1-based GDAL band index
  std::optional<Eigen::Vector2d> reference_xy;   ///< map (x = easting, y = northing) of N = E = 0 [m]
  DemInterpolation interpolation = DemInterpolation::kBilinear;
  double height_offset = 0.0;                    ///< added to every height [m]
};

class DemRaster {
 public:
  static constexpr int kTiles = 16;
  static constexpr std::int64_t kGdalCacheBytes = 16 << 20;

  explicit DemRaster(const DemOptions& options);
  ~DemRaster();
  DemRaster(const DemRaster&) = delete;
  DemRaster& operator=(const DemRaster&) = delete;

  /// Height above the datum [m] and its gradient (dh/dN, dh/dE) at local (N, E); NaN on no-data.
  /// dh_dn and dh_de both null: the height alone (the same value, without the derivative sums).
  double Height(double north, double east, double* dh_dn, double* dh_de) const;

  /// An upper bound of Height over the disk of `radius` [m] around local (N, E): the largest
  /// sample of every 16 x 16-pixel block the disk's interpolation stencils reach (kept per tile as
  /// it is read), plus for bicubic the Keys kernel's largest overshoot, 0.28125 (max - min) of those
  /// samples (the negative weights sum to at most 2 x 1.125 x 0.125). +inf where a block holds
  /// no-data. The contact uses it to skip the feet's lookups while the gear is above the ground.
  double UpperBound(double north, double east, double radius) const;

  int width() const { return width_; }
  int height() const { return height_; }
  const Eigen::Vector2d& reference_xy() const { return reference_xy_; }
  /// Local (N, E) of the raster's outer corners' bounding box: min and max [m].
  Eigen::Vector2d min_NE() const { return min_NE_; }
  Eigen::Vector2d max_NE() const { return max_NE_; }
  const std::string& path() const { return path_; }

 private:
  static constexpr int kBlock = 16;  // pixels per side of a bound block
  struct Tile {
    std::int64_t key = -1;  // ty * tiles_x + tx, -1 empty
    std::uint64_t used = 0;
    std::vector<float> values;  // as read (the band's float32 values)
    std::vector<double> z;      // scaled heights [m], NaN on no-data: what the stencils read
    std::vector<double> block_max, block_min;  // scaled heights per kBlock x kBlock block; max +inf on no-data
  };
  const Tile& TileFor(int tx, int ty) const;
  // The n x n (n <= 4) heights from pixel (p0, l0), row-major, indices clamped to the raster,
  // scaled; NaN where there is no data. Caller holds mutex_.
  void Stencil(int p0, int l0, int n, double* z) const;

  std::string path_;
  void* dataset_ = nullptr;  // GDALDatasetH
  void* band_ = nullptr;     // GDALRasterBandH
  int width_ = 0, height_ = 0, block_w_ = 0, block_h_ = 0, tiles_x_ = 0, blocks_x_ = 0, blocks_y_ = 0;
  std::array<double, 6> gt_{};
  Eigen::Matrix2d pixel_from_map_;  // d(p, l) / d(x, y)
  Eigen::Vector2d reference_xy_, min_NE_, max_NE_, uv0_;
  double scale_ = 1.0, offset_ = 0.0;
  bool has_nodata_ = false;
  double nodata_ = 0.0;
  DemInterpolation interpolation_;
  mutable std::mutex mutex_;
  mutable std::vector<Tile> tiles_;
  mutable std::uint64_t clock_ = 0;
  mutable int last_ = 0;  // the tile hit last
};

}  // namespace rotorsweep::environment
