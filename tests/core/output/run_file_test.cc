// Run file: write -> read round trip of every section, atomic replacement, and clear errors for
// missing, truncated, foreign and other-campaign files.
#include "core/output/run_file.h"

#include <hdf5.h>
#include <dlfcn.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

// Fault injection for the run-file writer's test: this executable's pwrite() interposes libc's for
// libhdf5 (the sec2 driver writes with pwrite), counts the writes and fails the g_pwrite_fail-th.
namespace {
std::atomic<int> g_pwrite_count{0};
std::atomic<int> g_pwrite_fail{-1};
}  // namespace
extern "C" ssize_t pwrite(int fd, const void* buf, size_t count, off_t offset) {
  using Real = ssize_t (*)(int, const void*, size_t, off_t);
  static const Real real = reinterpret_cast<Real>(dlsym(RTLD_NEXT, "pwrite"));
  if (g_pwrite_count.fetch_add(1) == g_pwrite_fail.load()) {
    errno = ENOSPC;
    return -1;
  }
  return real(fd, buf, count, offset);
}

namespace rotorsweep::output {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::path(RS_BINARY_DIR) / "test-tmp" / "output" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

struct Fixture {
  double p_WB[3] = {0, 0, 0};
  double thrust = 0;
  SignalTable table;
  std::unique_ptr<Logger> log;
  RunFileContent content;

  explicit Fixture(std::int64_t rows = 50) {
    table.Add({"body.p_WB", "m", "W", 3, "position of the body origin from the world origin"}, p_WB);
    table.Add({"rotor0.thrust", "N", "", 1, "rotor thrust along -z_H"}, &thrust);
    log = std::make_unique<Logger>(table, table.Select({"*"}),
                                   LoggerOptions{.capacity_rows = 100, .event_capacity = 8},
                                   std::vector<std::string>{"takeoff", "touchdown"},
                                   std::vector<std::string>{"inflow_not_converged", "nan_state"});
    for (std::int64_t k = 0; k < rows; ++k) {
      const double t = 0.01 * static_cast<double>(k);
      p_WB[0] = std::sin(t);
      p_WB[1] = std::cos(t);
      p_WB[2] = -t;
      thrust = 17.5 + t;
      log->Record(t);
    }
    log->AddEvent(0.0, 0);
    log->AddEvent(0.42, 1);
    log->CountWarning(0.1, 0);
    log->CountWarning(0.3, 0);

    RunAttributes& a = content.attributes;
    a.tool_version = "0.1.0-test";
    a.git_revision = "abc1234";
    a.campaign_hash = "sha256:feedbeef";
    a.run_id = 42;
    a.seed = 18446744073709551557ull;  // needs all 64 bits
    a.status = "landed";
    a.reason = "touchdown detected at t = 0.42 s";
    a.sim_time = 0.49;
    a.wall_time = 1.25;
    a.extra_strings["host"] = "node07";
    a.extra_doubles["rtf"] = 35.5;
    content.scenario_json = R"({"vehicle": {"mass": 1.8}, "note": "Jezero \u00e9"})";
    content.inputs = {{"wind_speed", 4.5, "m/s", "/environment/wind/speed"},
                      {"mass", 1.83, "kg", "/vehicle/mass"}};
    content.summary = {{"landing.north", 1.25, "m", "north landing offset from target"},
                       {"touchdown_count", std::int64_t{3}, "1", "number of foot contacts"},
                       {"final_mode", std::string("landed"), "", "flight plan mode at the end"}};
    content.log = log.get();
    content.warnings = {{"contact.penetration", 2, 0.40, 0.45}};
  }
};

TEST_CASE("Run file: write then read round-trips every section exactly") {
  const fs::path dir = FreshDir("roundtrip");
  Fixture f;
  const fs::path path = dir / "000042.h5";
  RunFileWriter().Write(path, f.content);
  REQUIRE(fs::exists(path));

  ReadOptions opt;
  opt.timeseries = {"body.p_WB", "rotor0.thrust"};
  const RunFileData d = ReadRunFile(path, opt);
  CHECK(d.format_version == 1);
  const RunAttributes& a = d.attributes;
  CHECK(a.tool_version == "0.1.0-test");
  CHECK(a.git_revision == "abc1234");
  CHECK(a.campaign_hash == "sha256:feedbeef");
  CHECK(a.run_id == 42);
  CHECK(a.seed == 18446744073709551557ull);
  CHECK(a.status == "landed");
  CHECK(a.reason == "touchdown detected at t = 0.42 s");
  CHECK(a.sim_time == 0.49);
  CHECK(a.wall_time == 1.25);
  CHECK(a.extra_strings.at("host") == "node07");
  CHECK(a.extra_doubles.at("rtf") == 35.5);
  CHECK(a.extra_strings.size() == 1);
  CHECK(a.extra_doubles.size() == 1);
  CHECK(d.scenario_json == f.content.scenario_json);

  REQUIRE(d.inputs.size() == 2);
  CHECK(d.inputs.at("wind_speed").value == 4.5);
  CHECK(d.inputs.at("wind_speed").unit == "m/s");
  CHECK(d.inputs.at("wind_speed").pointer == "/environment/wind/speed");
  REQUIRE(d.summary.size() == 3);
  CHECK(std::get<double>(d.summary.at("landing.north").value) == 1.25);
  CHECK(d.summary.at("landing.north").unit == "m");
  CHECK(d.summary.at("landing.north").description == "north landing offset from target");
  CHECK(std::get<std::int64_t>(d.summary.at("touchdown_count").value) == 3);
  CHECK(std::get<std::string>(d.summary.at("final_mode").value) == "landed");

  REQUIRE(d.warnings.size() == 3);
  CHECK(d.warnings.at("inflow_not_converged").count == 2);
  CHECK(d.warnings.at("inflow_not_converged").first_time == 0.1);
  CHECK(d.warnings.at("inflow_not_converged").last_time == 0.3);
  CHECK(d.warnings.at("nan_state").count == 0);
  CHECK(std::isnan(d.warnings.at("nan_state").first_time));
  CHECK(d.warnings.at("contact.penetration").last_time == 0.45);

  REQUIRE(d.events.size() == 2);
  CHECK(d.events[1].kind == "touchdown");
  CHECK(d.events[1].time == 0.42);
  CHECK(d.dropped_rows == 0);
  CHECK(d.dropped_events == 0);

  CHECK(d.signal_names == std::vector<std::string>{"body.p_WB", "rotor0.thrust"});
  REQUIRE(d.time.size() == 50);
  CHECK(d.time[49] == 0.01 * 49);
  const TimeSeriesData& p = d.timeseries.at("body.p_WB");
  CHECK(p.rows == 50);
  CHECK(p.size == 3);
  CHECK(p.unit == "m");
  CHECK(p.frame == "W");
  CHECK(p.description == "position of the body origin from the world origin");
  REQUIRE(p.values.size() == 150);
  for (int k = 0; k < 50; ++k) {
    CHECK(p.values[3 * k + 0] == f.log->series(0)[3 * k + 0]);
    CHECK(p.values[3 * k + 2] == -0.01 * k);
  }
  const TimeSeriesData& th = d.timeseries.at("rotor0.thrust");
  CHECK(th.size == 1);
  CHECK(th.values[10] == 17.5 + 0.1);
  CHECK(th.unit == "N");

  RunFileReader r(path);
  CHECK_THROWS_WITH(r.ReadTimeSeries("rotor1.thrust"), Catch::Contains("no signal 'rotor1.thrust'") &&
                                                           Catch::Contains("rotor0.thrust"));
  // Nothing but the final file is left in the folder.
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);
}

TEST_CASE("Run file: a run without a logger or with zero rows writes empty, readable groups") {
  const fs::path dir = FreshDir("empty");
  Fixture f(0);
  RunFileWriter().Write(dir / "a.h5", f.content);
  const RunFileData d = ReadRunFile(dir / "a.h5", {.time = true, .timeseries = {"body.p_WB"}});
  CHECK(d.time.empty());
  CHECK(d.timeseries.at("body.p_WB").values.empty());
  CHECK(d.timeseries.at("body.p_WB").size == 3);

  RunFileContent bare;
  bare.attributes.campaign_hash = "h";
  bare.attributes.status = "failed";
  RunFileWriter().Write(dir / "b.h5", bare);
  const RunFileData b = ReadRunFile(dir / "b.h5", {.time = true});
  CHECK(b.signal_names.empty());
  CHECK(b.events.empty());
  CHECK(b.summary.empty());
  CHECK(b.attributes.status == "failed");
  CHECK_FALSE(b.attributes.tool_version.empty());  // defaulted to this build's version
}

TEST_CASE("Run file: without the time series the events and the logger's warnings are still written") {
  // A campaign's `outputs.timeseries: none` must not lose the touchdown or fault events.
  const fs::path dir = FreshDir("no_series");
  Fixture f;
  f.content.timeseries = false;
  RunFileWriter().Write(dir / "a.h5", f.content);
  const RunFileData d = ReadRunFile(dir / "a.h5", {.time = true});
  CHECK(d.time.empty());
  CHECK(d.signal_names.empty());
  REQUIRE(d.events.size() == 2);
  CHECK(d.events[1].kind == "touchdown");
  CHECK(d.events[1].time == 0.42);
  REQUIRE(d.warnings.size() == 3);
  CHECK(d.warnings.at("inflow_not_converged").count == 2);
  CHECK(d.warnings.at("contact.penetration").count == 2);
}

TEST_CASE("Run file: dropped rows beyond logger capacity are recorded in the file") {
  const fs::path dir = FreshDir("dropped");
  Fixture f(130);  // capacity is 100
  RunFileWriter().Write(dir / "a.h5", f.content);
  const RunFileData d = ReadRunFile(dir / "a.h5", {.time = true});
  CHECK(d.time.size() == 100);
  CHECK(d.dropped_rows == 30);
}

TEST_CASE("Run file: bad content is rejected before anything is written") {
  const fs::path dir = FreshDir("bad");
  Fixture f;
  RunFileContent c = f.content;
  c.summary.push_back(c.summary.front());
  CHECK_THROWS_WITH(RunFileWriter().Write(dir / "a.h5", c), Catch::Contains("appears twice"));
  c = f.content;
  c.inputs[0].name = "environment/wind";
  CHECK_THROWS_WITH(RunFileWriter().Write(dir / "a.h5", c), Catch::Contains("contains '/'"));
  c = f.content;
  c.attributes.extra_strings["status"] = "x";
  CHECK_THROWS_WITH(RunFileWriter().Write(dir / "a.h5", c), Catch::Contains("reserved"));
  c = f.content;
  c.warnings.push_back({"nan_state", 1, 0, 0});  // clashes with a logger warning
  CHECK_THROWS_AS(RunFileWriter().Write(dir / "a.h5", c), std::invalid_argument);
  CHECK_THROWS_AS(RunFileWriter({.deflate_level = 11}), std::invalid_argument);
  CHECK(fs::is_empty(dir));
}

TEST_CASE("Run file: a failed write throws and leaves no temporary file behind") {
  const fs::path dir = FreshDir("failed");
  Fixture f;
  // The final name is a non-empty directory: the rename fails after the file is complete.
  fs::create_directories(dir / "000001.h5" / "occupied");
  CHECK_THROWS_WITH(RunFileWriter().Write(dir / "000001.h5", f.content), Catch::Contains("renaming"));
  for (const auto& e : fs::directory_iterator(dir)) CHECK_FALSE(IsTemporaryRunFile(e.path()));
  // A folder that does not exist.
  CHECK_THROWS_AS(RunFileWriter().Write(dir / "nope" / "a.h5", f.content), std::runtime_error);
}

TEST_CASE("Run file: any one failed write (disk full) is an error, never a final file with missing data") {
  // A disk that fills and frees space again mid-write makes one write fail and later ones succeed.
  // The pwrite() above fails exactly the n-th write of a Write with ENOSPC; a 300 kB scenario makes
  // the file several writes long, so failures after successful writes are covered.
  const fs::path dir = FreshDir("one_failed_write");
  Fixture f;
  f.content.scenario_json = "{\"note\": \"" + std::string(300000, 'x') + "\"}";
  g_pwrite_count = 0;
  g_pwrite_fail = -1;
  RunFileWriter().Write(dir / "reference.h5", f.content);
  const int writes = g_pwrite_count.load();
  REQUIRE(writes >= 3);  // the interposed pwrite() does see the writer's writes
  for (int n = 0; n < writes; ++n) {
    INFO("write " << n << " of " << writes << " fails");
    const fs::path path = dir / ("fail_" + std::to_string(n) + ".h5");
    g_pwrite_count = 0;
    g_pwrite_fail = n;
    CHECK_THROWS_WITH(RunFileWriter().Write(path, f.content), Catch::Contains("No space left"));
    g_pwrite_fail = -1;
    CHECK_FALSE(fs::exists(path));
  }
  for (const auto& e : fs::directory_iterator(dir)) CHECK_FALSE(IsTemporaryRunFile(e.path()));
  // The writer is usable again at once (nothing of the failed files is left open in HDF5).
  RunFileWriter().Write(dir / "again.h5", f.content);
  CHECK(ReadRunFile(dir / "again.h5").scenario_json == f.content.scenario_json);
}

TEST_CASE("Run file: a link or a leftover at the temporary name is replaced, never written through "
          "(issue 15 item 2)") {
  const fs::path dir = FreshDir("tmp_link");
  Fixture f;
  const fs::path victim = dir / "victim.txt";
  { std::ofstream(victim) << "keep me"; }
  const fs::path final_path = dir / "000003.h5";
  const fs::path tmp = TemporaryRunFilePath(final_path, static_cast<long>(::getpid()));
  fs::create_symlink(victim, tmp);
  RunFileWriter().Write(final_path, f.content);
  std::ifstream in(victim);
  const std::string kept((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(kept == "keep me");
  CHECK_FALSE(fs::is_symlink(final_path));
  CHECK(ReadRunFile(final_path).scenario_json == f.content.scenario_json);
  CHECK_FALSE(fs::exists(fs::symlink_status(tmp)));
  // A stale regular file of a killed writer with the same pid is replaced too.
  { std::ofstream(tmp) << "half a file"; }
  RunFileWriter().Write(final_path, f.content);
  CHECK(ReadRunFile(final_path).scenario_json == f.content.scenario_json);
  CHECK_FALSE(fs::exists(tmp));
}

TEST_CASE("Run file: temporary names are recognised and never probed as a finished run") {
  CHECK(TemporaryRunFilePath("runs/000042.h5", 1234) == fs::path("runs/000042.h5.tmp.1234"));
  CHECK(IsTemporaryRunFile("runs/000042.h5.tmp.1234"));
  CHECK_FALSE(IsTemporaryRunFile("runs/000042.h5"));
  CHECK_FALSE(IsTemporaryRunFile("runs/000042.h5.tmp."));
  CHECK_FALSE(IsTemporaryRunFile("runs/000042.h5.tmp.12a"));

  const fs::path dir = FreshDir("leftover");
  Fixture f;
  // A complete file under a temporary name (a writer killed between close and rename).
  RunFileWriter().Write(dir / "000007.h5", f.content);
  fs::rename(dir / "000007.h5", TemporaryRunFilePath(dir / "000007.h5", 999));
  const ProbeResult final_probe = ProbeRunFile(dir / "000007.h5", "sha256:feedbeef");
  CHECK_FALSE(final_probe.ok);
  CHECK_THAT(final_probe.reason, Catch::Contains("does not exist"));
  const ProbeResult tmp_probe =
      ProbeRunFile(TemporaryRunFilePath(dir / "000007.h5", 999), "sha256:feedbeef");
  CHECK_FALSE(tmp_probe.ok);
  CHECK_THAT(tmp_probe.reason, Catch::Contains("temporary"));
}

TEST_CASE("Run file: a writer killed mid-rewrite never leaves a corrupt file under the final name") {
  const fs::path dir = FreshDir("killed");
  const fs::path path = dir / "000003.h5";
  Fixture f(100);
  RunFileWriter().Write(path, f.content);  // an earlier, complete file of the same run
  for (int trial = 0; trial < 6; ++trial) {
    const pid_t child = fork();
    REQUIRE(child >= 0);
    if (child == 0) {
      // Rewrite the same run over and over until killed (a rerun replaces the file). No fsync:
      // it would make the kill land mostly in fsync, after the file is complete; atomicity
      // against a killed process comes from the rename alone.
      try {
        const RunFileWriter writer({.fsync = false});
        for (;;) writer.Write(path, f.content);
      } catch (...) {
        _exit(3);
      }
    }
    // Kill while the child is inside a write: once its temporary file exists (up to 2 s), after a
    // delay that differs per trial so the kill lands at different stages of the write.
    const fs::path tmp = TemporaryRunFilePath(path, child);
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (!fs::exists(tmp) && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
    std::this_thread::sleep_for(std::chrono::microseconds(150 * trial));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    REQUIRE(WIFSIGNALED(status));
    const ProbeResult p = ProbeRunFile(path, "sha256:feedbeef");
    INFO(p.reason);
    // The final name always holds a complete file (the earlier one or a finished rewrite).
    CHECK(p.ok);
    if (p.ok) {
      const RunFileData d = ReadRunFile(path, {.timeseries = {"body.p_WB"}});
      CHECK(d.timeseries.at("body.p_WB").rows == 100);
    }
  }
  // Anything a killed writer left behind besides the run file is recognisably temporary.
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path() != path) CHECK(IsTemporaryRunFile(e.path()));
  }
}

TEST_CASE("Run file: missing, foreign, truncated and newer-version files give clear errors") {
  const fs::path dir = FreshDir("errors");
  auto kind_of = [](const fs::path& p) {
    try {
      RunFileReader r(p);
    } catch (const RunFileError& e) {
      return e.kind();
    }
    FAIL("opened " << p);
    return RunFileError::Kind::kLayout;
  };
  CHECK(kind_of(dir / "none.h5") == RunFileError::Kind::kMissing);
  CHECK_THROWS_WITH(RunFileReader(dir / "none.h5"), Catch::Contains("does not exist"));

  std::ofstream(dir / "text.h5") << "this is not HDF5\n";
  CHECK(kind_of(dir / "text.h5") == RunFileError::Kind::kNotHdf5);
  CHECK_THROWS_WITH(RunFileReader(dir / "text.h5"), Catch::Contains("not an HDF5 file"));

  // An HDF5 file without our root attribute.
  {
    const hid_t file = H5Fcreate((dir / "foreign.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const hid_t g = H5Gcreate2(file, "data", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(g);
    H5Fclose(file);
  }
  CHECK(kind_of(dir / "foreign.h5") == RunFileError::Kind::kForeign);
  CHECK_THROWS_WITH(RunFileReader(dir / "foreign.h5"), Catch::Contains("not a rotorsweep run file"));

  // Truncated to half: opens as a clear "truncated" error, not a crash or garbage.
  Fixture f(100);
  RunFileWriter().Write(dir / "half.h5", f.content);
  fs::resize_file(dir / "half.h5", fs::file_size(dir / "half.h5") / 2);
  CHECK(kind_of(dir / "half.h5") == RunFileError::Kind::kTruncated);
  CHECK_THROWS_WITH(RunFileReader(dir / "half.h5"), Catch::Contains("truncated"));
  CHECK_THROWS_AS(ReadRunFile(dir / "half.h5"), RunFileError);
  // Truncated into the superblock.
  RunFileWriter().Write(dir / "cut40.h5", f.content);
  fs::resize_file(dir / "cut40.h5", 40);
  const auto cut = kind_of(dir / "cut40.h5");
  CHECK((cut == RunFileError::Kind::kTruncated || cut == RunFileError::Kind::kNotHdf5));

  // A file from a newer layout.
  RunFileWriter().Write(dir / "v2.h5", f.content);
  {
    const hid_t file = H5Fopen((dir / "v2.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t a = H5Aopen(file, "format_version", H5P_DEFAULT);
    const int two = 2;
    H5Awrite(a, H5T_NATIVE_INT, &two);
    H5Aclose(a);
    H5Fclose(file);
  }
  CHECK(kind_of(dir / "v2.h5") == RunFileError::Kind::kVersion);
  CHECK_THROWS_WITH(RunFileReader(dir / "v2.h5"), Catch::Contains("format_version 2"));
}

TEST_CASE("ProbeRunFile: done only if the file opens and carries the campaign hash") {
  const fs::path dir = FreshDir("probe");
  Fixture f;
  RunFileWriter().Write(dir / "000000.h5", f.content);
  const ProbeResult good = ProbeRunFile(dir / "000000.h5", "sha256:feedbeef");
  CHECK(good.ok);
  CHECK(good.reason.empty());
  const ProbeResult other = ProbeRunFile(dir / "000000.h5", "sha256:0ther");
  CHECK_FALSE(other.ok);
  CHECK_THAT(other.reason, Catch::Contains("campaign hash") && Catch::Contains("feedbeef"));
  CHECK_FALSE(ProbeRunFile(dir / "000001.h5", "sha256:feedbeef").ok);
  RunFileWriter().Write(dir / "000002.h5", f.content);
  fs::resize_file(dir / "000002.h5", fs::file_size(dir / "000002.h5") / 2);
  const ProbeResult cut = ProbeRunFile(dir / "000002.h5", "sha256:feedbeef");
  CHECK_FALSE(cut.ok);
  CHECK_THAT(cut.reason, Catch::Contains("truncated"));
}

TEST_CASE("Run file: HDF5 errors are not printed to stderr by the reader", "[stderr]") {
  // Redirect stderr to a file around a failing open and require it to stay empty.
  const fs::path dir = FreshDir("quiet");
  std::ofstream(dir / "junk.h5") << std::string(4096, 'x');
  Fixture f;
  RunFileWriter().Write(dir / "half.h5", f.content);
  fs::resize_file(dir / "half.h5", fs::file_size(dir / "half.h5") / 2);
  std::fflush(stderr);
  const int saved = dup(2);
  FILE* sink = std::fopen((dir / "stderr.txt").c_str(), "w");
  dup2(fileno(sink), 2);
  CHECK_THROWS_AS(RunFileReader(dir / "junk.h5"), RunFileError);
  CHECK_THROWS_AS(RunFileReader(dir / "half.h5"), RunFileError);
  CHECK_FALSE(ProbeRunFile(dir / "half.h5", "x").ok);
  std::fflush(stderr);
  dup2(saved, 2);
  close(saved);
  std::fclose(sink);
  CHECK(fs::file_size(dir / "stderr.txt") == 0);
}

TEST_CASE("Run file: several threads read the same files at once without errors") {
  // reduce reads runs with TBB; HDF5 (thread-safe build) serialises calls, and the error-printing
  // switch is per thread, so concurrent readers and failing opens must not disturb each other.
  const fs::path dir = FreshDir("threads");
  Fixture f;
  RunFileWriter().Write(dir / "a.h5", f.content);
  std::ofstream(dir / "junk.h5") << "junk";
  std::atomic<int> good{0}, clear_errors{0};
  auto work = [&] {
    for (int i = 0; i < 20; ++i) {
      const RunFileData d = ReadRunFile(dir / "a.h5", {.timeseries = {"body.p_WB"}});
      if (d.timeseries.at("body.p_WB").values.size() == 150 && d.attributes.run_id == 42) ++good;
      try {
        RunFileReader r(dir / "junk.h5");
      } catch (const RunFileError& e) {
        if (e.kind() == RunFileError::Kind::kNotHdf5) ++clear_errors;
      }
    }
  };
  std::thread t1(work), t2(work), t3(work);
  t1.join();
  t2.join();
  t3.join();
  CHECK(good == 60);
  CHECK(clear_errors == 60);
}

// Timing figure for the report: 20 summary metrics, 30 signals × 5,000 rows. Hidden tag: run
// with `rs_output_run_file_test "[.bench]"`.
TEST_CASE("Run file: write time of a typical run file", "[.bench]") {
  const fs::path dir = FreshDir("bench");
  std::vector<double> storage(30 * 3, 0.0);
  SignalTable table;
  for (int i = 0; i < 30; ++i) {
    const int size = i < 10 ? 3 : 1;
    table.Add({"sig" + std::to_string(i) + ".value", "m", size == 3 ? "W" : "", size, "bench"},
              &storage[static_cast<std::size_t>(3 * i)]);
  }
  Logger log(table, table.Select({"*"}), {.capacity_rows = 5000});
  for (int k = 0; k < 5000; ++k) {
    const double t = 0.002 * k;
    for (std::size_t j = 0; j < storage.size(); ++j) {
      storage[j] = std::sin(t * (1.0 + 0.1 * static_cast<double>(j))) * (1.0 + static_cast<double>(j));
    }
    log.Record(t);
  }
  RunFileContent c;
  c.attributes.campaign_hash = "bench";
  c.scenario_json = std::string(20000, ' ');
  for (int i = 0; i < 20; ++i) c.summary.push_back({"m" + std::to_string(i), 0.5 * i, "m", "metric"});
  for (int i = 0; i < 10; ++i) c.inputs.push_back({"in" + std::to_string(i), 1.0 * i, "1", "/x"});
  c.log = &log;
  struct Variant {
    int level;
    bool shuffle;
    bool sync;
  };
  for (const Variant v : {Variant{4, true, true}, Variant{4, true, false}, Variant{1, true, false},
                          Variant{4, false, false}, Variant{0, false, false}}) {
    {
      const int level = v.level;
      const bool sync = v.sync;
      RunFileWriter w({.deflate_level = level, .shuffle = v.shuffle, .fsync = sync});
      std::vector<double> ms;
      for (int rep = 0; rep < 15; ++rep) {
        const auto t0 = std::chrono::steady_clock::now();
        w.Write(dir / "run.h5", c);
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      }
      std::sort(ms.begin(), ms.end());
      std::printf("deflate %d shuffle %d fsync %d: median %.2f ms, min %.2f ms, file %.0f kB\n",
                  level, v.shuffle, sync,
                  ms[ms.size() / 2], ms.front(), fs::file_size(dir / "run.h5") / 1e3);
    }
  }
  {
    RunFileContent meta = c;
    meta.log = nullptr;
    const auto t0 = std::chrono::steady_clock::now();
    for (int rep = 0; rep < 15; ++rep) RunFileWriter({.fsync = false}).Write(dir / "meta.h5", meta);
    std::printf("metadata only (20 summary, 10 inputs, no series), no fsync: %.2f ms\n",
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / 15);
  }
  const auto t0 = std::chrono::steady_clock::now();
  for (int rep = 0; rep < 50; ++rep) CHECK(ProbeRunFile(dir / "run.h5", "bench").ok);
  std::printf("probe: %.3f ms\n",
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / 50);
  const auto t1 = std::chrono::steady_clock::now();
  ReadOptions all;
  for (int i = 0; i < 30; ++i) all.timeseries.push_back("sig" + std::to_string(i) + ".value");
  for (int rep = 0; rep < 10; ++rep) CHECK(ReadRunFile(dir / "run.h5", all).timeseries.size() == 30);
  std::printf("read all: %.3f ms\n",
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count() / 10);
}

}  // namespace
}  // namespace rotorsweep::output
