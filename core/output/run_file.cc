#include "core/output/run_file.h"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <set>
#include <system_error>
#include <utility>

#include "core/version.h"

namespace rotorsweep::output {
namespace {

static_assert(sizeof(hid_t) == sizeof(std::int64_t), "hid_t is stored as int64 in the header");

namespace fs = std::filesystem;

constexpr const char* kReservedRoot[] = {"format_version", "tool_version", "git_revision",
                                         "campaign_hash",  "run_id",       "seed",
                                         "status",         "reason",       "sim_time",
                                         "wall_time"};

// Closes of HDF5 objects that failed on this thread. A dataset's chunks reach the file only when
// it is closed, so a failed write (disk full) may surface nowhere but in a close that a Handle's
// destructor does; RunFileWriter::Write refuses the file when this count moved.
thread_local std::int64_t t_failed_closes = 0;

// Owns one HDF5 identifier and closes it with the matching H5?close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, -1)), closer_(o.closer_) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      Reset();
      id_ = std::exchange(o.id_, -1);
      closer_ = o.closer_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { Reset(); }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now and reports whether HDF5 accepted the close.
  bool Close() {
    if (id_ < 0) return true;
    const herr_t rc = closer_(id_);
    id_ = -1;
    return rc >= 0;
  }

 private:
  void Reset() {
    if (id_ >= 0 && closer_(id_) < 0) ++t_failed_closes;
    id_ = -1;
  }
  hid_t id_ = -1;
  Closer closer_ = nullptr;
};

// Switches off HDF5's automatic error printing for the current thread while alive.
class ErrorSilencer {
 public:
  ErrorSilencer() {
    H5Eget_auto2(H5E_DEFAULT, &old_func_, &old_data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~ErrorSilencer() { H5Eset_auto2(H5E_DEFAULT, old_func_, old_data_); }
  ErrorSilencer(const ErrorSilencer&) = delete;
  ErrorSilencer& operator=(const ErrorSilencer&) = delete;

 private:
  H5E_auto2_t old_func_ = nullptr;
  void* old_data_ = nullptr;
};

// The most specific message on the HDF5 error stack (then clears it), e.g. "truncated file: ...".
std::string Hdf5Detail() {
  std::string detail;
  auto walk = [](unsigned n, const H5E_error2_t* err, void* data) -> herr_t {
    auto* out = static_cast<std::string*>(data);
    if (n == 0 && err->desc != nullptr) *out = err->desc;
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walk, &detail);
  H5Eclear2(H5E_DEFAULT);
  return detail;
}

[[noreturn]] void FailIo(const std::string& what) {
  const std::string detail = Hdf5Detail();
  throw std::runtime_error(what + (detail.empty() ? "" : " (HDF5: " + detail + ")"));
}

hid_t Check(hid_t id, const char* what, const std::string& name) {
  if (id < 0) FailIo(std::string("run file: ") + what + " '" + name + "' failed");
  return id;
}

void CheckRc(herr_t rc, const char* what, const std::string& name) {
  if (rc < 0) FailIo(std::string("run file: ") + what + " '" + name + "' failed");
}

// File-access properties shared by writer and reader: strong close, no file locking.
Handle MakeFileAccess() {
#if !H5_VERSION_GE(1, 10, 7)
  setenv("HDF5_USE_FILE_LOCKING", "FALSE", 0);
#endif
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  Check(fapl.get(), "creating file-access properties for", "");
  H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG);
#if H5_VERSION_GE(1, 10, 7)
  H5Pset_file_locking(fapl.get(), false, true);
#endif
  return fapl;
}

// File access for writing: HDF5's core driver without a backing store, so the whole file is built
// in memory and reaches the disk through WriteFileImage alone, where every write is checked (an
// I/O error inside HDF5 can surface only in a close, and a failed H5Fclose leaves the file open in
// the library until exit).
Handle MakeMemoryFileAccess() {
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  Check(fapl.get(), "creating file-access properties for", "");
  H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG);
  CheckRc(H5Pset_fapl_core(fapl.get(), 1 << 20, false), "selecting the in-memory driver for", "");
  return fapl;
}

// Data-transfer properties for every H5Dread/H5Dwrite: a 64 KiB type-conversion buffer instead
// of HDF5's default 2 × 1 MiB, which it callocs afresh for each conversion (every variable-length
// string) — that alone cost about 10 ms of page faults per file on our virtual machines.
hid_t Transfer() {
  static const hid_t dxpl = [] {
    const hid_t p = H5Pcreate(H5P_DATASET_XFER);
    H5Pset_buffer(p, 64 * 1024, nullptr, nullptr);
    return p;
  }();
  return dxpl;
}

Handle StringType() {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), H5T_VARIABLE);
  H5Tset_cset(t.get(), H5T_CSET_UTF8);
  return t;
}

Handle Scalar() { return Handle(H5Screate(H5S_SCALAR), H5Sclose); }

// ---------------------------------------------------------------- writing helpers
void WriteAttr(hid_t obj, const std::string& name, const std::string& value) {
  Handle type = StringType();
  Handle space = Scalar();
  Handle a(Check(H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                 "creating attribute", name),
           H5Aclose);
  const char* p = value.c_str();
  CheckRc(H5Awrite(a.get(), type.get(), &p), "writing attribute", name);
}

void WriteAttrNum(hid_t obj, const std::string& name, hid_t file_type, hid_t mem_type,
                  const void* value) {
  Handle space = Scalar();
  Handle a(Check(H5Acreate2(obj, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                 "creating attribute", name),
           H5Aclose);
  CheckRc(H5Awrite(a.get(), mem_type, value), "writing attribute", name);
}
void WriteAttr(hid_t obj, const std::string& name, double v) {
  WriteAttrNum(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v);
}
void WriteAttrI64(hid_t obj, const std::string& name, std::int64_t v) {
  WriteAttrNum(obj, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &v);
}

// Creation properties without object timestamps: a run file's bytes depend only on its content,
// so a rerun or a retry reproduces it bit for bit (docs/campaigns.md).
Handle Untimed(hid_t property_class) {
  Handle p(H5Pcreate(property_class), H5Pclose);
  H5Pset_obj_track_times(p.get(), false);
  return p;
}

Handle MakeGroup(hid_t parent, const char* name) {
  return Handle(Check(H5Gcreate2(parent, name, H5P_DEFAULT, Untimed(H5P_GROUP_CREATE).get(),
                                 H5P_DEFAULT),
                      "creating group", name),
                H5Gclose);
}

Handle WriteScalarDataset(hid_t group, const std::string& name, hid_t file_type, hid_t mem_type,
                          const void* value) {
  Handle space = Scalar();
  Handle d(Check(H5Dcreate2(group, name.c_str(), file_type, space.get(), H5P_DEFAULT,
                            Untimed(H5P_DATASET_CREATE).get(), H5P_DEFAULT),
                 "creating dataset", name),
           H5Dclose);
  CheckRc(H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, Transfer(), value), "writing dataset",
          name);
  return d;
}

Handle WriteStringDataset(hid_t group, const std::string& name, const std::string& value) {
  Handle type = StringType();
  const char* p = value.c_str();
  return WriteScalarDataset(group, name, type.get(), type.get(), &p);
}

// A float64 array [rows] or [rows, cols]; chunked and filtered when it has data.
Handle WriteArray(hid_t group, const std::string& name, const double* data, std::int64_t rows,
                  int cols, const RunFileWriterOptions& options) {
  const int rank = cols == 1 ? 1 : 2;
  const hsize_t dims[2] = {static_cast<hsize_t>(rows), static_cast<hsize_t>(cols)};
  Handle space(H5Screate_simple(rank, dims, nullptr), H5Sclose);
  Handle dcpl = Untimed(H5P_DATASET_CREATE);
  if (rows > 0) {
    const std::int64_t per_row = 8 * static_cast<std::int64_t>(cols);
    const std::int64_t chunk_rows =
        std::clamp<std::int64_t>(options.chunk_bytes / per_row, 1, rows);
    const hsize_t chunk[2] = {static_cast<hsize_t>(chunk_rows), static_cast<hsize_t>(cols)};
    CheckRc(H5Pset_chunk(dcpl.get(), rank, chunk), "setting chunks of", name);
    if (options.shuffle) CheckRc(H5Pset_shuffle(dcpl.get()), "setting shuffle on", name);
    if (options.deflate_level > 0) {
      CheckRc(H5Pset_deflate(dcpl.get(), static_cast<unsigned>(options.deflate_level)),
              "setting deflate on", name);
    }
  }
  Handle d(Check(H5Dcreate2(group, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                            dcpl.get(), H5P_DEFAULT),
                 "creating dataset", name),
           H5Dclose);
  if (rows > 0) {
    CheckRc(H5Dwrite(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, Transfer(), data),
            "writing dataset", name);
  }
  return d;
}

Handle WriteStringArray(hid_t group, const std::string& name, const std::vector<const char*>& v) {
  Handle type = StringType();
  const hsize_t dims[1] = {v.size()};
  Handle space(H5Screate_simple(1, dims, nullptr), H5Sclose);
  Handle d(Check(H5Dcreate2(group, name.c_str(), type.get(), space.get(), H5P_DEFAULT,
                            Untimed(H5P_DATASET_CREATE).get(), H5P_DEFAULT),
                 "creating dataset", name),
           H5Dclose);
  if (!v.empty()) {
    CheckRc(H5Dwrite(d.get(), type.get(), H5S_ALL, H5S_ALL, Transfer(), v.data()),
            "writing dataset", name);
  }
  return d;
}

// Names become link names: non-empty, no '/', not "." / "..", unique within their group.
void CheckNames(const std::vector<std::string>& names, const char* group) {
  std::set<std::string> seen;
  for (const std::string& n : names) {
    if (n.empty() || n == "." || n == ".." || n.find('/') != std::string::npos) {
      throw std::invalid_argument(std::string("RunFileWriter: /") + group + " name '" + n +
                                  "' is empty, '.', '..' or contains '/'");
    }
    if (!seen.insert(n).second) {
      throw std::invalid_argument(std::string("RunFileWriter: /") + group + "/" + n +
                                  " appears twice");
    }
  }
}

void FsyncPath(const fs::path& p, bool directory) {
  const int fd = ::open(p.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) {
    throw std::system_error(errno, std::generic_category(), "run file: open for fsync " + p.string());
  }
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) {
    throw std::system_error(err, std::generic_category(), "run file: fsync " + p.string());
  }
}

// Writes `image` to a new file `p` in 64 KiB pieces, every write checked; fsync when asked.
// The temporary name is created afresh (O_EXCL | O_NOFOLLOW): whatever already holds it — a
// leftover of a killed writer whose pid came back, or a link planted to make us overwrite its
// target — is unlinked first (unlinking a link removes the link, never its target), and a name
// that reappears in between is an error, not a file written through.
void WriteFileImage(const fs::path& p, const std::vector<unsigned char>& image, bool sync) {
  constexpr int kFlags = O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC;
  int fd = ::open(p.c_str(), kFlags, 0644);
  if (fd < 0 && errno == EEXIST && ::unlink(p.c_str()) == 0) fd = ::open(p.c_str(), kFlags, 0644);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), "run file: creating " + p.string());
  std::size_t done = 0;
  int err = 0;
  while (done < image.size() && err == 0) {
    const std::size_t piece = std::min<std::size_t>(image.size() - done, 65536);
    const ssize_t n = ::pwrite(fd, image.data() + done, piece, static_cast<off_t>(done));
    if (n > 0) done += static_cast<std::size_t>(n);
    else if (n < 0 && errno != EINTR) err = errno;
    else if (n == 0) err = EIO;
  }
  if (err == 0 && sync && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) throw std::system_error(err, std::generic_category(), "run file: writing " + p.string());
}

void WriteContent(hid_t file, const RunFileContent& c, const RunFileWriterOptions& options) {
  // Root attributes.
  const RunAttributes& a = c.attributes;
  const std::int32_t version = kRunFileFormatVersion;
  WriteAttrNum(file, "format_version", H5T_STD_I32LE, H5T_NATIVE_INT32, &version);
  WriteAttr(file, "tool_version", a.tool_version.empty() ? std::string(Version()) : a.tool_version);
  WriteAttr(file, "git_revision",
            a.git_revision.empty() ? std::string(GitRevision()) : a.git_revision);
  WriteAttr(file, "campaign_hash", a.campaign_hash);
  WriteAttrI64(file, "run_id", a.run_id);
  WriteAttrNum(file, "seed", H5T_STD_U64LE, H5T_NATIVE_UINT64, &a.seed);
  WriteAttr(file, "status", a.status);
  WriteAttr(file, "reason", a.reason);
  WriteAttr(file, "sim_time", a.sim_time);
  WriteAttr(file, "wall_time", a.wall_time);
  for (const auto& [k, v] : a.extra_strings) WriteAttr(file, k, v);
  for (const auto& [k, v] : a.extra_doubles) WriteAttr(file, k, v);

  WriteStringDataset(file, "scenario", c.scenario_json);

  {
    Handle g = MakeGroup(file, "inputs");
    for (const InputValue& in : c.inputs) {
      Handle d = WriteScalarDataset(g.get(), in.name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &in.value);
      WriteAttr(d.get(), "unit", in.unit);
      WriteAttr(d.get(), "pointer", in.pointer);
    }
  }
  {
    Handle g = MakeGroup(file, "summary");
    for (const SummaryMetric& m : c.summary) {
      Handle d;
      if (const double* x = std::get_if<double>(&m.value)) {
        d = WriteScalarDataset(g.get(), m.name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, x);
      } else if (const std::int64_t* i = std::get_if<std::int64_t>(&m.value)) {
        d = WriteScalarDataset(g.get(), m.name, H5T_STD_I64LE, H5T_NATIVE_INT64, i);
      } else {
        d = WriteStringDataset(g.get(), m.name, std::get<std::string>(m.value));
      }
      WriteAttr(d.get(), "unit", m.unit);
      WriteAttr(d.get(), "description", m.description);
    }
  }

  const Logger* log = c.log;
  {
    const Logger* series = c.timeseries ? log : nullptr;
    Handle g = MakeGroup(file, "timeseries");
    const std::int64_t rows = series ? series->rows() : 0;
    Handle t = WriteArray(g.get(), "time", series ? series->time() : nullptr, rows, 1, options);
    WriteAttr(t.get(), "unit", std::string("s"));
    WriteAttr(t.get(), "frame", std::string());
    WriteAttr(t.get(), "description", std::string("simulation time of each logged row"));
    WriteAttrI64(g.get(), "capacity_rows", series ? series->capacity_rows() : 0);
    WriteAttrI64(g.get(), "dropped_rows", series ? series->dropped_rows() : 0);
    if (series) {
      for (std::size_t k = 0; k < series->selected().size(); ++k) {
        const SignalSpec& s = series->table().spec(series->selected()[k]);
        Handle d = WriteArray(g.get(), s.name, series->series(k), rows, s.size, options);
        WriteAttr(d.get(), "unit", s.unit);
        WriteAttr(d.get(), "frame", s.frame);
        WriteAttr(d.get(), "description", s.description);
      }
    }
  }
  {
    Handle g = MakeGroup(file, "events");
    const std::int64_t n = log ? log->events() : 0;
    std::vector<double> times(static_cast<std::size_t>(n));
    std::vector<const char*> kinds(static_cast<std::size_t>(n));
    for (std::int64_t i = 0; i < n; ++i) {
      times[static_cast<std::size_t>(i)] = log->event_time(i);
      kinds[static_cast<std::size_t>(i)] =
          log->event_kinds()[static_cast<std::size_t>(log->event_kind(i))].c_str();
    }
    const hsize_t dims[1] = {static_cast<hsize_t>(n)};
    Handle space(H5Screate_simple(1, dims, nullptr), H5Sclose);
    Handle t(Check(H5Dcreate2(g.get(), "time", H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                              Untimed(H5P_DATASET_CREATE).get(), H5P_DEFAULT),
                   "creating dataset", "events/time"),
             H5Dclose);
    if (n > 0) {
      CheckRc(H5Dwrite(t.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, Transfer(), times.data()),
              "writing dataset", "events/time");
    }
    WriteAttr(t.get(), "unit", std::string("s"));
    WriteStringArray(g.get(), "kind", kinds);
    WriteAttrI64(g.get(), "capacity", log ? log->event_capacity() : 0);
    WriteAttrI64(g.get(), "dropped", log ? log->dropped_events() : 0);
    WriteAttrI64(g.get(), "invalid_ids", log ? log->invalid_ids() : 0);
  }
  {
    Handle g = MakeGroup(file, "warnings");
    auto write_counter = [&](const std::string& name, std::int64_t count, double first,
                             double last) {
      Handle d = WriteScalarDataset(g.get(), name, H5T_STD_I64LE, H5T_NATIVE_INT64, &count);
      WriteAttr(d.get(), "first_time", first);
      WriteAttr(d.get(), "last_time", last);
    };
    if (log) {
      for (std::size_t w = 0; w < log->warning_kinds().size(); ++w) {
        const int id = static_cast<int>(w);
        write_counter(log->warning_kinds()[w], log->warning_count(id), log->warning_first_time(id),
                      log->warning_last_time(id));
      }
    }
    for (const WarningCounter& w : c.warnings) {
      write_counter(w.name, w.count, w.first_time, w.last_time);
    }
  }
}

void ValidateContent(const RunFileContent& c) {
  std::vector<std::string> root;
  for (const auto& [k, v] : c.attributes.extra_strings) root.push_back(k);
  for (const auto& [k, v] : c.attributes.extra_doubles) root.push_back(k);
  CheckNames(root, "(root attributes)");
  for (const std::string& k : root) {
    for (const char* r : kReservedRoot) {
      if (k == r) {
        throw std::invalid_argument("RunFileWriter: root attribute '" + k +
                                    "' is reserved; set it through RunAttributes");
      }
    }
  }
  std::vector<std::string> names;
  for (const InputValue& in : c.inputs) names.push_back(in.name);
  CheckNames(names, "inputs");
  names.clear();
  for (const SummaryMetric& m : c.summary) names.push_back(m.name);
  CheckNames(names, "summary");
  names.clear();
  if (c.log) names = c.log->warning_kinds();
  for (const WarningCounter& w : c.warnings) names.push_back(w.name);
  CheckNames(names, "warnings");
}

// ---------------------------------------------------------------- reading helpers
bool HasAttr(hid_t obj, const char* name) { return H5Aexists(obj, name) > 0; }

std::string ReadStringFrom(hid_t obj, hid_t type, bool is_attr, const std::string& what) {
  if (H5Tget_class(type) != H5T_STRING) {
    throw RunFileError(RunFileError::Kind::kLayout, what + " is not a string");
  }
  std::string out;
  if (H5Tis_variable_str(type) > 0) {
    Handle mem = StringType();
    char* p = nullptr;
    const herr_t rc = is_attr ? H5Aread(obj, mem.get(), &p)
                              : H5Dread(obj, mem.get(), H5S_ALL, H5S_ALL, Transfer(), &p);
    if (rc < 0) throw RunFileError(RunFileError::Kind::kLayout, "cannot read " + what);
    if (p != nullptr) {
      out = p;
      H5free_memory(p);
    }
  } else {
    const std::size_t n = H5Tget_size(type);
    Handle mem(H5Tcopy(type), H5Tclose);
    std::string buf(n, '\0');
    const herr_t rc = is_attr ? H5Aread(obj, mem.get(), buf.data())
                              : H5Dread(obj, mem.get(), H5S_ALL, H5S_ALL, Transfer(), buf.data());
    if (rc < 0) throw RunFileError(RunFileError::Kind::kLayout, "cannot read " + what);
    out = buf.substr(0, buf.find('\0'));
  }
  return out;
}

std::string ReadAttrString(hid_t obj, const char* name, const std::string& where) {
  Handle a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  if (!a.valid()) {
    throw RunFileError(RunFileError::Kind::kLayout, where + ": attribute '" + name + "' missing");
  }
  Handle t(H5Aget_type(a.get()), H5Tclose);
  return ReadStringFrom(a.get(), t.get(), true, where + " attribute '" + name + "'");
}

std::string ReadAttrStringOr(hid_t obj, const char* name, const std::string& where) {
  return HasAttr(obj, name) ? ReadAttrString(obj, name, where) : std::string();
}

template <typename T>
T ReadAttrNum(hid_t obj, const char* name, hid_t mem_type, const std::string& where) {
  Handle a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  if (!a.valid()) {
    throw RunFileError(RunFileError::Kind::kLayout, where + ": attribute '" + name + "' missing");
  }
  T v{};
  if (H5Aread(a.get(), mem_type, &v) < 0) {
    throw RunFileError(RunFileError::Kind::kLayout,
                       where + ": attribute '" + name + "' is not numeric");
  }
  return v;
}

double ReadAttrDoubleOr(hid_t obj, const char* name, const std::string& where, double fallback) {
  return HasAttr(obj, name) ? ReadAttrNum<double>(obj, name, H5T_NATIVE_DOUBLE, where) : fallback;
}

std::vector<std::string> ChildNames(hid_t group) {
  std::vector<std::string> names;
  auto cb = [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
  };
  H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, nullptr, cb, &names);
  return names;
}

Handle OpenGroup(hid_t file, const char* name, const fs::path& path) {
  Handle g(H5Gopen2(file, name, H5P_DEFAULT), H5Gclose);
  if (!g.valid()) {
    H5Eclear2(H5E_DEFAULT);
    throw RunFileError(RunFileError::Kind::kLayout,
                       "run file '" + path.string() + "': group /" + name + " missing");
  }
  return g;
}

std::vector<double> ReadDoubles(hid_t dset, std::vector<hsize_t>* dims_out,
                                const std::string& what) {
  Handle space(H5Dget_space(dset), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0 || rank > 2) {
    throw RunFileError(RunFileError::Kind::kLayout, what + ": rank " + std::to_string(rank));
  }
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  std::vector<double> v(static_cast<std::size_t>(n));
  if (n > 0 && H5Dread(dset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, Transfer(), v.data()) < 0) {
    const std::string detail = Hdf5Detail();
    throw RunFileError(RunFileError::Kind::kTruncated,
                       what + ": cannot read data" + (detail.empty() ? "" : " (HDF5: " + detail + ")"));
  }
  if (dims_out) *dims_out = dims;
  return v;
}

// The single value of a scalar (or one-element) numeric dataset.
double ReadOneDouble(hid_t dset, const std::string& what) {
  const std::vector<double> v = ReadDoubles(dset, nullptr, what);
  if (v.size() != 1) {
    throw RunFileError(RunFileError::Kind::kLayout,
                       what + ": expected one value, found " + std::to_string(v.size()));
  }
  return v.front();
}

}  // namespace

// ====================================================================== writer
std::vector<std::string> RunFileWriterOptions::Validate() const {
  std::vector<std::string> errors;
  if (deflate_level < 0 || deflate_level > 9) {
    errors.push_back("output.deflate_level = " + std::to_string(deflate_level) +
                     ": must be in 0..9");
  }
  if (chunk_bytes < 8) {
    errors.push_back("output.chunk_bytes = " + std::to_string(chunk_bytes) + ": must be >= 8");
  }
  return errors;
}

RunFileWriter::RunFileWriter(RunFileWriterOptions options) : options_(options) {
  const auto errors = options_.Validate();
  if (!errors.empty()) throw std::invalid_argument("RunFileWriter: " + errors.front());
}

fs::path TemporaryRunFilePath(const fs::path& final_path, long pid) {
  fs::path p = final_path;
  p += ".tmp." + std::to_string(pid);
  return p;
}

bool IsTemporaryRunFile(const fs::path& path) {
  const std::string name = path.filename().string();
  const std::size_t at = name.rfind(".tmp.");
  if (at == std::string::npos || at + 5 == name.size()) return false;
  return std::all_of(name.begin() + static_cast<std::ptrdiff_t>(at + 5), name.end(),
                     [](char c) { return c >= '0' && c <= '9'; });
}

void RunFileWriter::Write(const fs::path& final_path, const RunFileContent& content) const {
  ValidateContent(content);
  ErrorSilencer silence;
  const fs::path tmp = TemporaryRunFilePath(final_path, static_cast<long>(::getpid()));
  try {
    std::vector<unsigned char> image;
    {
      const std::int64_t failed_closes = t_failed_closes;
      Handle fapl = MakeMemoryFileAccess();
      Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
      Check(file.get(), "creating", tmp.string());
      WriteContent(file.get(), content, options_);
      CheckRc(H5Fflush(file.get(), H5F_SCOPE_LOCAL), "flushing", tmp.string());
      const ssize_t size = H5Fget_file_image(file.get(), nullptr, 0);
      if (size <= 0) FailIo("run file: sizing the image of '" + tmp.string() + "' failed");
      image.resize(static_cast<std::size_t>(size));
      if (H5Fget_file_image(file.get(), image.data(), image.size()) != size)
        FailIo("run file: copying the image of '" + tmp.string() + "' failed");
      if (!file.Close() || t_failed_closes != failed_closes)
        FailIo("run file: building '" + tmp.string() + "' in memory failed");
    }
    WriteFileImage(tmp, image, options_.fsync);
    std::error_code ec;
    fs::rename(tmp, final_path, ec);
    if (ec) {
      throw std::runtime_error("run file: renaming '" + tmp.string() + "' to '" +
                               final_path.string() + "' failed: " + ec.message());
    }
    if (options_.fsync) {
      const fs::path dir = final_path.has_parent_path() ? final_path.parent_path() : fs::path(".");
      FsyncPath(dir, true);
    }
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

// ====================================================================== reader
RunFileReader::RunFileReader(const fs::path& path) : path_(path) {
  ErrorSilencer silence;
  const std::string where = "run file '" + path.string() + "'";
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw RunFileError(RunFileError::Kind::kMissing, where + ": does not exist");
  }
  if (!fs::is_regular_file(path, ec)) {
    throw RunFileError(RunFileError::Kind::kNotHdf5, where + ": is not a regular file");
  }
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw RunFileError(RunFileError::Kind::kNotHdf5,
                       where + ": is not an HDF5 file (no HDF5 signature)");
  }
  Handle fapl = MakeFileAccess();
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get());
  if (file < 0) {
    const std::string detail = Hdf5Detail();
    throw RunFileError(RunFileError::Kind::kTruncated,
                       where + ": cannot be opened: truncated or corrupt (an interrupted write?)" +
                           (detail.empty() ? "" : " (HDF5: " + detail + ")"));
  }
  file_ = file;
  try {
    if (!HasAttr(file, "format_version")) {
      throw RunFileError(RunFileError::Kind::kForeign,
                         where + ": is HDF5 but not a rotorsweep run file (no root attribute "
                                 "format_version)");
    }
    format_version_ = ReadAttrNum<int>(file, "format_version", H5T_NATIVE_INT, where);
    if (format_version_ < 1 || format_version_ > kRunFileFormatVersion) {
      throw RunFileError(RunFileError::Kind::kVersion,
                         where + ": format_version " + std::to_string(format_version_) +
                             " is not supported (this build reads 1.." +
                             std::to_string(kRunFileFormatVersion) + ")");
    }
  } catch (...) {
    H5Fclose(file_);
    file_ = -1;
    throw;
  }
}

RunFileReader::~RunFileReader() {
  if (file_ >= 0) {
    ErrorSilencer silence;
    H5Fclose(file_);
  }
}

RunFileReader::RunFileReader(RunFileReader&& other) noexcept
    : path_(std::move(other.path_)),
      file_(std::exchange(other.file_, -1)),
      format_version_(other.format_version_) {}

RunFileReader& RunFileReader::operator=(RunFileReader&& other) noexcept {
  if (this != &other) {
    if (file_ >= 0) {
      ErrorSilencer silence;
      H5Fclose(file_);
    }
    path_ = std::move(other.path_);
    file_ = std::exchange(other.file_, -1);
    format_version_ = other.format_version_;
  }
  return *this;
}

std::string RunFileReader::CampaignHash() const {
  ErrorSilencer silence;
  return ReadAttrString(file_, "campaign_hash", "run file '" + path_.string() + "'");
}

RunAttributes RunFileReader::ReadAttributes() const {
  ErrorSilencer silence;
  const std::string where = "run file '" + path_.string() + "'";
  RunAttributes a;
  a.tool_version = ReadAttrString(file_, "tool_version", where);
  a.git_revision = ReadAttrString(file_, "git_revision", where);
  a.campaign_hash = ReadAttrString(file_, "campaign_hash", where);
  a.run_id = ReadAttrNum<std::int64_t>(file_, "run_id", H5T_NATIVE_INT64, where);
  a.seed = ReadAttrNum<std::uint64_t>(file_, "seed", H5T_NATIVE_UINT64, where);
  a.status = ReadAttrString(file_, "status", where);
  a.reason = ReadAttrString(file_, "reason", where);
  a.sim_time = ReadAttrNum<double>(file_, "sim_time", H5T_NATIVE_DOUBLE, where);
  a.wall_time = ReadAttrNum<double>(file_, "wall_time", H5T_NATIVE_DOUBLE, where);
  // Every other root attribute: strings and numbers.
  H5O_info_t info;
  if (H5Oget_info2(file_, &info, H5O_INFO_NUM_ATTRS) < 0) {
    throw RunFileError(RunFileError::Kind::kLayout, where + ": cannot list root attributes");
  }
  for (hsize_t i = 0; i < info.num_attrs; ++i) {
    Handle attr(H5Aopen_by_idx(file_, ".", H5_INDEX_NAME, H5_ITER_INC, i, H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose);
    if (!attr.valid()) continue;
    const ssize_t len = H5Aget_name(attr.get(), 0, nullptr);
    std::string name(static_cast<std::size_t>(len), '\0');
    H5Aget_name(attr.get(), static_cast<std::size_t>(len) + 1, name.data());
    if (std::find(std::begin(kReservedRoot), std::end(kReservedRoot), name) !=
        std::end(kReservedRoot)) {
      continue;
    }
    Handle type(H5Aget_type(attr.get()), H5Tclose);
    const H5T_class_t cls = H5Tget_class(type.get());
    if (cls == H5T_STRING) {
      a.extra_strings[name] = ReadStringFrom(attr.get(), type.get(), true, where + " " + name);
    } else if (cls == H5T_FLOAT || cls == H5T_INTEGER) {
      double v = 0;
      if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &v) >= 0) a.extra_doubles[name] = v;
    }
  }
  return a;
}

std::string RunFileReader::ReadScenario() const {
  ErrorSilencer silence;
  Handle d(H5Dopen2(file_, "scenario", H5P_DEFAULT), H5Dclose);
  if (!d.valid()) {
    throw RunFileError(RunFileError::Kind::kLayout,
                       "run file '" + path_.string() + "': dataset /scenario missing");
  }
  Handle t(H5Dget_type(d.get()), H5Tclose);
  return ReadStringFrom(d.get(), t.get(), false, "/scenario");
}

std::map<std::string, InputValue> RunFileReader::ReadInputs() const {
  ErrorSilencer silence;
  Handle g = OpenGroup(file_, "inputs", path_);
  std::map<std::string, InputValue> out;
  for (const std::string& name : ChildNames(g.get())) {
    Handle d(H5Dopen2(g.get(), name.c_str(), H5P_DEFAULT), H5Dclose);
    const std::string where = "/inputs/" + name;
    InputValue in;
    in.name = name;
    in.value = ReadOneDouble(d.get(), where);
    in.unit = ReadAttrStringOr(d.get(), "unit", where);
    in.pointer = ReadAttrStringOr(d.get(), "pointer", where);
    out.emplace(name, std::move(in));
  }
  return out;
}

std::map<std::string, SummaryMetric> RunFileReader::ReadSummary() const {
  ErrorSilencer silence;
  Handle g = OpenGroup(file_, "summary", path_);
  std::map<std::string, SummaryMetric> out;
  for (const std::string& name : ChildNames(g.get())) {
    Handle d(H5Dopen2(g.get(), name.c_str(), H5P_DEFAULT), H5Dclose);
    const std::string where = "/summary/" + name;
    Handle t(H5Dget_type(d.get()), H5Tclose);
    SummaryMetric m;
    m.name = name;
    switch (H5Tget_class(t.get())) {
      case H5T_INTEGER: {
        std::int64_t v = 0;
        if (H5Dread(d.get(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, Transfer(), &v) < 0) {
          throw RunFileError(RunFileError::Kind::kLayout, "cannot read " + where);
        }
        m.value = v;
        break;
      }
      case H5T_STRING:
        m.value = ReadStringFrom(d.get(), t.get(), false, where);
        break;
      default:
        m.value = ReadOneDouble(d.get(), where);
        break;
    }
    m.unit = ReadAttrStringOr(d.get(), "unit", where);
    m.description = ReadAttrStringOr(d.get(), "description", where);
    out.emplace(name, std::move(m));
  }
  return out;
}

std::map<std::string, WarningCounter> RunFileReader::ReadWarnings() const {
  ErrorSilencer silence;
  Handle g = OpenGroup(file_, "warnings", path_);
  std::map<std::string, WarningCounter> out;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const std::string& name : ChildNames(g.get())) {
    Handle d(H5Dopen2(g.get(), name.c_str(), H5P_DEFAULT), H5Dclose);
    const std::string where = "/warnings/" + name;
    WarningCounter w;
    w.name = name;
    if (H5Dread(d.get(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, Transfer(), &w.count) < 0) {
      throw RunFileError(RunFileError::Kind::kLayout, "cannot read " + where);
    }
    w.first_time = ReadAttrDoubleOr(d.get(), "first_time", where, nan);
    w.last_time = ReadAttrDoubleOr(d.get(), "last_time", where, nan);
    out.emplace(name, std::move(w));
  }
  return out;
}

std::vector<EventRecord> RunFileReader::ReadEvents() const {
  ErrorSilencer silence;
  Handle g = OpenGroup(file_, "events", path_);
  Handle dt(H5Dopen2(g.get(), "time", H5P_DEFAULT), H5Dclose);
  Handle dk(H5Dopen2(g.get(), "kind", H5P_DEFAULT), H5Dclose);
  if (!dt.valid() || !dk.valid()) {
    throw RunFileError(RunFileError::Kind::kLayout, "run file '" + path_.string() +
                                                        "': /events/time or /events/kind missing");
  }
  const std::vector<double> times = ReadDoubles(dt.get(), nullptr, "/events/time");
  Handle space(H5Dget_space(dk.get()), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n != static_cast<hssize_t>(times.size())) {
    throw RunFileError(RunFileError::Kind::kLayout, "run file '" + path_.string() +
                                                        "': /events/time and /events/kind differ "
                                                        "in length");
  }
  std::vector<EventRecord> out(times.size());
  if (n > 0) {
    Handle mem = StringType();
    std::vector<char*> kinds(static_cast<std::size_t>(n), nullptr);
    if (H5Dread(dk.get(), mem.get(), H5S_ALL, H5S_ALL, Transfer(), kinds.data()) < 0) {
      throw RunFileError(RunFileError::Kind::kLayout, "cannot read /events/kind");
    }
    for (std::size_t i = 0; i < out.size(); ++i) {
      out[i].time = times[i];
      out[i].kind = kinds[i] ? kinds[i] : "";
    }
    H5Dvlen_reclaim(mem.get(), space.get(), Transfer(), kinds.data());
  }
  return out;
}

std::vector<std::string> RunFileReader::SignalNames() const {
  ErrorSilencer silence;
  Handle g = OpenGroup(file_, "timeseries", path_);
  std::vector<std::string> names = ChildNames(g.get());
  names.erase(std::remove(names.begin(), names.end(), "time"), names.end());
  return names;
}

std::vector<double> RunFileReader::ReadTime() const {
  ErrorSilencer silence;
  Handle g = OpenGroup(file_, "timeseries", path_);
  Handle d(H5Dopen2(g.get(), "time", H5P_DEFAULT), H5Dclose);
  if (!d.valid()) {
    throw RunFileError(RunFileError::Kind::kLayout,
                       "run file '" + path_.string() + "': /timeseries/time missing");
  }
  return ReadDoubles(d.get(), nullptr, "/timeseries/time");
}

TimeSeriesData RunFileReader::ReadTimeSeries(std::string_view name) const {
  ErrorSilencer silence;
  const std::string n(name);
  const std::string where = "/timeseries/" + n;
  Handle g = OpenGroup(file_, "timeseries", path_);
  if (n.empty() || n.find('/') != std::string::npos || H5Lexists(g.get(), n.c_str(), H5P_DEFAULT) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    std::string known;
    for (const std::string& s : SignalNames()) known += (known.empty() ? "" : ", ") + s;
    throw RunFileError(RunFileError::Kind::kLayout, "run file '" + path_.string() + "': no signal '" +
                                                        n + "' (logged: " + known + ")");
  }
  Handle d(H5Dopen2(g.get(), n.c_str(), H5P_DEFAULT), H5Dclose);
  TimeSeriesData ts;
  ts.name = n;
  std::vector<hsize_t> dims;
  ts.values = ReadDoubles(d.get(), &dims, where);
  ts.rows = dims.empty() ? 1 : static_cast<std::int64_t>(dims[0]);
  ts.size = dims.size() == 2 ? static_cast<int>(dims[1]) : 1;
  ts.unit = ReadAttrStringOr(d.get(), "unit", where);
  ts.frame = ReadAttrStringOr(d.get(), "frame", where);
  ts.description = ReadAttrStringOr(d.get(), "description", where);
  return ts;
}

std::int64_t RunFileReader::DroppedRows() const {
  ErrorSilencer silence;
  Handle g = OpenGroup(file_, "timeseries", path_);
  return ReadAttrNum<std::int64_t>(g.get(), "dropped_rows", H5T_NATIVE_INT64, "/timeseries");
}

std::int64_t RunFileReader::DroppedEvents() const {
  ErrorSilencer silence;
  Handle g = OpenGroup(file_, "events", path_);
  return ReadAttrNum<std::int64_t>(g.get(), "dropped", H5T_NATIVE_INT64, "/events");
}

RunFileData ReadRunFile(const fs::path& path, const ReadOptions& options) {
  RunFileReader r(path);
  RunFileData d;
  d.format_version = r.format_version();
  d.attributes = r.ReadAttributes();
  if (options.scenario) d.scenario_json = r.ReadScenario();
  d.inputs = r.ReadInputs();
  d.summary = r.ReadSummary();
  d.warnings = r.ReadWarnings();
  if (options.events) d.events = r.ReadEvents();
  d.signal_names = r.SignalNames();
  if (options.time || !options.timeseries.empty()) d.time = r.ReadTime();
  for (const std::string& name : options.timeseries) d.timeseries.emplace(name, r.ReadTimeSeries(name));
  d.dropped_rows = r.DroppedRows();
  d.dropped_events = r.DroppedEvents();
  return d;
}

ProbeResult ProbeRunFile(const fs::path& path, std::string_view expected_campaign_hash) {
  if (IsTemporaryRunFile(path)) {
    return {false, "'" + path.string() + "' is a temporary file of an unfinished write"};
  }
  try {
    RunFileReader r(path);
    const std::string hash = r.CampaignHash();
    if (hash != expected_campaign_hash) {
      return {false, "run file '" + path.string() + "': campaign hash '" + hash +
                         "' differs from the campaign's '" + std::string(expected_campaign_hash) +
                         "' (written by another campaign)"};
    }
  } catch (const std::exception& e) {
    return {false, e.what()};
  }
  return {true, ""};
}

}  // namespace rotorsweep::output
