#include "reduce/synthetic.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include "campaigns/layout/campaign_hash.h"
#include "campaigns/layout/layout.h"
#include "core/config/units.h"
#include "core/math/constants.h"
#include "core/output/run_file.h"
#include "core/output/signals.h"

namespace rotorsweep::reduce {

std::vector<Eigen::Vector2d> WriteSyntheticCampaign(const std::filesystem::path& dir, const SyntheticCampaignSpec& spec) {
  namespace fs = std::filesystem;
  using Json = nlohmann::json;
  const campaigns::CampaignPaths paths{dir};
  fs::create_directories(paths.RunsDir());
  auto contains = [](const std::vector<std::int64_t>& v, std::int64_t id) {
    return std::find(v.begin(), v.end(), id) != v.end();
  };
  // The campaign hash as `run` computes it (campaigns/layout/campaign_hash.h), so reduce's check
  // of campaign.json passes; `spec.hash` tells two synthetic campaigns apart.
  const bool trade = !spec.trade_speeds.empty();
  const bool trade2 = trade && !spec.trade_densities.empty();
  const int ns = static_cast<int>(spec.trade_speeds.size());
  const int cells = trade ? ns * (trade2 ? static_cast<int>(spec.trade_densities.size()) : 1) : spec.cells;
  std::vector<double> speeds, densities;
  for (const std::string& v : spec.trade_speeds) speeds.push_back(config::ParseQuantity(v).value_si);
  for (const std::string& v : spec.trade_densities) densities.push_back(config::ParseQuantity(v).value_si);
  Json campaign{{"description", "synthetic campaign (reduce/synthetic.h)"},
                {"synthetic", spec.hash.empty() ? fmt::format("seed {}", spec.seed) : spec.hash},
                {"sampling", {{"method", "monte_carlo"}, {"runs", spec.runs}, {"seed", spec.seed}}},
                {"analysis", spec.analysis}};
  if (trade) {
    campaign["trade"] = {{"variables", Json::array({{{"pointer", "/vehicle/rotors/0/speed"}, {"values", spec.trade_speeds}}})}};
    if (trade2)
      campaign["trade"]["variables"].push_back({{"pointer", "/environment/atmosphere/density"}, {"values", spec.trade_densities}});
    campaign["dispersions"] = Json::array({{{"pointer", "/environment/wind/speed"}, {"distribution", "normal"},
                                            {"mean", "5 m/s"}, {"stddev", "2 m/s"}}});
  }
  const std::string hash = campaigns::CampaignHash(campaign);
  {
    Json cj{{"format_version", 1},
            {"hash", hash},
            {"tool_version", "synthetic"},
            {"git_revision", "synthetic"},
            {"created", "2026-01-01T00:00:00Z"},
            {"campaign", campaign}};
    std::ofstream(paths.CampaignFile()) << cj.dump(2);
  }
  Json inputs = Json::array({{{"name", "environment.wind.speed"}, {"pointer", "/environment/wind/speed"},
                              {"unit", "m/s"}, {"kind", "dispersion"}},
                             {{"name", "vehicle.noise"}, {"pointer", "/vehicle/noise"}, {"unit", "1"}, {"kind", "dispersion"}}});
  if (trade)
    inputs.push_back({{"name", "vehicle.rotors.0.speed"}, {"pointer", "/vehicle/rotors/0/speed"}, {"unit", "rad/s"}, {"kind", "trade"}});
  if (trade2)
    inputs.push_back({{"name", "environment.atmosphere.density"}, {"pointer", "/environment/atmosphere/density"},
                      {"unit", "kg/m^3"}, {"kind", "trade"}});
  Json cell_values = Json::array();
  for (int c = 0; c < cells; ++c) {
    if (!trade) cell_values.push_back(Json::array({c * spec.cell_shift_north}));
    else if (!trade2) cell_values.push_back(Json::array({speeds[c]}));
    else cell_values.push_back(Json::array({speeds[c % ns], densities[c / ns]}));
  }
  std::ofstream(paths.PlanJson()) << Json{{"runs", spec.runs}, {"cells", cells}, {"inputs", inputs},
                                           {"cell_values", cell_values}}.dump(2);

  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const Eigen::Matrix2d L = spec.cov_NE.llt().matrixL();
  std::ofstream plan(paths.PlanCsv());
  plan << "run_id,cell,seed,environment.wind.speed,vehicle.noise" << (trade ? ",vehicle.rotors.0.speed" : "")
       << (trade2 ? ",environment.atmosphere.density" : "") << "\n";
  std::ofstream journal(paths.Journal());
  journal << Json{{"time", 0.0}, {"event", "campaign_started"}}.dump() << "\n";
  std::vector<Eigen::Vector2d> landed;
  const output::RunFileWriter writer({.deflate_level = spec.deflate_level, .fsync = false});

  // Logged signals (stable storage for the logger).
  double p_WB[3] = {0, 0, 0}, rpy[3] = {0, 0, 0};
  output::SignalTable table;
  table.Add({"body.p_WB", "m", "W", 3, "position of the body origin from the world origin"}, p_WB);
  table.Add({"body.rpy", "rad", "", 3, "roll, pitch, yaw (3-2-1)"}, rpy);

  for (int id = 0; id < spec.runs; ++id) {
    const int cell = id % cells;
    const Eigen::Vector2d z(normal(rng), normal(rng));
    const double z3 = normal(rng), noise = uniform(rng);
    const double wind = 5.0 + 2.0 * z.x();
    const Eigen::Vector2d land = spec.mean_NE + Eigen::Vector2d(cell * spec.cell_shift_north, 0.0) + L * z;
    plan << fmt::format("{},{},{},{:.17g},{:.17g}", id, cell, spec.seed, wind, noise)
         << (trade ? fmt::format(",{:.17g}", speeds[cell % ns]) : std::string())
         << (trade2 ? fmt::format(",{:.17g}", densities[cell / ns]) : std::string()) << "\n";
    if (contains(spec.missing, id)) continue;
    if (contains(spec.journal_failed, id)) {
      journal << Json{{"time", 1.0 * id}, {"event", "started"}, {"run", id}, {"attempt", 1}}.dump() << "\n";
      journal << Json{{"time", 1.0 * id + 0.5}, {"event", "failed"}, {"run", id}, {"attempt", 1}, {"failure", "timeout"},
                      {"reason", "no result within 10 min"}}.dump()
              << "\n";
      continue;
    }
    const bool crashed = contains(spec.crashed, id);
    output::RunFileContent content;
    auto& a = content.attributes;
    a.campaign_hash = hash;
    a.run_id = id;
    a.seed = spec.seed;
    a.status = crashed ? "crashed" : "landed";
    a.reason = crashed ? "tilt exceeded 60 deg at touchdown" : "landed and settled";
    a.sim_time = spec.flight_time;
    a.extra_doubles["trade_cell"] = cell;
    content.scenario_json = "{}";
    content.inputs = {{"environment.wind.speed", wind, "m/s", "/environment/wind/speed"},
                      {"vehicle.noise", noise, "1", "/vehicle/noise"}};
    if (trade) content.inputs.push_back({"vehicle.rotors.0.speed", speeds[cell % ns], "rad/s", "/vehicle/rotors/0/speed"});
    if (trade2)
      content.inputs.push_back({"environment.atmosphere.density", densities[cell / ns], "kg/m^3", "/environment/atmosphere/density"});
    const double nan = std::nan("");
    auto add = [&](const char* n, double v, const char* unit) { content.summary.push_back({n, v, unit, n}); };
    content.summary.push_back({"outcome", std::string(a.status), "", "how the run ended"});
    content.summary.push_back({"reason", a.reason, "", "why"});
    add("landing_north", crashed ? nan : land.x(), "m");
    add("landing_east", crashed ? nan : land.y(), "m");
    add("landing_distance", crashed ? nan : (land - spec.target_NE).norm(), "m");
    add("target_north", spec.target_NE.x(), "m");
    add("target_east", spec.target_NE.y(), "m");
    add("touchdown_vertical_speed", 0.6 + 0.1 * z3, "m/s");
    add("max_tilt", 0.05 + 0.01 * std::abs(z3), "rad");
    add("flight_time", spec.flight_time, "s");
    if (trade) add("sim_time", spec.flight_time + 5.0, "s");
    if (trade) add("hover_power", 330.0 + 4.0 * noise + 25.0 * cell, "W");  // power rises with the cell
    add("energy", 20000.0 + 500.0 * noise + (trade ? 1500.0 * cell : 0.0), "J");  // a trade costs energy per cell
    content.summary.push_back({"integrator_steps", std::int64_t{1000 + id}, "1", "steps"});
    for (int k = 0; k < spec.extra_metrics; ++k)
      content.summary.push_back({fmt::format("extra_{:02d}", k), uniform(rng), "m", "filler metric of the report bench"});
    std::unique_ptr<output::Logger> log;
    if (spec.trajectory_samples > 0) {
      const int N = spec.trajectory_samples;
      log = std::make_unique<output::Logger>(table, table.Select({"*"}),
                                             output::LoggerOptions{.capacity_rows = N, .event_capacity = 4});
      const Eigen::Vector2d end = crashed ? Eigen::Vector2d(land.x() * 0.5, land.y() * 0.5) : land;
      for (int k = 0; k < N; ++k) {
        const double s = static_cast<double>(k) / (N - 1);
        const double h = 10.0 * std::sin(rotorsweep::math::kPi * s);  // up and down
        p_WB[0] = s * end.x();
        p_WB[1] = s * end.y();
        p_WB[2] = -h;
        rpy[0] = 0.02 * std::sin(6 * rotorsweep::math::kPi * s);
        rpy[1] = 0.03 * std::sin(4 * rotorsweep::math::kPi * s);
        rpy[2] = 0.1 * s;
        log->Record(s * spec.flight_time);
      }
      content.log = log.get();
    }
    writer.Write(paths.Run(id), content);
    journal << Json{{"time", 1.0 * id}, {"event", "started"}, {"run", id}, {"attempt", 1}}.dump() << "\n";
    journal << Json{{"time", 1.0 * id + 0.5}, {"event", "finished"}, {"run", id}, {"attempt", 1}, {"status", a.status}}.dump()
            << "\n";
    if (!crashed) landed.push_back(land);
  }
  return landed;
}

}  // namespace rotorsweep::reduce
