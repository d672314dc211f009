#include "jndmesh/simplification.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include <OpenMesh/Core/Geometry/QuadricT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModBaseT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include "jndmesh/errors.hpp"
#include "jndmesh/memory.hpp"

namespace jndmesh {

namespace {

using Vec3 = Eigen::Vector3d;
Vec3 eig(const OpenMesh::Vec3d& p) { return Vec3(p[0], p[1], p[2]); }

// Distance from p to triangle abc (closest point by region, Ericson, Real-Time Collision Detection 5.1.5).
double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  const double denom = va + vb + vc;
  if (!(std::fabs(denom) > 0)) {  // degenerate triangle: the nearest of its edges
    auto seg = [&](const Vec3& u, const Vec3& v) {
      const Vec3 d = v - u;
      const double l2 = d.squaredNorm();
      const double t = l2 > 0 ? std::clamp((p - u).dot(d) / l2, 0.0, 1.0) : 0.0;
      return (p - (u + t * d)).norm();
    };
    return std::min({seg(a, b), seg(b, c), seg(c, a)});
  }
  const double v = vb / denom, w = vc / denom;
  return (p - (a + ab * v + ac * w)).norm();
}

// The perceptual module: priority Q(p1) / jnd^2, legal while every tracked original vertex of the
// faces around v0 stays within its JND of the faces around v1 after the collapse.
template <class MeshT>
class ModJndT : public OpenMesh::Decimater::ModBaseT<MeshT> {
 public:
  DECIMATING_MODULE(ModJndT, MeshT, JND);

  // DecimaterT::add constructs modules from the mesh alone; the data comes with set_limits().
  explicit ModJndT(MeshT& m) : Base(m, false) {
    m.add_property(points_);
    m.add_property(quadrics_);
  }
  void set_limits(const RowMatrixX3d* original, const Eigen::VectorXd* limit) { original_ = original, limit_ = limit; }
  ~ModJndT() override {
    Base::mesh().remove_property(points_);
    Base::mesh().remove_property(quadrics_);
  }

  void initialize() override {
    MeshT& m = Base::mesh();
    for (auto v : m.vertices()) m.property(quadrics_, v).clear();
    for (auto f : m.faces()) {
      auto fv = m.fv_iter(f);
      const auto v0 = *fv, v1 = *++fv, v2 = *++fv;
      OpenMesh::Vec3d n = (m.point(v1) - m.point(v0)) % (m.point(v2) - m.point(v0));
      double area = n.norm();
      if (area > 0) n /= area, area *= 0.5;
      OpenMesh::Geometry::Quadricd q(n[0], n[1], n[2], -(m.point(v0) | n));
      q *= area;
      m.property(quadrics_, v0) += q, m.property(quadrics_, v1) += q, m.property(quadrics_, v2) += q;
      m.property(points_, f).clear();
    }
    // Each original vertex starts on its first incident face (at distance 0).
    for (auto v : m.vertices()) {
      auto fh = m.vf_iter(v);
      if (fh.is_valid()) m.property(points_, *fh).push_back(v.idx());
    }
  }

  float collapse_priority(const CollapseInfo& ci) override {
    MeshT& m = Base::mesh();
    const double lim0 = (*limit_)[ci.v0.idx()], lim1 = (*limit_)[ci.v1.idx()];
    if (!(lim0 > 0) || !(lim1 > 0)) return float(Base::ILLEGAL_COLLAPSE);
    // The faces around v1 after the collapse: v0's (but fl, fr) with v0 moved to p1, and v1's own.
    tris_.clear();
    for (auto f : m.vf_range(ci.v0)) {
      if (f == ci.fl || f == ci.fr) continue;
      Vec3 t[3];
      int k = 0;
      for (auto u : m.fv_range(f)) t[k++] = u == ci.v0 ? eig(ci.p1) : eig(m.point(u));
      tris_.push_back({t[0], t[1], t[2]});
    }
    for (auto f : m.vf_range(ci.v1)) {
      if (f == ci.fl || f == ci.fr) continue;
      Vec3 t[3];
      int k = 0;
      for (auto u : m.fv_range(f)) t[k++] = eig(m.point(u));
      tris_.push_back({t[0], t[1], t[2]});
    }
    if (tris_.empty()) return float(Base::ILLEGAL_COLLAPSE);
    for (auto f : m.vf_range(ci.v0))
      for (const int i : m.property(points_, f))
        if (nearest(original_->row(i).transpose()).second > (*limit_)[i]) return float(Base::ILLEGAL_COLLAPSE);
    OpenMesh::Geometry::Quadricd q = m.property(quadrics_, ci.v0);
    q += m.property(quadrics_, ci.v1);
    const double lim = std::min(lim0, lim1);
    return float(std::max(0.0, q(ci.p1)) / (lim * lim));
  }

  void preprocess_collapse(const CollapseInfo& ci) override {
    MeshT& m = Base::mesh();
    moving_.clear();
    for (auto f : m.vf_range(ci.v0)) {
      auto& pts = m.property(points_, f);
      moving_.insert(moving_.end(), pts.begin(), pts.end());
      pts.clear();
    }
    m.property(quadrics_, ci.v1) += m.property(quadrics_, ci.v0);
  }

  void postprocess_collapse(const CollapseInfo& ci) override {
    MeshT& m = Base::mesh();
    faces_.clear();
    tris_.clear();
    for (auto f : m.vf_range(ci.v1)) {
      Vec3 t[3];
      int k = 0;
      for (auto u : m.fv_range(f)) t[k++] = eig(m.point(u));
      tris_.push_back({t[0], t[1], t[2]});
      faces_.push_back(f);
    }
    for (const int i : moving_) {
      const int k = nearest(original_->row(i).transpose()).first;
      m.property(points_, faces_[static_cast<std::size_t>(k)]).push_back(i);
    }
  }

 private:
  struct Triangle {
    Vec3 a, b, c;
  };
  std::pair<int, double> nearest(const Vec3& p) const {
    int best = 0;
    double d = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < tris_.size(); ++k) {
      const double e = point_triangle_distance(p, tris_[k].a, tris_[k].b, tris_[k].c);
      if (e < d) d = e, best = static_cast<int>(k);
    }
    return {best, d};
  }

  const RowMatrixX3d* original_ = nullptr;
  const Eigen::VectorXd* limit_ = nullptr;
  OpenMesh::FPropHandleT<std::vector<int>> points_;
  OpenMesh::VPropHandleT<OpenMesh::Geometry::Quadricd> quadrics_;
  std::vector<Triangle> tris_;
  std::vector<typename MeshT::FaceHandle> faces_;
  std::vector<int> moving_;
};

TriMesh working_copy(const Mesh& mesh) {
  TriMesh m = mesh.openmesh();
  m.request_vertex_status();
  m.request_edge_status();
  m.request_face_status();
  m.request_face_normals();
  m.update_face_normals();
  return m;
}

SimplifyResult export_mesh(TriMesh& m, std::size_t collapses, std::chrono::steady_clock::time_point start) {
  m.garbage_collection();
  SimplifyResult out;
  out.vertices.resize(static_cast<Eigen::Index>(m.n_vertices()), 3);
  for (auto v : m.vertices())
    for (int k = 0; k < 3; ++k) out.vertices(v.idx(), k) = m.point(v)[k];
  out.faces.resize(static_cast<Eigen::Index>(m.n_faces()), 3);
  for (auto f : m.faces()) {
    int k = 0;
    for (auto u : m.fv_range(f)) out.faces(f.idx(), k++) = u.idx();
  }
  out.collapses = collapses;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace

SimplifyResult simplify(const Mesh& mesh, const Eigen::VectorXd& jnd, const SimplifyOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (static_cast<std::size_t>(jnd.size()) != mesh.n_vertices())
    throw InvalidInput("simplify: need one JND per vertex (" + std::to_string(mesh.n_vertices()) + "), got " +
                       std::to_string(jnd.size()));
  if (!(options.margin > 0 && std::isfinite(options.margin))) throw InvalidInput("simplify: margin must be positive");
  if (!(options.max_normal_deviation_deg > 0 && options.max_normal_deviation_deg <= 180))
    throw InvalidInput("simplify: max_normal_deviation_deg must be in (0, 180]");
  // The Decimater's working copy with its status, quadric and tracking properties.
  require_memory(2 * memory_cost::mesh(mesh.n_vertices(), mesh.n_faces()),
                 "simplify on " + std::to_string(mesh.n_faces()) + " faces");
  TriMesh m = working_copy(mesh);
  const RowMatrixX3d original = mesh.vertices();  // the tracked points
  Eigen::VectorXd limit(jnd.size());
  for (Eigen::Index i = 0; i < jnd.size(); ++i)
    limit[i] = std::isfinite(jnd[i]) && jnd[i] > 0 ? options.margin * jnd[i] : 0.0;
  using Decimater = OpenMesh::Decimater::DecimaterT<TriMesh>;
  std::size_t collapses = 0;
  {
    Decimater dec(m);
    ModJndT<TriMesh>::Handle hj;
    OpenMesh::Decimater::ModNormalFlippingT<TriMesh>::Handle hn;
    dec.add(hj);
    dec.add(hn);
    dec.module(hj).set_limits(&original, &limit);
    dec.module(hn).set_max_normal_deviation(options.max_normal_deviation_deg);
    if (!dec.initialize()) throw Error("simplify: OpenMesh's decimater did not initialize");
    collapses = options.target_faces > 0 ? dec.decimate_to_faces(0, options.target_faces) : dec.decimate();
  }
  return export_mesh(m, collapses, start);
}

SimplifyResult quadric_decimate(const Mesh& mesh, std::size_t target_faces, double max_normal_deviation_deg) {
  const auto start = std::chrono::steady_clock::now();
  if (!(max_normal_deviation_deg > 0 && max_normal_deviation_deg <= 180))
    throw InvalidInput("quadric_decimate: max_normal_deviation_deg must be in (0, 180]");
  TriMesh m = working_copy(mesh);
  std::size_t collapses = 0;
  {
    OpenMesh::Decimater::DecimaterT<TriMesh> dec(m);
    OpenMesh::Decimater::ModQuadricT<TriMesh>::Handle hq;
    OpenMesh::Decimater::ModNormalFlippingT<TriMesh>::Handle hn;
    dec.add(hq);
    dec.add(hn);
    dec.module(hn).set_max_normal_deviation(max_normal_deviation_deg);
    if (!dec.initialize()) throw Error("quadric_decimate: OpenMesh's decimater did not initialize");
    collapses = dec.decimate_to_faces(0, target_faces);
  }
  return export_mesh(m, collapses, start);
}

}  // namespace jndmesh
