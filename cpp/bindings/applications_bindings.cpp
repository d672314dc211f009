// Python bindings of the applications' C++ pieces (MODEL_NOTES §9): the [WTM12] roughness and the
// angle deficit it is built on. Results are NumPy arrays that own the C++ vectors (moved, not copied).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include <jndmesh/jndmesh.hpp>

#include "bindings.hpp"

namespace jndmesh_bindings {

using namespace jndmesh;

void bind_applications(py::module_& m) {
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
      py::arg("max_half_weight") = defaults.max_half_weight,
      "Per-vertex local roughness of [WTM12] (MODEL_NOTES §9).");
  m.def(
      "angle_deficit",
      [](const Mesh& mesh) {
        py::gil_scoped_release release;
        return angle_deficit(mesh);
      },
      py::arg("mesh"), "Per-vertex angle deficit: 2 pi - sum of corner angles (pi - sum on the boundary).");
}

}  // namespace jndmesh_bindings
