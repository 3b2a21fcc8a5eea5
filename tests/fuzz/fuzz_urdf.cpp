// libFuzzer target: URDF text → unidyn::urdf::loadModelFromString → a little kinematics on the model.
//
// Input layout: byte 0 selects the base mode, (byte0 − '0') mod 5 → fixed, mobile (planar), free-floating,
// free-flying, flexible (so a seed file reads "0<?xml ..." for a fixed base); the remaining bytes are the URDF.
//
// Expected outcomes: a model, or unidyn::ModelError (UrdfError derives from it). Anything else is a bug and
// aborts with a message: any other exception, a sanitizer report, a non-finite kinematics result of a loaded
// model, or integrate(q0, difference(q0, q1)) not returning to q1.
//
// Build: scripts/fuzz-urdf.sh (clang, -DUNIDYN_FUZZ=ON, its own build-fuzz/ directory).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <random>
#include <string>

#include "unidyn/algorithm/jacobian.hpp"
#include "unidyn/io/urdf.hpp"
#include "unidyn/model/configuration.hpp"

namespace {

using namespace unidyn;
using S = double;

[[noreturn]] void bug(const std::string& what) {
  std::fprintf(stderr, "fuzz_urdf: BUG: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

template <typename Derived>
void requireFinite(const Eigen::MatrixBase<Derived>& m, const std::string& what) {
  if (!m.allFinite()) bug(what + " is not finite");
}

void requireFinite(const Transform<S>& X, const std::string& what) {
  requireFinite(X.E, what + " rotation");
  requireFinite(X.r, what + " translation");
}

// Placements, frame placements and every frame's Jacobian (both reference frames) at q.
void kinematicsAt(const Model<S>& m, Data<S>& d, const VectorX<S>& q, const std::string& at) {
  requireFinite(q, "q (" + at + ")");
  forwardKinematics(m, d, q);
  for (Index i = 0; i < m.bodies(); ++i) requireFinite(d.X_world[i], "X_world of body '" + m.bodyName(i) + "' (" + at + ")");
  updateFramePlacements(m, d);
  for (Index f = 0; f < m.frames(); ++f) {
    const std::string fn = "frame '" + m.frame(f).name + "' (" + at + ")";
    requireFinite(d.X_world_frame[f], "placement of " + fn);
    for (ReferenceFrame rf : {ReferenceFrame::Local, ReferenceFrame::WorldAligned}) {
      frameJacobian(m, d, f, rf, d.J);
      requireFinite(d.J, std::string(rf == ReferenceFrame::Local ? "local" : "world-aligned") + " Jacobian of " + fn);
    }
  }
}

void exercise(const Model<S>& m, uint64_t seed) {
  Data<S> d(m);
  const VectorX<S> q0 = neutral(m);
  kinematicsAt(m, d, q0, "neutral");
  std::mt19937_64 rng(seed);
  const VectorX<S> q1 = randomConfiguration(m, rng);
  kinematicsAt(m, d, q1, "random");
  const VectorX<S> v = difference(m, q0, q1);
  requireFinite(v, "difference(q0, q1)");
  const VectorX<S> q2 = integrate(m, q0, v);
  requireFinite(q2, "integrate(q0, difference(q0, q1))");
  if (!isNormalized(m, q2, 1e-9)) bug("integrate(q0, difference(q0, q1)) has a quaternion of non-unit norm");
  // round trip, in the tangent space at q1 (quaternions compared as rotations)
  const VectorX<S> e = difference(m, q1, q2);
  const S scale = S(1) + (q1.size() ? q1.cwiseAbs().maxCoeff() : S(0));
  if (!(e.size() == 0 || e.cwiseAbs().maxCoeff() <= S(1e-6) * scale))
    bug("integrate(q0, difference(q0, q1)) != q1: error " + std::to_string(e.cwiseAbs().maxCoeff()));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const BaseMode modes[] = {BaseMode::Fixed, BaseMode::Mobile, BaseMode::FreeFloating, BaseMode::FreeFlying,
                                   BaseMode::Flexible};
  unidyn::urdf::LoadOptions opt;
  opt.base = modes[static_cast<uint8_t>(data[0] - '0') % 5];
  opt.warning = [](const std::string&) {};
  const std::string xml(reinterpret_cast<const char*>(data) + 1, size - 1);
  // a deterministic "random" configuration per input
  const uint64_t seed = std::hash<std::string>{}(xml);
  std::optional<Model<S>> m;
  try {
    m.emplace(unidyn::urdf::loadModelFromString(xml, opt, nullptr, "<fuzz>"));
  } catch (const ModelError&) {
    return 0;  // expected: a rejected URDF
  } catch (const std::exception& e) {
    bug(std::string("unexpected exception from the loader: ") + e.what());
  } catch (...) {
    bug("unexpected non-std exception from the loader");
  }
  try {
    exercise(*m, seed);
  } catch (const std::exception& e) {  // a loaded model must not make these throw, ModelError included
    bug(std::string("exception from the kinematics of a loaded model: ") + e.what());
  }
  return 0;
}
