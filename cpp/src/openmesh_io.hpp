// The OpenMesh side of mesh I/O (internal): the lock its global state needs, the capture of its
// diagnostics, the importer that collects a file as a polygon soup, and the OM reader run in a child
// process. io.cpp is the public read/write; io_checks.cpp the checks that run before any of this.
#pragma once

#include <algorithm>
#include <cstdint>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include "jndmesh/mesh.hpp"

namespace jndmesh::io {

// OpenMesh's reader and writer modules are process-wide singletons with per-call state, and its
// diagnostic streams are global: every call into them goes through this lock.
std::mutex& openmesh_io_mutex();

// While alive, redirects OpenMesh's diagnostic streams (omerr, omlog, omout) from the console into a
// string, so that what a reader complains about ends up in the exception message instead of stderr.
class CapturedDiagnostics {
 public:
  CapturedDiagnostics() {
    err_cerr_ = omerr().disconnect(std::cerr);
    log_clog_ = omlog().disconnect(std::clog);
    out_cout_ = omout().disconnect(std::cout);
    omerr().connect(buffer_);
    omlog().connect(sink_);
    omout().connect(sink_);
  }
  ~CapturedDiagnostics() {
    omerr().flush();
    omerr().disconnect(buffer_);
    omlog().disconnect(sink_);
    omout().disconnect(sink_);
    if (err_cerr_) omerr().connect(std::cerr);
    if (log_clog_) omlog().connect(std::clog);
    if (out_cout_) omout().connect(std::cout);
  }
  CapturedDiagnostics(const CapturedDiagnostics&) = delete;
  CapturedDiagnostics& operator=(const CapturedDiagnostics&) = delete;

  /// " (OpenMesh: ...)" with the captured error text, or "" when there was none.
  std::string suffix() {
    omerr().flush();
    std::string text = buffer_.str();
    std::replace(text.begin(), text.end(), '\n', ' ');
    while (!text.empty() && text.back() == ' ') text.pop_back();
    return text.empty() ? "" : " (OpenMesh: " + text + ")";
  }

 private:
  std::ostringstream buffer_;
  std::ostringstream sink_;
  bool err_cerr_ = false, log_clog_ = false, out_cout_ = false;
};

// Collects what a reader finds, verbatim: positions in double precision and polygons as vertex index
// lists (indices unchecked, since Mesh validates them). Every other attribute is ignored.
class SoupImporter : public OpenMesh::IO::BaseImporter {
 public:
  using VH = OpenMesh::VertexHandle;
  using HH = OpenMesh::HalfedgeHandle;
  using FH = OpenMesh::FaceHandle;
  using EH = OpenMesh::EdgeHandle;

  std::vector<double> points;  // x, y, z per vertex
  std::vector<std::vector<int>> polygons;
  unsigned declared_vertices = 0, declared_faces = 0;
  bool has_declared = false;

  VH add_vertex(const OpenMesh::Vec3f& p) override { return push(p[0], p[1], p[2]); }
  VH add_vertex(const OpenMesh::Vec3d& p) override { return push(p[0], p[1], p[2]); }
  VH add_vertex() override { return push(0.0, 0.0, 0.0); }
  FH add_face(const VHandles& idx) override {
    std::vector<int> poly;
    poly.reserve(idx.size());
    for (const auto& vh : idx) poly.push_back(vh.idx());
    polygons.push_back(std::move(poly));
    return FH(static_cast<int>(polygons.size()) - 1);
  }
  void reserve(unsigned nv, unsigned /*ne*/, unsigned nf) override {
    declared_vertices = nv;
    declared_faces = nf;
    has_declared = true;
  }
  size_t n_vertices() const override { return points.size() / 3; }
  size_t n_faces() const override { return polygons.size(); }
  size_t n_edges() const override { return 0; }

  // Topology-level and attribute callbacks: not used by a soup.
  HH add_edge(VH, VH) override { return HH(); }
  FH add_face(HH) override { return FH(); }
  void add_face_texcoords(FH, VH, const std::vector<OpenMesh::Vec2f>&) override {}
  void add_face_texcoords(FH, VH, const std::vector<OpenMesh::Vec3f>&) override {}
  void set_face_texindex(FH, int) override {}
  void set_point(VH vh, const OpenMesh::Vec3f& p) override {
    if (vh.idx() >= 0 && static_cast<size_t>(vh.idx()) < n_vertices())
      for (int k = 0; k < 3; ++k) points[3 * static_cast<size_t>(vh.idx()) + static_cast<size_t>(k)] = p[k];
  }
  void set_halfedge(VH, HH) override {}
  void set_normal(VH, const OpenMesh::Vec3f&) override {}
  void set_normal(VH, const OpenMesh::Vec3d&) override {}
  void set_color(VH, const OpenMesh::Vec3uc&) override {}
  void set_color(VH, const OpenMesh::Vec4uc&) override {}
  void set_color(VH, const OpenMesh::Vec3f&) override {}
  void set_color(VH, const OpenMesh::Vec4f&) override {}
  void set_texcoord(VH, const OpenMesh::Vec2f&) override {}
  void set_status(VH, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_next(HH, HH) override {}
  void set_face(HH, FH) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(HH, const OpenMesh::Vec2f&) override {}
  void set_texcoord(VH, const OpenMesh::Vec3f&) override {}
  void set_texcoord(HH, const OpenMesh::Vec3f&) override {}
  void set_status(HH, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_color(EH, const OpenMesh::Vec3uc&) override {}
  void set_color(EH, const OpenMesh::Vec4uc&) override {}
  void set_color(EH, const OpenMesh::Vec3f&) override {}
  void set_color(EH, const OpenMesh::Vec4f&) override {}
  void set_status(EH, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_normal(FH, const OpenMesh::Vec3f&) override {}
  void set_normal(FH, const OpenMesh::Vec3d&) override {}
  void set_color(FH, const OpenMesh::Vec3uc&) override {}
  void set_color(FH, const OpenMesh::Vec4uc&) override {}
  void set_color(FH, const OpenMesh::Vec3f&) override {}
  void set_color(FH, const OpenMesh::Vec4f&) override {}
  void set_status(FH, const OpenMesh::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}

 private:
  VH push(double x, double y, double z) {
    points.push_back(x);
    points.push_back(y);
    points.push_back(z);
    return VH(static_cast<int>(points.size() / 3) - 1);
  }
};

using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<OpenMeshTraits>;

// OM files store half-edge connectivity, which a soup importer cannot follow: they are read into an
// OpenMesh polygon mesh and converted.
void read_om(const std::string& path, SoupImporter& soup, CapturedDiagnostics& diag);

}  // namespace jndmesh::io
