#pragma once
// A synthetic campaign directory (docs/dev/campaign-contract.md) with known statistics, for tests,
// the benchmark and documentation examples. Landing points are drawn from N(mean, cov) (Cholesky of
// cov times standard normals from std::mt19937_64 seeded with `seed`); the input
// environment.wind.speed = 5 + 2 z_1 is rank-correlated with the North landing error, and
// vehicle.noise is independent of everything.
#include <Eigen/Dense>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rotorsweep::reduce {

struct SyntheticCampaignSpec {
  int runs = 60;                       // planned runs (over all cells)
  int cells = 1;                       // run i is in cell i % cells (so replicate j pairs across cells)
  std::uint64_t seed = 1;
  Eigen::Vector2d mean_NE = Eigen::Vector2d::Zero();   // landing mean in W [m]
  Eigen::Matrix2d cov_NE = Eigen::Matrix2d::Identity() * 0.25;  // [m^2]
  Eigen::Vector2d target_NE = Eigen::Vector2d::Zero();
  double cell_shift_north = 0.0;       // cell c lands c * shift further North [m]
  int trajectory_samples = 0;          // >0: log body.p_WB, body.rpy at this many samples
  double flight_time = 60.0;           // [s]
  std::vector<std::int64_t> crashed;   // runs written with status "crashed" (no landing point)
  std::vector<std::int64_t> journal_failed;  // no file; the journal says failed (timeout)
  std::vector<std::int64_t> missing;   // no file, no journal entry
  nlohmann::json analysis = nlohmann::json::object();  // /campaign/analysis
  std::string hash = "";               // tells campaigns apart (its hash: CampaignHash); "" -> the seed
  int deflate_level = 0;
  std::vector<std::string> trade_speeds;     // non-empty: a trade over /vehicle/rotors/0/speed with these
                                             // values ("2400 rpm"), one cell each (overrides `cells`), and
                                             // the wind speed declared as a dispersion in m/s
  std::vector<std::string> trade_densities;  // with trade_speeds: a second variable,
                                             // /environment/atmosphere/density ("0.012 kg/m^3"); cell
                                             // c flies speed c % speeds, density c / speeds
  nlohmann::json terrain = nullptr;    // non-null: each run's scenario is {"environment": {"terrain": this}}
                                       // (a normalized /environment/terrain block, SI)
  int extra_metrics = 0;               // more summary metrics extra_00, extra_01, ... (uniform draws, unit
                                       // "m"), to give a run a real campaign's ~40 metrics (the report bench)
};

// Writes campaign.json, plan.csv, plan.json, journal.jsonl and runs/NNNNNN.h5 into `dir` (created).
// Returns the landing points (W North/East) of the runs that landed, in run-id order.
std::vector<Eigen::Vector2d> WriteSyntheticCampaign(const std::filesystem::path& dir,
                                                    const SyntheticCampaignSpec& spec);

}  // namespace rotorsweep::reduce
