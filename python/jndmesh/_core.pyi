"""
jndmesh compiled core (C++17, OpenMesh, Eigen, OpenMP). Use the `jndmesh` package.
"""
from __future__ import annotations
import collections.abc
from jndmesh import Cancelled
from jndmesh import Error
from jndmesh import InputError
from jndmesh import InputIndexError
from jndmesh import MeshIOError
from jndmesh import OutOfMemoryError
import numpy
import numpy.typing
import os
import typing
__all__: list[str] = ['Adjacency', 'Cancelled', 'EdgeAnalysis', 'Error', 'FaceAnalysis', 'InputError', 'InputIndexError', 'JndResult', 'Mesh', 'MeshIOError', 'OutOfMemoryError', 'adaptive_subdivide', 'analyze_edges', 'analyze_faces', 'angle_deficit', 'available_memory', 'band_axis', 'band_reference_angle', 'camera_facing_faces', 'check_jnd_settings', 'csf', 'csf_flat', 'csf_peak', 'detection_probability', 'discrimination', 'displacement_probabilities', 'displacement_probability', 'extremes', 'face_extremes', 'has_openmp', 'jnd', 'jnd_defaults', 'jnd_many', 'light_directions', 'light_set_defaults', 'masking_slope', 'minkowski_score', 'normalized_contrast', 'num_threads', 'point_light_defaults', 'quadric_decimate', 'refinement_directions', 'render', 'require_memory', 'roughness', 'roughness_defaults', 'scene_defaults', 'scene_luminance', 'set_num_threads', 'simplify', 'simplify_defaults', 'subdivision_defaults', 'supported_extensions', 'threshold', 'threshold_flat', 'validate_scene', 'view_geometry', 'visibility']
class Adjacency:
    """
    Neighbourhood table in compressed sparse rows: row ``i`` is ``indices[offsets[i]:offsets[i + 1]]``,
    ascending. ``offsets`` and ``indices`` are read-only int32 views of C++ storage.
    """
    def __getitem__(self, i: typing.SupportsInt | typing.SupportsIndex) -> numpy.ndarray:
        """
        Row i as a read-only int32 view.
        """
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def indices(self) -> numpy.ndarray:
        ...
    @property
    def offsets(self) -> numpy.ndarray:
        ...
class Mesh:
    """
    An immutable triangle mesh (OpenMesh array kernel, double precision) with its area-weighted
    normals, bounding box and neighbourhood tables computed once.
    
    ``Mesh(vertices, faces)`` takes an (N, 3) float32/float64 array and an (M, 3) integer array (int32,
    int64, uint32, ...) in any memory layout, read in place (no intermediate copy). Vertex and face order
    are kept. Raises InputError (a ValueError) for a wrong shape or dtype, an empty mesh, NaN/inf
    coordinates, a face repeating a vertex or non-manifold topology, and InputIndexError (an IndexError)
    for a face index outside [0, N). Array attributes are read-only NumPy views of the C++ storage.
    """
    @staticmethod
    def from_trimesh(mesh: typing.Any) -> Mesh:
        """
        Build from any object with `vertices` and `faces` arrays (trimesh.Trimesh, and the like).
        """
    @staticmethod
    def load(path: os.PathLike | str | bytes, triangulate: bool = True) -> Mesh:
        """
        Read a mesh file (OBJ, OFF, PLY ascii/binary, STL ascii/binary, OM; chosen by extension).
        Polygons are split into triangle fans around their first vertex unless ``triangulate=False``, which
        rejects them. Raises MeshIOError (an OSError) for a missing, unreadable, truncated or unparsable
        file, and InputError/InputIndexError (message prefixed by the path) for invalid content.
        OBJ, OFF, PLY and STL coordinates pass through OpenMesh in single precision; OM keeps doubles.
        """
    def __getstate__(self) -> tuple[typing.Any, typing.Any]:
        ...
    def __init__(self, vertices: typing.Any, faces: typing.Any) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def save(self, path: os.PathLike | str | bytes, binary: typing.Any = None) -> None:
        """
        Write the mesh (format by extension). ``binary=None`` writes PLY, STL and OM in binary and OBJ, OFF
        as text. The file is written to a temporary name and renamed: an error never leaves a partial file.
        """
    def statistics(self) -> dict:
        """
        Counts and sizes: vertices, faces, edges, boundary edges, area, ...
        """
    @property
    def bounds(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (2, 3) array: minimum and maximum corner of the bounding box (a new array).
        """
    @property
    def diagonal(self) -> float:
        """
        Length of the bounding-box diagonal (the scene scale D of MODEL_NOTES).
        """
    @property
    def face_adjacency(self) -> typing.Any:
        """
        Deprecated alias of triangle_triangle_adjacency.
        """
    @property
    def face_areas(self) -> numpy.ndarray:
        """
        (M,) face areas; read-only view.
        """
    @property
    def face_normals(self) -> numpy.ndarray:
        """
        (M, 3) unit face normals, right-hand rule (zero for a zero-area face); read-only view.
        """
    @property
    def faces(self) -> numpy.ndarray:
        """
        (M, 3) int32 vertex indices, in input order and orientation (read-only view).
        """
    @property
    def n_faces(self) -> int:
        ...
    @property
    def n_vertices(self) -> int:
        ...
    @property
    def triangle_triangle_adjacency(self) -> numpy.ndarray:
        """
        (M, 3) int32, libigl's triangle_triangle_adjacency layout: entry (f, i) is the face across edge (F[f, i], F[f, (i + 1) % 3]), -1 on a boundary.
        """
    @property
    def two_ring_faces(self) -> Adjacency:
        """
        Faces incident to each vertex or to one of its one-ring vertices (Adjacency).
        """
    @property
    def vertex_faces(self) -> Adjacency:
        """
        One-ring faces of each vertex (Adjacency).
        """
    @property
    def vertex_neighbors(self) -> Adjacency:
        """
        One-ring vertices of each vertex (Adjacency).
        """
    @property
    def vertex_normals(self) -> numpy.ndarray:
        """
        (N, 3) area-weighted unit vertex normals (zero for an isolated vertex); read-only view.
        """
    @property
    def vertices(self) -> numpy.ndarray:
        """
        (N, 3) float64 positions: a read-only view of OpenMesh's point storage.
        """
class FaceAnalysis:
    """
    Per-face results of analyze(); arrays are read-only views.
    """
    def __getstate__(self) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.uint8], "[m, 1]"], float, float, bool, int, float, float]:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    @property
    def black_luminance(self) -> float:
        """
        The displayed black (cd/m²): Display.black_luminance, times E under black_scaling='with_light'.
        """
    @property
    def brightest(self) -> numpy.ndarray:
        """
        (M, 3) brightest point of each face.
        """
    @property
    def contrast(self) -> typing.Any:
        """
        Michelson contrast c.
        """
    @property
    def contrast_threshold(self) -> typing.Any:
        """
        Contrast threshold T (Eq. 14), a contrast (JndResult.threshold is a distance); NaN where c = 0.
        """
    @property
    def darkest(self) -> numpy.ndarray:
        """
        (M, 3) darkest point of each face.
        """
    @property
    def degenerate(self) -> typing.Any:
        """
        (M,) zero-area faces and faces whose extremes came from the sampling fallback.
        """
    @property
    def effective_energy(self) -> float:
        ...
    @property
    def energy_capped(self) -> bool:
        ...
    @property
    def frequency(self) -> typing.Any:
        """
        Spatial frequency (cpd); NaN where c = 0.
        """
    @property
    def global_luminance(self) -> float:
        """
        l = L_peak · E (cd/m²).
        """
    @property
    def luminance_max(self) -> typing.Any:
        """
        Displayed luminance at the brightest point (cd/m²).
        """
    @property
    def luminance_min(self) -> typing.Any:
        """
        Displayed luminance at the darkest point (cd/m²).
        """
    @property
    def n_degenerate(self) -> int:
        ...
    @property
    def normalized_contrast(self) -> typing.Any:
        """
        c · csf(f, l).
        """
    @property
    def regularity(self) -> typing.Any:
        """
        Visual regularity r (Eq. 12).
        """
    @property
    def seconds(self) -> float:
        """
        Wall time of the C++ computation.
        """
    @property
    def threshold(self) -> typing.Any:
        """
        Deprecated alias of contrast_threshold.
        """
class EdgeAnalysis:
    """
    Per-edge results of the flat-shaded model; arrays are read-only views.
    """
    def __getstate__(self) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.int32], "[m, 2]"], typing.Annotated[numpy.typing.NDArray[numpy.int32], "[m, 2]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], float, float, bool, float, float]:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    @property
    def black_luminance(self) -> float:
        """
        The displayed black (cd/m²): Display.black_luminance, times E under black_scaling='with_light'.
        """
    @property
    def contrast(self) -> typing.Any:
        """
        Contrast between the edge's two faces.
        """
    @property
    def contrast_threshold(self) -> typing.Any:
        """
        Contrast threshold (the flat model's, a contrast); NaN where c = 0.
        """
    @property
    def edges(self) -> numpy.ndarray:
        """
        (E, 2) vertex indices of each interior edge.
        """
    @property
    def effective_energy(self) -> float:
        ...
    @property
    def energy_capped(self) -> bool:
        ...
    @property
    def faces(self) -> numpy.ndarray:
        """
        (E, 2) the two faces of each edge.
        """
    @property
    def frequency(self) -> typing.Any:
        """
        Spatial frequency (cpd); NaN where c = 0.
        """
    @property
    def global_luminance(self) -> float:
        """
        l = L_peak · E (cd/m²).
        """
    @property
    def normalized_contrast(self) -> typing.Any:
        """
        c · csf(f).
        """
    @property
    def seconds(self) -> float:
        """
        Wall time of the C++ computation.
        """
    @property
    def threshold(self) -> typing.Any:
        """
        Deprecated alias of contrast_threshold.
        """
class JndResult:
    """
    Per-vertex JND thresholds; arrays are read-only views.
    """
    def __getstate__(self) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.uint8], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.int32], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.uint8], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.int32], "[m, 1]"], float, bool, int, float]:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    @property
    def decided_by_dark_face(self) -> typing.Any:
        """
        True where the deciding face was fully unlit before the move (MODEL_NOTES §7).
        """
    @property
    def deciding_face(self) -> typing.Any:
        """
        The face whose probability crossed tau (-1 when saturated).
        """
    @property
    def evaluations(self) -> int:
        """
        Probability evaluations spent (one per light and search step), summed over the vertices.
        """
    @property
    def light_index(self) -> typing.Any:
        """
        Index in the light set of the light that gave the minimum (0: the scene's light; -1 if saturated).
        """
    @property
    def saturated(self) -> typing.Any:
        """
        True where no displacement up to the scan's end (0.1 D by default) reached tau (threshold = that end).
        """
    @property
    def search(self) -> str:
        """
        The search that produced it: 'fast' or 'reference'.
        """
    @property
    def seconds(self) -> float:
        ...
    @property
    def tau(self) -> float:
        ...
    @property
    def threshold(self) -> typing.Any:
        """
        Smallest visible displacement per vertex, in scene units.
        """
def adaptive_subdivide(mesh: Mesh, scene: typing.Any, criterion: str, max_faces: typing.SupportsInt | typing.SupportsIndex, max_rounds: typing.SupportsInt | typing.SupportsIndex, alpha: typing.SupportsFloat | typing.SupportsIndex, contour_pixels: typing.SupportsFloat | typing.SupportsIndex, min_pixels: typing.SupportsFloat | typing.SupportsIndex, progress: typing.Any, unseen_faces: str = 'ignore') -> dict:
    """
    Perceptually adaptive subdivision (paper §5.3, Eq. 20); see jndmesh.adaptive_subdivide.
    """
def analyze_edges(mesh: Mesh, scene: typing.Any = None) -> EdgeAnalysis:
    ...
def analyze_faces(mesh: Mesh, scene: typing.Any = None) -> FaceAnalysis:
    ...
def angle_deficit(mesh: Mesh) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    Per-vertex angle deficit: 2 pi - sum of corner angles (pi - sum on the boundary).
    """
def available_memory() -> int:
    """
    Bytes this process can still allocate: the smallest of the system's MemAvailable, the cgroup's limit less its usage, RLIMIT_AS/RLIMIT_DATA less the mapped size, and $JNDMESH_MEMORY_LIMIT less the resident set (2**64 - 1 where none is known).
    """
def band_axis(mesh: Mesh, vertex: typing.SupportsInt | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], float]:
    """
    The grazing band's axis for the vertex (unit) and its reference angle: the vertex normal and band_reference_angle, or, where that angle is a right angle or more, the axis and half-angle of the smallest cone holding the two-ring's vertex normals (where narrower).
    """
def band_reference_angle(mesh: Mesh, vertex: typing.SupportsInt | typing.SupportsIndex) -> float:
    """
    The largest angle between the vertex's normal and its two-ring's vertex normals (the grazing band's phi_max = pi/2 - it).
    """
def camera_facing_faces(mesh: Mesh, scene: typing.Any = None) -> numpy.typing.NDArray[numpy.bool]:
    """
    (M,) bool: the faces whose front the scene's camera sees ((camera - centroid) · n_f > 0); what
    unseen_faces='ignore' leaves out of the JND.
    """
def check_jnd_settings(settings: typing.Any) -> None:
    """
    InputError naming the first setting of the dict (JndSettings.to_dict()) out of its range.
    """
def csf(f: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], l: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], scene: typing.Any = None) -> typing.Any:
    ...
def csf_flat(f: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], scene: typing.Any = None) -> typing.Any:
    ...
def csf_peak(l: typing.SupportsFloat | typing.SupportsIndex, scene: typing.Any = None) -> tuple[float, float]:
    ...
def detection_probability(dc: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], T: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], scene: typing.Any = None) -> typing.Any:
    ...
def discrimination(c: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], r: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], scene: typing.Any = None) -> typing.Any:
    ...
def displacement_probabilities(mesh: Mesh, displacements: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], scene: typing.Any = None, settings: typing.Any = None) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    Per-vertex detection probability of each vertex's own displacement, moved alone (settings: tau unused).
    """
def displacement_probability(mesh: Mesh, vertex: typing.SupportsInt | typing.SupportsIndex, direction: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], t: typing.SupportsFloat | typing.SupportsIndex, scene: typing.Any = None, settings: typing.Any = None) -> tuple[float, int]:
    """
    (p, face): detection probability of moving one vertex by t along direction, and the deciding face.
    """
def extremes(normals: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], light: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], kind: str = 'exact', positions: typing.Any = None) -> dict:
    """
    Extremes for one face given its vertex normals as the columns of a 3x3 matrix (and positions for a point light).
    """
def face_extremes(mesh: Mesh, face: typing.SupportsInt | typing.SupportsIndex, scene: typing.Any = None) -> dict:
    """
    Cosines (max(0, n·l)) and barycentrics of the brightest and darkest points of one face.
    """
def has_openmp() -> bool:
    """
    True when the core was built with OpenMP.
    """
def jnd(mesh: Mesh, scene: typing.Any = None, directions: typing.Any = None, settings: typing.Any = None, progress: typing.Any = None, vertices: typing.Any = None) -> JndResult:
    """
    JND profile (MODEL_NOTES §7) under `settings` (JndSettings.to_dict(); None: the defaults), of every vertex or of
    the listed ``vertices`` only.
    """
def jnd_many(mesh: Mesh, scene: typing.Any = None, directions: collections.abc.Sequence[typing.Any] = [], settings: typing.Any = None, progress: typing.Any = None, vertices: typing.Any = None) -> list:
    """
    JND profiles along several direction fields at once (None: the vertex normals), one result per field; the
    fast search shares each vertex's direction-independent state between them.
    """
def light_directions(lights: typing.Any, normal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], reference_angle: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
    """
    The light set's directions around a unit axis (rows): a vertex normal, or for a grazing band its band_axis; reference_angle: band_axis's angle (the grazing band's phi_max = pi/2 - it).
    """
def masking_slope(r: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], scene: typing.Any = None) -> typing.Any:
    ...
def minkowski_score(theta: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], p: typing.SupportsFloat | typing.SupportsIndex = 2.0) -> float:
    """
    S = (mean theta^p)^(1/p) (Eq. 19), overflow-free.
    """
def normalized_contrast(vertices: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 3]"], faces: typing.Annotated[numpy.typing.ArrayLike, numpy.int32, "[m, 3]"], scene: typing.Any, reference: Mesh, normals: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 3]"] | None = None) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    Per-face c · csf(f, l) with the given vertex normals (None: area-weighted), camera and luminance fixed by `reference`.
    """
def num_threads() -> int:
    """
    Number of threads jndmesh's parallel loops use (OpenMP's default unless set).
    """
def point_light_defaults() -> dict:
    """
    The C++ PointLight's defaults.
    """
def quadric_decimate(mesh: Mesh, target_faces: typing.SupportsInt | typing.SupportsIndex, max_normal_deviation_deg: typing.SupportsFloat | typing.SupportsIndex) -> dict:
    """
    Plain quadric-error decimation (OpenMesh ModQuadricT) to target_faces.
    """
def refinement_directions(normal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], best: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], n_set: typing.SupportsInt | typing.SupportsIndex, refine: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
    """
    A grazing band's refinement lights (rows) around its best light: light_index n_set + k is row k.
    """
def render(mesh: Mesh, scene: typing.Any, width: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex, normals: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 3]"] | None = None, frame: bool = False) -> dict:
    """
    Z-buffer rendering as the model sees the mesh: per-pixel shading, face and barycentrics (frame: the field of view narrowed to the mesh, for pictures).
    """
def require_memory(nbytes: typing.SupportsInt | typing.SupportsIndex, what: str) -> None:
    """
    Raise OutOfMemoryError naming `what` when `nbytes` exceed available_memory().
    """
def roughness(mesh: Mesh, min_half_weight: typing.SupportsFloat | typing.SupportsIndex = 0.001, max_half_weight: typing.SupportsFloat | typing.SupportsIndex = 1000.0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    Per-vertex local roughness of [WTM12] (MODEL_NOTES §9).
    """
def scene_defaults() -> dict:
    """
    The default scene as a dict: the paper's setup, from the C++ structs (the one source of the defaults).
    """
def scene_luminance(mesh: Mesh, scene: typing.Any = None) -> dict:
    """
    The scene's luminance levels on `mesh` (MODEL_NOTES §1, §4), as analyze() records them: the effective
    energy E (capped at 1), l = L_peak · E and the displayed black (Display.black_scaling), in cd/m².
    """
def set_num_threads(n: typing.Any) -> None:
    """
    Set the thread count of jndmesh's parallel loops for the whole process (0: OpenMP's default). Results do not depend on it.
    """
def simplify(mesh: Mesh, jnd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], target_faces: typing.SupportsInt | typing.SupportsIndex, margin: typing.SupportsFloat | typing.SupportsIndex, max_normal_deviation_deg: typing.SupportsFloat | typing.SupportsIndex) -> dict:
    """
    Perceptual edge-collapse simplification under per-vertex JNDs; see jndmesh.simplify.
    """
def supported_extensions() -> list[str]:
    """
    File extensions Mesh.load and Mesh.save accept.
    """
def threshold(c: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], f: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], l: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], r: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], scene: typing.Any = None) -> typing.Any:
    ...
def threshold_flat(c: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], f: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], scene: typing.Any = None) -> typing.Any:
    ...
def validate_scene(scene: dict) -> dict:
    """
    Complete a (partial) scene dict with the defaults and validate it; raises InputError.
    """
def view_geometry(mesh: Mesh, scene: typing.Any = None) -> dict:
    """
    Derived viewing geometry (MODEL_NOTES §3).
    """
def visibility(mesh: Mesh, displaced: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], scene: typing.Any = None, settings: typing.Any = None, p: typing.SupportsFloat | typing.SupportsIndex = 2.0, progress: typing.Any = None) -> dict:
    """
    Eqs. 18-19: {theta, threshold, score, p} of moving the vertices to `displaced` (same connectivity).
    """
__version__: str = '0.1.0'
jnd_defaults: dict = {'tau': 0.95, 'dark_faces': 'count', 'unseen_faces': 'count', 'lights': None, 'search': 'fast', 'scan_start': 1e-06, 'scan_end': 0.1, 'bisection_tolerance': 0.0001}
light_set_defaults: dict = {'band': {'type': 'band', 'n': 64, 'lo': 0.8, 'hi': 0.85, 'refine': 8}, 'hemisphere': {'type': 'hemisphere', 'n': 64}}
roughness_defaults: dict = {'min_half_weight': 0.001, 'max_half_weight': 1000.0}
simplify_defaults: dict = {'margin': 1.0, 'max_normal_deviation_deg': 90.0}
subdivision_defaults: dict = {'max_rounds': 10, 'alpha': 0.75, 'contour_pixels': 1.0, 'min_pixels': 1.0}
