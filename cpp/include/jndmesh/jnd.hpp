// The JND profile (paper §5.1, MODEL_NOTES §7): for every vertex, the smallest displacement along a
// direction that a human observer detects with probability tau.
//
// Moving vertex v changes the normals of its incident faces, hence the vertex normals of v and of its
// one-ring, hence the smooth-shaded contrast of its two-ring faces. Each affected face keeps its
// initial contrast c0, regularity r0 and the global luminance; its frequency is taken both before
// (f0) and after (f(d)) the move, and the larger detection probability counts:
//   p_f(d) = max(p(|c_f(d) - c0|; T(c0, f0, l, r0)), p(|c_f(d) - c0|; T(c0, f(d), l, r0))),
// with only the defined one when a frequency is undefined (zero contrast), and 0 when neither is.
// The vertex's probability is the maximum over its affected faces; the threshold is found by the
// search of MODEL_NOTES §7 (a doubling scan from 1e-6 D, then bisection to 1e-4 relative).
//
// Two searches give the same thresholds (to rounding, see JndSearch): the reference, where every
// search step recomputes the affected normals and contrasts from scratch, and the fast default.
// Both handle the scene's own light (directional or point), or the minimum over a set of
// directional lights around each vertex (light-independent thresholds: each light has its own
// initial contrast, frequency and regularity, computed locally), with smooth or cell shading. Flat
// shading runs the predecessor's per-edge model (MODEL_NOTES §8) through the same search: the pairs
// affected by v are the edges of its incident faces; `deciding_face` is then one face of the
// deciding edge.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <variant>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "jndmesh/analyze.hpp"
#include "jndmesh/errors.hpp"
#include "jndmesh/light_set.hpp"
#include "jndmesh/mesh.hpp"
#include "jndmesh/scene.hpp"
#include "jndmesh/seen_faces.hpp"

namespace jndmesh {

/// Faces fully unlit before the move (Ymax = 0): counted as any other face (the paper's model), or
/// ignored (they contribute p = 0). MODEL_NOTES §7.
enum class DarkFaces { Count, Ignore };

/// How the threshold is searched (MODEL_NOTES §7). Reference: every light, scan point and bisection
/// step recomputes the affected contrasts from scratch, to a bracket of `bisection_tolerance`. Fast
/// (the default): the same first crossing of the same scan grid, found by evaluating only the lights
/// and faces that the move can provably bring to tau (bounds on the normal change and on the
/// threshold), and bisected only by the lights that can be the minimum, through the reference's
/// midpoints to the same `bisection_tolerance`: the same thresholds, to rounding.
enum class JndSearch { Fast, Reference };

/// Every setting of the JND profile, with its default: what a caller chooses once and hands over whole
/// (the Python layer's JndSettings reads these defaults, and every application passes one through).
struct JndSettings {
  LightSet lights;  ///< default: the scene's light
  JndSearch search = JndSearch::Fast;
  double tau = 0.95;  ///< detection probability the threshold reaches
  DarkFaces dark_faces = DarkFaces::Count;
  UnseenFaces unseen_faces = UnseenFaces::Count;
  double scan_start = 1e-6;           ///< first scanned displacement, relative to the diagonal D
  double scan_end = 0.1;              ///< largest displacement, relative to D (saturation)
  double bisection_tolerance = 1e-4;  ///< bracket width relative to its upper end, in [1e-12, 1)
};

/// InvalidInput naming the first setting out of its range (tau in (0, 1), the scan grid, the light set);
/// the one check of them, whatever the caller's language.
void validate(const JndSettings& settings);

/// A JND call's settings and what belongs to the call alone: which vertices, and the progress callback.
struct JndOptions : JndSettings {
  /// Only these vertices (unset: every vertex, in order); the result then holds one entry per listed
  /// vertex, in this order (`directions` keeps one row per mesh vertex). Each vertex's threshold is
  /// the one the whole profile gives it: vertices are searched independently. Any integers: jnd checks
  /// that each is a vertex index (InvalidInput naming the first that is not).
  std::optional<std::vector<std::int64_t>> vertices;
  /// Called at most every 20 ms, and once at the end, with (vertices done, total); returning false
  /// cancels the computation, which then throws Cancelled. Called from one thread at a time.
  std::function<bool(std::size_t, std::size_t)> progress;
};

struct JndResult {
  Eigen::VectorXd threshold;                                 ///< per vertex, scene units
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1> saturated;  ///< the scan never reached tau: threshold = 0.1 D
  Eigen::VectorXi deciding_face;  ///< the face whose probability crossed tau (-1 when saturated)
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1> decided_by_dark_face;  ///< that face had Ymax = 0 before the move
  Eigen::VectorXi
      light_index;  ///< the light of the set that gave the minimum (0 for the scene's light; -1 if saturated;
                    ///< n + k: the k-th refinement light of a grazing band)
  double tau = 0.95;
  JndSearch search = JndSearch::Fast;  ///< the search that produced it
  std::uint64_t evaluations = 0;       ///< probability evaluations (one per light and search step), all vertices
  double seconds = 0.0;
};

/// Detection probability of displacing vertex v by t along unit direction u (MODEL_NOTES §7), given
/// the mesh's analysis under the same scene. `face` (optional) receives the face with the largest p.
double displacement_probability(const Mesh& mesh, const Scene& scene, const FaceAnalysis& base, std::int32_t v,
                                const Eigen::Vector3d& u, double t, const JndOptions& options = {},
                                std::int32_t* face = nullptr);

/// Detection probability of each vertex's own displacement (row i of `displacements`, N x 3), each
/// vertex moved alone (MODEL_NOTES §9: the probabilities that go with the visibility ϑ). Zero rows give 0.
Eigen::VectorXd displacement_probabilities(const Mesh& mesh, const Scene& scene, const RowMatrixX3d& displacements,
                                           const JndOptions& options = {});

/// Thresholds of every vertex along its vertex normal (directions == nullptr) or along the given unit
/// directions (N x 3; normalized here, rows of any finite scale; a zero row raises InvalidInput unless its vertex
/// has no face).
JndResult jnd(const Mesh& mesh, const Scene& scene, const RowMatrixX3d* directions = nullptr,
              const JndOptions& options = {});

/// The message for a direction field of the wrong shape (`got`: its shape, as "(rows, cols)"): jnd's, and
/// the bindings' where the array is not even 2-D with 3 columns.
std::string direction_shape_message(std::size_t n_vertices, const std::string& got);

/// Thresholds along several direction fields at once (each N x 3 as for jnd, nullptr: the vertex
/// normals), one result per field, each equal to its own jnd call (thresholds, lights, faces; its
/// `evaluations` may be lower, the shared state saving some). Under a light set the fast search
/// computes what does not depend on the direction (the light set, the faces' initial contrasts,
/// regularities and frequencies) once per vertex: the quantization search evaluates two levels so.
std::vector<JndResult> jnd_many(const Mesh& mesh, const Scene& scene,
                                const std::vector<const RowMatrixX3d*>& directions, const JndOptions& options = {});

}  // namespace jndmesh
