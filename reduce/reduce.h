#pragma once
// Reduction of a campaign directory (docs/dev/campaign-contract.md) into a summary table and the
// statistics of docs/reduce.md: landing ellipses, airfield containment, requirement verdicts,
// metric statistics, sensitivity, trade tables, clearance.
//
// Reading: every planned run (plan.csv; the run files present when there is no plan) is looked up
// in OUT/runs/ and read in parallel: by forked reader processes (one per core from 400 runs;
// Debian's thread-safe HDF5 serialises all threads on one lock) or by oneTBB threads. A run is
//   done     its file opens and carries the campaign hash;
//   failed   no usable file, and the journal's last event for it is "failed" (crash, timeout, ...);
//   corrupt  a file that does not open as a run file (named in a warning, skipped, counted);
//   foreign  a run file of another campaign (named in a warning, skipped, counted);
//   missing  no file and no failure in the journal (not run yet, or running).
// Missing, corrupt and foreign runs have unknown outcomes: they are counted and reported but are not
// part of n. Done runs that did not land and failed runs count as failures (never dropped).
//
// Nothing in OUT is modified except summary.h5, summary.csv and report/ (written by WriteSummary and
// WriteReport through temporary names and renames).
//
// A done run's inputs are those its own file records (/inputs: the values that reached its model);
// plan.csv stands in only for runs without a file.
//
// Throws NotACampaignError (a std::invalid_argument) when OUT has no readable campaign.json,
// std::invalid_argument when campaign.json's stored hash is no hash of its content (its run-defining
// part was edited: campaigns/layout/campaign_hash.h), and config::ConfigErrors (a
// std::invalid_argument) for a bad analysis section — checked by CheckAnalysis
// (reduce/analysis_check.h) before any run is read and again against the metrics and units the
// runs carry — each error naming campaign.json, the pointer under /analysis and the rule.
#include <Eigen/Dense>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "reduce/clearance.h"
#include "reduce/geometry.h"
#include "reduce/results.h"
#include "reduce/terrain_underlay.h"

namespace rotorsweep::reduce {

class NotACampaignError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct Requirement {
  std::string name;
  std::string metric;     // "landed_inside_airfield", "landed", "min_clearance" or a summary metric
  std::string kind;       // probability | percentile_max | percentile_min | min | max
  double threshold = 0;   // SI (0 for the boolean metrics, which take none)
  double probability = NAN;      // when has_probability
  double confidence = NAN;       // the requirement's, else analysis.confidence
  bool has_probability = false;  // min/max without a probability judge the observed runs only
};

// The campaign's /campaign/analysis section, read once by FromJson. Every field a campaign leaves
// out takes the default declared in campaigns::AnalysisSchema() (campaigns/layout/analysis_schema.h),
// the schema campaign.json is validated against: none is repeated here.
struct AnalysisOptions {
  std::optional<Eigen::Vector2d> target_NE;      // absent: each run's summary target_north/east
  std::vector<double> ellipse_probabilities;     // in (0, 1)
  double confidence = NAN;                       // of bounds and requirement tests, in (0, 1)
  std::optional<Polygon> airfield;               // North/East vertices in W [m]
  double footprint_radius = NAN;                 // [m], with an airfield
  std::vector<Requirement> requirements;
  std::optional<ClearanceModel> clearance;

  // `analysis` may be null (all defaults). Throws std::invalid_argument naming the field
  // ("analysis.airfield: ...").
  static AnalysisOptions FromJson(const nlohmann::json& analysis, const std::filesystem::path& base_dir);
};

enum class RunState { kDone, kFailed, kMissing, kCorrupt, kForeign };
const char* ToString(RunState s);

struct RunRow {
  std::int64_t run_id = -1;
  std::int64_t cell = 0;
  RunState state = RunState::kMissing;
  std::string outcome;  // run file status, or the journal's status/failure kind
  std::string reason;
  std::string failure;  // journal failure kind ("" when none)
  std::string note;     // why a file was skipped
  std::vector<double> inputs;          // SummaryTable::input_names order (NaN when unknown)
  std::vector<double> metrics;         // SummaryTable::metric_names order
  std::vector<std::string> texts;      // SummaryTable::text_names order
  std::vector<double> derived;         // SummaryTable::derived_names order
  bool landed = false;                 // done, outcome "landed", finite landing point
  bool has_trajectory = false;
};

struct Column {
  std::string name, unit, pointer, kind;  // kind: dispersion | trade | metric | text | derived
  DisplayUnit shown;                      // how people read it (reduce/display.h); unit stays SI
};

struct SummaryTable {
  std::vector<Column> inputs, metrics, texts, derived;
  std::vector<RunRow> rows;  // one per planned run, run id order
  int MetricIndex(const std::string& name) const;   // -1 if absent
  int DerivedIndex(const std::string& name) const;  // -1 if absent
};

// Derived columns every table carries (NaN where not applicable).
inline constexpr const char* kDerivedNorth = "landing_north_local";   // landing North - target N [m]
inline constexpr const char* kDerivedEast = "landing_east_local";     // landing East - target E [m]
inline constexpr const char* kDerivedMargin = "airfield_margin";      // signed distance - footprint [m]
inline constexpr const char* kDerivedClearance = "min_clearance";     // [m]
inline constexpr const char* kDerivedClearanceTime = "min_clearance_time";  // [s]

struct CampaignInfo {
  std::filesystem::path dir;
  std::string hash, tool_version, git_revision, created, description;
  nlohmann::json campaign;       // the normalized campaign (campaign.json /campaign)
  nlohmann::json plan;           // plan.json, or null
  int cells = 1;
  bool has_plan_csv = false;
  bool has_journal = false;
};

struct Track {                   // a downsampled trajectory for the report's overlays
  std::int64_t run_id = -1;
  std::vector<double> time, north, east, height;  // W; height = -down [m]
};

struct ReduceOptions {
  int threads = 0;                               // 0: oneTBB's default; also caps `processes`
  int processes = 0;                             // reader processes: 0 = one per core from 400 runs
                                                 // (HDF5 serialises threads); 1 = threads only
  bool keep_tracks = false;                      // downsampled tracks for the report
  int track_points = 150;
  int max_tracks = 400;                          // evenly spread over the runs
  std::filesystem::path trajectory_dir;          // non-empty: write <id>.csv pose exports here
};

struct ReduceResult {
  CampaignInfo info;
  AnalysisOptions analysis;
  SummaryTable table;
  Statistics stats;                // everything the report shows (report.json without rows and tracks)
  std::vector<std::string> warnings;
  std::vector<Track> tracks;
  std::vector<TerrainUnderlay> terrain;  // with keep_tracks: the ground under the landing plot (non-flat terrain)
  int planned = 0, done = 0, failed = 0, missing = 0, corrupt = 0, foreign = 0;
  bool requirement_failed = false;  // stats.requirement_failed
  double read_seconds = 0, analysis_seconds = 0;
};

// Reads and analyses the campaign directory `dir`.
ReduceResult Reduce(const std::filesystem::path& dir, const ReduceOptions& options = {});

// The statistics of a summary table (used by Reduce; exposed for tests). Provenance warnings and
// clearance_runs are Reduce's to fill in. Throws std::invalid_argument for a requirement on a
// metric the runs do not carry.
Statistics Analyse(const CampaignInfo& info, const AnalysisOptions& analysis, const SummaryTable& table);

// Writes OUT/summary.h5 and OUT/summary.csv (through temporary names).
void WriteSummary(const ReduceResult& result);

// One screen for the terminal.
std::string TerminalSummary(const ReduceResult& result);

}  // namespace rotorsweep::reduce
