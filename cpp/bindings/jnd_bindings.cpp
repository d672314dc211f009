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

py::object light_set_dict(const LightSet& lights) {
  if (const auto* b = std::get_if<GrazingBandLights>(&lights))
    return py::dict(py::arg("type") = "band", py::arg("n") = b->n, py::arg("lo") = b->lo, py::arg("hi") = b->hi,
                    py::arg("refine") = b->refine);
  if (const auto* h = std::get_if<HemisphereLights>(&lights))
    return py::dict(py::arg("type") = "hemisphere", py::arg("n") = h->n);
  return py::none();
}

// The settings' enumerations and their Python names (kUnseenFaces: bindings.hpp, shared with subdivision).
const Names<DarkFaces> kDarkFaces = {{DarkFaces::Count, "count"}, {DarkFaces::Ignore, "ignore"}};
const Names<JndSearch> kSearch = {{JndSearch::Fast, "fast"}, {JndSearch::Reference, "reference"}};

// A setting's value from a Python str spelling it (anything else is refused, naming the setting).
template <typename E>
E parse_name(const Names<E>& names, const py::handle& value, const std::string& setting) {
  if (py::isinstance<py::str>(value))
    if (const E* e = value_of(names, value.cast<std::string>())) return *e;
  throw InvalidInput(setting + " must be " + spellings(names) + ", got " + py::repr(value).cast<std::string>());
}

// A JndSettings from the Python layer's dict (jndmesh.JndSettings.to_dict()): each key optional, an
// unknown key or a value of the wrong kind refused, the whole checked by jndmesh::validate.
JndSettings jnd_settings(const py::object& o) {
  JndSettings s;
  if (o.is_none()) return s;
  if (!py::isinstance<py::dict>(o)) throw InvalidInput("settings must be a dict (jndmesh.JndSettings.to_dict())");
  for (const auto& [key, value] : o.cast<py::dict>()) {
    const std::string name = py::str(key);
    auto number = [&]() {
      if (PyBool_Check(value.ptr()) || !(PyFloat_Check(value.ptr()) || PyLong_Check(value.ptr()) ||
                                         py::isinstance(value, py::module_::import("numbers").attr("Real"))))
        throw InvalidInput(name + " must be a number, got " + py::repr(value).cast<std::string>());
      const double x = PyFloat_AsDouble(value.ptr());  // an int beyond a double raises OverflowError
      if (PyErr_Occurred()) {
        PyErr_Clear();
        throw InvalidInput(name + " must be a finite number, got " + py::repr(value).cast<std::string>());
      }
      return x;
    };
    if (name == "tau")
      s.tau = number();
    else if (name == "scan_start")
      s.scan_start = number();
    else if (name == "scan_end")
      s.scan_end = number();
    else if (name == "bisection_tolerance")
      s.bisection_tolerance = number();
    else if (name == "dark_faces")
      s.dark_faces = parse_name(kDarkFaces, value, name);
    else if (name == "unseen_faces")
      s.unseen_faces = parse_name(kUnseenFaces, value, name);
    else if (name == "search")
      s.search = parse_name(kSearch, value, name);
    else if (name == "lights")
      s.lights = light_set(py::reinterpret_borrow<py::object>(value));
    else
      throw InvalidInput(
          "settings: unknown setting '" + name +
          "' (tau, dark_faces, unseen_faces, lights, search, scan_start, scan_end, bisection_tolerance)");
  }
  validate(s);
  return s;
}

py::dict jnd_settings_dict(const JndSettings& s) {
  return py::dict(py::arg("tau") = s.tau, py::arg("dark_faces") = name_of(kDarkFaces, s.dark_faces),
                  py::arg("unseen_faces") = name_of(kUnseenFaces, s.unseen_faces),
                  py::arg("lights") = light_set_dict(s.lights), py::arg("search") = name_of(kSearch, s.search),
                  py::arg("scan_start") = s.scan_start, py::arg("scan_end") = s.scan_end,
                  py::arg("bisection_tolerance") = s.bisection_tolerance);
}
// Runs `call` with the GIL released, `opt.progress` wired to the Python callback: the callback takes the
// GIL, calls the user's function and checks for signals; a pending KeyboardInterrupt (or an exception
// of the callback's) cancels the C++ loop and is raised afterwards.
template <typename F>
auto with_progress(const py::object& progress, JndOptions& opt, F&& call) {
  static PyObject* const cancelled = py::module_::import("jndmesh._core").attr("Cancelled").ptr();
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
    return call();
  } catch (const Cancelled& e) {
    if (pending) throw std::move(*pending);
    PyErr_SetString(cancelled, e.what());
    throw py::error_already_set();
  }
}
}  // namespace

void bind_jnd(py::module_& m) {
  static PyObject* cancelled = PyErr_NewExceptionWithDoc("jndmesh.Cancelled", "A long computation was cancelled.",
                                                         m.attr("Error").ptr(), nullptr);
  m.add_object("Cancelled", py::handle(cancelled));

  py::class_<JndResult> jr(m, "JndResult", "Per-vertex JND thresholds; arrays are read-only views.");
  vector_property(jr, "threshold", &JndResult::threshold, "Smallest visible displacement per vertex, in scene units.");
  vector_property(
      jr, "saturated", &JndResult::saturated,
      "True where no displacement up to the scan's end (0.1 D by default) reached tau (threshold = that end).", true);
  vector_property(jr, "deciding_face", &JndResult::deciding_face,
                  "The face whose probability crossed tau (-1 when saturated).");
  vector_property(jr, "decided_by_dark_face", &JndResult::decided_by_dark_face,
                  "True where the deciding face was fully unlit before the move (MODEL_NOTES §7).", true);
  vector_property(jr, "light_index", &JndResult::light_index,
                  "Index in the light set of the light that gave the minimum (0: the scene's light; -1 if saturated).");
  jr.def_readonly("tau", &JndResult::tau)
      .def_property_readonly(
          "search", [](const JndResult& r) { return r.search == JndSearch::Fast ? "fast" : "reference"; },
          "The search that produced it: 'fast' or 'reference'.")
      .def_readonly("evaluations", &JndResult::evaluations,
                    "Probability evaluations spent (one per light and search step), summed over the vertices.")
      .def_readonly("seconds", &JndResult::seconds)
      .def("__len__", [](const JndResult& r) { return r.threshold.size(); })
      // Pickles (batch processing sends results between processes, e.g. Dask workers): the arrays and
      // settings, restored into a new C++ result.
      .def(py::pickle(
          [](const JndResult& r) {
            return py::make_tuple(r.threshold, r.saturated, r.deciding_face, r.decided_by_dark_face, r.light_index,
                                  r.tau, r.search == JndSearch::Fast, r.evaluations, r.seconds);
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
        return "<jndmesh.JndResult: " + std::to_string(r.threshold.size()) +
               " vertices, tau = " + std::to_string(r.tau) + ">";
      });

  // jnd and jnd_many: the options from their Python arguments, and the call with progress, Ctrl-C and
  // cancellation handled (the GIL released meanwhile).
  auto run_jnd = [](const Mesh& mesh, const py::object& scene, const std::vector<py::object>& direction_sets,
                    const py::object& settings, const py::object& progress, const py::object& vertices) {
    const Scene s = scene_or_default(scene);
    JndOptions opt;
    static_cast<JndSettings&>(opt) = jnd_settings(settings);
    if (!vertices.is_none()) {
      // Narrowing is checked here, the indices themselves by jnd: integers only (floats would truncate), and
      // uint64 values past INT64_MAX (no vertex index either) refused before the cast to int64 wraps them.
      const py::array a = py::array::ensure(vertices);
      if (!a || a.ndim() != 1 || (a.size() > 0 && a.dtype().kind() != 'i' && a.dtype().kind() != 'u'))
        throw InvalidInput("jnd: vertices must be a 1-D array of integer vertex indices, got " +
                           (a ? std::to_string(a.ndim()) + "-D " + std::string(py::str(a.dtype()))
                              : std::string(py::str(py::type::of(vertices).attr("__name__")))));
      if (a.dtype().kind() == 'u' && a.itemsize() == 8) {
        const auto u = py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>::ensure(a);
        for (py::ssize_t k = 0; k < u.shape(0); ++k)
          if (u.data()[k] > static_cast<std::uint64_t>(INT64_MAX))
            throw InvalidInput("jnd: vertices[" + std::to_string(k) + "] = " + std::to_string(u.data()[k]) +
                               " is not a vertex index (the mesh has " + std::to_string(mesh.n_vertices()) +
                               " vertices)");
      }
      const auto i64 = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
      opt.vertices.emplace(i64.data(), i64.data() + i64.shape(0));
    }
    std::vector<RowMatrixX3d> dirs(direction_sets.size());
    std::vector<const RowMatrixX3d*> fields;
    for (std::size_t d = 0; d < direction_sets.size(); ++d) {
      if (direction_sets[d].is_none()) {
        fields.push_back(nullptr);
        continue;
      }
      const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(direction_sets[d]);
      // The shape the map needs (rows and values are jnd's to check).
      if (!a || a.ndim() != 2 || a.shape(1) != 3) {
        std::string shape = "(";
        for (py::ssize_t k = 0; a && k < a.ndim(); ++k) shape += (k ? ", " : "") + std::to_string(a.shape(k));
        throw InvalidInput(direction_shape_message(
            mesh.n_vertices(), a ? shape + (a.ndim() == 1 ? ",)" : ")") : std::string("(not numeric)")));
      }
      dirs[d] = Eigen::Map<const RowMatrixX3d>(a.data(), a.shape(0), 3);
      fields.push_back(&dirs[d]);
    }
    return with_progress(progress, opt, [&] { return jnd_many(mesh, s, fields, opt); });
  };
  // The settings' defaults, the one source of them for the Python layer (jndmesh.JndSettings).
  m.attr("jnd_defaults") = jnd_settings_dict(JndSettings{});
  m.def(
      "check_jnd_settings", [](const py::object& settings) { (void)jnd_settings(settings); }, py::arg("settings"),
      "InputError naming the first setting of the dict (JndSettings.to_dict()) out of its range.");
  m.attr("light_set_defaults") = py::dict(py::arg("band") = light_set_dict(GrazingBandLights{}),
                                          py::arg("hemisphere") = light_set_dict(HemisphereLights{}));
  m.def(
      "jnd",
      [run_jnd](const Mesh& mesh, const py::object& scene, const py::object& directions, const py::object& settings,
                const py::object& progress, const py::object& vertices) {
        std::vector<JndResult> r = run_jnd(mesh, scene, {directions}, settings, progress, vertices);
        return std::make_unique<JndResult>(std::move(r.front()));
      },
      py::arg("mesh"), py::arg("scene") = py::none(), py::arg("directions") = py::none(),
      py::arg("settings") = py::none(), py::arg("progress") = py::none(), py::arg("vertices") = py::none(),
      "JND profile (MODEL_NOTES §7) under `settings` (JndSettings.to_dict(); None: the defaults), of every vertex or "
      "of\n"
      "the listed ``vertices`` only.");
  m.def(
      "jnd_many",
      [run_jnd](const Mesh& mesh, const py::object& scene, const std::vector<py::object>& directions,
                const py::object& settings, const py::object& progress, const py::object& vertices) {
        if (directions.empty()) throw InvalidInput("jnd_many: give at least one direction field");
        std::vector<JndResult> r = run_jnd(mesh, scene, directions, settings, progress, vertices);
        py::list out;
        for (JndResult& x : r) out.append(py::cast(std::make_unique<JndResult>(std::move(x))));
        return out;
      },
      py::arg("mesh"), py::arg("scene") = py::none(), py::arg("directions") = std::vector<py::object>{},
      py::arg("settings") = py::none(), py::arg("progress") = py::none(), py::arg("vertices") = py::none(),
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
      "The light set's directions around a unit axis (rows): a vertex normal, or for a grazing band its band_axis; "
      "reference_angle: band_axis's angle (the grazing band's phi_max = pi/2 - it).");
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
      "band_axis",
      [](const Mesh& mesh, std::int32_t v) {
        if (v < 0 || static_cast<std::size_t>(v) >= mesh.n_vertices())
          throw IndexOutOfRange("vertex index out of range");
        const BandAxis b = band_axis(mesh, v);
        return py::make_tuple(b.axis, b.reference_angle);
      },
      py::arg("mesh"), py::arg("vertex"),
      "The grazing band's axis for the vertex (unit) and its reference angle: the vertex normal and "
      "band_reference_angle, or, where that angle is a right angle or more, the axis and half-angle of the "
      "smallest cone holding the two-ring's vertex normals (where narrower).");
  m.def(
      "band_reference_angle",
      [](const Mesh& mesh, std::int32_t v) {
        if (v < 0 || static_cast<std::size_t>(v) >= mesh.n_vertices())
          throw IndexOutOfRange("vertex index out of range");
        return band_reference_angle(mesh, v);
      },
      py::arg("mesh"), py::arg("vertex"),
      "The largest angle between the vertex's normal and its two-ring's vertex normals (the grazing band's phi_max = "
      "pi/2 - it).");

  m.def(
      "visibility",
      [](const Mesh& mesh, const Eigen::Ref<const RowMatrixX3d>& displaced, const py::object& scene,
         const py::object& settings, double p, const py::object& progress) {
        const Scene s = scene_or_default(scene);
        JndOptions opt;
        static_cast<JndSettings&>(opt) = jnd_settings(settings);
        const RowMatrixX3d d = displaced;
        const Visibility v = with_progress(progress, opt, [&] { return visibility(mesh, d, s, opt, p); });
        return py::dict(py::arg("theta") = v.theta, py::arg("threshold") = v.threshold, py::arg("score") = v.score,
                        py::arg("p") = v.p);
      },
      py::arg("mesh"), py::arg("displaced"), py::arg("scene") = py::none(), py::arg("settings") = py::none(),
      py::arg("p") = kMinkowskiExponent, py::arg("progress") = py::none(),
      "Eqs. 18-19: {theta, threshold, score, p} of moving the vertices to `displaced` (same connectivity).");
  m.def(
      "minkowski_score",
      [](const Eigen::Ref<const Eigen::VectorXd>& theta, double p) { return minkowski_score(theta, p); },
      py::arg("theta"), py::arg("p") = kMinkowskiExponent, "S = (mean theta^p)^(1/p) (Eq. 19), overflow-free.");
  m.def(
      "displacement_probabilities",
      [](const Mesh& mesh, const Eigen::Ref<const RowMatrixX3d>& displacements, const py::object& scene,
         const py::object& settings) {
        const Scene s = scene_or_default(scene);
        JndOptions opt;
        static_cast<JndSettings&>(opt) = jnd_settings(settings);
        const RowMatrixX3d d = displacements;
        py::gil_scoped_release release;
        return displacement_probabilities(mesh, s, d, opt);
      },
      py::arg("mesh"), py::arg("displacements"), py::arg("scene") = py::none(), py::arg("settings") = py::none(),
      "Per-vertex detection probability of each vertex's own displacement, moved alone (settings: tau unused).");
  m.def(
      "displacement_probability",
      [](const Mesh& mesh, std::int32_t v, const Eigen::Vector3d& u, double t, const py::object& scene,
         const py::object& settings) {
        const Scene s = scene_or_default(scene);
        JndOptions opt;
        static_cast<JndSettings&>(opt) = jnd_settings(settings);
        const FaceAnalysis base = analyze(mesh, s);
        std::int32_t face = -1;
        const double p = displacement_probability(mesh, s, base, v, u.normalized(), t, opt, &face);
        return py::make_tuple(p, face);
      },
      py::arg("mesh"), py::arg("vertex"), py::arg("direction"), py::arg("t"), py::arg("scene") = py::none(),
      py::arg("settings") = py::none(),
      "(p, face): detection probability of moving one vertex by t along direction, and the deciding face.");
}

}  // namespace jndmesh_bindings
