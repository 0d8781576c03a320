// No heap allocation per step (issue #3 "Performance"; STYLE.md Model/Data split): this test is
// its own executable and links tests/support/allocation_counter.h, which counts C++ operator new
// and the C allocations of SUNDIALS alike, during Simulator::Run() for a 10 s and a 20 s flight of the same scenario.
// Whatever Run() allocates once (first tick, end of run) is the same for both; a per-step
// allocation makes the 20 s count larger.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "tests/core/sim/sim_test_support.h"
#include "tests/support/allocation_counter.h"

namespace rotorsweep::sim::test {
namespace {

long AllocationsDuringRun(const std::vector<std::string>& sets) {
  const scenario::LoadedScenario loaded = scenario::LoadScenario({Template("ingenuity_flight59")}, sets);
  Simulator s(loaded.model);
  const rotorsweep::test::AllocationScope allocations;
  const SimStatus st = s.Run();
  const long n = allocations.Count();
  INFO(st.message);
  CHECK(st.time > 9.0);
  return n;
}

TEST_CASE("Simulator::Run allocates nothing per step: a 10 s and a 20 s flight allocate the same "
          "(every integrator, blade-resolved and azimuth-averaged; turbulence and nav error on)") {
  for (const char* mode : {"blade_resolved", "azimuth_averaged"}) {
    for (const char* integrator : {"rk4", "cvode_adams", "cvode_bdf", "arkode_erk"}) {
      INFO(mode << " " << integrator);
      long n[2];
      for (int k = 0; k < 2; ++k) {
        n[k] = AllocationsDuringRun(
            {"/flight_plan/segments=[{\"type\":\"takeoff\",\"altitude\":2},{\"type\":\"goto\","
             "\"north\":3,\"east\":1,\"speed\":1},{\"type\":\"hover\",\"duration\":60},{\"type\":\"land\"}]",
             "/simulation/final_time=" + std::to_string(k == 0 ? 10 : 20),
             std::string("/simulation/rotor_mode=") + mode,
             std::string("/simulation/integrator=") + integrator,
             "/environment/wind/turbulence/enabled=true",
             "/navigation/position_random_walk=0.01"});
      }
      CHECK(n[0] == n[1]);
      CHECK(n[0] < 200);  // the one-off allocations stay few
    }
  }
}

TEST_CASE("Simulator::Run allocates nothing per step with blade flap hinges (both rotors hinged, "
          "blade-resolved, rk4 and cvode_adams)") {
  auto hinge = [](int rotor) {
    return "/vehicle/rotors/" + std::to_string(rotor) +
           "/flap_hinge={\"enabled\":true,\"offset\":\"0.05 m\",\"blade_mass\":\"0.035 kg\","
           "\"stiffness\":150,\"damping\":0.01}";
  };
  for (const char* integrator : {"rk4", "cvode_adams"}) {
    INFO(integrator);
    long n[2];
    for (int k = 0; k < 2; ++k) {
      n[k] = AllocationsDuringRun(
          {"/flight_plan/segments=[{\"type\":\"takeoff\",\"altitude\":2},{\"type\":\"goto\","
           "\"north\":3,\"east\":1,\"speed\":1},{\"type\":\"hover\",\"duration\":60},{\"type\":\"land\"}]",
           "/simulation/final_time=" + std::to_string(k == 0 ? 10 : 20),
           std::string("/simulation/integrator=") + integrator, hinge(0), hinge(1),
           "/environment/wind/turbulence/enabled=true"});
    }
    CHECK(n[0] == n[1]);
    CHECK(n[0] < 200);
  }
}

}  // namespace
}  // namespace rotorsweep::sim::test
