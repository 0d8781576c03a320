// reduce on synthetic campaign directories (reduce/synthetic.h): known covariance, failed and
// missing runs, requirements, airfield, clearance, trades, bad inputs, and "nothing else modified".
#include <catch2/catch.hpp>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "campaigns/layout/analysis_schema.h"
#include "campaigns/layout/layout.h"
#include "core/config/error.h"
#include "core/output/run_file.h"
#include "reduce/reduce.h"
#include "reduce/stats.h"
#include "reduce/synthetic.h"

using namespace rotorsweep::reduce;
using Json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

fs::path Fresh(const std::string& name) {
  const fs::path d = fs::path(RS_BINARY_DIR) / "tests" / "reduce" / "campaigns" / name;
  fs::remove_all(d);
  return d;
}

const RequirementResult* FindRequirement(const ReduceResult& r, const std::string& name) {
  for (const auto& q : r.stats.requirements)
    if (q.name == name) return &q;
  return nullptr;
}

std::map<std::string, std::pair<std::uintmax_t, fs::file_time_type>> Snapshot(const fs::path& dir) {
  std::map<std::string, std::pair<std::uintmax_t, fs::file_time_type>> s;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    if (rel.rfind("summary.", 0) == 0 || rel.rfind("report", 0) == 0) continue;
    s[rel] = {e.is_regular_file() ? e.file_size() : 0, fs::last_write_time(e.path())};
  }
  return s;
}

}  // namespace

TEST_CASE("a synthetic campaign with a known covariance recovers it; mean and covariance exact", "[campaign]") {
  SyntheticCampaignSpec spec;
  spec.runs = 1500;
  spec.seed = 11;
  spec.mean_NE = {3.0, -2.0};
  spec.target_NE = {1.0, 1.0};
  spec.cov_NE << 4.0, 1.2, 1.2, 1.0;
  const fs::path dir = Fresh("known_cov");
  const auto pts = WriteSyntheticCampaign(dir, spec);
  const ReduceResult r = Reduce(dir);
  REQUIRE(r.done == 1500);
  const LandingStats& L = r.stats.cells[0].landing;
  REQUIRE(L.mean_local);
  REQUIRE(L.covariance);
  // Same numbers as a direct computation from the points written (exact up to rounding).
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (const auto& p : pts) m += p - spec.target_NE;
  m /= pts.size();
  Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
  for (const auto& p : pts) S += (p - spec.target_NE - m) * (p - spec.target_NE - m).transpose();
  S /= (pts.size() - 1);
  CHECK(L.mean_local->x() == Approx(m.x()).epsilon(1e-12));
  CHECK((*L.covariance)(0, 1) == Approx(S(0, 1)).epsilon(1e-10));
  // And close to the population values (sampling error ~ 1/sqrt(1500): margins are ~3 sigma).
  CHECK(L.mean_local->x() == Approx(2.0).margin(0.15));
  CHECK(L.mean_local->y() == Approx(-3.0).margin(0.08));
  CHECK((*L.covariance)(0, 0) == Approx(4.0).epsilon(0.11));
  CHECK((*L.covariance)(1, 1) == Approx(1.0).epsilon(0.11));
  CHECK((*L.covariance)(0, 1) == Approx(1.2).margin(0.12));
  CHECK(L.offset_from_target == Approx(std::hypot(2.0, 3.0)).margin(0.15));
  // Ellipse coverage: about p of the landings inside each ellipse.
  REQUIRE(L.ellipses.size() == 3);
  for (const auto& e : L.ellipses) {
    REQUIRE(e.chi2.fraction_inside);
    CHECK(*e.chi2.fraction_inside == Approx(e.p).margin(0.03));
    CHECK(e.hotelling.k == Approx(HotellingPredictionScale2D(e.p, 1500)).epsilon(1e-12));
    CHECK(e.empirical.resolvable);
  }
  // Sensitivity: the North error is driven by the wind input; the noise input is not significant.
  bool wind = false, noise_sig = false;
  for (const auto& s : r.stats.sensitivity.entries) {
    if (s.metric == "landing_north_local" && s.input == "environment.wind.speed") wind = s.significant && s.r > 0.9;
    if (s.metric == "landing_north_local" && s.input == "vehicle.noise") noise_sig = s.significant;
  }
  CHECK(wind);
  CHECK_FALSE(noise_sig);
}

TEST_CASE("the empirical ellipse holds exactly the runs that define it", "[campaign]") {
  // 48 landed runs: the 50 % empirical ellipse passes through the 24th smallest Mahalanobis distance
  // and must count 24 inside (the square root squared back lost that run about half the time).
  int checked = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    SyntheticCampaignSpec spec;
    spec.runs = 48;
    spec.seed = seed;
    spec.cov_NE << 2.3, 0.7, 0.7, 0.9;
    spec.analysis = {{"ellipse_probabilities", {0.5, 0.9, 0.95}}};
    const fs::path dir = Fresh("empirical_k_" + std::to_string(seed));
    WriteSyntheticCampaign(dir, spec);
    const ReduceResult r = Reduce(dir);
    for (const auto& e : r.stats.cells[0].landing.ellipses) {
      REQUIRE(e.empirical.resolvable);
      CHECK(e.empirical.ellipse.inside == static_cast<int>(std::ceil(e.p * 48 - 1e-9)));
      ++checked;
    }
  }
  CHECK(checked == 36);
}

TEST_CASE("collinear landings are a degenerate cloud: no ellipse, no Gaussian model, said so", "[campaign]") {
  // det S > 0 but the minor eigenvalue is 1e-15 of the major: the landings lie on a line.
  SyntheticCampaignSpec spec;
  spec.runs = 40;
  spec.cov_NE << 4.0, 2.0, 2.0, 1.0 + 1e-14;
  spec.analysis = {{"airfield", {{"vertices", {{-50, -50}, {50, -50}, {50, 50}, {-50, 50}}}}}};
  const fs::path dir = Fresh("collinear");
  WriteSyntheticCampaign(dir, spec);
  const ReduceResult r = Reduce(dir);
  const LandingStats& L = r.stats.cells[0].landing;
  REQUIRE(L.covariance);
  CHECK(L.covariance->determinant() > 0);
  CHECK_FALSE(L.positive_definite);
  CHECK(L.ellipses.empty());
  CHECK(L.degenerate_note.find("degenerate: the 40 landings lie on a line") != std::string::npos);
  REQUIRE(r.stats.cells[0].containment);
  CHECK_FALSE(r.stats.cells[0].containment->gaussian_model);
  CHECK(r.stats.cells[0].containment->inside == 40);
}

TEST_CASE("the Gaussian airfield model is the counted event: the footprint wholly inside", "[campaign]") {
  // Landings N(0, 1 m^2 I) on a 4 m square with a 0.5 m footprint: the counted event is the 3 m
  // square (erf(1.5/sqrt 2)^2 = 0.7459); the plain 4 m square would give 0.9111.
  SyntheticCampaignSpec spec;
  spec.runs = 400;
  spec.cov_NE = Eigen::Matrix2d::Identity();
  spec.analysis = {{"airfield", {{"vertices", {{-2, -2}, {2, -2}, {2, 2}, {-2, 2}}}, {"footprint_radius", "0.5 m"}}}};
  const fs::path dir = Fresh("gaussian_footprint");
  const auto pts = WriteSyntheticCampaign(dir, spec);
  const ReduceResult r = Reduce(dir);
  const Containment& A = *r.stats.cells[0].containment;
  REQUIRE(A.gaussian_model_given_landing);
  const Eigen::Matrix2d& S = *r.stats.cells[0].landing.covariance;
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (const auto& p : pts) m += p;
  m /= pts.size();
  auto Phi = [](double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); };
  // The fitted normal is correlated only slightly; compare with the product form at the fitted
  // mean and variances to the correlation's effect (a few 1e-3), and with the population value.
  const double fitted = (Phi((1.5 - m.x()) / std::sqrt(S(0, 0))) - Phi((-1.5 - m.x()) / std::sqrt(S(0, 0)))) *
                        (Phi((1.5 - m.y()) / std::sqrt(S(1, 1))) - Phi((-1.5 - m.y()) / std::sqrt(S(1, 1))));
  CHECK(*A.gaussian_model_given_landing == Approx(fitted).margin(0.01));
  CHECK(*A.gaussian_model_given_landing == Approx(std::pow(std::erf(1.5 / std::sqrt(2.0)), 2)).margin(0.05));
  // And close to the count of runs whose footprint is inside (sampling error ~0.022 at 400 runs).
  CHECK(*A.gaussian_model_given_landing == Approx(static_cast<double>(A.inside) / A.of).margin(0.07));
  CHECK(A.gaussian_model_error_bound == 0.0);
}

TEST_CASE("failed, crashed and missing runs are counted, never dropped; a running campaign reduces", "[campaign]") {
  SyntheticCampaignSpec spec;
  spec.runs = 60;
  spec.crashed = {3, 17};
  spec.journal_failed = {5};
  spec.missing = {58, 59};
  spec.analysis = {{"airfield", {{"vertices", {{-50, -50}, {50, -50}, {50, 50}, {-50, 50}}}, {"footprint_radius", "0.3 m"}}}};
  const fs::path dir = Fresh("failures");
  WriteSyntheticCampaign(dir, spec);
  const ReduceResult r = Reduce(dir);
  CHECK(r.planned == 60);
  CHECK(r.done == 57);
  CHECK(r.failed == 1);
  CHECK(r.missing == 2);
  const CellResult& c = r.stats.cells[0];
  CHECK(c.counts.attempted == 58);
  REQUIRE(c.success);
  CHECK(c.success->k == 55);
  // Ellipses and the airfield count the 3 non-landings as outside.
  CHECK(!c.landing.ellipses.empty());
  for (const auto& e : c.landing.ellipses) CHECK(e.chi2.of == 58);
  REQUIRE(c.containment);
  CHECK(c.containment->inside == 55);
  CHECK(c.containment->of == 58);
  const auto cp = ClopperPearson(55, 58, 0.9);
  CHECK(c.containment->clopper_pearson.lower == Approx(cp.lower));
  // Gaussian model: essentially all of the fitted normal is inside a 100 m square; times 55/58.
  REQUIRE(c.containment->gaussian_model);
  CHECK(*c.containment->gaussian_model_given_landing == Approx(1.0).margin(1e-9));
  CHECK(*c.containment->gaussian_model == Approx(55.0 / 58.0).margin(1e-9));
  // The failure table names the timeout and the crashes.
  int crashed = 0, timeout = 0;
  for (const auto& f : r.stats.failures) {
    if (f.outcome == "crashed") crashed += static_cast<int>(f.runs.size());
    if (f.failure == "timeout") timeout += static_cast<int>(f.runs.size());
  }
  CHECK(crashed == 2);
  CHECK(timeout == 1);
  const std::string text = TerminalSummary(r);
  CHECK(text.find("2 missing") != std::string::npos);
  CHECK(text.find("airfield") != std::string::npos);
}

TEST_CASE("requirements: pass, fail and 'not demonstrable with N runs - need at least M'", "[campaign]") {
  SyntheticCampaignSpec spec;
  spec.runs = 60;
  spec.analysis = {{"confidence", 0.9},
                   {"airfield", {{"vertices", {{-50, -50}, {50, -50}, {50, 50}, {-50, 50}}}}},
                   {"requirements",
                    {{{"name", "inside 99/90"}, {"metric", "landed_inside_airfield"}, {"kind", "probability"}, {"probability", 0.99}},
                     {{"name", "landed 95/90"}, {"metric", "landed"}, {"kind", "probability"}, {"probability", 0.95}},
                     {{"name", "vz P99"}, {"metric", "touchdown_vertical_speed"}, {"kind", "percentile_max"}, {"threshold", "10 m/s"}, {"probability", 0.99}},
                     {{"name", "vz P90"}, {"metric", "touchdown_vertical_speed"}, {"kind", "percentile_max"}, {"threshold", 10.0}, {"probability", 0.9}},
                     {{"name", "vz P50 too strict"}, {"metric", "touchdown_vertical_speed"}, {"kind", "percentile_max"}, {"threshold", 0.3}, {"probability", 0.5}},
                     {{"name", "vz max"}, {"metric", "touchdown_vertical_speed"}, {"kind", "max"}, {"threshold", 10.0}}}}};
  const fs::path dir = Fresh("requirements");
  WriteSyntheticCampaign(dir, spec);
  const ReduceResult r = Reduce(dir);
  const RequirementResult* a = FindRequirement(r, "inside 99/90");
  REQUIRE(a);
  CHECK(a->verdict == Verdict::kNotDemonstrable);
  REQUIRE(a->cells.size() == 1);
  CHECK(a->cells[0].needed_runs == 230);
  CHECK(a->cells[0].text.find("need at least 230") != std::string::npos);
  CHECK(a->cells[0].demonstrated_reliability == Approx(0.9623506263980885));
  CHECK(FindRequirement(r, "landed 95/90")->verdict == Verdict::kPass);
  CHECK(FindRequirement(r, "vz P99")->verdict == Verdict::kNotDemonstrable);
  CHECK(FindRequirement(r, "vz P90")->verdict == Verdict::kPass);
  CHECK(FindRequirement(r, "vz P50 too strict")->verdict == Verdict::kFail);
  CHECK(FindRequirement(r, "vz max")->verdict == Verdict::kPass);
  CHECK(r.requirement_failed);
  // With 230 runs the 99/90 requirements pass.
  spec.runs = 230;
  spec.analysis["requirements"].erase(4);
  const fs::path dir2 = Fresh("requirements230");
  WriteSyntheticCampaign(dir2, spec);
  const ReduceResult r2 = Reduce(dir2);
  CHECK(FindRequirement(r2, "inside 99/90")->verdict == Verdict::kPass);
  CHECK(FindRequirement(r2, "vz P99")->verdict == Verdict::kPass);
  CHECK_FALSE(r2.requirement_failed);
}

TEST_CASE("clearance along logged trajectories and P(contact) across runs", "[campaign]") {
  SyntheticCampaignSpec spec;
  spec.runs = 40;
  spec.trajectory_samples = 200;
  spec.mean_NE = {6.0, 0.0};
  spec.cov_NE = Eigen::Matrix2d::Identity() * 4.0;
  // The flight goes up 10 m and down along a straight line; a tall box at the start area.
  spec.analysis = {{"clearance",
                    {{"envelope", {{{"type", "capsule"}, {"p0", {-0.5, 0, 0}}, {"p1", {0.5, 0, 0}}, {"radius", 0.2}}}},
                     {"obstacles", {{{"type", "box"}, {"center", {0, 2.0, -1}}, {"half_extents", {1, 0.5, 1}}}}},
                     {"threshold", "0.5 m"}}}};
  const fs::path dir = Fresh("clearance");
  WriteSyntheticCampaign(dir, spec);
  const ReduceResult r = Reduce(dir);
  REQUIRE(r.stats.cells[0].clearance);
  const ClearanceStats& cl = *r.stats.cells[0].clearance;
  CHECK(cl.n == 40);
  // At t = 0 the capsule is at the origin: 2.0 - 0.5 - 0.2 = 1.3 m from the box; moving away or past.
  CHECK(cl.distribution.max <= 1.3 + 1e-9);
  CHECK(cl.distribution.min >= 0.0);
  CHECK(cl.p_contact_cp.upper >= cl.p_contact);
  // The JSON writer puts the same numbers into report.json.
  const Json j = StatisticsJson(r.stats, r.analysis);
  CHECK(j["cells"][0]["clearance"]["n"] == 40);
  CHECK(j["cells"][0]["clearance"].contains("p_contact_cp"));
  REQUIRE(r.stats.clearance_runs);
  CHECK(r.stats.clearance_runs->size() == 40);
  CHECK(r.stats.clearance_runs->front().obstacle.find("box") != std::string::npos);
  CHECK(j["clearance_runs"].size() == 40);
}

TEST_CASE("trade cells: per-cell statistics and McNemar pairs by replicate", "[campaign]") {
  SyntheticCampaignSpec spec;
  spec.runs = 80;
  spec.cells = 2;
  spec.cell_shift_north = 5.0;
  spec.crashed = {1, 3, 5, 7, 9, 11};  // cell 1 only
  const fs::path dir = Fresh("trade");
  WriteSyntheticCampaign(dir, spec);
  const ReduceResult r = Reduce(dir);
  REQUIRE(r.stats.cells.size() == 2);
  CHECK(r.stats.cells[0].success->k == 40);
  CHECK(r.stats.cells[1].success->k == 34);
  CHECK(r.stats.cells[1].landing.mean_local->x() - r.stats.cells[0].landing.mean_local->x() == Approx(5.0).margin(0.5));
  REQUIRE(r.stats.comparisons.size() == 1);
  const McNemarResult& m = r.stats.comparisons[0].test;
  CHECK(m.pairs == 40);
  CHECK(m.pass_fail == 6);
  CHECK(m.fail_pass == 0);
  CHECK(m.p_value == Approx(2.0 * BinomialCdf(0, 6, 0.5)));
}

TEST_CASE("bad input: not a campaign, foreign and corrupt run files, bad polygon, negative radius", "[campaign][bad]") {
  const fs::path empty = Fresh("not_a_campaign");
  fs::create_directories(empty);
  CHECK_THROWS_AS(Reduce(empty), NotACampaignError);
  CHECK_THROWS_AS(Reduce(empty / "nope"), NotACampaignError);

  SyntheticCampaignSpec spec;
  spec.runs = 20;
  const fs::path dir = Fresh("bad_runs");
  WriteSyntheticCampaign(dir, spec);
  // Run 4 from another campaign; run 6 cut short; run 8 not HDF5 at all.
  SyntheticCampaignSpec other = spec;
  other.hash = "another-campaign";
  const fs::path odir = Fresh("other");
  WriteSyntheticCampaign(odir, other);
  fs::copy_file(odir / "runs" / "000004.h5", dir / "runs" / "000004.h5", fs::copy_options::overwrite_existing);
  fs::resize_file(dir / "runs" / "000006.h5", fs::file_size(dir / "runs" / "000006.h5") / 2);
  std::ofstream(dir / "runs" / "000008.h5") << "not an HDF5 file";
  const auto before = Snapshot(dir);
  const ReduceResult r = Reduce(dir);
  CHECK(r.foreign == 1);
  CHECK(r.corrupt == 2);
  CHECK(r.done == 17);
  std::string all;
  for (const auto& w : r.warnings) all += w + "\n";
  CHECK(all.find("000004.h5: from another campaign") != std::string::npos);
  CHECK(all.find("000006.h5") != std::string::npos);
  CHECK(all.find("000008.h5") != std::string::npos);
  WriteSummary(r);
  // Nothing but summary.* was written.
  CHECK(Snapshot(dir) == before);
  CHECK(fs::exists(dir / "summary.h5"));
  CHECK(fs::exists(dir / "summary.csv"));
  {
    std::ifstream csv(dir / "summary.csv");
    std::string header, line;
    std::getline(csv, header);
    CHECK(header.rfind("run_id,cell,state,outcome,reason,failure,environment.wind.speed", 0) == 0);
    int rows = 0;
    while (std::getline(csv, line)) ++rows;
    CHECK(rows == 20);
  }
  {
    const hid_t f = H5Fopen((dir / "summary.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(f >= 0);
    const hid_t d = H5Dopen2(f, "metrics/landing_north", H5P_DEFAULT);
    REQUIRE(d >= 0);
    const hid_t s = H5Dget_space(d);
    hsize_t n = 0;
    H5Sget_simple_extent_dims(s, &n, nullptr);
    CHECK(n == 20);
    CHECK(H5Aexists(d, "unit") > 0);
    H5Sclose(s);
    H5Dclose(d);
    H5Fclose(f);
  }

  // Analysis errors.
  auto analysis_error = [](const Json& analysis) {
    try {
      AnalysisOptions::FromJson(analysis, ".");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(analysis_error({{"airfield", {{"vertices", {{0, 0}, {1, 1}, {1, 0}, {0, 1}}}}}}).find("self-intersects") != std::string::npos);
  CHECK(analysis_error({{"clearance",
                         {{"envelope", {{{"type", "capsule"}, {"p0", {0, 0, 0}}, {"p1", {1, 0, 0}}, {"radius", -0.2}}}},
                          {"obstacles", {{{"type", "box"}, {"half_extents", {1, 1, 1}}}}}}}})
            .find("radius") != std::string::npos);
  CHECK(analysis_error({{"requirements", {{{"metric", "landed"}, {"kind", "sometimes"}}}}}).find("kind") != std::string::npos);
  CHECK(analysis_error({{"ellipse_probabilities", {0.5, 1.5}}}).find("ellipse_probabilities[1]") != std::string::npos);
  // A bad analysis in the campaign file makes Reduce throw (exit 2 at the CLI).
  const fs::path bad = Fresh("bad_polygon");
  spec.analysis = {{"airfield", {{"vertices", {{0, 0}, {1, 1}, {1, 0}, {0, 1}}}}}};
  WriteSyntheticCampaign(bad, spec);
  CHECK_THROWS_AS(Reduce(bad), std::invalid_argument);
}

TEST_CASE("Reduce refuses a campaign.json whose runs' part was edited, and uses an edited analysis", "[campaign][bad]") {
  SyntheticCampaignSpec spec;
  spec.runs = 12;
  spec.analysis = {{"requirements", {{{"name", "soft"}, {"metric", "touchdown_vertical_speed"}, {"kind", "max"},
                                      {"threshold", "5 m/s"}}}}};
  const fs::path dir = Fresh("edited_campaign");
  WriteSyntheticCampaign(dir, spec);
  REQUIRE(Reduce(dir).requirement_failed == false);
  const fs::path file = dir / "campaign.json";
  Json frozen = Json::parse(std::ifstream(file));
  // The analysis is not part of the hash: an edit is used.
  frozen["campaign"]["analysis"]["requirements"][0]["threshold"] = "0.1 m/s";
  std::ofstream(file) << frozen.dump(1);
  CHECK(Reduce(dir).requirement_failed == true);
  // What defines the runs is: an edit is refused, naming the file.
  frozen["campaign"]["sampling"]["seed"] = 99;
  std::ofstream(file) << frozen.dump(1);
  CHECK_THROWS_WITH(Reduce(dir), Catch::Contains(file.string() + ": the campaign was changed after it was frozen"));
  CHECK(!fs::exists(dir / "summary.csv"));
}

TEST_CASE("Reduce checks the stored analysis against the runs' own metrics and units, naming file and pointer", "[campaign][bad]") {
  SyntheticCampaignSpec spec;
  spec.runs = 6;
  const fs::path dir = Fresh("analysis_units");
  const std::string file = (dir / "campaign.json").string();
  auto error_of = [&](const Json& requirement) {
    spec.analysis = {{"requirements", {requirement}}};
    fs::remove_all(dir);
    WriteSyntheticCampaign(dir, spec);
    try {
      (void)Reduce(dir);
    } catch (const rotorsweep::config::ConfigErrors& e) {
      REQUIRE(e.errors().size() == 1);
      CHECK(e.errors()[0].file == file);
      return e.errors()[0].pointer + ": " + e.errors()[0].message;
    }
    return std::string("no error");
  };
  CHECK_THAT(error_of({{"name", "q"}, {"metric", "touchdown_vertical_speed"}, {"kind", "max"}, {"threshold", "1 kg"}}),
             Catch::StartsWith("/analysis/requirements/0/threshold: \"1 kg\" is a mass (kg), but metric "
                               "touchdown_vertical_speed is a velocity (m/s)"));
  CHECK_THAT(error_of({{"name", "q"}, {"metric", "touchdown_vertical_sped"}, {"kind", "max"}, {"threshold", 1.0}}),
             Catch::StartsWith("/analysis/requirements/0/metric: \"touchdown_vertical_sped\" is no summary metric"));
  CHECK_THAT(error_of({{"name", "q"}, {"metric", "landing_distance"}, {"kind", "max"}}),
             Catch::StartsWith("/analysis/requirements/0/threshold: missing: metric landing_distance needs a threshold"));
  CHECK(error_of({{"name", "q"}, {"metric", "landing_distance"}, {"kind", "max"}, {"threshold", "300 cm"}}) == "no error");
}

TEST_CASE("A done run's inputs come from its own file; plan.csv stands in only for runs without one", "[campaign]") {
  SyntheticCampaignSpec spec;
  spec.runs = 8;
  spec.journal_failed = {5};
  const fs::path dir = Fresh("plan_edit");
  WriteSyntheticCampaign(dir, spec);
  // plan.csv's wind speed of runs 2 (done) and 5 (failed, no file) set to 99.
  std::vector<std::string> lines;
  {
    std::ifstream in(dir / "plan.csv");
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  for (int id : {2, 5}) {
    auto f = rotorsweep::campaigns::SplitCsvLine(lines.at(id + 1));
    REQUIRE(f.at(0) == std::to_string(id));
    f.at(3) = "99";
    std::string l;
    for (std::size_t i = 0; i < f.size(); ++i) l += (i ? "," : "") + f[i];
    lines.at(id + 1) = l;
  }
  {
    std::ofstream out(dir / "plan.csv");
    for (const auto& l : lines) out << l << "\n";
  }
  const ReduceResult r = Reduce(dir);
  int col = -1;
  for (std::size_t c = 0; c < r.table.inputs.size(); ++c)
    if (r.table.inputs[c].name == "environment.wind.speed") col = static_cast<int>(c);
  REQUIRE(col >= 0);
  const double in_file = rotorsweep::output::RunFileReader(dir / "runs" / "000002.h5").ReadInputs().at("environment.wind.speed").value;
  CHECK(r.table.rows[2].state == RunState::kDone);
  CHECK(r.table.rows[2].inputs[col] == in_file);
  CHECK(r.table.rows[2].inputs[col] != 99.0);
  CHECK(r.table.rows[5].state == RunState::kFailed);
  CHECK(r.table.rows[5].inputs[col] == 99.0);  // no file: the plan is all there is
}

TEST_CASE("plan.csv in the campaign's units: reduce reads \"name [unit]\" and converts a run without a file back "
          "to SI", "[campaign]") {
  SyntheticCampaignSpec spec;
  spec.runs = 6;
  spec.journal_failed = {4};
  const fs::path dir = Fresh("plan_units");
  WriteSyntheticCampaign(dir, spec);
  // The wind speed column in mph, as a campaign that wrote "10 mph" would have it.
  std::vector<std::string> lines;
  {
    std::ifstream in(dir / "plan.csv");
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  auto header = rotorsweep::campaigns::SplitCsvLine(lines.at(0));
  REQUIRE(header.at(3) == "environment.wind.speed");
  header.at(3) += " [mph]";
  auto row = rotorsweep::campaigns::SplitCsvLine(lines.at(5));
  REQUIRE(row.at(0) == "4");
  row.at(3) = "10";
  auto join = [](const std::vector<std::string>& f) {
    std::string l;
    for (std::size_t i = 0; i < f.size(); ++i) l += (i ? "," : "") + f[i];
    return l;
  };
  lines.at(0) = join(header);
  lines.at(5) = join(row);
  {
    std::ofstream out(dir / "plan.csv");
    for (const auto& l : lines) out << l << "\n";
  }
  const ReduceResult r = Reduce(dir);
  int col = -1;
  for (std::size_t c = 0; c < r.table.inputs.size(); ++c)
    if (r.table.inputs[c].name == "environment.wind.speed") col = static_cast<int>(c);
  REQUIRE(col >= 0);  // the name without its unit, matched with plan.json
  CHECK(r.table.inputs[col].pointer == "/environment/wind/speed");
  CHECK(r.table.rows[4].state == RunState::kFailed);
  CHECK(r.table.rows[4].inputs[col] == Approx(4.4704).epsilon(1e-15));  // 10 mph = 4.4704 m/s
  // A unit that is none: the plan is refused naming the column.
  header.at(3) = "environment.wind.speed [furlongs]";
  lines.at(0) = join(header);
  {
    std::ofstream out(dir / "plan.csv");
    for (const auto& l : lines) out << l << "\n";
  }
  CHECK_THROWS_WITH(Reduce(dir), Catch::Contains("column \"environment.wind.speed [furlongs]\": unit \"furlongs\" is not a unit"));
}

TEST_CASE("analysis fields left out take the campaign schema's defaults, none of reduce's own", "[campaign]") {
  const AnalysisOptions o = AnalysisOptions::FromJson(nullptr, ".");
  const Json& schema_p = rotorsweep::campaigns::AnalysisDefault("/ellipse_probabilities");
  REQUIRE(o.ellipse_probabilities.size() == schema_p.size());
  for (std::size_t i = 0; i < schema_p.size(); ++i) CHECK(o.ellipse_probabilities[i] == schema_p[i].get<double>());
  CHECK(o.confidence == rotorsweep::campaigns::AnalysisDefault("/confidence").get<double>());
  CHECK(o.requirements.empty());
  CHECK_FALSE(o.airfield);
  CHECK_FALSE(o.clearance);
  // Nested defaults: the footprint radius of an airfield, the clearance threshold (0.1 m).
  const AnalysisOptions f = AnalysisOptions::FromJson(
      {{"airfield", {{"vertices", {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}}}},
       {"clearance",
        {{"envelope", {{{"type", "capsule"}, {"p0", {0, 0, 0}}, {"p1", {1, 0, 0}}, {"radius", 0.2}}}},
         {"obstacles", {{{"type", "box"}, {"center", {0, 0, 5}}, {"half_extents", {1, 1, 1}}}}}}}},
      ".");
  CHECK(f.footprint_radius == rotorsweep::campaigns::AnalysisDefault("/airfield/footprint_radius").get<double>());
  REQUIRE(f.clearance);
  CHECK(f.clearance->threshold == Approx(0.1));
  CHECK(f.clearance->threshold == rotorsweep::campaigns::AnalysisDefault("/clearance/threshold").get<double>());
  // A requirement's name, metric and kind have no default.
  CHECK_THROWS_WITH(AnalysisOptions::FromJson({{"requirements", {{{"metric", "landed"}, {"kind", "probability"},
                                                                  {"probability", 0.9}}}}},
                                              "."),
                    "analysis.requirements[0].name: missing");
  CHECK_THROWS_WITH(AnalysisOptions::FromJson({{"requirements", {{{"name", 3}, {"metric", "landed"}}}}}, "."),
                    "analysis.requirements[0].name: expected a string");
}

TEST_CASE("reader processes and reader threads give identical tables and statistics", "[campaign]") {
  SyntheticCampaignSpec spec;
  spec.runs = 90;
  spec.cells = 3;
  spec.trajectory_samples = 50;
  spec.crashed = {4};
  spec.journal_failed = {8};
  spec.analysis = Json::parse(R"({"clearance": {
      "envelope": [{"type": "capsule", "p0": [-0.5, 0, 0], "p1": [0.5, 0, 0], "radius": 0.2}],
      "obstacles": [{"type": "box", "center": [0, 2.0, -1], "half_extents": [1, 0.5, 1]}]}})");
  const fs::path dir = Fresh("processes");
  WriteSyntheticCampaign(dir, spec);
  ReduceOptions threads, procs;
  threads.processes = 1;
  threads.keep_tracks = procs.keep_tracks = true;
  procs.processes = 3;
  const ReduceResult ra = Reduce(dir, threads), rb = Reduce(dir, procs);
  Json a = StatisticsJson(ra.stats, ra.analysis), b = StatisticsJson(rb.stats, rb.analysis);
  a["provenance"].erase("reduced_at");
  b["provenance"].erase("reduced_at");
  CHECK(a.dump() == b.dump());
  if (a != b) WARN(Json::diff(a, b).dump().substr(0, 2000));
  const ReduceResult r = Reduce(dir, procs);
  CHECK(r.tracks.size() == 89);
  CHECK(r.failed == 1);
}
