// Python bindings of the perceptual model: scene conversion (plain dicts, so that the Python
// dataclasses stay the user-facing API and C++ stays the source of defaults and validation), the
// per-face and per-edge analyses as zero-copy results, and the vectorized model functions.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <string>

#include <jndmesh/jndmesh.hpp>

#include "bindings.hpp"

namespace jndmesh_bindings {

using namespace jndmesh;

namespace {

// ---- Scene <-> dict ---------------------------------------------------------------------------

Eigen::Vector3d vec3(const py::handle& h, const char* what) {
  if (py::isinstance<py::str>(h)) throw InvalidInput(std::string("invalid scene: ") + what + " must be 3 numbers");
  const auto v = h.cast<std::vector<double>>();
  if (v.size() != 3) throw InvalidInput(std::string("invalid scene: ") + what + " must have 3 components");
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

py::list list3(const Eigen::Vector3d& v) { return py::cast(std::vector<double>{v[0], v[1], v[2]}); }

// Reads the keys of `d` into the fields named in `fields`; unknown keys are an error (a typo must
// not silently fall back to a default).
// A scene section must be a dict (pybind11 would also turn a list of pairs into one).
py::dict as_dict(const py::handle& h, const std::string& section) {
  if (!py::isinstance<py::dict>(h))
    throw InvalidInput("invalid scene: [" + section + "] must be a table (dict), got " +
                       py::str(py::type::of(h).attr("__name__")).cast<std::string>());
  return py::reinterpret_borrow<py::dict>(h);
}

template <class E>
E parse_enum(const py::handle& h, const Names<E>& names, const char* what) {
  const std::string s = py::str(h);
  if (const E* e = value_of(names, s)) return *e;
  throw InvalidInput(std::string("invalid scene: ") + what + " must be one of " + spellings(names, ", ", false) +
                     ", got '" + s + "'");
}

// The scene's number fields, section by section: the one table both directions (dict -> Scene,
// Scene -> dict) are generated from. Each field is an accessor of the Scene it belongs to; what is not a
// plain number (the light, the camera's optional position and viewport, the enumerations) is handled
// beside the table.
struct NumberField {
  const char* name;
  double& (*real)(Scene&);
  int& (*integer)(Scene&);
};
struct Section {
  const char* name;  // "" for the scene's own scalars
  std::vector<NumberField> fields;
};

#define JNDMESH_REAL(key, expr)                            \
  NumberField {                                            \
    key, [](Scene& s) -> double& { return expr; }, nullptr \
  }
#define JNDMESH_INT(key, expr)                          \
  NumberField {                                         \
    key, nullptr, [](Scene& s) -> int& { return expr; } \
  }
const std::vector<Section>& number_sections() {
  static const std::vector<Section> table = {
      {"",
       {JNDMESH_INT("cell_bands", s.cell_bands), JNDMESH_REAL("f_min", s.f_min),
        JNDMESH_REAL("regularity_frequency", s.regularity_frequency)}},
      {"display",
       {JNDMESH_INT("width_px", s.display.width_px), JNDMESH_INT("height_px", s.display.height_px),
        JNDMESH_REAL("diagonal_in", s.display.diagonal_in), JNDMESH_REAL("peak_luminance", s.display.peak_luminance),
        JNDMESH_REAL("black_luminance", s.display.black_luminance)}},
      {"viewer", {JNDMESH_REAL("distance_cm", s.viewer.distance_cm)}},
      {"csf",
       {JNDMESH_REAL("a0", s.csf.a0), JNDMESH_REAL("a1", s.csf.a1), JNDMESH_REAL("b0", s.csf.b0),
        JNDMESH_REAL("b1", s.csf.b1), JNDMESH_REAL("c", s.csf.c)}},
      {"masking",
       {JNDMESH_REAL("k1", s.masking.k1), JNDMESH_REAL("k2", s.masking.k2), JNDMESH_REAL("b", s.masking.b),
        JNDMESH_REAL("gamma", s.masking.gamma), JNDMESH_REAL("delta", s.masking.delta),
        JNDMESH_REAL("beta", s.masking.beta), JNDMESH_REAL("epsilon", s.masking.epsilon),
        JNDMESH_REAL("min_regularity", s.masking.min_regularity)}},
      {"psychometric", {JNDMESH_REAL("exponent", s.psychometric.exponent)}},
      {"flat_csf",
       {JNDMESH_REAL("a", s.flat_csf.a), JNDMESH_REAL("f0", s.flat_csf.f0), JNDMESH_REAL("p", s.flat_csf.p)}},
      {"flat_masking",
       {JNDMESH_REAL("k1", s.flat_masking.k1), JNDMESH_REAL("k2", s.flat_masking.k2),
        JNDMESH_REAL("s", s.flat_masking.s), JNDMESH_REAL("b", s.flat_masking.b)}},
      {"camera", {JNDMESH_REAL("fov_deg", s.camera.fov_deg)}},
  };
  return table;
}
#undef JNDMESH_REAL
#undef JNDMESH_INT

const Section* number_section(const std::string& name) {
  for (const Section& sec : number_sections())
    if (name == sec.name) return &sec;
  return nullptr;
}

// Sets field `key` of `sec` from `x`; false when `sec` has no such field.
bool set_number(Scene& s, const Section& sec, const std::string& key, const py::handle& x) {
  for (const NumberField& f : sec.fields) {
    if (key != f.name) continue;
    if (f.real)
      f.real(s) = x.cast<double>();
    else
      f.integer(s) = x.cast<int>();
    return true;
  }
  return false;
}

py::dict numbers_dict(const Scene& scene, const Section& sec) {
  Scene s = scene;  // the accessors take a Scene to write through; reading a copy is enough here
  py::dict d;
  for (const NumberField& f : sec.fields)
    d[f.name] = f.real ? py::object(py::float_(f.real(s))) : py::object(py::int_(f.integer(s)));
  return d;
}

// The keys a section accepts: its number fields and `extra`.
std::vector<std::string> keys_of(const Section* sec, std::initializer_list<const char*> extra) {
  std::vector<std::string> out(extra.begin(), extra.end());
  if (sec)
    for (const NumberField& f : sec->fields) out.emplace_back(f.name);
  return out;
}

template <class Setter>
void read_keys(const py::handle& section_value, const char* section, const std::vector<std::string>& keys, Setter set) {
  std::vector<const char*> names;
  for (const std::string& k : keys) names.push_back(k.c_str());
  const py::dict d = as_dict(section_value, section);
  for (const auto& item : d) {
    const std::string key = py::str(item.first);
    if (std::find(keys.begin(), keys.end(), key) == keys.end())
      throw InvalidInput(std::string("invalid scene: unknown key '") + key + "' in [" + section + "]");
    if (item.second.is_none()) continue;
    // A value of the wrong type (a string for a number, 1600.5 for a pixel count, True for either:
    // pybind11 reads a bool as 1) names its field.
    if (PyBool_Check(item.second.ptr()))
      throw InvalidInput(std::string("invalid scene: ") + section + "." + key + " must be a number, got " +
                         py::repr(item.second).cast<std::string>());
    try {
      set(key, item.second);
    } catch (const py::cast_error&) {
      throw InvalidInput(std::string("invalid scene: ") + section + "." + key +
                         " has the wrong type or range: " + py::repr(item.second).cast<std::string>());
    }
  }
}

const Names<Shading> kShadings = {{Shading::Smooth, "smooth"}, {Shading::Flat, "flat"}, {Shading::Cell, "cell"}};
const Names<ContrastMethod> kMethods = {{ContrastMethod::Exact, "exact"}, {ContrastMethod::Gnomonic, "gnomonic"}};
const Names<LogBase> kLogBases = {{LogBase::Natural, "e"}, {LogBase::Ten, "10"}};
const Names<BlackScaling> kBlackScalings = {{BlackScaling::WithLight, "with_light"}, {BlackScaling::Fixed, "fixed"}};

Light light_from_dict(const py::handle& v) {
  const py::dict ld = as_dict(v, "light");
  const std::string type = ld.contains("type") ? py::str(ld["type"]).cast<std::string>() : "directional";
  py::dict rest;
  for (const auto& item : ld)
    if (py::str(item.first).cast<std::string>() != "type") rest[item.first] = item.second;
  if (type == "directional") {
    DirectionalLight L;
    read_keys(rest, "light", {"direction", "energy"}, [&](const std::string& f, const py::handle& x) {
      if (f == "direction") L.direction = vec3(x, "light direction");
      if (f == "energy") L.energy = x.cast<double>();
    });
    return L;
  }
  if (type == "point") {
    PointLight L;
    read_keys(rest, "light", {"position", "energy"}, [&](const std::string& f, const py::handle& x) {
      if (f == "position") L.position = vec3(x, "light position");
      if (f == "energy") L.energy = x.cast<double>();
    });
    return L;
  }
  throw InvalidInput("invalid scene: light type must be 'directional' or 'point', got '" + type + "'");
}

// A section made of its number fields and one enumeration, `key`, read into `target`.
template <class E>
void read_numbers_and_enum(Scene& s, const py::handle& v, const char* section, const char* key, const Names<E>& names,
                           E& target) {
  read_keys(v, section, keys_of(number_section(section), {key}), [&](const std::string& f, const py::handle& x) {
    if (f == key)
      target = parse_enum<E>(x, names, key);
    else
      set_number(s, *number_section(section), f, x);
  });
}

Scene scene_from_dict(const py::dict& d) {
  Scene s;
  std::vector<std::string> top = keys_of(number_section(""), {"light", "shading", "method"});
  for (const Section& sec : number_sections())
    if (*sec.name) top.emplace_back(sec.name);
  read_keys(d, "scene", top, [&](const std::string& k, const py::handle& v) {
    if (k == "light")
      s.light = light_from_dict(v);
    else if (k == "shading")
      s.shading = parse_enum<Shading>(v, kShadings, "shading");
    else if (k == "method")
      s.method = parse_enum<ContrastMethod>(v, kMethods, "method");
    else if (set_number(s, *number_section(""), k, v))
      return;
    else if (k == "camera") {
      read_keys(v, "camera", keys_of(number_section("camera"), {"position", "viewport_height_px"}),
                [&](const std::string& f, const py::handle& x) {
                  if (f == "position")
                    s.camera.position = vec3(x, "camera position");
                  else if (f == "viewport_height_px")
                    s.camera.viewport_height_px = x.cast<int>();
                  else
                    set_number(s, *number_section("camera"), f, x);
                });
    } else if (k == "display") {
      read_numbers_and_enum(s, v, "display", "black_scaling", kBlackScalings, s.display.black_scaling);
    } else if (k == "masking") {
      read_numbers_and_enum(s, v, "masking", "log_base", kLogBases, s.masking.log_base);
    } else {
      const Section& sec = *number_section(k);
      read_keys(v, sec.name, keys_of(&sec, {}),
                [&](const std::string& f, const py::handle& x) { set_number(s, sec, f, x); });
    }
  });
  validate(s);
  return s;
}

py::dict scene_to_dict(const Scene& s) {
  auto numbers = [&](const char* name) { return numbers_dict(s, *number_section(name)); };
  const py::dict own = numbers("");
  py::dict d;
  py::dict display = numbers("display");
  display["black_scaling"] = name_of(kBlackScalings, s.display.black_scaling);
  d["display"] = display;
  d["viewer"] = numbers("viewer");
  py::dict camera;
  camera["position"] = s.camera.position ? py::object(list3(*s.camera.position)) : py::none();
  for (const auto& [key, value] : numbers("camera")) camera[key] = value;
  camera["viewport_height_px"] =
      s.camera.viewport_height_px ? py::object(py::int_(*s.camera.viewport_height_px)) : py::none();
  d["camera"] = camera;
  if (const auto* dl = std::get_if<DirectionalLight>(&s.light))
    d["light"] = py::dict(py::arg("type") = "directional", py::arg("direction") = list3(dl->direction),
                          py::arg("energy") = dl->energy);
  else {
    const auto& pl = std::get<PointLight>(s.light);
    d["light"] =
        py::dict(py::arg("type") = "point", py::arg("position") = list3(pl.position), py::arg("energy") = pl.energy);
  }
  d["shading"] = name_of(kShadings, s.shading);
  d["cell_bands"] = own["cell_bands"];
  d["method"] = name_of(kMethods, s.method);
  d["f_min"] = own["f_min"];
  d["regularity_frequency"] = own["regularity_frequency"];
  d["csf"] = numbers("csf");
  py::dict masking = numbers("masking");
  masking["log_base"] = name_of(kLogBases, s.masking.log_base);
  d["masking"] = masking;
  for (const char* name : {"psychometric", "flat_csf", "flat_masking"}) d[name] = numbers(name);
  return d;
}

// Domain checks of the vectorized model functions: a typed error instead of NaN.
void require_all(const py::array_t<double>& a, bool (*ok)(double), const char* what) {
  const auto n = a.size();
  const double* p = a.data();
  for (py::ssize_t i = 0; i < n; ++i)
    if (!ok(p[i]))
      throw InvalidInput(std::string(what) + ", got " + std::to_string(p[i]) + " at index " + std::to_string(i));
}
bool positive(double x) { return std::isfinite(x) && x > 0; }
bool positive_or_inf(double x) { return x > 0; }  // false for NaN
bool non_negative(double x) { return std::isfinite(x) && x >= 0; }
bool finite(double x) { return std::isfinite(x); }
py::array_t<double> dense(const py::array_t<double>& a) {
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
}

}  // namespace

Scene scene_or_default(const py::object& d) { return d.is_none() ? Scene{} : scene_from_dict(d.cast<py::dict>()); }

void bind_model(py::module_& m) {
  m.def(
      "scene_defaults", []() { return scene_to_dict(Scene{}); },
      "The default scene as a dict: the paper's setup, from the C++ structs (the one source of the defaults).");
  m.def(
      "point_light_defaults",
      []() {
        const PointLight p;
        return py::dict(py::arg("type") = "point", py::arg("position") = list3(p.position),
                        py::arg("energy") = p.energy);
      },
      "The C++ PointLight's defaults.");
  m.def(
      "validate_scene", [](const py::dict& d) { return scene_to_dict(scene_from_dict(d)); }, py::arg("scene"),
      "Complete a (partial) scene dict with the defaults and validate it; raises InputError.");
  m.def(
      "view_geometry",
      [](const Mesh& mesh, const py::object& scene) {
        const ViewGeometry g = view_geometry(scene_or_default(scene), mesh);
        return py::dict(py::arg("camera_position") = list3(g.camera_position), py::arg("tan_half_fov") = g.tan_half_fov,
                        py::arg("viewport_height_px") = g.viewport_height_px, py::arg("ppcm") = g.ppcm,
                        py::arg("d_1deg") = g.d_1deg, py::arg("ppd") = g.ppd, py::arg("f_min") = g.f_min,
                        py::arg("f_nyquist") = g.f_nyquist);
      },
      py::arg("mesh"), py::arg("scene") = py::none(), "Derived viewing geometry (MODEL_NOTES §3).");
  m.def(
      "scene_luminance",
      [](const Mesh& mesh, const py::object& scene) {
        const Luminance L = scene_luminance(scene_or_default(scene), mesh);
        return py::dict(py::arg("effective_energy") = L.energy, py::arg("energy_capped") = L.capped,
                        py::arg("global_luminance") = L.global, py::arg("black_luminance") = L.black);
      },
      py::arg("mesh"), py::arg("scene") = py::none(),
      "The scene's luminance levels on `mesh` (MODEL_NOTES §1, §4), as analyze() records them: the effective\n"
      "energy E (capped at 1), l = L_peak · E and the displayed black (Display.black_scaling), in cd/m².");
  m.def(
      "camera_facing_faces",
      [](const Mesh& mesh, const py::object& scene) {
        const std::vector<std::uint8_t> seen = camera_facing_faces(mesh, view_geometry(scene_or_default(scene), mesh));
        return py::array_t<bool>(static_cast<py::ssize_t>(seen.size()), reinterpret_cast<const bool*>(seen.data()));
      },
      py::arg("mesh"), py::arg("scene") = py::none(),
      "(M,) bool: the faces whose front the scene's camera sees ((camera - centroid) · n_f > 0); what\n"
      "unseen_faces='ignore' leaves out of the JND.");

  py::class_<FaceAnalysis> fa(m, "FaceAnalysis", "Per-face results of analyze(); arrays are read-only views.");
  vector_property(fa, "contrast", &FaceAnalysis::contrast, "Michelson contrast c.");
  vector_property(fa, "luminance_max", &FaceAnalysis::luminance_max,
                  "Displayed luminance at the brightest point (cd/m²).");
  vector_property(fa, "luminance_min", &FaceAnalysis::luminance_min,
                  "Displayed luminance at the darkest point (cd/m²).");
  vector_property(fa, "frequency", &FaceAnalysis::frequency, "Spatial frequency (cpd); NaN where c = 0.");
  vector_property(fa, "regularity", &FaceAnalysis::regularity, "Visual regularity r (Eq. 12).");
  vector_property(fa, "normalized_contrast", &FaceAnalysis::normalized_contrast, "c · csf(f, l).");
  vector_property(fa, "contrast_threshold", &FaceAnalysis::threshold,
                  "Contrast threshold T (Eq. 14), a contrast (JndResult.threshold is a distance); NaN where c = 0.");
  deprecated_alias(fa, "threshold", "contrast_threshold");
  vector_property(fa, "degenerate", &FaceAnalysis::degenerate,
                  "(M,) zero-area faces and faces whose extremes came from the sampling fallback.", true);
  matrix_property(fa, "brightest", &FaceAnalysis::brightest, "(M, 3) brightest point of each face.");
  matrix_property(fa, "darkest", &FaceAnalysis::darkest, "(M, 3) darkest point of each face.");
  fa.def_readonly("global_luminance", &FaceAnalysis::global_luminance, "l = L_peak · E (cd/m²).")
      .def_readonly("black_luminance", &FaceAnalysis::black_luminance,
                    "The displayed black (cd/m²): Display.black_luminance, times E under black_scaling='with_light'.")
      .def_readonly("effective_energy", &FaceAnalysis::effective_energy)
      .def_readonly("energy_capped", &FaceAnalysis::energy_capped)
      .def_readonly("n_degenerate", &FaceAnalysis::n_degenerate)
      .def_readonly("seconds", &FaceAnalysis::seconds, "Wall time of the C++ computation.")
      .def("__len__", [](const FaceAnalysis& a) { return a.contrast.size(); })
      .def(py::pickle(
          [](const FaceAnalysis& a) {
            return py::make_tuple(a.contrast, a.brightest, a.darkest, a.luminance_max, a.luminance_min, a.frequency,
                                  a.regularity, a.normalized_contrast, a.threshold, a.degenerate, a.global_luminance,
                                  a.effective_energy, a.energy_capped, a.n_degenerate, a.seconds, a.black_luminance);
          },
          [](const py::tuple& t) {
            if (t.size() != 16) throw InvalidInput("FaceAnalysis: bad pickled state");
            FaceAnalysis a;
            a.contrast = t[0].cast<Eigen::VectorXd>();
            a.brightest = t[1].cast<RowMatrixX3d>();
            a.darkest = t[2].cast<RowMatrixX3d>();
            a.luminance_max = t[3].cast<Eigen::VectorXd>();
            a.luminance_min = t[4].cast<Eigen::VectorXd>();
            a.frequency = t[5].cast<Eigen::VectorXd>();
            a.regularity = t[6].cast<Eigen::VectorXd>();
            a.normalized_contrast = t[7].cast<Eigen::VectorXd>();
            a.threshold = t[8].cast<Eigen::VectorXd>();
            a.degenerate = t[9].cast<Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1>>();
            a.global_luminance = t[10].cast<double>();
            a.effective_energy = t[11].cast<double>();
            a.energy_capped = t[12].cast<bool>();
            a.n_degenerate = t[13].cast<std::size_t>();
            a.seconds = t[14].cast<double>();
            a.black_luminance = t[15].cast<double>();
            return a;
          }))
      .def("__repr__", [](const FaceAnalysis& a) {
        return "<jndmesh.FaceAnalysis: " + std::to_string(a.contrast.size()) +
               " faces, l = " + std::to_string(a.global_luminance) + " cd/m², " + std::to_string(a.n_degenerate) +
               " degenerate>";
      });

  py::class_<EdgeAnalysis> ea(m, "EdgeAnalysis",
                              "Per-edge results of the flat-shaded model; arrays are read-only views.");
  vector_property(ea, "contrast", &EdgeAnalysis::contrast, "Contrast between the edge's two faces.");
  vector_property(ea, "frequency", &EdgeAnalysis::frequency, "Spatial frequency (cpd); NaN where c = 0.");
  vector_property(ea, "normalized_contrast", &EdgeAnalysis::normalized_contrast, "c · csf(f).");
  vector_property(ea, "contrast_threshold", &EdgeAnalysis::threshold,
                  "Contrast threshold (the flat model's, a contrast); NaN where c = 0.");
  deprecated_alias(ea, "threshold", "contrast_threshold");
  matrix_property(ea, "edges", &EdgeAnalysis::edges, "(E, 2) vertex indices of each interior edge.");
  matrix_property(ea, "faces", &EdgeAnalysis::faces, "(E, 2) the two faces of each edge.");
  ea.def_readonly("global_luminance", &EdgeAnalysis::global_luminance, "l = L_peak · E (cd/m²).")
      .def_readonly("black_luminance", &EdgeAnalysis::black_luminance,
                    "The displayed black (cd/m²): Display.black_luminance, times E under black_scaling='with_light'.")
      .def_readonly("effective_energy", &EdgeAnalysis::effective_energy)
      .def_readonly("energy_capped", &EdgeAnalysis::energy_capped)
      .def_readonly("seconds", &EdgeAnalysis::seconds, "Wall time of the C++ computation.")
      .def("__len__", [](const EdgeAnalysis& a) { return a.contrast.size(); })
      .def(py::pickle(
          [](const EdgeAnalysis& a) {
            return py::make_tuple(a.edges, a.faces, a.contrast, a.frequency, a.normalized_contrast, a.threshold,
                                  a.global_luminance, a.effective_energy, a.energy_capped, a.seconds,
                                  a.black_luminance);
          },
          [](const py::tuple& t) {
            if (t.size() != 11) throw InvalidInput("EdgeAnalysis: bad pickled state");
            EdgeAnalysis a;
            a.edges = t[0].cast<RowMatrixX2i>();
            a.faces = t[1].cast<RowMatrixX2i>();
            a.contrast = t[2].cast<Eigen::VectorXd>();
            a.frequency = t[3].cast<Eigen::VectorXd>();
            a.normalized_contrast = t[4].cast<Eigen::VectorXd>();
            a.threshold = t[5].cast<Eigen::VectorXd>();
            a.global_luminance = t[6].cast<double>();
            a.effective_energy = t[7].cast<double>();
            a.energy_capped = t[8].cast<bool>();
            a.seconds = t[9].cast<double>();
            a.black_luminance = t[10].cast<double>();
            return a;
          }))
      .def("__repr__", [](const EdgeAnalysis& a) {
        return "<jndmesh.EdgeAnalysis: " + std::to_string(a.contrast.size()) + " edges>";
      });

  m.def(
      "analyze_faces",
      [](const Mesh& mesh, const py::object& scene) {
        const Scene s = scene_or_default(scene);
        py::gil_scoped_release release;
        return std::make_unique<FaceAnalysis>(analyze(mesh, s));
      },
      py::arg("mesh"), py::arg("scene") = py::none());
  m.def(
      "analyze_edges",
      [](const Mesh& mesh, const py::object& scene) {
        const Scene s = scene_or_default(scene);
        py::gil_scoped_release release;
        return std::make_unique<EdgeAnalysis>(analyze_flat(mesh, s));
      },
      py::arg("mesh"), py::arg("scene") = py::none());

  // Vectorized model functions (NumPy broadcasting), with the scene's parameters.
  m.def(
      "csf",
      [](py::array_t<double> f, py::array_t<double> l, const py::object& scene) {
        f = dense(f), l = dense(l);
        require_all(f, non_negative, "csf: frequencies must be finite and >= 0");
        require_all(l, positive, "csf: luminances must be finite and > 0");
        const BartenCSF p = scene_or_default(scene).csf;
        return py::vectorize([p](double f, double l) { return csf(f, l, p); })(f, l);
      },
      py::arg("f"), py::arg("l"), py::arg("scene") = py::none());
  m.def(
      "csf_flat",
      [](py::array_t<double> f, const py::object& scene) {
        f = dense(f);
        require_all(f, non_negative, "csf_flat: frequencies must be finite and >= 0");
        const SakrisonCSF p = scene_or_default(scene).flat_csf;
        return py::vectorize([p](double f) { return csf_flat(f, p); })(f);
      },
      py::arg("f"), py::arg("scene") = py::none());
  m.def(
      "csf_peak",
      [](double l, const py::object& scene) {
        if (!positive(l))
          throw InvalidInput("csf_peak: the luminance must be finite and > 0, got " + std::to_string(l));
        const CSFPeak p = csf_peak(l, scene_or_default(scene).csf);
        return py::make_tuple(p.frequency, p.sensitivity);
      },
      py::arg("l"), py::arg("scene") = py::none());
  m.def(
      "masking_slope",
      [](py::array_t<double> r, const py::object& scene) {
        r = dense(r);
        require_all(r, non_negative, "masking_slope: regularity must be finite and >= 0");
        const Masking p = scene_or_default(scene).masking;
        return py::vectorize([p](double r) { return masking_slope(r, p); })(r);
      },
      py::arg("r"), py::arg("scene") = py::none());
  m.def(
      "discrimination",
      [](py::array_t<double> c, py::array_t<double> r, const py::object& scene) {
        c = dense(c), r = dense(r);
        require_all(c, non_negative, "discrimination: normalized contrast must be finite and >= 0");
        require_all(r, non_negative, "discrimination: regularity must be finite and >= 0");
        const Masking p = scene_or_default(scene).masking;
        return py::vectorize([p](double c, double r) { return discrimination(c, r, p); })(c, r);
      },
      py::arg("c"), py::arg("r"), py::arg("scene") = py::none());
  m.def(
      "threshold",
      [](py::array_t<double> c, py::array_t<double> f, py::array_t<double> l, py::array_t<double> r,
         const py::object& scene) {
        c = dense(c), f = dense(f), l = dense(l), r = dense(r);
        require_all(c, non_negative, "threshold: contrast must be finite and >= 0");
        require_all(f, positive, "threshold: frequencies must be finite and > 0");
        require_all(l, positive, "threshold: luminances must be finite and > 0");
        require_all(r, non_negative, "threshold: regularity must be finite and >= 0");
        const Scene s = scene_or_default(scene);
        return py::vectorize([s](double c, double f, double l, double r) {
          return threshold(c, f, l, r, s.csf, s.masking);
        })(c, f, l, r);
      },
      py::arg("c"), py::arg("f"), py::arg("l"), py::arg("r"), py::arg("scene") = py::none());
  m.def(
      "detection_probability",
      [](py::array_t<double> dc, py::array_t<double> T, const py::object& scene) {
        dc = dense(dc), T = dense(T);
        require_all(dc, finite, "detection_probability: contrast changes must be finite");
        require_all(T, positive_or_inf, "detection_probability: thresholds must be > 0 (inf allowed)");
        const Psychometric p = scene_or_default(scene).psychometric;
        return py::vectorize([p](double dc, double T) { return detection_probability(dc, T, p); })(dc, T);
      },
      py::arg("dc"), py::arg("T"), py::arg("scene") = py::none());
  m.def(
      "threshold_flat",
      [](py::array_t<double> c, py::array_t<double> f, const py::object& scene) {
        c = dense(c), f = dense(f);
        require_all(c, non_negative, "threshold_flat: contrast must be finite and >= 0");
        require_all(f, positive, "threshold_flat: frequencies must be finite and > 0");
        const Scene s = scene_or_default(scene);
        return py::vectorize([s](double c, double f) { return threshold_flat(c, f, s.flat_csf, s.flat_masking); })(c,
                                                                                                                   f);
      },
      py::arg("c"), py::arg("f"), py::arg("scene") = py::none());

  // Single-face extremes, for tests and for users who study one face.
  m.def(
      "face_extremes",
      [](const Mesh& mesh, Eigen::Index f, const py::object& scene) {
        if (f < 0 || f >= static_cast<Eigen::Index>(mesh.n_faces())) throw IndexOutOfRange("face index out of range");
        const FaceExtremes e = face_extremes(mesh, scene_or_default(scene), f);
        return py::dict(py::arg("y_max") = e.y_max, py::arg("y_min") = e.y_min, py::arg("b_max") = list3(e.b_max),
                        py::arg("b_min") = list3(e.b_min), py::arg("degenerate") = e.degenerate);
      },
      py::arg("mesh"), py::arg("face"), py::arg("scene") = py::none(),
      "Cosines (max(0, n·l)) and barycentrics of the brightest and darkest points of one face.");
  m.def(
      "extremes",
      [](const Eigen::Matrix3d& N, const Eigen::Vector3d& light, const std::string& kind, const py::object& P) {
        if (!N.allFinite() || !light.allFinite()) throw InvalidInput("extremes: normals and light must be finite");
        Eigen::Matrix3d Nu = N;
        for (int k = 0; k < 3; ++k) {
          if (!(N.col(k).norm() > 0)) throw InvalidInput("extremes: a vertex normal (column) is zero");
          Nu.col(k).normalize();
        }
        if (kind == "point" && P.is_none()) throw InvalidInput("extremes: kind='point' needs the vertex positions");
        const Eigen::Matrix3d& N_ = Nu;
        FaceExtremes e;
        if (kind == "exact")
          e = extremes_exact(N_, light.normalized());
        else if (kind == "gnomonic")
          e = extremes_gnomonic(N_, light.normalized());
        else if (kind == "point")
          e = extremes_point(N_, P.cast<Eigen::Matrix3d>(), light);
        else
          throw InvalidInput("kind must be 'exact', 'gnomonic' or 'point'");
        return py::dict(py::arg("y_max") = e.y_max, py::arg("y_min") = e.y_min, py::arg("b_max") = list3(e.b_max),
                        py::arg("b_min") = list3(e.b_min), py::arg("degenerate") = e.degenerate);
      },
      py::arg("normals"), py::arg("light"), py::arg("kind") = "exact", py::arg("positions") = py::none(),
      "Extremes for one face given its vertex normals as the columns of a 3x3 matrix (and positions for a point "
      "light).");
}

}  // namespace jndmesh_bindings
