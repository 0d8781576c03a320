// The campaign directory's layout library (campaigns/layout/): the atomic writer's guarantees
// (unique O_EXCL|O_NOFOLLOW temporary, rename, nothing left behind on failure), the journal and
// campaign.json readers, the plan.csv splitter and the file names.
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "campaign_fixture.h"
#include "campaigns/layout/atomic_file.h"
#include "campaigns/layout/layout.h"

namespace rotorsweep::campaigns {
namespace {
using namespace testing;

std::vector<std::string> Names(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST_CASE("An atomic write replaces the target whole and leaves no temporary behind") {
  TempDir dir("layout-write");
  const fs::path target = dir / "report.json";
  std::ofstream(target) << "old";
  WriteFileAtomically(target, "new content\n");
  CHECK(Read(target) == "new content\n");
  CHECK(Names(dir.path) == std::vector<std::string>{"report.json"});
  // An executable batch script keeps its execute bits; other files get none.
  WriteFileAtomically(dir / "task.sh", "#!/bin/bash\n", 0755);
  CHECK((fs::status(dir / "task.sh").permissions() & fs::perms::owner_exec) != fs::perms::none);
  CHECK((fs::status(target).permissions() & fs::perms::owner_exec) == fs::perms::none);
}

TEST_CASE("A link planted as the target is replaced by the new file, its target left intact") {
  TempDir dir("layout-link");
  const fs::path victim = dir / "victim.txt";
  std::ofstream(victim) << "precious";
  fs::create_symlink(victim, dir / "summary.csv");
  WriteFileAtomically(dir / "summary.csv", "run_id\n");
  CHECK(Read(victim) == "precious");
  CHECK(!fs::is_symlink(dir / "summary.csv"));
  CHECK(Read(dir / "summary.csv") == "run_id\n");
}

TEST_CASE("A file or link planted under the temporary's name is never opened (O_EXCL|O_NOFOLLOW)") {
  TempDir dir("layout-planted");
  const fs::path victim = dir / "victim.txt";
  std::ofstream(victim) << "precious";
  const fs::path target = dir / "campaign.json";
  const std::string planted = target.string() + ".tmp." + std::to_string(::getpid()) + ".0";
  fs::create_symlink(victim, planted);
  WriteFileAtomically(target, "{}\n");
  CHECK(Read(victim) == "precious");
  CHECK(Read(target) == "{}\n");
  CHECK(fs::is_symlink(planted));  // left alone; the writer took the next name
}

TEST_CASE("A failed write keeps the old file and removes its temporary") {
  TempDir dir("layout-fail");
  const fs::path target = dir / "plan.csv";
  std::ofstream(target) << "old";
  try {
    WriteFileAtomicallyWith(target, [](const std::string& path) {
      std::ofstream(path) << "half";
      throw std::runtime_error("disk full");
    });
    FAIL("no exception");
  } catch (const LayoutError& e) {
    CHECK(std::string(e.what()) == "cannot write " + target.string() + ": disk full");
  }
  CHECK(Read(target) == "old");
  CHECK(Names(dir.path) == std::vector<std::string>{"plan.csv"});
  {
    AtomicFile uncommitted(dir / "summary.h5");
    uncommitted.Write("partial");
    CHECK(fs::exists(uncommitted.temporary()));
  }
  CHECK(Names(dir.path) == std::vector<std::string>{"plan.csv"});
  CHECK_THROWS_WITH(WriteFileAtomically(dir / "no_such_dir" / "x.json", "{}"), Catch::StartsWith("cannot create "));
}

TEST_CASE("A writer given the temporary's /proc/self/fd path writes the file just created") {
  TempDir dir("layout-fdpath");
  const fs::path target = dir / "plan.json";
  WriteFileAtomicallyWith(target, [](const std::string& path) {
    CHECK(path.rfind("/proc/self/fd/", 0) == 0);
    std::ofstream(path) << "{\"runs\": 2}";
  });
  CHECK(Read(target) == "{\"runs\": 2}");
  CHECK(Names(dir.path) == std::vector<std::string>{"plan.json"});
}

TEST_CASE("The journal reader keeps whole object lines, counts unreadable ones, and finds each run's last event") {
  TempDir dir("layout-journal");
  const fs::path journal = dir / "journal.jsonl";
  std::ofstream(journal) << "{\"event\":\"campaign_started\"}\n"
                            "\n"
                            "{\"event\":\"started\",\"run\":3}\n"
                            "42\n"
                            "{\"event\":\"failed\",\"run\":3,\"failure\":\"timeout\",\"reason\":\"no result\"}\n"
                            "{\"event\":\"finished\",\"run\":4,\"status\":\"landed\"}\n"
                            "{\"event\":\"started\",\"run\":\"5\"}\n"
                            "{\"event\":\"fini";  // torn last line of a campaign still writing
  const JournalLines lines = ReadJournalLines(journal);
  CHECK(lines.events.size() == 5);
  CHECK(lines.unreadable == 1);
  CHECK(ReadJournal(journal).size() == 5);
  const auto last = LastEventOfEachRun(lines.events);
  REQUIRE(last.size() == 2);  // run "5" is no integer run id
  CHECK(last.at(3).event == "failed");
  CHECK(last.at(3).failure == "timeout");
  CHECK(last.at(3).reason == "no result");
  CHECK(last.at(3).status.empty());
  CHECK(last.at(4).status == "landed");
  CHECK(ReadJournalLines(dir / "absent.jsonl").events.empty());
}

TEST_CASE("plan.csv lines split on commas outside quotes; doubled quotes and carriage returns") {
  CHECK(SplitCsvLine("run_id,cell,seed") == std::vector<std::string>{"run_id", "cell", "seed"});
  CHECK(SplitCsvLine("1,,\"a,b\",\"say \"\"hi\"\"\"\r") == std::vector<std::string>{"1", "", "a,b", "say \"hi\""});
  CHECK(SplitCsvLine("") == std::vector<std::string>{""});
}

TEST_CASE("campaign.json reads as a campaign, not JSON, no campaign, or unreadable (a link)") {
  TempDir dir("layout-campaign");
  const fs::path file = dir / "campaign.json";
  std::ofstream(file) << R"({"format_version": 1, "hash": "abc", "tool_version": "1.0", "created": 7,
                            "campaign": {"description": "d"}})";
  CampaignFileRead r = ReadCampaignFile(file);
  REQUIRE(r.status == CampaignFileRead::Status::kOk);
  CHECK(r.file.format_version == 1);
  CHECK(r.file.hash == "abc");
  CHECK(r.file.tool_version == "1.0");
  CHECK(r.file.created.empty());  // not a string
  CHECK(r.file.campaign["description"] == "d");
  std::ofstream(dir / "bad.json") << "{\"hash\": ";
  r = ReadCampaignFile(dir / "bad.json");
  CHECK(r.status == CampaignFileRead::Status::kNotJson);
  CHECK_THAT(r.error, Catch::Contains("parse error"));
  std::ofstream(dir / "other.json") << R"({"hash": 3, "campaign": {}})";
  CHECK(ReadCampaignFile(dir / "other.json").status == CampaignFileRead::Status::kNotACampaign);
  fs::create_symlink(file, dir / "link.json");
  r = ReadCampaignFile(dir / "link.json");
  CHECK(r.status == CampaignFileRead::Status::kUnreadable);
  CHECK_THAT(r.error, Catch::StartsWith("cannot read " + (dir / "link.json").string()));
}

TEST_CASE("Run and log file names and the paths of a campaign directory") {
  CHECK(RunFileName(42) == "000042.h5");
  CHECK(LogFileName(1234567) == "1234567.log");
  const CampaignPaths p{"/out"};
  CHECK(p.Run(7) == fs::path("/out/runs/000007.h5"));
  CHECK(p.Log(7) == fs::path("/out/logs/000007.log"));
  CHECK(p.Journal() == fs::path("/out/journal.jsonl"));
  CHECK(p.CampaignFile() == fs::path("/out/campaign.json"));
  CHECK(p.SummaryH5() == fs::path("/out/summary.h5"));
}

}  // namespace
}  // namespace rotorsweep::campaigns
