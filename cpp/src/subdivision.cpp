#include "jndmesh/subdivision.hpp"

#include "jndmesh/normals.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>  // the contour criterion's edge map

#include "jndmesh/analyze.hpp"
#include "jndmesh/csf.hpp"
#include "jndmesh/errors.hpp"
#include "jndmesh/memory.hpp"
#include "jndmesh/parallel.hpp"

namespace jndmesh {

namespace {

using Tri = std::array<std::int32_t, 3>;

std::uint64_t edge_key(std::int32_t a, std::int32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

// What the criteria need of the scene, fixed by the input mesh: its camera and luminance.
struct FixedView {
  Scene scene;
  ViewGeometry view;
  double black = 0.0;
  BartenAtLuminance sensitivity;
  FixedView(const Scene& s, const Mesh& reference) : FixedView(s, reference, scene_luminance(s, reference)) {}
  FixedView(const Scene& s, const Mesh& reference, const Luminance& L)
      : scene(s), view(view_geometry(s, reference)), black(L.relative_black), sensitivity(L.global, s.csf) {
    scene.camera.position = view.camera_position;
  }
};

// Longest edge of the triangle with corners P (columns) in pixels on screen, at its centroid's distance
// from the camera.
double face_pixels(const Eigen::Matrix3d& P, const ViewGeometry& view) {
  double longest = 0.0;
  for (int k = 0; k < 3; ++k) longest = std::max(longest, (P.col(k) - P.col((k + 1) % 3)).norm());
  return longest / view.world_per_pixel((view.camera_position - P.rowwise().mean()).norm());
}

Eigen::Matrix3d corners(const RowMatrixX3d& V, const RowMatrixX3i& F, Eigen::Index f) {
  Eigen::Matrix3d P;
  for (int k = 0; k < 3; ++k) P.col(k) = V.row(F(f, k)).transpose();
  return P;
}

Eigen::VectorXd visibility_scores(const RowMatrixX3d& V, const RowMatrixX3i& F, const RowMatrixX3d& N,
                                  const FixedView& fv) {
  Eigen::VectorXd score(F.rows());
#pragma omp parallel for schedule(static) num_threads(num_threads())
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    score[f] = face_pattern(fv.scene, fv.view, fv.sensitivity, fv.black, corners(N, F, f), corners(V, F, f))
                   .normalized_contrast();
  }
  return score;
}

// Contour criterion: a face with an edge neighbour facing the other way (towards / away from the camera)
// scores its longest edge in pixels over `pixels`; other faces score 0.
Eigen::VectorXd contour_scores(const RowMatrixX3d& V, const RowMatrixX3i& F, const FixedView& fv, double pixels) {
  const auto nf = F.rows();
  std::vector<char> front(static_cast<std::size_t>(nf));
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3d centroid = (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))).transpose() / 3.0;
    front[static_cast<std::size_t>(f)] = face_cross(V, F, f).dot(fv.view.camera_position - centroid) > 0;
  }
  std::unordered_map<std::uint64_t, std::int32_t> first;
  first.reserve(static_cast<std::size_t>(3 * nf));
  std::vector<char> contour(static_cast<std::size_t>(nf), 0);
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const auto [it, inserted] = first.emplace(edge_key(F(f, k), F(f, (k + 1) % 3)), static_cast<std::int32_t>(f));
      if (!inserted && front[static_cast<std::size_t>(it->second)] != front[static_cast<std::size_t>(f)])
        contour[static_cast<std::size_t>(f)] = contour[static_cast<std::size_t>(it->second)] = 1;
    }
  Eigen::VectorXd score = Eigen::VectorXd::Zero(nf);
  for (Eigen::Index f = 0; f < nf; ++f)
    if (contour[static_cast<std::size_t>(f)]) score[f] = face_pixels(corners(V, F, f), fv.view) / pixels;
  return score;
}

// A green (bisected) face pair: the parent triangle, the index k of its split edge (parent[k],
// parent[k + 1]) and that edge's midpoint.
struct Green {
  Tri parent;
  int edge;
  std::int32_t mid;
};

// The refinable mesh: positions, carried normals, faces, and which faces are green children.
struct Work {
  std::vector<Eigen::Vector3d> P, N;
  std::vector<Tri> F;
  std::vector<std::int32_t> green_of;  // per face: index into greens, or -1
  std::vector<Green> greens;
  // Per face, cached: a face's c · csf depends only on its corners' positions and carried normals,
  // which never change, so only the faces a round creates are evaluated (NaN: not yet).
  std::vector<double> visible, pixels;
  double alpha = 0.75;

  RowMatrixX3d vertices() const {
    RowMatrixX3d V(static_cast<Eigen::Index>(P.size()), 3);
    for (std::size_t i = 0; i < P.size(); ++i) V.row(static_cast<Eigen::Index>(i)) = P[i].transpose();
    return V;
  }
  RowMatrixX3d normals() const {
    RowMatrixX3d out(static_cast<Eigen::Index>(N.size()), 3);
    for (std::size_t i = 0; i < N.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = N[i].transpose();
    return out;
  }
  RowMatrixX3i faces() const {
    RowMatrixX3i out(static_cast<Eigen::Index>(F.size()), 3);
    for (std::size_t f = 0; f < F.size(); ++f)
      for (int k = 0; k < 3; ++k) out(static_cast<Eigen::Index>(f), k) = F[f][static_cast<std::size_t>(k)];
    return out;
  }
};

// Edges of a triangle list: an id per (face, corner k) edge (F[k], F[k + 1]) and the (one or two)
// faces of each edge. Built as buckets per lower vertex (CSR): faces made in order keep their vertices
// close, so this walks memory almost in order, unlike a hash table over all edges.
struct EdgeTable {
  std::vector<std::int32_t> of;            // 3 per face: edge id
  std::vector<std::int32_t> face0, face1;  // per edge: its faces (-1: none)
  std::vector<std::int32_t> mid;           // per edge: its midpoint vertex (-1: not split or not created yet)
  std::vector<char> split;
  std::vector<std::int32_t> offset;                          // per vertex: its bucket in `entry`
  std::vector<std::pair<std::int32_t, std::int32_t>> entry;  // (higher vertex, edge id)

  /// The id of edge a-b, or -1.
  std::int32_t find(std::int32_t a, std::int32_t b) const {
    if (a > b) std::swap(a, b);
    if (static_cast<std::size_t>(a) + 1 >= offset.size()) return -1;
    for (std::int32_t i = offset[static_cast<std::size_t>(a)]; i < offset[static_cast<std::size_t>(a) + 1]; ++i)
      if (entry[static_cast<std::size_t>(i)].first == b) return entry[static_cast<std::size_t>(i)].second;
    return -1;
  }

  EdgeTable(const std::vector<Tri>& F, std::size_t n_vertices) {
    offset.assign(n_vertices + 1, 0);
    for (const Tri& t : F)
      for (int k = 0; k < 3; ++k)
        ++offset[static_cast<std::size_t>(
                     std::min(t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)])) +
                 1];
    for (std::size_t v = 0; v < n_vertices; ++v) offset[v + 1] += offset[v];
    std::vector<std::int32_t> fill(offset.begin(), offset.end() - 1);
    entry.assign(3 * F.size(), {-1, -1});
    of.resize(3 * F.size());
    for (std::size_t f = 0; f < F.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        std::int32_t a = F[f][static_cast<std::size_t>(k)], b = F[f][static_cast<std::size_t>((k + 1) % 3)];
        if (a > b) std::swap(a, b);
        const auto lo = static_cast<std::size_t>(offset[static_cast<std::size_t>(a)]);
        auto& next = fill[static_cast<std::size_t>(a)];
        std::int32_t id = -1;
        for (std::size_t i = lo; i < static_cast<std::size_t>(next); ++i)
          if (entry[i].first == b) id = entry[i].second;
        if (id < 0) {
          id = static_cast<std::int32_t>(face0.size());
          face0.push_back(static_cast<std::int32_t>(f));
          face1.push_back(-1);
          entry[static_cast<std::size_t>(next++)] = {b, id};
        } else {
          face1[static_cast<std::size_t>(id)] = static_cast<std::int32_t>(f);
        }
        of[3 * f + static_cast<std::size_t>(k)] = id;
      }
    // Shared edges leave unused entries (-1) at the ends of their buckets.
    mid.assign(face0.size(), -1);
    split.assign(face0.size(), 0);
  }
};

// One round's base mesh: the current faces with green pairs merged back into their parents, each with
// the largest score of its faces, and the selected base faces, most selected first.
struct Round {
  std::vector<Tri> base;
  std::vector<std::int32_t> source;  // the current face a base face is (-1: a merged green parent)
  std::vector<double> score;
  std::vector<std::int32_t> order;
  std::vector<std::pair<std::int32_t, std::int32_t>> green_split;  // (base face, edge corner k) already split
  std::vector<std::int32_t> green_mid;
};

// A merged green parent's split edge a-b has its midpoint m, and its halves a-m, m-b are edges of the
// finer faces on the other side. If this round splits a half, the parent must be refined (red) and its
// child along that half bisected at the half's midpoint: the closure one level down, which keeps the
// mesh conforming without splitting any face twice in a round.

Round merge_greens(const Work& w, const Eigen::VectorXd& score) {
  Round r;
  std::vector<std::int32_t> base_of_green(w.greens.size(), -1);
  for (std::size_t f = 0; f < w.F.size(); ++f) {
    const std::int32_t g = w.green_of[f];
    const double s = score[static_cast<Eigen::Index>(f)];
    if (g < 0) {
      r.base.push_back(w.F[f]);
      r.source.push_back(static_cast<std::int32_t>(f));
      r.score.push_back(s);
      continue;
    }
    std::int32_t& b = base_of_green[static_cast<std::size_t>(g)];
    if (b < 0) {
      b = static_cast<std::int32_t>(r.base.size());
      const Green& gr = w.greens[static_cast<std::size_t>(g)];
      r.base.push_back(gr.parent);
      r.source.push_back(-1);
      r.score.push_back(s);
      r.green_split.emplace_back(b, gr.edge);
      r.green_mid.push_back(gr.mid);
    } else {
      r.score[static_cast<std::size_t>(b)] = std::max(r.score[static_cast<std::size_t>(b)], s);
    }
  }
  for (std::size_t i = 0; i < r.base.size(); ++i)
    if (r.score[i] > 1.0) r.order.push_back(static_cast<std::int32_t>(i));
  return r;
}

// Most selected first; ties by index (deterministic). Only a budget needs the order.
void sort_by_score(Round& r) {
  std::stable_sort(r.order.begin(), r.order.end(), [&](std::int32_t a, std::int32_t b) {
    return r.score[static_cast<std::size_t>(a)] > r.score[static_cast<std::size_t>(b)];
  });
}

// Red-green closure, one selected face at a time: a refined (red) face splits its three edges; a face
// with two split edges turns red too; the face count follows (red 4, one split edge 2, else 1). A
// selected face whose closure would exceed `max_faces` (0: none) is undone and the round stops there.
// Returns whether every selected face was refined.
bool close(const Round& r, EdgeTable& E, std::vector<char>& red, std::size_t max_faces) {
  const std::size_t n = r.base.size();
  std::vector<std::int32_t> half_owner(E.face0.size(), -1);
  for (std::size_t i = 0; i < r.green_split.size(); ++i) {
    const auto [f, k] = r.green_split[i];
    const Tri& t = r.base[static_cast<std::size_t>(f)];
    for (const std::int32_t end : {t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)]}) {
      const std::int32_t h = E.find(end, r.green_mid[i]);
      if (h >= 0) half_owner[static_cast<std::size_t>(h)] = f;
    }
  }
  red.assign(n, 0);
  std::vector<std::uint8_t> nsplit(n, 0);
  std::size_t faces = n;
  std::vector<std::int32_t> stack, log_edges, log_red;
  auto split_edge = [&](std::int32_t e) {
    if (E.split[static_cast<std::size_t>(e)]) return;
    E.split[static_cast<std::size_t>(e)] = 1;
    log_edges.push_back(e);
    for (const std::int32_t f : {E.face0[static_cast<std::size_t>(e)], E.face1[static_cast<std::size_t>(e)]}) {
      if (f < 0) continue;
      const auto uf = static_cast<std::size_t>(f);
      ++nsplit[uf];
      if (red[uf]) continue;
      if (nsplit[uf] == 1)
        faces += 1;  // 1 -> 2 (green)
      else if (nsplit[uf] == 2)
        stack.push_back(f);  // turns red
    }
    // A half of a merged green parent's edge: the parent turns red, its child there is bisected.
    if (const std::int32_t y = half_owner[static_cast<std::size_t>(e)]; y >= 0) {
      faces += 1;
      stack.push_back(y);
    }
  };
  auto make_red = [&](std::int32_t f) {
    const auto uf = static_cast<std::size_t>(f);
    if (red[uf]) return;
    red[uf] = 1;
    log_red.push_back(f);
    faces += 4 - (nsplit[uf] == 1 ? 2 : 1);
    for (int k = 0; k < 3; ++k) split_edge(E.of[3 * uf + static_cast<std::size_t>(k)]);
  };
  auto propagate = [&]() {
    while (!stack.empty()) {
      const std::int32_t f = stack.back();
      stack.pop_back();
      make_red(f);
    }
  };
  // Edges green pairs split before this round stay split (their midpoints exist).
  for (std::size_t i = 0; i < r.green_split.size(); ++i) {
    const auto [f, k] = r.green_split[i];
    const std::int32_t e = E.of[3 * static_cast<std::size_t>(f) + static_cast<std::size_t>(k)];
    E.mid[static_cast<std::size_t>(e)] = r.green_mid[i];
    split_edge(e);
  }
  propagate();
  for (const std::int32_t f : r.order) {
    log_edges.clear();
    log_red.clear();
    const std::size_t before = faces;
    stack.push_back(f);
    propagate();
    if (max_faces > 0 && faces > max_faces) {
      // Undo this face's closure: the budget keeps what was refined so far.
      for (const std::int32_t g : log_red) red[static_cast<std::size_t>(g)] = 0;
      for (const std::int32_t e : log_edges) {
        E.split[static_cast<std::size_t>(e)] = 0;
        for (const std::int32_t g : {E.face0[static_cast<std::size_t>(e)], E.face1[static_cast<std::size_t>(e)]})
          if (g >= 0) --nsplit[static_cast<std::size_t>(g)];
      }
      faces = before;
      return false;
    }
  }
  return true;
}

// The face count the red set and split edges produce (red 4, one split edge 2, else 1).
bool fits(const Round& r, const EdgeTable& E, const std::vector<char>& red, std::size_t max_faces) {
  std::size_t faces = 0;
  for (std::size_t i = 0; i < r.base.size(); ++i) {
    if (red[i]) {
      faces += 4;
      continue;
    }
    int n = 0;
    for (int k = 0; k < 3; ++k) n += E.split[static_cast<std::size_t>(E.of[3 * i + static_cast<std::size_t>(k)])];
    faces += n == 1 ? 2 : 1;
  }
  // A merged green parent turned red bisects its child along each split half: one more face each.
  for (std::size_t i = 0; i < r.green_split.size(); ++i) {
    const auto [f, k] = r.green_split[i];
    if (!red[static_cast<std::size_t>(f)]) continue;
    const Tri& t = r.base[static_cast<std::size_t>(f)];
    for (const std::int32_t end : {t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)]}) {
      const std::int32_t h = E.find(end, r.green_mid[i]);
      if (h >= 0 && E.split[static_cast<std::size_t>(h)]) ++faces;
    }
  }
  return faces <= max_faces;
}

void build(Work& w, const Round& r, EdgeTable& E, const std::vector<char>& red) {
  // The midpoint vertex of split edge e = a-b, created on first use (in face order: deterministic).
  auto edge_midpoint = [&](std::int32_t e, std::int32_t a, std::int32_t b) {
    std::int32_t& m = E.mid[static_cast<std::size_t>(e)];
    if (m < 0) {
      const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
      m = static_cast<std::int32_t>(w.P.size());
      const Eigen::Vector3d p = phong_midpoint(w.P[ua], w.N[ua], w.P[ub], w.N[ub], w.alpha);
      const Eigen::Vector3d n = w.N[ua] + w.N[ub];
      w.P.push_back(p);
      w.N.push_back(n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero());
    }
    return m;
  };
  auto midpoint = [&](std::size_t f, int k) {
    return edge_midpoint(E.of[3 * f + static_cast<std::size_t>(k)], r.base[f][static_cast<std::size_t>(k)],
                         r.base[f][static_cast<std::size_t>((k + 1) % 3)]);
  };
  std::vector<Tri> F;
  std::vector<std::int32_t> green_of;
  std::vector<Green> greens;
  std::vector<double> visible, pixels;
  F.reserve(r.base.size() * 2);
  green_of.reserve(r.base.size() * 2);
  visible.reserve(r.base.size() * 2);
  pixels.reserve(r.base.size() * 2);
  constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
  // A bisection of triangle t at the midpoint m of its edge k (a green pair), orientation kept.
  auto bisect = [&](const Tri& t, int k, std::int32_t m) {
    const std::int32_t a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)],
                       c = t[static_cast<std::size_t>((k + 2) % 3)];
    const auto g = static_cast<std::int32_t>(greens.size());
    greens.push_back({t, k, m});
    F.push_back({a, m, c});
    F.push_back({m, b, c});
    green_of.push_back(g);
    green_of.push_back(g);
    visible.insert(visible.end(), 2, kUnknown);
    pixels.insert(pixels.end(), 2, kUnknown);
  };
  std::vector<std::int32_t> green_edge(r.base.size(), -1);  // merged green parents: their split corner k
  for (const auto& [f, k] : r.green_split) green_edge[static_cast<std::size_t>(f)] = k;
  for (std::size_t i = 0; i < r.base.size(); ++i) {
    const Tri& t = r.base[i];
    if (red[i]) {
      const std::int32_t m0 = midpoint(i, 0), m1 = midpoint(i, 1), m2 = midpoint(i, 2);
      for (const Tri& c : {Tri{t[0], m0, m2}, Tri{m0, t[1], m1}, Tri{m2, m1, t[2]}, Tri{m0, m1, m2}}) {
        // A child along a merged green parent's old split edge whose half this round splits: bisect it
        // there (its other edges are interior to t, not split).
        int hk = -1;
        std::int32_t hm = -1;
        if (green_edge[i] >= 0)
          for (int e = 0; e < 3 && hk < 0; ++e) {
            const std::int32_t h = E.find(c[static_cast<std::size_t>(e)], c[static_cast<std::size_t>((e + 1) % 3)]);
            if (h >= 0 && E.split[static_cast<std::size_t>(h)])
              hk = e, hm = edge_midpoint(h, c[static_cast<std::size_t>(e)], c[static_cast<std::size_t>((e + 1) % 3)]);
          }
        if (hk >= 0) {
          bisect(c, hk, hm);
          continue;
        }
        F.push_back(c);
        green_of.push_back(-1);
        visible.push_back(kUnknown);
        pixels.push_back(kUnknown);
      }
      continue;
    }
    int k = -1;
    for (int e = 0; e < 3; ++e)
      if (E.split[static_cast<std::size_t>(E.of[3 * i + static_cast<std::size_t>(e)])]) k = e;
    if (k < 0) {
      F.push_back(t);
      green_of.push_back(-1);
      const std::int32_t src = r.source[i];
      visible.push_back(src >= 0 ? w.visible[static_cast<std::size_t>(src)] : kUnknown);
      pixels.push_back(src >= 0 ? w.pixels[static_cast<std::size_t>(src)] : kUnknown);
      continue;
    }
    bisect(t, k, midpoint(i, k));
  }
  w.F = std::move(F);
  w.green_of = std::move(green_of);
  w.greens = std::move(greens);
  w.visible = std::move(visible);
  w.pixels = std::move(pixels);
}

// Fills the unknown cached values (new faces) in parallel.
void evaluate_new(Work& w, const FixedView& fv) {
  const auto nf = static_cast<std::int64_t>(w.F.size());
  w.visible.resize(w.F.size(), std::numeric_limits<double>::quiet_NaN());
  w.pixels.resize(w.F.size(), std::numeric_limits<double>::quiet_NaN());
#pragma omp parallel for schedule(static) num_threads(num_threads())
  for (std::int64_t f = 0; f < nf; ++f) {
    const auto uf = static_cast<std::size_t>(f);
    if (!std::isnan(w.visible[uf])) continue;
    const Tri& t = w.F[uf];
    Eigen::Matrix3d N, P;
    for (int k = 0; k < 3; ++k)
      N.col(k) = w.N[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])],
      P.col(k) = w.P[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
    w.visible[uf] = face_pattern(fv.scene, fv.view, fv.sensitivity, fv.black, N, P).normalized_contrast();
    w.pixels[uf] = face_pixels(P, fv.view);
  }
}

}  // namespace

Eigen::Vector3d phong_midpoint(const Eigen::Vector3d& pi, const Eigen::Vector3d& ni, const Eigen::Vector3d& pj,
                               const Eigen::Vector3d& nj, double alpha) {
  const Eigen::Vector3d p = 0.5 * (pi + pj);
  const Eigen::Vector3d proj_i = p - (p - pi).dot(ni) * ni;
  const Eigen::Vector3d proj_j = p - (p - pj).dot(nj) * nj;
  return (1.0 - alpha) * p + alpha * 0.5 * (proj_i + proj_j);
}

Eigen::VectorXd normalized_contrast(const RowMatrixX3d& vertices, const RowMatrixX3i& faces, const Scene& scene,
                                    const Mesh& reference, const RowMatrixX3d* normals) {
  validate(scene);
  if (scene.shading == Shading::Flat) throw InvalidInput("normalized_contrast: flat shading has no per-face contrast");
  if (faces.size() > 0 && (faces.minCoeff() < 0 || faces.maxCoeff() >= vertices.rows()))
    throw IndexOutOfRange("normalized_contrast: a face index is outside the vertex array");
  if (normals && normals->rows() != vertices.rows())
    throw InvalidInput("normalized_contrast: normals must have one row per vertex");
  return visibility_scores(vertices, faces, normals ? *normals : area_weighted_vertex_normals(vertices, faces),
                           FixedView(scene, reference));
}

SubdivisionResult adaptive_subdivide(const Mesh& mesh, const Scene& scene, const SubdivisionOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  validate(scene);
  if (scene.shading == Shading::Flat)
    throw InvalidInput("adaptive_subdivide: the criterion is per face (smooth or cell shading), not flat");
  if (!(options.alpha >= 0.0 && options.alpha <= 1.0))
    throw InvalidInput("adaptive_subdivide: alpha must be in [0, 1]");
  if (options.max_rounds < 0) throw InvalidInput("adaptive_subdivide: max_rounds must be >= 0");
  if (!(options.contour_pixels > 0.0)) throw InvalidInput("adaptive_subdivide: contour_pixels must be positive");
  if (!(options.min_pixels >= 0.0 && std::isfinite(options.min_pixels)))
    throw InvalidInput("adaptive_subdivide: min_pixels must be finite and >= 0");
  const FixedView fv(scene, mesh);

  Work w;
  w.alpha = options.alpha;
  const auto V0 = mesh.vertices();
  const auto N0 = mesh.vertex_normals();
  for (Eigen::Index i = 0; i < V0.rows(); ++i)
    w.P.push_back(V0.row(i).transpose()), w.N.push_back(N0.row(i).transpose());
  for (Eigen::Index f = 0; f < mesh.faces().rows(); ++f)
    w.F.push_back({mesh.faces()(f, 0), mesh.faces()(f, 1), mesh.faces()(f, 2)});
  w.green_of.assign(w.F.size(), -1);

  SubdivisionResult out;
  out.faces_per_round.push_back(w.F.size());
  // The score a round selects by (> 1): c · csf, 0 for faces at most min_pixels across; or the
  // contour criterion's (recomputed: it depends on the neighbours' facing).
  // Whether face f is seen by the camera (camera_facing_faces' test), where unseen faces are ignored.
  const bool seen_only = options.unseen_faces == UnseenFaces::Ignore;
  auto unseen = [&](std::size_t f) {
    const Eigen::Vector3d &a = w.P[static_cast<std::size_t>(w.F[f][0])], &b = w.P[static_cast<std::size_t>(w.F[f][1])],
                          &c = w.P[static_cast<std::size_t>(w.F[f][2])];
    return seen_only && !((b - a).cross(c - a).dot(fv.view.camera_position - (a + b + c) / 3.0) > 0.0);
  };
  auto refinable = [&]() {
    evaluate_new(w, fv);
    if (options.criterion == SubdivisionCriterion::Contour)
      return contour_scores(w.vertices(), w.faces(), fv, options.contour_pixels);
    Eigen::VectorXd sc(static_cast<Eigen::Index>(w.F.size()));
    for (std::size_t f = 0; f < w.F.size(); ++f)
      sc[static_cast<Eigen::Index>(f)] = unseen(f) || w.pixels[f] <= options.min_pixels ? 0.0 : w.visible[f];
    return sc;
  };
  Eigen::VectorXd score = refinable();
  std::vector<char> red;
  for (int round = 0; round < options.max_rounds; ++round) {
    Round r = merge_greens(w, score);
    if (r.order.empty()) break;
    EdgeTable E(r.base, w.P.size());
    // All selected faces at once when that fits the budget (the closure does not depend on the order);
    // otherwise the most selected first, until the budget.
    // (Refining every selected face adds at least 3 faces each: past the budget, go straight to the order.)
    const bool over = options.max_faces > 0 && r.base.size() + 3 * r.order.size() > options.max_faces;
    bool all = !over && close(r, E, red, 0);
    if (options.max_faces > 0 && (over || !fits(r, E, red, options.max_faces))) {
      sort_by_score(r);
      std::fill(E.split.begin(), E.split.end(), 0);
      std::fill(E.mid.begin(), E.mid.end(), -1);
      all = close(r, E, red, options.max_faces);
    }
    if (std::find(red.begin(), red.end(), 1) == red.end()) {
      out.budget_reached = true;
      break;
    }
    // A red face becomes 4, a green one (beside a split edge) 2: at most base + 3 red + 2 split edges.
    const auto n_red = static_cast<std::uint64_t>(std::count(red.begin(), red.end(), 1));
    const auto n_split = static_cast<std::uint64_t>(std::count(E.split.begin(), E.split.end(), 1));
    const std::uint64_t next = r.base.size() + 3 * n_red + 2 * n_split;
    require_memory(memory_cost::subdivision(next), "adaptive_subdivide round " + std::to_string(round + 1) + " (" +
                                                       std::to_string(next) + " faces at most; set max_faces)");
    build(w, r, E, red);
    ++out.rounds;
    out.faces_per_round.push_back(w.F.size());
    score = refinable();
    if (options.progress && !options.progress(out.rounds, w.F.size())) throw Cancelled("adaptive_subdivide cancelled");
    if (!all) {
      out.budget_reached = true;
      break;
    }
  }
  out.selected_faces = static_cast<std::size_t>((score.array() > 1.0).count());
  for (std::size_t f = 0; f < w.F.size(); ++f) out.visible_faces += w.visible[f] > 1.0 && !unseen(f) ? 1 : 0;
  out.vertices = w.vertices();
  out.faces = w.faces();
  out.normals = w.normals();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace jndmesh
