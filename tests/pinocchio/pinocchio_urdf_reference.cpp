// pinocchio_urdf_reference: Pinocchio's answers for a URDF file, as JSON, for test_pinocchio_urdf.
//
//   pinocchio_urdf_reference REQUEST.json REPLY.json
//
// A separate process on purpose: Pinocchio's compiled URDF parser (libpinocchio_parsers.so) links the pin wheel's
// own urdfdom (liburdfdom_model.so.6, console_bridge), unidyn::urdf links Debian's (liburdfdom_model.so.3.0, and a
// console_bridge with the same soname as the wheel's): two urdfdom versions in one process would interpose each
// other's symbols. This executable links Pinocchio only (no unidyn, no Debian urdfdom), is compiled with the
// default flags (the wheel's libraries use 16-byte Eigen alignment: no -march=native here) and reports the shared
// objects it loaded so that the caller can check which urdfdom it used.
//
// Request (numbers in PINOCCHIO's conventions):
//   {"urdf": "/path/robot.urdf",
//    "base": "fixed" | "free-floating",            // free-floating: JointModelFreeFlyer named root_joint
//    "quantities": ["placements", ...],            // optional; default: the kinematic ones (placements to com)
//    "frame_types": ["BODY", ...],                 // optional; frames the per-frame quantities cover (default BODY)
//    "gravity": [3],                               // optional; model.gravity.linear() (world). The dynamics
//                                                  // quantities below require it: no silent (0, 0, -9.81) default
//    "inertias": [{"joint": name, "mass", "lever": [3], "inertia": [[3] x 3] (about the COM)}, ...],
//                                                  // optional; replace model.inertias[joint] before anything is
//                                                  // computed (the caller's repaired inertias, LoadOptions::inertia)
//    "samples": [{"q": [nq], "v": [nv], "a": [nv],
//                 "tau": [nv],                     // for aba, aba_fext
//                 "fext": [[6] x njoints]}, ...]}  // for rnea_fext, aba_fext: one force per joint (universe
//                                                  // first, unused), in the joint's LOCAL frame, [f; n]
// Per-sample quantities (each frame of the requested types, in frame-id order):
//   placements     "oMf": {"translation": [3], "rotation": [[3] x 3]}
//   jacobians      "J_local", "J_local_world_aligned": 6 x nv, rows [v; ω] (Pinocchio's order), Pinocchio's columns
//                  (computeJointJacobians + updateFramePlacements + getFrameJacobian)
//   velocities     "v_local", "v_local_world_aligned": {"linear": [3], "angular": [3]} (getFrameVelocity)
//   accelerations  "a_local" (spatial, getFrameAcceleration LOCAL), "a_classical_local_world_aligned"
//                  (getFrameClassicalAcceleration LOCAL_WORLD_ALIGNED): classical acceleration of the frame
//                  origin in world axes; both from forwardKinematics(q, v, a)
//   com            "com": {"pinocchio": data.com[0], "mass": data.mass[0] (centerOfMass: model.inertias[0], the
//                  bodies welded to the universe, left out), "all_bodies": with model.inertias[0] added back}
// Dynamics (per sample; generalized vectors and M in Pinocchio's velocity order, free-flyer [f; n] / [v; ω] first):
//   rnea           "rnea": [nv], rnea(q, v, a)
//   rnea_fext      "rnea_fext": [nv], rnea(q, v, a, fext)
//   aba            "aba": [nv], aba(q, v, tau) (q̈ of the free-flyer: derivative of the LOCAL twist components)
//   aba_fext       "aba_fext": [nv], aba(q, v, tau, fext)
//   crba           "crba": nv x nv, crba(q) with its strictly lower triangle filled from the upper one (crba
//                  fills the upper triangle only)
//   nle            "nle": [nv], nonLinearEffects(q, v)
//   generalized_gravity  "generalized_gravity": [nv], computeGeneralizedGravity(q)
//   momentum       "momentum": {"hg": {"linear", "angular"} (computeCentroidalMomentum(q, v): about "com", world
//                  axes), "com": data.com[0] (the moving bodies' COM: model.inertias[0] left out, it does not move),
//                  "about_origin": {"linear": p, "angular": k_G + com × p}, the total spatial momentum in world
//                  coordinates about the world origin}
//   kinetic_energy "kinetic_energy": computeKineticEnergy(q, v)
//   potential_energy  "potential_energy": {"pinocchio": computePotentialEnergy(q) = −Σ_{joints ≥ 1} m g·c (zero
//                  at the world origin), "all_bodies": minus m₀ g·c₀ of model.inertias[0] too}
// Every sample's reply echoes the q, v, a (and tau) it read ("q", "v", "a", "tau"), so that the caller can check
// that the numbers crossed the JSON boundary unchanged (nlohmann::json prints the shortest round-tripping decimal).
//
// Reply: {"pinocchio_version", "urdf", "base", "gravity": [3] (model.gravity.linear()), "loaded_libraries": [paths],
//         "model": {"name", "nq", "nv", "njoints", "nframes", "total_mass" (sum of model.inertias, universe
//                   included), "neutral": [nq],
//                   "joints": [{"id", "name", "type" (shortname), "parent", "idx_q", "idx_v", "nq", "nv",
//                               "inertia": {"mass", "lever", "inertia" (about the COM)}}]  (id 0 = universe),
//                   "frames": [{"id", "name", "type", "parent_joint", "parent_joint_name", "parent_frame",
//                               "placement" (in the parent joint's frame)}]},
//         "samples": [{"q", "v", "a", "frames": [{"id", "name", <per-frame quantities>}], <per-sample quantities>}]}
// Errors: a message on stderr and exit status 1 (2 for bad usage).
//
// Extending: add a function to `sampleQuantities()` below. It receives the model, a Data, the sample as read (q, v,
// a, tau and fext when given, and any further field the request gives) and the per-frame output objects, and
// writes its results into the sample's reply. Keep numbers in Pinocchio's conventions and state them in the key or
// in this header.

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/centroidal.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/energy.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <link.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <exception>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using nlohmann::json;
using Eigen::VectorXd;
using PinModel = pinocchio::Model;
using PinData = pinocchio::Data;

[[noreturn]] void fail(const std::string& msg) { throw std::runtime_error(msg); }

// ---- JSON <-> Eigen, Pinocchio ----------------------------------------------------------------------------

template <typename Derived>
json vec(const Eigen::MatrixBase<Derived>& x) {
  json a = json::array();
  for (Eigen::Index i = 0; i < x.size(); ++i) a.push_back(double(x[i]));
  return a;
}

template <typename Derived>
json mat(const Eigen::MatrixBase<Derived>& m) {  // array of rows
  json rows = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) rows.push_back(vec(m.row(r).transpose()));
  return rows;
}

json se3(const pinocchio::SE3& X) { return {{"translation", vec(X.translation())}, {"rotation", mat(X.rotation())}}; }

json motion(const pinocchio::Motion& m) { return {{"linear", vec(m.linear())}, {"angular", vec(m.angular())}}; }

json inertia(const pinocchio::Inertia& I) {
  return {{"mass", I.mass()}, {"lever", vec(I.lever())}, {"inertia", mat(I.inertia().matrix())}};
}

VectorXd readArray(const json& a, Eigen::Index size, const std::string& what) {
  if (!a.is_array()) fail(what + ": not an array");
  if (static_cast<Eigen::Index>(a.size()) != size)
    fail(what + ": has " + std::to_string(a.size()) + " entries, the model needs " + std::to_string(size));
  VectorXd x(size);
  for (Eigen::Index i = 0; i < size; ++i) {
    const json& e = a[static_cast<size_t>(i)];
    if (!e.is_number()) fail(what + "[" + std::to_string(i) + "]: not a number");
    x[i] = e.get<double>();
  }
  return x;
}

VectorXd readVector(const json& sample, const char* key, Eigen::Index size, size_t index) {
  const std::string what = "sample " + std::to_string(index) + ", \"" + key + "\"";
  if (!sample.contains(key)) fail(what + ": missing");
  return readArray(sample.at(key), size, what);
}

const char* frameTypeName(pinocchio::FrameType t) {
  switch (t) {
    case pinocchio::OP_FRAME: return "OP_FRAME";
    case pinocchio::JOINT: return "JOINT";
    case pinocchio::FIXED_JOINT: return "FIXED_JOINT";
    case pinocchio::BODY: return "BODY";
    case pinocchio::SENSOR: return "SENSOR";
  }
  return "UNKNOWN";
}

pinocchio::FrameType frameTypeFromName(const std::string& s) {
  for (pinocchio::FrameType t : {pinocchio::OP_FRAME, pinocchio::JOINT, pinocchio::FIXED_JOINT, pinocchio::BODY,
                                 pinocchio::SENSOR})
    if (s == frameTypeName(t)) return t;
  fail("unknown frame type \"" + s + "\" (OP_FRAME, JOINT, FIXED_JOINT, BODY, SENSOR)");
}

// Every shared object of this process (dl_iterate_phdr), so the caller can see which urdfdom was used.
json loadedLibraries() {
  std::vector<std::string> libs;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* out) {
        if (info->dlpi_name && info->dlpi_name[0]) static_cast<std::vector<std::string>*>(out)->push_back(info->dlpi_name);
        return 0;
      },
      &libs);
  return libs;
}

// ---- the model ---------------------------------------------------------------------------------------------

json describeModel(const PinModel& model) {
  json joints = json::array();
  double total_mass = 0.0;
  for (pinocchio::JointIndex j = 0; j < static_cast<pinocchio::JointIndex>(model.njoints); ++j) {
    total_mass += model.inertias[j].mass();
    json jt = {{"id", j},
               {"name", model.names[j]},
               {"parent", j == 0 ? -1 : static_cast<long>(model.parents[j])},
               {"inertia", inertia(model.inertias[j])}};
    if (j == 0) {
      jt["type"] = "universe";
      jt["idx_q"] = 0;
      jt["idx_v"] = 0;
      jt["nq"] = 0;
      jt["nv"] = 0;
    } else {
      jt["type"] = model.joints[j].shortname();
      jt["idx_q"] = model.joints[j].idx_q();
      jt["idx_v"] = model.joints[j].idx_v();
      jt["nq"] = model.joints[j].nq();
      jt["nv"] = model.joints[j].nv();
    }
    joints.push_back(jt);
  }
  json frames = json::array();
  for (pinocchio::FrameIndex f = 0; f < static_cast<pinocchio::FrameIndex>(model.nframes); ++f) {
    const pinocchio::Frame& fr = model.frames[f];
    frames.push_back({{"id", f},
                      {"name", fr.name},
                      {"type", frameTypeName(fr.type)},
                      {"parent_joint", fr.parentJoint},
                      {"parent_joint_name", model.names[fr.parentJoint]},
                      {"parent_frame", fr.parentFrame},
                      {"placement", se3(fr.placement)}});
  }
  return {{"name", model.name},
          {"nq", model.nq},
          {"nv", model.nv},
          {"njoints", model.njoints},
          {"nframes", model.nframes},
          {"total_mass", total_mass},
          {"neutral", vec(pinocchio::neutral(model))},
          {"joints", joints},
          {"frames", frames}};
}

// ---- per-sample quantities ---------------------------------------------------------------------------------

struct Sample {
  const json& in;  // the request's sample (any extra fields are there)
  size_t index;
  VectorXd q, v, a;
  bool has_tau = false;
  VectorXd tau;
  bool has_fext = false;
  std::vector<pinocchio::Force> fext;  // per joint, LOCAL
  bool has_gravity = false;            // the request set model.gravity
};

void requireGravity(const Sample& s, const char* quantity) {
  if (!s.has_gravity)
    fail(std::string("request: quantity \"") + quantity + "\" depends on gravity: give \"gravity\" explicitly");
}
const VectorXd& requireTau(const Sample& s, const char* quantity) {
  if (!s.has_tau) fail("sample " + std::to_string(s.index) + ": \"tau\" missing (needed by \"" + quantity + "\")");
  return s.tau;
}
const std::vector<pinocchio::Force>& requireFext(const Sample& s, const char* quantity) {
  if (!s.has_fext) fail("sample " + std::to_string(s.index) + ": \"fext\" missing (needed by \"" + quantity + "\")");
  return s.fext;
}

// "fext": one [f; n] 6-vector per joint (njoints of them, the universe's first).
std::vector<pinocchio::Force> readForces(const json& sample, int njoints, size_t index) {
  const std::string what = "sample " + std::to_string(index) + ", \"fext\"";
  const json& a = sample.at("fext");
  if (!a.is_array() || static_cast<int>(a.size()) != njoints)
    fail(what + ": needs one entry per joint (" + std::to_string(njoints) + ", the universe's first)");
  std::vector<pinocchio::Force> f;
  for (size_t j = 0; j < a.size(); ++j) {
    const VectorXd x = readArray(a[j], 6, what + "[" + std::to_string(j) + "]");
    f.emplace_back(x.head<3>(), x.tail<3>());
  }
  return f;
}

// The mass matrix with its strictly lower triangle filled from the upper one (crba fills the upper only).
Eigen::MatrixXd symmetrisedUpper(const Eigen::MatrixXd& M) {
  Eigen::MatrixXd S = M;
  S.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
  return S;
}

struct FrameOut {
  pinocchio::FrameIndex id;
  json* out;
};

using SampleQuantity = std::function<void(const PinModel&, PinData&, const Sample&, std::vector<FrameOut>&, json&)>;

// Name → computation, in the order they run. Each one computes what it needs from scratch (no reliance on an
// earlier quantity having filled `data`).
const std::vector<std::pair<std::string, SampleQuantity>>& sampleQuantities() {
  using pinocchio::LOCAL;
  using pinocchio::LOCAL_WORLD_ALIGNED;
  static const std::vector<std::pair<std::string, SampleQuantity>> q = {
      {"placements",
       [](const PinModel& m, PinData& d, const Sample& s, std::vector<FrameOut>& frames, json&) {
         pinocchio::forwardKinematics(m, d, s.q);
         pinocchio::updateFramePlacements(m, d);
         for (FrameOut& f : frames) (*f.out)["oMf"] = se3(d.oMf[f.id]);
       }},
      {"jacobians",
       [](const PinModel& m, PinData& d, const Sample& s, std::vector<FrameOut>& frames, json&) {
         pinocchio::computeJointJacobians(m, d, s.q);
         pinocchio::updateFramePlacements(m, d);
         PinData::Matrix6x J(6, m.nv);
         for (FrameOut& f : frames) {
           J.setZero();
           pinocchio::getFrameJacobian(m, d, f.id, LOCAL, J);
           (*f.out)["J_local"] = mat(J);
           J.setZero();
           pinocchio::getFrameJacobian(m, d, f.id, LOCAL_WORLD_ALIGNED, J);
           (*f.out)["J_local_world_aligned"] = mat(J);
         }
       }},
      {"velocities",
       [](const PinModel& m, PinData& d, const Sample& s, std::vector<FrameOut>& frames, json&) {
         pinocchio::forwardKinematics(m, d, s.q, s.v);
         pinocchio::updateFramePlacements(m, d);
         for (FrameOut& f : frames) {
           (*f.out)["v_local"] = motion(pinocchio::getFrameVelocity(m, d, f.id, LOCAL));
           (*f.out)["v_local_world_aligned"] = motion(pinocchio::getFrameVelocity(m, d, f.id, LOCAL_WORLD_ALIGNED));
         }
       }},
      {"accelerations",
       [](const PinModel& m, PinData& d, const Sample& s, std::vector<FrameOut>& frames, json&) {
         pinocchio::forwardKinematics(m, d, s.q, s.v, s.a);
         pinocchio::updateFramePlacements(m, d);
         for (FrameOut& f : frames) {
           (*f.out)["a_local"] = motion(pinocchio::getFrameAcceleration(m, d, f.id, LOCAL));
           (*f.out)["a_classical_local_world_aligned"] =
               motion(pinocchio::getFrameClassicalAcceleration(m, d, f.id, LOCAL_WORLD_ALIGNED));
         }
       }},
      {"com",
       [](const PinModel& m, PinData& d, const Sample& s, std::vector<FrameOut>&, json& out) {
         const Eigen::Vector3d c = pinocchio::centerOfMass(m, d, s.q, false);
         const double m_moving = d.mass[0], m0 = m.inertias[0].mass();
         // model.inertias[0] sits at the universe's identity placement
         const Eigen::Vector3d all = (m_moving * c + m0 * m.inertias[0].lever()) / (m_moving + m0);
         out["com"] = {{"pinocchio", vec(c)}, {"mass", m_moving}, {"all_bodies", vec(all)}};
       }},
      // ---- dynamics
      {"rnea",
       [](const PinModel& m, PinData& d, const Sample& s, std::vector<FrameOut>&, json& out) {
         requireGravity(s, "rnea");
         out["rnea"] = vec(pinocchio::rnea(m, d, s.q, s.v, s.a));
       }},
      {"rnea_fext",
       [](const PinModel& m, PinData& d, const Sample& s, std::vector<FrameOut>&, json& out) {
         requireGravity(s, "rnea_fext");
         out["rnea_fext"] = vec(pinocchio::rnea(m, d, s.q, s.v, s.a, requireFext(s, "rnea_fext")));
       }},
      {"aba",
       [](const PinModel& m, PinData& d, const Sample& s, std::vector<FrameOut>&, json& out) {
         requireGravity(s, "aba");
         out["aba"] = vec(pinocchio::aba(m, d, s.q, s.v, requireTau(s, "aba")));
       }},
      {"aba_fext",
       [](const PinModel& m, PinData& d, const Sample& s, std::vector<FrameOut>&, json& out) {
         requireGravity(s, "aba_fext");
         out["aba_fext"] =
             vec(pinocchio::aba(m, d, s.q, s.v, requireTau(s, "aba_fext"), requireFext(s, "aba_fext")));
       }},
      {"crba",
       [](const PinModel& m, PinData& d, const Sample& s, std::vector<FrameOut>&, json& out) {
         out["crba"] = mat(symmetrisedUpper(pinocchio::crba(m, d, s.q)));
       }},
      {"nle",
       [](const PinModel& m, PinData& d, const Sample& s, std::vector<FrameOut>&, json& out) {
         requireGravity(s, "nle");
         out["nle"] = vec(pinocchio::nonLinearEffects(m, d, s.q, s.v));
       }},
      {"generalized_gravity",
       [](const PinModel& m, PinData& d, const Sample& s, std::vector<FrameOut>&, json& out) {
         requireGravity(s, "generalized_gravity");
         out["generalized_gravity"] = vec(pinocchio::computeGeneralizedGravity(m, d, s.q));
       }},
      {"momentum",
       [](const PinModel& m, PinData& d, const Sample& s, std::vector<FrameOut>&, json& out) {
         const pinocchio::Force hg = pinocchio::computeCentroidalMomentum(m, d, s.q, s.v);
         const Eigen::Vector3d c = d.com[0], p = hg.linear();
         const Eigen::Vector3d k_origin = hg.angular() + c.cross(p);
         out["momentum"] = {{"hg", {{"linear", vec(hg.linear())}, {"angular", vec(hg.angular())}}},
                            {"com", vec(c)},
                            {"about_origin", {{"linear", vec(p)}, {"angular", vec(k_origin)}}}};
       }},
      {"kinetic_energy",
       [](const PinModel& m, PinData& d, const Sample& s, std::vector<FrameOut>&, json& out) {
         out["kinetic_energy"] = pinocchio::computeKineticEnergy(m, d, s.q, s.v);
       }},
      {"potential_energy",
       [](const PinModel& m, PinData& d, const Sample& s, std::vector<FrameOut>&, json& out) {
         requireGravity(s, "potential_energy");
         const double U = pinocchio::computePotentialEnergy(m, d, s.q);
         // model.inertias[0] sits at the universe's identity placement
         const double U0 = -m.inertias[0].mass() * m.gravity.linear().dot(m.inertias[0].lever());
         out["potential_energy"] = {{"pinocchio", U}, {"all_bodies", U + U0}};
       }},
  };
  return q;
}

json run(const json& req) {
  if (!req.is_object()) fail("the request is not a JSON object");
  if (!req.contains("urdf") || !req.at("urdf").is_string()) fail("request: \"urdf\" (a file path) missing");
  const std::string path = req.at("urdf").get<std::string>();
  const std::string base = req.value("base", std::string("fixed"));

  PinModel model;
  if (base == "fixed") pinocchio::urdf::buildModel(path, model);
  else if (base == "free-floating") pinocchio::urdf::buildModel(path, pinocchio::JointModelFreeFlyer(), model);
  else fail("request: \"base\" must be \"fixed\" or \"free-floating\", got \"" + base + "\"");
  if (req.contains("inertias")) {
    for (const json& in : req.at("inertias")) {
      const std::string name = in.at("joint").get<std::string>();
      if (!model.existJointName(name)) fail("request: \"inertias\": no joint named \"" + name + "\"");
      Eigen::Matrix3d I;
      for (int r = 0; r < 3; ++r) I.row(r) = readArray(in.at("inertia").at(static_cast<size_t>(r)), 3, "inertia row").transpose();
      model.inertias[model.getJointId(name)] =
          pinocchio::Inertia(in.at("mass").get<double>(), readArray(in.at("lever"), 3, "lever"), I);
    }
  }
  bool has_gravity = false;
  if (req.contains("gravity")) {
    const VectorXd g = readArray(req.at("gravity"), 3, "request: \"gravity\"");
    model.gravity = pinocchio::Motion(g, Eigen::Vector3d::Zero());
    has_gravity = true;
  }
  PinData data(model);

  // which quantities, which frames
  const auto& known = sampleQuantities();
  std::vector<const std::pair<std::string, SampleQuantity>*> wanted;
  if (req.contains("quantities")) {
    for (const json& n : req.at("quantities")) {
      const std::string name = n.get<std::string>();
      const std::pair<std::string, SampleQuantity>* found = nullptr;
      for (const auto& k : known)
        if (k.first == name) found = &k;
      if (!found) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k.first;
        fail("request: unknown quantity \"" + name + "\" (known: " + list + ")");
      }
      wanted.push_back(found);
    }
  } else {
    for (const auto& k : known)  // the kinematic quantities, which need no gravity, tau or fext
      if (k.first == "placements" || k.first == "jacobians" || k.first == "velocities" || k.first == "accelerations" ||
          k.first == "com")
        wanted.push_back(&k);
  }
  int frame_mask = 0;
  if (req.contains("frame_types")) {
    for (const json& t : req.at("frame_types")) frame_mask |= frameTypeFromName(t.get<std::string>());
  } else {
    frame_mask = pinocchio::BODY;
  }

  json reply = {{"pinocchio_version", PINOCCHIO_VERSION},
                {"urdf", path},
                {"base", base},
                {"gravity", vec(model.gravity.linear())},
                {"loaded_libraries", loadedLibraries()},
                {"model", describeModel(model)}};

  json samples = json::array();
  const json empty = json::array();
  const json& in_samples = req.contains("samples") ? req.at("samples") : empty;
  for (size_t k = 0; k < in_samples.size(); ++k) {
    const json& in = in_samples[k];
    if (!in.is_object()) fail("sample " + std::to_string(k) + ": not an object");
    Sample s{in, k, readVector(in, "q", model.nq, k), VectorXd::Zero(model.nv), VectorXd::Zero(model.nv),
             /*has_tau=*/false, VectorXd(), /*has_fext=*/false, {}, has_gravity};
    if (in.contains("v")) s.v = readVector(in, "v", model.nv, k);
    if (in.contains("a")) s.a = readVector(in, "a", model.nv, k);
    if (in.contains("tau")) {
      s.tau = readVector(in, "tau", model.nv, k);
      s.has_tau = true;
    }
    if (in.contains("fext")) {
      s.fext = readForces(in, model.njoints, k);
      s.has_fext = true;
    }
    if (!pinocchio::isNormalized(model, s.q, 1e-12))
      fail("sample " + std::to_string(k) + ": q is not normalised (a quaternion or a (cos, sin) pair)");
    json out = {{"q", vec(s.q)}, {"v", vec(s.v)}, {"a", vec(s.a)}};
    if (s.has_tau) out["tau"] = vec(s.tau);
    json frames_out = json::array();
    for (pinocchio::FrameIndex f = 0; f < static_cast<pinocchio::FrameIndex>(model.nframes); ++f)
      if (model.frames[f].type & frame_mask) frames_out.push_back({{"id", f}, {"name", model.frames[f].name}});
    std::vector<FrameOut> frames;
    for (json& fo : frames_out) frames.push_back({fo.at("id").get<pinocchio::FrameIndex>(), &fo});
    for (const auto* qty : wanted) qty->second(model, data, s, frames, out);
    out["frames"] = std::move(frames_out);
    samples.push_back(std::move(out));
  }
  reply["samples"] = std::move(samples);
  return reply;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: " << argv[0] << " REQUEST.json REPLY.json\n";
    return 2;
  }
  try {
    std::ifstream in(argv[1]);
    if (!in) fail(std::string("cannot open ") + argv[1]);
    const json req = json::parse(in);
    const json reply = run(req);
    const std::string tmp = std::string(argv[2]) + ".part";
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) fail("cannot write " + tmp);
      out << reply.dump() << "\n";
      out.close();
      if (!out) fail("cannot write " + tmp);
    }
    if (std::rename(tmp.c_str(), argv[2]) != 0) fail("cannot rename " + tmp + " to " + argv[2]);
  } catch (const std::exception& e) {
    std::cerr << "pinocchio_urdf_reference: " << argv[1] << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}
