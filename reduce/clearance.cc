#include "reduce/clearance.h"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "campaigns/layout/analysis_schema.h"
#include "core/config/units.h"
#include "core/math/rotation.h"

namespace rotorsweep::reduce {
namespace {

using Json = nlohmann::json;
using GeometryPtr = std::shared_ptr<fcl::CollisionGeometryd>;

struct FclCache {
  std::vector<GeometryPtr> envelope, obstacles;
};

Eigen::Vector3d ReadVec3(const Json& j, const std::string& context) {
  if (!j.is_array() || j.size() != 3)
    throw std::invalid_argument(context + ": expected an array of 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = config::ToSi(j[i], config::kLength, context);
  if (!v.allFinite()) throw std::invalid_argument(context + ": not finite");
  return v;
}

Eigen::Vector3d ReadAngles(const Json& j, const std::string& context) {
  if (!j.is_array() || j.size() != 3)
    throw std::invalid_argument(context + ": expected [roll, pitch, yaw]");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = config::ToSi(j[i], config::kDimensionless, context);
  return v;
}

double ReadPositive(const Json& j, const char* key, const std::string& context) {
  if (!j.contains(key)) throw std::invalid_argument(context + "." + key + ": missing");
  const double v = config::ToSi(j[key], config::kLength, context + "." + key);
  if (!(v > 0.0) || !std::isfinite(v))
    throw std::invalid_argument(context + "." + key + " = " + std::to_string(v) +
                                ": must be a positive length");
  return v;
}

// Rotation taking +z to the unit vector a.
Eigen::Matrix3d RotationZTo(const Eigen::Vector3d& a) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), a).toRotationMatrix();
}

GeometryPtr MakeGeometry(const Primitive& p) {
  switch (p.type) {
    case PrimitiveType::kCapsule: {
      const double len = (p.p1 - p.p0).norm();
      if (len == 0.0) return std::make_shared<fcl::Sphered>(p.radius);
      return std::make_shared<fcl::Capsuled>(p.radius, len);
    }
    case PrimitiveType::kBox:
      return std::make_shared<fcl::Boxd>(2.0 * p.half_extents);
    case PrimitiveType::kCylinder:
      return std::make_shared<fcl::Cylinderd>(p.radius, 2.0 * p.half_length);
    case PrimitiveType::kMesh: {
      auto m = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      std::vector<fcl::Vector3d> v(p.vertices.begin(), p.vertices.end());
      std::vector<fcl::Triangle> t;
      t.reserve(p.triangles.size());
      for (const auto& tri : p.triangles) t.emplace_back(tri[0], tri[1], tri[2]);
      m->beginModel();
      m->addSubModel(v, t);
      m->endModel();
      return m;
    }
  }
  return nullptr;
}

fcl::Transform3d PoseOf(const Primitive& p) {
  fcl::Transform3d X = fcl::Transform3d::Identity();
  switch (p.type) {
    case PrimitiveType::kCapsule: {
      const Eigen::Vector3d d = p.p1 - p.p0;
      X.translation() = 0.5 * (p.p0 + p.p1);
      if (d.norm() > 0.0) X.linear() = RotationZTo(d.normalized());
      break;
    }
    case PrimitiveType::kCylinder:
      X.translation() = p.center;
      X.linear() = RotationZTo(p.axis);
      break;
    case PrimitiveType::kBox:
    case PrimitiveType::kMesh:
      X.translation() = p.center;
      X.linear() = p.R;
      break;
  }
  return X;
}

PairDistance FclDistance(const Primitive& a, const Primitive& b, const fcl::CollisionGeometryd* ga,
                         const fcl::CollisionGeometryd* gb) {
  GeometryPtr own_a, own_b;
  if (!ga) ga = (own_a = MakeGeometry(a)).get();
  if (!gb) gb = (own_b = MakeGeometry(b)).get();
  fcl::DistanceRequestd request;
  request.enable_nearest_points = true;
  request.gjk_solver_type = fcl::GST_INDEP;
  request.distance_tolerance = 1e-9;
  fcl::DistanceResultd result;
  fcl::distance(ga, PoseOf(a), gb, PoseOf(b), request, result);
  PairDistance d;
  d.exact = false;
  d.distance = std::max(result.min_distance, 0.0);
  d.witness_a = result.nearest_points[0];
  d.witness_b = result.nearest_points[1];
  return d;
}

PairDistance CapsuleCapsule(const Primitive& a, const Primitive& b) {
  Eigen::Vector3d c1, c2;
  const double d = std::sqrt(ClosestPtSegmentSegment(a.p0, a.p1, b.p0, b.p1, c1, c2));
  PairDistance r;
  r.distance = std::max(0.0, d - a.radius - b.radius);
  const Eigen::Vector3d u = d > 0 ? Eigen::Vector3d((c2 - c1) / d) : Eigen::Vector3d::Zero();
  r.witness_a = c1 + a.radius * u;
  r.witness_b = c2 - b.radius * u;
  return r;
}

PairDistance CapsuleBox(const Primitive& cap, const Primitive& box) {
  Eigen::Vector3d on_seg, on_box;
  const double d = SegmentBoxDistance(cap.p0, cap.p1, box, on_seg, on_box);
  PairDistance r;
  r.distance = std::max(0.0, d - cap.radius);
  const Eigen::Vector3d u = d > 0 ? Eigen::Vector3d((on_box - on_seg) / d) : Eigen::Vector3d::Zero();
  r.witness_a = on_seg + cap.radius * u;
  r.witness_b = on_box;
  return r;
}

PairDistance DistanceImpl(const Primitive& a, const Primitive& b, const fcl::CollisionGeometryd* ga,
                          const fcl::CollisionGeometryd* gb) {
  using T = PrimitiveType;
  if (a.type == T::kCapsule && b.type == T::kCapsule) return CapsuleCapsule(a, b);
  if (a.type == T::kCapsule && b.type == T::kBox) return CapsuleBox(a, b);
  if (a.type == T::kBox && b.type == T::kCapsule) {
    PairDistance r = CapsuleBox(b, a);
    std::swap(r.witness_a, r.witness_b);
    return r;
  }
  return FclDistance(a, b, ga, gb);
}

}  // namespace

double ClosestPtSegmentSegment(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                               const Eigen::Vector3d& p2, const Eigen::Vector3d& q2,
                               Eigen::Vector3d& c1, Eigen::Vector3d& c2) {
  constexpr double kEps = 1e-300;
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a <= kEps && e <= kEps) {
    c1 = p1;
    c2 = p2;
    return (c1 - c2).squaredNorm();
  }
  if (a <= kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  c1 = p1 + d1 * s;
  c2 = p2 + d2 * t;
  return (c1 - c2).squaredNorm();
}

Eigen::Vector3d ClosestPtPointBox(const Eigen::Vector3d& p, const Primitive& box) {
  const Eigen::Vector3d local = box.R.transpose() * (p - box.center);
  const Eigen::Vector3d clamped = local.cwiseMax(-box.half_extents).cwiseMin(box.half_extents);
  return box.center + box.R * clamped;
}

double SegmentBoxDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Primitive& box,
                          Eigen::Vector3d& on_segment, Eigen::Vector3d& on_box) {
  const Eigen::Vector3d o = box.R.transpose() * (p - box.center), d = box.R.transpose() * (q - p);
  const Eigen::Vector3d& h = box.half_extents;
  // Parameters where the segment crosses a slab plane: the clamp pattern changes only there.
  std::array<double, 8> ts{};
  int nt = 0;
  ts[nt++] = 0.0;
  ts[nt++] = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) continue;
    for (double s : {-1.0, 1.0}) {
      const double t = (s * h[i] - o[i]) / d[i];
      if (t > 0.0 && t < 1.0) ts[nt++] = t;
    }
  }
  for (int a = 1; a < nt; ++a)  // insertion sort of at most 8 values
    for (int b = a; b > 0 && ts[b - 1] > ts[b]; --b) std::swap(ts[b - 1], ts[b]);
  double best_t = 0.0, best_d2 = INFINITY;
  auto dist2_at = [&](double t) {
    const Eigen::Vector3d x = o + t * d;
    return (x - x.cwiseMax(-h).cwiseMin(h)).squaredNorm();
  };
  for (int k = 0; k + 1 < nt; ++k) {
    const double ta = ts[k], tb = ts[k + 1];
    const Eigen::Vector3d xm = o + 0.5 * (ta + tb) * d;
    // On this piece dist^2 = sum over clamped axes of (o_i + t d_i - s_i h_i)^2.
    double A = 0, B = 0;
    for (int i = 0; i < 3; ++i) {
      double s = 0;
      if (xm[i] > h[i]) s = 1;
      else if (xm[i] < -h[i]) s = -1;
      else continue;
      A += d[i] * d[i];
      B += 2.0 * d[i] * (o[i] - s * h[i]);
    }
    double t = ta;
    if (A > 0) t = std::clamp(-B / (2.0 * A), ta, tb);
    for (double cand : {t, ta, tb}) {
      const double d2 = dist2_at(cand);
      if (d2 < best_d2) {
        best_d2 = d2;
        best_t = cand;
      }
    }
  }
  on_segment = p + best_t * (q - p);
  on_box = ClosestPtPointBox(on_segment, box);
  return std::sqrt(best_d2);
}

Primitive ParsePrimitive(const Json& j, bool allow_mesh, const std::string& context,
                         const std::filesystem::path& base_dir) {
  if (!j.is_object() || !j.contains("type") || !j["type"].is_string())
    throw std::invalid_argument(context + ": expected an object with a \"type\"");
  const std::string type = j["type"].get<std::string>();
  Primitive p;
  p.name = context + " " + type;
  if (type == "capsule" || type == "sphere") {
    p.type = PrimitiveType::kCapsule;
    if (type == "sphere") {
      p.p0 = p.p1 = ReadVec3(j.value("center", Json::array({0, 0, 0})), context + ".center");
    } else {
      if (!j.contains("p0") || !j.contains("p1"))
        throw std::invalid_argument(context + ": a capsule needs p0 and p1");
      p.p0 = ReadVec3(j["p0"], context + ".p0");
      p.p1 = ReadVec3(j["p1"], context + ".p1");
    }
    p.radius = ReadPositive(j, "radius", context);
  } else if (type == "box") {
    p.type = PrimitiveType::kBox;
    p.center = ReadVec3(j.value("center", Json::array({0, 0, 0})), context + ".center");
    if (!j.contains("half_extents")) throw std::invalid_argument(context + ".half_extents: missing");
    p.half_extents = ReadVec3(j["half_extents"], context + ".half_extents");
    for (int i = 0; i < 3; ++i)
      if (!(p.half_extents[i] > 0))
        throw std::invalid_argument(context + ".half_extents[" + std::to_string(i) +
                                    "] = " + std::to_string(p.half_extents[i]) + ": must be > 0");
    if (j.contains("rpy")) p.R = math::RotationFromRpy(ReadAngles(j["rpy"], context + ".rpy"));
  } else if (type == "cylinder") {
    p.type = PrimitiveType::kCylinder;
    p.center = ReadVec3(j.value("center", Json::array({0, 0, 0})), context + ".center");
    if (!j.contains("axis")) throw std::invalid_argument(context + ".axis: missing");
    Eigen::Vector3d a;
    for (int i = 0; i < 3; ++i) a[i] = j["axis"].at(i).get<double>();
    if (!(a.norm() > 0)) throw std::invalid_argument(context + ".axis: must be a non-zero vector");
    p.axis = a.normalized();
    p.radius = ReadPositive(j, "radius", context);
    p.half_length = ReadPositive(j, "half_length", context);
  } else if (type == "mesh") {
    if (!allow_mesh)
      throw std::invalid_argument(context + ": meshes are allowed for obstacles only");
    p.type = PrimitiveType::kMesh;
    p.center = ReadVec3(j.value("center", Json::array({0, 0, 0})), context + ".center");
    if (j.contains("rpy")) p.R = math::RotationFromRpy(ReadAngles(j["rpy"], context + ".rpy"));
    if (j.contains("file")) {
      std::filesystem::path f = j["file"].get<std::string>();
      // Relative to the campaign directory, else to the working directory.
      if (f.is_relative() && std::filesystem::exists(base_dir / f)) f = base_dir / f;
      ReadObjMesh(f, p);
    } else {
      if (!j.contains("vertices") || !j.contains("triangles"))
        throw std::invalid_argument(context + ": a mesh needs \"file\" or \"vertices\" and \"triangles\"");
      for (const auto& v : j["vertices"]) p.vertices.push_back(ReadVec3(v, context + ".vertices"));
      for (const auto& t : j["triangles"])
        p.triangles.emplace_back(t.at(0).get<int>(), t.at(1).get<int>(), t.at(2).get<int>());
    }
    if (p.vertices.empty() || p.triangles.empty())
      throw std::invalid_argument(context + ": mesh has no vertices or no triangles");
    for (const auto& t : p.triangles)
      for (int i = 0; i < 3; ++i)
        if (t[i] < 0 || t[i] >= static_cast<int>(p.vertices.size()))
          throw std::invalid_argument(context + ": triangle index " + std::to_string(t[i]) +
                                      " out of range (" + std::to_string(p.vertices.size()) + " vertices)");
  } else {
    throw std::invalid_argument(context + ".type = \"" + type +
                                "\": expected capsule, sphere, box, cylinder" + (allow_mesh ? " or mesh" : ""));
  }
  return p;
}

void ReadObjMesh(const std::filesystem::path& file, Primitive& mesh) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument("mesh file " + file.string() + ": cannot be opened");
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      Eigen::Vector3d v;
      ls >> v.x() >> v.y() >> v.z();
      mesh.vertices.push_back(v);
    } else if (tag == "f") {
      std::vector<int> idx;
      std::string tok;
      while (ls >> tok) idx.push_back(std::stoi(tok.substr(0, tok.find('/'))) - 1);
      for (std::size_t k = 2; k < idx.size(); ++k) mesh.triangles.emplace_back(idx[0], idx[k - 1], idx[k]);
    }
  }
}

Primitive Transformed(const Primitive& part, const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& p_WB) {
  Primitive out;
  out.type = part.type;
  out.radius = part.radius;
  out.half_extents = part.half_extents;
  out.half_length = part.half_length;
  out.p0 = p_WB + R_WB * part.p0;
  out.p1 = p_WB + R_WB * part.p1;
  out.center = p_WB + R_WB * part.center;
  out.R = R_WB * part.R;
  out.axis = R_WB * part.axis;
  if (part.type == PrimitiveType::kMesh) {
    out.vertices = part.vertices;
    out.triangles = part.triangles;
  }
  return out;
}

PairDistance Distance(const Primitive& a, const Primitive& b) { return DistanceImpl(a, b, nullptr, nullptr); }

ClearanceModel ClearanceModel::FromJson(const Json& c, const std::filesystem::path& base_dir) {
  ClearanceModel m;
  if (!c.is_object()) throw std::invalid_argument("analysis.clearance: expected an object");
  if (!c.contains("envelope") || !c["envelope"].is_array() || c["envelope"].empty())
    throw std::invalid_argument("analysis.clearance.envelope: expected a non-empty array of primitives");
  if (!c.contains("obstacles") || !c["obstacles"].is_array() || c["obstacles"].empty())
    throw std::invalid_argument("analysis.clearance.obstacles: expected a non-empty array");
  for (std::size_t i = 0; i < c["envelope"].size(); ++i)
    m.envelope_B.push_back(ParsePrimitive(c["envelope"][i], false,
                                          "analysis.clearance.envelope[" + std::to_string(i) + "]", base_dir));
  for (std::size_t i = 0; i < c["obstacles"].size(); ++i)
    m.obstacles_W.push_back(ParsePrimitive(c["obstacles"][i], true,
                                           "analysis.clearance.obstacles[" + std::to_string(i) + "]", base_dir));
  m.threshold = config::ToSi(c.contains("threshold") ? c["threshold"] : campaigns::AnalysisDefault("/clearance/threshold"),
                             config::kLength, "analysis.clearance.threshold");
  if (!(m.threshold >= 0)) throw std::invalid_argument("analysis.clearance.threshold: must be >= 0");
  if (c.contains("max_refine_depth")) m.max_refine_depth = c["max_refine_depth"].get<int>();
  m.Finalize();
  return m;
}

void ClearanceModel::Finalize() {
  r_max = 0;
  for (const auto& p : envelope_B) {
    double r = 0;
    switch (p.type) {
      case PrimitiveType::kCapsule: r = std::max(p.p0.norm(), p.p1.norm()) + p.radius; break;
      case PrimitiveType::kBox: r = p.center.norm() + p.half_extents.norm(); break;
      case PrimitiveType::kCylinder: r = p.center.norm() + std::hypot(p.radius, p.half_length); break;
      case PrimitiveType::kMesh:
        for (const auto& v : p.vertices) r = std::max(r, (p.center + p.R * v).norm());
        break;
    }
    r_max = std::max(r_max, r);
  }
  auto cache = std::make_shared<FclCache>();
  for (const auto& p : envelope_B) cache->envelope.push_back(MakeGeometry(p));
  for (const auto& p : obstacles_W) cache->obstacles.push_back(MakeGeometry(p));
  fcl_cache = cache;
}

namespace {

struct Pose {
  double t;
  Eigen::Vector3d p;
  Eigen::Quaterniond q;
};

struct Sweeper {
  const ClearanceModel& m;
  const FclCache* cache;
  ClearanceResult res;

  double Evaluate(const Pose& x) {
    ++res.evaluations;
    const Eigen::Matrix3d R = x.q.toRotationMatrix();
    double best = INFINITY;
    for (std::size_t i = 0; i < m.envelope_B.size(); ++i) {
      const Primitive part = Transformed(m.envelope_B[i], R, x.p);
      for (std::size_t j = 0; j < m.obstacles_W.size(); ++j) {
        const PairDistance d = DistanceImpl(part, m.obstacles_W[j], cache ? cache->envelope[i].get() : nullptr,
                                            cache ? cache->obstacles[j].get() : nullptr);
        best = std::min(best, d.distance);
        if (d.distance < res.min_distance) {
          res.min_distance = d.distance;
          res.time = x.t;
          res.envelope_part = static_cast<int>(i);
          res.obstacle = static_cast<int>(j);
          res.witness_envelope_W = d.witness_a;
          res.witness_obstacle_W = d.witness_b;
        }
      }
    }
    return best;
  }

  void Refine(const Pose& a, const Pose& b, double da, double db, double V, int depth) {
    const double dt = b.t - a.t;
    const double bound = 0.5 * (da + db - V * dt);
    if (depth <= 0 || !(bound < m.threshold) || !(bound < res.min_distance)) return;
    ++res.refined_intervals;
    const Pose mid{0.5 * (a.t + b.t), 0.5 * (a.p + b.p), a.q.slerp(0.5, b.q)};
    const double dm = Evaluate(mid);
    Refine(a, mid, da, dm, V, depth - 1);
    Refine(mid, b, dm, db, V, depth - 1);
  }
};

}  // namespace

ClearanceResult SweepClearance(const ClearanceModel& model, const double* time, const double* p_WB,
                               const double* rpy, std::size_t n) {
  Sweeper s{model, static_cast<const FclCache*>(model.fcl_cache.get()), {}};
  if (n == 0 || model.envelope_B.empty() || model.obstacles_W.empty()) return s.res;
  auto pose = [&](std::size_t k) {
    const Eigen::Matrix3d R = math::RotationFromRpy(Eigen::Vector3d(rpy[3 * k], rpy[3 * k + 1], rpy[3 * k + 2]));
    return Pose{time[k], Eigen::Vector3d(p_WB[3 * k], p_WB[3 * k + 1], p_WB[3 * k + 2]), Eigen::Quaterniond(R)};
  };
  Pose prev = pose(0);
  double d_prev = s.Evaluate(prev);
  for (std::size_t k = 1; k < n; ++k) {
    Pose cur = pose(k);
    if (cur.q.dot(prev.q) < 0) cur.q.coeffs() = -cur.q.coeffs();
    const double d_cur = s.Evaluate(cur);
    const double dt = cur.t - prev.t;
    if (dt > 0) {
      const double angle = prev.q.angularDistance(cur.q);
      const double V = ((cur.p - prev.p).norm() + angle * model.r_max) / dt;
      s.Refine(prev, cur, d_prev, d_cur, V, model.max_refine_depth);
    }
    prev = cur;
    d_prev = d_cur;
  }
  s.res.contact = s.res.min_distance <= 0.0;
  return s.res;
}

}  // namespace rotorsweep::reduce
