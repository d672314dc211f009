// Python bindings of the JND profile: the C++ entry point with progress and Ctrl-C cancellation, and
// the result as zero-copy views.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <jndmesh/jndmesh.hpp>

#include "bindings.hpp"

namespace jndmesh_bindings {

using namespace jndmesh;

namespace {
// None: the scene's light; {"type": "band", "n", "lo", "hi", "refine"} or {"type": "hemisphere", "n"}.
LightSet light_set(const py::object& o) {
  if (o.is_none()) return std::monostate{};
  if (!py::isinstance<py::dict>(o)) throw InvalidInput("lights must be None, GrazingBandLights or HemisphereLights");
  const py::dict d = o.cast<py::dict>();
  const std::string type = d.contains("type") ? py::str(d["type"]).cast<std::string>() : "";
  try {
    if (type == "band") {
      GrazingBandLights b;
      if (d.contains("n")) b.n = d["n"].cast<int>();
      if (d.contains("lo")) b.lo = d["lo"].cast<double>();
      if (d.contains("hi")) b.hi = d["hi"].cast<double>();
      if (d.contains("refine")) b.refine = d["refine"].cast<int>();
      return b;
    }
    if (type == "hemisphere") {
      HemisphereLights h;
      if (d.contains("n")) h.n = d["n"].cast<int>();
      return h;
    }
  } catch (const py::cast_error&) {
    throw InvalidInput("lights: n and refine must be integers and lo, hi numbers");
  }
  throw InvalidInput("lights: type must be 'band' or 'hemisphere', got '" + type + "'");
}
}  // namespace

void bind_jnd(py::module_& m) {
  static PyObject* cancelled = PyErr_NewExceptionWithDoc("jndmesh.Cancelled", "A long computation was cancelled.",
                                                         m.attr("Error").ptr(), nullptr);
  m.add_object("Cancelled", py::handle(cancelled));

  py::class_<JndResult> jr(m, "JndResult", "Per-vertex JND thresholds; arrays are read-only views.");
  vector_property(jr, "threshold", &JndResult::threshold, "Smallest visible displacement per vertex, in scene units.");
  vector_property(jr, "saturated", &JndResult::saturated,
                  "True where no displacement up to the scan's end (0.1 D by default) reached tau (threshold = that end).", true);
  vector_property(jr, "deciding_face", &JndResult::deciding_face, "The face whose probability crossed tau (-1 when saturated).");
  vector_property(jr, "decided_by_dark_face", &JndResult::decided_by_dark_face,
                  "True where the deciding face was fully unlit before the move (MODEL_NOTES §7).", true);
  vector_property(jr, "light_index", &JndResult::light_index,
                  "Index in the light set of the light that gave the minimum (0: the scene's light; -1 if saturated).");
  jr.def_readonly("tau", &JndResult::tau)
      .def_property_readonly("search", [](const JndResult& r) { return r.search == JndSearch::Fast ? "fast" : "reference"; },
                             "The search that produced it: 'fast' or 'reference'.")
      .def_readonly("evaluations", &JndResult::evaluations,
                    "Probability evaluations spent (one per light and search step), summed over the vertices.")
      .def_readonly("seconds", &JndResult::seconds)
      .def("__len__", [](const JndResult& r) { return r.threshold.size(); })
      // Pickles (batch processing sends results between processes, e.g. Dask workers): the arrays and
      // settings, restored into a new C++ result.
      .def(py::pickle(
          [](const JndResult& r) {
            return py::make_tuple(r.threshold, r.saturated, r.deciding_face, r.decided_by_dark_face, r.light_index, r.tau,
                                  r.search == JndSearch::Fast, r.evaluations, r.seconds);
          },
          [](const py::tuple& t) {
            if (t.size() != 9) throw InvalidInput("JndResult: bad pickled state");
            JndResult r;
            r.threshold = t[0].cast<Eigen::VectorXd>();
            r.saturated = t[1].cast<Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1>>();
            r.deciding_face = t[2].cast<Eigen::VectorXi>();
            r.decided_by_dark_face = t[3].cast<Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1>>();
            r.light_index = t[4].cast<Eigen::VectorXi>();
            r.tau = t[5].cast<double>();
            r.search = t[6].cast<bool>() ? JndSearch::Fast : JndSearch::Reference;
            r.evaluations = t[7].cast<std::uint64_t>();
            r.seconds = t[8].cast<double>();
            return r;
          }))
      .def("__repr__", [](const JndResult& r) {
        return "<jndmesh.JndResult: " + std::to_string(r.threshold.size()) + " vertices, tau = " + std::to_string(r.tau) + ">";
      });

  // jnd and jnd_many: the options from their Python arguments, and the call with progress, Ctrl-C and
  // cancellation handled (the GIL released meanwhile).
  auto run_jnd = [](const Mesh& mesh, const py::object& scene, const std::vector<py::object>& direction_sets, double tau,
                    const std::string& dark_faces, const py::object& progress, const py::object& lights,
                    const std::string& search, const py::object& vertices, const py::object& grid,
                    const std::string& unseen_faces) {
    const Scene s = scene_or_default(scene);
    JndOptions opt;
    opt.tau = tau;
    opt.unseen_faces = parse_unseen_faces(unseen_faces);
    // The search grid (MODEL_NOTES §7): {"scan_start", "scan_end", "bisection_tolerance"}, each optional;
    // jnd() validates the values.
    if (!grid.is_none()) {
      if (!py::isinstance<py::dict>(grid)) throw InvalidInput("grid must be a dict of scan_start, scan_end, bisection_tolerance");
      for (const auto& [key, value] : grid.cast<py::dict>()) {
        const std::string name = py::str(key);
        double* field = name == "scan_start"            ? &opt.scan_start
                        : name == "scan_end"            ? &opt.scan_end
                        : name == "bisection_tolerance" ? &opt.bisection_tolerance
                                                        : nullptr;
        if (!field) throw InvalidInput("grid: unknown setting '" + name + "' (scan_start, scan_end, bisection_tolerance)");
        try {
          *field = value.cast<double>();
        } catch (const py::cast_error&) {
          throw InvalidInput("grid: " + name + " must be a number");
        }
      }
    }
    if (search == "fast") opt.search = JndSearch::Fast;
    else if (search == "reference") opt.search = JndSearch::Reference;
    else throw InvalidInput("search must be 'fast' or 'reference', got '" + search + "'");
    opt.lights = light_set(lights);
    if (dark_faces == "count") opt.dark_faces = DarkFaces::Count;
    else if (dark_faces == "ignore") opt.dark_faces = DarkFaces::Ignore;
    else throw InvalidInput("dark_faces must be 'count' or 'ignore', got '" + dark_faces + "'");
    if (!vertices.is_none()) {
      const auto a = py::array_t<std::int32_t, py::array::c_style | py::array::forcecast>::ensure(vertices);
      if (!a || a.ndim() != 1) throw InvalidInput("vertices must be a 1-D array of vertex indices");
      opt.vertices.emplace(a.data(), a.data() + a.shape(0));
    }
    std::vector<RowMatrixX3d> dirs(direction_sets.size());
    std::vector<const RowMatrixX3d*> fields;
    for (std::size_t d = 0; d < direction_sets.size(); ++d) {
      if (direction_sets[d].is_none()) {
        fields.push_back(nullptr);
        continue;
      }
      const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(direction_sets[d]);
      if (!a || a.ndim() != 2 || a.shape(1) != 3 || static_cast<std::size_t>(a.shape(0)) != mesh.n_vertices())
        throw InvalidInput("directions must be an (N, 3) array with one row per vertex");
      dirs[d] = Eigen::Map<const RowMatrixX3d>(a.data(), a.shape(0), 3);
      fields.push_back(&dirs[d]);
    }
    // Progress and Ctrl-C: the callback takes the GIL, calls the user's function and checks for
    // signals; a pending KeyboardInterrupt cancels the C++ loop and is raised afterwards.
    std::unique_ptr<py::error_already_set> pending;
    opt.progress = [&](std::size_t done, std::size_t total) {
      py::gil_scoped_acquire gil;
      try {
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        if (!progress.is_none()) {
          if (!keep_going(progress(done, total), "the progress callback")) return false;
        }
      } catch (py::error_already_set& e) {
        pending = std::make_unique<py::error_already_set>(std::move(e));
        return false;
      } catch (const std::exception& e) {  // nothing may leave the callback into the computation's threads
        PyErr_SetString(PyExc_RuntimeError, (std::string("the progress callback failed: ") + e.what()).c_str());
        pending = std::make_unique<py::error_already_set>();
        return false;
      }
      return true;
    };
    try {
      py::gil_scoped_release release;
      return jnd_many(mesh, s, fields, opt);
    } catch (const Cancelled& e) {
      if (pending) throw std::move(*pending);
      PyErr_SetString(cancelled, e.what());
      throw py::error_already_set();
    }
  };
  // The search's defaults (JndOptions), the one source of them for the Python layer.
  const JndOptions jd;
  m.attr("jnd_defaults") = py::dict(py::arg("tau") = jd.tau, py::arg("scan_start") = jd.scan_start,
                                    py::arg("scan_end") = jd.scan_end,
                                    py::arg("bisection_tolerance") = jd.bisection_tolerance);
  m.def(
      "jnd",
      [run_jnd](const Mesh& mesh, const py::object& scene, const py::object& directions, double tau, const std::string& dark_faces,
                const py::object& progress, const py::object& lights, const std::string& search, const py::object& vertices,
                const py::object& grid, const std::string& unseen_faces) {
        std::vector<JndResult> r =
            run_jnd(mesh, scene, {directions}, tau, dark_faces, progress, lights, search, vertices, grid, unseen_faces);
        return std::make_unique<JndResult>(std::move(r.front()));
      },
      py::arg("mesh"), py::arg("scene") = py::none(), py::arg("directions") = py::none(), py::arg("tau") = 0.95,
      py::arg("dark_faces") = "count", py::arg("progress") = py::none(), py::arg("lights") = py::none(),
      py::arg("search") = "fast", py::arg("vertices") = py::none(), py::arg("grid") = py::none(),
      py::arg("unseen_faces") = "count",
      "JND profile (MODEL_NOTES §7) by the fast or the reference search (the scene's light, or the minimum over a light set),\n"
      "of every vertex or of the listed ``vertices`` only.");
  m.def(
      "jnd_many",
      [run_jnd](const Mesh& mesh, const py::object& scene, const std::vector<py::object>& directions, double tau,
                const std::string& dark_faces, const py::object& progress, const py::object& lights, const std::string& search,
                const py::object& vertices, const py::object& grid, const std::string& unseen_faces) {
        if (directions.empty()) throw InvalidInput("jnd_many: give at least one direction field");
        std::vector<JndResult> r =
            run_jnd(mesh, scene, directions, tau, dark_faces, progress, lights, search, vertices, grid, unseen_faces);
        py::list out;
        for (JndResult& x : r) out.append(py::cast(std::make_unique<JndResult>(std::move(x))));
        return out;
      },
      py::arg("mesh"), py::arg("scene") = py::none(), py::arg("directions") = std::vector<py::object>{}, py::arg("tau") = 0.95,
      py::arg("dark_faces") = "count", py::arg("progress") = py::none(), py::arg("lights") = py::none(),
      py::arg("search") = "fast", py::arg("vertices") = py::none(), py::arg("grid") = py::none(),
      py::arg("unseen_faces") = "count",
      "JND profiles along several direction fields at once (None: the vertex normals), one result per field; the\n"
      "fast search shares each vertex's direction-independent state between them.");
  m.def(
      "light_directions",
      [](const py::object& lights, const Eigen::Vector3d& normal, double reference_angle) {
        std::vector<Eigen::Vector3d> dirs = light_directions(light_set(lights), normal.normalized(), reference_angle);
        RowMatrixX3d out(static_cast<Eigen::Index>(dirs.size()), 3);
        for (std::size_t i = 0; i < dirs.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = dirs[i].transpose();
        return out;
      },
      py::arg("lights"), py::arg("normal"), py::arg("reference_angle") = 0.0,
      "The light set's directions around a unit normal (rows); reference_angle: the vertex's band_reference_angle.");
  m.def(
      "refinement_directions",
      [](const Eigen::Vector3d& normal, const Eigen::Vector3d& best, int n_set, int refine) {
        const std::vector<Eigen::Vector3d> dirs = refinement_directions(normal.normalized(), best, n_set, refine);
        RowMatrixX3d out(static_cast<Eigen::Index>(dirs.size()), 3);
        for (std::size_t i = 0; i < dirs.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = dirs[i].transpose();
        return out;
      },
      py::arg("normal"), py::arg("best"), py::arg("n_set"), py::arg("refine"),
      "A grazing band's refinement lights (rows) around its best light: light_index n_set + k is row k.");
  m.def(
      "band_reference_angle",
      [](const Mesh& mesh, std::int32_t v) {
        if (v < 0 || static_cast<std::size_t>(v) >= mesh.n_vertices()) throw IndexOutOfRange("vertex index out of range");
        return band_reference_angle(mesh, v);
      },
      py::arg("mesh"), py::arg("vertex"),
      "The largest angle between the vertex's normal and its two-ring's vertex normals (the grazing band's phi_max = pi/2 - it).");

  m.def(
      "displacement_probabilities",
      [](const Mesh& mesh, const Eigen::Ref<const RowMatrixX3d>& displacements, const py::object& scene,
         const std::string& dark_faces, const std::string& unseen_faces) {
        const Scene s = scene_or_default(scene);
        JndOptions opt;
        opt.dark_faces = dark_faces == "ignore" ? DarkFaces::Ignore : DarkFaces::Count;
        opt.unseen_faces = parse_unseen_faces(unseen_faces);
        const RowMatrixX3d d = displacements;
        py::gil_scoped_release release;
        return displacement_probabilities(mesh, s, d, opt);
      },
      py::arg("mesh"), py::arg("displacements"), py::arg("scene") = py::none(), py::arg("dark_faces") = "count",
      py::arg("unseen_faces") = "count",
      "Per-vertex detection probability of each vertex's own displacement, moved alone.");
  m.def(
      "displacement_probability",
      [](const Mesh& mesh, std::int32_t v, const Eigen::Vector3d& u, double t, const py::object& scene,
         const std::string& dark_faces, const std::string& unseen_faces) {
        const Scene s = scene_or_default(scene);
        JndOptions opt;
        opt.dark_faces = dark_faces == "ignore" ? DarkFaces::Ignore : DarkFaces::Count;
        opt.unseen_faces = parse_unseen_faces(unseen_faces);
        const FaceAnalysis base = analyze(mesh, s);
        std::int32_t face = -1;
        const double p = displacement_probability(mesh, s, base, v, u.normalized(), t, opt, &face);
        return py::make_tuple(p, face);
      },
      py::arg("mesh"), py::arg("vertex"), py::arg("direction"), py::arg("t"), py::arg("scene") = py::none(),
      py::arg("dark_faces") = "count", py::arg("unseen_faces") = "count",
      "(p, face): detection probability of moving one vertex by t along direction, and the deciding face.");
}

}  // namespace jndmesh_bindings
