// The optimisation and worst-case drivers (search.h).
#include "optimize/search.h"

#include <fmt/core.h>
#include <nlopt.hpp>

#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <fstream>
#include <map>
#include <memory>
#include <stdexcept>

#include "campaigns/layout/atomic_file.h"
#include "campaigns/layout/layout.h"
#include "campaigns/layout/sha256.h"
#include "campaigns/store.h"
#include "core/config/units.h"
#include "optimize/report.h"
#include "reduce/display.h"
#include "reduce/stats.h"

namespace rotorsweep::optimize {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kPenalty = 1e30;  // f of an evaluation without a value (NLopt needs finite f)

nlopt::algorithm AlgorithmOf(const std::string& name) {
  if (name == "cobyla") return nlopt::LN_COBYLA;
  if (name == "bobyqa") return nlopt::LN_BOBYQA;
  if (name == "neldermead") return nlopt::LN_NELDERMEAD;
  if (name == "sbplx") return nlopt::LN_SBPLX;
  if (name == "direct") return nlopt::GN_DIRECT;
  if (name == "direct_l") return nlopt::GN_DIRECT_L;
  if (name == "isres") return nlopt::GN_ISRES;
  if (name == "crs2") return nlopt::GN_CRS2_LM;
  throw std::invalid_argument("unknown NLopt algorithm " + name);
}

std::string ResultName(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stopval_reached";
    case nlopt::FTOL_REACHED: return "ftol_reached";
    case nlopt::XTOL_REACHED: return "xtol_reached";
    case nlopt::MAXEVAL_REACHED: return "maxeval_reached";
    case nlopt::MAXTIME_REACHED: return "maxtime_reached";
    default: return fmt::format("nlopt code {}", static_cast<int>(r));
  }
}

json ConstraintJson(const ConstraintValue& c) {
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"name", c.name}, {"metric", c.metric}, {"kind", c.kind}, {"level", num(c.level)},
          {"value", num(c.value)}, {"threshold", num(c.threshold)}, {"lower_limit", c.lower_limit},
          {"g", c.g}};
}

ConstraintValue ConstraintFromJson(const json& j) {
  auto num = [](const json& v) { return v.is_number() ? v.get<double>() : NAN; };
  ConstraintValue c;
  c.name = j.at("name").get<std::string>();
  c.metric = j.at("metric").get<std::string>();
  c.kind = j.at("kind").get<std::string>();
  c.level = num(j.at("level"));
  c.value = num(j.at("value"));
  c.threshold = num(j.at("threshold"));
  c.lower_limit = j.at("lower_limit").get<bool>();
  c.g = j.at("g").get<double>();
  return c;
}

json EvaluationJson(const Evaluation& e) {
  json cs = json::array();
  for (const ConstraintValue& c : e.constraints) cs.push_back(ConstraintJson(c));
  return {{"event", "evaluation"}, {"index", e.index}, {"phase", e.phase}, {"z", e.z}, {"x", e.x},
          {"f", e.f}, {"objective", std::isfinite(e.objective) ? json(e.objective) : json(nullptr)},
          {"constraints", cs}, {"feasible", e.feasible}, {"n", e.n},
          {"n_without_value", e.n_without_value}, {"runs", e.runs}, {"done", e.done},
          {"failed", e.failed}, {"wall", e.wall}, {"fly_wall", e.fly_wall}, {"dir", e.dir},
          {"batch", e.batch}, {"batch_size", e.batch_size}};
}

Evaluation EvaluationFromJson(const json& j) {
  Evaluation e;
  e.index = j.at("index").get<int>();
  e.phase = j.at("phase").get<std::string>();
  e.z = j.at("z").get<std::vector<double>>();
  e.x = j.at("x").get<std::vector<double>>();
  e.f = j.at("f").get<double>();
  e.objective = j.at("objective").is_number() ? j["objective"].get<double>() : NAN;
  for (const json& c : j.at("constraints")) e.constraints.push_back(ConstraintFromJson(c));
  e.feasible = j.at("feasible").get<bool>();
  e.n = j.at("n").get<std::size_t>();
  e.n_without_value = j.at("n_without_value").get<std::size_t>();
  e.runs = j.at("runs").get<int>();
  e.done = j.at("done").get<int>();
  e.failed = j.at("failed").get<int>();
  e.dir = j.at("dir").get<std::string>();
  e.batch = j.value("batch", e.index);  // journals before batches: one evaluation each
  e.batch_size = j.value("batch_size", 1);
  e.from_journal = true;
  return e;
}

// OUT: created, locked, problem.json checked (or written), the journal opened and read.
class Workspace {
 public:
  Workspace(const fs::path& out, const std::string& kind, const std::string& campaign_hash,
            const json& section, const std::string& campaign_file) {
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec) throw campaigns::StoreError(fmt::format("cannot create {}: {}", out.string(), ec.message()), true);
    lock_ = std::make_unique<campaigns::DirectoryLock>(out);
    const std::string hash = campaigns::Sha256Hex(kind + "\n" + campaign_hash + "\n" + section.dump());
    const fs::path problem_file = out / "problem.json";
    if (fs::exists(fs::symlink_status(problem_file, ec))) {
      const json stored = json::parse(campaigns::ReadTextNoFollow(problem_file), nullptr, false);
      if (!stored.is_object() || stored.value("hash", "") != hash) {
        throw campaigns::StoreError(
            fmt::format("{} holds another {} problem (problem.json hash {}, this one {}): choose a "
                        "new --out", out.string(), stored.is_object() ? stored.value("kind", "?") : "?",
                        stored.is_object() ? stored.value("hash", "?").substr(0, 12) : "?",
                        hash.substr(0, 12)), true);
      }
      resumed_ = true;
    } else {
      if (!fs::is_empty(out, ec) && !(fs::exists(out / ".lock") && std::distance(fs::directory_iterator(out), fs::directory_iterator()) == 1)) {
        throw campaigns::StoreError(fmt::format("{} is not empty and holds no {} problem: choose a "
                                                "new --out", out.string(), kind), true);
      }
      const json doc = {{"format_version", 1}, {"kind", kind}, {"hash", hash},
                        {"campaign_hash", campaign_hash}, {"campaign_file", campaign_file},
                        {"section", section}};
      campaigns::WriteFileAtomically(problem_file, doc.dump(2) + "\n");
    }
    for (const json& e : campaigns::ReadJournal(out / "journal.jsonl"))
      if (e.value("event", "") == "evaluation") past_.push_back(e);
    journal_ = std::make_unique<campaigns::Journal>(out / "journal.jsonl");
    journal_->Append({{"event", resumed_ ? "resumed" : "started"}, {"kind", kind},
                      {"journaled_evaluations", past_.size()}});
    journal_->Sync();
  }
  bool resumed() const { return resumed_; }
  const std::vector<json>& past() const { return past_; }
  campaigns::Journal& journal() { return *journal_; }

 private:
  std::unique_ptr<campaigns::DirectoryLock> lock_;
  std::unique_ptr<campaigns::Journal> journal_;
  std::vector<json> past_;
  bool resumed_ = false;
};

struct Interrupted {};

// A design to fly: its flight number (evals/NNNNNN) and scaled design.
struct Point {
  int flight = 0;
  std::vector<double> z;
};

// Answers NLopt's requests (docs/optimize.md, "Parallelism"). NLopt asks for one design at a time
// and needs its value before it asks for the next, but it is deterministic (isres and crs2
// seeded), so the algorithm can be replayed from the start as often as needed (its own cost is
// microseconds per design), and batches of designs are found by speculation:
//   - a pass answers every design flown so far (keyed by the scaled design, bit for bit) and
//     confirms them in the order asked: the evaluations of the result;
//   - at the first design not flown yet it goes on with stand-in probe values, twice: probe "high"
//     answers each unknown design with a value worse than any real one (constraints violated),
//     rising with each unknown; probe "low" with one better than any (constraints satisfied),
//     falling. Designs that both probes ask at the same place of the sequence did not depend on
//     the unknown values there (an iteration of DIRECT, a generation of ISRES, the initial
//     population of CRS2, BOBYQA's initial points): the unknown designs up to the first place
//     where the probes differ are flown together, one batch through one pool, and the replay
//     starts again. The first unknown design is always in it, so a sequential step (COBYLA's)
//     flies one design, as before.
// The result is that of a one-at-a-time evaluation bit for bit — the last pass answers every
// design with its real value — whatever the speculation did; a speculated design the real
// sequence does not ask (both probes agreed, the real values took a third branch) is flown in
// vain and counted (Unused()).
class Evaluator {
 public:
  using FlyBatch = std::function<std::vector<Evaluation>(const std::vector<Point>&)>;
  enum class Mode { kHigh, kLow };

  Evaluator(Workspace& ws, FlyBatch fly, std::function<void(const Evaluation&)> print, int max_batch)
      : ws_(ws), fly_(std::move(fly)), print_(std::move(print)),
        max_batch_(static_cast<std::size_t>(std::max(1, max_batch))) {
    for (const json& j : ws_.past()) {
      Evaluation e = EvaluationFromJson(j);
      flights_ = std::max(flights_, e.index + 1);
      flown_.emplace(e.z, std::move(e));
    }
  }

  void BeginPass(Mode mode, std::size_t start, std::size_t constraints) {
    mode_ = mode;
    cursor_ = start;
    constraints_ = constraints;
    speculating_ = false;
    asked_.clear();
    unknown_.clear();
    has_last_ = false;
  }

  const Evaluation& At(const std::vector<double>& z, const std::string& phase) {
    if (has_last_ && last_.z == z) return last_;  // the objective and the constraints of one design
    asked_.push_back(z);
    const auto flown = flown_.find(z);
    if (!speculating_ && flown != flown_.end()) {
      if (cursor_ < evaluations.size()) {
        if (evaluations[cursor_].z != z) {
          throw std::logic_error(fmt::format("optimize: NLopt asked for another design at evaluation "
                                             "{} on replay (not deterministic)", cursor_));
        }
        last_ = evaluations[cursor_];
      } else {
        Evaluation e = flown->second;
        e.index = static_cast<int>(cursor_);
        e.phase = phase;
        for (const Evaluation& p : evaluations) {
          if (p.z == z) {  // asked again: the same campaign, the same result, nothing flown
            e.wall = e.fly_wall = 0;
            e.from_journal = false;
            break;
          }
        }
        evaluations.push_back(e);
        print_(evaluations.back());
        last_ = e;
      }
      ++cursor_;
      has_last_ = true;
      return last_;
    }
    if (flown != flown_.end()) {  // known, but where it is asked depends on the probe values
      last_ = flown->second;
      has_last_ = true;
      return last_;
    }
    speculating_ = true;
    auto it = std::find(unknown_.begin(), unknown_.end(), z);
    if (it == unknown_.end()) {
      if (unknown_.size() >= max_batch_) {
        asked_.pop_back();  // the batch is full: this design is not part of it
        throw nlopt::forced_stop();
      }
      unknown_.push_back(z);
      it = unknown_.end() - 1;
    }
    const double k = static_cast<double>(it - unknown_.begin());
    const double v = (mode_ == Mode::kHigh ? 1 : -1) * 1e20 * (1 + 1e-3 * k);
    last_ = Evaluation{};
    last_.z = z;
    last_.f = v;
    last_.constraints.resize(constraints_);
    for (ConstraintValue& c : last_.constraints) c.g = v;
    has_last_ = true;
    return last_;
  }

  bool speculating() const { return speculating_; }
  const std::vector<std::vector<double>>& asked() const { return asked_; }
  bool Flown(const std::vector<double>& z) const { return flown_.count(z) > 0; }

  // Flies `batch` (designs not flown yet) together and journals them in order.
  void Fly(const std::vector<std::vector<double>>& batch) {
    std::vector<Point> points;
    for (const auto& z : batch) points.push_back({flights_++, z});
    std::vector<Evaluation> done = fly_(points);
    if (!done.empty()) fly_wall += done.front().fly_wall;  // the batch's, shared
    if (interrupted) throw Interrupted{};
    for (Evaluation& e : done) {
      ws_.journal().Append(EvaluationJson(e));
      flown_.emplace(e.z, std::move(e));
    }
    ws_.journal().Sync();
  }

  // Flown designs that no evaluation of the sequence asked for (speculation in vain).
  int Unused() const {
    int unused = 0;
    for (const auto& [z, e] : flown_) {
      bool used = false;
      for (const Evaluation& p : evaluations) used = used || p.z == z;
      unused += used ? 0 : 1;
    }
    return unused;
  }

  std::vector<Evaluation> evaluations;  // the sequence NLopt asked for, in order
  bool interrupted = false;
  double fly_wall = 0;                  // s: supervising the batches flown this session

 private:
  Workspace& ws_;
  FlyBatch fly_;
  std::function<void(const Evaluation&)> print_;
  std::size_t max_batch_;
  std::map<std::vector<double>, Evaluation> flown_;
  int flights_ = 0;
  Mode mode_ = Mode::kHigh;
  std::size_t cursor_ = 0, constraints_ = 0;
  bool speculating_ = false;
  std::vector<std::vector<double>> asked_, unknown_;
  Evaluation last_;
  bool has_last_ = false;
};

struct Context {
  Evaluator* evaluator = nullptr;
  std::string phase;
  std::exception_ptr error;
};

double ObjectiveCallback(const std::vector<double>& z, std::vector<double>&, void* data) {
  auto* c = static_cast<Context*>(data);
  try {
    return c->evaluator->At(z, c->phase).f;
  } catch (const nlopt::forced_stop&) {
    throw;
  } catch (...) {
    c->error = std::current_exception();
    throw nlopt::forced_stop();
  }
}

void ConstraintCallback(unsigned m, double* result, unsigned n, const double* z, double*, void* data) {
  auto* c = static_cast<Context*>(data);
  try {
    const Evaluation& e = c->evaluator->At(std::vector<double>(z, z + n), c->phase);
    for (unsigned i = 0; i < m; ++i) result[i] = e.constraints[i].g;
  } catch (const nlopt::forced_stop&) {
    throw;
  } catch (...) {
    c->error = std::current_exception();
    throw nlopt::forced_stop();
  }
}

// One pass of `algorithm` from z0 inside [0, 1]^n (Evaluator::BeginPass set up); returns NLopt's
// result name. Rethrows what an evaluation threw.
std::string Pass(Evaluator& ev, const std::string& phase, const AlgorithmSpec& a, int budget,
                 const std::vector<double>& z0, std::size_t constraints) {
  const unsigned n = static_cast<unsigned>(z0.size());
  nlopt::opt opt(AlgorithmOf(a.name), n);
  nlopt::srand(a.seed);  // every pass the same stream: the same designs
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  Context ctx{&ev, phase, nullptr};
  opt.set_min_objective(ObjectiveCallback, &ctx);
  if (constraints > 0) {
    opt.add_inequality_mconstraint(ConstraintCallback, &ctx, std::vector<double>(constraints, 0.0));
  }
  opt.set_maxeval(budget);
  if (a.xtol_rel > 0) opt.set_xtol_abs(a.xtol_rel);
  if (a.ftol_rel > 0) opt.set_ftol_rel(a.ftol_rel);
  if (a.ftol_abs > 0) opt.set_ftol_abs(a.ftol_abs);
  if (!IsGlobal(a.name)) opt.set_initial_step(std::vector<double>(n, a.initial_step));
  double f = 0;
  std::vector<double> z = z0;
  try {
    return ResultName(opt.optimize(z, f));
  } catch (const nlopt::forced_stop&) {
    if (ctx.error) std::rethrow_exception(ctx.error);
    return "forced_stop";
  } catch (const nlopt::roundoff_limited&) {
    if (ctx.error) std::rethrow_exception(ctx.error);
    return "roundoff_limited";
  } catch (const std::exception& e) {
    if (ctx.error) std::rethrow_exception(ctx.error);
    return fmt::format("failure: {}", e.what());
  }
}

// Runs `algorithm` from z0 to its end, flying the designs it asks for in batches (Evaluator);
// returns NLopt's result name. Rethrows what an evaluation threw (Interrupted included).
std::string Minimise(Evaluator& ev, const std::string& phase, const AlgorithmSpec& a, int budget,
                     const std::vector<double>& z0, std::size_t constraints) {
  const std::size_t start = ev.evaluations.size();
  for (;;) {
    ev.BeginPass(Evaluator::Mode::kHigh, start, constraints);
    const std::string result = Pass(ev, phase, a, budget, z0, constraints);
    if (!ev.speculating()) return result;  // every design answered with its real value
    const std::vector<std::vector<double>> high = ev.asked();
    ev.BeginPass(Evaluator::Mode::kLow, start, constraints);
    (void)Pass(ev, phase, a, budget, z0, constraints);
    const std::vector<std::vector<double>>& low = ev.asked();
    std::vector<std::vector<double>> batch;
    for (std::size_t i = 0; i < high.size() && i < low.size() && high[i] == low[i]; ++i) {
      if (!ev.Flown(high[i]) && std::find(batch.begin(), batch.end(), high[i]) == batch.end())
        batch.push_back(high[i]);
    }
    if (batch.empty()) {  // cannot be (the first unknown design precedes any difference): be safe
      for (const auto& z : high) {
        if (!ev.Flown(z)) {
          batch.push_back(z);
          break;
        }
      }
    }
    ev.Fly(batch);
  }
}

// The index of the best evaluation: the feasible one of least f, else the least violating.
int Best(const std::vector<Evaluation>& evaluations) {
  int best = -1;
  for (std::size_t i = 0; i < evaluations.size(); ++i) {
    const Evaluation& e = evaluations[i];
    if (!e.feasible) continue;
    if (best < 0 || e.f < evaluations[static_cast<std::size_t>(best)].f) best = static_cast<int>(i);
  }
  if (best >= 0) return best;
  double least = 0;
  for (std::size_t i = 0; i < evaluations.size(); ++i) {
    double v = 0;
    for (const ConstraintValue& c : evaluations[i].constraints) v += std::max(0.0, c.g);
    if (best < 0 || v < least) {
      best = static_cast<int>(i);
      least = v;
    }
  }
  return best;
}

// "  (2.1 s)", or "  (2.1 s, batch of 5)" for an evaluation flown with others; nothing flown: "".
std::string Walls(const Evaluation& e) {
  if (e.wall == 0) return "  (asked again)";
  return e.batch_size > 1 ? fmt::format("  ({:.1f} s, batch of {})", e.wall, e.batch_size)
                          : fmt::format("  ({:.1f} s)", e.wall);
}

std::string EvalDir(int index) { return fmt::format("evals/{:06d}", index); }

// Flies `points` as one batch of evaluations of `phase` through one pool: make(e) derives each
// evaluation's campaign from its design e.x, score(e, flown) fills what the problem makes of the
// reduced campaign. At an interrupted evaluation it sets `interrupted` and scores no further.
template <typename XOf, typename Make, typename Score>
std::vector<Evaluation> FlyBatch(const std::vector<Point>& points, const char* phase, const XOf& x_of,
                                 const Make& make, const Score& score, const fs::path& out_dir,
                                 const ExecutionOptions& execution, bool& interrupted) {
  std::vector<Evaluation> out;
  std::vector<campaigns::LoadedCampaign> campaigns;
  campaigns.reserve(points.size());
  std::vector<Flight> flights;
  for (const Point& p : points) {
    Evaluation e;
    e.index = p.flight;
    e.phase = phase;
    e.z = p.z;
    e.x = x_of(p.z);
    e.dir = EvalDir(p.flight);
    e.batch = points.front().flight;
    e.batch_size = static_cast<int>(points.size());
    campaigns.push_back(make(e));
    out.push_back(std::move(e));
  }
  for (std::size_t i = 0; i < points.size(); ++i) flights.push_back({&campaigns[i], out_dir / out[i].dir, false});
  const std::vector<Flown> flown = FlyCampaigns(flights, execution);
  for (std::size_t i = 0; i < points.size(); ++i) {
    Evaluation& e = out[i];
    const Flown& f = flown[i];
    e.wall = f.wall;
    e.fly_wall = f.fly_wall;
    if (f.totals.interrupted) {
      interrupted = true;
      return out;
    }
    score(e, f);
    e.done = f.reduced.done;
    e.failed = f.reduced.failed;
  }
  return out;
}

bool UsesTrajectories(const campaigns::LoadedCampaign& c) {
  const json& a = c.campaign.at("analysis");
  return a.contains("clearance") && !a["clearance"].is_null();
}

}  // namespace

OptimizeResult RunOptimize(const Problem& problem, const SearchOptions& options) {
  const OptimizeSpec& s = *problem.optimize;
  OptimizeResult result;
  const double t0 = campaigns::MonotonicSeconds();
  Workspace ws(options.out, "optimize", problem.campaign.hash, s.section, problem.file);
  const std::size_t n = s.design.size();
  auto x_of = [&](const std::vector<double>& z) {
    std::vector<double> x(n);
    for (std::size_t i = 0; i < n; ++i)
      x[i] = s.design[i].lower + std::clamp(z[i], 0.0, 1.0) * (s.design[i].upper - s.design[i].lower);
    return x;
  };
  auto edit_for = [&](const std::vector<double>& x) {
    CampaignEdit edit;
    for (std::size_t i = 0; i < n; ++i) {
      edit.values.emplace_back(s.design[i].pointer, x[i]);
      for (const std::string& p : s.design[i].also) edit.values.emplace_back(p, x[i]);
    }
    // The campaign's requirements and the constraints, a constraint that restates a requirement
    // (same metric, kind, threshold and probability) judged once.
    json requirements = problem.campaign.campaign.at("analysis").at("requirements");
    auto si = [](const json& v) {
      if (!v.is_string()) return v;
      try {
        return json(config::ParseQuantity(v.get<std::string>()).value_si);
      } catch (const std::exception&) {
        return v;
      }
    };
    auto same = [&](const json& a, const json& b) {
      for (const char* k : {"metric", "kind", "threshold", "probability"})
        if (si(a.value(k, json())) != si(b.value(k, json()))) return false;
      return true;
    };
    for (const json& c : s.constraints) {
      bool restated = false;
      for (const json& q : problem.campaign.campaign.at("analysis").at("requirements"))
        restated = restated || same(c, q);
      if (!restated) requirements.push_back(c);
    }
    edit.requirements = requirements;
    if (!UsesTrajectories(problem.campaign)) edit.timeseries = "none";
    if (s.objective.statistic == Statistic::kEllipseSemiMajor)
      edit.ellipse_probabilities.push_back(s.objective.probability);
    return edit;
  };
  Evaluator* current = nullptr;
  auto fly = [&](const std::vector<Point>& points) {
    return FlyBatch(
        points, "optimize", x_of, [&](const Evaluation& e) { return DeriveCampaign(problem.campaign, edit_for(e.x)); },
        [&](Evaluation& e, const Flown& f) {
          const StatisticValue v = EvaluateStatistic(f.reduced, s.objective, 0);
          e.objective = v.value;
          e.n = v.n;
          e.n_without_value = v.n_without_value;
          e.f = std::isfinite(v.value) ? (s.objective.maximize ? -v.value : v.value) : kPenalty;
          e.constraints = EvaluateConstraints(f.reduced, s.constraints, 0);
          for (const ConstraintValue& cv : e.constraints) e.feasible = e.feasible && cv.g <= 0;
          e.runs = f.reduced.planned;
        },
        options.out, options.execution, current->interrupted);
  };
  auto print = [&](const Evaluation& e) {
    if (options.quiet) return;
    std::string design;
    for (std::size_t i = 0; i < n; ++i)
      design += fmt::format("{}{} = {:.6g} {}", i ? ", " : "", s.design[i].name,
                            e.x[i] / s.design[i].unit_si, s.design[i].unit);
    fmt::print("eval {:3d}  {}  {} {} of {} = {:.6g} {}{}{}\n", e.index, design,
               ToString(s.objective.statistic), s.objective.metric, e.n, e.objective,
               s.objective.unit, e.constraints.empty() ? "" : (e.feasible ? "  feasible" : "  infeasible"),
               e.from_journal ? "  (journal)" : Walls(e));
    std::fflush(stdout);
  };
  Evaluator ev(ws, fly, print, s.batch);
  current = &ev;
  std::vector<double> z0(n);
  for (std::size_t i = 0; i < n; ++i)
    z0[i] = (s.design[i].start - s.design[i].lower) / (s.design[i].upper - s.design[i].lower);
  try {
    result.nlopt_result = Minimise(ev, "optimize", s.algorithm, s.algorithm.max_evaluations, z0,
                                   s.constraints.size());
  } catch (const Interrupted&) {
    result.interrupted = true;
  }
  result.evaluations = ev.evaluations;
  result.fly_wall += ev.fly_wall;
  result.speculated_unused = ev.Unused();
  if (result.interrupted || result.evaluations.empty()) {
    result.wall = campaigns::MonotonicSeconds() - t0;
    result.exit_code = result.interrupted ? 130 : 3;
    return result;
  }
  result.best = Best(result.evaluations);
  const Evaluation& best = result.evaluations[static_cast<std::size_t>(result.best)];

  // Verification: fresh draws, more runs, judged with confidence.
  Verification& v = result.verification;
  CampaignEdit edit = edit_for(best.x);
  edit.runs = s.verification_runs;
  edit.seed = s.verification_seed;
  v.dir = "verification";
  v.runs = s.verification_runs;
  v.seed = s.verification_seed;
  const campaigns::LoadedCampaign vc = DeriveCampaign(problem.campaign, edit);
  if (!options.quiet) {
    fmt::print("verify    {} runs, seed {}, at the optimum (evaluation {})\n", v.runs, v.seed, best.index);
    std::fflush(stdout);
  }
  const Flown flown = FlyCampaign(vc, options.out / v.dir, options.execution, false);
  result.fly_wall += flown.fly_wall;
  if (flown.totals.interrupted) {
    result.interrupted = true;
    result.exit_code = 130;
    result.wall = campaigns::MonotonicSeconds() - t0;
    return result;
  }
  const reduce::ReduceResult& r = flown.reduced;
  v.done = r.done;
  v.failed = r.failed;
  v.confidence = r.analysis.confidence;
  v.objective = EvaluateStatistic(r, s.objective, 0);
  const double C = v.confidence;
  if (s.objective.statistic == Statistic::kMean && v.objective.n > 1) {
    std::vector<double> xs;
    for (double x : MetricValues(r, s.objective.metric, 0))
      if (std::isfinite(x)) xs.push_back(x);
    double mean = 0, ss = 0;
    for (double x : xs) mean += x;
    mean /= static_cast<double>(xs.size());
    for (double x : xs) ss += (x - mean) * (x - mean);
    const double sd = std::sqrt(ss / static_cast<double>(xs.size() - 1));
    const boost::math::students_t t(static_cast<double>(xs.size() - 1));
    const double half = boost::math::quantile(t, 0.5 * (1 + C)) * sd / std::sqrt(static_cast<double>(xs.size()));
    v.objective_bound = {mean - half, mean + half, fmt::format("Student t, two-sided {:g} %", 100 * C)};
  } else if (s.objective.statistic == Statistic::kPercentile && v.objective.n > 0) {
    std::vector<double> xs;
    for (double x : MetricValues(r, s.objective.metric, 0))
      if (std::isfinite(x)) xs.push_back(x);
    std::sort(xs.begin(), xs.end());
    const int m = static_cast<int>(xs.size());
    const auto lo = reduce::QuantileLowerBoundRank(m, s.objective.probability, C);
    const auto hi = reduce::QuantileUpperBoundRank(m, s.objective.probability, C);
    v.objective_bound.method = fmt::format("order statistics, each one-sided {:g} %", 100 * C);
    if (lo) v.objective_bound.lower = xs[static_cast<std::size_t>(*lo - 1)];
    if (hi) v.objective_bound.upper = xs[static_cast<std::size_t>(*hi - 1)];
  } else {
    v.objective_bound.method = "none for this statistic";
  }
  v.constraints = EvaluateConstraints(r, s.constraints, 0);
  for (const reduce::RequirementResult& q : r.stats.requirements) {
    json cells = json::array();
    for (const reduce::RequirementCell& c : q.cells)
      cells.push_back({{"verdict", reduce::ToString(c.verdict)}, {"text", c.text}, {"n", c.n},
                       {"failures", c.failures}, {"needed_runs", c.needed_runs}});
    v.verdicts.push_back({{"name", q.name}, {"metric", q.metric}, {"kind", q.kind},
                          {"verdict", reduce::ToString(q.verdict)}, {"cells", cells}});
  }
  result.wall = campaigns::MonotonicSeconds() - t0;
  bool all_pass = true;
  for (const json& q : v.verdicts) all_pass = all_pass && q.at("verdict") == "pass";
  result.exit_code = best.feasible ? 0 : 3;
  WriteOptimizeReport(options.out, problem, result);
  ws.journal().Append({{"event", "finished"}, {"best", best.index}, {"nlopt", result.nlopt_result},
                       {"verification_all_pass", all_pass}});
  ws.journal().Sync();
  return result;
}

WorstCaseResult RunWorstCase(const Problem& problem, const SearchOptions& options) {
  const WorstCaseSpec& w = *problem.worst_case;
  WorstCaseResult result;
  const double t0 = campaigns::MonotonicSeconds();
  Workspace ws(options.out, "worst_case", problem.campaign.hash, w.section, problem.file);
  const std::size_t d = w.inputs.size();
  const campaigns::LoadedCampaign& base = problem.campaign;

  // Held: the inputs not searched at their medians, the trade cell's design.
  std::vector<std::pair<std::string, double>> fixed = w.held;
  for (std::size_t k = 0; k < base.spec.plan.trade.size(); ++k) {
    fixed.emplace_back(base.spec.plan.trade[k].pointer,
                       base.plan.cell_values[static_cast<std::size_t>(w.cell)][k]);
  }
  auto x_of = [&](const std::vector<double>& z) {
    std::vector<double> x(d);
    for (std::size_t i = 0; i < d; ++i)
      x[i] = w.inputs[i].lower + std::clamp(z[i], 0.0, 1.0) * (w.inputs[i].upper - w.inputs[i].lower);
    return x;
  };
  auto base_edit = [&]() {
    CampaignEdit edit;
    edit.values = fixed;
    edit.drop_dispersions = true;
    edit.trade = json{{"variables", json::array()}};
    edit.method = "monte_carlo";
    edit.runs = 1;
    if (!UsesTrajectories(base)) edit.timeseries = "none";
    return edit;
  };
  auto f_of = [&](double value) {
    return std::isfinite(value) ? (w.maximize ? -value : value) : kPenalty;
  };
  auto print = [&](const Evaluation& e) {
    if (options.quiet) return;
    std::string inputs;
    for (std::size_t i = 0; i < d; ++i)
      inputs += fmt::format("{}{} = {}", i ? ", " : "", w.inputs[i].name,
                            reduce::FormatWithUnit(e.x[i], w.inputs[i].shown));
    fmt::print("{:9s} {:3d}  {}  {} = {}{}\n", e.phase, e.index, inputs, w.metric,
               std::isfinite(e.objective) ? reduce::FormatWithUnit(e.objective, w.shown) : "no value",
               e.from_journal ? "  (journal)" : Walls(e));
    std::fflush(stdout);
  };

  // 1. Screening: a full-factorial grid over the inputs, one run per point, all in parallel (a
  // trade whose cells share run 0's random streams: the same ones as every later evaluation).
  int levels = w.screening_levels;
  while (levels > 2 && std::pow(levels, static_cast<double>(d)) > 512) --levels;
  {
    CampaignEdit edit = base_edit();
    json vars = json::array();
    for (const WorstCaseInput& in : w.inputs) {
      json values = json::array();
      for (int k = 0; k < levels; ++k)
        values.push_back(in.lower + (in.upper - in.lower) * k / (levels - 1));
      vars.push_back({{"pointer", in.pointer}, {"values", values}});
    }
    edit.trade = json{{"variables", vars}};
    const campaigns::LoadedCampaign sc = DeriveCampaign(base, edit);
    if (!options.quiet) {
      fmt::print("screening {} points ({} levels of {} input{}) in parallel\n", sc.plan.rows.size(),
                 levels, d, d == 1 ? "" : "s");
      std::fflush(stdout);
    }
    const Flown flown = FlyCampaign(sc, options.out / "screening", options.execution, false);
    result.fly_wall += flown.fly_wall;
    if (flown.totals.interrupted) {
      result.interrupted = true;
      result.exit_code = 130;
      return result;
    }
    for (int cell = 0; cell < sc.plan.cells; ++cell) {
      Evaluation e;
      e.phase = "screening";
      e.index = cell;
      e.dir = "screening";
      // The last variable varies fastest across cells.
      int rest = cell;
      e.z.assign(d, 0.0);
      for (std::size_t i = d; i-- > 0;) {
        e.z[i] = static_cast<double>(rest % levels) / (levels - 1);
        rest /= levels;
      }
      e.x = sc.plan.cell_values[static_cast<std::size_t>(cell)];
      const std::vector<double> values = MetricValues(flown.reduced, w.metric, cell);
      e.objective = values.empty() ? NAN : values.front();
      e.n = std::isfinite(e.objective) ? 1 : 0;
      e.n_without_value = 1 - e.n;
      e.f = f_of(e.objective);
      e.runs = 1;
      result.evaluations.push_back(e);
    }
    if (!options.quiet) {
      const int k = Best(result.evaluations);
      fmt::print("screening worst: point {} with {} = {:.6g} {} ({:.1f} s)\n", k, w.metric,
                 result.evaluations[static_cast<std::size_t>(k)].objective, w.unit, flown.wall);
    }
  }
  const std::size_t n_screen = result.evaluations.size();

  // 2. Optional global search, 3. local search from the worst point so far: one run each.
  Evaluator* current = nullptr;
  auto fly = [&](const std::vector<Point>& points) {
    return FlyBatch(
        points, "search", x_of,
        [&](const Evaluation& e) {
          CampaignEdit edit = base_edit();
          for (std::size_t i = 0; i < d; ++i) edit.values.emplace_back(w.inputs[i].pointer, e.x[i]);
          return DeriveCampaign(base, edit);
        },
        [&](Evaluation& e, const Flown& f) {
          const std::vector<double> values = MetricValues(f.reduced, w.metric, 0);
          e.objective = values.empty() ? NAN : values.front();
          e.n = std::isfinite(e.objective) ? 1 : 0;
          e.n_without_value = 1 - e.n;
          e.f = f_of(e.objective);
          e.runs = 1;
        },
        options.out, options.execution, current->interrupted);
  };
  Evaluator ev(ws, fly, print, w.batch);
  current = &ev;
  try {
    std::vector<double> z0 = result.evaluations[static_cast<std::size_t>(Best(result.evaluations))].z;
    if (!w.global_algorithm.empty()) {
      AlgorithmSpec g = w.local;
      g.name = w.global_algorithm;
      result.nlopt_result = "global: " + Minimise(ev, "global", g, w.global_evaluations, z0, 0) + "; ";
      std::vector<Evaluation> all = result.evaluations;
      all.insert(all.end(), ev.evaluations.begin(), ev.evaluations.end());
      z0 = all[static_cast<std::size_t>(Best(all))].z;
    }
    result.nlopt_result += "local: " + Minimise(ev, "local", w.local, w.local.max_evaluations, z0, 0);
  } catch (const Interrupted&) {
    result.interrupted = true;
  }
  for (const Evaluation& e : ev.evaluations) result.evaluations.push_back(e);
  result.fly_wall += ev.fly_wall;
  result.speculated_unused = ev.Unused();
  if (result.interrupted) {
    result.exit_code = 130;
    result.wall = campaigns::MonotonicSeconds() - t0;
    return result;
  }
  result.worst = Best(result.evaluations);
  const Evaluation& worst = result.evaluations[static_cast<std::size_t>(result.worst)];
  result.value = worst.objective;
  for (std::size_t i = 0; i < d; ++i) result.inputs.push_back({w.inputs[i], worst.x[i]});

  // 4. The replay: the worst case flown again with every signal logged and its time series kept.
  CampaignEdit edit = base_edit();
  for (std::size_t i = 0; i < d; ++i) edit.values.emplace_back(w.inputs[i].pointer, worst.x[i]);
  edit.timeseries = "all";
  edit.signals = std::vector<std::string>{"*"};
  result.replay_dir = "worst";
  const Flown flown = FlyCampaign(DeriveCampaign(base, edit), options.out / result.replay_dir, options.execution, true);
  result.fly_wall += flown.fly_wall;
  if (flown.totals.interrupted) {
    result.interrupted = true;
    result.exit_code = 130;
    return result;
  }
  const std::vector<double> values = MetricValues(flown.reduced, w.metric, 0);
  result.replay_value = values.empty() ? NAN : values.front();
  if (!flown.reduced.table.rows.empty()) result.replay_outcome = flown.reduced.table.rows.front().outcome;
  if (!flown.reduced.tracks.empty()) result.track = flown.reduced.tracks.front();
  (void)n_screen;
  result.wall = campaigns::MonotonicSeconds() - t0;
  result.exit_code = std::isfinite(result.value) ? 0 : 3;
  WriteWorstCaseReport(options.out, problem, result);
  ws.journal().Append({{"event", "finished"}, {"worst", worst.index}, {"phase", worst.phase},
                       {"value", std::isfinite(result.value) ? json(result.value) : json(nullptr)}});
  ws.journal().Sync();
  return result;
}

}  // namespace rotorsweep::optimize
