// Guards the "per-step functions allocate nothing" rule of the Model/Data split (STYLE.md 1):
// every heap allocation of this test executable is counted (tests/support/allocation_counter.h).
#include <catch2/catch.hpp>

#include <cmath>

#include "core/environment/atmosphere.h"
#include "core/environment/contact.h"
#include "core/environment/terrain.h"
#include "core/environment/wind.h"
#include "tests/support/allocation_counter.h"

using namespace rotorsweep::environment;

TEST_CASE("per-step environment evaluation allocates nothing (atmosphere tables, wind profile, turbulence, terrain, contact)") {
  const AtmosphereModel atm(TableAtmosphere{{0.0, 100.0, 200.0}, {0.02, 0.018, 0.016}, {220, 218, 216}, {}});
  const AtmosphereModel atm_p(
      TableAtmosphere{{0.0, 100.0, 200.0}, {0.02, 0.018, 0.016}, {220, 218, 216}, {900, 880, 860}});
  WindModel wm;
  wm.steady_W = Eigen::Vector3d(2.0, 1.0, 0.0);
  wm.boundary_layer.enabled = true;
  wm.gusts.push_back({1.0, 2.0, Eigen::Vector3d(1.0, 0.0, 0.0)});
  wm.turbulence.enabled = true;
  wm.turbulence.length_w = 5.0;
  wm.profile = {{-10.0, 50.0, 300.0}, {0.0, 1.0, 2.0}, {0.5, 0.0, -0.5}};
  WindData wd(wm, 1, 2);
  GridTerrain g;
  g.rows = g.cols = 3;
  g.heights = {0, 1, 0, 1, 2, 1, 0, 1, 0};
  const TerrainModel terrain({PlaneTerrain{0.0, 0.1, 0.3}, SinusoidTerrain{0.2, 4.0, 0.0, 0.0}, g});
  const ContactModel contact;
  double sink = 0;
  const rotorsweep::test::AllocationScope allocations;
  for (int k = 0; k < 100; ++k) {
    sink += CalcAtmosphere(atm, 50.0 + k).density + CalcAtmosphere(atm_p, 50.0 + k).pressure;
    StepTurbulence(wm, wd, 3.0, 5.0);
    sink += CalcWind_W(wm, wd, 0.01 * k, Eigen::Vector3d(0.0, 0.0, -1.0 * k), 5.0).norm();
    sink += CalcTerrain(terrain, 0.3 * k, 0.1).height;
    sink += CalcFootContact(contact, terrain, Eigen::Vector3d(0.5, 0.5, 0.0), Eigen::Vector3d(0.1, 0, 0.2))
                .force_W.norm();
  }
  const long n = allocations.Count();
  CHECK(n == 0);
  CHECK(std::isfinite(sink));
}
