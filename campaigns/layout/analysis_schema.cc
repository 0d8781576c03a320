// The /analysis section's schema (moved here from campaign_schema.cc so that reduce, which links only
// the layout library of campaigns/, reads its defaults from the same declaration).
#include "campaigns/layout/analysis_schema.h"

#include <stdexcept>
#include <string>

namespace rotorsweep::campaigns {
namespace {

using namespace rotorsweep::config;

Schema Xyz(Dimension dim, const char* what) { return Vector(3, dim, what); }

// Geometric primitives for clearance (contract: capsule, box, cylinder; mesh for obstacles).
Fields PrimitiveAlternatives(bool with_mesh) {
  Fields alternatives = {
      {"capsule",
       Object("Capsule: the segment p0-p1 swept by a sphere of `radius`",
              {{"p0", Xyz(kLength, "First end of the axis segment")},
               {"p1", Xyz(kLength, "Second end of the axis segment")},
               {"radius", Number(kLength, "Radius").Greater(0)}})},
      {"box",
       Object("Box: centre, half extents along its own axes, orientation roll-pitch-yaw",
              {{"center", Xyz(kLength, "Centre")},
               {"half_extents", Xyz(kLength, "Half extents along the box axes")},
               {"rpy", Vector(3, kAngle, "Roll, pitch, yaw of the box axes")
                           .Default(nlohmann::json::array({0, 0, 0}))}})},
      {"cylinder",
       Object("Cylinder: centre, axis direction, radius and half length",
              {{"center", Xyz(kLength, "Centre")},
               {"axis", Vector(3, kDimensionless, "Axis direction (normalised by reduce)")},
               {"radius", Number(kLength, "Radius").Greater(0)},
               {"half_length", Number(kLength, "Half length along the axis").Greater(0)}})},
  };
  if (with_mesh) {
    alternatives.push_back(
        {"mesh",
         Object("Triangle mesh: an OBJ file or inline vertices and triangles, placed by centre "
                "and roll-pitch-yaw",
                {{"file", Path("Wavefront OBJ file").Optional()},
                 {"vertices", Array(Vector(3, kLength, "Vertex"), "Inline vertices").Optional()},
                 {"triangles", Array(Json("Three vertex indices (0-based)"), "Inline triangles")
                                   .Optional()},
                 {"center", Vector(3, kLength, "Position of the mesh origin")
                                .Default(nlohmann::json::array({0, 0, 0}))},
                 {"rpy", Vector(3, kAngle, "Roll, pitch, yaw of the mesh")
                             .Default(nlohmann::json::array({0, 0, 0}))}})});
  }
  return alternatives;
}

Schema BuildAnalysisSchema() {
  return Object(
      "What reduce computes from the runs (docs/campaigns.md): landing statistics, airfield "
      "containment, requirements, clearance",
      {
          {"target", Vector(2, kLength, "Landing target [North, East] in W; default: the "
                                        "scenario's flight_plan target").Optional()},
          {"ellipse_probabilities",
           Array(Number(kDimensionless, "Probability").Greater(0).Less(1),
                 "Probabilities of the landing-dispersion ellipses")
               .Default(nlohmann::json::array({0.5, 0.95, 0.99}))},
          {"confidence", Number(kDimensionless, "Confidence level of bounds and requirement "
                                                "tests").Default(0.9).Greater(0).Less(1)},
          {"airfield",
           Object("Airfield polygon the vehicle must land inside",
                  {{"vertices", Array(Vector(2, kLength, "Vertex [North, East] in W"),
                                      "Polygon vertices in order").MinItems(3)},
                   {"footprint_radius", Number(kLength, "Landing footprint radius: the "
                                                        "footprint, not only the centre, must "
                                                        "be inside").Default(0).Min(0)}})
               .Optional()},
          {"requirements",
           Array(Object("One requirement judged by reduce --check",
                        {{"name", String("Name shown in reports")},
                         {"metric", String("landed_inside_airfield, min_clearance or a summary "
                                           "metric name")},
                         {"kind", Enum("How the metric is judged",
                                       {"probability", "percentile_max", "percentile_min", "min",
                                        "max"})},
                         {"threshold", Json("Threshold: an SI number or a quantity string of "
                                            "the metric's unit").Optional()},
                         {"probability", Number(kDimensionless, "Required probability or "
                                                                "percentile").Greater(0).Less(1)
                                             .Optional()},
                         {"confidence", Number(kDimensionless, "Confidence (default: "
                                                               "analysis.confidence)")
                                            .Greater(0).Less(1).Optional()}}),
                 "Requirements")
               .Default(nlohmann::json::array())},
          {"clearance",
           Object("Minimum distance between the vehicle envelope and obstacles",
                  {{"envelope", Array(Variant("Envelope primitive in the body frame B", "type",
                                              PrimitiveAlternatives(false)),
                                      "Vehicle envelope in B").MinItems(1)},
                   {"obstacles", Array(Variant("Obstacle in the world frame W", "type",
                                               PrimitiveAlternatives(true)),
                                       "Obstacles in W").MinItems(1)},
                   {"threshold", Number(kLength, "Clearance counted as contact below this")
                                     .Default(0.1).Min(0)}})
               .Optional()},
      });
}

}  // namespace

const config::Schema& AnalysisSchema() {
  static const config::Schema schema = BuildAnalysisSchema();
  return schema;
}

const nlohmann::json& AnalysisDefault(std::string_view pointer) {
  const config::Schema* s = config::Find(AnalysisSchema(), pointer);
  if (s == nullptr || !s->has_default())
    throw std::logic_error("analysis schema: " + std::string(pointer) + " has no default");
  return s->default_value();
}

}  // namespace rotorsweep::campaigns
