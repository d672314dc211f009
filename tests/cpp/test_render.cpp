// The rasterizer (render.hpp): every pixel's shading lies within its face's analytic extremes
// (MODEL_NOTES §2, the same shade() as the contrast), the image is neither blank nor full, and it does
// not depend on the thread count.
#include <cmath>

#include "helpers.hpp"

TEST_CASE("rendered shading stays within each face's exact extremes", "[render]") {
  const jndmesh::Mesh m = jndmesh::read_mesh(testing::sample_mesh());
  jndmesh::Scene s;
  s.light = jndmesh::DirectionalLight{Eigen::Vector3d(0.5, 0.4, 0.8), 1.0};
  jndmesh::RenderOptions o;
  o.width = 640;
  o.height = 480;
  const jndmesh::RenderImage img = jndmesh::render(m, s, o);
  REQUIRE(img.shading.size() == 640u * 480u);
  std::size_t seen = 0, outside = 0;
  for (std::size_t p = 0; p < img.shading.size(); ++p) {
    const std::int32_t f = img.face[p];
    if (f < 0) {
      CHECK(std::isnan(img.shading[p]));
      continue;
    }
    ++seen;
    const jndmesh::FaceExtremes e = jndmesh::face_extremes(m, s, f);
    if (img.shading[p] < e.y_min - 2e-6 || img.shading[p] > e.y_max + 2e-6) ++outside;
  }
  CHECK(seen > img.shading.size() / 50);
  CHECK(seen < img.shading.size());
  CHECK(outside == 0);
  jndmesh::set_num_threads(1);
  const jndmesh::RenderImage one = jndmesh::render(m, s, o);
  jndmesh::set_num_threads(0);
  CHECK(one.face == img.face);
  o.width = 0;
  o.height = 100000;
  CHECK_THROWS_AS(jndmesh::render(m, s, o), jndmesh::InvalidInput);
}
