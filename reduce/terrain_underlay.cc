#include "reduce/terrain_underlay.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>

#include "campaigns/layout/layout.h"
#include "core/environment/terrain.h"
#include "core/math/constants.h"
#include "core/output/run_file.h"
#include "core/scenario/build.h"
#include "reduce/reduce.h"

namespace rotorsweep::reduce {

namespace fs = std::filesystem;
using Json = nlohmann::json;

TerrainUnderlay SampleUnderlay(const environment::TerrainModel& terrain, const Eigen::Vector2d& target_W,
                               double e0, double e1, double n0, double n1, int n) {
  TerrainUnderlay u;
  u.target_W = target_W;
  u.step = std::max(e1 - e0, n1 - n0) / n;
  u.east0 = e0;
  u.north0 = n0;
  u.n_north = u.n_east = n;
  u.sun_azimuth = kSunAzimuthDeg * math::kPi / 180;
  u.sun_elevation = kSunElevationDeg * math::kPi / 180;
  const Eigen::Vector3d sun_W(std::cos(u.sun_elevation) * std::cos(u.sun_azimuth),
                              std::cos(u.sun_elevation) * std::sin(u.sun_azimuth), -std::sin(u.sun_elevation));
  u.height.resize(static_cast<std::size_t>(n) * n);
  u.shade.resize(u.height.size());
  u.min_height = std::numeric_limits<double>::infinity();
  u.max_height = -u.min_height;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double north = target_W.x() + n0 + (i + 0.5) * u.step, east = target_W.y() + e0 + (j + 0.5) * u.step;
      const environment::TerrainPoint p = environment::CalcTerrain(terrain, north, east);
      const std::size_t k = static_cast<std::size_t>(i) * n + j;
      u.height[k] = static_cast<float>(p.height);
      u.shade[k] = static_cast<float>(std::max(0.0, p.normal_W.dot(sun_W)));
      u.min_height = std::min(u.min_height, p.height);
      u.max_height = std::max(u.max_height, p.height);
    }
  }
  return u;
}

namespace {

std::string Describe(const Json& t) {
  const std::string type = t.at("type").get<std::string>();
  if (type == "dem")
    return fmt::format("DEM {} ({})", fs::path(t.at("file").get<std::string>()).filename().string(),
                       t.at("interpolation").get<std::string>());
  if (type == "grid") return fmt::format("grid {}", fs::path(t.at("file").get<std::string>()).filename().string());
  if (type == "sum") {
    std::string s;
    for (const Json& c : t.at("components")) s += (s.empty() ? "" : " + ") + Describe(c);
    return s;
  }
  return type;
}

// The page's square around a set of local points with the target (report_page.html, square()),
// widened by a third so a pan does not run off the ground at once.
struct Square {
  double e0 = 0, e1 = 0, n0 = 0, n1 = 0;
  void Add(double e, double n) {
    e0 = std::min(e0, e);
    e1 = std::max(e1, e);
    n0 = std::min(n0, n);
    n1 = std::max(n1, n);
  }
};

}  // namespace

std::vector<TerrainUnderlay> TerrainUnderlays(const ReduceResult& r, std::vector<std::string>& warnings) {
  const SummaryTable& t = r.table;
  const int dn = t.DerivedIndex(kDerivedNorth), de = t.DerivedIndex(kDerivedEast);
  const campaigns::CampaignPaths paths{r.info.dir};
  struct Group {
    Json terrain;
    Eigen::Vector2d target_W;
    Square square;
    std::vector<int> cells;
  };
  std::map<std::string, Group> groups;  // by terrain block and target
  for (const CellResult& c : r.stats.cells) {
    const RunRow* first = nullptr;
    Square sq;
    for (const RunRow& row : t.rows) {
      if (row.cell != c.cell || row.state != RunState::kDone) continue;
      if (first == nullptr) first = &row;
      if (row.landed && dn >= 0 && de >= 0) sq.Add(row.derived[de], row.derived[dn]);
    }
    if (first == nullptr) continue;
    Json terrain;
    try {
      terrain = Json::parse(output::RunFileReader(paths.Run(first->run_id)).ReadScenario()).at("environment").at("terrain");
    } catch (const std::exception&) {
      continue;  // a run file without its scenario: nothing to draw
    }
    if (terrain.at("type") == "flat") continue;
    const Eigen::Vector2d tgt = c.landing.target_W;
    if (r.analysis.airfield)
      for (const Eigen::Vector2d& v : r.analysis.airfield->vertices()) sq.Add(v.y() - tgt.y(), v.x() - tgt.x());
    for (const EllipseSet& e : c.landing.ellipses)
      for (const auto* o : {&e.chi2.outline, &e.hotelling.outline})
        for (const Eigen::Vector2d& p : *o) sq.Add(p.y(), p.x());
    const std::string key = terrain.dump() + fmt::format("|{:.17g},{:.17g}", tgt.x(), tgt.y());
    auto [it, fresh] = groups.try_emplace(key);
    Group& g = it->second;
    if (fresh) {
      g.terrain = terrain;
      g.target_W = tgt;
      g.square = sq;
    } else {
      g.square.Add(sq.e0, sq.n0);
      g.square.Add(sq.e1, sq.n1);
    }
    g.cells.push_back(c.cell);
  }
  std::vector<TerrainUnderlay> out;
  for (auto& [key, g] : groups) {
    const Square& s = g.square;
    const double ce = (s.e0 + s.e1) / 2, cn = (s.n0 + s.n1) / 2;
    const double half = 0.55 * std::max({s.e1 - s.e0, s.n1 - s.n0, 1e-3}) * 4.0 / 3.0;
    try {
      const environment::TerrainModel terrain = scenario::BuildTerrain(g.terrain);
      TerrainUnderlay u = SampleUnderlay(terrain, g.target_W, ce - half, ce + half, cn - half, cn + half);
      u.cells = g.cells;
      u.source = Describe(g.terrain);
      out.push_back(std::move(u));
    } catch (const std::exception& e) {  // config::ConfigErrors (a DEM GDAL cannot open), a bad grid
      warnings.push_back(fmt::format("terrain under the landings not drawn: {}", e.what()));
    }
  }
  return out;
}

Json UnderlayJson(const TerrainUnderlay& u) {
  Json h = Json::array(), s = Json::array();
  for (float v : u.height) h.push_back(std::round(static_cast<double>(v) * 1000) / 1000);
  for (float v : u.shade) s.push_back(std::round(static_cast<double>(v) * 1000) / 1000);
  return {{"cells", u.cells},         {"source", u.source},       {"target_W", {u.target_W.x(), u.target_W.y()}},
          {"north0", u.north0},       {"east0", u.east0},         {"step", u.step},
          {"n_north", u.n_north},     {"n_east", u.n_east},       {"height", h},
          {"shade", s},               {"sun_azimuth_deg", kSunAzimuthDeg}, {"sun_elevation_deg", kSunElevationDeg},
          {"min_height", u.min_height}, {"max_height", u.max_height}};
}

}  // namespace rotorsweep::reduce
