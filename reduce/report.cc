#include "reduce/report.h"

#include <fmt/core.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "campaigns/layout/atomic_file.h"

namespace rotorsweep::reduce {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// JavaScript safe inside <script>: only "</script" and "<!--" can end or confuse the element;
// "<\/script" and "<\!--" mean the same inside strings and regular expressions.
std::string ScriptSafe(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<' && i + 7 < s.size() && s[i + 1] == '/' &&
        std::equal(s.begin() + i + 2, s.begin() + i + 8, "script", [](char a, char b) { return std::tolower(a) == b; })) {
      out += "<\\/";
      ++i;
    } else if (s.compare(i, 4, "<!--") == 0) {
      out += "<\\";  // the '!' follows unchanged
    } else {
      out += s[i];
    }
  }
  return out;
}

// JSON safe inside <script type="application/json">: '<', '>' and '&' only occur inside strings,
// where the escapes \u003c, \u003e and \u0026 are equivalent, so no "</script" or "<!--" can end
// or confuse the element; U+2028 and U+2029 (legal in JSON strings, line terminators in older
// JavaScript) are written \u2028 and \u2029.
std::string JsonSafe(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '<') out += "\\u003c";
    else if (c == '>') out += "\\u003e";
    else if (c == '&') out += "\\u0026";
    else if (c == '\xE2' && i + 2 < s.size() && s[i + 1] == '\x80' && (s[i + 2] == '\xA8' || s[i + 2] == '\xA9')) {
      out += s[i + 2] == '\xA8' ? "\\u2028" : "\\u2029";
      i += 2;
    } else {
      out += c;
    }
  }
  return out;
}

// Text safe as HTML element content or a quoted attribute value.
std::string HtmlEscape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

// Replaces each placeholder of `page` by its value in one pass over the template, so a value that
// happens to contain a placeholder (a description with "/*@data@*/") is never substituted again.
// Each placeholder must occur exactly once in the template.
std::string FillTemplate(const std::string& page, const std::vector<std::pair<std::string, std::string>>& values) {
  std::vector<std::pair<std::size_t, std::size_t>> at;  // position in page, index in values
  for (std::size_t k = 0; k < values.size(); ++k) {
    const std::string& key = values[k].first;
    const auto pos = page.find(key);
    if (pos == std::string::npos || page.find(key, pos + 1) != std::string::npos) {
      throw std::logic_error("report template must hold " + key + " exactly once");
    }
    at.emplace_back(pos, k);
  }
  std::sort(at.begin(), at.end());
  std::string out;
  std::size_t from = 0;
  for (const auto& [pos, k] : at) {
    out.append(page, from, pos - from);
    out += values[k].second;
    from = pos + values[k].first.size();
  }
  out.append(page, from, std::string::npos);
  return out;
}

Json Num(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

// Every floating-point number under `j` rounded to `digits` significant digits (the page shows at
// most six; report.json keeps full precision).
void RoundNumbers(Json& j, int digits) {
  if (j.is_number_float()) {
    const double v = j.get<double>();
    if (std::isfinite(v)) j = std::strtod(fmt::format("{:.{}g}", v, digits).c_str(), nullptr);
  } else if (j.is_array() || j.is_object()) {
    for (auto& x : j) RoundNumbers(x, digits);
  }
}

}  // namespace

fs::path FindWebModules() {
  fs::path dir;
  if (const char* env = std::getenv("ROTORSWEEP_WEB_DIR"); env && *env) dir = env;
  else dir = fs::path(RS_WEB_MODULES);
  for (const char* f : {"vega/build/vega.min.js", "vega-lite/build/vega-lite.min.js", "vega-embed/build/vega-embed.min.js"})
    if (!fs::is_regular_file(dir / f))
      throw std::runtime_error(fmt::format(
          "the report's plotting library is not installed: {} is missing (run scripts/install-deps, which runs "
          "`npm ci` in third_party/web; or set ROTORSWEEP_WEB_DIR to a node_modules folder with vega, vega-lite "
          "and vega-embed)",
          (dir / f).string()));
  return dir;
}

Json ReportJson(const ReduceResult& r) {
  Json j = StatisticsJson(r.stats, r.analysis);
  const SummaryTable& t = r.table;
  Json cols = Json::object();
  auto meta = [](const std::vector<Column>& v) {
    Json a = Json::array();
    for (const auto& c : v)
      a.push_back({{"name", c.name}, {"unit", c.unit}, {"pointer", c.pointer}, {"kind", c.kind},
                   {"shown_unit", c.shown.symbol}, {"shown_scale", c.shown.scale}});
    return a;
  };
  cols["inputs"] = meta(t.inputs);
  cols["metrics"] = meta(t.metrics);
  cols["derived"] = meta(t.derived);
  j["columns"] = cols;
  Json runs = Json::array();
  for (const auto& row : t.rows) {
    Json in = Json::array(), me = Json::array(), de = Json::array();
    for (double v : row.inputs) in.push_back(Num(v));
    for (double v : row.metrics) me.push_back(Num(v));
    for (double v : row.derived) de.push_back(Num(v));
    runs.push_back({{"id", row.run_id}, {"cell", row.cell}, {"state", ToString(row.state)}, {"outcome", row.outcome},
                    {"reason", row.state == RunState::kCorrupt || row.state == RunState::kForeign ? row.note : row.reason},
                    {"failure", row.failure}, {"landed", row.landed}, {"inputs", in}, {"metrics", me}, {"derived", de}});
  }
  j["runs"] = runs;
  Json tracks = Json::array();
  for (const auto& tr : r.tracks) tracks.push_back({{"id", tr.run_id}, {"t", tr.time}, {"n", tr.north}, {"e", tr.east}, {"h", tr.height}});
  j["tracks"] = tracks;
  Json terrain = Json::array();
  for (const TerrainUnderlay& u : r.terrain) terrain.push_back(UnderlayJson(u));
  j["terrain"] = terrain;
  j["rerun_command"] = fmt::format("rotorsweep rerun {} {{id}} --out run_{{id}}.h5", r.info.dir.string());
  return j;
}

void WriteReport(const ReduceResult& r, const fs::path& report_dir, const fs::path& web) {
  fs::create_directories(report_dir);
  const Json data = ReportJson(r);
  // The page's copy: per-run values to six significant digits (what the page shows), track
  // samples to five (1 cm in 1 km): a 10,000-run page stays under 10 MB (docs/performance.md).
  Json page_data = data;
  RoundNumbers(page_data["runs"], 6);
  RoundNumbers(page_data["tracks"], 5);
  const std::string title = r.info.description.empty() ? r.info.dir.filename().string() : r.info.description;
  const std::string page = FillTemplate(
      ReportPageTemplate(),
      {{"<!--@title@-->", HtmlEscape(title)},
       {"/*@vega@*/", ScriptSafe(ReadText(web / "vega/build/vega.min.js"))},
       {"/*@vega-lite@*/", ScriptSafe(ReadText(web / "vega-lite/build/vega-lite.min.js"))},
       {"/*@vega-embed@*/", ScriptSafe(ReadText(web / "vega-embed/build/vega-embed.min.js"))},
       {"/*@data@*/", JsonSafe(page_data.dump(-1, ' ', false, Json::error_handler_t::replace))}});
  campaigns::WriteFileAtomically(report_dir / "report.json", data.dump(1, ' ', false, Json::error_handler_t::replace));
  campaigns::WriteFileAtomically(report_dir / "index.html", page);
}

}  // namespace rotorsweep::reduce
