// The campaign directory: frozen campaign, plan files, journal, scan of finished runs, status.
#include "campaigns/store.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/core.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>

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

void FsyncFd(const fs::path& p, bool directory) {
  const int fd = ::open(p.c_str(), (directory ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// Writes `text` to `path` through `path.tmp`, fsync, rename, fsync of the folder.
void WriteFileAtomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw StoreError(fmt::format("cannot create {}: {}", tmp.string(), std::strerror(errno)), false);
  }
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw StoreError(fmt::format("cannot write {}: {}", tmp.string(), std::strerror(err)), false);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw StoreError(fmt::format("cannot write {}: {}", tmp.string(), std::strerror(err)), false);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw StoreError(fmt::format("cannot rename {}: {}", tmp.string(), std::strerror(err)), false);
  }
  FsyncFd(path.parent_path().empty() ? fs::path(".") : path.parent_path(), true);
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

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw StoreError(fmt::format("cannot read {}", path.string()), true);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

std::string RunFileName(std::int64_t run_id) { return fmt::format("{:06d}.h5", run_id); }
std::string LogFileName(std::int64_t run_id) { return fmt::format("{:06d}.log", run_id); }

double UnixNow() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

double MonotonicSeconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

bool CheckDirectory(const fs::path& dir, const std::string& hash) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) {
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
  if (!fs::is_directory(dir, ec)) {
    throw StoreError(fmt::format("{}: exists and is not a directory; choose another --out",
                                 dir.string()), true);
  }
  const fs::path frozen = dir / "campaign.json";
  bool same = false;
  if (fs::exists(frozen, ec)) {
    const nlohmann::json doc = nlohmann::json::parse(ReadText(frozen), nullptr, false);
    const std::string other = doc.is_object() && doc.contains("hash") && doc["hash"].is_string()
                                  ? doc["hash"].get<std::string>() : std::string("unreadable");
    if (other != hash) {
      throw StoreError(
          fmt::format("{} holds another campaign (hash {}{}, this one {}); choose a new --out "
                      "directory, or `rotorsweep resume {}` to continue that campaign",
                      dir.string(), other.substr(0, 12),
                      doc.is_object() && doc.contains("created")
                          ? ", created " + doc["created"].get<std::string>() : std::string(),
                      hash.substr(0, 12), dir.string()),
          true);
    }
    same = true;
  } else if (fs::exists(dir / "runs", ec) && !fs::is_empty(dir / "runs", ec)) {
    throw StoreError(fmt::format("{} holds run files but no campaign.json; choose a new --out",
                                 dir.string()), true);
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

void WritePlanFiles(const fs::path& dir, const dispersions::RunPlan& plan) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw StoreError(fmt::format("cannot create {}: {}", dir.string(), ec.message()), true);
  for (const char* name : {"plan.csv", "plan.json"}) {
    const fs::path final_path = dir / name;
    const fs::path tmp = final_path.string() + ".tmp";
    try {
      if (std::string(name) == "plan.csv") dispersions::WritePlanCsv(tmp.string(), plan);
      else dispersions::WritePlanJson(tmp.string(), plan);
    } catch (const std::exception& e) {
      fs::remove(tmp, ec);
      throw StoreError(fmt::format("cannot write {}: {}", final_path.string(), e.what()), false);
    }
    FsyncFd(tmp, false);
    fs::rename(tmp, final_path, ec);
    if (ec) throw StoreError(fmt::format("cannot write {}: {}", final_path.string(), ec.message()), false);
  }
  FsyncFd(dir, true);
}

FrozenCampaign CreateCampaignDirectory(const fs::path& dir, const LoadedCampaign& loaded) {
  const bool same = CheckDirectory(dir, loaded.hash);
  std::error_code ec;
  for (const fs::path& p : {dir, dir / "runs", dir / "logs"}) {
    fs::create_directories(p, ec);
    if (ec) throw StoreError(fmt::format("cannot create {}: {}", p.string(), ec.message()), true);
  }
  if (!same) {
    nlohmann::json doc = {{"format_version", kCampaignFormatVersion},
                          {"hash", loaded.hash},
                          {"tool_version", std::string(Version())},
                          {"git_revision", std::string(GitRevision())},
                          {"created", IsoUtcNow()},
                          {"campaign", loaded.campaign}};
    WriteFileAtomically(dir / "campaign.json", doc.dump(1) + "\n");
    WritePlanFiles(dir, loaded.plan);
  }
  return OpenCampaignDirectory(dir);
}

FrozenCampaign OpenCampaignDirectory(const fs::path& dir) {
  const fs::path path = dir / "campaign.json";
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw StoreError(fmt::format("{}: no campaign.json: not a campaign directory", dir.string()), true);
  }
  const nlohmann::json doc = nlohmann::json::parse(ReadText(path), nullptr, false);
  if (!doc.is_object() || !doc.contains("campaign") || !doc.contains("hash") ||
      !doc["hash"].is_string()) {
    throw StoreError(fmt::format("{}: not a readable frozen campaign", path.string()), true);
  }
  if (doc.value("format_version", 0) != kCampaignFormatVersion) {
    throw StoreError(fmt::format("{}: format_version {} is not supported (this build reads {})",
                                 path.string(), doc.value("format_version", 0),
                                 kCampaignFormatVersion), true);
  }
  FrozenCampaign frozen;
  frozen.dir = dir;
  frozen.campaign = doc["campaign"];
  frozen.hash = doc["hash"].get<std::string>();
  frozen.tool_version = doc.value("tool_version", "");
  frozen.git_revision = doc.value("git_revision", "");
  frozen.created = doc.value("created", "");
  const std::string actual = CampaignHash(frozen.campaign);
  if (actual != frozen.hash) {
    throw StoreError(fmt::format("{}: the campaign was changed after it was frozen (stored hash "
                                 "{}, content {}); a changed campaign needs a new output "
                                 "directory: `rotorsweep run CAMPAIGN --out NEW`",
                                 path.string(), frozen.hash.substr(0, 12), actual.substr(0, 12)),
                     true);
  }
  return frozen;
}

RunScan ScanRuns(const FrozenCampaign& frozen, const std::vector<std::int64_t>& run_ids, bool discard) {
  RunScan scan;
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
      scan.done.insert(found->second);
    } else {
      scan.discarded_invalid.push_back(name + ": " + probe.reason);
      if (discard) fs::remove(p, ec);
    }
  }
  return scan;
}

// ---------------------------------------------------------------------------------- journal

Journal::Journal(const fs::path& path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw StoreError(fmt::format("cannot open the journal {}: {}", path.string(),
                                 std::strerror(errno)), false);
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

std::vector<nlohmann::json> ReadJournal(const fs::path& path) {
  std::vector<nlohmann::json> events;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    nlohmann::json e = nlohmann::json::parse(line, nullptr, false);
    if (e.is_object()) events.push_back(std::move(e));
  }
  return events;
}

// ------------------------------------------------------------------------------------ lock

DirectoryLock::DirectoryLock(const fs::path& dir) {
  const fs::path path = dir / ".lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw StoreError(fmt::format("cannot open {}: {}", path.string(), std::strerror(errno)), true);
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    fd_ = -1;
    throw StoreError(fmt::format("{}: another rotorsweep supervisor is running on this directory",
                                 dir.string()), true);
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) == 0) (void)!::write(fd_, pid.data(), pid.size());
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) ::close(fd_);
}

bool DirectoryLock::Held(const fs::path& dir) {
  const int fd = ::open((dir / ".lock").c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = ::flock(fd, LOCK_SH | LOCK_NB) != 0;
  ::close(fd);
  return held;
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
  for (std::int64_t id : scan.done) {
    try {
      const output::RunFileReader reader(frozen.RunPath(id));
      ++status.by_status[reader.ReadAttributes().status];
    } catch (const std::exception&) {
      ++status.by_status["unreadable"];
    }
  }
  std::map<std::int64_t, nlohmann::json> last;
  for (auto& e : ReadJournal(frozen.JournalPath())) {
    status.last_event = e.value("event", "");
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
  return status;
}

}  // namespace rotorsweep::campaigns
