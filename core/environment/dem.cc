#include "core/environment/dem.h"

#include <gdal.h>
#include <ogr_srs_api.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace rotorsweep::environment {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void InitGdal() {
  static std::once_flag once;
  std::call_once(once, [] {
    GDALAllRegister();
    if (std::getenv("GDAL_CACHEMAX") == nullptr) GDALSetCacheMax64(DemRaster::kGdalCacheBytes);
  });
}

std::string LastGdalError() {
  const char* msg = CPLGetLastErrorMsg();
  return msg != nullptr && *msg != '\0' ? std::string(": ") + msg : std::string();
}

// Keys (1981) cubic-convolution weights (a = -1/2) of pixels i0-1 .. i0+2 at fraction t, and d/dt.
void KeysWeights(double t, double w[4], double dw[4]) {
  const double t2 = t * t, t3 = t2 * t;
  w[0] = 0.5 * (-t3 + 2 * t2 - t);
  w[1] = 0.5 * (3 * t3 - 5 * t2 + 2);
  w[2] = 0.5 * (-3 * t3 + 4 * t2 + t);
  w[3] = 0.5 * (t3 - t2);
  dw[0] = 0.5 * (-3 * t2 + 4 * t - 1);
  dw[1] = 0.5 * (9 * t2 - 10 * t);
  dw[2] = 0.5 * (-9 * t2 + 8 * t + 1);
  dw[3] = 0.5 * (3 * t2 - 2 * t);
}

}  // namespace

DemRaster::DemRaster(const DemOptions& o) : path_(o.path), interpolation_(o.interpolation) {
  InitGdal();
  CPLErrorReset();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(o.path, ec) && o.path.rfind("/vsi", 0) != 0)
    throw std::runtime_error(o.path + ": no such file");
  dataset_ = GDALOpenEx(o.path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr);
  if (dataset_ == nullptr)
    throw std::runtime_error(o.path + ": GDAL cannot read this raster (not a format GDAL knows, or damaged)" +
                             LastGdalError());
  auto fail = [&](const std::string& why) {
    GDALClose(dataset_);
    dataset_ = nullptr;
    throw std::runtime_error(o.path + ": " + why);
  };
  const int bands = GDALGetRasterCount(dataset_);
  if (o.band < 1 || o.band > bands)
    fail("band " + std::to_string(o.band) + " does not exist (the raster has " + std::to_string(bands) + ")");
  band_ = GDALGetRasterBand(dataset_, o.band);
  width_ = GDALGetRasterXSize(dataset_);
  height_ = GDALGetRasterYSize(dataset_);
  if (width_ < 2 || height_ < 2) fail("a DEM needs at least 2 x 2 pixels");
  if (GDALGetGeoTransform(dataset_, gt_.data()) != CE_None) fail("no geotransform: the raster is not georeferenced");
  Eigen::Matrix2d map_from_pixel;
  map_from_pixel << gt_[1], gt_[2], gt_[4], gt_[5];
  if (!(std::abs(map_from_pixel.determinant()) > 0)) fail("degenerate geotransform");
  pixel_from_map_ = map_from_pixel.inverse();
  if (OGRSpatialReferenceH srs = GDALGetSpatialRef(dataset_); srs != nullptr) {
    if (OSRIsGeographic(srs))
      fail("its CRS is geographic (degrees); rotorsweep needs a projected CRS in metres (reproject it with gdalwarp)");
    char* unit = nullptr;
    const double to_metre = OSRGetLinearUnits(srs, &unit);
    if (std::abs(to_metre - 1.0) > 1e-9)
      fail(std::string("its CRS's linear unit is ") + (unit ? unit : "?") + ", not metres (reproject it with gdalwarp)");
  }
  int ok = 0;
  scale_ = GDALGetRasterScale(band_, &ok);
  if (!ok) scale_ = 1.0;
  offset_ = GDALGetRasterOffset(band_, &ok);
  if (!ok) offset_ = 0.0;
  offset_ += o.height_offset;
  nodata_ = GDALGetRasterNoDataValue(band_, &ok);
  has_nodata_ = ok != 0;

  auto map_of = [&](double p, double l) {
    return Eigen::Vector2d(gt_[0] + p * gt_[1] + l * gt_[2], gt_[3] + p * gt_[4] + l * gt_[5]);
  };
  reference_xy_ = o.reference_xy ? *o.reference_xy : map_of(0.5 * width_, 0.5 * height_);
  const Eigen::Vector2d ref_pl = pixel_from_map_ * (reference_xy_ - Eigen::Vector2d(gt_[0], gt_[3]));
  if (!(ref_pl.x() >= 0 && ref_pl.x() <= width_ && ref_pl.y() >= 0 && ref_pl.y() <= height_)) {
    const Eigen::Vector2d a = map_of(0, 0), b = map_of(width_, height_);
    std::ostringstream m;
    m.precision(10);
    m << "the reference point (" << reference_xy_.x() << ", " << reference_xy_.y()
      << ") lies outside the raster, which covers x " << std::min(a.x(), b.x()) << " to " << std::max(a.x(), b.x())
      << " m, y " << std::min(a.y(), b.y()) << " to " << std::max(a.y(), b.y()) << " m";
    fail(m.str());
  }
  min_NE_ = Eigen::Vector2d::Constant(INFINITY);
  max_NE_ = Eigen::Vector2d::Constant(-INFINITY);
  for (const auto& [p, l] : {std::pair{0, 0}, {width_, 0}, {0, height_}, {width_, height_}}) {
    const Eigen::Vector2d xy = map_of(p, l) - reference_xy_;
    const Eigen::Vector2d ne(xy.y(), xy.x());
    min_NE_ = min_NE_.cwiseMin(ne);
    max_NE_ = max_NE_.cwiseMax(ne);
  }

  // Pixel-centre coordinates (u, v) of the local origin; (u, v) = uv0_ + pixel_from_map_ (E, N).
  uv0_ = pixel_from_map_ * (reference_xy_ - Eigen::Vector2d(gt_[0], gt_[3])) - Eigen::Vector2d(0.5, 0.5);

  GDALGetBlockSize(band_, &block_w_, &block_h_);
  if (block_w_ < 16 || block_w_ > 512 || block_h_ < 16 || block_h_ > 512) block_w_ = block_h_ = 256;
  tiles_x_ = (width_ + block_w_ - 1) / block_w_;
  blocks_x_ = (block_w_ + kBlock - 1) / kBlock;
  blocks_y_ = (block_h_ + kBlock - 1) / kBlock;
  tiles_.resize(kTiles);
  for (Tile& t : tiles_) {
    t.values.resize(static_cast<std::size_t>(block_w_) * block_h_);
    t.z.resize(t.values.size());
    t.block_max.resize(static_cast<std::size_t>(blocks_x_) * blocks_y_);
    t.block_min.resize(t.block_max.size());
  }
}

DemRaster::~DemRaster() {
  if (dataset_ != nullptr) GDALClose(dataset_);
}

const DemRaster::Tile& DemRaster::TileFor(int tx, int ty) const {
  const std::int64_t key = static_cast<std::int64_t>(ty) * tiles_x_ + tx;
  if (tiles_[last_].key == key) return tiles_[last_];  // a flight stays on one tile for long
  Tile* oldest = &tiles_[0];
  for (Tile& t : tiles_) {
    if (t.key == key) {
      t.used = ++clock_;
      last_ = static_cast<int>(&t - tiles_.data());
      return t;
    }
    if (t.used < oldest->used) oldest = &t;
  }
  Tile& t = *oldest;
  t.key = key;
  t.used = ++clock_;
  last_ = static_cast<int>(&t - tiles_.data());
  const int x0 = tx * block_w_, y0 = ty * block_h_;
  const int w = std::min(block_w_, width_ - x0), h = std::min(block_h_, height_ - y0);
  // Read into the tile with its fixed row stride (block_w_ floats).
  const CPLErr err = GDALRasterIO(band_, GF_Read, x0, y0, w, h, t.values.data(), w, h, GDT_Float32, sizeof(float),
                                  static_cast<GSpacing>(sizeof(float)) * block_w_);
  const float nodata = static_cast<float>(nodata_);
  for (int l = 0; l < h; ++l)
    for (int p = 0; p < w; ++p) {
      const std::size_t k = static_cast<std::size_t>(l) * block_w_ + p;
      const float v = t.values[k];
      const bool valid = err == CE_None && std::isfinite(v) && !(has_nodata_ && v == nodata);
      t.z[k] = valid ? v * scale_ + offset_ : kNaN;
    }
  // Block bounds of the scaled heights (the pixels past the raster's edge in a partial tile are
  // never read: the stencils clamp to the raster).
  std::fill(t.block_max.begin(), t.block_max.end(), -INFINITY);
  std::fill(t.block_min.begin(), t.block_min.end(), INFINITY);
  for (int l = 0; l < h; ++l)
    for (int p = 0; p < w; ++p) {
      const std::size_t k = static_cast<std::size_t>(l) * block_w_ + p;
      const std::size_t b = static_cast<std::size_t>(l / kBlock) * blocks_x_ + p / kBlock;
      const double z = t.z[k];
      if (std::isnan(z)) {
        t.block_max[b] = INFINITY;
        continue;
      }
      t.block_max[b] = std::max(t.block_max[b], z);
      t.block_min[b] = std::min(t.block_min[b], z);
    }
  return t;
}

void DemRaster::Stencil(int p0, int l0, int n, double* z) const {
  // Pixel indices clamped to the raster (flat continuation outside), and the at most 2 x 2 tiles
  // they lie in (n <= 4 is far below a tile's side), each looked up once. One division per axis:
  // the clamped indices advance by 0 or 1, so the offset in the tile steps and wraps.
  int col_tile[4], col_off[4], row_tile[4], row_off[4];
  auto split = [n](int first, int size, int block, int* tile, int* off) {
    int prev = std::clamp(first, 0, size - 1);
    tile[0] = prev / block;
    off[0] = prev - tile[0] * block;
    for (int k = 1; k < n; ++k) {
      const int q = std::clamp(first + k, 0, size - 1);
      tile[k] = tile[k - 1];
      off[k] = off[k - 1] + (q - prev);
      if (off[k] == block) {
        ++tile[k];
        off[k] = 0;
      }
      prev = q;
    }
  };
  split(p0, width_, block_w_, col_tile, col_off);
  split(l0, height_, block_h_, row_tile, row_off);
  const int tx0 = col_tile[0], ty0 = row_tile[0];
  const Tile* tile[2][2] = {{nullptr, nullptr}, {nullptr, nullptr}};
  for (int r = 0; r < n; ++r) {
    const int a = row_tile[r] - ty0;
    const std::size_t row = static_cast<std::size_t>(row_off[r]) * block_w_;
    for (int c = 0; c < n; ++c) {
      const int b = col_tile[c] - tx0;
      const Tile*& t = tile[a][b];
      if (t == nullptr) t = &TileFor(tx0 + b, ty0 + a);
      const std::size_t k = row + col_off[c];
      z[r * n + c] = t->z[k];
    }
  }
}

double DemRaster::UpperBound(double north, double east, double radius) const {
  const double u = uv0_.x() + pixel_from_map_(0, 0) * east + pixel_from_map_(0, 1) * north;
  const double v = uv0_.y() + pixel_from_map_(1, 0) * east + pixel_from_map_(1, 1) * north;
  const double ru = radius * (std::abs(pixel_from_map_(0, 0)) + std::abs(pixel_from_map_(0, 1)));
  const double rv = radius * (std::abs(pixel_from_map_(1, 0)) + std::abs(pixel_from_map_(1, 1)));
  // The pixels any stencil of the disk reads: floor(u) (-1 bicubic) to floor(u) + 1 (+2 bicubic),
  // clamped to the raster as the stencils are.
  const bool cubic = interpolation_ == DemInterpolation::kBicubic;
  auto range = [cubic](double c, double r, int size, int& lo, int& hi) {
    const double a = std::clamp(c - r, 0.0, size - 1.0), b = std::clamp(c + r, 0.0, size - 1.0);
    lo = std::clamp(std::min(static_cast<int>(a), size - 2) - (cubic ? 1 : 0), 0, size - 1);
    hi = std::clamp(std::min(static_cast<int>(b), size - 2) + (cubic ? 2 : 1), 0, size - 1);
  };
  int p0, p1, l0, l1;
  range(u, ru, width_, p0, p1);
  range(v, rv, height_, l0, l1);
  double hi = -INFINITY, lo = INFINITY;
  std::lock_guard<std::mutex> lock(mutex_);
  for (int ty = l0 / block_h_; ty <= l1 / block_h_; ++ty) {
    for (int tx = p0 / block_w_; tx <= p1 / block_w_; ++tx) {
      const Tile& t = TileFor(tx, ty);
      // The pixel range inside this tile, then its blocks.
      const int a0 = std::max(p0, tx * block_w_) - tx * block_w_, a1 = std::min(p1, tx * block_w_ + block_w_ - 1) - tx * block_w_;
      const int r0 = std::max(l0, ty * block_h_) - ty * block_h_, r1 = std::min(l1, ty * block_h_ + block_h_ - 1) - ty * block_h_;
      for (int by = r0 / kBlock; by <= r1 / kBlock; ++by) {
        for (int bx = a0 / kBlock; bx <= a1 / kBlock; ++bx) {
          const std::size_t b = static_cast<std::size_t>(by) * blocks_x_ + bx;
          hi = std::max(hi, t.block_max[b]);
          lo = std::min(lo, t.block_min[b]);
        }
      }
    }
  }
  if (!std::isfinite(hi)) return INFINITY;
  return cubic ? hi + 0.28125 * (hi - lo) + 1e-9 * std::abs(hi) : hi;
}

double DemRaster::Height(double north, double east, double* dh_dn, double* dh_de) const {
  // Continuous pixel-centre coordinates (u along pixels, v along lines).
  const double u_raw = uv0_.x() + pixel_from_map_(0, 0) * east + pixel_from_map_(0, 1) * north;
  const double v_raw = uv0_.y() + pixel_from_map_(1, 0) * east + pixel_from_map_(1, 1) * north;
  const double u = std::clamp(u_raw, 0.0, width_ - 1.0), v = std::clamp(v_raw, 0.0, height_ - 1.0);
  const bool u_free = u == u_raw, v_free = v == v_raw;
  double h = 0, dh_du = 0, dh_dv = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (interpolation_ == DemInterpolation::kBilinear) {
      const int i = std::min(static_cast<int>(u), width_ - 2), j = std::min(static_cast<int>(v), height_ - 2);
      const double a = u - i, b = v - j;
      double z[4];
      Stencil(i, j, 2, z);
      const double h00 = z[0], h10 = z[1], h01 = z[2], h11 = z[3];
      h = (1 - a) * (1 - b) * h00 + a * (1 - b) * h10 + (1 - a) * b * h01 + a * b * h11;
      dh_du = (1 - b) * (h10 - h00) + b * (h11 - h01);
      dh_dv = (1 - a) * (h01 - h00) + a * (h11 - h10);
    } else {
      const int i = std::min(static_cast<int>(u), width_ - 2), j = std::min(static_cast<int>(v), height_ - 2);
      double wu[4], dwu[4], wv[4], dwv[4];
      KeysWeights(u - i, wu, dwu);
      KeysWeights(v - j, wv, dwv);
      double z[16];
      Stencil(i - 1, j - 1, 4, z);
      for (int r = 0; r < 4; ++r) {
        double row = 0;
        for (int c = 0; c < 4; ++c) row += wu[c] * z[r * 4 + c];
        h += wv[r] * row;
        if (dh_dn == nullptr) continue;  // height only: the same h, no derivative sums
        double drow = 0;
        for (int c = 0; c < 4; ++c) drow += dwu[c] * z[r * 4 + c];
        dh_du += wv[r] * drow;
        dh_dv += dwv[r] * row;
      }
    }
  }
  if (dh_dn == nullptr) return h;
  if (!u_free) dh_du = 0;
  if (!v_free) dh_dv = 0;
  // (u, v) = pixel_from_map (x, y) + const; x = E, y = N.
  const double dh_dx = dh_du * pixel_from_map_(0, 0) + dh_dv * pixel_from_map_(1, 0);
  const double dh_dy = dh_du * pixel_from_map_(0, 1) + dh_dv * pixel_from_map_(1, 1);
  *dh_dn = dh_dy;
  *dh_de = dh_dx;
  return h;
}

}  // namespace rotorsweep::environment
