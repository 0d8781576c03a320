#include "core/environment/terrain.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <string>

using namespace rotorsweep::environment;

namespace {

// Upward normal from central finite differences of the height.
Eigen::Vector3d FiniteDifferenceNormal(const TerrainModel& m, double n, double e, double step) {
  const double dn = (CalcTerrainHeight(m, n + step, e) - CalcTerrainHeight(m, n - step, e)) / (2 * step);
  const double de = (CalcTerrainHeight(m, n, e + step) - CalcTerrainHeight(m, n, e - step)) / (2 * step);
  return Eigen::Vector3d(-dn, -de, -1.0).normalized();
}

}  // namespace

TEST_CASE("flat terrain: height is the elevation and the normal points up (-z_W in NED)") {
  const TerrainModel m(FlatTerrain{2.5});
  const TerrainPoint p = CalcTerrain(m, 10.0, -3.0);
  CHECK(p.height == 2.5);
  CHECK(p.normal_W.isApprox(Eigen::Vector3d(0, 0, -1)));
}

TEST_CASE("plane slope normal equals the analytic (sin t cos a, sin t sin a, -cos t) and tilts downhill") {
  const double theta = 0.3, az = 2.0;  // downhill towards azimuth 2 rad (south-east)
  const TerrainModel m(PlaneTerrain{1.0, theta, az});
  const TerrainPoint p = CalcTerrain(m, 4.0, -7.0);
  const Eigen::Vector3d expected(std::sin(theta) * std::cos(az), std::sin(theta) * std::sin(az),
                                 -std::cos(theta));
  CHECK((p.normal_W - expected).norm() < 1e-14);
  // Height decreases by tan(theta) per metre going downhill (sign test).
  const double h0 = CalcTerrainHeight(m, 0.0, 0.0);
  const double h1 = CalcTerrainHeight(m, std::cos(az), std::sin(az));
  CHECK(h0 == Approx(1.0));
  CHECK(h1 - h0 == Approx(-std::tan(theta)));
  // Built from a gradient, the same plane comes back.
  const PlaneTerrain g = MakePlaneFromGradient(1.0, p.gradient.x(), p.gradient.y());
  CHECK(g.slope == Approx(theta));
  CHECK(g.downhill_azimuth == Approx(az));
}

TEST_CASE("sinusoid terrain gradient and normal match central finite differences") {
  const TerrainModel m(SinusoidTerrain{0.7, 12.0, 0.4, 0.3});
  for (double n : {-5.0, 0.0, 3.3}) {
    for (double e : {-2.0, 1.7, 8.0}) {
      const TerrainPoint p = CalcTerrain(m, n, e);
      CHECK((p.normal_W - FiniteDifferenceNormal(m, n, e, 1e-5)).norm() < 1e-8);
      CHECK(p.normal_W.norm() == Approx(1.0));
      CHECK(p.normal_W.z() < 0.0);
    }
  }
  // Crest at s = lambda/4 - phase/k.
  const double s = 12.0 / 4.0 - 0.3 * 12.0 / (2 * std::numbers::pi);
  CHECK(CalcTerrainHeight(m, s * std::cos(0.4), s * std::sin(0.4)) == Approx(0.7));
}

TEST_CASE("sum of components adds heights and gradients") {
  const PlaneTerrain plane{0.5, 0.1, 1.0};
  const SinusoidTerrain sine{0.2, 5.0, 0.0, 0.0};
  const TerrainModel sum({plane, sine, FlatTerrain{-1.0}});
  const TerrainModel a(plane), b(sine);
  const TerrainPoint ps = CalcTerrain(sum, 1.2, 3.4);
  CHECK(ps.height == Approx(CalcTerrainHeight(a, 1.2, 3.4) + CalcTerrainHeight(b, 1.2, 3.4) - 1.0));
  CHECK((ps.gradient - (CalcTerrain(a, 1.2, 3.4).gradient + CalcTerrain(b, 1.2, 3.4).gradient)).norm() < 1e-14);
  CHECK((ps.normal_W - FiniteDifferenceNormal(sum, 1.2, 3.4, 1e-5)).norm() < 1e-8);
}

TEST_CASE("grid: bilinear exact at nodes, normal matches finite differences inside cells, edge clamped") {
  GridTerrain g;
  g.origin_north = -1.0;
  g.origin_east = 2.0;
  g.spacing_north = 0.5;
  g.spacing_east = 2.0;
  g.rows = 3;
  g.cols = 4;
  g.heights = {0.0, 1.0, 2.0, 0.5,  //
               0.3, -0.2, 1.1, 0.9, //
               1.0, 0.4, 0.0, -0.6};
  const TerrainModel m(g);
  for (int i = 0; i < g.rows; ++i) {
    for (int j = 0; j < g.cols; ++j) {
      CHECK(CalcTerrainHeight(m, -1.0 + 0.5 * i, 2.0 + 2.0 * j) == Approx(g.heights[i * 4 + j]).margin(1e-14));
    }
  }
  // Cell centre: average of the four corners.
  CHECK(CalcTerrainHeight(m, -0.75, 3.0) == Approx((0.0 + 1.0 + 0.3 - 0.2) / 4));
  for (double n : {-0.9, -0.6, -0.2, 0.1}) {
    for (double e : {2.3, 4.9, 6.1, 7.7}) {
      const TerrainPoint p = CalcTerrain(m, n, e);
      CHECK((p.normal_W - FiniteDifferenceNormal(m, n, e, 1e-6)).norm() < 1e-7);
    }
  }
  // Outside: height of the nearest edge, no slope along the clamped axis.
  CHECK(CalcTerrainHeight(m, -5.0, 2.0) == Approx(0.0).margin(1e-14));
  CHECK(CalcTerrain(m, -5.0, 3.0).gradient.x() == 0.0);
  CHECK(CalcTerrainHeight(m, 10.0, 100.0) == Approx(-0.6));
}

TEST_CASE("cross-check: a grid sampled from a plane reproduces the plane's height and normal") {
  const PlaneTerrain plane{0.2, 0.25, -0.7};
  const TerrainModel pm(plane);
  GridTerrain g;
  g.origin_north = -10;
  g.origin_east = -10;
  g.spacing_north = g.spacing_east = 2.0;
  g.rows = g.cols = 11;
  for (int i = 0; i < 11; ++i) {
    for (int j = 0; j < 11; ++j) g.heights.push_back(CalcTerrainHeight(pm, -10 + 2.0 * i, -10 + 2.0 * j));
  }
  const TerrainModel gm(g);
  for (double n : {-9.3, -1.0, 4.4}) {
    for (double e : {-7.7, 0.1, 9.9}) {
      CHECK(CalcTerrainHeight(gm, n, e) == Approx(CalcTerrainHeight(pm, n, e)).margin(1e-12));
      CHECK((CalcTerrain(gm, n, e).normal_W - CalcTerrain(pm, n, e).normal_W).norm() < 1e-12);
    }
  }
}

TEST_CASE("grid file: example template loads; bad files fail with file and line") {
  const GridTerrain ex = LoadGridTerrain(std::string(RS_SOURCE_DIR) + "/templates/terrain/example_grid.txt");
  CHECK(ex.rows == 9);
  CHECK(ex.cols == 9);
  const TerrainModel m(ex);
  CHECK(CalcTerrainHeight(m, -20.0, -20.0) == Approx(1.0));
  CHECK(CalcTerrainHeight(m, 0.0, 0.0) == Approx(0.95));

  const std::string ok = "# c\norigin_north 0\norigin_east 0\nspacing 1\nrows 2\ncols 2\n1 2\n3 4\n";
  const GridTerrain g = ParseGridTerrain(ok, "ok.txt");
  CHECK(g.heights == std::vector<double>{1, 2, 3, 4});
  CHECK_THROWS_WITH(ParseGridTerrain("origin_north 0\nbogus 1\n", "a.txt"),
                    Catch::Contains("a.txt:2:") && Catch::Contains("unknown header key 'bogus'"));
  CHECK_THROWS_WITH(ParseGridTerrain("origin_north 0\norigin_east 0\nspacing 1\nrows 2\ncols 2\n1 2\n3 x4\n", "b.txt"),
                    Catch::Contains("b.txt:7:") && Catch::Contains("x4"));
  CHECK_THROWS_WITH(ParseGridTerrain("origin_north 0\norigin_east 0\nspacing 1\nrows 2\ncols 2\n1 2 3\n", "c.txt"),
                    Catch::Contains("c.txt:6:") && Catch::Contains("found 3"));
  CHECK_THROWS_WITH(ParseGridTerrain("origin_north 0\nspacing 1\nrows 2\ncols 2\n1 2 3 4\n", "d.txt"),
                    Catch::Contains("d.txt:5:") && Catch::Contains("origin_east"));
  CHECK_THROWS_WITH(ParseGridTerrain("origin_north 0\norigin_east 0\nspacing 1\nrows 2\ncols 2\n1 2 3 4 5\n", "e.txt"),
                    Catch::Contains("e.txt:6:") && Catch::Contains("more than"));
  CHECK_THROWS_WITH(ParseGridTerrain("rows 1.5\n", "f.txt"), Catch::Contains("f.txt:1:"));
  CHECK_THROWS_WITH(LoadGridTerrain("/nonexistent/grid.txt"), Catch::Contains("/nonexistent/grid.txt"));
}

TEST_CASE("terrain parameters are validated with the component index and field") {
  CHECK_THROWS_WITH(TerrainModel(SinusoidTerrain{1.0, 0.0, 0.0, 0.0}), Catch::Contains("components[0].wavelength"));
  CHECK_THROWS_WITH(TerrainModel({FlatTerrain{}, PlaneTerrain{0.0, 2.0, 0.0}}), Catch::Contains("components[1].slope"));
  GridTerrain g;
  g.rows = 2;
  g.cols = 2;
  g.heights = {1, 2, 3};
  CHECK_THROWS_WITH(TerrainModel(g), Catch::Contains("heights.size()"));
}

TEST_CASE("landing site under a footprint: slope of a plane exact, roughness of ripples") {
  // A plane of 7 deg: the fitted plane is the plane itself; nothing departs from it.
  const TerrainModel plane(PlaneTerrain{-2600.0, 7.0 * std::numbers::pi / 180.0, 0.6});
  const TerrainSite p = CalcTerrainSite(plane, 3.0, -4.0, 0.4);
  CHECK(p.slope == Approx(7.0 * std::numbers::pi / 180.0).epsilon(1e-9));
  CHECK(p.roughness == Approx(0.0).margin(1e-9));
  // Ripples of amplitude A and wavelength << the footprint: peak-to-valley about 2A; no mean slope.
  const TerrainModel ripples(SinusoidTerrain{0.05, 0.1, 0.3, 0.0});
  const TerrainSite r = CalcTerrainSite(ripples, 0.0, 0.0, 0.5);
  CHECK(r.roughness == Approx(0.1).margin(0.01));
  CHECK(r.slope < 0.05);
  // Sign: a steeper plane reads steeper; ripples added to the plane raise the roughness only.
  const TerrainModel steeper(PlaneTerrain{0.0, 12.0 * std::numbers::pi / 180.0, 0.6});
  CHECK(CalcTerrainSite(steeper, 0, 0, 0.4).slope > p.slope);
  const TerrainModel both(std::vector<TerrainComponent>{PlaneTerrain{-2600.0, 7.0 * std::numbers::pi / 180.0, 0.6},
                                                         SinusoidTerrain{0.05, 0.1, 0.3, 0.0}});
  const TerrainSite b = CalcTerrainSite(both, 0.0, 0.0, 0.5);
  CHECK(b.roughness == Approx(r.roughness).margin(1e-6));
  CHECK(b.slope == Approx(7.0 * std::numbers::pi / 180.0).margin(0.05));
}

TEST_CASE("upper bound of the ground under a disk: never below the height in it; exact for flat, a plane's "
          "downhill-facing disk and a grid's highest node (what lets the contact skip the feet in flight)") {
  GridTerrain g;
  g.origin_north = -4.0;
  g.origin_east = -4.0;
  g.spacing_north = g.spacing_east = 1.0;
  g.rows = g.cols = 9;
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j) g.heights.push_back(0.1 * i - 0.05 * j + ((i == 4 && j == 5) ? 2.0 : 0.0));
  const std::vector<TerrainModel> models = {
      TerrainModel(FlatTerrain{-3.0}), TerrainModel(PlaneTerrain{1.0, 0.3, 0.7}),
      TerrainModel(SinusoidTerrain{0.4, 2.0, 0.5, 0.1}), TerrainModel(g),
      TerrainModel({PlaneTerrain{0.5, 0.1, 1.0}, SinusoidTerrain{0.2, 5.0, 0.0, 0.0}, g})};
  for (std::size_t m = 0; m < models.size(); ++m) {
    INFO("model " << m);
    for (double cn = -5; cn <= 5; cn += 0.9) {
      for (double ce = -5; ce <= 5; ce += 1.1) {
        for (const double r : {0.0, 0.4, 1.5}) {
          const double bound = CalcTerrainUpperBound(models[m], cn, ce, r);
          for (int k = 0; k < 24; ++k) {
            const double a = 2 * std::numbers::pi * k / 24, rr = r * ((k % 4) / 3.0);
            REQUIRE(bound >= CalcTerrainHeight(models[m], cn + rr * std::cos(a), ce + rr * std::sin(a)) - 1e-12);
          }
        }
      }
    }
  }
  CHECK(CalcTerrainUpperBound(models[0], 1.0, 2.0, 5.0) == -3.0);
  // Plane: the uphill edge of the disk is the highest point, tan(slope) r above the centre.
  const double uphill = CalcTerrainHeight(models[1], 2.0 - 0.8 * std::cos(0.7), 1.0 - 0.8 * std::sin(0.7));
  CHECK(CalcTerrainUpperBound(models[1], 2.0, 1.0, 0.8) == Approx(uphill).epsilon(1e-12));
  // Grid: a disk around the 2 m spike at node (4, 5) (N = 0, E = 1) is bounded by the spike.
  CHECK(CalcTerrainUpperBound(models[3], 0.0, 1.0, 0.3) == Approx(0.4 - 0.25 + 2.0));
}
