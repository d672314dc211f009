// The fast search's edge-pair units (internal): flat shading, where a move of v turns the normals of v's
// faces and so changes the contrast of every edge of those faces (MODEL_NOTES §8). Under a light set of
// directional lights the pairs' state is kept in arrays and every step shades each face under all lights
// once (point 5 of jnd_fast.cpp's map).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "edge_pairs.hpp"
#include "jnd_fast.hpp"

namespace jndmesh::detail {

// A face of an affected edge: its normal moves where it is incident to v (normalize(A + t B)).
struct FlatFace {
  std::int32_t id;
  std::int8_t corner_v = -1;                                                 // the corner that is v (-1: none)
  Eigen::Matrix3d P0 = Eigen::Matrix3d::Zero();                              // initial positions
  Eigen::Vector3d A = Eigen::Vector3d::Zero(), B = Eigen::Vector3d::Zero();  // area vector at t = 0, its derivative
  double Q = 0.0;  // |B| / |A|: normalize(A + t B) turns by at most asin(t Q)
  std::uint32_t step = 0;
  Eigen::Vector3d n = Eigen::Vector3d::Zero();  // the face normal at that step
};

struct Pair {
  int f, g;  // indices into the units' faces
  std::int32_t opp_f, opp_g;
  double freq0;        // frequency of the initial pattern (light-independent)
  bool moves = false;  // v is opp_f or opp_g: the pattern, and its frequency, move with it
  // The flat CSF at the pattern (light-independent): before the move, and at the current step where
  // the pattern moves.
  double S0 = kNaN, S_t = kNaN;
  std::uint32_t S_step = 0;
};

class PairUnits final : public Units {
 public:
  PairUnits(const FastShared& shared, const Step& step, const VertexLights& lights);
  void start() override {}
  void setup(bool reuse) override;
  bool reusable() const override { return false; }  // every flat unit depends on the direction
  void on_step() override;
  bool scans_lights() const override { return scan_all_; }
  void scan(std::vector<double>& reached, std::vector<double>& upper) override;
  double evaluate(int j, bool margin, std::int32_t* face, bool* dark) override;

 private:
  void setup_lights();  // setup's unit loop under a light set of directional lights
  FlatFace& face_at_step(int i) {
    FlatFace& fc = faces_[static_cast<std::size_t>(i)];
    return fc.step == step_.index ? fc : update_face(fc);
  }
  FlatFace& update_face(FlatFace& fc);
  bool ignored(int i, bool dark) const {
    const Pair& p = pairs_[static_cast<std::size_t>(i)];
    return ctx_.ignores_pair(faces_[static_cast<std::size_t>(p.f)].id, faces_[static_cast<std::size_t>(p.g)].id, dark);
  }
  // T = min(T(c0, f0), T(c0, f(t))) of pair i past its bound (Eq. 14, MODEL_NOTES §8), the one after
  // the move only where it matters (dc below kappa T0, or `always`); the CSF values kept per pair.
  // c0 and T0 are the unit's (T0 NaN until computed here).
  double threshold_after(int i, double c0, double& T0, double c, double dc, bool always);
  // evaluate's reach test under a light set: every pair's contrast change first, without branches, then
  // the units past their bounds in select's order.
  double reach(int j);

  const FastShared& sh_;
  const Mesh& mesh_;
  const bool scan_all_;  // a light set of directional lights: the state below, and scan
  std::vector<FlatFace> faces_;
  std::vector<Pair> pairs_;
  std::vector<EdgeFaces> edges_;  // scratch
  // Light sets: the units' state, pair-major (a pair's lights contiguous: c0, kappa T_lb, t_lb (+inf
  // where ignored), T_lb, T0 lazily, both faces unlit), and the reach test's c0, kappa T_lb and t_lb
  // light-major (a light's pairs contiguous).
  struct SetState {
    std::vector<double> c0, kT, t_lb, T_lb, T0;
    std::vector<unsigned char> dark;
    std::vector<double> lm_c0, lm_kT, lm_t_lb;
  } set_;
  // Light sets: the faces' normals at the current step as arrays (on_step updates the moving ones), each
  // face's shading under every light, and the pairs' faces.
  struct FaceArrays {
    std::vector<double> nx, ny, nz, cos;
    std::vector<int> pair_f, pair_g;
  } arrays_;
  // One pair's values under every light (scan), and every pair's under one light (reach).
  struct Scratch {
    std::vector<double> A, c, dc;
    std::vector<unsigned char> pass;
    std::vector<double> reach_y, reach_c, reach_dc;
    std::vector<unsigned char> reach_pass;
  } scratch_;
};

}  // namespace jndmesh::detail
