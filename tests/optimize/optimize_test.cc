// `rotorsweep optimize` and `rotorsweep worst-case` end to end through the real runner (issue 17):
// a synthetic problem with a known optimum (tests/optimize/synthetic_campaign.json: the mean
// landing distance from a target 2 m North is least with the waypoint near 2 m North), common
// random numbers across evaluations, the fresh verification campaign, resume after kill -9 giving
// the same optimum without re-flying finished evaluations, bad input (exit 2 naming the pointer,
// nothing written), and the worst-case search with its replay. Drives ${RS_BINARY_DIR}/cli/rotorsweep.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Result {
  int code = -1;
  std::string out, err;
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path TestDir(const std::string& name) {
  const fs::path dir = fs::path(RS_BINARY_DIR) / "test-tmp" / "optimize" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

const std::string kBinary = std::string(RS_BINARY_DIR) + "/cli/rotorsweep";
const std::string kSynthetic = std::string(RS_SOURCE_DIR) + "/tests/optimize/synthetic_campaign.json";

Result Run(const std::string& args, const fs::path& cwd) {
  const fs::path out = cwd / ".stdout", err = cwd / ".stderr";
  const std::string cmd = "cd '" + cwd.string() + "' && '" + kBinary + "' " + args + " >'" +
                          out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = Slurp(out);
  r.err = Slurp(err);
  return r;
}

json ReadJson(const fs::path& p) { return json::parse(Slurp(p)); }

std::vector<json> Evaluations(const fs::path& journal) {
  std::vector<json> out;
  std::ifstream in(journal);
  std::string line;
  while (std::getline(in, line)) {
    const json j = json::parse(line, nullptr, false);
    if (j.is_object() && j.value("event", "") == "evaluation") out.push_back(j);
  }
  return out;
}

// plan.csv without the columns of the design variables: the sampled inputs of every run.
std::vector<std::string> PlanRows(const fs::path& dir) {
  std::vector<std::string> rows;
  std::ifstream in(dir / "plan.csv");
  std::string line;
  while (std::getline(in, line)) rows.push_back(line);
  return rows;
}

// The uninterrupted optimisation of the synthetic problem, flown once for the tests that use it.
const fs::path& Uninterrupted() {
  static const fs::path dir = [] {
    const fs::path d = TestDir("uninterrupted");
    const Result r = Run("optimize '" + kSynthetic + "' --out '" + (d / "opt").string() + "' -w 2", d);
    INFO(r.out << r.err);
    REQUIRE(r.code == 0);
    return d / "opt";
  }();
  return dir;
}

}  // namespace

TEST_CASE("optimize finds the known optimum of the synthetic problem through the real runner",
          "[optimize]") {
  // Analytic optimum: the waypoint that puts the mean landing point on the target, 2 m North
  // (no wind; the dispersed mass and navigation drift are zero-mean). COBYLA in 14 evaluations
  // of 4 runs each lands within 0.25 m of it.
  const fs::path out = Uninterrupted();
  const json result = ReadJson(out / "result.json");
  REQUIRE(result.at("optimum").size() == 1);
  const double north = result["optimum"][0].at("value_si").get<double>();
  CHECK(std::abs(north - 2.0) < 0.25);
  CHECK(result["optimum"][0].at("unit") == "m");
  // The start (0.5 m) is worse than the optimum, by about the 1.5 m it is away from it.
  const json& evals = result.at("evaluations");
  REQUIRE(evals.size() >= 4);
  CHECK(evals[0].at("x")[0].get<double>() == Approx(0.5));
  CHECK(evals[0].at("objective").get<double>() > 1.0);
  const double best = evals[result.at("best").get<std::size_t>()].at("objective").get<double>();
  CHECK(best < 0.3);
  // Every evaluation is a campaign directory with N = 4 runs.
  for (const json& e : evals) {
    const fs::path d = out / e.at("dir").get<std::string>();
    CHECK(fs::exists(d / "campaign.json"));
    for (int run = 0; run < 4; ++run)
      CHECK(fs::exists(d / "runs" / (std::string("00000") + std::to_string(run) + ".h5")));
  }
  // The verification campaign flew fresh draws at the optimum and judged it.
  const json& v = result.at("verification");
  CHECK(v.at("runs") == 6);
  CHECK(v.at("done") == 6);
  CHECK(std::isfinite(v.at("objective").get<double>()));
  CHECK(v.at("objective_lower").get<double>() <= v.at("objective").get<double>());
  CHECK(v.at("objective_upper").get<double>() >= v.at("objective").get<double>());
  CHECK(fs::exists(out / "report" / "index.html"));
  const std::string page = Slurp(out / "report" / "index.html");
  CHECK(page.find("<svg") != std::string::npos);
  CHECK(page.find("Verification") != std::string::npos);
}

TEST_CASE("every evaluation flies the same draws (common random numbers), the verification new ones",
          "[optimize]") {
  const fs::path out = Uninterrupted();
  const std::vector<std::string> a = PlanRows(out / "evals" / "000000");
  const std::vector<std::string> b = PlanRows(out / "evals" / "000001");
  const std::vector<std::string> v = PlanRows(out / "verification");
  REQUIRE(a.size() == 5);  // header + 4 runs
  CHECK(a == b);           // the design is an override, not a plan input: identical rows
  REQUIRE(v.size() == 7);
  CHECK(v[1] != a[1]);     // another seed: other draws
  // The two evaluations differ in design, so their scenarios differ.
  const json ca = ReadJson(out / "evals" / "000000" / "campaign.json");
  const json cb = ReadJson(out / "evals" / "000001" / "campaign.json");
  CHECK(ca.at("hash") != cb.at("hash"));
  CHECK(ca["campaign"]["overrides"]["/flight_plan/segments/1/north"] !=
        cb["campaign"]["overrides"]["/flight_plan/segments/1/north"]);
}

TEST_CASE("optimize killed with SIGKILL resumes from its journal to the same optimum without "
          "re-flying finished evaluations", "[optimize]") {
  const fs::path reference = Uninterrupted();
  const fs::path dir = TestDir("killed");
  const fs::path out = dir / "opt";
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::setpgid(0, 0);
    const std::string log = (dir / "first.log").string();
    std::freopen(log.c_str(), "w", stdout);
    std::freopen(log.c_str(), "a", stderr);
    ::execl(kBinary.c_str(), kBinary.c_str(), "optimize", kSynthetic.c_str(), "--out", out.c_str(),
            "-w", "2", static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  // Kill it (and its workers) once three evaluations are journaled and a fourth is flying.
  bool killed = false;
  for (int i = 0; i < 6000 && !killed; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (Evaluations(out / "journal.jsonl").size() >= 3 && fs::exists(out / "evals" / "000003")) {
      ::kill(-pid, SIGKILL);
      ::kill(pid, SIGKILL);
      killed = true;
    }
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  REQUIRE(killed);
  REQUIRE(WIFSIGNALED(status));
  const std::vector<json> before = Evaluations(out / "journal.jsonl");
  REQUIRE(before.size() >= 3);
  std::map<std::string, fs::file_time_type> stamps;
  for (const json& e : before)
    for (const auto& f : fs::directory_iterator(out / e.at("dir").get<std::string>() / "runs"))
      stamps[f.path().string()] = fs::last_write_time(f.path());

  const Result r = Run("optimize '" + kSynthetic + "' --out '" + out.string() + "' -w 2", dir);
  INFO(r.out << r.err << Slurp(dir / "first.log"));
  REQUIRE(r.code == 0);
  // The journaled evaluations were answered from the journal: their run files untouched, each
  // index journaled once.
  CHECK(r.out.find("(journal)") != std::string::npos);
  for (const auto& [path, stamp] : stamps) CHECK(fs::last_write_time(path) == stamp);
  const std::vector<json> after = Evaluations(out / "journal.jsonl");
  for (std::size_t i = 0; i < after.size(); ++i) CHECK(after[i].at("index") == static_cast<int>(i));
  // The same result as the uninterrupted optimisation: same designs, same objectives, same optimum.
  const json a = ReadJson(reference / "result.json"), b = ReadJson(out / "result.json");
  REQUIRE(a.at("evaluations").size() == b.at("evaluations").size());
  for (std::size_t i = 0; i < a["evaluations"].size(); ++i) {
    CHECK(a["evaluations"][i].at("x") == b["evaluations"][i].at("x"));
    CHECK(a["evaluations"][i].at("objective") == b["evaluations"][i].at("objective"));
  }
  CHECK(a.at("optimum") == b.at("optimum"));
  CHECK(a.at("verification").at("objective") == b.at("verification").at("objective"));
}

// The worker processes ("host:pid") that flew the runs of a campaign directory.
static std::set<std::string> Workers(const fs::path& dir) {
  std::set<std::string> out;
  std::ifstream in(dir / "journal.jsonl");
  std::string line;
  while (std::getline(in, line)) {
    const json j = json::parse(line, nullptr, false);
    if (j.is_object() && j.value("event", "") == "started") out.insert(j.at("worker").get<std::string>());
  }
  return out;
}

TEST_CASE("designs DIRECT chooses without each other's values fly in batches through one pool, "
          "with the result of one at a time bit for bit", "[optimize]") {
  const fs::path dir = TestDir("batched");
  const std::string common = " -w 2 --set /optimize/algorithm/name=direct --set /optimize/algorithm/max_evaluations=7"
                             " --set /optimize/verification/runs=2 --set /sampling/runs=2";
  const Result a = Run("optimize '" + kSynthetic + "' --out '" + (dir / "batched").string() + "'" + common, dir);
  INFO(a.out << a.err);
  REQUIRE(a.code == 0);
  const Result b = Run("optimize '" + kSynthetic + "' --out '" + (dir / "one").string() + "'" + common +
                           " --set /optimize/batch=1", dir);
  INFO(b.out << b.err);
  REQUIRE(b.code == 0);
  const json ra = ReadJson(dir / "batched" / "result.json"), rb = ReadJson(dir / "one" / "result.json");
  // The same designs in the same order, the same objectives and optimum, bit for bit.
  REQUIRE(ra.at("evaluations").size() == rb.at("evaluations").size());
  REQUIRE(ra["evaluations"].size() == 7);
  for (std::size_t i = 0; i < ra["evaluations"].size(); ++i) {
    CHECK(ra["evaluations"][i].at("x") == rb["evaluations"][i].at("x"));
    CHECK(ra["evaluations"][i].at("objective") == rb["evaluations"][i].at("objective"));
  }
  CHECK(ra.at("optimum") == rb.at("optimum"));
  CHECK(ra.at("verification").at("objective") == rb.at("verification").at("objective"));
  // Batched: DIRECT's trisections flew together, and no design was speculated in vain.
  std::map<int, std::vector<std::string>> batches;
  for (const json& e : ra["evaluations"]) batches[e.at("batch").get<int>()].push_back(e.at("dir").get<std::string>());
  std::size_t largest = 0;
  for (const auto& [first, dirs] : batches) largest = std::max(largest, dirs.size());
  CHECK(largest >= 2);
  CHECK(batches.size() < ra["evaluations"].size());
  CHECK(ra.at("speculated_unused") == 0);
  for (const json& e : rb["evaluations"]) CHECK(e.at("batch_size") == 1);
  // One pool per batch: the runs of all its evaluations were flown by the same two worker
  // processes (one at a time, each evaluation forks its own).
  for (const auto& [first, dirs] : batches) {
    if (dirs.size() < 2) continue;
    std::set<std::string> workers;
    for (const std::string& d : dirs) {
      const std::set<std::string> w = Workers(dir / "batched" / d);
      workers.insert(w.begin(), w.end());
    }
    CHECK(workers.size() <= 2);
  }
}

TEST_CASE("optimize and worst-case refuse bad input with exit 2, the pointer and nothing written",
          "[optimize]") {
  const fs::path dir = TestDir("bad");
  const std::string out = (dir / "never").string();
  struct Case {
    std::string args, pointer, words;
  };
  const std::vector<Case> cases = {
      {"--set /optimize/design/0/pointer=/vehicle/rotors/0/nothing", "/optimize/design/0/pointer",
       "names no scenario option"},
      {"--set '/optimize/design/0/lower=1 kg'", "/optimize/design/0/lower", "length"},
      {"--set '/optimize/design/0/upper=-1 m'", "/optimize/design/0/upper", "must be > lower"},
      {"--set /optimize/algorithm/name=newton", "/optimize/algorithm/name", "cobyla"},
      {"--set /optimize/objective/metric=enrgy", "/optimize/objective/metric", "unknown metric"},
      {"--set /optimize/design/0/pointer=/vehicle/fuselage/mass", "/optimize/design/0/pointer",
       "dispersed"},
      {"--set '/optimize/constraints=[{\"name\":\"c\",\"metric\":\"max_height_agl\",\"kind\":\"max\","
       "\"threshold\":\"2 m\"}]' --set /optimize/algorithm/name=bobyqa",
       "/optimize/algorithm/name", "takes no constraints"},
  };
  for (const Case& c : cases) {
    const Result r = Run("optimize '" + kSynthetic + "' --out '" + out + "' " + c.args, dir);
    INFO(c.args << "\n" << r.out << r.err);
    CHECK(r.code == 2);
    CHECK(r.err.find(c.pointer) != std::string::npos);
    CHECK(r.err.find(c.words) != std::string::npos);
    CHECK(!fs::exists(out));
  }
  // worst-case: an input that is not dispersed, and a campaign without the section.
  Result r = Run("worst-case '" + kSynthetic + "' --out '" + out +
                     "' --set '/worst_case={\"metric\":\"landing_distance\",\"inputs\":[\"/vehicle/rotors/0/speed\"]}'",
                 dir);
  INFO(r.err);
  CHECK(r.code == 2);
  CHECK(r.err.find("/worst_case/inputs/0") != std::string::npos);
  r = Run("worst-case '" + kSynthetic + "' --out '" + out + "'", dir);
  CHECK(r.code == 2);
  CHECK(r.err.find("/worst_case") != std::string::npos);
  CHECK(!fs::exists(out));
}

TEST_CASE("worst-case finds the largest landing distance inside the dispersions and replays it",
          "[optimize]") {
  const fs::path dir = TestDir("worst");
  const fs::path out = dir / "wc";
  // The mass dispersed in grams (normal, 1500 g ± 30 g: the synthetic campaign's 2 % of 1.5 kg), so
  // the worst case's inputs must come back in grams.
  const Result r = Run("worst-case '" + kSynthetic + "' --out '" + out.string() +
                           "' -w 2 --set '/worst_case={\"metric\":\"landing_distance\",\"sense\":\"maximize\","
                           "\"screening_levels\":3,\"local\":{\"max_evaluations\":6}}'"
                           " --set '/dispersions=[{\"pointer\":\"/vehicle/fuselage/mass\",\"distribution\":"
                           "\"normal\",\"mean\":\"1500 g\",\"stddev\":\"30 g\"},{\"pointer\":"
                           "\"/navigation/velocity_random_walk\",\"distribution\":\"uniform\",\"min\":0.001,"
                           "\"max\":0.003}]'",
                       dir);
  INFO(r.out << r.err);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("not a proof") != std::string::npos);
  const json result = ReadJson(out / "result.json");
  const double worst = result.at("value").get<double>();
  // The worst is at least as bad as every point flown (screening grid included).
  for (const json& e : result.at("evaluations"))
    if (e.at("value").is_number()) CHECK(e["value"].get<double>() <= worst);
  REQUIRE(result.at("inputs").size() == 2);
  for (const json& in : result.at("inputs")) {
    CHECK(in.at("value").get<double>() >= in.at("lower").get<double>());
    CHECK(in.at("value").get<double>() <= in.at("upper").get<double>());
  }
  // Mass: normal, 2 % of 1.5 kg: searched over its central 99.73 % (±3 sigma); the navigation
  // random walk: uniform, its support.
  const json& mass = result["inputs"][0].at("pointer") == "/vehicle/fuselage/mass" ? result["inputs"][0]
                                                                                    : result["inputs"][1];
  CHECK(mass.at("lower").get<double>() == Approx(1.5 * (1 - 3 * 0.02)).epsilon(1e-3));
  CHECK(mass.at("upper").get<double>() == Approx(1.5 * (1 + 3 * 0.02)).epsilon(1e-3));
  CHECK(mass.at("interval") == "probability_region");
  // Shown in the unit the campaign wrote (g), SI kept beside it; printed in grams too.
  CHECK(mass.at("unit") == "kg");
  CHECK(mass.at("shown").at("unit") == "g");
  CHECK(mass["shown"].at("value").get<double>() == Approx(1000 * mass.at("value").get<double>()));
  CHECK(mass["shown"].at("lower").get<double>() == Approx(1000 * mass.at("lower").get<double>()));
  CHECK(r.out.find("/vehicle/fuselage/mass = 1") != std::string::npos);
  CHECK(r.out.find(" g  (searched 14") != std::string::npos);
  CHECK(result.at("shown").at("unit") == "m");
  // BOBYQA's 2n + 1 = 5 initial points do not depend on each other's values: one batch.
  int largest = 0;
  for (const json& e : result.at("evaluations"))
    if (e.at("phase") == "local") largest = std::max(largest, e.at("batch_size").get<int>());
  CHECK(largest == 5);
  CHECK(result.at("speculated_unused") == 0);
  // The replay flies the same inputs with every signal logged: the same landing distance.
  CHECK(result.at("replay").at("value").get<double>() == Approx(worst).margin(1e-9));
  CHECK(fs::exists(out / "worst" / "runs" / "000000.h5"));
  CHECK(Slurp(out / "report" / "index.html").find("not a proof") != std::string::npos);
}
