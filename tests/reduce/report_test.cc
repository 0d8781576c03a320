// The report files: index.html self-contained (no network references), report.json, pose CSVs.
// Rendering in headless Chromium is checked by render_check.js (ctest rs_reduce_report_render_test).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "reduce/reduce.h"
#include "reduce/report.h"
#include "reduce/synthetic.h"

using namespace rotorsweep::reduce;
namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

// The ground under the landings is the scenario's terrain, sampled where the plot looks (plane +
// sinusoid: heights and hillshade against their closed forms). Called by the first test case on
// the report.json it wrote (ctest runs the cases in random order).
void CheckTerrainUnderlay(const Json& j) {
  REQUIRE(j["terrain"].size() == 1);  // both cells: the same terrain and target
  const Json& u = j["terrain"][0];
  CHECK(u["cells"] == Json::array({0, 1}));
  CHECK(u["source"] == "plane + sinusoid");
  const int nn = u["n_north"], ne = u["n_east"];
  const double n0 = u["north0"], e0 = u["east0"], step = u["step"];
  const double tn = u["target_W"][0], te = u["target_W"][1];
  REQUIRE(nn == kUnderlayCells);
  REQUIRE(u["height"].size() == static_cast<std::size_t>(nn * ne));
  const double pi = 3.14159265358979323846, az = 315 * pi / 180, el = 45 * pi / 180;
  double worst_h = 0, worst_s = 0;
  for (int i = 0; i < nn; i += 7) {
    for (int k = 0; k < ne; k += 5) {
      const double N = tn + n0 + (i + 0.5) * step, E = te + e0 + (k + 0.5) * step;
      const double s = N * std::cos(1.0) + E * std::sin(1.0);
      const double h = 2.0 - std::tan(0.05) * (N * std::cos(0.5) + E * std::sin(0.5)) + 0.3 * std::sin(2 * pi * s / 4.0 + 0.2);
      const double g = 0.3 * 2 * pi / 4.0 * std::cos(2 * pi * s / 4.0 + 0.2);
      const double hN = -std::tan(0.05) * std::cos(0.5) + g * std::cos(1.0), hE = -std::tan(0.05) * std::sin(0.5) + g * std::sin(1.0);
      const double norm = std::sqrt(1 + hN * hN + hE * hE);
      // n_W = (-hN, -hE, -1) / norm; sun (cos el cos az, cos el sin az, -sin el)
      const double shade = std::max(0.0, (-hN * std::cos(el) * std::cos(az) - hE * std::cos(el) * std::sin(az) + std::sin(el)) / norm);
      const std::size_t idx = static_cast<std::size_t>(i * ne + k);
      worst_h = std::max(worst_h, std::abs(u["height"][idx].get<double>() - h));
      worst_s = std::max(worst_s, std::abs(u["shade"][idx].get<double>() - shade));
    }
  }
  CHECK(worst_h <= 5e-4 + 1e-9);  // heights are written to the millimetre
  CHECK(worst_s <= 5e-4 + 1e-9);
  // The grid covers every landing and the airfield (in the target's local frame).
  const double e1 = e0 + ne * step, n1 = n0 + nn * step;
  for (const auto& v : j["analysis"]["airfield"]["vertices"]) {
    CHECK(v[1].get<double>() - te > e0);
    CHECK(v[1].get<double>() - te < e1);
    CHECK(v[0].get<double>() - tn > n0);
    CHECK(v[0].get<double>() - tn < n1);
  }
}

}  // namespace

TEST_CASE("report: self-contained index.html, report.json and trajectory CSVs", "[report]") {
  const fs::path dir = fs::path(RS_BINARY_DIR) / "tests" / "reduce" / "report_campaign";
  fs::remove_all(dir);
  SyntheticCampaignSpec spec;
  spec.runs = 120;
  spec.cells = 2;
  spec.cell_shift_north = 1.5;
  spec.seed = 3;
  spec.mean_NE = {4.0, 1.0};
  spec.target_NE = {4.5, 0.5};
  spec.cov_NE << 1.0, 0.3, 0.3, 0.5;
  spec.trajectory_samples = 300;
  spec.crashed = {7, 19};
  spec.journal_failed = {31};
  spec.missing = {118, 119};
  spec.analysis = Json::parse(R"({
    "ellipse_probabilities": [0.5, 0.95, 0.99], "confidence": 0.9,
    "airfield": {"vertices": [[0.5, -3.0], [9.0, -3.5], [10.0, 3.5], [5.0, 5.0], [1.0, 3.0]], "footprint_radius": "0.3 m"},
    "requirements": [
      {"name": "P(landed inside airfield) >= 0.99 at 90 %", "metric": "landed_inside_airfield", "kind": "probability", "probability": 0.99, "confidence": 0.9},
      {"name": "touchdown vertical speed <= 1 m/s at P99", "metric": "touchdown_vertical_speed", "kind": "percentile_max", "threshold": "1 m/s", "probability": 0.99},
      {"name": "landing within 6 m of the target at P90", "metric": "landing_distance", "kind": "percentile_max", "threshold": "6 m", "probability": 0.9},
      {"name": "minimum clearance >= 0.10 m", "metric": "min_clearance", "kind": "min", "threshold": "0.1 m"}],
    "clearance": {"envelope": [{"type": "capsule", "p0": [-0.6, 0, -0.3], "p1": [0.6, 0, -0.3], "radius": 0.25},
                               {"type": "cylinder", "center": [0, 0, 0], "axis": [0, 0, 1], "radius": 0.1, "half_length": 0.3}],
                  "obstacles": [{"type": "box", "center": [0.5, -2.0, -0.8], "half_extents": [1.0, 0.6, 0.8]}],
                  "threshold": "0.5 m"}})");
  // Sloped, rippled ground (a plane plus a sinusoid: both analytic) under the landing plot.
  spec.terrain = Json::parse(R"({"type": "sum", "components": [
    {"type": "plane", "elevation": 2.0, "slope": 0.05, "downhill_direction": 0.5},
    {"type": "sinusoid", "amplitude": 0.3, "wavelength": 4.0, "direction": 1.0, "phase": 0.2}]})");
  WriteSyntheticCampaign(dir, spec);
  // A link planted at the name the track writer once used for its temporary is not followed
  // (issue 15 item 2): the writer's temporaries are unique and opened O_EXCL|O_NOFOLLOW.
  const fs::path victim = dir / "victim.txt";
  { std::ofstream(victim) << "keep me"; }
  fs::create_directories(dir / "report" / "trajectories");
  fs::create_symlink(victim, dir / "report" / "trajectories" / "000000.csv.tmp");
  ReduceOptions options;
  options.keep_tracks = true;
  options.trajectory_dir = dir / "report" / "trajectories";
  const ReduceResult r = Reduce(dir, options);
  WriteSummary(r);
  WriteReport(r, dir / "report");
  const fs::path html = dir / "report" / "index.html";
  REQUIRE(fs::exists(html));
  std::stringstream s;
  s << std::ifstream(html).rdbuf();
  const std::string page = s.str();
  CHECK(page.size() > 500000);  // the plotting library is inlined
  CHECK(page.find("<script src=") == std::string::npos);
  CHECK(page.find("<link") == std::string::npos);
  CHECK(page.find("/*@") == std::string::npos);  // every template slot filled
  const Json j = Json::parse(std::ifstream(dir / "report" / "report.json"));
  CheckTerrainUnderlay(j);
  CHECK(j["runs"].size() == 120);
  CHECK(j["tracks"].size() == 117);  // 120 - 2 missing - 1 timed out (crashed runs have tracks)
  CHECK(j["requirements"].size() == 4);
  CHECK(j["rerun_command"].get<std::string>().find("rotorsweep rerun") == 0);
  int csv = 0;
  for (const auto& e : fs::directory_iterator(dir / "report" / "trajectories")) csv += e.path().extension() == ".csv";
  CHECK(csv == 117);
  std::ifstream t(dir / "report" / "trajectories" / "000000.csv");
  std::string header;
  std::getline(t, header);
  CHECK(header == "time_s,north_m,east_m,down_m,roll_rad,pitch_rad,yaw_rad");
  std::stringstream kept;
  kept << std::ifstream(victim).rdbuf();
  CHECK(kept.str() == "keep me");
  CHECK_FALSE(fs::is_symlink(dir / "report" / "trajectories" / "000000.csv"));
}

namespace {

// The text between `open` and the next "</script>" after it.
std::string ScriptBody(const std::string& page, const std::string& open) {
  const auto at = page.find(open);
  if (at == std::string::npos) return "";
  const auto from = at + open.size();
  return page.substr(from, page.find("</script>", from) - from);
}

std::size_t Count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("report: user strings are escaped for their context; a placeholder in a description "
          "does not break the page (issue #15 item 8)", "[report]") {
  const fs::path dir = fs::path(RS_BINARY_DIR) / "tests" / "reduce" / "report_hostile";
  fs::remove_all(dir);
  SyntheticCampaignSpec spec;
  spec.runs = 12;
  spec.seed = 5;
  spec.analysis = Json::parse(R"({"requirements": [
      {"name": "</script><script>alert('requirement')</script>", "metric": "landed", "kind": "probability",
       "probability": 0.5, "confidence": 0.9}]})");
  WriteSyntheticCampaign(dir, spec);
  ReduceResult r = Reduce(dir, ReduceOptions{});
  const std::string hostile = "</title><script>alert(1)</script> & <!-- /*@data@*/ /*@vega@*/ <!--@title@--> "
                              "\xE2\x80\xA8 line\xE2\x80\xA9 sep";
  r.info.description = hostile;
  r.stats.provenance.description = hostile;
  WriteReport(r, dir / "report");
  std::stringstream s;
  s << std::ifstream(dir / "report" / "index.html").rdbuf();
  const std::string page = s.str();
  // The title holds the description as text.
  CHECK(page.find("<title>rotorsweep report — &lt;/title&gt;&lt;script&gt;alert(1)&lt;/script&gt; &amp; "
                  "&lt;!-- /*@data@*/ /*@vega@*/ &lt;!--@title@--&gt;") != std::string::npos);
  CHECK(page.find("<script>alert") == std::string::npos);
  CHECK(Count(page, "<title>") == 1);
  CHECK(Count(page, "</title>") == 1);
  // The data element is whole: one of it, its JSON parses back to the same strings, and it holds
  // no character that could end or confuse the element.
  CHECK(Count(page, "id=\"report-data\"") == 1);
  const std::string data = ScriptBody(page, "<script type=\"application/json\" id=\"report-data\">");
  REQUIRE(!data.empty());
  for (const char* bad : {"<", ">", "&", "\xE2\x80\xA8", "\xE2\x80\xA9"}) {
    INFO(bad);
    CHECK(data.find(bad) == std::string::npos);
  }
  const Json j = Json::parse(data);
  CHECK(j["provenance"]["description"] == hostile);
  CHECK(j["requirements"][0]["name"] == "</script><script>alert('requirement')</script>");
  // Every script element of the template is still there, each closed once.
  CHECK(Count(page, "</script>") == 5);
}

TEST_CASE("report: a 2 x 2 trade (rpm x density) for the render test; the page's copy of the runs is rounded, "
          "report.json is not", "[report]") {
  const fs::path dir = fs::path(RS_BINARY_DIR) / "tests" / "reduce" / "report_trade";
  fs::remove_all(dir);
  SyntheticCampaignSpec spec;
  spec.runs = 120;
  spec.seed = 21;
  spec.trade_speeds = {"2400 rpm", "2550 rpm", "2700 rpm"};
  spec.trade_densities = {"0.012 kg/m^3", "0.016 kg/m^3"};
  spec.trajectory_samples = 200;
  spec.mean_NE = {2.0, 1.0};
  spec.cov_NE << 0.5, 0.1, 0.1, 0.3;
  spec.crashed = {5};
  spec.analysis = Json::parse(R"({
    "confidence": 0.9,
    "requirements": [{"name": "P(landed) >= 0.99 at 90 %", "metric": "landed", "kind": "probability", "probability": 0.99},
                     {"name": "touchdown vertical speed <= 1 m/s at P99", "metric": "touchdown_vertical_speed", "kind": "percentile_max", "threshold": "1 m/s", "probability": 0.99}],
    "clearance": {"envelope": [{"type": "capsule", "p0": [-0.6, 0, -0.3], "p1": [0.6, 0, -0.3], "radius": 0.25}],
                  "obstacles": [{"type": "box", "center": [1.0, -2.0, -0.8], "half_extents": [1.0, 0.6, 0.8]}],
                  "threshold": "0.5 m"}})");
  WriteSyntheticCampaign(dir, spec);
  ReduceOptions options;
  options.keep_tracks = true;
  const ReduceResult r = Reduce(dir, options);
  WriteSummary(r);
  WriteReport(r, dir / "report");
  std::stringstream s;
  s << std::ifstream(dir / "report" / "index.html").rdbuf();
  const Json page = Json::parse(ScriptBody(s.str(), "<script type=\"application/json\" id=\"report-data\">"));
  const Json file = Json::parse(std::ifstream(dir / "report" / "report.json"));
  REQUIRE(page["cells"].size() == 6);
  CHECK(page["cells"][5]["label"] == "2700 rpm, 0.016 kg/m³");
  const double full = file["runs"][0]["inputs"][0].get<double>(), shown = page["runs"][0]["inputs"][0].get<double>();
  CHECK(full == r.table.rows[0].inputs[0]);  // report.json: every digit
  CHECK(shown == Approx(full).epsilon(1e-5));
  CHECK(page["runs"][0]["inputs"][0].dump().size() <= 8);  // the page: six significant digits ("-5.12345")
  CHECK(page["tracks"][0]["n"][1].dump().size() <= 9);     // tracks: five ("-0.012345")
  CHECK(page["cells"] == file["cells"]);        // statistics are not rounded
}
