#include "jndmesh/render.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>

#include "jndmesh/contrast.hpp"
#include "jndmesh/errors.hpp"
#include "jndmesh/memory.hpp"
#include "jndmesh/parallel.hpp"

namespace jndmesh {

namespace {

// The camera frame: position, right, up and forward unit vectors.
struct Frame {
  Eigen::Vector3d eye, right, up, forward;
};

Frame camera_frame(const Scene& scene, const Mesh& mesh) {
  const ViewGeometry view = view_geometry(scene, mesh);
  Frame f;
  f.eye = view.camera_position;
  Eigen::Vector3d d = mesh.bounding_box().center() - f.eye;
  if (!(d.norm() > 0)) d = Eigen::Vector3d(0, 0, -1);
  f.forward = d.normalized();
  const Eigen::Vector3d world_up =
      std::fabs(f.forward.y()) > 0.999 ? Eigen::Vector3d(0, 0, 1) : Eigen::Vector3d(0, 1, 0);
  f.right = f.forward.cross(world_up).normalized();
  f.up = f.right.cross(f.forward);
  return f;
}

}  // namespace

RenderImage render(const Mesh& mesh, const Scene& scene, const RenderOptions& options, const RowMatrixX3d* normals) {
  const auto start = std::chrono::steady_clock::now();
  validate(scene);
  const ViewGeometry view = view_geometry(scene, mesh);
  RenderImage img;
  img.width = options.width > 0 ? options.width : scene.display.width_px;
  img.height = options.height > 0 ? options.height : static_cast<int>(view.viewport_height_px);
  if (img.width > 16384 || img.height > 16384 || img.width < 1 || img.height < 1)
    throw InvalidInput("render: image size must be within 1..16384 pixels per side");
  if (options.tile < 4) throw InvalidInput("render: tile must be at least 4 pixels");
  require_memory(memory_cost::render(static_cast<std::uint64_t>(img.width) * static_cast<std::uint64_t>(img.height)),
                 "render at " + std::to_string(img.width) + "x" + std::to_string(img.height));
  if (normals && static_cast<std::size_t>(normals->rows()) != mesh.n_vertices())
    throw InvalidInput("render: normals must have one row per vertex");
  const RowMatrixX3d N = normals ? *normals : RowMatrixX3d(mesh.vertex_normals());
  const auto V = mesh.vertices();
  const auto& F = mesh.faces();
  const Frame cam = camera_frame(scene, mesh);
  const double W = img.width, H = img.height;
  const double near = 1e-9 * std::max(1.0, mesh.bounding_box().diagonal());
  double tan_half = view.tan_half_fov, cu = 0.0, cv = 0.0;  // cu, cv: the image centre, in x / depth
  if (options.frame) {
    // The image plane cropped to the box of every vertex in front of the camera, 5 % to spare on each
    // side (a zoom and shift of the picture: the camera's position and direction are the scene's).
    const double inf = std::numeric_limits<double>::infinity();
    double u0 = inf, u1 = -inf, v0 = inf, v1 = -inf;
    for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(mesh.n_vertices()); ++i) {
      const Eigen::Vector3d d = V.row(i).transpose() - cam.eye;
      const double z = d.dot(cam.forward);
      if (!(z > near)) continue;
      const double u = d.dot(cam.right) / z, v = d.dot(cam.up) / z;
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
    const double half = std::max(0.5 * (v1 - v0), 0.5 * (u1 - u0) * H / W);
    if (half > 0.0 && std::isfinite(half)) tan_half = half / 0.9, cu = 0.5 * (u0 + u1), cv = 0.5 * (v0 + v1);
  }
  const double scale = 0.5 * H / tan_half;  // pixels per unit of x / depth (square pixels)

  // Project every vertex: screen x, y (pixel units, y down) and depth along the view direction.
  const auto nv = static_cast<Eigen::Index>(mesh.n_vertices());
  std::vector<std::array<double, 3>> sv(static_cast<std::size_t>(nv));
#pragma omp parallel for schedule(static) num_threads(num_threads())
  for (Eigen::Index i = 0; i < nv; ++i) {
    const Eigen::Vector3d d = V.row(i).transpose() - cam.eye;
    const double z = d.dot(cam.forward);
    sv[static_cast<std::size_t>(i)] = {0.5 * W + scale * (d.dot(cam.right) / z - cu),
                                       0.5 * H - scale * (d.dot(cam.up) / z - cv), z};
  }

  // Bin faces into tiles by their screen bounding box (faces behind the camera are skipped).
  const int tile = options.tile;
  const int tx = (img.width + tile - 1) / tile, ty = (img.height + tile - 1) / tile;
  std::vector<std::vector<std::int32_t>> bins(static_cast<std::size_t>(tx * ty));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const auto& a = sv[static_cast<std::size_t>(F(f, 0))];
    const auto& b = sv[static_cast<std::size_t>(F(f, 1))];
    const auto& c = sv[static_cast<std::size_t>(F(f, 2))];
    if (!(a[2] > near && b[2] > near && c[2] > near)) continue;
    const double x0 = std::min({a[0], b[0], c[0]}), x1 = std::max({a[0], b[0], c[0]});
    const double y0 = std::min({a[1], b[1], c[1]}), y1 = std::max({a[1], b[1], c[1]});
    if (!(x1 >= 0 && y1 >= 0 && x0 < W && y0 < H)) continue;
    const int i0 = std::max(0, static_cast<int>(x0) / tile), i1 = std::min(tx - 1, static_cast<int>(x1) / tile);
    const int j0 = std::max(0, static_cast<int>(y0) / tile), j1 = std::min(ty - 1, static_cast<int>(y1) / tile);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) bins[static_cast<std::size_t>(j * tx + i)].push_back(static_cast<std::int32_t>(f));
  }

  const std::size_t npx = static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height);
  img.shading.assign(npx, std::numeric_limits<float>::quiet_NaN());
  img.face.assign(npx, -1);
  img.barycentric.assign(3 * npx, 0.0f);
  std::vector<double> depth(npx, std::numeric_limits<double>::infinity());
  const auto* dl = std::get_if<DirectionalLight>(&scene.light);
  const Eigen::Vector3d light_dir = dl ? dl->direction.normalized() : Eigen::Vector3d::Zero();
  const Eigen::Vector3d light_pos = dl ? Eigen::Vector3d::Zero() : std::get<PointLight>(scene.light).position;

  // Each tile on its own (no shared writes); within a tile, faces in index order and the nearest wins,
  // ties to the lower face index: the image does not depend on the thread count.
#pragma omp parallel for schedule(dynamic, 1) num_threads(num_threads())
  for (int t = 0; t < tx * ty; ++t) {
    const int px0 = (t % tx) * tile, py0 = (t / tx) * tile;
    const int px1 = std::min(img.width, px0 + tile), py1 = std::min(img.height, py0 + tile);
    for (const std::int32_t f : bins[static_cast<std::size_t>(t)]) {
      const auto& a = sv[static_cast<std::size_t>(F(f, 0))];
      const auto& b = sv[static_cast<std::size_t>(F(f, 1))];
      const auto& c = sv[static_cast<std::size_t>(F(f, 2))];
      const double area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
      if (area == 0.0) continue;  // seen edge-on: covers no pixel centre
      const int x0 = std::max(px0, static_cast<int>(std::floor(std::min({a[0], b[0], c[0]}))));
      const int x1 = std::min(px1 - 1, static_cast<int>(std::ceil(std::max({a[0], b[0], c[0]}))));
      const int y0 = std::max(py0, static_cast<int>(std::floor(std::min({a[1], b[1], c[1]}))));
      const int y1 = std::min(py1 - 1, static_cast<int>(std::ceil(std::max({a[1], b[1], c[1]}))));
      Eigen::Matrix3d Nf, Pf;
      for (int k = 0; k < 3; ++k) Nf.col(k) = N.row(F(f, k)).transpose(), Pf.col(k) = V.row(F(f, k)).transpose();
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          const double qx = x + 0.5, qy = y + 0.5;  // pixel centre
          // Screen-space barycentrics (either winding: front and back faces are both drawn).
          double w0 = ((b[0] - qx) * (c[1] - qy) - (b[1] - qy) * (c[0] - qx)) / area;
          double w1 = ((c[0] - qx) * (a[1] - qy) - (c[1] - qy) * (a[0] - qx)) / area;
          double w2 = 1.0 - w0 - w1;
          if (w0 < 0 || w1 < 0 || w2 < 0) continue;
          // Perspective-correct: interpolate 1/z, and the attributes over z.
          const double iz = w0 / a[2] + w1 / b[2] + w2 / c[2];
          const double z = 1.0 / iz;
          const std::size_t p =
              static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) + static_cast<std::size_t>(x);
          if (z > depth[p] || (z == depth[p] && f > img.face[p])) continue;
          w0 *= z / a[2], w1 *= z / b[2], w2 = 1.0 - w0 - w1;
          const Eigen::Vector3d bc(w0, w1, std::max(0.0, w2));
          depth[p] = z;
          img.face[p] = f;
          img.barycentric[3 * p] = static_cast<float>(bc[0]);
          img.barycentric[3 * p + 1] = static_cast<float>(bc[1]);
          img.barycentric[3 * p + 2] = static_cast<float>(bc[2]);
          img.shading[p] = static_cast<float>(dl ? shade(Nf, bc, light_dir) : shade_point(Nf, Pf, bc, light_pos));
        }
    }
  }
  img.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return img;
}

}  // namespace jndmesh
