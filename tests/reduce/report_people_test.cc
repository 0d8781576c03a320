// What reduce shows people (issue 14): trade cells by their designs in the user's units, angles in
// degrees, units in summary.csv headers without duplicate columns, the low tail with order-statistic
// bounds, the DKW band, one name for the not-demonstrated verdict, and the exit codes of
// `reduce --check [--strict]`. The page's behaviour is render_check.js's (headless Chromium).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "reduce/display.h"
#include "reduce/reduce.h"
#include "reduce/report.h"
#include "reduce/synthetic.h"
#include "reduce/tail_bounds.h"

using namespace rotorsweep::reduce;
namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

std::vector<std::string> SplitComma(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) out.emplace_back();
    else out.back() += c;
  }
  return out;
}

// A 2 x 2 trade (rpm x density) with trajectories, a lander box and a requirement too strict for its runs.
SyntheticCampaignSpec TradeSpec() {
  SyntheticCampaignSpec spec;
  spec.runs = 80;
  spec.seed = 9;
  spec.trade_speeds = {"2400 rpm", "2700 rpm"};
  spec.trade_densities = {"0.012 kg/m^3", "0.016 kg/m^3"};
  spec.trajectory_samples = 120;
  spec.mean_NE = {2.0, 1.0};
  spec.cov_NE << 0.5, 0.1, 0.1, 0.3;
  spec.analysis = Json::parse(R"({
    "confidence": 0.9,
    "requirements": [{"name": "P(landed) >= 0.99 at 90 %", "metric": "landed", "kind": "probability", "probability": 0.99}],
    "clearance": {"envelope": [{"type": "capsule", "p0": [-0.6, 0, -0.3], "p1": [0.6, 0, -0.3], "radius": 0.25}],
                  "obstacles": [{"type": "box", "center": [1.0, -2.0, -0.8], "half_extents": [1.0, 0.6, 0.8]}],
                  "threshold": "0.5 m"}})");
  return spec;
}

}  // namespace

TEST_CASE("report people: display units are the user's, angles degrees, affine or foreign units ignored", "[report][units]") {
  const DisplayUnit rpm = ChooseDisplayUnit("rad/s", "rpm");
  CHECK(rpm.symbol == "rpm");
  CHECK(rpm.scale == Approx(2 * std::numbers::pi / 60));
  CHECK(FormatWithUnit(2400 * 2 * std::numbers::pi / 60, rpm) == "2400 rpm");
  CHECK(FormatWithUnit(0.012, ChooseDisplayUnit("kg/m^3", "kg/m^3")) == "0.012 kg/m³");
  const DisplayUnit deg = ChooseDisplayUnit("rad", "");
  CHECK(deg.symbol == "deg");
  CHECK(0.5 / deg.scale == Approx(0.5 * 180 / std::numbers::pi));
  CHECK(ChooseDisplayUnit("rad/s", "").symbol == "deg/s");
  CHECK(ChooseDisplayUnit("m", "kg").symbol == "m");        // another dimension: ignored
  CHECK(ChooseDisplayUnit("K", "degC").symbol == "K");      // affine: no scale
  CHECK(ChooseDisplayUnit("m/s", "km/h").scale == Approx(1 / 3.6));
  CHECK(ChooseDisplayUnit("m", "").scale == 1.0);
  const auto units = UserUnitsByPointer(Json::parse(R"({
      "trade": {"variables": [{"pointer": "/vehicle/rotors/0/speed", "values": ["2400 rpm", "2700 rpm"]}]},
      "dispersions": [{"pointer": "/environment/wind/speed", "distribution": "wind", "direction_pointer": "/environment/wind/direction",
                       "speed": {"distribution": "weibull", "location": 0, "scale": "3 m/s", "shape": 2.0}},
                      {"pointer": "/vehicle/fuselage/mass", "distribution": "percent_of_nominal", "percent": 2}]})"));
  CHECK(units.at("/vehicle/rotors/0/speed") == "rpm");
  CHECK(units.at("/environment/wind/speed") == "m/s");
  CHECK(units.count("/vehicle/fuselage/mass") == 0);
  CHECK(units.count("/environment/wind/direction") == 0);
}

TEST_CASE("report people: DKW half-width (Massart) and its coverage by simulation", "[report][stats]") {
  // eps = sqrt(ln(2/alpha) / (2n)): n = 100, C = 0.95 -> sqrt(ln 40 / 200) = 0.135810.
  CHECK(DkwHalfWidth(100, 0.95) == Approx(0.135810).epsilon(1e-5));
  CHECK(DkwHalfWidth(400, 0.95) == Approx(DkwHalfWidth(100, 0.95) / 2));
  CHECK_THROWS_AS(DkwHalfWidth(0, 0.9), std::invalid_argument);
  CHECK_THROWS_AS(DkwHalfWidth(10, 1.0), std::invalid_argument);
  // Uniform samples: the band at 90 % must hold the true CDF in at least ~90 % of 2000 trials.
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(0, 1);
  const int n = 40, trials = 2000;
  const double eps = DkwHalfWidth(n, 0.9);
  int misses = 0;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> x(n);
    for (double& v : x) v = u(rng);
    std::sort(x.begin(), x.end());
    double sup = 0;
    for (int i = 0; i < n; ++i) sup = std::max({sup, std::abs((i + 1.0) / n - x[i]), std::abs(1.0 * i / n - x[i])});
    misses += sup > eps;
  }
  CHECK(misses <= 0.1 * trials + 3 * std::sqrt(0.09 * trials));
  CHECK(misses > 0);  // the band is not vacuous: DKW is close to tight for the uniform
}

TEST_CASE("report people: the low tail's order-statistic bounds and the runs a lower bound needs", "[report][stats]") {
  // ../shared/reference/statistics.md §3: min of n bounds x_p from below with confidence 1 - (1-p)^n.
  CHECK(RunsForMinimumBound(0.01, 0.9) == 230);
  CHECK(RunsForMinimumBound(0.05, 0.95) == 59);
  std::vector<double> v;
  for (int i = 10; i >= 1; --i) v.push_back(i);
  v.push_back(NAN);
  const LowTail t = LowTailOf(v, 0.01, 0.9);
  CHECK(t.n == 10);
  CHECK(t.min == 1.0);
  CHECK(t.min_confidence == Approx(1 - std::pow(0.99, 10)));
  CHECK_FALSE(t.lower_rank.has_value());  // 10 runs cannot bound P1 from below at 90 %
  REQUIRE(t.upper_rank.has_value());
  CHECK(*t.upper_rank == 1);  // 0.99^10 = 0.904 >= 0.9: the minimum bounds P1 from above
  CHECK(t.upper_bound == 1.0);
  std::vector<double> big;
  for (int i = 0; i < 500; ++i) big.push_back(i);
  const LowTail b = LowTailOf(big, 0.01, 0.9);
  REQUIRE(b.lower_rank.has_value());
  REQUIRE(b.upper_rank.has_value());
  CHECK(b.lower_bound <= b.value);
  CHECK(b.value <= b.upper_bound);
  CHECK(LowTailOf({}, 0.01, 0.9).n == 0);
}

TEST_CASE("report people: a trade is labelled by its designs in the user's units, in JSON, terminal and summary.csv",
          "[report][trade]") {
  const fs::path dir = fs::path(RS_BINARY_DIR) / "tests" / "reduce" / "report_people_trade";
  fs::remove_all(dir);
  WriteSyntheticCampaign(dir, TradeSpec());
  const ReduceResult r = Reduce(dir, ReduceOptions{});
  REQUIRE(r.stats.cells.size() == 4);
  CHECK(r.stats.cells[0].design.label == "2400 rpm, 0.012 kg/m³");
  CHECK(r.stats.cells[1].design.label == "2700 rpm, 0.012 kg/m³");
  CHECK(r.stats.cells[3].design.label == "2700 rpm, 0.016 kg/m³");
  REQUIRE(r.stats.trade_axes.size() == 2);
  CHECK(r.stats.trade_axes[0].unit == "rpm");
  REQUIRE(r.stats.trade_axes[0].values.size() == 2);
  CHECK(r.stats.trade_axes[0].values[0] == Approx(2400));
  CHECK(r.stats.trade_axes[0].values[1] == Approx(2700));
  CHECK(r.stats.trade_axes[1].unit == "kg/m^3");
  CHECK(r.stats.cells[2].design.shown.at(0).level == 0);
  CHECK(r.stats.cells[2].design.shown.at(1).level == 1);
  // The low tail of clearance per cell.
  REQUIRE(r.stats.cells[0].low_tails.count("min_clearance") == 1);
  CHECK(r.stats.cells[0].low_tails.at("min_clearance").n == 20);
  CHECK(r.stats.cells[0].low_tails.at("min_clearance").runs_for_lower_bound == 230);

  const Json j = ReportJson(r);
  CHECK(j["cells"][3]["label"] == "2700 rpm, 0.016 kg/m³");
  CHECK(j["cells"][3]["design_shown"][0]["unit"] == "rpm");
  CHECK(j["trade_axes"][1]["values"][1].get<double>() == Approx(0.016));
  CHECK(j["requirements"][0]["verdict"] == "not_demonstrated");
  CHECK(j["cells"][0]["low_tails"]["min_clearance"]["runs_for_lower_bound"] == 230);
  CHECK(j["cells"][0]["metrics"]["energy"]["dkw_half_width"].get<double>() == Approx(DkwHalfWidth(20, 0.9)));
  CHECK(j["analysis"]["clearance"]["obstacle_boxes_W"][0]["north"][0].get<double>() == Approx(0.0));
  CHECK(j["analysis"]["clearance"]["obstacle_boxes_W"][0]["east"][1].get<double>() == Approx(-1.4));
  // Provenance: sampling, seed, run count and the dispersions as written.
  CHECK(j["provenance"]["sampling_method"] == "monte_carlo");
  CHECK(j["provenance"]["seed"] == 9);
  CHECK(j["provenance"]["runs_per_cell"] == 80);
  CHECK(j["provenance"]["dispersions"][0]["text"] == "normal: mean 5 m/s, stddev 2 m/s");
  // Columns: SI units stay, the shown unit beside them.
  bool tilt = false;
  for (const auto& c : j["columns"]["metrics"])
    if (c["name"] == "max_tilt") tilt = c["unit"] == "rad" && c["shown_unit"] == "deg";
  CHECK(tilt);

  const std::string text = TerminalSummary(r);
  INFO(text);
  CHECK(text.find("cell 0       2400 rpm, 0.012 kg/m³") != std::string::npos);
  CHECK(text.find("trade        4 cells: vehicle.rotors.0.speed (2400, 2700 rpm) × environment.atmosphere.density (0.012, 0.016 kg/m³)") != std::string::npos);
  CHECK(text.find("trade table") != std::string::npos);
  CHECK(text.find("hover power P50 [W]") != std::string::npos);
  CHECK(text.find("NOT DEMONSTRATED P(landed) >= 0.99") != std::string::npos);
  CHECK(text.find("cell 3 (2700 rpm, 0.016 kg/m³): not demonstrated with 20 runs — need at least 230") != std::string::npos);
  CHECK(text.find("NOT SHOWN") == std::string::npos);
  CHECK(text.find("min bounds P1 from below") != std::string::npos);

  WriteSummary(r);
  std::ifstream csv(dir / "summary.csv");
  std::string head, row;
  std::getline(csv, head);
  std::getline(csv, row);
  const auto h = SplitComma(head), v = SplitComma(row);
  REQUIRE(h.size() == v.size());
  auto at = [&](const std::string& name) {
    const auto it = std::find(h.begin(), h.end(), name);
    return it == h.end() ? -1 : static_cast<int>(it - h.begin());
  };
  CHECK(std::count(h.begin(), h.end(), "outcome") == 1);  // the run files' own outcome/reason not repeated
  CHECK(std::count(h.begin(), h.end(), "reason") == 1);
  REQUIRE(at("max_tilt [deg]") >= 0);
  REQUIRE(at("vehicle.rotors.0.speed [rpm]") >= 0);
  REQUIRE(at("environment.atmosphere.density [kg/m^3]") >= 0);
  CHECK(at("environment.wind.speed [m/s]") >= 0);
  CHECK(at("energy [J]") >= 0);
  CHECK(at("max_tilt") == -1);
  CHECK(std::stod(v[at("vehicle.rotors.0.speed [rpm]")]) == Approx(2400).epsilon(1e-12));
  const double tilt_rad = r.table.rows[0].metrics[r.table.MetricIndex("max_tilt")];
  CHECK(std::stod(v[at("max_tilt [deg]")]) == Approx(tilt_rad * 180 / std::numbers::pi).epsilon(1e-12));
}

TEST_CASE("report people: `reduce --check [--strict]` exit codes for pass, not demonstrated and fail", "[report][cli]") {
  using namespace rotorsweep::cli;
  Statistics s;
  auto with = [&](std::vector<Verdict> vs) {
    s.requirements.clear();
    for (Verdict v : vs) {
      RequirementResult q;
      q.name = "r";
      q.verdict = v;
      s.requirements.push_back(q);
    }
    s.requirement_failed = std::find(vs.begin(), vs.end(), Verdict::kFail) != vs.end();
    return s;
  };
  CHECK(CheckExitCode(with({Verdict::kPass}), true, true) == kExitOk);
  CHECK(CheckExitCode(with({Verdict::kPass, Verdict::kNotDemonstrable}), true, false) == kExitOk);
  CHECK(CheckExitCode(with({Verdict::kPass, Verdict::kNotDemonstrable}), true, true) == kExitRequirementNotDemonstrated);
  CHECK(CheckExitCode(with({Verdict::kPass, Verdict::kNotDemonstrable}), false, true) == kExitRequirementNotDemonstrated);
  CHECK(CheckExitCode(with({Verdict::kNotDemonstrable, Verdict::kFail}), true, true) == kExitRequirementFailed);
  CHECK(CheckExitCode(with({Verdict::kFail}), false, false) == kExitOk);
  CHECK(kExitRequirementNotDemonstrated == 5);
}
