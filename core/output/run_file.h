#pragma once
// One run's HDF5 file: atomic writer, robust reader, cheap probe for resume.
//
// Layout version 1 (kRunFileFormatVersion), documented in full in docs/output.md:
//   /                      attributes: format_version (int32), tool_version, git_revision,
//                          campaign_hash, status, reason (UTF-8 variable-length strings),
//                          run_id (int64), seed (uint64), sim_time, wall_time (float64, s),
//                          plus free string / float64 attributes
//   /scenario              scalar variable-length string: the resolved scenario JSON
//   /inputs/<name>         scalar float64; attributes unit, pointer (JSON pointer)
//   /summary/<name>        scalar float64 | int64 | string; attributes unit, description
//   /timeseries/time       float64 [N], unit "s"; group attributes capacity_rows, dropped_rows
//   /timeseries/<signal>   float64 [N] (size 1) or [N, size]; chunked, shuffle + deflate;
//                          attributes unit, frame, description. Dotted names kept as is.
//   /events/time           float64 [M]; /events/kind: variable-length strings [M];
//                          group attributes capacity, dropped, invalid_ids
//   /warnings/<name>       scalar int64 count; attributes first_time, last_time (float64, NaN if 0)
// Plain types only (no compound or enum types): h5py, pandas and MATLAB read it directly.
//
// Atomicity (reference/cluster.md): the writer builds the whole file in memory (HDF5's core
// driver), writes that image to `<final>.tmp.<pid>` with checked writes, fsyncs it, renames it to
// `<final>` and fsyncs the folder; any failed write (disk full) is an error and removes the
// temporary file. A file under its final name is therefore always complete; a killed writer
// leaves only a `.tmp.<pid>` file, which IsTemporaryRunFile recognises and which is never probed
// as a run. (Writing through HDF5's own file driver was not safe: a chunk whose write failed is
// reported only by the dataset's close, and a failed file close leaves the file open in the
// library until exit.)
//
// File locking: HDF5 1.10 locks files on open and readers may fail with "unable to lock file".
// Files under their final name are immutable (a rerun replaces them by rename), and a temporary
// file is private to its writer, so this library opens every file with locking disabled
// (H5Pset_file_locking(fapl, false, true), present since 1.10.7; on older libraries it sets
// HDF5_USE_FILE_LOCKING=FALSE unless the environment already sets it).
//
// HDF5's automatic error-stack printing is switched off during every call of this library (and
// restored afterwards); its innermost message is folded into the exception text instead.
//
// Throws: RunFileWriter::Write throws std::invalid_argument for bad content (empty or duplicate
// names, a name containing '/', a reserved root attribute name) and std::runtime_error for I/O
// failures (the temporary file is removed). The reader throws RunFileError (a
// std::runtime_error) whose kind() says missing / not HDF5 / truncated / foreign / version / layout.
#include <cstdint>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/output/signals.h"

namespace rotorsweep::output {

inline constexpr int kRunFileFormatVersion = 1;

// Root attributes of a run file (format_version is written by the writer, not set here).
struct RunAttributes {
  std::string tool_version;   // "" -> rotorsweep::Version() of this build
  std::string git_revision;   // "" -> rotorsweep::GitRevision() of this build
  std::string campaign_hash;  // hash of the frozen campaign; resume keys on it
  std::int64_t run_id = -1;
  std::uint64_t seed = 0;     // campaign seed the run's streams are keyed by
  std::string status;         // SimStatus reason as a word, e.g. "landed", "crashed", "diverged"
  std::string reason;         // human-readable detail of the status
  double sim_time = 0.0;      // simulated time reached [s]
  double wall_time = 0.0;     // wall-clock duration of the run [s]
  std::map<std::string, std::string> extra_strings;  // free root attributes (names not reserved)
  std::map<std::string, double> extra_doubles;
};

// A sampled value that reached the model.
struct InputValue {
  std::string name;     // dataset name under /inputs, e.g. "wind_speed"
  double value = 0.0;   // SI
  std::string unit;     // SI unit string
  std::string pointer;  // JSON pointer into the scenario, e.g. "/environment/wind/speed"
};

using SummaryValue = std::variant<double, std::int64_t, std::string>;

// A scalar metric computed at the end of the run.
struct SummaryMetric {
  std::string name;  // dataset name under /summary, e.g. "landing.p_WB_north"
  SummaryValue value;
  std::string unit;
  std::string description;
};

struct WarningCounter {
  std::string name;
  std::int64_t count = 0;
  double first_time = 0.0;  // [s], NaN when count == 0
  double last_time = 0.0;   // [s], NaN when count == 0
};

struct EventRecord {
  double time = 0.0;  // [s]
  std::string kind;
};

// Everything one run file holds. `log` provides /timeseries, /events and the logger's warning
// counters; it may be null (then those groups are written empty).
struct RunFileContent {
  RunAttributes attributes;
  std::string scenario_json;
  std::vector<InputValue> inputs;
  std::vector<SummaryMetric> summary;
  const Logger* log = nullptr;           // events and warning counters, and the time series
  bool timeseries = true;                // false: /timeseries stays empty (events are kept)
  std::vector<WarningCounter> warnings;  // written after the logger's (names must not clash)
};

struct RunFileWriterOptions {
  int deflate_level = 4;             // 0..9; 0 disables deflate
  bool shuffle = true;               // byte shuffle before deflate (helps float64 a lot)
  std::int64_t chunk_bytes = 65536;  // target chunk size of a time series [bytes]
  bool fsync = true;                 // fsync file and folder (off only for benchmarks)

  // Messages naming each invalid field, empty when valid.
  std::vector<std::string> Validate() const;
};

class RunFileWriter {
 public:
  explicit RunFileWriter(RunFileWriterOptions options = {});  // throws on invalid options

  // Writes `content` to `final_path` atomically (see above); replaces an existing file.
  void Write(const std::filesystem::path& final_path, const RunFileContent& content) const;

 private:
  RunFileWriterOptions options_;
};

// `<final>.tmp.<pid>`: the name Write uses while the file is incomplete.
std::filesystem::path TemporaryRunFilePath(const std::filesystem::path& final_path, long pid);
// True for names of the form `*.tmp.<digits>` (an incomplete or abandoned write).
bool IsTemporaryRunFile(const std::filesystem::path& path);

class RunFileError : public std::runtime_error {
 public:
  enum class Kind { kMissing, kNotHdf5, kTruncated, kForeign, kVersion, kLayout };
  RunFileError(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

struct TimeSeriesData {
  std::string name, unit, frame, description;
  int size = 1;
  std::int64_t rows = 0;
  std::vector<double> values;  // row-major rows × size
};

// An open run file (read only). Opening validates: the file exists, is HDF5, is not truncated,
// carries format_version and a supported version. Move-only; closes on destruction.
class RunFileReader {
 public:
  explicit RunFileReader(const std::filesystem::path& path);  // throws RunFileError
  ~RunFileReader();
  RunFileReader(RunFileReader&& other) noexcept;
  RunFileReader& operator=(RunFileReader&& other) noexcept;
  RunFileReader(const RunFileReader&) = delete;
  RunFileReader& operator=(const RunFileReader&) = delete;

  int format_version() const { return format_version_; }
  const std::filesystem::path& path() const { return path_; }

  RunAttributes ReadAttributes() const;
  std::string CampaignHash() const;  // the campaign_hash root attribute alone (for probing)
  std::string ReadScenario() const;
  std::map<std::string, InputValue> ReadInputs() const;
  std::map<std::string, SummaryMetric> ReadSummary() const;
  std::map<std::string, WarningCounter> ReadWarnings() const;
  std::vector<EventRecord> ReadEvents() const;
  std::vector<std::string> SignalNames() const;  // /timeseries datasets except time, name order
  std::vector<double> ReadTime() const;
  TimeSeriesData ReadTimeSeries(std::string_view name) const;  // RunFileError kLayout if absent
  std::int64_t DroppedRows() const;
  std::int64_t DroppedEvents() const;

 private:
  std::filesystem::path path_;
  std::int64_t file_ = -1;  // hid_t
  int format_version_ = 0;
};

struct ReadOptions {
  bool scenario = true;
  bool events = true;
  bool time = false;                    // read /timeseries/time even if no series is requested
  std::vector<std::string> timeseries = {};  // signal names to read (time is read with them)
};

struct RunFileData {
  int format_version = 0;
  RunAttributes attributes;
  std::string scenario_json;
  std::map<std::string, InputValue> inputs;
  std::map<std::string, SummaryMetric> summary;
  std::map<std::string, WarningCounter> warnings;
  std::vector<EventRecord> events;
  std::vector<std::string> signal_names;
  std::vector<double> time;
  std::map<std::string, TimeSeriesData> timeseries;
  std::int64_t dropped_rows = 0;
  std::int64_t dropped_events = 0;
};

// Opens `path` and reads attributes, inputs, summary, warnings and what `options` asks for.
RunFileData ReadRunFile(const std::filesystem::path& path, const ReadOptions& options = {});

struct ProbeResult {
  bool ok = false;
  std::string reason;  // why the file does not count as a finished run ("" when ok)
};

// Cheap check for resume: a run is done only if its file (under its final name) opens as a run
// file of a supported version and carries `expected_campaign_hash`. Never throws.
ProbeResult ProbeRunFile(const std::filesystem::path& path, std::string_view expected_campaign_hash);

}  // namespace rotorsweep::output
