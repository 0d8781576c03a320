// The campaign directory: frozen campaign, plan files, journal, scan of finished runs, status.
#include "campaigns/store.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/core.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <fstream>
#include <functional>

#include "campaigns/layout/atomic_file.h"
#include "campaigns/print_stderr.h"
#include "campaigns/layout/sha256.h"
#include "core/config/error.h"
#include "core/output/run_file.h"
#include "core/version.h"

namespace rotorsweep::campaigns {
namespace fs = std::filesystem;
namespace {

std::string IsoUtcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

// The layout library's atomic writer and no-follow reader, their failures as StoreError: an I/O
// failure while writing, the user's to fix (bad_input) while reading.
void WriteStoreFile(const fs::path& path, const std::string& text) {
  try {
    campaigns::WriteFileAtomically(path, text);
  } catch (const LayoutError& e) {
    throw StoreError(e.what(), false);
  }
}

void WriteStoreFileWith(const fs::path& path, const std::function<void(const std::string&)>& write) {
  try {
    campaigns::WriteFileAtomicallyWith(path, write);
  } catch (const LayoutError& e) {
    throw StoreError(e.what(), false);
  }
}

std::string ReadStoreText(const fs::path& path) {
  try {
    return campaigns::ReadTextNoFollow(path);
  } catch (const LayoutError& e) {
    throw StoreError(e.what(), true);
  }
}

// The campaign's own names: what each must be when present.
struct OwnName {
  const char* name;
  bool directory;
};
constexpr OwnName kOwnNames[] = {
    {kCampaignFileName, false}, {kPlanCsvName, false},   {kPlanJsonName, false}, {kJournalName, false},
    {kLockName, false},         {kSummaryH5Name, false}, {kSummaryCsvName, false},
    {kRunsDirName, true},       {kLogsDirName, true},    {kReportDirName, true}, {kSlurmDirName, true},
};

// Whether `name` is something an earlier claim or `sample --out` leaves in a directory that holds
// no campaign yet (a temporary of a claim that died is one of ours too).
bool LeftByAClaim(const fs::path& dir, const std::string& name) {
  std::error_code ec;
  for (const char* own : {"plan.csv", "plan.json", ".lock", ".lock.owner"})
    if (name == own) return true;
  for (const char* prefix : {"campaign.json.tmp.", "plan.csv.tmp.", "plan.json.tmp.", ".rotorsweep-probe-",
                             ".lock.owner.stale."}) {
    if (name.rfind(prefix, 0) != 0) continue;
    const fs::file_status st = fs::symlink_status(dir / name, ec);
    return !fs::exists(st) || fs::is_regular_file(st);  // gone already: another claim's temporary
  }
  if (name == "runs" || name == "logs") return fs::is_empty(dir / name, ec) && !ec;
  return false;
}

// Opens OUT/.lock without following a link; -1 (errno set) when it cannot. A .lock that is not a
// regular file with one link (a hard link to another file, a FIFO) is refused with EPERM.
int OpenLockFile(const fs::path& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK, 0644);
  if (fd < 0) return -1;
  struct stat st{};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || st.st_nlink != 1) {
    ::close(fd);
    errno = EPERM;
    return -1;
  }
  return fd;
}

// The pid the holder wrote into .lock ("" if none yet).
std::string PidIn(int fd) {
  char buffer[32] = {};
  const ssize_t n = ::pread(fd, buffer, sizeof buffer - 1, 0);
  std::string pid = n > 0 ? std::string(buffer, static_cast<std::size_t>(n)) : std::string();
  pid.erase(std::remove_if(pid.begin(), pid.end(), [](char c) { return c < '0' || c > '9'; }),
            pid.end());
  return pid;
}

std::string LockHolder(const fs::path& dir) {
  const int fd = OpenLockFile(dir / ".lock", O_RDONLY);
  if (fd < 0) return "";
  const std::string pid = PidIn(fd);
  ::close(fd);
  return pid;
}

StoreError HeldError(const fs::path& dir, const std::string& pid) {
  return StoreError(fmt::format("{}: another rotorsweep process{} holds this directory (it is "
                                "running a campaign there); wait for it to end and `rotorsweep "
                                "resume {}`, or choose another --out",
                                dir.string(), pid.empty() ? "" : " (pid " + pid + ")",
                                dir.string()), true);
}

// Creates `dir/sub` if it is missing (a real directory: CheckOwnNames refused a link before).
void EnsureSubdirectory(const fs::path& dir, const char* sub) {
  const fs::path p = dir / sub;
  if (::mkdir(p.c_str(), 0755) != 0 && errno != EEXIST) {
    throw StoreError(fmt::format("cannot create {}: {}", p.string(), std::strerror(errno)), true);
  }
  struct stat st{};
  if (::lstat(p.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    throw StoreError(fmt::format("{}: is not a directory (a symbolic link or a file); rotorsweep "
                                 "does not follow links in a campaign directory", p.string()), true);
  }
}

// Creates `dir` (and its parents); an existing directory is fine.
void CreateDirectory(const fs::path& dir) {
  std::error_code ec;
  const fs::path parent = fs::absolute(dir).lexically_normal().parent_path();
  fs::create_directories(parent, ec);
  if (ec) throw StoreError(fmt::format("cannot create {}: {}", parent.string(), ec.message()), true);
  if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
    throw StoreError(fmt::format("cannot create {}: {}", dir.string(), std::strerror(errno)), true);
  }
  if (!fs::is_directory(dir, ec)) {
    throw StoreError(fmt::format("{}: exists and is not a directory; choose another --out",
                                 dir.string()), true);
  }
}

// Whether a file can be created in `dir` (as root, permission bits are not enough: a read-only
// mount or an immutable folder refuses). Returns "" or the reason.
std::string WritableReason(const fs::path& dir) {
  std::string name = (dir / ".rotorsweep-probe-XXXXXX").string();
  const int fd = ::mkstemp(name.data());
  if (fd < 0) return std::strerror(errno);
  ::close(fd);
  ::unlink(name.c_str());
  return "";
}


}  // namespace

double UnixNow() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

double MonotonicSeconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

void CheckOwnNames(const fs::path& dir) {
  for (const OwnName& own : kOwnNames) {
    const fs::path p = dir / own.name;
    struct stat st{};
    if (::lstat(p.c_str(), &st) != 0) continue;  // absent
    if (S_ISLNK(st.st_mode)) {
      throw StoreError(fmt::format("{}: is a symbolic link; rotorsweep does not follow links in a "
                                   "campaign directory (remove it, or choose another --out)",
                                   p.string()), true);
    }
    const bool ok = own.directory ? S_ISDIR(st.st_mode) : S_ISREG(st.st_mode) && st.st_nlink == 1;
    if (!ok) {
      throw StoreError(fmt::format("{}: is not {} (remove it, or choose another --out)", p.string(),
                                   own.directory ? "a directory" : "a regular file with one link"),
                       true);
    }
  }
}

namespace {

// CheckDirectory; `holding_lock`: this process holds the directory's lock (the check under it).
// `loaded_campaign`: the campaign being claimed (a directory of the same campaign with a legacy hash
// continues it), or null.
bool CheckDirectoryImpl(const fs::path& dir, const std::string& hash, bool holding_lock,
                        const nlohmann::json* loaded_campaign = nullptr) {
  std::error_code ec;
  const fs::file_status dir_status = fs::status(dir, ec);
  if (!fs::exists(dir_status)) {
    if (fs::is_symlink(fs::symlink_status(dir, ec))) {
      throw StoreError(fmt::format("{}: is a dangling symbolic link; choose another --out",
                                   dir.string()), true);
    }
    // The nearest existing ancestor must let us create the folder.
    fs::path parent = fs::absolute(dir).parent_path();
    while (!parent.empty() && !fs::exists(parent, ec)) parent = parent.parent_path();
    const std::string why = WritableReason(parent);
    if (!why.empty()) {
      throw StoreError(fmt::format("{}: cannot create the campaign directory: {} is not writable "
                                   "({}); choose another --out", dir.string(), parent.string(), why),
                       true);
    }
    return false;
  }
  if (!fs::is_directory(dir_status)) {
    throw StoreError(fmt::format("{}: exists and is not a directory; choose another --out",
                                 dir.string()), true);
  }
  CheckOwnNames(dir);
  const fs::path frozen = dir / "campaign.json";
  bool same = false;
  if (fs::exists(fs::symlink_status(frozen, ec))) {
    const nlohmann::json doc = nlohmann::json::parse(ReadStoreText(frozen), nullptr, false);
    const std::string other = doc.is_object() && doc.contains("hash") && doc["hash"].is_string()
                                  ? doc["hash"].get<std::string>() : std::string("unreadable");
    const bool same_legacy = loaded_campaign != nullptr && other == LegacyCampaignHash(*loaded_campaign);
    if (other != hash && !same_legacy) {
      const nlohmann::json* stored = doc.is_object() && doc.contains("campaign") ? &doc["campaign"] : nullptr;
      if (loaded_campaign != nullptr && stored != nullptr &&
          IdentifyCampaignHash(other, *stored) == HashKind::kLegacy && CampaignHash(*stored) == hash) {
        throw StoreError(
            fmt::format("{} holds this campaign's runs with another analysis or description, but was made "
                        "before the campaign hash left those out: its run files carry a hash of the whole "
                        "campaign, so a new analysis cannot be recorded there. Reduce it with its own "
                        "analysis, or run the campaign into a new --out",
                        dir.string()),
            true);
      }
      throw StoreError(
          fmt::format("{} holds another campaign (hash {}{}, this one {}); choose a new --out "
                      "directory, or `rotorsweep resume {}` to continue that campaign",
                      dir.string(), other.substr(0, 12),
                      doc.is_object() && doc.contains("created") && doc["created"].is_string()
                          ? ", created " + doc["created"].get<std::string>() : std::string(),
                      hash.substr(0, 12), dir.string()),
          true);
    }
    same = true;
  } else {
    // No campaign: only what `sample --out` or an unfinished claim leaves may be there. Before the
    // lock, what another process is writing right now may look like anything: say it holds it.
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (LeftByAClaim(dir, name)) continue;
      if (!holding_lock && DirectoryLock::Held(dir)) throw HeldError(dir, LockHolder(dir));
      if (name == "runs" || name == "logs") {
        throw StoreError(fmt::format("{} holds {} files but no campaign.json; choose a new --out",
                                     dir.string(), name == "runs" ? "run" : "log"), true);
      }
      throw StoreError(fmt::format("{} is not empty and holds no campaign (found \"{}\"); "
                                   "rotorsweep writes a campaign only into a new or empty "
                                   "directory: choose a new --out",
                                   dir.string(), name), true);
    }
  }
  const std::string why = WritableReason(dir);
  if (!why.empty()) {
    throw StoreError(fmt::format("{}: directory is not writable ({}); choose another --out",
                                 dir.string(), why), true);
  }
  if (same) {
    for (const char* sub : {"runs", "logs"}) {
      if (fs::exists(dir / sub, ec) && !WritableReason(dir / sub).empty()) {
        throw StoreError(fmt::format("{}/{}: not writable ({})", dir.string(), sub,
                                     WritableReason(dir / sub)), true);
      }
    }
  }
  return same;
}

}  // namespace

bool CheckDirectory(const fs::path& dir, const std::string& hash) {
  return CheckDirectoryImpl(dir, hash, false);
}

std::string GenerationChain(const std::string& previous_chain, std::int64_t runs) {
  return Sha256Hex(previous_chain + ":" + std::to_string(runs));
}

namespace {

// campaign.json "generations" (null: never extended), checked: generation numbers 0, 1, ...,
// generation 0 the frozen /sampling/runs with the campaign hash as its chain, run counts growing,
// each chain the hash of the one before and the count. Throws StoreError (bad_input) naming `path`.
std::vector<Generation> ReadGenerations(const nlohmann::json& doc, const std::string& hash,
                                        const nlohmann::json& campaign, const fs::path& path) {
  std::vector<Generation> generations;
  if (doc.is_null()) return generations;
  auto refuse = [&path](const std::string& why) {
    return StoreError(fmt::format("{}: /generations: {}; the campaign's growth record was edited or "
                                  "is damaged (rotorsweep extend writes it)", path.string(), why), true);
  };
  if (!doc.is_array() || doc.size() < 2) throw refuse("expected an array of at least two generations");
  const nlohmann::json::json_pointer runs_pointer("/sampling/runs");
  if (!campaign.contains(runs_pointer) || !campaign.at(runs_pointer).is_number_integer())
    throw refuse("the campaign has no integer /sampling/runs");
  for (std::size_t g = 0; g < doc.size(); ++g) {
    const nlohmann::json& item = doc[g];
    if (!item.is_object() || !item.contains("runs") || !item["runs"].is_number_integer() ||
        !item.contains("chain") || !item["chain"].is_string() || !item.contains("generation") ||
        !item["generation"].is_number_integer() || item["generation"].get<std::int64_t>() != static_cast<std::int64_t>(g))
      throw refuse(fmt::format("item {} is not {{\"generation\": {}, \"runs\": N, \"chain\": \"...\"}}", g, g));
    Generation gen;
    gen.generation = static_cast<int>(g);
    gen.runs = item["runs"].get<std::int64_t>();
    gen.chain = item["chain"].get<std::string>();
    gen.created = item.value("created", "");
    const std::string expected = g == 0 ? hash : GenerationChain(generations.back().chain, gen.runs);
    if (g == 0 && gen.runs != campaign.at(runs_pointer).get<std::int64_t>())
      throw refuse(fmt::format("generation 0 has {} runs, the frozen campaign {}", gen.runs,
                               campaign.at(runs_pointer).get<std::int64_t>()));
    if (g > 0 && gen.runs <= generations.back().runs)
      throw refuse(fmt::format("generation {} has {} runs, not more than generation {}'s {}", g, gen.runs, g - 1,
                               generations.back().runs));
    if (gen.chain != expected)
      throw refuse(fmt::format("generation {}'s chain {} is not {}", g, gen.chain.substr(0, 12), expected.substr(0, 12)));
    generations.push_back(std::move(gen));
  }
  return generations;
}

nlohmann::json GenerationsJson(const std::vector<Generation>& generations) {
  nlohmann::json out = nlohmann::json::array();
  for (const Generation& g : generations)
    out.push_back({{"generation", g.generation}, {"runs", g.runs}, {"created", g.created}, {"chain", g.chain}});
  return out;
}

// campaign.json's text: `campaign` as frozen (generation 0's runs), and the growth record when
// there is one.
std::string CampaignFileText(const FrozenCampaign& f, const nlohmann::json& campaign) {
  nlohmann::json doc = {{"format_version", kCampaignFormatVersion},
                        {"hash", f.hash},
                        {"tool_version", f.tool_version},
                        {"git_revision", f.git_revision},
                        {"created", f.created},
                        {"campaign", campaign}};
  if (!f.generations.empty()) doc["generations"] = GenerationsJson(f.generations);
  return doc.dump(1) + "\n";
}

}  // namespace

namespace {

// plan.csv and plan.json into `dir` (which the caller holds).
void WritePlanFilesLocked(const fs::path& dir, const dispersions::RunPlan& plan) {
  WriteStoreFileWith(dir / "plan.csv", [&plan](const std::string& p) { dispersions::WritePlanCsv(p, plan); });
  WriteStoreFileWith(dir / "plan.json", [&plan](const std::string& p) { dispersions::WritePlanJson(p, plan); });
}

}  // namespace

void WritePlanFiles(const fs::path& dir, const dispersions::RunPlan& plan, const std::string& hash) {
  (void)CheckDirectory(dir, hash);
  CreateDirectory(dir);
  const DirectoryLock lock(dir);
  (void)CheckDirectoryImpl(dir, hash, true);
  WritePlanFilesLocked(dir, plan);
}

ClaimedCampaign ClaimCampaignDirectory(const fs::path& dir, const LoadedCampaign& loaded) {
  // Refused before anything is written; then created and locked; then checked again, because
  // another process may have claimed it between the first check and the lock.
  (void)CheckDirectoryImpl(dir, loaded.hash, false, &loaded.campaign);
  CreateDirectory(dir);
  ClaimedCampaign claimed;
  claimed.lock = std::make_unique<DirectoryLock>(dir);
  claimed.continued = CheckDirectoryImpl(dir, loaded.hash, true, &loaded.campaign);
  EnsureSubdirectory(dir, "runs");
  EnsureSubdirectory(dir, "logs");
  if (!claimed.continued) {
    nlohmann::json doc = {{"format_version", kCampaignFormatVersion},
                          {"hash", loaded.hash},
                          {"tool_version", std::string(Version())},
                          {"git_revision", std::string(GitRevision())},
                          {"created", IsoUtcNow()},
                          {"campaign", loaded.campaign}};
    // The plan first: a directory with campaign.json is a campaign, and it is complete.
    WritePlanFilesLocked(dir, loaded.plan);
    WriteStoreFile(dir / "campaign.json", doc.dump(1) + "\n");
  }
  claimed.frozen = OpenCampaignDirectory(dir);
  if (claimed.continued && ReductionPart(claimed.frozen.campaign) != ReductionPart(loaded.campaign)) {
    // Same runs (same hash, and a legacy directory only continues the identical campaign), another
    // analysis or description: keep every run, record the new reduction part; provenance is kept.
    // loaded.campaign has the same run-defining part (hash), so generation 0's run count.
    WriteStoreFile(dir / "campaign.json", CampaignFileText(claimed.frozen, loaded.campaign));
    claimed.analysis_updated = nlohmann::json{{"event", "analysis_updated"},
                                              {"analysis_hash", AnalysisHash(loaded.campaign)},
                                              {"previous_analysis_hash", AnalysisHash(claimed.frozen.campaign)}};
    claimed.frozen = OpenCampaignDirectory(dir);
  }
  return claimed;
}

std::string ExtensionRefusal(const CampaignSpec& spec, int cells) {
  const dispersions::SamplingSpec& s = spec.plan.sampling;
  const std::string grow =
      "a design that can grow is /sampling/method = \"sobol\" (point i is the same whatever the run "
      "count; balance is best at powers of two), \"monte_carlo\" (each run its own counter-based "
      "streams) or \"latin_hypercube\" (grows by integer factors): run one into a new --out";
  switch (s.method) {
    case dispersions::SamplingMethod::kMonteCarlo:
    case dispersions::SamplingMethod::kSobol:
    case dispersions::SamplingMethod::kLatinHypercube:
      break;
    case dispersions::SamplingMethod::kGrid:
    case dispersions::SamplingMethod::kOneAtATime:
      return "/sampling/method is " + s.method_name + ": a fixed design, its runs are all it has; for a "
             "campaign to grow, " + grow;
  }
  if (!spec.plan.correlations.empty() && spec.plan.correlation_method == dispersions::CorrelationMethod::kImanConover &&
      s.method != dispersions::SamplingMethod::kLatinHypercube)
    return "/correlation_method is iman_conover: it reorders the whole sample to impose the rank "
           "correlations, so a larger " + s.method_name + " sample reorders the first runs too; "
           "/correlation_method = \"gaussian_copula\" correlates each run on its own and can grow (a "
           "latin_hypercube keeps iman_conover: each generation's new runs are reordered on their own)";
  if (cells > 1)
    return fmt::format("the campaign has {} trade cells: run ids are cell × runs per cell + j, so more runs "
                       "per cell would renumber every run after cell 0's; run the larger campaign into a "
                       "new --out", cells);
  return "";
}

std::string ExtensionSizeRefusal(const CampaignSpec& spec, std::int64_t current, std::int64_t runs) {
  if (runs > 100'000'000) return fmt::format("--runs {}: at most 1e8 runs per cell (as /sampling/runs)", runs);
  if (runs <= current)
    return fmt::format("--runs {}: the campaign has {} runs already; give more to extend it", runs, current);
  const dispersions::SamplingSpec& s = spec.plan.sampling;
  if (s.method != dispersions::SamplingMethod::kLatinHypercube) return "";
  if (runs % current != 0)
    return fmt::format("--runs {}: a Latin hypercube of {} runs grows only by an integer factor k >= 2 (each "
                       "of its strata splits into k, and the new runs fill the empty ones; Tong 2006, "
                       "Sallaberry, Helton & Hora 2008): give --runs {}, {}, {}, ... (k × {})",
                       runs, current, 2 * current, 3 * current, 4 * current, current);
  if (!spec.plan.correlations.empty() && spec.plan.correlation_method == dispersions::CorrelationMethod::kImanConover &&
      runs - current < 3)
    return fmt::format("--runs {}: iman_conover reorders each generation's new runs on their own and needs at "
                       "least 3 of them; give --runs {} or more", runs, current * ((current + 2) / current + 1));
  return "";
}

ClaimedCampaign ExtendCampaignDirectory(const fs::path& dir, std::int64_t runs,
                                        std::unique_ptr<DirectoryLock> held) {
  const std::string file = (dir / "campaign.json").string();
  {
    // Refused before the lock is taken or anything is written.
    const FrozenCampaign frozen = OpenCampaignDirectory(dir);
    const PlannedCampaign planned = PlanFrozenCampaign(frozen);
    if (const std::string why = ExtensionRefusal(planned.spec, planned.plan.cells); !why.empty())
      throw StoreError(fmt::format("{}: cannot extend: {}", file, why), true);
    if (const std::string why = ExtensionSizeRefusal(planned.spec, planned.plan.runs_per_cell, runs); !why.empty())
      throw StoreError(why, true);
  }
  ClaimedCampaign claimed;
  if (held) {
    claimed.lock = std::move(held);
    claimed.continued = true;
    claimed.frozen = OpenCampaignDirectory(dir);
    (void)CheckDirectoryImpl(dir, claimed.frozen.hash, true);
    EnsureSubdirectory(dir, "runs");
    EnsureSubdirectory(dir, "logs");
  } else {
    claimed = ReclaimCampaignDirectory(dir);
  }
  FrozenCampaign& frozen = claimed.frozen;
  const PlannedCampaign before = PlanFrozenCampaign(frozen);
  nlohmann::json grown = frozen.campaign;
  grown["sampling"]["runs"] = runs;
  std::vector<std::int64_t> grown_generations = frozen.GenerationRuns();
  if (grown_generations.empty()) grown_generations.push_back(before.plan.runs_per_cell);
  grown_generations.push_back(runs);
  PlannedCampaign after;
  try {
    after = PlanCampaign(grown, file, grown_generations);
  } catch (const config::ConfigErrors& e) {
    // E.g. Iman-Conover on a few new runs whose scores happen to be collinear: a larger factor helps.
    throw StoreError(fmt::format("{}: cannot extend to {} runs: the grown plan cannot be made: {}", file, runs,
                                 e.what()), true);
  }
  // The promise, checked rather than assumed: every run done keeps its inputs bit for bit.
  for (std::size_t i = 0; i < before.plan.rows.size(); ++i) {
    const dispersions::PlanRow& a = before.plan.rows[i];
    const dispersions::PlanRow& b = after.plan.rows[i];
    if (a.run_id != b.run_id || a.cell != b.cell || a.values.size() != b.values.size() ||
        std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(double)) != 0)
      throw StoreError(fmt::format("{}: cannot extend: run {} of the grown plan differs from the run done "
                                   "(this design is not extension-stable); nothing written", file, a.run_id),
                       true);
  }
  std::vector<Generation> generations = frozen.generations;
  if (generations.empty())
    generations.push_back({0, before.plan.runs_per_cell, frozen.created, frozen.hash});
  Generation next;
  next.generation = generations.back().generation + 1;
  next.runs = runs;
  next.created = IsoUtcNow();
  next.chain = GenerationChain(generations.back().chain, runs);
  generations.push_back(next);
  // The plan first, campaign.json last: until campaign.json is renamed the campaign is the old one
  // (whose rows the new plan files begin with); after, the grown one.
  WritePlanFilesLocked(dir, after.plan);
  nlohmann::json stored = frozen.campaign;
  stored["sampling"]["runs"] = generations.front().runs;  // what the hash covers
  frozen.generations = generations;
  WriteStoreFile(dir / "campaign.json", CampaignFileText(frozen, stored));
  claimed.frozen = OpenCampaignDirectory(dir);
  claimed.extended = nlohmann::json{{"event", "campaign_extended"},
                                    {"generation", next.generation},
                                    {"runs_before", before.plan.runs_per_cell},
                                    {"runs", runs},
                                    {"chain", next.chain}};
  return claimed;
}

PlannedCampaign PlanFrozenCampaign(const FrozenCampaign& frozen) {
  return PlanCampaign(frozen.campaign, CampaignPaths{frozen.dir}.CampaignFile().string(), frozen.GenerationRuns());
}

ClaimedCampaign ReclaimCampaignDirectory(const fs::path& dir) {
  (void)OpenCampaignDirectory(dir);  // a directory that holds no campaign gets no .lock
  ClaimedCampaign claimed;
  claimed.lock = std::make_unique<DirectoryLock>(dir);
  claimed.continued = true;
  claimed.frozen = OpenCampaignDirectory(dir);
  (void)CheckDirectoryImpl(dir, claimed.frozen.hash, true);
  EnsureSubdirectory(dir, "runs");
  EnsureSubdirectory(dir, "logs");
  return claimed;
}

FrozenCampaign OpenCampaignDirectory(const fs::path& dir) {
  const fs::path path = CampaignPaths{dir}.CampaignFile();
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(path, ec))) {
    throw StoreError(fmt::format("{}: no campaign.json: not a campaign directory", dir.string()), true);
  }
  CheckOwnNames(dir);
  CampaignFileRead read = ReadCampaignFile(path);
  if (read.status == CampaignFileRead::Status::kUnreadable) throw StoreError(read.error, true);
  if (read.status != CampaignFileRead::Status::kOk) {
    throw StoreError(fmt::format("{}: not a readable frozen campaign", path.string()), true);
  }
  if (read.file.format_version != kCampaignFormatVersion) {
    throw StoreError(fmt::format("{}: format_version {} is not supported (this build reads {})",
                                 path.string(), read.file.format_version,
                                 kCampaignFormatVersion), true);
  }
  if (const std::string problem = CampaignHashProblem(read.file.hash, read.file.campaign, path.string());
      !problem.empty())
    throw StoreError(problem, true);
  FrozenCampaign frozen;
  frozen.dir = dir;
  frozen.legacy_hash = IdentifyCampaignHash(read.file.hash, read.file.campaign) == HashKind::kLegacy;
  frozen.campaign = std::move(read.file.campaign);
  frozen.hash = std::move(read.file.hash);
  frozen.tool_version = std::move(read.file.tool_version);
  frozen.git_revision = std::move(read.file.git_revision);
  frozen.created = std::move(read.file.created);
  frozen.generations = ReadGenerations(read.file.generations, frozen.hash, frozen.campaign, path);
  if (!frozen.generations.empty())
    frozen.campaign["sampling"]["runs"] = frozen.generations.back().runs;
  return frozen;
}

namespace {

// The SHA-256 each run's file had when its last attempt ended (finished or failed with a file).
std::map<std::int64_t, std::string> JournaledChecksums(const fs::path& journal) {
  std::map<std::int64_t, std::string> sums;
  for (const auto& e : ReadJournal(journal)) {
    const std::string event = e.value("event", "");
    if ((event != "finished" && event != "failed") || !e.contains("run") ||
        !e["run"].is_number_integer()) {
      continue;
    }
    const std::int64_t run = e["run"].get<std::int64_t>();
    if (e.contains("sha256") && e["sha256"].is_string()) sums[run] = e["sha256"].get<std::string>();
    else sums.erase(run);
  }
  return sums;
}

}  // namespace

RunScan ScanRuns(const FrozenCampaign& frozen, const std::vector<std::int64_t>& run_ids, bool discard) {
  RunScan scan;
  const std::map<std::int64_t, std::string> sums = JournaledChecksums(frozen.JournalPath());
  const fs::path runs = frozen.dir / "runs";
  std::error_code ec;
  std::map<std::string, std::int64_t> id_of;
  for (std::int64_t id : run_ids) id_of.emplace(RunFileName(id), id);
  for (fs::directory_iterator it(runs, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path p = it->path();
    const std::string name = p.filename().string();
    if (output::IsTemporaryRunFile(p)) {
      if (discard) {
        fs::remove(p, ec);
        ++scan.discarded_temporary;
      }
      continue;
    }
    auto found = id_of.find(name);
    if (found == id_of.end()) continue;
    const output::ProbeResult probe = output::ProbeRunFile(p, frozen.hash);
    if (probe.ok) {
      const auto sum = sums.find(found->second);
      std::string actual;
      if (sum != sums.end()) {
        try {
          actual = Sha256FileHex(p.string());
        } catch (const std::exception&) {
          actual = "unreadable";
        }
      }
      if (sum == sums.end() || actual == sum->second) {
        scan.done.insert(found->second);
        continue;
      }
      scan.changed.insert(found->second);
      scan.discarded_invalid.push_back(
          name + ": changed since it was written (SHA-256 " + actual.substr(0, 12) +
          ", journaled " + sum->second.substr(0, 12) + ")");
      if (discard) fs::remove(p, ec);
    } else {
      scan.discarded_invalid.push_back(name + ": " + probe.reason);
      if (discard) fs::remove(p, ec);
    }
  }
  return scan;
}

std::optional<std::string> CompletedRunStatus(const fs::path& dir, const std::string& hash,
                                              std::int64_t run_id) {
  const fs::path file = CampaignPaths{dir}.Run(run_id);
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(file, ec))) return std::nullopt;
  if (!output::ProbeRunFile(file, hash).ok) return std::nullopt;
  const std::map<std::int64_t, std::string> sums = JournaledChecksums(CampaignPaths{dir}.Journal());
  if (const auto sum = sums.find(run_id); sum != sums.end()) {
    try {
      if (Sha256FileHex(file.string()) != sum->second) return std::nullopt;
    } catch (const std::exception&) {
      return std::nullopt;
    }
  }
  try {
    return output::RunFileReader(file).ReadAttributes().status;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// ---------------------------------------------------------------------------------- journal

Journal::Journal(const fs::path& path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw StoreError(fmt::format("cannot open the journal {}: {}", path.string(),
                                 errno == ELOOP ? "it is a symbolic link, which rotorsweep does "
                                                  "not follow" : std::strerror(errno)),
                     errno == ELOOP);
  }
  struct stat st{};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode) || st.st_nlink != 1) {
    ::close(fd_);
    fd_ = -1;
    throw StoreError(fmt::format("cannot open the journal {}: not a regular file with one link",
                                 path.string()), true);
  }
  last_sync_ = UnixNow();
}

Journal::~Journal() {
  if (fd_ >= 0) {
    ::fsync(fd_);
    ::close(fd_);
  }
}

bool Journal::WriteAll(const std::string& text) {
  // A write cut short (disk full) is taken back, so the journal only ever holds whole lines.
  const off_t before = ::lseek(fd_, 0, SEEK_END);
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      last_errno_ = n < 0 ? errno : EIO;
      if (before >= 0 && written > 0) (void)!::ftruncate(fd_, before);
      return false;
    }
    written += static_cast<std::size_t>(n);
  }
  return true;
}

bool Journal::Append(nlohmann::json event) {
  event["time"] = UnixNow();
  return WriteAll(event.dump() + "\n");
}

bool Journal::AppendAll(std::vector<nlohmann::json> events) {
  std::string text;
  const double now = UnixNow();
  for (auto& e : events) {
    e["time"] = now;
    text += e.dump();
    text += '\n';
  }
  return text.empty() || WriteAll(text);
}

bool Journal::Sync() {
  last_sync_ = UnixNow();
  if (::fsync(fd_) != 0) {
    last_errno_ = errno;
    return false;
  }
  return true;
}

void Journal::SyncIfOlder(double seconds) {
  if (UnixNow() - last_sync_ >= seconds) Sync();
}

// ------------------------------------------------------------------------------------ lock

namespace {

constexpr const char* kLockOwnerName = ".lock.owner";  // the lock where flock is unsupported

// flock's answer on a filesystem that does not implement it (Lustre without -o flock: ENOSYS;
// NFS without a lock manager: ENOLCK; some FUSE filesystems: EOPNOTSUPP).
bool FlockUnsupported(int err) { return err == ENOSYS || err == ENOLCK || err == EOPNOTSUPP; }

std::string HostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0) return "?";
  return name;
}

struct LockOwner {
  bool present = false;
  std::string host;
  long pid = 0;
  double heartbeat_age = 0;  // s since the file's mtime
  ino_t inode = 0;
};

LockOwner ReadLockOwner(const fs::path& path) {
  LockOwner o;
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return o;
  struct stat st{};
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
    o.present = true;
    o.inode = st.st_ino;
    o.heartbeat_age = UnixNow() - (static_cast<double>(st.st_mtim.tv_sec) + 1e-9 * static_cast<double>(st.st_mtim.tv_nsec));
    char buffer[512] = {};
    const ssize_t n = ::pread(fd, buffer, sizeof buffer - 1, 0);
    const nlohmann::json j = nlohmann::json::parse(std::string(buffer, n > 0 ? static_cast<std::size_t>(n) : 0),
                                                   nullptr, false);
    if (j.is_object()) {
      o.host = j.value("host", "");
      o.pid = j.value("pid", 0L);
    }
  }
  ::close(fd);
  return o;
}

// The holder of a .lock.owner is alive: on this host, its pid runs; on another, it has beaten
// within kLockStale seconds. A file being written (no content yet) counts as alive.
bool LockOwnerAlive(const LockOwner& o) {
  if (!o.present) return false;
  if (o.host.empty()) return o.heartbeat_age < DirectoryLock::kLockStale;
  if (o.host == HostName()) return o.pid > 0 && (::kill(static_cast<pid_t>(o.pid), 0) == 0 || errno == EPERM);
  return o.heartbeat_age < DirectoryLock::kLockStale;
}

std::string DescribeOwner(const LockOwner& o) {
  return fmt::format("pid {} on host {}, heartbeat {:.0f} s ago", o.pid, o.host.empty() ? "?" : o.host,
                     std::max(o.heartbeat_age, 0.0));
}

}  // namespace

DirectoryLock::DirectoryLock(const fs::path& dir) {
  const fs::path path = dir / ".lock";
  fd_ = OpenLockFile(path, O_RDWR | O_CREAT);
  if (fd_ < 0) {
    const int err = errno;
    throw StoreError(fmt::format("cannot open {}: {}", path.string(),
                                 err == ELOOP   ? "it is a symbolic link, which rotorsweep does not follow"
                                 : err == EPERM ? "not a regular file with one link"
                                                : std::strerror(err)),
                     true);
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    if (!FlockUnsupported(err)) {
      const std::string pid = PidIn(fd_);
      ::close(fd_);
      fd_ = -1;
      throw HeldError(dir, pid);
    }
    try {
      TakeFallback(dir, err);
    } catch (...) {
      ::close(fd_);
      fd_ = -1;
      throw;
    }
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) == 0) (void)!::pwrite(fd_, pid.data(), pid.size(), 0);
}

void DirectoryLock::TakeFallback(const fs::path& dir, int flock_errno) {
  owner_path_ = dir / kLockOwnerName;
  static bool told = false;
  if (!told) {
    PrintStderr("rotorsweep: the filesystem of {} does not support flock ({}); locking the directory "
                "with {} (host, pid, heartbeat) instead\n", dir.string(), std::strerror(flock_errno),
                owner_path_.string());
    told = true;
  }
  for (int tries = 0; tries < 5; ++tries) {
    const int fd = ::open(owner_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd >= 0) {
      const std::string text = nlohmann::json{{"host", HostName()}, {"pid", static_cast<long>(::getpid())},
                                              {"since", UnixNow()}}.dump() + "\n";
      if (::write(fd, text.data(), text.size()) != static_cast<ssize_t>(text.size()) || ::fsync(fd) != 0) {
        const int err = errno;
        ::close(fd);
        ::unlink(owner_path_.c_str());
        throw StoreError(fmt::format("cannot write the lock file {}: {}", owner_path_.string(), std::strerror(err)),
                         false);
      }
      owner_fd_ = fd;
      last_beat_ = UnixNow();
      return;
    }
    if (errno != EEXIST) {
      throw StoreError(fmt::format("cannot create the lock file {}: {}", owner_path_.string(),
                                   std::strerror(errno)), errno == ELOOP);
    }
    const LockOwner owner = ReadLockOwner(owner_path_);
    if (!owner.present) continue;  // let go meanwhile
    if (LockOwnerAlive(owner)) {
      throw StoreError(fmt::format("{}: another rotorsweep process ({}; lock file {}, since this filesystem "
                                   "has no flock) holds this directory (it is running a campaign there); wait "
                                   "for it to end and `rotorsweep resume {}`, or choose another --out",
                                   dir.string(), DescribeOwner(owner), owner_path_.string(), dir.string()),
                       true);
    }
    // The holder is gone: move its file aside (atomic), check it was that file, and try again.
    const fs::path aside = fs::path(owner_path_.string() + ".stale." + std::to_string(::getpid()));
    if (::rename(owner_path_.c_str(), aside.c_str()) != 0) continue;
    struct stat st{};
    if (::stat(aside.c_str(), &st) == 0 && st.st_ino != owner.inode) {
      (void)!::rename(aside.c_str(), owner_path_.c_str());  // another process's fresh lock: put it back
      continue;
    }
    ::unlink(aside.c_str());
    PrintStderr("rotorsweep: took over the lock file {} of {} ({})\n", owner_path_.string(),
                DescribeOwner(owner), owner.host == HostName() ? "that process is gone" : "its heartbeat stopped");
  }
  throw StoreError(fmt::format("{}: the lock file {} kept changing hands; try again", dir.string(),
                               owner_path_.string()), true);
}

void DirectoryLock::Heartbeat() const {
  if (owner_fd_ < 0) return;
  const double now = UnixNow();
  if (now - last_beat_ < kLockHeartbeat) return;
  (void)::futimens(owner_fd_, nullptr);
  last_beat_ = now;
}

DirectoryLock::~DirectoryLock() {
  if (owner_fd_ >= 0) {
    // Remove .lock.owner only if it is still ours (a holder declared gone may have lost it).
    struct stat mine{}, now{};
    if (::fstat(owner_fd_, &mine) == 0 && ::stat(owner_path_.c_str(), &now) == 0 && mine.st_ino == now.st_ino)
      ::unlink(owner_path_.c_str());
    ::close(owner_fd_);
  }
  if (fd_ < 0) return;
  // The pid goes with the lock: a .lock left behind names nobody (a supervisor killed with
  // SIGKILL cannot do this; its pid is overwritten by the next holder and ignored while unheld).
  (void)!::ftruncate(fd_, 0);
  ::close(fd_);
}

std::string DirectoryLock::HolderPid(const fs::path& dir) {
  return Held(dir) ? LockHolder(dir) : std::string();
}

bool DirectoryLock::Held(const fs::path& dir) {
  const int fd = OpenLockFile(dir / ".lock", O_RDONLY);
  if (fd < 0) return false;
  const bool refused = ::flock(fd, LOCK_SH | LOCK_NB) != 0;
  const int err = errno;
  ::close(fd);
  if (refused && FlockUnsupported(err)) return LockOwnerAlive(ReadLockOwner(dir / kLockOwnerName));
  return refused;
}

// ---------------------------------------------------------------------------------- status

CampaignStatus ReadStatus(const FrozenCampaign& frozen, const dispersions::RunPlan& plan) {
  CampaignStatus status;
  status.runs = static_cast<std::int64_t>(plan.rows.size());
  status.cells = plan.cells;
  std::vector<std::int64_t> ids;
  for (const auto& row : plan.rows) ids.push_back(row.run_id);
  const RunScan scan = ScanRuns(frozen, ids, false);
  status.done = static_cast<std::int64_t>(scan.done.size());
  status.corrupt = static_cast<std::int64_t>(scan.changed.size());
  for (std::int64_t id : scan.done) {
    try {
      const output::RunFileReader reader(frozen.RunPath(id));
      ++status.by_status[reader.ReadAttributes().status];
    } catch (const std::exception&) {
      ++status.by_status["unreadable"];
    }
  }
  std::map<std::int64_t, nlohmann::json> last;
  const std::vector<nlohmann::json> journal = ReadJournal(frozen.JournalPath());
  // The last session: from its campaign_started to now (or to its campaign_stopped).
  double session_start = -1, session_end = -1;
  std::int64_t session_ended_runs = 0;
  for (const auto& e : journal) {
    status.last_event = e.value("event", "");
    const double time = e.contains("time") && e["time"].is_number() ? e["time"].get<double>() : -1.0;
    if (status.last_event == "campaign_started") {
      session_start = time;
      session_end = -1;
      session_ended_runs = 0;
    } else if (status.last_event == "campaign_stopped") {
      session_end = time;
    } else if (status.last_event == "finished" || status.last_event == "failed") {
      ++session_ended_runs;
    }
    if (e.contains("run") && e["run"].is_number_integer()) last[e["run"].get<std::int64_t>()] = e;
  }
  for (std::int64_t id : ids) {
    if (scan.done.count(id)) continue;
    auto it = last.find(id);
    if (it != last.end() && it->second.value("event", "") == "failed") {
      ++status.failed_without_file[it->second.value("failure", "unknown")];
    } else {
      ++status.pending;
    }
  }
  status.supervisor_running = DirectoryLock::Held(frozen.dir);
  if (status.supervisor_running) {
    status.supervisor_pid = DirectoryLock::HolderPid(frozen.dir);
    for (const auto& [id, e] : last)
      if (e.value("event", "") == "started") status.running.push_back(id);
  }
  if (session_start > 0) {
    const double end = status.supervisor_running || session_end < 0 ? UnixNow() : session_end;
    status.session_seconds = std::max(end - session_start, 0.0);
    status.session_ended_runs = session_ended_runs;
    if (status.session_seconds > 0 && session_ended_runs > 0)
      status.rate = static_cast<double>(session_ended_runs) / status.session_seconds;
    if (status.supervisor_running && status.rate > 0)
      status.eta_seconds = static_cast<double>(status.pending) / status.rate;
  }
  return status;
}

}  // namespace rotorsweep::campaigns
