// Units and labels for people (reduce/display.h); the stored numbers stay SI.
#include "reduce/display.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cctype>
#include <exception>
#include <numbers>
#include <optional>

#include "core/config/units.h"
#include "reduce/reduce.h"

namespace rotorsweep::reduce {
namespace {

using Json = nlohmann::json;

std::optional<config::Quantity> Parse(const std::string& text) {
  try {
    return config::ParseQuantity(text);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

double SiOf(const Json& v) {
  if (v.is_number()) return v.get<double>();
  if (v.is_string())
    if (auto q = Parse(v.get<std::string>())) return q->value_si;
  return NAN;
}

// "normal: mean 0.014 kg/m^3, stddev 0.0005 kg/m^3" from a dispersion's own fields.
std::string DescribeDispersion(const Json& d) {
  std::string text = d.value("distribution", std::string("?"));
  std::string params;
  for (const auto& [k, v] : d.items()) {
    if (k == "pointer" || k == "distribution" || k == "direction_pointer") continue;
    std::string value;
    if (v.is_object()) {
      value = DescribeDispersion(v);
      value = "(" + value + ")";
    } else if (v.is_string()) {
      value = v.get<std::string>();
    } else {
      value = v.dump();
    }
    params += fmt::format("{}{} {}", params.empty() ? "" : ", ", k, value);
  }
  if (d.is_object() && d.value("distribution", "") == "percent_of_nominal" && d.contains("percent"))
    params += " (percent of the scenario's nominal value)";
  return params.empty() ? text : text + ": " + params;
}

}  // namespace

std::string FormatShown(double v) {
  if (!std::isfinite(v)) return "—";
  std::string s = fmt::format("{:.6g}", v);
  if (s == "-0") s = "0";
  return s;
}

std::string PrettyUnit(const std::string& symbol) {
  std::string out;
  for (std::size_t i = 0; i < symbol.size(); ++i) {
    if (symbol[i] == '^' && i + 1 < symbol.size() && (symbol[i + 1] == '2' || symbol[i + 1] == '3') &&
        (i + 2 == symbol.size() || !std::isdigit(static_cast<unsigned char>(symbol[i + 2])))) {
      out += symbol[i + 1] == '2' ? "²" : "³";
      ++i;
    } else {
      out += symbol[i];
    }
  }
  return out;
}

std::string FormatWithUnit(double value_si, const DisplayUnit& unit) {
  const std::string n = FormatShown(value_si / unit.scale);
  return unit.symbol.empty() ? n : n + " " + PrettyUnit(unit.symbol);
}

void DescribeForPeople(ReduceResult& r) {
  SummaryTable& t = r.table;
  const Json& campaign = r.info.campaign;
  const auto user_units = UserUnitsByPointer(campaign);
  for (Column& c : t.inputs) {
    const auto it = user_units.find(c.pointer);
    c.shown = ChooseDisplayUnit(c.unit, it == user_units.end() ? "" : it->second);
  }
  for (auto* cols : {&t.metrics, &t.derived})
    for (Column& c : *cols) c.shown = ChooseDisplayUnit(c.unit, "");

  // Trade axes: the campaign's variables, levels in the order it lists them.
  Statistics& s = r.stats;
  s.trade_axes.clear();
  struct AxisSi {
    std::size_t input = 0;
    std::vector<double> si;
  };
  std::vector<AxisSi> axes_si;
  if (campaign.is_object() && campaign.contains("trade") && campaign["trade"].contains("variables"))
    for (const auto& v : campaign["trade"]["variables"]) {
      if (!v.contains("pointer") || !v.contains("values")) continue;
      const std::string pointer = v["pointer"].get<std::string>();
      const auto col = std::find_if(t.inputs.begin(), t.inputs.end(), [&](const Column& c) { return c.pointer == pointer; });
      if (col == t.inputs.end()) continue;
      TradeAxis axis{.name = col->name, .pointer = pointer, .unit = col->shown.symbol, .values = {}};
      AxisSi a{.input = static_cast<std::size_t>(col - t.inputs.begin()), .si = {}};
      for (const auto& x : v["values"]) {
        a.si.push_back(SiOf(x));
        axis.values.push_back(a.si.back() / col->shown.scale);
      }
      s.trade_axes.push_back(std::move(axis));
      axes_si.push_back(std::move(a));
    }
  for (CellResult& c : s.cells) {
    c.design.shown.clear();
    std::string label;
    for (const auto& [name, si] : c.design.trade_inputs) {
      const auto col = std::find_if(t.inputs.begin(), t.inputs.end(), [&](const Column& x) { return x.name == name; });
      if (col == t.inputs.end()) continue;
      DesignValue d{.name = name, .pointer = col->pointer, .value_si = si, .value = si / col->shown.scale,
                    .unit = col->shown.symbol, .level = -1};
      for (std::size_t a = 0; a < axes_si.size(); ++a) {
        if (axes_si[a].input != static_cast<std::size_t>(col - t.inputs.begin())) continue;
        double best = INFINITY;
        for (std::size_t k = 0; k < axes_si[a].si.size(); ++k) {
          const double e = std::abs(axes_si[a].si[k] - si);
          if (e < best && e <= 1e-9 * std::max(1.0, std::abs(si))) best = e, d.level = static_cast<int>(k);
        }
      }
      label += (label.empty() ? "" : ", ") + FormatWithUnit(si, col->shown);
      c.design.shown.push_back(std::move(d));
    }
    c.design.label = label;
  }

  // Provenance: how the runs were drawn.
  Provenance& p = s.provenance;
  p.dispersions.clear();
  if (campaign.is_object() && campaign.contains("sampling") && campaign["sampling"].is_object()) {
    const Json& sm = campaign["sampling"];
    p.sampling = sm;
    p.sampling_method = sm.value("method", std::string());
    if (sm.contains("seed") && sm["seed"].is_number_unsigned()) p.seed = sm["seed"].get<std::uint64_t>();
    else if (sm.contains("seed") && sm["seed"].is_number_integer()) p.seed = static_cast<std::uint64_t>(sm["seed"].get<std::int64_t>());
    if (sm.contains("runs") && sm["runs"].is_number_integer()) p.runs_per_cell = sm["runs"].get<int>();
  }
  if (campaign.is_object() && campaign.contains("dispersions"))
    for (const auto& d : campaign["dispersions"]) {
      if (!d.is_object()) continue;
      DispersionProvenance dp;
      dp.pointer = d.value("pointer", std::string());
      dp.distribution = d.value("distribution", std::string());
      dp.parameters = d;
      dp.parameters.erase("pointer");
      dp.parameters.erase("distribution");
      dp.text = DescribeDispersion(d);
      if (d.contains("direction_pointer") && d["direction_pointer"].is_string() && !d.contains("direction"))
        dp.text += fmt::format("; direction {} uniform over 0–360 deg", d["direction_pointer"].get<std::string>());
      p.dispersions.push_back(std::move(dp));
    }
}

}  // namespace rotorsweep::reduce
