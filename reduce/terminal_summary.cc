// The terminal summary of `rotorsweep reduce` (reduce/reduce.h TerminalSummary): one screen, trade
// cells named by their designs in the user's units, angles in degrees.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "reduce/display.h"
#include "reduce/reduce.h"
#include "reduce/stats.h"

namespace rotorsweep::reduce {
namespace {

// The verdict as people read it, the same words as the report page (JSON: ToString(Verdict)).
const char* VerdictWord(Verdict v) {
  return v == Verdict::kPass ? "PASS" : v == Verdict::kFail ? "FAIL" : "NOT DEMONSTRATED";
}

// The median over the done runs of one cell of a per-run value (NaN when none).
std::string Cut(const std::string& s, std::size_t width) {
  return s.size() <= width ? s : s.substr(0, width - 1) + "…";
}

// One line per trade cell: its design, landings and the metrics a trade compares.
void TradeTable(const ReduceResult& r, std::string& out) {
  const Statistics& s = r.stats;
  const SummaryTable& t = r.table;
  struct Col {
    std::string head;
    std::function<std::string(const CellResult&)> cell;
  };
  std::vector<Col> cols;
  for (std::size_t a = 0; a < s.trade_axes.size(); ++a) {
    const TradeAxis& ax = s.trade_axes[a];
    cols.push_back({ax.name + (ax.unit.empty() ? "" : " [" + PrettyUnit(ax.unit) + "]"), [a](const CellResult& c) {
                      return a < c.design.shown.size() ? FormatShown(c.design.shown[a].value) : std::string("—");
                    }});
  }
  cols.push_back({"landed", [](const CellResult& c) {
                    return c.success ? fmt::format("{}/{}", c.success->k, c.success->n) : std::string("—");
                  }});
  auto metric_col = [&](const std::string& name, const std::string& head, double p) {
    const int m = t.MetricIndex(name), d = t.DerivedIndex(name);
    if (m < 0 && d < 0) return;
    const Column& col = m >= 0 ? t.metrics[m] : t.derived[d];
    const DisplayUnit u = col.shown;
    cols.push_back({fmt::format("{} P{:g} [{}]", head, 100 * p, PrettyUnit(u.symbol)), [name, p, u](const CellResult& c) {
                      const auto it = c.metrics.find(name);
                      if (it == c.metrics.end() || it->second.n == 0) return std::string("—");
                      for (const PercentileBound& b : it->second.percentiles)
                        if (std::abs(b.p - p) < 1e-12) return FormatShown(b.value / u.scale);
                      return std::string("—");
                    }});
  };
  metric_col("energy", "energy", 0.5);
  metric_col("hover_power", "hover power", 0.5);
  metric_col("peak_power", "peak power", 0.5);
  metric_col("landing_distance", "landing distance", 0.5);
  metric_col("max_tilt", "max tilt", 0.99);
  if (r.analysis.clearance)
    cols.push_back({"min clearance P1 [m] (min)", [](const CellResult& c) {
                      const auto it = c.low_tails.find(kDerivedClearance);
                      if (it == c.low_tails.end() || it->second.n == 0) return std::string("—");
                      return fmt::format("{} ({})", FormatShown(it->second.value), FormatShown(it->second.min));
                    }});
  std::vector<std::vector<std::string>> rows;
  std::vector<std::size_t> width(cols.size() + 1, 4);
  for (std::size_t k = 0; k < cols.size(); ++k) width[k + 1] = cols[k].head.size();
  for (const CellResult& c : s.cells) {
    std::vector<std::string> row{std::to_string(c.cell)};
    for (const Col& col : cols) row.push_back(col.cell(c));
    for (std::size_t k = 0; k < row.size(); ++k) width[k] = std::max(width[k], row[k].size());
    rows.push_back(std::move(row));
  }
  auto emit = [&](const std::vector<std::string>& row) {
    std::string l = "  ";
    for (std::size_t k = 0; k < row.size(); ++k) l += fmt::format("{:>{}}  ", row[k], width[k]);
    while (!l.empty() && l.back() == ' ') l.pop_back();
    out += l + "\n";
  };
  std::vector<std::string> head{"cell"};
  for (const Col& col : cols) head.push_back(col.head);
  out += "trade table  per design cell (done runs; hover power: mean cell power over the hover segments)\n";
  emit(head);
  for (const auto& row : rows) emit(row);
}

}  // namespace

std::string TerminalSummary(const ReduceResult& r) {
  const Statistics& s = r.stats;
  const bool multi = s.cells.size() > 1;
  std::string out;
  auto line = [&out](const std::string& l) { out += l + "\n"; };
  line(fmt::format("campaign     {}  (hash {}…)", r.info.dir.string(), r.info.hash.substr(0, 12)));
  line(fmt::format("runs         {} planned: {} done, {} failed, {} missing{}{}", r.planned, r.done, r.failed, r.missing,
                   r.corrupt ? fmt::format(", {} corrupt (skipped)", r.corrupt) : "",
                   r.foreign ? fmt::format(", {} from another campaign (skipped)", r.foreign) : ""));
  if (r.missing > 0) line(fmt::format("             {} runs not in yet: statistics cover the runs present", r.missing));
  if (multi && !s.trade_axes.empty()) {
    std::string axes;
    for (const TradeAxis& a : s.trade_axes) {
      std::string levels;
      for (double v : a.values) levels += fmt::format("{}{}", levels.empty() ? "" : ", ", FormatShown(v));
      axes += fmt::format("{}{} ({}{}{})", axes.empty() ? "" : " × ", a.name, levels, a.unit.empty() ? "" : " ",
                          PrettyUnit(a.unit));
    }
    line(fmt::format("trade        {} cells: {}", s.cells.size(), axes));
  }
  const int w = 13;  // label column
  const std::string in = multi ? "  " : "";
  for (const CellResult& c : s.cells) {
    if (multi) line(fmt::format("{:<13}{}", fmt::format("cell {}", c.cell), c.design.label.empty() ? "(no trade values)" : c.design.label));
    std::map<std::string, int> outc;
    for (const auto& row : r.table.rows)
      if (row.cell == c.cell && (row.state == RunState::kDone || row.state == RunState::kFailed)) ++outc[row.outcome];
    std::string o;
    for (const auto& [k, v] : outc) o += fmt::format("{}{} {}", o.empty() ? "" : ", ", v, k);
    line(fmt::format("{:<{}}{}", in + "outcomes", w, o.empty() ? "none yet" : o));
    if (c.success)
      line(fmt::format("{:<{}}{}/{} = {:.3f}  ({:g} % CP [{:.4f}, {:.4f}])", in + "landed", w, c.success->k,
                       c.success->n, c.success->p, 100 * r.analysis.confidence, c.success->clopper_pearson.lower,
                       c.success->clopper_pearson.upper));
    const LandingStats& L = c.landing;
    if (L.mean_local)
      line(fmt::format("{:<{}}mean N {:+.3f} m  E {:+.3f} m (offset {:.3f} m from the target)", in + "landing", w,
                       L.mean_local->x(), L.mean_local->y(), L.offset_from_target));
    for (const EllipseSet& e : L.ellipses) {
      const EllipseResult& h = e.hotelling;
      line(fmt::format("{:<{}}{:>5g} %  {:.3f} × {:.3f} m full axes (Hotelling k {:.3f}; χ² k {:.3f}: {:.3f} × {:.3f}), "
                       "az {:.1f}°, {} of {} inside",
                       in + "  ellipse", w, 100 * e.p, 2 * h.semi_major, 2 * h.semi_minor, h.k, e.chi2.k,
                       2 * e.chi2.semi_major, 2 * e.chi2.semi_minor, h.azimuth_deg, h.inside, h.of));
    }
    if (c.containment && c.containment->fraction) {
      const Containment& A = *c.containment;
      line(fmt::format("{:<{}}{}/{} inside = {:.4f}  CP [{:.4f}, {:.4f}]{}", in + "airfield", w, A.inside, A.of,
                       *A.fraction, A.clopper_pearson.lower, A.clopper_pearson.upper,
                       A.gaussian_model ? fmt::format("; Gaussian model {:.5f} (model)", *A.gaussian_model) : ""));
    }
    // Model validity: how much of the flights ran on airfoil data and how much on its extension.
    {
      auto mean_max = [&](const char* key, double& mean, double& max) {
        const auto it = c.metrics.find(key);
        if (it == c.metrics.end() || it->second.n == 0) return false;
        mean = it->second.mean;
        max = it->second.max;
        return true;
      };
      double am = 0, ax = 0, sm = 0, sx = 0, mm = 0, mx = 0, rm = 0, rx = 0, vm = 0, vx = 0;
      if (mean_max("airfoil_alpha_outside_fraction", am, ax)) {
        for (const auto& [name, d] : c.metrics) {
          if (name.rfind("time_in_vrs_", 0) == 0 && d.n > 0) {
            vm += d.mean;
            vx = std::max(vx, d.max);
          }
        }
        mean_max("airfoil_stall_fraction", sm, sx);
        mean_max("airfoil_mach_outside_fraction", mm, mx);
        mean_max("airfoil_reynolds_outside_fraction", rm, rx);
        line(fmt::format("{:<{}}blade elements outside the airfoil data in flight: α {:.1f} % (worst run {:.1f} %), "
                         "past stall {:.1f} % ({:.1f} %), Mach {:.1f} % ({:.1f} %), Re {:.1f} % ({:.1f} %); "
                         "time in VRS {:.2f} s per run (worst rotor {:.2f} s)",
                         in + "validity", w, 100 * am, 100 * ax, 100 * sm, 100 * sx, 100 * mm, 100 * mx, 100 * rm,
                         100 * rx, vm, vx));
      }
    }
    if (c.clearance && c.clearance->n > 0) {
      const ClearanceStats& CL = *c.clearance;
      std::string tail;
      if (const auto it = c.low_tails.find(kDerivedClearance); it != c.low_tails.end() && it->second.n > 0) {
        const LowTail& lt = it->second;
        tail = fmt::format("; P1 {:.3f} m, ≤ {} at {:g} %; min bounds P1 from below at {:.1f} %{}", lt.value,
                           lt.upper_rank ? fmt::format("{:.3f} m", lt.upper_bound) : std::string("— (too few runs)"),
                           100 * lt.confidence, 100 * lt.min_confidence,
                           lt.lower_rank ? "" : fmt::format(" ({:g} % needs {} runs)", 100 * lt.confidence, lt.runs_for_lower_bound));
      }
      line(fmt::format("{:<{}}min {:.3f} m over {} runs; P(contact) {:.4f} CP [{:.4f}, {:.4f}]{}", in + "clearance", w,
                       CL.distribution.min, CL.n, CL.p_contact, CL.p_contact_cp.lower, CL.p_contact_cp.upper, tail));
    }
  }
  if (multi) TradeTable(r, out);
  for (const RequirementResult& q : s.requirements) {
    line(fmt::format("{:<17}{}", VerdictWord(q.verdict), q.name));
    for (const RequirementCell& c : q.cells) {
      std::string where;
      if (multi) {
        const std::string& label = static_cast<std::size_t>(c.cell) < s.cells.size() ? s.cells[c.cell].design.label : "";
        where = label.empty() ? fmt::format("cell {}: ", c.cell) : fmt::format("cell {} ({}): ", c.cell, Cut(label, 60));
      }
      line(fmt::format("{:<17}{}{}", "", where, c.text));
    }
  }
  for (std::size_t i = 0; i < r.warnings.size() && i < 8; ++i) line("warning      " + r.warnings[i]);
  if (r.warnings.size() > 8) line(fmt::format("warning      … {} more (report.json)", r.warnings.size() - 8));
  return out;
}

}  // namespace rotorsweep::reduce
