// Run plan: campaign sections (through the schema fragments) + the Ingenuity Flight-59 scenario
// -> rows of SI inputs; the randomness guarantees (extension, independence of dispersions, common
// random numbers across trade cells); refusals naming the campaign pointer; ApplyRun output that
// validates against the scenario schema again.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <set>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/config/schema.h"
#include "core/config/units.h"
#include "core/math/constants.h"
#include "core/random/random_stream.h"
#include "core/scenario/build.h"
#include "core/scenario/scenario_schema.h"
#include "dispersions/distributions.h"
#include "dispersions/correlation.h"
#include "dispersions/plan.h"
#include "dispersions/schema.h"

namespace rotorsweep::dispersions {
namespace {

using nlohmann::json;
using rotorsweep::math::kPi;

const json& Base() {
  static const json base =
      scenario::LoadScenario({std::string(RS_SOURCE_DIR) + "/templates/scenarios/ingenuity_flight59.json"})
          .resolved;
  return base;
}

// The campaign sections normalized by the schema fragments, as campaigns/ will do.
json Campaign(const std::string& text) {
  static const config::Schema schema = config::Object(
      "test campaign", {{"dispersions", DispersionsSchema()},
                        {"correlations", CorrelationsSchema()},
                        {"correlation_method", CorrelationMethodSchema()},
                        {"sampling", SamplingSchema()},
                        {"trade", TradeSchema()}});
  return config::ValidateOrThrow(schema, config::LoadString(text, "campaign.json"));
}

RunPlan Plan(const std::string& text) {
  return MakeRunPlan(ReadPlanSpec(Campaign(text)), Base(), "campaign.json");
}

std::string Errors(const std::string& text) {
  try {
    Plan(text);
  } catch (const config::ConfigErrors& e) {
    return e.what();
  }
  return "(no error)";
}

int Column(const RunPlan& p, const std::string& name) {
  for (std::size_t i = 0; i < p.inputs.size(); ++i) {
    if (p.inputs[i].name == name) return static_cast<int>(i);
  }
  FAIL("no input " << name);
  return -1;
}

const char* kThree = R"({
  "dispersions": [
    {"pointer": "/environment/atmosphere/density", "distribution": "normal",
     "mean": "0.014 kg/m^3", "stddev": "0.0005 kg/m^3"},
    {"pointer": "/vehicle/fuselage/mass", "distribution": "uniform", "min": "1.45 kg", "max": "1.55 kg"},
    {"pointer": "/vehicle/rotors/0/speed", "distribution": "truncated_normal", "mean": "2700 rpm",
     "stddev": "20 rpm", "min": "2650 rpm", "max": "2750 rpm"}
  ],
  "sampling": {"method": "METHOD", "runs": RUNS, "seed": 11}
})";

std::string Three(const std::string& method, int runs) {
  std::string s = kThree;
  s.replace(s.find("METHOD"), 6, method);
  s.replace(s.find("RUNS"), 4, std::to_string(runs));
  return s;
}

TEST_CASE("the example campaign of docs/dispersions.md validates and plans; the fragments document every field") {
  const RunPlan p = Plan(R"({
  "dispersions": [
    { "pointer": "/environment/atmosphere/density", "distribution": "normal",
      "mean": "0.014 kg/m^3", "stddev": "0.0005 kg/m^3" },
    { "pointer": "/vehicle/rotors/0/speed", "distribution": "truncated_normal",
      "mean": "2700 rpm", "stddev": "20 rpm", "min": "2650 rpm", "max": "2750 rpm" },
    { "distribution": "wind",
      "speed": { "distribution": "weibull", "shape": 2, "scale": "3 m/s" } },
    { "pointer": "/vehicle/fuselage/mass", "distribution": "percent_of_nominal", "percent": 3 },
    { "pointer": "/vehicle/rotors/0/shaft_axis", "distribution": "cone", "half_angle": "0.5 deg" }
  ],
  "correlations": [ { "between": ["/environment/atmosphere/density", "/vehicle/fuselage/mass"],
                      "rank": 0.3 } ],
  "correlation_method": "gaussian_copula",
  "sampling": { "method": "sobol", "runs": 256, "seed": 7 },
  "trade": { "variables": [ { "pointer": "/vehicle/battery/energy", "values": ["30 Wh", "40 Wh"] } ] }
})");
  CHECK(p.rows.size() == 512);
  CHECK(p.inputs.size() == 9);
  const std::string md = config::ToMarkdown(config::Object("c", {{"dispersions", DispersionsSchema()},
                                                                {"sampling", SamplingSchema()},
                                                                {"trade", TradeSchema()}}),
                                            "campaign");
  for (const char* field : {"truncated_normal", "sigma_log", "percent_of_nominal", "direction_pointer",
                            "half_angle", "/sampling/levels", "/trade/variables"}) {
    CHECK_THAT(md, Catch::Contains(field));
  }
  // A misspelt parameter is the schema's to refuse, with a hint.
  CHECK_THROWS_WITH(Campaign(R"({"dispersions": [{"pointer": "/vehicle/fuselage/mass", "distribution": "normal",
      "mean": 1.5, "stdev": 0.01}]})"), Catch::Contains("stddev"));
}

TEST_CASE("plan rows: names, units, SI values from the dispersion streams") {
  const RunPlan p = Plan(Three("monte_carlo", 20));
  REQUIRE(p.inputs.size() == 3);
  CHECK(p.inputs[0].name == "environment.atmosphere.density");
  CHECK(p.inputs[0].unit == "kg/m^3");
  CHECK(p.inputs[0].kind == "dispersion");
  CHECK(p.inputs[2].unit == "rad/s");
  REQUIRE(p.rows.size() == 20);
  CHECK(p.cells == 1);
  CHECK(p.runs_per_cell == 20);
  // Run 7's density is the normal quantile of draw 0 of its own stream.
  const double u = random::RandomStream(11, 7, "dispersion:/environment/atmosphere/density").UniformAt(0);
  CHECK(p.rows[7].values[0] == Approx(ScalarDistribution::Normal(0.014, 0.0005).Quantile(u)).epsilon(1e-14));
  CHECK(p.rows[7].seed == 11);
  CHECK(p.rows[7].run_id == 7);
  for (const PlanRow& r : p.rows) {
    CHECK(r.values[2] >= 2650 * 2 * kPi / 60 - 1e-12);
    CHECK(r.values[2] <= 2750 * 2 * kPi / 60 + 1e-12);
  }
}

TEST_CASE("extension N -> 2N keeps rows 0..N-1 identical (monte_carlo, sobol); latin_hypercube does not") {
  for (const char* method : {"monte_carlo", "sobol"}) {
    const RunPlan a = Plan(Three(method, 32)), b = Plan(Three(method, 64));
    for (int i = 0; i < 32; ++i) CHECK(a.rows[i].values == b.rows[i].values);
  }
  const RunPlan a = Plan(Three("latin_hypercube", 32)), b = Plan(Three("latin_hypercube", 64));
  CHECK(a.rows[0].values != b.rows[0].values);
}

// The plan of `text` with /sampling/runs = generation_runs.back(), grown through generation_runs.
RunPlan GrownPlan(const std::string& text, const std::vector<std::int64_t>& generation_runs) {
  PlanSpec spec = ReadPlanSpec(Campaign(text));
  spec.sampling.runs = generation_runs.back();
  spec.sampling.generation_runs = generation_runs;
  return MakeRunPlan(spec, Base(), "campaign.json");
}

TEST_CASE("a latin_hypercube grown 32 -> 64 -> 192 keeps rows 0..31 and 0..63 bit for bit, and each generation is "
          "a hypercube of its size in every input (Sallaberry, Helton & Hora 2008)") {
  const RunPlan a = Plan(Three("latin_hypercube", 32));
  const RunPlan b = GrownPlan(Three("latin_hypercube", 32), {32, 64});
  const RunPlan c = GrownPlan(Three("latin_hypercube", 32), {32, 64, 192});
  REQUIRE(c.rows.size() == 192);
  for (int i = 0; i < 32; ++i) CHECK(std::memcmp(a.rows[i].values.data(), c.rows[i].values.data(), 3 * sizeof(double)) == 0);
  for (int i = 0; i < 64; ++i) CHECK(std::memcmp(b.rows[i].values.data(), c.rows[i].values.data(), 3 * sizeof(double)) == 0);
  // The mass is uniform on [1.45, 1.55] kg: its strata are read off the values.
  for (const std::size_t n : {32u, 64u, 192u}) {
    std::set<long> strata;
    for (std::size_t i = 0; i < n; ++i)
      strata.insert(static_cast<long>(std::floor((c.rows[i].values[1] - 1.45) / 0.1 * static_cast<double>(n))));
    CHECK(strata.size() == n);
    CHECK(*strata.begin() == 0);
    CHECK(*strata.rbegin() == static_cast<long>(n) - 1);
  }
  // Not the plain hypercube of 192 runs (another design), and not a multiple: refused at /sampling.
  CHECK(Plan(Three("latin_hypercube", 192)).rows[0].values != c.rows[0].values);
  PlanSpec bad = ReadPlanSpec(Campaign(Three("latin_hypercube", 32)));
  bad.sampling.runs = 80;
  bad.sampling.generation_runs = {32, 80};
  CHECK_THROWS_WITH(MakeRunPlan(bad, Base(), "campaign.json"),
                    Catch::Contains("campaign.json: /sampling: latin_hypercube: generation 1 has 80 runs, not an "
                                    "integer multiple"));
}

TEST_CASE("a grown latin_hypercube keeps its correlations: the copula run by run, Iman-Conover on each generation's "
          "new runs only (the old runs keep their order)") {
  const std::string base = R"({"dispersions": [
      {"pointer": "/environment/atmosphere/density", "distribution": "uniform", "min": "0.013 kg/m^3", "max": "0.015 kg/m^3"},
      {"pointer": "/environment/atmosphere/temperature", "distribution": "normal", "mean": "223 K", "stddev": "5 K"}],
    "correlations": [{"between": ["/environment/atmosphere/density", "/environment/atmosphere/temperature"], "rank": -0.6}],
    "correlation_method": "METHOD", "sampling": {"method": "latin_hypercube", "runs": 200}})";
  for (const char* method : {"gaussian_copula", "iman_conover"}) {
    INFO(method);
    std::string s = base;
    s.replace(s.find("METHOD"), 6, method);
    const RunPlan before = Plan(s);
    const RunPlan grown = GrownPlan(s, {200, 600});
    for (int i = 0; i < 200; ++i)
      CHECK(std::memcmp(before.rows[i].values.data(), grown.rows[i].values.data(), 2 * sizeof(double)) == 0);
    Eigen::VectorXd a(600), b(600);
    for (int i = 0; i < 600; ++i) {
      a(i) = grown.rows[i].values[0];
      b(i) = grown.rows[i].values[1];
    }
    CHECK(std::abs(SpearmanRho(a, b) + 0.6) < 0.05);
    CHECK(std::abs(SpearmanRho(a.tail(400), b.tail(400)) + 0.6) < 0.05);
    if (std::string(method) == "iman_conover") {
      // Iman-Conover only reorders: the density column of the union is a hypercube of 600.
      std::set<long> strata;
      for (int i = 0; i < 600; ++i) strata.insert(static_cast<long>(std::floor((a(i) - 0.013) / 0.002 * 600)));
      CHECK(strata.size() == 600);
    }
  }
}

TEST_CASE("adding or removing a dispersion leaves the others' draws unchanged (monte_carlo, latin_hypercube)") {
  for (const char* method : {"monte_carlo", "latin_hypercube"}) {
    const RunPlan a = Plan(Three(method, 25));
    std::string s = Three(method, 25);
    s.replace(s.find("{\"pointer\": \"/vehicle/fuselage/mass\""), 0,
              R"({"pointer": "/environment/wind/vertical", "distribution": "normal", "mean": 0, "stddev": "0.1 m/s"},)");
    const RunPlan b = Plan(s);
    REQUIRE(b.inputs.size() == 4);
    for (int i = 0; i < 25; ++i) {
      CHECK(a.rows[i].values[0] == b.rows[i].values[0]);
      CHECK(a.rows[i].values[1] == b.rows[i].values[Column(b, "vehicle.fuselage.mass")]);
      CHECK(a.rows[i].values[2] == b.rows[i].values[Column(b, "vehicle.rotors.0.speed")]);
    }
  }
}

TEST_CASE("trade: every cell uses the same dispersion draws (common random numbers); run ids and run_id in cell") {
  std::string s = Three("monte_carlo", 10);
  s.insert(s.rfind('}'), R"(, "trade": {"variables": [
      {"pointer": "/vehicle/rotors/0/speed", "values": ["2400 rpm"]},
      {"pointer": "/vehicle/rotors/1/speed", "values": ["2400 rpm", "2550 rpm", "2700 rpm"]},
      {"pointer": "/vehicle/battery/energy", "values": ["30 Wh", "40 Wh"]}]})");
  // /vehicle/rotors/0/speed is dispersed already: refused.
  CHECK_THAT(Errors(s), Catch::Contains("/trade/variables/0/pointer") && Catch::Contains("already dispersed"));
  s.replace(s.find(R"({"pointer": "/vehicle/rotors/0/speed", "values": ["2400 rpm"]},)"),
            std::string(R"({"pointer": "/vehicle/rotors/0/speed", "values": ["2400 rpm"]},)").size(), "");
  const RunPlan p = Plan(s);
  CHECK(p.cells == 6);
  REQUIRE(p.rows.size() == 60);
  REQUIRE(p.inputs.size() == 5);
  CHECK(p.inputs[3].kind == "trade");
  CHECK(p.inputs[4].name == "vehicle.battery.energy");
  CHECK(p.cell_values[1][0] == Approx(2400 * 2 * kPi / 60));
  CHECK(p.cell_values[1][1] == Approx(40 * 3600.0));
  CHECK(p.cell_values[2][0] == Approx(2550 * 2 * kPi / 60));
  for (int k = 0; k < 6; ++k) {
    for (int j = 0; j < 10; ++j) {
      const PlanRow& r = p.rows[k * 10 + j];
      CHECK(r.run_id == k * 10 + j);
      CHECK(r.cell == k);
      for (int d = 0; d < 3; ++d) CHECK(r.values[d] == p.rows[j].values[d]);
      CHECK(r.values[3] == p.cell_values[k][0]);
      const json run = ApplyRun(Base(), p, r);
      CHECK(run["run_id"] == j);
      CHECK(run["seed"] == 11);
      CHECK(run["vehicle"]["rotors"][1]["speed"] == p.cell_values[k][0]);
    }
  }
}

TEST_CASE("a pointer that names no scenario option is refused with its campaign pointer and a did-you-mean") {
  const std::string e = Errors(R"({"dispersions": [
      {"pointer": "/environment/gravity", "distribution": "constant", "value": "3.7 m/s^2"},
      {"pointer": "/environment/wind/speed", "distribution": "uniform", "min": 0, "max": "5 m/s"},
      {"pointer": "/vehicle/fuselage/mass", "distribution": "normal", "mean": "1.5 kg", "stddev": "0.01 kg"},
      {"pointer": "/vehicle/rotor/0/radius", "distribution": "normal", "mean": "0.605 m", "stddev": "1 mm"}]})");
  CHECK_THAT(e, Catch::Contains("campaign.json: /dispersions/3/pointer: \"/vehicle/rotor/0/radius\" names no "
                                "scenario option (did you mean /vehicle/rotors/0/radius?)"));
  // Inside a variant, the base scenario's alternative decides (constant atmosphere: no scale_height).
  CHECK_THAT(Errors(R"({"dispersions": [{"pointer": "/environment/atmosphere/scale_height",
      "distribution": "uniform", "min": "10 km", "max": "12 km"}]})"),
             Catch::Contains("/dispersions/0/pointer: \"/environment/atmosphere/scale_height\" names no scenario option"));
  // A typo inside a variant: the hint comes from the alternative the scenario uses.
  CHECK_THAT(Errors(R"({"dispersions": [{"pointer": "/environment/atmosphere/densty",
      "distribution": "uniform", "min": 0.013, "max": 0.015}]})"),
             Catch::Contains("(did you mean /environment/atmosphere/density?)"));
  CHECK_THAT(Errors(R"({"trade": {"variables": [{"pointer": "/run_id", "values": [1, 2]}]}})"),
             Catch::Contains("/trade/variables/0/pointer: \"/run_id\" is set by the campaign"));
  // An array element that the scenario does not have.
  CHECK_THAT(Errors(R"({"dispersions": [{"pointer": "/vehicle/rotors/5/radius",
      "distribution": "uniform", "min": "0.6 m", "max": "0.61 m"}]})"),
             Catch::Contains("/vehicle/rotors has 2 items"));
  // Not a number option.
  CHECK_THAT(Errors(R"({"dispersions": [{"pointer": "/vehicle/rotors/0/spin",
      "distribution": "uniform", "min": 0, "max": 1}]})"),
             Catch::Contains("/dispersions/0/pointer") && Catch::Contains("needs a number option"));
}

TEST_CASE("parameters of the wrong dimension and broken rules are all refused at once, each with its pointer") {
  const std::string e = Errors(R"({"dispersions": [
      {"pointer": "/environment/atmosphere/density", "distribution": "normal", "mean": "2 m/s", "stddev": "0.001 kg/m^3"},
      {"pointer": "/vehicle/fuselage/mass", "distribution": "normal", "mean": "1.5 kg", "stddev": "0 kg"},
      {"pointer": "/environment/wind/speed", "distribution": "uniform", "min": "3 m/s", "max": "1 m/s"},
      {"pointer": "/vehicle/rotors/0/radius", "distribution": "truncated_normal", "mean": "0.6 m", "stddev": "1 mm", "min": "0.7 m", "max": "0.8 m"},
      {"pointer": "/vehicle/rotors/0/blades", "distribution": "choice", "values": [2, 3], "weights": [0.5, 0.6]},
      {"pointer": "/vehicle/rotors/1/blades", "distribution": "normal", "mean": 2, "stddev": 1}]})");
  CHECK_THAT(e, Catch::Contains("campaign.json: /dispersions/0/mean: expected a density (kg/m^3), got m/s"));
  CHECK_THAT(e, Catch::Contains("/dispersions/1/stddev: stddev must be > 0"));
  CHECK_THAT(e, Catch::Contains("/dispersions/2/max: min must be < max"));
  CHECK_THAT(e, Catch::Contains("/dispersions/3: the truncation interval"));
  CHECK_THAT(e, Catch::Contains("/dispersions/4/weights: weights must sum to 1"));
  CHECK_THAT(e, Catch::Contains("/dispersions/5/distribution: \"normal\" on an integer option"));
  // Rules the schema fragments declare are theirs alone: refused, each at its pointer, before a
  // plan is made (MakeRunPlan takes only what they normalised).
  try {
    Campaign(R"({"sampling": {"runs": 0, "seed": -1, "method": "random"}})");
    FAIL("no error");
  } catch (const config::ConfigErrors& x) {
    CHECK_THAT(x.what(), Catch::Contains("campaign.json: /sampling/runs: must be >= 1") &&
                             Catch::Contains("/sampling/seed: must be >= 0") &&
                             Catch::Contains("/sampling/method"));
  }
  CHECK_THROWS_AS(Campaign(R"({"sampling": {"runs": "many"}})"), config::ConfigErrors);
  // A seed beyond 2^63 - 1 passes the schema's integer rule and is refused by the plan.
  CHECK_THAT(Errors(R"({"sampling": {"seed": 9223372036854775808}})"),
             Catch::Contains("/sampling/seed: must be an integer >= 0"));
  // A draw outside the option's range names the run and asks for truncation.
  CHECK_THAT(Errors(R"({"dispersions": [{"pointer": "/vehicle/fuselage/mass", "distribution": "normal",
      "mean": "1.5 kg", "stddev": "1 kg"}], "sampling": {"runs": 50}})"),
             Catch::Contains("/dispersions/0: run ") && Catch::Contains("must be > 0 kg: truncate"));
  CHECK_THAT(Errors(R"({"dispersions": [
      {"pointer": "/vehicle/fuselage/mass", "distribution": "uniform", "min": "1 kg", "max": "2 kg"},
      {"pointer": "/vehicle/fuselage/mass", "distribution": "uniform", "min": "1 kg", "max": "2 kg"}]})"),
             Catch::Contains("/dispersions/1: \"/vehicle/fuselage/mass\" is already dispersed by /dispersions/0"));
}

TEST_CASE("correlations: target rank correlation reached (copula and Iman-Conover); PD error; bad pointers") {
  const std::string base = R"({"dispersions": [
      {"pointer": "/environment/atmosphere/density", "distribution": "uniform", "min": "0.013 kg/m^3", "max": "0.015 kg/m^3"},
      {"pointer": "/environment/atmosphere/temperature", "distribution": "normal", "mean": "223 K", "stddev": "5 K"},
      {"pointer": "/vehicle/fuselage/mass", "distribution": "lognormal", "median": "1.5 kg", "sigma_log": 0.02}],
    "correlations": [{"between": ["/environment/atmosphere/density", "/environment/atmosphere/temperature"], "rank": -0.6}],
    "correlation_method": "METHOD", "sampling": {"method": "latin_hypercube", "runs": 1000}})";
  for (const char* method : {"gaussian_copula", "iman_conover"}) {
    std::string s = base;
    s.replace(s.find("METHOD"), 6, method);
    const RunPlan p = Plan(s);
    Eigen::VectorXd a(1000), b(1000), c(1000);
    for (int i = 0; i < 1000; ++i) {
      a(i) = p.rows[i].values[0];
      b(i) = p.rows[i].values[1];
      c(i) = p.rows[i].values[2];
    }
    INFO(method);
    CHECK(std::abs(SpearmanRho(a, b) + 0.6) < 0.05);
    CHECK(std::abs(SpearmanRho(a, c)) < 0.1);
  }
  std::string bad = base;
  bad.replace(bad.find("METHOD"), 6, "gaussian_copula");
  bad.replace(bad.find(R"("rank": -0.6})"), 13, R"("rank": 0.9},
      {"between": ["/environment/atmosphere/temperature", "/vehicle/fuselage/mass"], "rank": 0.9},
      {"between": ["/environment/atmosphere/density", "/vehicle/fuselage/mass"], "rank": -0.9})");
  CHECK_THAT(Errors(bad), Catch::Contains("campaign.json: /correlations: the rank correlations between") &&
                              Catch::Contains("not positive definite"));
  std::string typo = base;
  typo.replace(typo.find("METHOD"), 6, "gaussian_copula");
  typo.replace(typo.find("/environment/atmosphere/temperature\"], \"rank\""), 35, "/environment/atmosphere/temperatur");
  CHECK_THAT(Errors(typo), Catch::Contains("/correlations/0/between/1: \"/environment/atmosphere/temperatur\" is not a "
                                           "dispersed scalar input (did you mean /environment/atmosphere/temperature?)"));
}

TEST_CASE("grid and one_at_a_time sizes; discrete inputs use every value on the grid") {
  const RunPlan g = Plan(R"({"dispersions": [
      {"pointer": "/environment/atmosphere/density", "distribution": "normal", "mean": "0.014 kg/m^3", "stddev": "0.001 kg/m^3"},
      {"pointer": "/vehicle/rotors/0/blades", "distribution": "uniform_integer", "min": 2, "max": 4},
      {"pointer": "/environment/gravity", "distribution": "constant", "value": "3.7 m/s^2"}],
    "sampling": {"method": "grid", "levels": 5}})");
  CHECK(g.rows.size() == 15);
  CHECK(g.rows[0].values[0] == Approx(0.014 - 1.2815515655446004 * 0.001).epsilon(1e-12));  // u = 0.1
  CHECK(g.rows[0].values[1] == 2);
  CHECK(g.rows[2].values[1] == 4);
  CHECK(g.rows[14].values[2] == Approx(3.7));
  // A wide integer range is gridded at quantile levels, not value by value.
  const RunPlan wide = Plan(R"({"dispersions": [{"pointer": "/simulation/final_time",
      "distribution": "uniform_integer", "min": 4, "max": 2000000000}], "sampling": {"method": "grid", "levels": 4}})");
  CHECK(wide.rows.size() == 4);
  const RunPlan o = Plan(R"({"dispersions": [
      {"pointer": "/environment/atmosphere/density", "distribution": "normal", "mean": "0.014 kg/m^3", "stddev": "0.001 kg/m^3"},
      {"distribution": "wind", "speed": {"distribution": "uniform", "min": 0, "max": "4 m/s"}},
      {"pointer": "/vehicle/fuselage/mass", "distribution": "uniform", "min": "1.4 kg", "max": "1.6 kg"}],
    "sampling": {"method": "one_at_a_time", "low": 0.1, "high": 0.9}})");
  CHECK(o.rows.size() == 9);  // 1 + 2 x 4 dimensions (wind has speed and direction)
  CHECK(o.rows[0].values[0] == Approx(0.014));
  CHECK(o.rows[1].values[0] == Approx(0.014 - 1.2815515655446004 * 0.001).epsilon(1e-12));
  REQUIRE(o.inputs.size() == 4);
  CHECK(o.rows[1].values[3] == Approx(1.5));
  CHECK(o.rows[8].values[3] == Approx(1.58));
  CHECK(o.rows[3].values[1] == Approx(0.4));  // wind speed at its 0.1 quantile
  CHECK(o.rows[6].values[2] == Approx(0.9 * 2 * kPi));  // direction at its 0.9 quantile
  CHECK_THAT(Errors(R"({"dispersions": [
      {"pointer": "/environment/atmosphere/density", "distribution": "uniform", "min": 0.013, "max": 0.015},
      {"pointer": "/vehicle/fuselage/mass", "distribution": "uniform", "min": "1.4 kg", "max": "1.6 kg"}],
      "correlations": [{"between": ["/environment/atmosphere/density", "/vehicle/fuselage/mass"], "rank": 0.3}],
      "sampling": {"method": "grid"}})"), Catch::Contains("/correlations: correlations cannot be imposed on a grid design"));
}

TEST_CASE("vector forms: wind speed + direction, cone about the shaft axis, small rotation, percent of nominal") {
  const RunPlan p = Plan(R"({"dispersions": [
      {"distribution": "wind", "speed": {"distribution": "weibull", "shape": 2, "scale": "3 m/s"},
       "direction": {"distribution": "normal", "mean": "350 deg", "stddev": "30 deg"}},
      {"pointer": "/vehicle/rotors/0/shaft_axis", "distribution": "cone", "half_angle": "2 deg"},
      {"pointer": "/vehicle/rotors/1/shaft_axis", "distribution": "rotation", "stddev": ["0.5 deg", "0.5 deg", 0]},
      {"pointer": "/vehicle/rotors/0/radius", "distribution": "percent_of_nominal", "percent": 2},
      {"pointer": "/vehicle/fuselage/inertia/2", "distribution": "percent_of_nominal", "percent": 10, "shape": "normal"}],
    "sampling": {"runs": 400, "seed": 3}})");
  REQUIRE(p.inputs.size() == 10);
  CHECK(p.inputs[1].name == "environment.wind.direction");
  CHECK(p.inputs[2].name == "vehicle.rotors.0.shaft_axis.x");
  CHECK(p.inputs[2].pointer == "/vehicle/rotors/0/shaft_axis/0");
  CHECK(p.inputs[7].name == "vehicle.rotors.1.shaft_axis.z");
  const double r0 = Base()["vehicle"]["rotors"][0]["radius"].get<double>();
  const Eigen::Vector3d axis1(Base()["vehicle"]["rotors"][1]["shaft_axis"][0].get<double>(),
                              Base()["vehicle"]["rotors"][1]["shaft_axis"][1].get<double>(),
                              Base()["vehicle"]["rotors"][1]["shaft_axis"][2].get<double>());
  double max_cone = 0, mean_cos = 0, mean_inertia = 0, mean_tilt2 = 0;
  for (const PlanRow& r : p.rows) {
    CHECK(r.values[0] >= 0);
    CHECK(r.values[1] >= 0);
    CHECK(r.values[1] < 2 * kPi);  // 350 ± 30 deg wraps through north
    const Eigen::Vector3d v(r.values[2], r.values[3], r.values[4]);
    CHECK(v.norm() == Approx(1.0).epsilon(1e-12));
    max_cone = std::max(max_cone, std::acos(std::min(1.0, v.z())));
    mean_cos += v.z() / 400;
    const Eigen::Vector3d w(r.values[5], r.values[6], r.values[7]);
    CHECK(w.norm() == Approx(axis1.norm()).epsilon(1e-12));  // a rotation keeps the length
    const double tilt = std::acos(std::clamp(w.dot(axis1) / (w.norm() * axis1.norm()), -1.0, 1.0));
    mean_tilt2 += tilt * tilt / 400;
    CHECK(std::abs(r.values[8] / r0 - 1) <= 0.02 + 1e-15);
    mean_inertia += r.values[9] / 400;
  }
  // Rotation vector (φx, φy, 0), φ ~ N(0, σ²) each, applied to the z shaft axis: the tilt is
  // |(φx, φy)| to first order, E[tilt²] = 2σ² (relative standard error 5 % at 400 runs).
  REQUIRE(axis1.normalized().z() == Approx(1.0));
  const double s = 0.5 * kPi / 180;
  CHECK(mean_tilt2 == Approx(2 * s * s).epsilon(0.15));
  CHECK(max_cone <= 2 * kPi / 180 + 1e-12);
  CHECK(max_cone > 1.9 * kPi / 180);
  // Uniform on the cap: E[cos θ] = (1 + cos θ_max)/2.
  CHECK(mean_cos == Approx((1 + std::cos(2 * kPi / 180)) / 2).epsilon(1e-5));
  CHECK(mean_inertia == Approx(Base()["vehicle"]["fuselage"]["inertia"][2].get<double>()).epsilon(0.02));
  CHECK_THAT(Errors(R"({"dispersions": [{"pointer": "/vehicle/rotors/0/radius", "distribution": "cone", "half_angle": "2 deg"}]})"),
             Catch::Contains("/dispersions/0/pointer") && Catch::Contains("cone needs a dimensionless 3-vector"));
}

TEST_CASE("ApplyRun writes SI values at their pointers and the result validates against the scenario schema") {
  const RunPlan p = Plan(R"({"dispersions": [
      {"pointer": "/environment/atmosphere/density", "distribution": "normal", "mean": "0.014 kg/m^3", "stddev": "0.0005 kg/m^3"},
      {"pointer": "/vehicle/rotors/0/blades", "distribution": "choice", "values": [2, 3]},
      {"pointer": "/vehicle/rotors/1/shaft_axis", "distribution": "cone", "half_angle": "1 deg"},
      {"distribution": "wind", "speed": {"distribution": "uniform", "min": "0.5 m/s", "max": "3 m/s"}}],
    "sampling": {"method": "sobol", "runs": 8, "seed": 99}})");
  for (const PlanRow& r : p.rows) {
    const json run = ApplyRun(Base(), p, r);
    CHECK(run["environment"]["atmosphere"]["density"].get<double>() == r.values[0]);
    CHECK(run["vehicle"]["rotors"][0]["blades"].is_number_integer());
    CHECK(run["vehicle"]["rotors"][0]["blades"].get<double>() == r.values[1]);
    CHECK(run["vehicle"]["rotors"][1]["shaft_axis"][2].get<double>() == r.values[4]);
    CHECK(run["environment"]["wind"]["speed"].get<double>() == r.values[5]);
    CHECK(run["seed"] == 99);
    CHECK(run["run_id"] == r.run_id);
    config::Document doc;
    doc.value = run;
    const config::ValidationResult v = config::Validate(scenario::ScenarioSchema(), doc);
    INFO((v.ok() ? std::string() : v.errors[0].ToString()));
    CHECK(v.ok());
    CHECK(v.normalized == run);  // already normalized: validation changes nothing
  }
  CHECK_THROWS_WITH(ApplyRun(Base(), p, PlanRow{3, 0, 99, {1.0}}), Catch::Contains("values for"));
}

TEST_CASE("plan.csv and plan.json follow the campaign contract") {
  std::string s = Three("monte_carlo", 3);
  s.insert(s.rfind('}'), R"(, "trade": {"variables": [{"pointer": "/vehicle/battery/energy", "values": ["30 Wh", "40 Wh"]}]})");
  const RunPlan p = Plan(s);
  const std::filesystem::path dir = std::filesystem::path(RS_BINARY_DIR) / "test-tmp" / "dispersions";
  std::filesystem::create_directories(dir);
  WritePlanCsv((dir / "plan.csv").string(), p);
  WritePlanJson((dir / "plan.json").string(), p);
  std::ifstream csv(dir / "plan.csv");
  std::string header, line;
  std::getline(csv, header);
  // Each column in the unit the campaign wrote it in (rpm, Wh), with the unit in its header.
  CHECK(header == "run_id,cell,seed,environment.atmosphere.density [kg/m^3],vehicle.fuselage.mass [kg],"
                  "vehicle.rotors.0.speed [rpm],vehicle.battery.energy [Wh]");
  int rows = 0;
  while (std::getline(csv, line)) {
    if (rows == 4) {
      std::istringstream in(line);
      std::string id, cell, seed, rho, mass, speed, energy;
      std::getline(in, id, ',');
      std::getline(in, cell, ',');
      std::getline(in, seed, ',');
      std::getline(in, rho, ',');
      std::getline(in, mass, ',');
      std::getline(in, speed, ',');
      std::getline(in, energy, ',');
      CHECK(id == "4");
      CHECK(cell == "1");
      CHECK(seed == "11");
      CHECK(std::stod(rho) == p.rows[4].values[0]);  // SI: the shortest round-trip decimal
      // rpm and Wh: the value times the unit's SI value is the SI value bit for bit.
      CHECK(std::stod(speed) * config::ParseQuantity("1 rpm").value_si == p.rows[4].values[2]);
      CHECK(std::stod(speed) == Approx(p.rows[4].values[2] * 60 / (2 * kPi)).epsilon(1e-14));
      CHECK(std::stod(speed) > 2600);
      CHECK(energy == "40");  // the trade's "40 Wh", not 144000 J
      CHECK(std::stod(energy) * config::ParseQuantity("1 Wh").value_si == p.rows[4].values[3]);
    }
    ++rows;
  }
  CHECK(rows == 6);
  const json j = json::parse(std::ifstream(dir / "plan.json"));
  CHECK(j["runs"] == 6);
  CHECK(j["cells"] == 2);
  CHECK(j["inputs"][3] == json{{"name", "vehicle.battery.energy"}, {"pointer", "/vehicle/battery/energy"},
                               {"unit", config::SiUnitSymbol(config::kEnergy)}, {"kind", "trade"}});
  CHECK(j["cell_values"][1][0].get<double>() == Approx(144000.0));
  CHECK_THROWS_WITH(WritePlanCsv((dir / "no/such/dir/plan.csv").string(), p), Catch::Contains("cannot open"));
}

}  // namespace
}  // namespace rotorsweep::dispersions

namespace rotorsweep::dispersions {
namespace {

// Cost figure (hidden: run with `disp_plan_test "[.bench]"`): every worker rebuilds the plan.
TEST_CASE("plan cost for 10^5 runs", "[.bench]") {
  for (const char* method : {"monte_carlo", "latin_hypercube", "sobol"}) {
    json c = json::parse(R"({"dispersions": [
      {"pointer": "/environment/atmosphere/density", "distribution": "normal", "mean": 0.014, "stddev": 0.0005},
      {"pointer": "/environment/atmosphere/temperature", "distribution": "normal", "mean": 223, "stddev": 5},
      {"pointer": "/vehicle/fuselage/mass", "distribution": "percent_of_nominal", "percent": 2},
      {"distribution": "wind", "speed": {"distribution": "weibull", "shape": 2, "scale": 3}},
      {"pointer": "/vehicle/rotors/0/shaft_axis", "distribution": "cone", "half_angle": 0.01},
      {"pointer": "/vehicle/rotors/1/shaft_axis", "distribution": "rotation", "stddev": 0.01}],
      "correlations": [{"between": ["/environment/atmosphere/density", "/environment/atmosphere/temperature"], "rank": -0.5}],
      "correlation_method": "iman_conover"})");
    c["sampling"] = {{"method", method}, {"runs", 100000}, {"seed", 1}};
    Base();  // loaded once, outside the timing
    const auto t0 = std::chrono::steady_clock::now();
    const RunPlan p = MakeRunPlan(ReadPlanSpec(Campaign(c.dump())), Base(), "c.json");
    const auto t1 = std::chrono::steady_clock::now();
    for (int i = 0; i < 1000; ++i) ApplyRun(Base(), p, p.rows[static_cast<std::size_t>(i)]);
    const auto t2 = std::chrono::steady_clock::now();
    const double plan_s = std::chrono::duration<double>(t1 - t0).count();
    const double apply_ms = 1e3 * std::chrono::duration<double>(t2 - t1).count() / 1000;
    WARN(method << ": MakeRunPlan 1e5 runs x " << p.inputs.size() << " inputs " << plan_s
                << " s; ApplyRun " << apply_ms << " ms");
  }
}

}  // namespace
}  // namespace rotorsweep::dispersions
