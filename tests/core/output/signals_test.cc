// Signal table (registration, uniqueness, glob selection) and Logger (capacity, no allocation).
#include "core/output/signals.h"

#include <catch2/catch.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/support/allocation_counter.h"

namespace rotorsweep::output {
namespace {

// A model's Data workspace as the table sees it: stable storage the components fill each step.
struct FakeData {
  double p_WB[3] = {0, 0, 0};
  double q_WB[4] = {1, 0, 0, 0};
  double thrust[4] = {0, 0, 0, 0};
  double altitude = 0;
};

SignalTable MakeTable(FakeData& d) {
  SignalTable t;
  t.Add({"body.p_WB", "m", "W", 3, "position of the body origin from the world origin"}, d.p_WB);
  t.Add({"body.q_WB", "1", "W", 4, "attitude quaternion (w, x, y, z)"}, d.q_WB);
  for (int i = 0; i < 4; ++i) {
    t.Add({"rotor" + std::to_string(i) + ".thrust", "N", "", 1, "rotor thrust along -z_H"},
          &d.thrust[i]);
  }
  t.Add({"altimeter.height", "m", "", 1, "laser altimeter range"}, &d.altitude);
  return t;
}

TEST_CASE("SignalTable: registration returns ids in order and keeps every declaration field") {
  FakeData d;
  SignalTable t = MakeTable(d);
  REQUIRE(t.count() == 7);
  CHECK(t.Find("body.p_WB") == 0);
  CHECK(t.Find("rotor2.thrust") == 4);
  CHECK(t.Find("rotor9.thrust") == -1);
  const SignalSpec& s = t.spec(1);
  CHECK(s.name == "body.q_WB");
  CHECK(s.unit == "1");
  CHECK(s.frame == "W");
  CHECK(s.size == 4);
  CHECK(t.source(0) == d.p_WB);
  REQUIRE(t.Describe().size() == 7);
  CHECK(t.Describe()[6].description == "laser altimeter range");
  const std::string text = t.DescribeText();
  CHECK(text.rfind("name", 0) == 0);
  CHECK(text.find("rotor3.thrust") != std::string::npos);
  CHECK(text.find("rotor thrust along -z_H") != std::string::npos);
  const std::string md = t.DescribeMarkdown();
  CHECK(md.rfind("| name | unit | frame | size | description |\n|---|", 0) == 0);
  CHECK(md.find("| `body.q_WB` | 1 | W | 4 | attitude quaternion (w, x, y, z) |\n") !=
        std::string::npos);
}

TEST_CASE("SignalTable: duplicate names, bad names, bad sizes and null sources are rejected") {
  FakeData d;
  SignalTable t = MakeTable(d);
  CHECK_THROWS_WITH(t.Add({"body.p_WB", "m", "W", 3, "again"}, d.p_WB),
                    Catch::Contains("already registered"));
  CHECK_THROWS_AS(t.Add({"", "m", "", 1, ""}, &d.altitude), std::invalid_argument);
  CHECK_THROWS_WITH(t.Add({"body/p", "m", "", 1, ""}, &d.altitude), Catch::Contains("'/'"));
  CHECK_THROWS_AS(t.Add({"body..p", "m", "", 1, ""}, &d.altitude), std::invalid_argument);
  CHECK_THROWS_WITH(t.Add({"time", "s", "", 1, ""}, &d.altitude), Catch::Contains("reserved"));
  CHECK_THROWS_WITH(t.Add({"x.y", "m", "", 0, ""}, &d.altitude), Catch::Contains("size 0"));
  CHECK_THROWS_WITH(t.Add({"x.z", "m", "", 1, ""}, nullptr), Catch::Contains("null"));
  CHECK(t.count() == 7);  // nothing was added by the failed calls
}

TEST_CASE("GlobMatch: star, question mark and literal characters") {
  CHECK(GlobMatch("rotor*.thrust", "rotor0.thrust"));
  CHECK(GlobMatch("rotor*.thrust", "rotor12.thrust"));
  CHECK_FALSE(GlobMatch("rotor*.thrust", "rotor0.torque"));
  CHECK(GlobMatch("rotor?.thrust", "rotor3.thrust"));
  CHECK_FALSE(GlobMatch("rotor?.thrust", "rotor12.thrust"));
  CHECK(GlobMatch("*", "body.p_WB"));
  CHECK(GlobMatch("body.*", "body.p_WB"));
  CHECK_FALSE(GlobMatch("body.*", "bodyp_WB"));
  CHECK(GlobMatch("*p_WB", "body.p_WB"));
  CHECK(GlobMatch("a*b*c", "aXXbYYc"));
  CHECK_FALSE(GlobMatch("a*b*c", "aXXbYY"));
  CHECK(GlobMatch("", ""));
  CHECK_FALSE(GlobMatch("", "x"));
}

TEST_CASE("SignalTable::Select: globs select in registration order, each signal once") {
  FakeData d;
  SignalTable t = MakeTable(d);
  CHECK(t.Select({"rotor*.thrust"}) == std::vector<int>{2, 3, 4, 5});
  // Overlapping patterns and reversed order still give registration order without repeats.
  CHECK(t.Select({"altimeter.height", "body.*", "body.p_WB"}) == std::vector<int>{0, 1, 6});
  CHECK(t.Select({"*"}).size() == 7);
  CHECK(t.Select({}).empty());
}

TEST_CASE("SignalTable::Select: a pattern that matches nothing is an error listing close names") {
  FakeData d;
  SignalTable t = MakeTable(d);
  try {
    t.Select({"body.*", "rotr*.thrust", "body.p_BW"});
    FAIL("Select accepted patterns that match nothing");
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    CHECK(msg.find("'rotr*.thrust' matches no signal") != std::string::npos);
    CHECK(msg.find("'body.p_BW' matches no signal") != std::string::npos);
    CHECK(msg.find("rotor0.thrust") != std::string::npos);  // suggestion for the typo
    CHECK(msg.find("body.p_WB") != std::string::npos);
    CHECK(msg.find("'body.*'") == std::string::npos);  // the good pattern is not blamed
  }
  SignalTable empty;
  CHECK_THROWS_WITH(empty.Select({"x"}), Catch::Contains("no signals are registered"));
}

TEST_CASE("Logger: records the current values of the selected signals at each tick") {
  FakeData d;
  SignalTable t = MakeTable(d);
  Logger log(t, t.Select({"body.p_WB", "rotor1.thrust"}), {.capacity_rows = 10});
  for (int k = 0; k < 4; ++k) {
    d.p_WB[0] = k;
    d.p_WB[1] = 10 * k;
    d.p_WB[2] = -k;
    d.thrust[1] = 100 + k;
    d.thrust[0] = -1;  // not selected
    log.Record(0.1 * k);
  }
  REQUIRE(log.rows() == 4);
  CHECK(log.dropped_rows() == 0);
  CHECK(log.time()[3] == 0.1 * 3);
  const double* p = log.series(0);
  CHECK(p[3 * 2 + 0] == 2.0);  // row 2, x
  CHECK(p[3 * 2 + 1] == 20.0);
  CHECK(p[3 * 3 + 2] == -3.0);
  CHECK(log.series(1)[0] == 100.0);
  CHECK(log.series(1)[3] == 103.0);
}

TEST_CASE("Logger: past capacity rows are dropped and counted, the first rows kept") {
  FakeData d;
  SignalTable t = MakeTable(d);
  Logger log(t, t.Select({"altimeter.height"}), {.capacity_rows = 3});
  for (int k = 0; k < 8; ++k) {
    d.altitude = k;
    log.Record(k);
  }
  CHECK(log.rows() == 3);
  CHECK(log.dropped_rows() == 5);
  CHECK(log.series(0)[2] == 2.0);
  Logger none(t, t.Select({"altimeter.height"}), {.capacity_rows = 0});
  none.Record(0.0);
  CHECK(none.rows() == 0);
  CHECK(none.dropped_rows() == 1);
  CHECK_THROWS_AS(Logger(t, {0}, {.capacity_rows = -1}), std::invalid_argument);
  CHECK_THROWS_WITH(Logger(t, {0, 0}, {.capacity_rows = 1}), Catch::Contains("selected twice"));
  CHECK_THROWS_WITH(Logger(t, {42}, {.capacity_rows = 1}), Catch::Contains("not in the table"));
}

TEST_CASE("Logger: Record, AddEvent and CountWarning allocate nothing (counted heap allocations)") {
  FakeData d;
  SignalTable t = MakeTable(d);
  Logger log(t, t.Select({"*"}), {.capacity_rows = 1000, .event_capacity = 4},
             {"touchdown", "mode_change"}, {"inflow_not_converged"});
  {
    // The counter itself must see allocations, or the zero below would prove nothing.
    const test::AllocationScope count;
    std::vector<double> v(16);
    CHECK(count.Count() >= 1);
  }
  const test::AllocationScope count;
  for (int k = 0; k < 1500; ++k) {  // past capacity too
    d.p_WB[2] = -0.01 * k;
    d.thrust[3] = k;
    log.Record(0.002 * k);
    if (k % 100 == 0) log.AddEvent(0.002 * k, k % 2);
    if (k % 7 == 0) log.CountWarning(0.002 * k, 0);
  }
  const long allocations = count.Count();
  CHECK(allocations == 0);
  CHECK(log.rows() == 1000);
  CHECK(log.dropped_rows() == 500);
  CHECK(log.events() == 4);
  CHECK(log.dropped_events() == 11);
}

TEST_CASE("Logger: events keep order and kind, warnings keep count and first/last time") {
  FakeData d;
  SignalTable t = MakeTable(d);
  Logger log(t, {}, {.capacity_rows = 0, .event_capacity = 2}, {"takeoff", "touchdown"},
             {"nan_state", "penetration"});
  CHECK(log.EventKindId("touchdown") == 1);
  CHECK(log.EventKindId("nope") == -1);
  CHECK(log.WarningId("penetration") == 1);
  log.AddEvent(0.5, 0);
  log.AddEvent(9.0, 1);
  log.AddEvent(9.5, 1);
  log.AddEvent(1.0, 7);  // invalid id: counted, not stored
  REQUIRE(log.events() == 2);
  CHECK(log.event_time(1) == 9.0);
  CHECK(log.event_kind(1) == 1);
  CHECK(log.dropped_events() == 1);
  CHECK(log.invalid_ids() == 1);
  log.CountWarning(2.0, 1);
  log.CountWarning(3.0, 1);
  log.CountWarning(4.5, 1);
  CHECK(log.warning_count(1) == 3);
  CHECK(log.warning_first_time(1) == 2.0);
  CHECK(log.warning_last_time(1) == 4.5);
  CHECK(log.warning_count(0) == 0);
  log.Clear();
  CHECK(log.events() == 0);
  CHECK(log.warning_count(1) == 0);
  CHECK_THROWS_WITH(Logger(t, {}, {}, {"a", "a"}), Catch::Contains("registered twice"));
}

}  // namespace
}  // namespace rotorsweep::output
