// Reading a campaign directory into the summary table (parallel over runs with oneTBB).
#include "reduce/reduce.h"

#include <fmt/core.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <thread>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "campaigns/layout/atomic_file.h"
#include "campaigns/layout/campaign_hash.h"
#include "campaigns/layout/layout.h"
#include "core/config/units.h"
#include "core/output/run_file.h"
#include "reduce/analysis_check.h"
#include "reduce/display.h"
#include "reduce/tail_bounds.h"

#include <sys/wait.h>
#include <unistd.h>

namespace rotorsweep::reduce {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

struct RawRun {
  std::map<std::string, double> numbers;
  std::map<std::string, std::string> units;
  std::map<std::string, std::string> texts;
  std::map<std::string, output::InputValue> inputs;
  double trade_cell = NAN;
  std::vector<double> time, p_WB, rpy;  // kept only while computing clearance
};

double ParseNumber(const std::string& s) {
  if (s.empty()) return NAN;
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    return used == s.size() ? v : NAN;
  } catch (const std::exception&) {
    return NAN;
  }
}

CampaignInfo LoadCampaign(const fs::path& dir, std::vector<std::string>& warnings) {
  CampaignInfo info;
  info.dir = dir;
  if (!fs::is_directory(dir))
    throw NotACampaignError(fmt::format("{} is not a campaign directory: not a directory", dir.string()));
  const campaigns::CampaignPaths paths{dir};
  const fs::path cj = paths.CampaignFile();
  if (!fs::is_regular_file(cj))
    throw NotACampaignError(fmt::format(
        "{} is not a campaign directory: it has no campaign.json (made by `rotorsweep run`)", dir.string()));
  campaigns::CampaignFileRead read = campaigns::ReadCampaignFile(cj);
  using Status = campaigns::CampaignFileRead::Status;
  if (read.status == Status::kUnreadable) throw NotACampaignError(read.error);
  if (read.status == Status::kNotJson)
    throw NotACampaignError(fmt::format("{}: not valid JSON ({})", cj.string(), read.error));
  if (read.status != Status::kOk || !read.file.campaign.is_object())
    throw NotACampaignError(fmt::format("{}: not a campaign file (needs \"hash\" and \"campaign\")", cj.string()));
  // Reduce only what the campaign froze: the stored hash must still be a hash of the run-defining
  // part (an edited campaign is refused, as status and resume refuse it).
  if (const std::string problem = campaigns::CampaignHashProblem(read.file.hash, read.file.campaign, cj.string());
      !problem.empty())
    throw std::invalid_argument(problem);
  info.hash = std::move(read.file.hash);
  info.tool_version = std::move(read.file.tool_version);
  info.git_revision = std::move(read.file.git_revision);
  info.created = std::move(read.file.created);
  info.campaign = std::move(read.file.campaign);
  info.description = info.campaign.value("description", "");
  const fs::path pj = paths.PlanJson();
  if (fs::is_regular_file(pj)) {
    try {
      std::ifstream in(pj);
      info.plan = Json::parse(in);
      info.cells = std::max(1, info.plan.value("cells", 1));
    } catch (const std::exception& e) {
      warnings.push_back(fmt::format("{}: unreadable ({}); cells and input units taken from the runs",
                                     pj.string(), e.what()));
      info.plan = nullptr;
    }
  }
  info.has_plan_csv = fs::is_regular_file(paths.PlanCsv());
  info.has_journal = fs::is_regular_file(paths.Journal());
  return info;
}

// The journal's last event of each run; a warning for unreadable lines.
std::map<std::int64_t, campaigns::RunJournalState> ReadJournal(const fs::path& file, std::vector<std::string>& warnings) {
  const campaigns::JournalLines lines = campaigns::ReadJournalLines(file);
  if (lines.unreadable > 0)
    warnings.push_back(fmt::format("{}: {} unreadable line(s) skipped (a campaign still writing its "
                                   "journal can leave a partial last line)", file.string(), lines.unreadable));
  return campaigns::LastEventOfEachRun(lines.events);
}

void ReadTrajectory(const output::RunFileReader& r, RawRun& raw) {
  const auto names = r.SignalNames();
  auto has = [&](const char* n) { return std::find(names.begin(), names.end(), n) != names.end(); };
  if (!has("body.p_WB")) return;
  const auto p = r.ReadTimeSeries("body.p_WB");
  if (p.size != 3 || p.rows == 0) return;
  raw.time = r.ReadTime();
  raw.p_WB = p.values;
  if (has("body.rpy")) {
    const auto a = r.ReadTimeSeries("body.rpy");
    if (a.size == 3 && a.rows == p.rows) raw.rpy = a.values;
  }
  if (raw.rpy.empty()) raw.rpy.assign(raw.p_WB.size(), 0.0);
  if (raw.time.size() != static_cast<std::size_t>(p.rows)) raw.time.clear(), raw.p_WB.clear(), raw.rpy.clear();
}

// Through the campaign's atomic writer (a unique O_EXCL|O_NOFOLLOW temporary: a link planted in
// the report folder is never written through), without the fsyncs: the tracks are derived output
// that `report` writes again.
void WriteTrajectoryCsv(const fs::path& file, const RawRun& raw) {
  std::string text = "time_s,north_m,east_m,down_m,roll_rad,pitch_rad,yaw_rad\n";
  for (std::size_t k = 0; k < raw.time.size(); ++k)
    text += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", raw.time[k], raw.p_WB[3 * k],
                        raw.p_WB[3 * k + 1], raw.p_WB[3 * k + 2], raw.rpy[3 * k], raw.rpy[3 * k + 1],
                        raw.rpy[3 * k + 2]);
  campaigns::AtomicFile out(file);
  out.Write(text);
  out.Commit(campaigns::AtomicFile::Sync::kAtomicOnly);
}

Json Vec3(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }
Eigen::Vector3d Vec3(const Json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

// A run's reading result as JSON (for the worker processes; NaN and infinities survive CBOR).
Json RunToJson(const RunRow& row, const RawRun& raw, const ClearanceResult& c, const Track& t) {
  Json inputs = Json::object();
  for (const auto& [k, v] : raw.inputs) inputs[k] = {v.value, v.unit, v.pointer};
  return {{"id", row.run_id}, {"cell", row.cell}, {"state", static_cast<int>(row.state)}, {"outcome", row.outcome}, {"reason", row.reason},
          {"failure", row.failure}, {"note", row.note}, {"traj", row.has_trajectory},
          {"numbers", raw.numbers}, {"units", raw.units}, {"texts", raw.texts}, {"inputs", inputs},
          {"trade_cell", raw.trade_cell},
          {"clear", {c.min_distance, c.time, c.envelope_part, c.obstacle, Vec3(c.witness_envelope_W),
                     Vec3(c.witness_obstacle_W), c.refined_intervals, c.evaluations, c.contact}},
          {"track", {t.run_id, t.time, t.north, t.east, t.height}}};
}

void RunFromJson(const Json& j, RunRow& row, RawRun& raw, ClearanceResult& c, Track& t) {
  row.run_id = j["id"].get<std::int64_t>();
  row.cell = j["cell"].get<std::int64_t>();
  row.state = static_cast<RunState>(j["state"].get<int>());
  row.outcome = j["outcome"].get<std::string>();
  row.reason = j["reason"].get<std::string>();
  row.failure = j["failure"].get<std::string>();
  row.note = j["note"].get<std::string>();
  row.has_trajectory = j["traj"].get<bool>();
  raw.numbers = j["numbers"].get<std::map<std::string, double>>();
  raw.units = j["units"].get<std::map<std::string, std::string>>();
  raw.texts = j["texts"].get<std::map<std::string, std::string>>();
  for (const auto& [k, v] : j["inputs"].items())
    raw.inputs[k] = {k, v[0].get<double>(), v[1].get<std::string>(), v[2].get<std::string>()};
  raw.trade_cell = j["trade_cell"].get<double>();
  const Json& q = j["clear"];
  c.min_distance = q[0].get<double>();
  c.time = q[1].get<double>();
  c.envelope_part = q[2].get<int>();
  c.obstacle = q[3].get<int>();
  c.witness_envelope_W = Vec3(q[4]);
  c.witness_obstacle_W = Vec3(q[5]);
  c.refined_intervals = q[6].get<int>();
  c.evaluations = q[7].get<long>();
  c.contact = q[8].get<bool>();
  const Json& k = j["track"];
  t.run_id = k[0].get<std::int64_t>();
  t.time = k[1].get<std::vector<double>>();
  t.north = k[2].get<std::vector<double>>();
  t.east = k[3].get<std::vector<double>>();
  t.height = k[4].get<std::vector<double>>();
}

bool WriteAll(int fd, const std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

// Runs process(i) for i in [0, n) in `workers` forked processes (contiguous blocks); each sends
// to_json(i) back, the parent applies from_json(i, j). Throws std::runtime_error if a worker fails.
template <typename Process, typename ToJson, typename FromJson>
void ForkedFor(std::size_t n, int workers, Process&& process, ToJson&& to_json, FromJson&& from_json) {
  std::fflush(stdout);
  std::fflush(stderr);
  std::vector<pid_t> pids;
  std::vector<int> fds;
  std::vector<std::pair<std::size_t, std::size_t>> blocks;
  for (int k = 0; k < workers; ++k) {
    const std::size_t b = n * k / workers, e = n * (k + 1) / workers;
    if (b == e) continue;
    int fd[2];
    if (::pipe(fd) != 0) throw std::runtime_error(std::string("reduce: pipe failed: ") + std::strerror(errno));
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error(std::string("reduce: fork failed: ") + std::strerror(errno));
    if (pid == 0) {
      ::close(fd[0]);
      for (int other : fds) ::close(other);
      Json out = Json::array();
      int rc = 0;
      try {
        for (std::size_t i = b; i < e; ++i) {
          process(i);
          out.push_back(to_json(i));
        }
      } catch (const std::exception& ex) {
        out = Json{{"error", ex.what()}};
        rc = 1;
      }
      const std::vector<std::uint8_t> bytes = Json::to_cbor(out);
      const bool ok = WriteAll(fd[1], bytes.data(), bytes.size());
      ::close(fd[1]);
      ::_exit(ok ? rc : 2);
    }
    ::close(fd[1]);
    pids.push_back(pid);
    fds.push_back(fd[0]);
    blocks.emplace_back(b, e);
  }
  std::string error;
  for (std::size_t k = 0; k < pids.size(); ++k) {
    std::vector<std::uint8_t> bytes;
    std::uint8_t buf[1 << 16];
    for (;;) {
      const ssize_t r = ::read(fds[k], buf, sizeof buf);
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) break;
      bytes.insert(bytes.end(), buf, buf + r);
    }
    ::close(fds[k]);
    int status = 0;
    ::waitpid(pids[k], &status, 0);
    try {
      const Json out = Json::from_cbor(bytes);
      if (out.is_object()) {
        error = out.value("error", "worker failed");
      } else if (out.size() != blocks[k].second - blocks[k].first) {
        error = "a reader process ended early";
      } else {
        for (std::size_t i = blocks[k].first; i < blocks[k].second; ++i) from_json(i, out[i - blocks[k].first]);
      }
    } catch (const std::exception& ex) {
      error = fmt::format("a reader process returned unreadable data ({}; exit status {})", ex.what(), status);
    }
  }
  if (!error.empty()) throw std::runtime_error("reduce: " + error);
}

// Whether some row of the table is a done run (the first `n` rows).
bool AnyDone(const SummaryTable& table, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (table.rows[i].state == RunState::kDone) return true;
  return false;
}

}  // namespace

const char* ToString(RunState s) {
  switch (s) {
    case RunState::kDone: return "done";
    case RunState::kFailed: return "failed";
    case RunState::kMissing: return "missing";
    case RunState::kCorrupt: return "corrupt";
    case RunState::kForeign: return "foreign";
  }
  return "?";
}

int SummaryTable::MetricIndex(const std::string& name) const {
  for (std::size_t i = 0; i < metrics.size(); ++i)
    if (metrics[i].name == name) return static_cast<int>(i);
  return -1;
}

int SummaryTable::DerivedIndex(const std::string& name) const {
  for (std::size_t i = 0; i < derived.size(); ++i)
    if (derived[i].name == name) return static_cast<int>(i);
  return -1;
}

ReduceResult Reduce(const fs::path& dir, const ReduceOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  ReduceResult res;
  const campaigns::CampaignPaths paths{dir};
  res.info = LoadCampaign(dir, res.warnings);
  const Json analysis_json =
      res.info.campaign.contains("analysis") ? res.info.campaign["analysis"] : Json::object();
  // The analysis as `run` checks it (the stored one may have been edited since): file, pointer, rule.
  const std::string campaign_file = paths.CampaignFile().string();
  if (auto errors = CheckAnalysis(analysis_json, nullptr, dir, campaign_file); !errors.empty())
    throw config::ConfigErrors(std::move(errors));
  res.analysis = AnalysisOptions::FromJson(analysis_json, dir);
  const AnalysisOptions& an = res.analysis;

  // Planned runs: plan.csv, else the run files present.
  SummaryTable& table = res.table;
  std::vector<std::int64_t> ids, cells;
  std::vector<std::vector<double>> plan_inputs;
  if (res.info.has_plan_csv) {
    std::ifstream in(paths.PlanCsv());
    std::string line;
    std::getline(in, line);
    const auto header = campaigns::SplitCsvLine(line);
    if (header.size() < 3 || header[0] != "run_id" || header[1] != "cell")
      throw NotACampaignError(fmt::format("{}: header must start with run_id,cell,seed",
                                          paths.PlanCsv().string()));
    // "name [unit]": the value in the unit the campaign wrote (plan.csv is for people too); SI value
    // = value × the unit's SI value, bit for bit as written (config::FormatExactInUnit). A plan of
    // an older directory has bare names and SI values.
    std::vector<double> to_si;
    for (std::size_t c = 3; c < header.size(); ++c) {
      std::string name = header[c];
      double scale = 1.0;
      if (const auto open = name.rfind(" ["); open != std::string::npos && name.back() == ']') {
        const std::string unit = name.substr(open + 2, name.size() - open - 3);
        name.resize(open);
        try {
          scale = config::ParseQuantity("1 " + unit).value_si;
        } catch (const std::exception&) {
          throw NotACampaignError(fmt::format("{}: column \"{}\": unit \"{}\" is not a unit", paths.PlanCsv().string(),
                                              header[c], unit));
        }
      }
      table.inputs.push_back({name, "", "", "dispersion", {}});
      to_si.push_back(scale);
    }
    while (std::getline(in, line)) {
      if (line.empty() || line == "\r") continue;
      const auto f = campaigns::SplitCsvLine(line);
      const double id = ParseNumber(f[0]);
      if (!std::isfinite(id)) {
        res.warnings.push_back(fmt::format("plan.csv: row '{}' has no run id; skipped", line.substr(0, 40)));
        continue;
      }
      ids.push_back(static_cast<std::int64_t>(id));
      cells.push_back(f.size() > 1 && std::isfinite(ParseNumber(f[1])) ? static_cast<std::int64_t>(ParseNumber(f[1])) : 0);
      std::vector<double> v(table.inputs.size(), NAN);
      for (std::size_t c = 3; c < f.size() && c - 3 < v.size(); ++c) v[c - 3] = ParseNumber(f[c]) * to_si[c - 3];
      plan_inputs.push_back(std::move(v));
    }
  } else {
    res.warnings.push_back("no plan.csv: the planned runs are taken to be the run files present");
    if (fs::is_directory(paths.RunsDir()))
      for (const auto& e : fs::directory_iterator(paths.RunsDir())) {
        const auto name = e.path().filename().string();
        if (e.path().extension() != ".h5" || output::IsTemporaryRunFile(e.path())) continue;
        const double id = ParseNumber(name.substr(0, name.size() - 3));
        if (std::isfinite(id)) ids.push_back(static_cast<std::int64_t>(id));
      }
    std::sort(ids.begin(), ids.end());
    cells.assign(ids.size(), 0);
    plan_inputs.assign(ids.size(), {});
  }
  // Input metadata from plan.json.
  if (res.info.plan.is_object() && res.info.plan.contains("inputs"))
    for (const auto& in : res.info.plan["inputs"])
      for (auto& c : table.inputs)
        if (c.name == in.value("name", "")) {
          c.unit = in.value("unit", "");
          c.pointer = in.value("pointer", "");
          c.kind = in.value("kind", "dispersion");
        }

  const auto journal = res.info.has_journal ? ReadJournal(paths.Journal(), res.warnings)
                                            : std::map<std::int64_t, campaigns::RunJournalState>{};
  if (!options.trajectory_dir.empty()) fs::create_directories(options.trajectory_dir);

  // Which runs keep a downsampled track for the report.
  const std::size_t n = ids.size();
  std::vector<char> want_track(n, 0);
  if (options.keep_tracks && n > 0) {
    const std::size_t m = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(options.max_tracks, 0)));
    for (std::size_t i = 0; i < m; ++i) want_track[i * n / m] = 1;
  }
  const bool need_trajectory = an.clearance.has_value() || options.keep_tracks || !options.trajectory_dir.empty();

  table.rows.resize(n);
  std::vector<RawRun> raws(n);
  std::vector<Track> tracks(n);
  std::vector<ClearanceResult> clear(n);
  std::optional<tbb::global_control> limit;
  if (options.threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, options.threads);

  auto process = [&](std::size_t i) {
    {
      RunRow& row = table.rows[i];
      RawRun& raw = raws[i];
      row.run_id = ids[i];
      row.cell = cells[i];
      const fs::path file = paths.Run(ids[i]);
      std::error_code ec;
      if (fs::exists(file, ec)) {
        try {
          output::RunFileReader r(file);
          const std::string hash = r.CampaignHash();
          if (hash != res.info.hash) {
            row.state = RunState::kForeign;
            row.note = fmt::format("{}: from another campaign (campaign_hash {}…, expected {}…)", file.string(),
                                   hash.substr(0, 12), res.info.hash.substr(0, 12));
          } else {
            const auto attrs = r.ReadAttributes();
            row.state = RunState::kDone;
            row.outcome = attrs.status;
            row.reason = attrs.reason;
            if (auto it = attrs.extra_doubles.find("trade_cell"); it != attrs.extra_doubles.end())
              raw.trade_cell = it->second;
            raw.inputs = r.ReadInputs();
            for (const auto& [name, m] : r.ReadSummary()) {
              if (const double* d = std::get_if<double>(&m.value)) raw.numbers[name] = *d;
              else if (const auto* k = std::get_if<std::int64_t>(&m.value)) raw.numbers[name] = static_cast<double>(*k);
              else raw.texts[name] = std::get<std::string>(m.value);
              raw.units[name] = m.unit;
            }
            if (need_trajectory) ReadTrajectory(r, raw);
          }
        } catch (const output::RunFileError& e) {
          row.state = RunState::kCorrupt;
          row.note = e.what();
        } catch (const std::exception& e) {
          row.state = RunState::kCorrupt;
          row.note = fmt::format("{}: {}", file.string(), e.what());
        }
      }
      auto jt = journal.find(ids[i]);
      if (jt != journal.end() && jt->second.event == "failed") {
        row.failure = jt->second.failure;
        if (row.state == RunState::kMissing) {
          row.state = RunState::kFailed;
          row.outcome = jt->second.status.empty() ? jt->second.failure : jt->second.status;
          if (row.outcome.empty()) row.outcome = "failed";
          row.reason = jt->second.reason;
        }
      } else if (row.state == RunState::kMissing && jt != journal.end()) {
        row.note = jt->second.event == "started" ? "running" : jt->second.event;
      }
      // Trajectory-derived results, then drop the samples.
      if (!raw.time.empty()) {
        row.has_trajectory = true;
        if (an.clearance)
          clear[i] = SweepClearance(*an.clearance, raw.time.data(), raw.p_WB.data(), raw.rpy.data(), raw.time.size());
        if (want_track[i]) {
          Track& t = tracks[i];
          t.run_id = ids[i];
          const std::size_t N = raw.time.size();
          const std::size_t stride = std::max<std::size_t>(1, (N + options.track_points - 1) / options.track_points);
          for (std::size_t k = 0; k < N; k += stride) {
            t.time.push_back(raw.time[k]);
            t.north.push_back(raw.p_WB[3 * k]);
            t.east.push_back(raw.p_WB[3 * k + 1]);
            t.height.push_back(-raw.p_WB[3 * k + 2]);
          }
          if ((N - 1) % stride != 0) {
            t.time.push_back(raw.time[N - 1]);
            t.north.push_back(raw.p_WB[3 * (N - 1)]);
            t.east.push_back(raw.p_WB[3 * (N - 1) + 1]);
            t.height.push_back(-raw.p_WB[3 * (N - 1) + 2]);
          }
        }
        if (!options.trajectory_dir.empty())
          WriteTrajectoryCsv(options.trajectory_dir / fmt::format("{:06d}.csv", ids[i]), raw);
        std::vector<double>().swap(raw.time);
        std::vector<double>().swap(raw.p_WB);
        std::vector<double>().swap(raw.rpy);
      }
    }
  };
  int processes = options.processes;
  if (processes == 0) processes = n >= 400 ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency())) : 1;
  if (options.threads > 0) processes = std::min(processes, options.threads);
  if (processes > 1 && n > 1) {
    // HDF5 (Debian's thread-safe build) serialises every call on one global lock, so threads cannot
    // read run files in parallel; worker processes can. Each reads a contiguous block of runs and
    // sends its rows back as CBOR through a pipe.
    ForkedFor(n, processes, process,
              [&](std::size_t i) { return RunToJson(table.rows[i], raws[i], clear[i], tracks[i]); },
              [&](std::size_t i, const Json& j) { RunFromJson(j, table.rows[i], raws[i], clear[i], tracks[i]); });
  } else {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4), [&](const tbb::blocked_range<std::size_t>& range) {
      for (std::size_t i = range.begin(); i != range.end(); ++i) process(i);
    });
  }
  const auto t1 = std::chrono::steady_clock::now();

  // Columns: union of the names the runs carry, in name order.
  std::map<std::string, std::string> metric_units;
  std::set<std::string> text_names;
  std::map<std::string, output::InputValue> file_inputs;
  for (const auto& raw : raws) {
    for (const auto& [k, v] : raw.numbers) metric_units.emplace(k, raw.units.at(k));
    for (const auto& [k, v] : raw.texts) text_names.insert(k);
    for (const auto& [k, v] : raw.inputs) file_inputs.emplace(k, v);
  }
  for (const auto& [name, unit] : metric_units) table.metrics.push_back({name, unit, "", "metric", {}});
  for (const auto& name : text_names) table.texts.push_back({name, "", "", "text", {}});
  for (const auto& [name, v] : file_inputs) {
    auto it = std::find_if(table.inputs.begin(), table.inputs.end(), [&](const Column& c) { return c.name == name; });
    if (it == table.inputs.end()) {
      table.inputs.push_back({name, v.unit, v.pointer, "dispersion", {}});
    } else {
      if (it->unit.empty()) it->unit = v.unit;
      if (it->pointer.empty()) it->pointer = v.pointer;
    }
  }
  // The derived columns, from the one table of derived metrics (the booleans are no columns); the
  // code below fills them by index in this order.
  for (const DerivedMetric& d : DerivedMetrics())
    if (!d.boolean) table.derived.push_back({d.name, d.unit, "", "derived", {}});
  // Requirements against the metrics the runs carry, with the units the runs wrote.
  if (AnyDone(table, n)) {
    SummaryMetricUnits units;
    for (const Column& c : table.metrics) units.emplace(c.name, c.unit);
    if (auto errors = CheckAnalysis(analysis_json, &units, dir, campaign_file); !errors.empty())
      throw config::ConfigErrors(std::move(errors));
  }

  for (std::size_t i = 0; i < n; ++i) {
    RunRow& row = table.rows[i];
    const RawRun& raw = raws[i];
    // A run's inputs are the values that reached its model, as its own file records them
    // (/inputs); plan.csv only stands in for runs without a file (failed, missing, skipped).
    if (row.state == RunState::kDone) {
      row.inputs.assign(table.inputs.size(), NAN);
      for (std::size_t c = 0; c < table.inputs.size(); ++c)
        if (auto it = raw.inputs.find(table.inputs[c].name); it != raw.inputs.end()) row.inputs[c] = it->second.value;
    } else {
      row.inputs = plan_inputs[i];
      row.inputs.resize(table.inputs.size(), NAN);
    }
    if (!res.info.has_plan_csv && std::isfinite(raw.trade_cell)) row.cell = static_cast<std::int64_t>(raw.trade_cell);
    row.metrics.assign(table.metrics.size(), NAN);
    for (std::size_t c = 0; c < table.metrics.size(); ++c)
      if (auto it = raw.numbers.find(table.metrics[c].name); it != raw.numbers.end()) row.metrics[c] = it->second;
    row.texts.assign(table.texts.size(), "");
    for (std::size_t c = 0; c < table.texts.size(); ++c)
      if (auto it = raw.texts.find(table.texts[c].name); it != raw.texts.end()) row.texts[c] = it->second;
    row.derived.assign(table.derived.size(), NAN);
    if (row.state == RunState::kDone) {
      auto num = [&](const char* k) {
        auto it = raw.numbers.find(k);
        return it == raw.numbers.end() ? NAN : it->second;
      };
      const double N = num("landing_north"), E = num("landing_east");
      row.landed = row.outcome == "landed" && std::isfinite(N) && std::isfinite(E);
      if (row.landed) {
        Eigen::Vector2d target = an.target_NE ? *an.target_NE : Eigen::Vector2d(num("target_north"), num("target_east"));
        if (!target.allFinite()) target.setZero();
        row.derived[0] = N - target.x();
        row.derived[1] = E - target.y();
        if (an.airfield) row.derived[2] = an.airfield->SignedDistance({N, E}) - an.footprint_radius;
      }
      if (an.clearance && row.has_trajectory) {
        row.derived[3] = clear[i].min_distance;
        row.derived[4] = clear[i].time;
      }
    }
    switch (row.state) {
      case RunState::kDone: ++res.done; break;
      case RunState::kFailed: ++res.failed; break;
      case RunState::kMissing: ++res.missing; break;
      case RunState::kCorrupt:
        ++res.corrupt;
        res.warnings.push_back(fmt::format("run {} skipped: {}", row.run_id, row.note));
        break;
      case RunState::kForeign:
        ++res.foreign;
        res.warnings.push_back(fmt::format("run {} skipped: {}", row.run_id, row.note));
        break;
    }
  }
  res.planned = static_cast<int>(n);
  for (auto& t : tracks)
    if (t.run_id >= 0) res.tracks.push_back(std::move(t));

  res.stats = Analyse(res.info, an, table);
  res.requirement_failed = res.stats.requirement_failed;
  // Clearance witnesses (per run, beyond the table columns).
  if (an.clearance) {
    auto& per_run = res.stats.clearance_runs.emplace();
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(table.rows[i].derived[3])) continue;
      const auto& c = clear[i];
      const auto& m = *an.clearance;
      per_run.push_back({.run = table.rows[i].run_id,
                         .min_distance = c.min_distance,
                         .time = c.time,
                         .envelope_part = m.envelope_B[c.envelope_part].name,
                         .obstacle = m.obstacles_W[c.obstacle].name,
                         .witness_envelope_W = c.witness_envelope_W,
                         .witness_obstacle_W = c.witness_obstacle_W,
                         .refined_intervals = c.refined_intervals,
                         .evaluations = c.evaluations});
    }
  }
  if (options.keep_tracks) res.terrain = TerrainUnderlays(res, res.warnings);
  res.stats.provenance.warnings = res.warnings;
  AddLowTails(res);
  DescribeForPeople(res);
  const auto t2 = std::chrono::steady_clock::now();
  res.read_seconds = std::chrono::duration<double>(t1 - t0).count();
  res.analysis_seconds = std::chrono::duration<double>(t2 - t1).count();
  return res;
}

}  // namespace rotorsweep::reduce
