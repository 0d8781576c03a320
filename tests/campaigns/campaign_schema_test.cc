// The campaign schema and loader: overrides, hash, the analysis fields reduce reads.
#include <catch2/catch.hpp>

#include "campaigns/campaign_schema.h"
#include "campaigns/layout/analysis_schema.h"
#include "campaigns/layout/sha256.h"
#include "campaign_fixture.h"
#include "core/config/error.h"

namespace rotorsweep::campaigns {
namespace {
using testing::TempDir;
using testing::TinyCampaign;
using testing::WriteJson;

TEST_CASE("SHA-256 matches the FIPS 180-2 example vectors") {
  CHECK(Sha256Hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(Sha256Hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST_CASE("The campaign's /analysis is the layout library's analysis schema, defaults and all") {
  for (const char* field : {"/ellipse_probabilities", "/confidence", "/airfield/footprint_radius", "/requirements",
                            "/clearance/threshold"}) {
    INFO(field);
    const config::Schema* in_campaign = config::Find(CampaignSchema(), std::string("/analysis") + field);
    REQUIRE(in_campaign != nullptr);
    CHECK(in_campaign->default_value() == AnalysisDefault(field));
  }
  CHECK(config::Find(CampaignSchema(), "/analysis/confidence")->default_value() == 0.9);
  CHECK_THROWS_AS(AnalysisDefault("/target"), std::logic_error);  // optional, no default
}

TEST_CASE("LoadCampaign applies overrides to the scenario before validating it") {
  TempDir dir("schema");
  const auto file = WriteJson(dir / "c.json", TinyCampaign(3, 2.0)).string();
  const LoadedCampaign c = LoadCampaign({file});
  CHECK(c.campaign["scenario"]["simulation"]["rotor_mode"] == "azimuth_averaged");
  CHECK(c.campaign["scenario"]["simulation"]["final_time"].get<double>() == 2.0);
  CHECK(c.campaign["scenario"]["logging"]["rate"].get<double>() == 10.0);  // "10 Hz" -> SI
  CHECK(c.plan.rows.size() == 3);
  CHECK(c.hash.size() == 64);
  CHECK(c.hash == CampaignHash(c.campaign));
}

TEST_CASE("The campaign hash depends on meaning, not on layout, and changes with any value") {
  TempDir dir("hash");
  nlohmann::json j = TinyCampaign(3, 2.0);
  const auto a = LoadCampaign({WriteJson(dir / "a.json", j).string()});
  // Same campaign written compactly, with a quantity in other units.
  j["overrides"]["/simulation/final_time"] = "2000 ms";
  std::ofstream(dir / "b.json") << j.dump();
  const auto b = LoadCampaign({(dir / "b.json").string()});
  CHECK(a.hash == b.hash);
  const auto c = LoadCampaign({(dir / "b.json").string()}, {"/sampling/seed=8"});
  CHECK(c.hash != a.hash);
}

TEST_CASE("The campaign hash covers what defines the runs: not analysis, not description") {
  TempDir dir("hash_parts");
  const nlohmann::json j = TinyCampaign(3, 2.0);
  const auto a = LoadCampaign({WriteJson(dir / "a.json", j).string()});
  const auto b = LoadCampaign({(dir / "a.json").string()},
                              {"/analysis/confidence=0.5", "/description=\"another title\""});
  CHECK(b.hash == a.hash);
  CHECK(AnalysisHash(b.campaign) != AnalysisHash(a.campaign));
  CHECK(b.campaign != a.campaign);
  CHECK(RunDefiningPart(b.campaign) == RunDefiningPart(a.campaign));
  CHECK(ReductionPart(a.campaign).size() == 2);  // analysis and description
  // Every other section is run-defining: a change of outputs or execution is another campaign.
  for (const char* set : {"/outputs/timeseries=\"none\"", "/execution/retries=0", "/sampling/runs=4"}) {
    INFO(set);
    CHECK(LoadCampaign({(dir / "a.json").string()}, {set}).hash != a.hash);
  }
  // The definition before the split (the whole campaign) is told apart.
  CHECK(IdentifyCampaignHash(a.hash, a.campaign) == HashKind::kCurrent);
  CHECK(IdentifyCampaignHash(LegacyCampaignHash(a.campaign), a.campaign) == HashKind::kLegacy);
  CHECK(IdentifyCampaignHash(a.hash, b.campaign) == HashKind::kCurrent);
  CHECK(IdentifyCampaignHash(LegacyCampaignHash(a.campaign), b.campaign) == HashKind::kMismatch);
  CHECK(CampaignHashProblem("0123", a.campaign, "x/campaign.json").find("x/campaign.json: the campaign was changed after it was frozen") == 0);
  CHECK(CampaignHashProblem(a.hash, b.campaign, "x").empty());
}

TEST_CASE("An override pointer that names no scenario field is refused at /overrides/<pointer>") {
  TempDir dir("override");
  nlohmann::json j = TinyCampaign(2);
  j["overrides"]["/simulation/rotor_mod"] = "azimuth_averaged";
  const auto file = WriteJson(dir / "bad.json", j).string();
  try {
    (void)LoadCampaign({file});
    FAIL("no error");
  } catch (const config::ConfigErrors& e) {
    REQUIRE(e.errors().size() == 1);
    CHECK(e.errors()[0].file == file);
    CHECK(e.errors()[0].pointer == "/overrides/~1simulation~1rotor_mod");
    CHECK_THAT(e.errors()[0].message, Catch::Contains("names no scenario field"));
  }
}

TEST_CASE("An invalid scenario value is reported inside /scenario") {
  TempDir dir("scenario");
  nlohmann::json j = TinyCampaign(2);
  j["overrides"]["/simulation/final_time"] = "-1 s";
  try {
    (void)LoadCampaign({WriteJson(dir / "bad.json", j).string()});
    FAIL("no error");
  } catch (const config::ConfigErrors& e) {
    REQUIRE(!e.errors().empty());
    CHECK(e.errors()[0].pointer == "/scenario/simulation/final_time");
  }
}

TEST_CASE("The analysis section declares the fields reduce reads, by the contract's names") {
  const config::Schema& s = CampaignSchema();
  for (const char* p : {"/analysis/target", "/analysis/ellipse_probabilities", "/analysis/confidence",
                        "/analysis/airfield/vertices", "/analysis/airfield/footprint_radius",
                        "/analysis/requirements/0/metric", "/analysis/requirements/0/kind",
                        "/analysis/requirements/0/threshold", "/analysis/requirements/0/probability",
                        "/analysis/clearance/envelope", "/analysis/clearance/obstacles",
                        "/analysis/clearance/threshold", "/execution/retry_on", "/outputs/every",
                        "/scenario/simulation/rotor_mode", "/sampling/runs"}) {
    INFO(p);
    CHECK(config::Find(s, p) != nullptr);
  }
  CHECK(config::Find(s, "/analysis/airfield/radius") == nullptr);
  TempDir dir("analysis");
  nlohmann::json j = TinyCampaign(2);
  j["analysis"] = {{"airfield", {{"vertices", {{-5, -5}, {-5, 5}, {5, 5}}}, {"footprint_radius", "0.3 m"}}},
                   {"requirements", {{{"name", "inside"}, {"metric", "landed_inside_airfield"},
                                      {"kind", "probability"}, {"probability", 0.99}}}}};
  const auto c = LoadCampaign({WriteJson(dir / "c.json", j).string()});
  CHECK(c.campaign["analysis"]["airfield"]["footprint_radius"].get<double>() == Approx(0.3));
  CHECK(c.campaign["analysis"]["confidence"].get<double>() == Approx(0.9));  // default
  CHECK(c.campaign["execution"]["retries"].get<int>() == 2);
}

}  // namespace
}  // namespace rotorsweep::campaigns
