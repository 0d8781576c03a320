// DEM terrain through GDAL: each test writes its own small GeoTIFF with GDAL's GTiff driver.
// Checks: bilinear exact on a plane and equal to GridTerrain on the same heights (two
// implementations), bicubic exact on a quadratic (Keys 1981: third order), georeferencing with a
// reference point and a rotated geotransform, scale/offset, no-data, clamping, the normal's sign,
// the errors at open, and no allocation per lookup once the tile is cached.
#include <catch2/catch.hpp>
#include <gdal.h>
#include <ogr_srs_api.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <functional>
#include <string>
#include <vector>

#include "core/environment/dem.h"
#include "core/environment/terrain.h"
#include "tests/support/allocation_counter.h"

using namespace rotorsweep::environment;
namespace fs = std::filesystem;

namespace {

struct TiffSpec {
  int width = 40, height = 30;
  double x0 = 1000.0, y0 = 5000.0, dx = 2.0, dy = -2.0;  // north-up: GT5 < 0
  double rot_x = 0.0, rot_y = 0.0;                       // GT2, GT4
  std::function<double(double, double)> h;               // height at map (x, y) of the pixel centre
  std::optional<double> nodata;
  std::vector<std::pair<int, int>> nodata_pixels;        // (p, l)
  int epsg = 32633;                                      // a UTM zone (metres); 4326 for a geographic test
  bool with_srs = true;
  double scale = 1.0, offset = 0.0;
  int block = 16;                                        // tiled GeoTIFF, block x block
};

std::string WriteTiff(const std::string& name, const TiffSpec& s) {
  GDALAllRegister();
  const fs::path dir = fs::path(RS_BINARY_DIR) / "tests" / "core" / "environment" / "dem";
  fs::create_directories(dir);
  const std::string path = (dir / name).string();
  GDALDriverH drv = GDALGetDriverByName("GTiff");
  const std::string bx = "BLOCKXSIZE=" + std::to_string(s.block), by = "BLOCKYSIZE=" + std::to_string(s.block);
  const char* opts[] = {"TILED=YES", bx.c_str(), by.c_str(), nullptr};
  GDALDatasetH ds = GDALCreate(drv, path.c_str(), s.width, s.height, 1, GDT_Float32, const_cast<char**>(opts));
  REQUIRE(ds != nullptr);
  double gt[6] = {s.x0, s.dx, s.rot_x, s.y0, s.rot_y, s.dy};
  GDALSetGeoTransform(ds, gt);
  if (s.with_srs) {
    OGRSpatialReferenceH srs = OSRNewSpatialReference(nullptr);
    OSRImportFromEPSG(srs, s.epsg);
    GDALSetSpatialRef(ds, srs);
    OSRDestroySpatialReference(srs);
  }
  GDALRasterBandH band = GDALGetRasterBand(ds, 1);
  if (s.nodata) GDALSetRasterNoDataValue(band, *s.nodata);
  if (s.scale != 1.0) GDALSetRasterScale(band, s.scale);
  if (s.offset != 0.0) GDALSetRasterOffset(band, s.offset);
  std::vector<float> v(static_cast<std::size_t>(s.width) * s.height);
  for (int l = 0; l < s.height; ++l)
    for (int p = 0; p < s.width; ++p) {
      const double x = s.x0 + (p + 0.5) * s.dx + (l + 0.5) * s.rot_x;
      const double y = s.y0 + (p + 0.5) * s.rot_y + (l + 0.5) * s.dy;
      v[static_cast<std::size_t>(l) * s.width + p] = static_cast<float>((s.h(x, y) - s.offset) / s.scale);
    }
  for (const auto& [p, l] : s.nodata_pixels) v[static_cast<std::size_t>(l) * s.width + p] = static_cast<float>(*s.nodata);
  REQUIRE(GDALRasterIO(band, GF_Write, 0, 0, s.width, s.height, v.data(), s.width, s.height, GDT_Float32, 0, 0) ==
          CE_None);
  GDALClose(ds);
  return path;
}

DemOptions Opt(const std::string& path, std::optional<Eigen::Vector2d> reference = {},
                DemInterpolation interpolation = DemInterpolation::kBilinear, int band = 1, double height_offset = 0) {
  DemOptions o;
  o.path = path;
  o.reference_xy = reference;
  o.interpolation = interpolation;
  o.band = band;
  o.height_offset = height_offset;
  return o;
}

TerrainModel Dem(const DemOptions& o) { return TerrainModel(DemTerrain{std::make_shared<const DemRaster>(o)}); }

}  // namespace

TEST_CASE("DEM bilinear: exact on a plane, with the reference point and the normal's sign", "[dem]") {
  // h = 10 + 0.05 (x - 1000) - 0.02 (y - 5000): rising to the East, falling to the North.
  TiffSpec s;
  s.h = [](double x, double y) { return 10.0 + 0.05 * (x - 1000.0) - 0.02 * (y - 5000.0); };
  const std::string path = WriteTiff("plane.tif", s);
  const Eigen::Vector2d ref(1030.0, 4970.0);
  const TerrainModel t = Dem(Opt(path, ref));
  for (const auto& [n, e] : {std::pair{0.0, 0.0}, {5.3, -7.1}, {-12.2, 18.9}, {20.0, -25.0}}) {
    const double x = ref.x() + e, y = ref.y() + n;
    const TerrainPoint p = CalcTerrain(t, n, e);
    CHECK(p.height == Approx(10.0 + 0.05 * (x - 1000.0) - 0.02 * (y - 5000.0)).epsilon(1e-6));
    CHECK(p.gradient.x() == Approx(-0.02).epsilon(1e-5));  // dh/dN
    CHECK(p.gradient.y() == Approx(0.05).epsilon(1e-5));   // dh/dE
    // Sign: the normal points up (-z in NED) and leans downhill (towards North, away from East).
    CHECK(p.normal_W.z() < 0);
    CHECK(p.normal_W.x() > 0);
    CHECK(p.normal_W.y() < 0);
  }
  // The raster's centre is the default reference.
  const DemRaster centred(Opt(path));
  CHECK(centred.reference_xy().x() == Approx(1000.0 + 40.0));
  CHECK(centred.reference_xy().y() == Approx(5000.0 - 30.0));
  CHECK(centred.min_NE().x() == Approx(-30.0));
  CHECK(centred.max_NE().y() == Approx(40.0));
}

TEST_CASE("DEM bilinear equals GridTerrain on the same heights (two implementations)", "[dem]") {
  TiffSpec s;
  s.width = 23;
  s.height = 17;
  s.h = [](double x, double y) { return 3.0 * std::sin(0.07 * x) * std::cos(0.05 * y) + 0.01 * x; };
  const std::string path = WriteTiff("wavy.tif", s);
  // The DEM's pixel centres as a grid: row 0 the southernmost (GeoTIFF line height-1).
  const Eigen::Vector2d ref(1000.0, 5000.0 - 34.0);
  GridTerrain g;
  g.rows = s.height;
  g.cols = s.width;
  g.spacing_north = g.spacing_east = 2.0;
  g.origin_east = 1000.0 + 1.0 - ref.x();
  g.origin_north = 5000.0 - 2.0 * s.height + 1.0 - ref.y();
  for (int i = 0; i < g.rows; ++i)
    for (int j = 0; j < g.cols; ++j)
      g.heights.push_back(static_cast<float>(s.h(1000.0 + 1.0 + 2.0 * j, 5000.0 - 2.0 * s.height + 1.0 + 2.0 * i)));
  const TerrainModel grid(g), dem = Dem(Opt(path, ref));
  for (double n = -30.0; n <= 2.0; n += 1.37)
    for (double e = -3.0; e <= 48.0; e += 1.91) {
      const TerrainPoint a = CalcTerrain(grid, n, e), b = CalcTerrain(dem, n, e);
      CHECK(b.height == Approx(a.height).margin(1e-9));
      CHECK(b.gradient.x() == Approx(a.gradient.x()).margin(1e-9));
      CHECK(b.gradient.y() == Approx(a.gradient.y()).margin(1e-9));
    }
}

TEST_CASE("DEM bicubic: exact on a quadratic inside, C1, and a rotated geotransform", "[dem]") {
  // Keys' cubic convolution (a = -1/2) reproduces polynomials of degree 2 (Keys 1981, §IV).
  auto quad = [](double x, double y) {
    const double u = x - 1040.0, w = y - 4970.0;
    return 2.0 + 0.01 * u * u - 0.004 * u * w + 0.02 * w * w + 0.1 * u;
  };
  TiffSpec s;
  s.h = quad;
  const std::string path = WriteTiff("quad.tif", s);
  const Eigen::Vector2d ref(1040.0, 4970.0);
  const TerrainModel t = Dem(Opt(path, ref, DemInterpolation::kBicubic));
  for (double n = -20.0; n <= 20.0; n += 3.3)
    for (double e = -30.0; e <= 30.0; e += 4.1) {
      const TerrainPoint p = CalcTerrain(t, n, e);
      const double u = e, w = n;
      // float32 storage: heights to ~1e-6 relative.
      CHECK(p.height == Approx(quad(ref.x() + e, ref.y() + n)).margin(2e-5));
      CHECK(p.gradient.y() == Approx(0.02 * u - 0.004 * w + 0.1).margin(2e-5));
      CHECK(p.gradient.x() == Approx(-0.004 * u + 0.04 * w).margin(2e-5));
    }
  // A raster rotated by 30° (GT2, GT4 non-zero) still maps a plane to itself.
  const double c = std::cos(0.5236), sn = std::sin(0.5236);
  TiffSpec r;
  r.dx = 2.0 * c;
  r.rot_x = 2.0 * sn;
  r.rot_y = 2.0 * sn;
  r.dy = -2.0 * c;
  r.h = [](double x, double y) { return 0.03 * (x - 1000.0) + 0.06 * (y - 5000.0); };
  const std::string rpath = WriteTiff("rotated.tif", r);
  const DemRaster rot(Opt(rpath));
  double dn = 0, de = 0;
  const Eigen::Vector2d rr = rot.reference_xy();
  const double h = rot.Height(1.5, -2.5, &dn, &de);
  CHECK(h == Approx(0.03 * (rr.x() - 2.5 - 1000.0) + 0.06 * (rr.y() + 1.5 - 5000.0)).epsilon(1e-6));
  CHECK(dn == Approx(0.06).epsilon(1e-5));
  CHECK(de == Approx(0.03).epsilon(1e-5));
}

TEST_CASE("DEM scale/offset metadata, height_offset, no-data and clamping outside", "[dem]") {
  TiffSpec s;
  s.h = [](double, double y) { return -2600.0 + 0.1 * (y - 5000.0); };
  s.scale = 0.5;
  s.offset = -2000.0;
  s.nodata = -9999.0;
  s.nodata_pixels = {{10, 10}};
  const std::string path = WriteTiff("scaled.tif", s);
  const DemRaster d(Opt(path, Eigen::Vector2d(1000.0 + 60.0, 5000.0 - 50.0), DemInterpolation::kBilinear, 1, 1.0));
  double dn = 0, de = 0;
  // Far from the hole: the scaled heights plus the user's offset.
  CHECK(d.Height(0.0, 0.0, &dn, &de) == Approx(-2600.0 - 5.0 + 1.0).epsilon(1e-9));
  // The hole is pixel (10, 10), centre at x = 1021, y = 4979: N = 29, E = -39.
  CHECK(std::isnan(d.Height(29.0, -39.0, &dn, &de)));
  CHECK(std::isnan(dn));
  // Outside the raster: clamped, flat along the clamped axis.
  const double far_north = d.Height(500.0, 0.0, &dn, &de);
  CHECK(far_north == Approx(-2600.0 + 0.1 * (-1.0) + 1.0).margin(1e-3));  // float32 storage  // the northernmost centre, y = 4999
  CHECK(dn == 0.0);
}

TEST_CASE("DEM errors at open: unreadable, band, geographic CRS, reference outside", "[dem]") {
  TiffSpec s;
  s.h = [](double, double) { return 0.0; };
  const std::string path = WriteTiff("ok.tif", s);
  auto message = [](const DemOptions& o) {
    try {
      DemRaster d(o);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const fs::path junk = fs::path(RS_BINARY_DIR) / "tests" / "core" / "environment" / "dem" / "junk.tif";
  { std::ofstream(junk) << "not a raster"; }
  CHECK(message(Opt(junk.string())).find("GDAL cannot read this raster") != std::string::npos);
  CHECK(message(Opt(junk.string() + ".missing")).find("no such file") != std::string::npos);
  CHECK(message(Opt(path, {}, DemInterpolation::kBilinear, 2)).find("band 2 does not exist (the raster has 1)") != std::string::npos);
  CHECK(message(Opt(path, Eigen::Vector2d(0.0, 0.0))).find("lies outside the raster") !=
        std::string::npos);
  TiffSpec g = s;
  g.epsg = 4326;
  g.x0 = 77.0;
  g.y0 = 18.0;
  g.dx = 1e-4;
  g.dy = -1e-4;
  CHECK(message(Opt(WriteTiff("geographic.tif", g))).find("geographic") != std::string::npos);
}

TEST_CASE("DEM lookups allocate nothing once their tiles are cached", "[dem][allocation]") {
  TiffSpec s;
  s.h = [](double x, double y) { return 0.01 * x + 0.02 * y; };
  const std::string path = WriteTiff("alloc.tif", s);
  const TerrainModel t = Dem(Opt(path, {}, DemInterpolation::kBicubic));
  double sum = CalcTerrain(t, 0.0, 0.0).height;  // warm the tile
  const rotorsweep::test::AllocationScope allocations;
  for (int i = 0; i < 1000; ++i) sum += CalcTerrain(t, 0.001 * i, -0.002 * i).height;
  CHECK(allocations.Count() == 0);
  CHECK(std::isfinite(sum));
}

TEST_CASE("DEM upper bound: never below the interpolated height anywhere in the disk, tight where it can be, "
          "+inf over no-data (bilinear and bicubic; tiles of 16 and 32 pixels, blocks of 16 inside tiles of 32)",
          "[dem]") {
  TiffSpec s;
  s.width = 70;
  s.height = 60;
  // Bumps and ripples: bicubic overshoots its samples near the sharp ones.
  s.h = [](double x, double y) {
    const double bump = std::exp(-0.5 * (std::pow((x - 1050.0) / 3.0, 2) + std::pow((y - 4950.0) / 3.0, 2)));
    return -2600.0 + 4.0 * bump + 0.3 * std::sin(0.7 * x) * std::cos(0.5 * y) + ((static_cast<int>(x / 2) % 7) == 0 ? 1.0 : 0.0);
  };
  for (const int block : {16, 32}) {
    s.block = block;
    const std::string path = WriteTiff("bound_" + std::to_string(block) + ".tif", s);
    for (const DemInterpolation kind : {DemInterpolation::kBilinear, DemInterpolation::kBicubic}) {
      INFO("block " << block << (kind == DemInterpolation::kBicubic ? " bicubic" : " bilinear"));
      const DemRaster d(Opt(path, {}, kind));
      double worst_gap = 0;
      int tight = 0;
      for (double cn = -55; cn <= 55; cn += 3.7) {
        for (double ce = -65; ce <= 65; ce += 4.1) {
          for (const double r : {0.0, 0.6, 2.5}) {
            const double bound = d.UpperBound(cn, ce, r);
            double highest = -INFINITY;
            for (int k = 0; k < 25; ++k) {
              const double a = 2 * 3.14159265358979 * k / 25, rr = r * ((k % 5) / 4.0);
              highest = std::max(highest, d.Height(cn + rr * std::cos(a), ce + rr * std::sin(a), nullptr, nullptr));
            }
            REQUIRE(bound >= highest);
            worst_gap = std::max(worst_gap, bound - highest);
            // Bicubic adds Keys' overshoot, 0.28125 of the samples' spread (~6 m here).
            if (bound - highest < (kind == DemInterpolation::kBicubic ? 3.5 : 1.5)) ++tight;
          }
        }
      }
      // Not a useless bound: most disks within 1.5 m (bicubic 3.5 m) of their highest point (the
      // field's relief is ~6 m).
      CHECK(tight > 0.8 * 31 * 33 * 3);
      CHECK(worst_gap < (kind == DemInterpolation::kBicubic ? 8.0 : 6.0));
    }
  }
  // No-data inside the disk's blocks: no bound (+inf), so the contact looks the feet up.
  TiffSpec h;
  h.h = [](double, double) { return -2600.0; };
  h.nodata = -9999.0;
  h.nodata_pixels = {{10, 10}};
  const DemRaster hole(Opt(WriteTiff("bound_hole.tif", h), Eigen::Vector2d(1000.0 + 60.0, 5000.0 - 50.0)));
  CHECK(std::isinf(hole.UpperBound(29.0, -39.0, 0.5)));
  CHECK(hole.UpperBound(-20.0, 20.0, 0.5) == Approx(-2600.0));
}
