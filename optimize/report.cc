// result.json and report/index.html of an optimisation or worst-case directory (report.h).
#include "optimize/report.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "campaigns/layout/atomic_file.h"
#include "core/config/units.h"
#include "reduce/display.h"

namespace rotorsweep::optimize {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string Escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string G(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : "—"; }

struct Series {
  std::string name, color;
  std::vector<double> x, y;
  bool points = false;   // markers only
};

// A line/marker plot as inline SVG; non-finite points are skipped.
std::string Plot(const std::string& title, const std::vector<Series>& series, const std::string& xlabel,
                 const std::string& ylabel, bool equal_axes = false) {
  const double W = 560, H = 300, L = 70, R = 15, T = 28, B = 42;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const Series& s : series) {
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]); x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]); y1 = std::max(y1, s.y[i]);
    }
  }
  if (!std::isfinite(x0)) return "<p>(nothing to plot)</p>";
  if (x1 == x0) { x0 -= 1; x1 += 1; }
  if (y1 == y0) { y0 -= 1; y1 += 1; }
  const double padx = 0.04 * (x1 - x0), pady = 0.06 * (y1 - y0);
  x0 -= padx; x1 += padx; y0 -= pady; y1 += pady;
  double sx = (W - L - R) / (x1 - x0), sy = (H - T - B) / (y1 - y0);
  if (equal_axes) sx = sy = std::min(sx, sy);
  auto px = [&](double x) { return L + (x - x0) * sx; };
  auto py = [&](double y) { return H - B - (y - y0) * sy; };
  std::string svg = fmt::format(
      "<svg xmlns='http://www.w3.org/2000/svg' width='{}' height='{}' viewBox='0 0 {} {}'>"
      "<rect x='{}' y='{}' width='{}' height='{}' fill='none' stroke='#999'/>"
      "<text x='{}' y='18' font-size='13' font-weight='bold'>{}</text>"
      "<text x='{}' y='{}' font-size='12' text-anchor='middle'>{}</text>"
      "<text x='14' y='{}' font-size='12' text-anchor='middle' transform='rotate(-90 14 {})'>{}</text>",
      W, H, W, H, L, T, W - L - R, H - T - B, L, Escape(title), L + (W - L - R) / 2, H - 8,
      Escape(xlabel), T + (H - T - B) / 2, T + (H - T - B) / 2, Escape(ylabel));
  for (int k = 0; k <= 4; ++k) {
    const double xv = x0 + (x1 - x0) * k / 4, yv = y0 + (y1 - y0) * k / 4;
    svg += fmt::format("<text x='{:.1f}' y='{}' font-size='10' text-anchor='middle'>{}</text>", px(xv),
                       H - B + 14, G(xv));
    svg += fmt::format("<text x='{}' y='{:.1f}' font-size='10' text-anchor='end'>{}</text>", L - 4,
                       py(yv) + 3, G(yv));
  }
  int legend = 0;
  for (const Series& s : series) {
    std::string path;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      if (s.points) {
        svg += fmt::format("<circle cx='{:.1f}' cy='{:.1f}' r='3' fill='{}'/>", px(s.x[i]), py(s.y[i]), s.color);
      } else {
        path += fmt::format("{}{:.1f},{:.1f}", path.empty() ? "M" : " L", px(s.x[i]), py(s.y[i]));
      }
    }
    if (!path.empty())
      svg += fmt::format("<path d='{}' fill='none' stroke='{}' stroke-width='1.6'/>", path, s.color);
    svg += fmt::format("<text x='{}' y='{}' font-size='11' fill='{}'>{}</text>", W - R - 150,
                       T + 14 + 14 * legend++, s.color, Escape(s.name));
  }
  return svg + "</svg>";
}

const char* kStyle =
    "<style>body{font-family:sans-serif;max-width:1000px;margin:1em auto;padding:0 1em}"
    "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #ccc;padding:2px 6px;"
    "font-size:13px;text-align:right}th{background:#eee}td.l,th.l{text-align:left}"
    ".pass{color:#070}.fail{color:#b00}.nd{color:#a60}.note{background:#fff6d5;padding:0.5em}</style>";

std::string Page(const std::string& title, const std::string& body) {
  return "<!DOCTYPE html><html><head><meta charset='utf-8'><title>" + Escape(title) + "</title>" +
         kStyle + "</head><body><h1>" + Escape(title) + "</h1>" + body + "</body></html>\n";
}

void WriteBoth(const fs::path& out, const json& result, const std::string& html) {
  campaigns::WriteFileAtomically(out / "result.json", result.dump(2) + "\n");
  std::error_code ec;
  fs::create_directories(out / "report", ec);
  campaigns::WriteFileAtomically(out / "report" / "index.html", html);
}

std::string VerdictClass(const std::string& v) {
  return v == "pass" ? "pass" : v == "fail" ? "fail" : "nd";
}

}  // namespace

json OptimizeResultJson(const Problem& problem, const OptimizeResult& r) {
  const OptimizeSpec& s = *problem.optimize;
  json evals = json::array();
  for (const Evaluation& e : r.evaluations) {
    json cs = json::array();
    for (const ConstraintValue& c : e.constraints)
      cs.push_back({{"name", c.name}, {"value", Num(c.value)}, {"threshold", Num(c.threshold)}, {"g", c.g}});
    evals.push_back({{"index", e.index}, {"x", e.x}, {"objective", Num(e.objective)}, {"f", e.f},
                     {"feasible", e.feasible}, {"constraints", cs}, {"n", e.n},
                     {"n_without_value", e.n_without_value}, {"dir", e.dir}, {"batch", e.batch},
                     {"batch_size", e.batch_size}});
  }
  json design = json::array();
  if (r.best >= 0) {
    const Evaluation& b = r.evaluations[static_cast<std::size_t>(r.best)];
    for (std::size_t i = 0; i < s.design.size(); ++i) {
      const DesignVariable& v = s.design[i];
      design.push_back({{"pointer", v.pointer}, {"value_si", b.x[i]}, {"value", b.x[i] / v.unit_si},
                        {"unit", v.unit}, {"lower", v.lower / v.unit_si}, {"upper", v.upper / v.unit_si}});
    }
  }
  const Verification& v = r.verification;
  json vc = json::array();
  for (const ConstraintValue& c : v.constraints)
    vc.push_back({{"name", c.name}, {"value", Num(c.value)}, {"threshold", Num(c.threshold)}, {"g", c.g}});
  return {{"kind", "optimize"},
          {"campaign", problem.file},
          {"campaign_hash", problem.campaign.hash},
          {"objective", {{"metric", s.objective.metric}, {"statistic", ToString(s.objective.statistic)},
                         {"probability", Num(s.objective.probability)},
                         {"sense", s.objective.maximize ? "maximize" : "minimize"},
                         {"unit", s.objective.unit}}},
          {"algorithm", s.algorithm.name},
          {"nlopt_result", r.nlopt_result},
          {"speculated_unused", r.speculated_unused},
          {"runs_per_evaluation", problem.campaign.plan.rows.size()},
          {"evaluations", evals},
          {"best", r.best >= 0 ? json(r.evaluations[static_cast<std::size_t>(r.best)].index) : json(nullptr)},
          {"optimum", design},
          {"optimum_feasible", r.best >= 0 && r.evaluations[static_cast<std::size_t>(r.best)].feasible},
          {"verification", {{"dir", v.dir}, {"runs", v.runs}, {"seed", v.seed}, {"done", v.done},
                            {"failed", v.failed}, {"confidence", Num(v.confidence)},
                            {"objective", Num(v.objective.value)}, {"n", v.objective.n},
                            {"n_without_value", v.objective.n_without_value},
                            {"objective_lower", Num(v.objective_bound.lower)},
                            {"objective_upper", Num(v.objective_bound.upper)},
                            {"bound_method", v.objective_bound.method},
                            {"constraints", vc}, {"verdicts", v.verdicts}}},
          {"wall", r.wall}, {"fly_wall", r.fly_wall}};
}

void WriteOptimizeReport(const fs::path& out, const Problem& problem, const OptimizeResult& r) {
  const OptimizeSpec& s = *problem.optimize;
  const json result = OptimizeResultJson(problem, r);
  std::string body;
  const bool has_p = s.objective.statistic == Statistic::kPercentile ||
                     s.objective.statistic == Statistic::kEllipseSemiMajor;
  const std::string what = fmt::format("{} of {}{}", ToString(s.objective.statistic), s.objective.metric,
                                       has_p ? fmt::format(" (p = {:g})", s.objective.probability) : "");
  body += fmt::format(
      "<p>Campaign <code>{}</code> (hash {}). {} the {} over the campaign's {} dispersed runs, "
      "the same draws for every design (common random numbers), with NLopt <b>{}</b>: {} "
      "evaluations, stopped by <code>{}</code>.</p>",
      Escape(problem.file), problem.campaign.hash.substr(0, 12), s.objective.maximize ? "Maximise" : "Minimise",
      Escape(what), problem.campaign.plan.rows.size(), s.algorithm.name, r.evaluations.size(),
      Escape(r.nlopt_result));
  // Convergence.
  Series obj{"objective", "#1f5fbf", {}, {}, true}, best{"best feasible so far", "#c03000", {}, {}, false};
  double running = NAN;
  for (const Evaluation& e : r.evaluations) {
    obj.x.push_back(e.index);
    obj.y.push_back(e.objective);
    if (e.feasible && std::isfinite(e.objective))
      running = !std::isfinite(running) ? e.objective
                : (s.objective.maximize ? std::max(running, e.objective) : std::min(running, e.objective));
    best.x.push_back(e.index);
    best.y.push_back(running);
  }
  body += "<h2>Convergence</h2>" + Plot("Objective per evaluation", {obj, best}, "evaluation",
                                         fmt::format("{} [{}]", what, s.objective.unit));
  if (!s.constraints.empty()) {
    std::vector<Series> gs;
    const char* colors[] = {"#1f5fbf", "#c03000", "#2a8a2a", "#8a2a8a", "#8a6a00"};
    for (std::size_t k = 0; k < s.constraints.size(); ++k) {
      Series g{s.constraints[k].value("name", fmt::format("constraint {}", k)), colors[k % 5], {}, {}, false};
      for (const Evaluation& e : r.evaluations) {
        g.x.push_back(e.index);
        g.y.push_back(k < e.constraints.size() && std::abs(e.constraints[k].g) < 1e5 ? e.constraints[k].g : NAN);
      }
      gs.push_back(g);
    }
    gs.push_back({"g = 0 (feasible below)", "#777", {0, std::max<double>(1, static_cast<double>(r.evaluations.size()) - 1)}, {0, 0}, false});
    body += Plot("Constraint values g per evaluation (g <= 0 satisfied)", gs, "evaluation", "g [SI]");
  }
  // Optimum.
  if (r.best >= 0) {
    const Evaluation& b = r.evaluations[static_cast<std::size_t>(r.best)];
    body += fmt::format("<h2>Optimum (evaluation {}{})</h2><table><tr><th class=l>design variable</th>"
                        "<th>value</th><th>lower</th><th>upper</th></tr>",
                        b.index, b.feasible ? "" : ", <span class=fail>no feasible design found: the least violating</span>");
    for (std::size_t i = 0; i < s.design.size(); ++i) {
      const DesignVariable& v = s.design[i];
      std::string also;
      for (const std::string& p : v.also) also += " = <code>" + Escape(p) + "</code>";
      body += fmt::format("<tr><td class=l><code>{}</code>{}</td><td>{} {}</td><td>{} {}</td><td>{} {}</td></tr>",
                          Escape(v.pointer), also, G(b.x[i] / v.unit_si), Escape(v.unit), G(v.lower / v.unit_si),
                          Escape(v.unit), G(v.upper / v.unit_si), Escape(v.unit));
    }
    body += fmt::format("</table><p>On the optimiser's sample: {} = {} {} ({} runs with a value, {} without).</p>",
                        Escape(what), G(b.objective), Escape(s.objective.unit), b.n, b.n_without_value);
  }
  // Verification.
  const Verification& v = r.verification;
  body += fmt::format(
      "<h2>Verification</h2><p>A fresh campaign at the optimum (<code>{}/</code>): {} runs with seed {} "
      "(new draws; the optimiser's own sample is biased in its favour), {} done, {} failed.</p>"
      "<table><tr><th class=l>statistic</th><th>value</th><th>lower</th><th>upper</th><th class=l>bound</th></tr>"
      "<tr><td class=l>{}</td><td>{} {}</td><td>{}</td><td>{}</td><td class=l>{}</td></tr></table>",
      v.dir, v.runs, v.seed, v.done, v.failed, Escape(what), G(v.objective.value), Escape(s.objective.unit),
      G(v.objective_bound.lower), G(v.objective_bound.upper), Escape(v.objective_bound.method));
  body += "<table><tr><th class=l>requirement</th><th class=l>verdict</th><th class=l>what the runs show</th></tr>";
  for (const json& q : v.verdicts) {
    std::string text;
    for (const json& c : q.at("cells")) text += c.at("text").get<std::string>();
    const std::string verdict = q.at("verdict").get<std::string>();
    body += fmt::format("<tr><td class=l>{}</td><td class='l {}'>{}</td><td class=l>{}</td></tr>",
                        Escape(q.at("name").get<std::string>()), VerdictClass(verdict), verdict, Escape(text));
  }
  body += "</table>";
  // Evaluations.
  body += "<h2>Evaluations</h2><table><tr><th>#</th>";
  for (const DesignVariable& d : s.design) body += fmt::format("<th>{} [{}]</th>", Escape(d.name), Escape(d.unit));
  body += fmt::format("<th>objective [{}]</th>", Escape(s.objective.unit));
  for (const json& c : s.constraints) body += fmt::format("<th>g: {}</th>", Escape(c.value("name", "")));
  body += "<th class=l>directory</th></tr>";
  for (const Evaluation& e : r.evaluations) {
    body += fmt::format("<tr><td>{}</td>", e.index);
    for (std::size_t i = 0; i < s.design.size(); ++i) body += "<td>" + G(e.x[i] / s.design[i].unit_si) + "</td>";
    body += "<td>" + G(e.objective) + "</td>";
    for (const ConstraintValue& c : e.constraints)
      body += fmt::format("<td class='{}'>{}</td>", c.g <= 0 ? "pass" : "fail", G(c.g));
    body += "<td class=l><code>" + e.dir + "/</code></td></tr>";
  }
  body += "</table>";
  WriteBoth(out, result, Page("Optimisation under dispersions", body));
}

json WorstCaseResultJson(const Problem& problem, const WorstCaseResult& r) {
  const WorstCaseSpec& w = *problem.worst_case;
  json inputs = json::array();
  for (const WorstInput& in : r.inputs)
    inputs.push_back({{"pointer", in.input.pointer}, {"name", in.input.name}, {"unit", in.input.unit},
                      {"value", in.value}, {"lower", in.input.lower}, {"upper", in.input.upper},
                      {"nominal", in.input.nominal},
                      {"interval", in.input.bounded ? "support" : "probability_region"},
                      {"shown", {{"unit", in.input.shown.symbol},
                                 {"value", in.value / in.input.shown.scale},
                                 {"lower", in.input.lower / in.input.shown.scale},
                                 {"upper", in.input.upper / in.input.shown.scale},
                                 {"nominal", in.input.nominal / in.input.shown.scale}}}});
  json held = json::array();
  for (std::size_t i = 0; i < w.held.size(); ++i) {
    const reduce::DisplayUnit& u = w.held_shown[i];
    held.push_back({{"pointer", w.held[i].first}, {"value", w.held[i].second},
                    {"shown", {{"unit", u.symbol}, {"value", w.held[i].second / u.scale}}}});
  }
  json evals = json::array();
  for (const Evaluation& e : r.evaluations)
    evals.push_back({{"phase", e.phase}, {"index", e.index}, {"x", e.x}, {"value", Num(e.objective)}, {"dir", e.dir},
                     {"batch", e.batch}, {"batch_size", e.batch_size}});
  return {{"kind", "worst_case"},
          {"campaign", problem.file},
          {"campaign_hash", problem.campaign.hash},
          {"metric", w.metric}, {"unit", w.unit}, {"sense", w.maximize ? "maximize" : "minimize"},
          {"cell", w.cell},
          {"value", Num(r.value)},
          {"shown", {{"unit", w.shown.symbol}, {"value", Num(r.value / w.shown.scale)}}},
          {"replay", {{"dir", r.replay_dir}, {"value", Num(r.replay_value)}, {"outcome", r.replay_outcome},
                      {"command", fmt::format("rotorsweep rerun OUT/{} 0 --out worst.h5", r.replay_dir)}}},
          {"inputs", inputs}, {"held", held},
          {"evaluations", evals},
          {"nlopt_result", r.nlopt_result},
          {"speculated_unused", r.speculated_unused},
          {"statement", "This search found the worst case among the points it flew. It is not a proof "
                        "that no input inside the searched region gives a worse value."},
          {"wall", r.wall}, {"fly_wall", r.fly_wall}};
}

void WriteWorstCaseReport(const fs::path& out, const Problem& problem, const WorstCaseResult& r) {
  const WorstCaseSpec& w = *problem.worst_case;
  const json result = WorstCaseResultJson(problem, r);
  std::string body;
  body += fmt::format(
      "<p class=note><b>A worst case found, not a proof.</b> The search flew {} points inside the "
      "dispersion bounds (unbounded distributions: the central {:g} % of each) and reports the "
      "{} {} it found. An input combination it did not fly may be worse.</p>",
      r.evaluations.size(), 100 * w.probability_region, w.maximize ? "largest" : "smallest", Escape(w.metric));
  const std::string metric_unit = Escape(reduce::PrettyUnit(w.shown.symbol));
  body += fmt::format("<p>Campaign <code>{}</code>, trade cell {}. Worst {} = <b>{} {}</b> (replay: {} {}, "
                      "outcome {}). Replay it with <code>rotorsweep rerun OUT/{} 0 --out worst.h5</code> "
                      "(bit-identical to <code>OUT/{}/runs/000000.h5</code>).</p>",
                      Escape(problem.file), w.cell, Escape(w.metric), G(r.value / w.shown.scale), metric_unit,
                      G(r.replay_value / w.shown.scale), metric_unit, Escape(r.replay_outcome), r.replay_dir,
                      r.replay_dir);
  body += "<h2>Inputs of the worst case</h2><table><tr><th class=l>input</th><th>worst</th><th>nominal</th>"
          "<th>searched from</th><th>to</th><th class=l>interval</th></tr>";
  for (const WorstInput& in : r.inputs) {
    const double k = in.input.shown.scale;
    const std::string unit = Escape(reduce::PrettyUnit(in.input.shown.symbol));
    body += fmt::format("<tr><td class=l><code>{}</code></td><td>{} {}</td><td>{}</td><td>{}</td><td>{}</td><td class=l>{}</td></tr>",
                        Escape(in.input.pointer), G(in.value / k), unit, G(in.input.nominal / k),
                        G(in.input.lower / k), G(in.input.upper / k),
                        in.input.bounded ? "the distribution's support" : "central probability region");
  }
  body += "</table>";
  if (!w.held.empty()) {
    body += "<p>Held (not searched): ";
    for (std::size_t i = 0; i < w.held.size(); ++i)
      body += fmt::format("{}<code>{}</code> = {}", i ? ", " : "", Escape(w.held[i].first),
                          Escape(reduce::FormatWithUnit(w.held[i].second, w.held_shown[i])));
    body += ". The scenario's own random streams (turbulence, navigation) are those of run 0 at the campaign seed in every evaluation.</p>";
  }
  std::vector<Series> phases;
  const std::vector<std::pair<std::string, std::string>> kinds = {
      {"screening", "#888"}, {"global", "#1f5fbf"}, {"local", "#c03000"}};
  int k = 0;
  for (const auto& [phase, color] : kinds) {
    Series s{phase, color, {}, {}, true};
    for (const Evaluation& e : r.evaluations) {
      if (e.phase != phase) { continue; }
      s.x.push_back(k);
      s.y.push_back(e.objective / w.shown.scale);
      ++k;
    }
    if (!s.x.empty()) phases.push_back(s);
  }
  body += "<h2>Search</h2>" + Plot(fmt::format("{} per evaluation", w.metric), phases, "evaluation (in order)",
                                   fmt::format("{} [{}]", w.metric, reduce::PrettyUnit(w.shown.symbol)));
  body += fmt::format("<p>NLopt: {}.</p>", Escape(r.nlopt_result));
  if (!r.track.time.empty()) {
    body += "<h2>Trajectory of the worst case (replay)</h2>";
    body += Plot("Plan view", {{"track", "#1f5fbf", r.track.east, r.track.north, false}}, "East [m]", "North [m]", true);
    body += Plot("Height", {{"height", "#1f5fbf", r.track.time, r.track.height, false}}, "time [s]", "height [m]");
  }
  body += "<h2>Evaluations</h2><table><tr><th class=l>phase</th><th>#</th>";
  for (const WorstInput& in : r.inputs)
    body += fmt::format("<th>{} [{}]</th>", Escape(in.input.name), Escape(reduce::PrettyUnit(in.input.shown.symbol)));
  body += fmt::format("<th>{} [{}]</th></tr>", Escape(w.metric), metric_unit);
  for (const Evaluation& e : r.evaluations) {
    body += fmt::format("<tr><td class=l>{}</td><td>{}</td>", e.phase, e.index);
    for (std::size_t i = 0; i < e.x.size() && i < r.inputs.size(); ++i)
      body += "<td>" + G(e.x[i] / r.inputs[i].input.shown.scale) + "</td>";
    body += "<td>" + G(e.objective / w.shown.scale) + "</td></tr>";
  }
  body += "</table>";
  WriteBoth(out, result, Page("Worst-case search inside the dispersions", body));
}

}  // namespace rotorsweep::optimize
