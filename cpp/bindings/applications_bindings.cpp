// Python bindings of the applications' C++ pieces (MODEL_NOTES §9): the [WTM12] roughness and the
// angle deficit it is built on, adaptive subdivision. Results are NumPy arrays that own the C++
// storage (moved, not copied).
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>

#include <jndmesh/jndmesh.hpp>

#include "bindings.hpp"

namespace jndmesh_bindings {

using namespace jndmesh;

namespace {
// A NumPy array that owns `v` (moved to the heap, freed with the array): no copy.
template <class T>
py::array owning_array(std::vector<T>&& v, std::vector<py::ssize_t> shape) {
  auto* heap = new std::vector<T>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, heap->data(), owner);
}
}  // namespace

void bind_applications(py::module_& m) {
  // jndmesh::Cancelled -> jndmesh.Cancelled (the class bind_jnd created), for every binding below.
  static PyObject* cancelled = m.attr("Cancelled").ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Cancelled& e) {
      PyErr_SetString(cancelled, e.what());
    }
  });
  const RoughnessParameters defaults;
  m.attr("roughness_defaults") = py::dict(py::arg("min_half_weight") = defaults.min_half_weight,
                                          py::arg("max_half_weight") = defaults.max_half_weight);
  m.def(
      "roughness",
      [](const Mesh& mesh, double min_half_weight, double max_half_weight) {
        py::gil_scoped_release release;
        return roughness(mesh, RoughnessParameters{min_half_weight, max_half_weight});
      },
      py::arg("mesh"), py::arg("min_half_weight") = defaults.min_half_weight,
      py::arg("max_half_weight") = defaults.max_half_weight, "Per-vertex local roughness of [WTM12] (MODEL_NOTES §9).");
  m.def(
      "angle_deficit",
      [](const Mesh& mesh) {
        py::gil_scoped_release release;
        return angle_deficit(mesh);
      },
      py::arg("mesh"), "Per-vertex angle deficit: 2 pi - sum of corner angles (pi - sum on the boundary).");

  const SubdivisionOptions sd;
  m.attr("subdivision_defaults") =
      py::dict(py::arg("max_rounds") = sd.max_rounds, py::arg("alpha") = sd.alpha,
               py::arg("contour_pixels") = sd.contour_pixels, py::arg("min_pixels") = sd.min_pixels);
  m.def(
      "adaptive_subdivide",
      [](const Mesh& mesh, const py::object& scene, const std::string& criterion, std::size_t max_faces, int max_rounds,
         double alpha, double contour_pixels, double min_pixels, const py::object& progress,
         const std::string& unseen_faces) {
        SubdivisionOptions o;
        o.unseen_faces = parse_unseen_faces(unseen_faces);
        if (criterion == "visibility")
          o.criterion = SubdivisionCriterion::Visibility;
        else if (criterion == "contour")
          o.criterion = SubdivisionCriterion::Contour;
        else
          throw InvalidInput("criterion must be 'visibility' or 'contour', got '" + criterion + "'");
        o.max_faces = max_faces;
        o.max_rounds = max_rounds;
        o.alpha = alpha;
        o.contour_pixels = contour_pixels;
        o.min_pixels = min_pixels;
        // After each round: Ctrl-C (KeyboardInterrupt) and the user's callback; an exception either
        // raises travels back through the C++ code as error_already_set.
        o.progress = [progress](int round, std::size_t faces) {
          py::gil_scoped_acquire gil;
          if (PyErr_CheckSignals() != 0) throw py::error_already_set();
          if (progress.is_none()) return true;
          return keep_going(progress(round, faces), "the progress callback");
        };
        const Scene s = scene_or_default(scene);
        SubdivisionResult res;
        {
          py::gil_scoped_release release;
          res = adaptive_subdivide(mesh, s, o);
        }
        py::dict d;
        d["vertices"] = py::cast(std::move(res.vertices));
        d["faces"] = py::cast(std::move(res.faces));
        d["normals"] = py::cast(std::move(res.normals));
        d["faces_per_round"] = res.faces_per_round;
        d["rounds"] = res.rounds;
        d["budget_reached"] = res.budget_reached;
        d["selected_faces"] = res.selected_faces;
        d["visible_faces"] = res.visible_faces;
        d["seconds"] = res.seconds;
        return d;
      },
      py::arg("mesh"), py::arg("scene"), py::arg("criterion"), py::arg("max_faces"), py::arg("max_rounds"),
      py::arg("alpha"), py::arg("contour_pixels"), py::arg("min_pixels"), py::arg("progress"),
      py::arg("unseen_faces") = SubdivisionOptions{}.unseen_faces == UnseenFaces::Ignore ? "ignore" : "count",
      "Perceptually adaptive subdivision (paper §5.3, Eq. 20); see jndmesh.adaptive_subdivide.");
  const SimplifyOptions so;
  m.attr("simplify_defaults") =
      py::dict(py::arg("margin") = so.margin, py::arg("max_normal_deviation_deg") = so.max_normal_deviation_deg);
  auto simplify_result = [](SimplifyResult&& r) {
    py::dict d;
    d["vertices"] = py::cast(std::move(r.vertices));
    d["faces"] = py::cast(std::move(r.faces));
    d["collapses"] = r.collapses;
    d["seconds"] = r.seconds;
    return d;
  };
  m.def(
      "simplify",
      [simplify_result](const Mesh& mesh, const Eigen::VectorXd& jnd, std::size_t target_faces, double margin,
                        double max_normal_deviation_deg) {
        SimplifyOptions o;
        o.target_faces = target_faces;
        o.margin = margin;
        o.max_normal_deviation_deg = max_normal_deviation_deg;
        SimplifyResult r;
        {
          py::gil_scoped_release release;
          r = simplify(mesh, jnd, o);
        }
        return simplify_result(std::move(r));
      },
      py::arg("mesh"), py::arg("jnd"), py::arg("target_faces"), py::arg("margin"), py::arg("max_normal_deviation_deg"),
      "Perceptual edge-collapse simplification under per-vertex JNDs; see jndmesh.simplify.");
  m.def(
      "quadric_decimate",
      [simplify_result](const Mesh& mesh, std::size_t target_faces, double max_normal_deviation_deg) {
        SimplifyResult r;
        {
          py::gil_scoped_release release;
          r = quadric_decimate(mesh, target_faces, max_normal_deviation_deg);
        }
        return simplify_result(std::move(r));
      },
      py::arg("mesh"), py::arg("target_faces"), py::arg("max_normal_deviation_deg"),
      "Plain quadric-error decimation (OpenMesh ModQuadricT) to target_faces.");
  m.def(
      "render",
      [](const Mesh& mesh, const py::object& scene, int width, int height, const std::optional<RowMatrixX3d>& normals,
         bool frame) {
        const Scene s = scene_or_default(scene);
        RenderOptions o;
        o.width = width;
        o.height = height;
        o.frame = frame;
        RenderImage img;
        {
          py::gil_scoped_release release;
          img = render(mesh, s, o, normals ? &*normals : nullptr);
        }
        const py::ssize_t h = img.height, w = img.width;
        py::dict d;
        d["shading"] = owning_array(std::move(img.shading), {h, w});
        d["face"] = owning_array(std::move(img.face), {h, w});
        d["barycentric"] = owning_array(std::move(img.barycentric), {h, w, 3});
        d["seconds"] = img.seconds;
        return d;
      },
      py::arg("mesh"), py::arg("scene"), py::arg("width"), py::arg("height"), py::arg("normals") = py::none(),
      py::arg("frame") = false,
      "Z-buffer rendering as the model sees the mesh: per-pixel shading, face and barycentrics (frame: the field "
      "of view narrowed to the mesh, for pictures).");
  m.def(
      "normalized_contrast",
      [](const RowMatrixX3d& V, const RowMatrixX3i& F, const py::object& scene, const Mesh& reference,
         const std::optional<RowMatrixX3d>& normals) {
        const Scene s = scene_or_default(scene);
        py::gil_scoped_release release;
        return normalized_contrast(V, F, s, reference, normals ? &*normals : nullptr);
      },
      py::arg("vertices"), py::arg("faces"), py::arg("scene"), py::arg("reference"), py::arg("normals") = py::none(),
      "Per-face c · csf(f, l) with the given vertex normals (None: area-weighted), camera and luminance "
      "fixed by `reference`.");
}

}  // namespace jndmesh_bindings
