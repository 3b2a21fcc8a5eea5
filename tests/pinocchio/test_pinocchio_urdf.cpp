// Cross-check of unidyn's URDF import against Pinocchio's URDF parser, on robot descriptions no one here wrote:
// example-robot-data's Panda, Baxter, Talos (reduced) and UR5, each with a fixed and with a free-floating base, and
// Kinova for continuous joints (the four have none).
//
// Two processes (see tests/pinocchio/CMakeLists.txt): this test links unidyn::urdf (Debian's urdfdom) and never
// Pinocchio; Pinocchio's answers come from pinocchio_urdf_reference (the wheel's Pinocchio and urdfdom), through
// JSON files in the build directory. Each side's loaded shared objects are checked: one urdfdom per process.
//
// Per robot and base mode: one request without samples (Pinocchio's joints and frames, to map the conventions),
// then one with kSamples states (the first at the neutral configuration), and the comparison of
//   - nq, nv, total mass (1e-12 relative), joint order (unidyn's depth-first order must be Pinocchio's) and
//     widths, each joint's lumped inertia (mass, first moment, rotational inertia about the joint origin);
//   - frames: every Pinocchio BODY frame has a unidyn frame of the same name and vice versa (one per URDF link),
//     with the same parent joint and placement in it;
//   - at each state: every link frame's placement, LOCAL and LOCAL_WORLD_ALIGNED Jacobians, LOCAL and
//     world-aligned twists, LOCAL spatial and world-aligned classical accelerations, and the centre of mass,
//     to 1e-12 relative (max |unidyn − Pinocchio| / max(1, max |Pinocchio|));
//   - the dynamics (compareDynamics), with gravity zero and (0, 0, −9.81), at kDynamicsSamples random states
//     (q, v, q̈, τ, a wrench per body): rnea and aba, each also with external wrenches, crba, nonLinearEffects,
//     the generalized gravity, the total spatial momentum (world coordinates, about the origin) and the centroidal
//     one, kinetic and potential energy, the centre of mass, to 1e-9 relative (errors are ~1e-13);
//   - the reduced operators (compareReduced; Baxter, a dual-arm robot, free-floating, its grippers as the
//     end-effectors) at kSamples states: unidyn's reducedInertia (default partition: p the base's DoFs, a the
//     joints) against dense algebra on Pinocchio's crba M and frame Jacobians: M[p, p], M[p, a], M[a, a],
//     JD = M_bb^{-1} M_ba, the Schur complement M_aa − M_ba^T M_bb^{-1} M_ba, and each gripper's generalized
//     Jacobian J_q − J_b M_bb^{-1} M_ba from its LOCAL (ws.J) and LOCAL_WORLD_ALIGNED (generalizedJacobian) frame
//     Jacobian split into base (J_b) and joint (J_q) columns, to 1e-9 relative.
// Conversions (unidyn → Pinocchio), joints matched by NAME:
//   q   continuous joints (Pinocchio nq = 2): θ → (cos θ, sin θ); planar (x, y, θ) → (x, y, cos θ, sin θ);
//       free joints identical (p; quaternion x y z w); other joints identical
//   v   free joints [ω; v] → [v; ω] (both body frame / LOCAL); other joints identical, at Pinocchio's idx_v
//   spatial vectors and Jacobian rows [ω; v] ← [v; ω]; Jacobian columns through the same velocity mapping
//   τ, q̈   as v (a free base's τ[0:6] = [n; f] ← [f; n], base coordinates both); M: rows and columns
// Pinocchio's centerOfMass leaves out model.inertias[0] (links welded to the universe: a fixed base and what is
// fixed to it); the reference tool adds it back ("all_bodies"), as unidyn counts every body.
// The JSON numbers must cross unchanged: the reference echoes each state and the test compares bit for bit.
// UNIDYN_VERBOSE=1 prints every quantity's error; UNIDYN_KEEP_JSON=1 keeps the request and reply files.

#include <catch2/catch.hpp>

#include <link.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "unidyn/algorithm/aba.hpp"
#include "unidyn/algorithm/crba.hpp"
#include "unidyn/algorithm/energy.hpp"
#include "unidyn/algorithm/jacobian.hpp"
#include "unidyn/algorithm/kinematics.hpp"
#include "unidyn/algorithm/reduced.hpp"
#include "unidyn/algorithm/rnea.hpp"
#include "unidyn/io/urdf.hpp"
#include "unidyn/model/configuration.hpp"
#include "unidyn/model/data.hpp"

namespace {

using json = nlohmann::json;
using unidyn::Index;
using unidyn::JointType;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using UModel = unidyn::Model<double>;
using UData = unidyn::Data<double>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

constexpr double kTol = 1e-12;
constexpr int kSamples = 20;
constexpr double kTolDynamics = 1e-9;
constexpr int kDynamicsSamples = 100;
const Eigen::Vector3d kGravity(0.0, 0.0, -9.81);

template <typename A, typename B>
double relErr(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  const double scale = std::max(1.0, double(b.cwiseAbs().maxCoeff()));
  return double((a - b).cwiseAbs().maxCoeff()) / scale;
}

bool verbose() { return std::getenv("UNIDYN_VERBOSE") != nullptr; }

// ---- shared objects of a process -------------------------------------------------------------------------

std::vector<std::string> loadedLibraries() {
  std::vector<std::string> libs;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* out) {
        if (info->dlpi_name && info->dlpi_name[0]) static_cast<std::vector<std::string>*>(out)->push_back(info->dlpi_name);
        return 0;
      },
      &libs);
  return libs;
}

std::string canonical(const std::string& p) {
  std::error_code ec;
  const std::filesystem::path c = std::filesystem::weakly_canonical(p, ec);
  return ec ? p : c.string();
}

bool underPinocchioPrefix(const std::string& lib) {
  const std::string prefix = canonical(UNIDYN_PIN_PREFIX) + "/";
  return canonical(lib).compare(0, prefix.size(), prefix) == 0;
}

bool isUrdfdomOrConsoleBridge(const std::string& lib) {
  const std::string file = std::filesystem::path(lib).filename().string();
  return file.find("urdfdom") != std::string::npos || file.find("console_bridge") != std::string::npos;
}

// Every urdfdom / console_bridge object of `libs` must come from the wheel (pinocchio side) or not (unidyn side),
// and urdfdom_model must be there.
void checkOneUrdfdom(const std::vector<std::string>& libs, bool pinocchio_side, const std::string& who) {
  bool has_model = false;
  for (const std::string& lib : libs) {
    if (!isUrdfdomOrConsoleBridge(lib)) continue;
    if (lib.find("urdfdom_model") != std::string::npos) has_model = true;
    INFO(who << " loaded " << lib << (pinocchio_side ? " (expected only the wheel's, under " : " (expected none under ")
             << UNIDYN_PIN_PREFIX << ")");
    CHECK(underPinocchioPrefix(lib) == pinocchio_side);
  }
  INFO(who << ": no liburdfdom_model among its " << libs.size() << " shared objects");
  CHECK(has_model);
}

// ---- the reference process -------------------------------------------------------------------------------

std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The reference's reply to `request`. With `failure`, a reference that exits with an error (Pinocchio refuses the
// URDF) gives a null reply and its message in *failure instead of failing the test.
json callReference(const json& request, const std::string& tag, std::string* failure = nullptr) {
  const std::string stem = std::string(UNIDYN_PIN_WORK_DIR) + "/pinocchio_urdf_" + tag;
  const std::string req_path = stem + "_request.json", reply_path = stem + "_reply.json", err_path = stem + "_stderr.txt";
  {
    std::ofstream out(req_path, std::ios::binary | std::ios::trunc);
    REQUIRE(out);
    out << request.dump() << "\n";
    out.close();
    REQUIRE(out);
  }
  std::remove(reply_path.c_str());
  // Only the reference process gets the wheel's library directories (this one keeps Debian's urdfdom and
  // console_bridge); its build RPATH would do as well, the variable covers an installed or stripped build.
  const std::string cmd = "LD_LIBRARY_PATH=" + shellQuote(UNIDYN_PIN_LIBRARY_PATH) + "${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH} " +
                          shellQuote(UNIDYN_PIN_REFERENCE) + " " + shellQuote(req_path) + " " + shellQuote(reply_path) +
                          (failure ? " 2>" + shellQuote(err_path) : std::string());
  const int rc = std::system(cmd.c_str());
  INFO("command: " << cmd);
  if (failure && rc != 0) {
    std::ifstream err(err_path);
    std::ostringstream text;
    text << err.rdbuf();
    *failure = text.str();
    std::remove(err_path.c_str());
    std::remove(req_path.c_str());
    return json();
  }
  if (failure) std::remove(err_path.c_str());
  REQUIRE(rc == 0);
  std::ifstream in(reply_path, std::ios::binary);
  REQUIRE(in);
  json reply = json::parse(in);
  if (!std::getenv("UNIDYN_KEEP_JSON")) {
    std::remove(req_path.c_str());
    std::remove(reply_path.c_str());
  }
  return reply;
}

// ---- JSON → Eigen ----------------------------------------------------------------------------------------

VectorXd toVector(const json& a) {
  VectorXd x(static_cast<Index>(a.size()));
  for (size_t i = 0; i < a.size(); ++i) x[static_cast<Index>(i)] = a[i].get<double>();
  return x;
}

MatrixXd toMatrix(const json& rows) {
  const Index r = static_cast<Index>(rows.size()), c = r ? static_cast<Index>(rows[0].size()) : 0;
  MatrixXd m(r, c);
  for (Index i = 0; i < r; ++i) {
    REQUIRE(static_cast<Index>(rows[static_cast<size_t>(i)].size()) == c);
    m.row(i) = toVector(rows[static_cast<size_t>(i)]).transpose();
  }
  return m;
}

json toJson(const VectorXd& x) {
  json a = json::array();
  for (Index i = 0; i < x.size(); ++i) a.push_back(x[i]);
  return a;
}

// Pinocchio motion {"linear", "angular"} as a unidyn 6-vector [ω; v].
Vector6d toU(const json& m) {
  Vector6d x;
  x << toVector(m.at("angular")), toVector(m.at("linear"));
  return x;
}

// ---- the mapping between the two models ------------------------------------------------------------------

struct PinJoint {
  int id, idx_q, idx_v, nq, nv;
  std::string name, type;
  json inertia;
};

struct PinFrame {
  int id, parent_joint;
  std::string name;
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
};

struct Mapping {
  std::vector<PinJoint> pin_joints;  // by Pinocchio joint id (0 = universe)
  std::vector<int> joint_of_body;    // Pinocchio joint moving unidyn body i (0: welded to the universe)
  std::vector<Index> v_to_pin;       // unidyn velocity index → Pinocchio velocity index
  Index pin_nq = 0, pin_nv = 0;
};

bool isContinuous(const PinJoint& pj) {
  return pj.type.find("RUB") != std::string::npos || pj.type.find("RevoluteUnbounded") != std::string::npos;
}

// Joints by name; checks order and widths. Returns the mapping used by every later conversion.
Mapping mapJoints(const UModel& um, const json& pin_model, const std::string& name) {
  Mapping m;
  m.pin_nq = pin_model.at("nq").get<Index>();
  m.pin_nv = pin_model.at("nv").get<Index>();
  std::map<std::string, int> by_name;
  for (const json& j : pin_model.at("joints")) {
    PinJoint pj{j.at("id").get<int>(), j.at("idx_q").get<int>(), j.at("idx_v").get<int>(), j.at("nq").get<int>(),
                j.at("nv").get<int>(), j.at("name").get<std::string>(), j.at("type").get<std::string>(), j.at("inertia")};
    REQUIRE(pj.id == static_cast<int>(m.pin_joints.size()));
    by_name[pj.name] = pj.id;
    m.pin_joints.push_back(pj);
  }
  REQUIRE(m.pin_joints.size() >= 1);
  REQUIRE(m.pin_joints[0].name == "universe");

  // every unidyn joint with DoFs has a Pinocchio joint of its name, of the same width
  std::vector<std::string> u_order, p_order;
  m.joint_of_body.assign(static_cast<size_t>(um.bodies()), 0);
  Index continuous = 0, planar = 0;
  for (Index i = 0; i < um.bodies(); ++i) {
    const unidyn::Joint<double>& j = um.joint(i);
    if (j.nv == 0) {
      INFO(name << ": body '" << um.bodyName(i) << "' has a fixed joint: only a fixed base can (URDF fixed joints are merged)");
      REQUIRE(i == 0);
      continue;
    }
    u_order.push_back(um.jointName(i));
    const auto it = by_name.find(um.jointName(i));
    INFO(name << ": unidyn joint '" << um.jointName(i) << "' has no Pinocchio joint of that name");
    REQUIRE(it != by_name.end());
    const PinJoint& pj = m.pin_joints[static_cast<size_t>(it->second)];
    m.joint_of_body[static_cast<size_t>(i)] = pj.id;
    INFO(name << ": joint '" << pj.name << "': unidyn " << unidyn::toString(j.type) << " nq " << j.nq << " nv " << j.nv
              << ", Pinocchio " << pj.type << " nq " << pj.nq << " nv " << pj.nv);
    CHECK(pj.nv == j.nv);
    const bool cont = j.type == JointType::Revolute && j.nq == 1 && pj.nq == 2 && isContinuous(pj);
    const bool plan = j.type == JointType::Planar && j.nq == 3 && pj.nq == 4;
    CHECK((pj.nq == j.nq || cont || plan));
    continuous += cont;
    planar += plan;
    if (j.type == JointType::Free) CHECK(pj.type == "JointModelFreeFlyer");
  }
  for (size_t k = 1; k < m.pin_joints.size(); ++k) p_order.push_back(m.pin_joints[k].name);

  // the joint order: unidyn's depth-first order must be Pinocchio's
  {
    size_t first = 0;
    while (first < std::min(u_order.size(), p_order.size()) && u_order[first] == p_order[first]) ++first;
    std::ostringstream os;
    os << name << ": joint order differs at position " << first << " (unidyn '"
       << (first < u_order.size() ? u_order[first] : "<end>") << "', Pinocchio '"
       << (first < p_order.size() ? p_order[first] : "<end>") << "'); unidyn:";
    for (const auto& s : u_order) os << " " << s;
    os << "; Pinocchio:";
    for (const auto& s : p_order) os << " " << s;
    INFO(os.str());
    CHECK(u_order == p_order);
  }
  CHECK(m.pin_nv == um.nv());
  CHECK(m.pin_nq == um.nq() + continuous + planar);

  // velocity indices: with the same order they are the same, up to the free joints' halves
  m.v_to_pin.assign(static_cast<size_t>(um.nv()), -1);
  for (Index i = 0; i < um.bodies(); ++i) {
    const unidyn::Joint<double>& j = um.joint(i);
    if (j.nv == 0) continue;
    const PinJoint& pj = m.pin_joints[static_cast<size_t>(m.joint_of_body[static_cast<size_t>(i)])];
    if (u_order == p_order) {
      INFO(name << ": joint '" << pj.name << "': Pinocchio idx_v " << pj.idx_v << ", unidyn " << um.vIndex(i));
      CHECK(pj.idx_v == um.vIndex(i));
    }
    for (int k = 0; k < j.nv; ++k)
      m.v_to_pin[static_cast<size_t>(um.vIndex(i) + k)] = j.type == JointType::Free ? pj.idx_v + (k + 3) % 6 : pj.idx_v + k;
  }
  std::vector<Index> sorted = m.v_to_pin;
  std::sort(sorted.begin(), sorted.end());
  for (Index k = 0; k < um.nv(); ++k) REQUIRE(sorted[static_cast<size_t>(k)] == k);  // a permutation
  return m;
}

VectorXd toPinQ(const UModel& um, const Mapping& m, const VectorXd& q) {
  VectorXd qp = VectorXd::Zero(m.pin_nq);
  for (Index i = 0; i < um.bodies(); ++i) {
    const unidyn::Joint<double>& j = um.joint(i);
    if (j.nq == 0) continue;
    const PinJoint& pj = m.pin_joints[static_cast<size_t>(m.joint_of_body[static_cast<size_t>(i)])];
    const Index iq = um.qIndex(i);
    if (j.type == JointType::Planar && pj.nq == 4) {
      qp.segment<4>(pj.idx_q) << q[iq], q[iq + 1], std::cos(q[iq + 2]), std::sin(q[iq + 2]);
    } else if (j.nq == 1 && pj.nq == 2) {
      qp.segment<2>(pj.idx_q) << std::cos(q[iq]), std::sin(q[iq]);
    } else {
      REQUIRE(pj.nq == j.nq);
      qp.segment(pj.idx_q, j.nq) = q.segment(iq, j.nq);  // quaternions x y z w in both
    }
  }
  return qp;
}

VectorXd toPinV(const Mapping& m, const VectorXd& v) {
  VectorXd vp(v.size());
  for (Index k = 0; k < v.size(); ++k) vp[m.v_to_pin[static_cast<size_t>(k)]] = v[k];
  return vp;
}

// A Pinocchio 6 × nv Jacobian ([v; ω] rows, Pinocchio columns) in unidyn's layout.
MatrixXd toUJacobian(const Mapping& m, const MatrixXd& Jp) {
  REQUIRE(Jp.rows() == 6);
  REQUIRE(Jp.cols() == static_cast<Index>(m.v_to_pin.size()));
  MatrixXd J(6, Jp.cols());
  for (Index k = 0; k < J.cols(); ++k) {
    J.col(k).head<3>() = Jp.col(m.v_to_pin[static_cast<size_t>(k)]).tail<3>();
    J.col(k).tail<3>() = Jp.col(m.v_to_pin[static_cast<size_t>(k)]).head<3>();
  }
  return J;
}

// A Pinocchio generalized vector (τ, q̈) in unidyn's layout.
VectorXd fromPinV(const Mapping& m, const VectorXd& xp) {
  REQUIRE(xp.size() == static_cast<Index>(m.v_to_pin.size()));
  VectorXd x(xp.size());
  for (Index k = 0; k < x.size(); ++k) x[k] = xp[m.v_to_pin[static_cast<size_t>(k)]];
  return x;
}

// A Pinocchio nv × nv matrix in unidyn's layout (rows and columns).
MatrixXd fromPinM(const Mapping& m, const MatrixXd& Mp) {
  const Index n = static_cast<Index>(m.v_to_pin.size());
  REQUIRE(Mp.rows() == n);
  REQUIRE(Mp.cols() == n);
  MatrixXd M(n, n);
  for (Index r = 0; r < n; ++r)
    for (Index c = 0; c < n; ++c) M(r, c) = Mp(m.v_to_pin[static_cast<size_t>(r)], m.v_to_pin[static_cast<size_t>(c)]);
  return M;
}

// ---- error bookkeeping -------------------------------------------------------------------------------------

struct Worst {
  double err = 0.0;
  std::string where;
  bool set = false;
};

class Errors {
 public:
  template <typename A, typename B>
  void add(const std::string& what, const Eigen::MatrixBase<A>& ours, const Eigen::MatrixBase<B>& ref,
           const std::string& where) {
    addValue(what, relErr(ours, ref), where);
  }
  void addValue(const std::string& what, double e, const std::string& where) {
    Worst& w = worst_[what];
    if (w.set && std::isnan(w.err)) return;  // a NaN stays the worst
    if (!w.set || !(e <= w.err)) {
      w.err = e;
      w.where = where;
      w.set = true;
    }
  }
  void check(const std::string& model_name, double tol = kTol) const {
    std::string worst_what;
    double worst = -1.0;
    for (const auto& [what, w] : worst_) {
      std::cout << "    " << what << ": " << w.err << (verbose() ? " (" + w.where + ")" : std::string()) << "\n";
      if (!(w.err <= worst)) {
        worst = w.err;
        worst_what = what;
      }
      INFO(model_name << ", " << what << ": max rel. error " << w.err << " at " << w.where);
      CHECK(w.err <= tol);
    }
    std::cout << "  " << model_name << ": " << worst_.size() << " quantities, max rel. error " << worst << " ("
              << worst_what << ")\n";
    std::cout.flush();
  }

 private:
  std::map<std::string, Worst> worst_;
};

// unidyn RigidInertia (m, h = m c, I about the origin) from Pinocchio's (mass, lever c, inertia about the COM)
void addInertia(Errors& err, const unidyn::RigidInertia<double>& I, const json& pin, const std::string& where) {
  const double m = pin.at("mass").get<double>();
  const Eigen::Vector3d c = toVector(pin.at("lever"));
  const Eigen::Matrix3d Ic = toMatrix(pin.at("inertia"));
  const Eigen::Matrix3d Io = Ic + m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  err.add("joint inertia: mass", Eigen::Matrix<double, 1, 1>(I.mass), Eigen::Matrix<double, 1, 1>(m), where);
  err.add("joint inertia: first moment m c", I.h, Eigen::Vector3d(m * c), where);
  err.add("joint inertia: rotational, about the joint origin", I.I, Io, where);
}

// ---- the comparison ----------------------------------------------------------------------------------------

struct Robot {
  const char* name;
  const char* path;                              // under example-robot-data's robots/
  std::vector<std::string> end_effectors = {};  // links whose reduced operators are checked (free-floating base)
};

// The dynamics at kDynamicsSamples random states (the first at the neutral configuration), with the model's gravity
// zero or kGravity (unidyn: LoadOptions.gravity; Pinocchio: the request's "gravity", set explicitly either way):
//   rnea, rnea + fext, aba, aba + fext, crba (Pinocchio's upper triangle symmetrised), nonLinearEffects, generalized
//   gravity, the total spatial momentum in world coordinates about the world origin (Pinocchio: hg about its COM,
//   angular part k_G + c × p), the centroidal momentum (where nothing is welded to the universe: otherwise unidyn's
//   COM counts bodies Pinocchio's com[0] leaves out), kinetic and potential energy (Pinocchio's −Σ m g·c over its
//   joints, plus model.inertias[0]'s: the same sign and zero as unidyn's) and the centre of mass,
// to kTolDynamics relative. τ, q̈ and M through the velocity mapping (free-flyer halves swapped; M's rows and
// columns). External wrenches: one random wrench per unidyn body (body coordinates); Pinocchio's per joint, in
// the joint's LOCAL frame, is the sum over the bodies it carries of the wrench moved by the body frame's placement in
// the joint (a URDF link frame is its joint's frame: identity for the moving links; a fixed base sits on the
// universe, whose entry Pinocchio ignores, as unidyn's fixed joint 0 projects its wrench on no DoF).
// The sweep over every robot file passes fewer states, an inertia policy and the inertias that policy changed
// (sent to Pinocchio for the same joints, so that both sides evaluate the same model).
struct DynamicsOptions {
  int samples = kDynamicsSamples;
  unidyn::InertiaPolicy inertia = unidyn::InertiaPolicy::Keep;
  json inertias = json::array();  // the reference's "inertias"
  // Where Pinocchio's M is singular to rounding (condition number > 1e12: iCub's point-mass head on its neck's two
  // axes), forward dynamics is not determined by the model, and two correct ABAs differ: aba is then checked by its
  // residual M q̈ + nle − τ (Pinocchio's M and nle), relative to |M| |q̈| + |τ|, instead of against Pinocchio's q̈.
  bool residual_where_singular = false;
};

void compareDynamics(const std::string& path, const std::string& base, const std::string& robot_name,
                     unidyn::BaseMode mode, const Mapping& map, const json& pm,
                     const std::map<std::string, PinFrame>& pin_frames, bool gravity, unsigned seed,
                     const DynamicsOptions& dopt = {}) {
  const int nsamples = dopt.samples;
  const std::string name = robot_name + ", " + base + " base, " + (gravity ? "gravity (0, 0, -9.81)" : "no gravity");
  const std::string tag = robot_name + "_" + base + (gravity ? "_gravity" : "_nogravity");
  const Eigen::Vector3d g = gravity ? kGravity : Eigen::Vector3d::Zero();
  unidyn::urdf::LoadOptions opt;
  opt.base = mode;
  opt.gravity = g;
  opt.warning = [](const std::string&) {};  // reported by the kinematics part
  opt.inertia = dopt.inertia;
  const UModel um = unidyn::urdf::loadModel(path, opt);
  UData ud(um);
  REQUIRE(um.gravity() == g);
  REQUIRE(um.nv() == static_cast<Index>(map.v_to_pin.size()));
  REQUIRE(um.bodies() == static_cast<Index>(map.joint_of_body.size()));
  const int njoints = pm.at("njoints").get<int>();
  const double m0 = map.pin_joints[0].inertia.at("mass").get<double>();  // welded to the universe

  // each body's frame in its Pinocchio joint, for the external wrenches
  std::vector<unidyn::Transform<double>> X_joint_body;
  for (Index i = 0; i < um.bodies(); ++i) {
    const auto it = pin_frames.find(um.bodyName(i));
    INFO(name << ": no Pinocchio BODY frame for unidyn body '" << um.bodyName(i) << "'");
    REQUIRE(it != pin_frames.end());
    REQUIRE(it->second.parent_joint == map.joint_of_body[static_cast<size_t>(i)]);
    X_joint_body.push_back(unidyn::Transform<double>::fromPose(it->second.R, it->second.p));
  }

  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  struct State {
    VectorXd q, v, a, tau;
    std::vector<unidyn::Force<double>> fext;
  };
  std::vector<State> states;
  json samples = json::array();
  for (int s = 0; s < nsamples; ++s) {
    State st;
    st.q = s == 0 ? unidyn::neutral(um) : unidyn::randomConfiguration(um, rng);
    st.v.resize(um.nv());
    st.a.resize(um.nv());
    st.tau.resize(um.nv());
    for (Index k = 0; k < um.nv(); ++k) st.v[k] = U(rng);
    for (Index k = 0; k < um.nv(); ++k) st.a[k] = U(rng);
    for (Index k = 0; k < um.nv(); ++k) st.tau[k] = U(rng);
    std::vector<Vector6d> fj(static_cast<size_t>(njoints), Vector6d::Zero());  // per Pinocchio joint, [n; f]
    for (Index i = 0; i < um.bodies(); ++i) {
      const unidyn::Force<double> f(Eigen::Vector3d(U(rng), U(rng), U(rng)), Eigen::Vector3d(U(rng), U(rng), U(rng)));
      st.fext.push_back(f);
      fj[static_cast<size_t>(map.joint_of_body[static_cast<size_t>(i)])] +=
          X_joint_body[static_cast<size_t>(i)].applyTranspose(f).data;
    }
    json fext = json::array();
    for (const Vector6d& f : fj) fext.push_back(toJson(Vector6d((Vector6d() << f.tail<3>(), f.head<3>()).finished())));
    samples.push_back({{"q", toJson(toPinQ(um, map, st.q))},
                       {"v", toJson(toPinV(map, st.v))},
                       {"a", toJson(toPinV(map, st.a))},
                       {"tau", toJson(toPinV(map, st.tau))},
                       {"fext", fext}});
    states.push_back(std::move(st));
  }
  const json request = {{"urdf", path},
                        {"base", base},
                        {"gravity", toJson(g)},
                        {"quantities", json::array({"rnea", "rnea_fext", "aba", "aba_fext", "crba", "nle",
                                                    "generalized_gravity", "momentum", "kinetic_energy",
                                                    "potential_energy", "com"})},
                        {"frame_types", json::array()},
                        {"inertias", dopt.inertias},
                        {"samples", samples}};
  const json reply = callReference(request, tag);
  REQUIRE(toVector(reply.at("gravity")) == g);
  REQUIRE(reply.at("model").at("nv") == pm.at("nv"));
  REQUIRE(reply.at("samples").size() == static_cast<size_t>(nsamples));

  Errors err;
  size_t inexact = 0, numbers = 0;
  for (int s = 0; s < nsamples; ++s) {
    const json& rs = reply.at("samples")[static_cast<size_t>(s)];
    const State& st = states[static_cast<size_t>(s)];
    const std::string at = name + ", sample " + std::to_string(s) + (s == 0 ? " (neutral q)" : "");
    for (const char* key : {"q", "v", "a", "tau"}) {
      const json& sent = samples[static_cast<size_t>(s)].at(key);
      const json& echo = rs.at(key);
      REQUIRE(sent.size() == echo.size());
      for (size_t k = 0; k < sent.size(); ++k, ++numbers)
        if (sent[k].get<double>() != echo[k].get<double>()) ++inexact;
    }
    err.add("rnea", unidyn::rnea(um, ud, st.q, st.v, st.a), fromPinV(map, toVector(rs.at("rnea"))), at);
    err.add("rnea + fext", unidyn::rnea(um, ud, st.q, st.v, st.a, &st.fext),
            fromPinV(map, toVector(rs.at("rnea_fext"))), at);
    const MatrixXd Mp = fromPinM(map, toMatrix(rs.at("crba")));
    const Eigen::SelfAdjointEigenSolver<MatrixXd> es(Mp, Eigen::EigenvaluesOnly);
    const bool singular = es.eigenvalues().minCoeff() < 1e-12 * es.eigenvalues().maxCoeff();
    if (dopt.residual_where_singular && singular) {
      const VectorXd qdd = unidyn::aba(um, ud, st.q, st.v, st.tau);
      const VectorXd r = Mp * qdd + fromPinV(map, toVector(rs.at("nle"))) - st.tau;
      err.addValue("aba (residual: M singular to rounding)",
                   r.cwiseAbs().maxCoeff() / (Mp.cwiseAbs().maxCoeff() * qdd.cwiseAbs().maxCoeff() + st.tau.cwiseAbs().maxCoeff()),
                   at);
    } else {
      err.add("aba", unidyn::aba(um, ud, st.q, st.v, st.tau), fromPinV(map, toVector(rs.at("aba"))), at);
      err.add("aba + fext", unidyn::aba(um, ud, st.q, st.v, st.tau, &st.fext),
              fromPinV(map, toVector(rs.at("aba_fext"))), at);
    }
    err.add("crba (M)", unidyn::crba(um, ud, st.q), fromPinM(map, toMatrix(rs.at("crba"))), at);
    err.add("nonLinearEffects", unidyn::nonLinearEffects(um, ud, st.q, st.v), fromPinV(map, toVector(rs.at("nle"))),
            at);
    err.add("generalized gravity", unidyn::gravityVector(um, ud, st.q),
            fromPinV(map, toVector(rs.at("generalized_gravity"))), at);

    unidyn::forwardKinematics(um, ud, st.q, st.v);
    const json& mom = rs.at("momentum");
    err.add("momentum (world, about the origin)", unidyn::spatialMomentum(um, ud).data, toU(mom.at("about_origin")),
            at);
    const Eigen::Vector3d c = unidyn::centerOfMass(um, ud);
    if (m0 == 0.0) err.add("centroidal momentum", unidyn::centroidalMomentum(ud).data, toU(mom.at("hg")), at);
    err.addValue("kinetic energy",
                 std::abs(unidyn::kineticEnergy(um, ud) - rs.at("kinetic_energy").get<double>()) /
                     std::max(1.0, std::abs(rs.at("kinetic_energy").get<double>())),
                 at);
    const double Up = rs.at("potential_energy").at("all_bodies").get<double>();
    err.addValue("potential energy", std::abs(unidyn::potentialEnergy(um, ud) - Up) / std::max(1.0, std::abs(Up)), at);
    err.add("centre of mass", c, toVector(rs.at("com").at("all_bodies")), at);
  }
  std::cout << name << ": " << nsamples << " states, nv " << um.nv()
            << (m0 > 0.0 ? ", mass welded to the universe " + std::to_string(m0) + " kg" : std::string()) << "\n";
  INFO(name << ": " << inexact << " of " << numbers << " numbers changed crossing JSON");
  CHECK(inexact == 0);
  err.check(name, kTolDynamics);
}

// The reduced operators of the default partition (reduced.hpp) at kSamples states (the first at the neutral
// configuration), the model loaded with `end_effectors` as LoadOptions::end_effectors, against the Schur complement
// of Pinocchio's crba and J_q − J_b M_bb^{-1} M_ba from its frame Jacobians (BODY frames of the same names).
void compareReduced(const std::string& path, const std::string& base, const std::string& robot_name,
                    unidyn::BaseMode mode, const Mapping& map, const std::vector<std::string>& end_effectors,
                    unsigned seed) {
  const std::string name = robot_name + ", " + base + " base, reduced operators";
  const std::string tag = robot_name + "_" + base + "_reduced";
  unidyn::urdf::LoadOptions opt;
  opt.base = mode;
  opt.end_effectors = end_effectors;
  opt.warning = [](const std::string&) {};  // reported by the kinematics part
  const UModel um = unidyn::urdf::loadModel(path, opt);
  UData ud(um);
  REQUIRE(um.nv() == static_cast<Index>(map.v_to_pin.size()));
  REQUIRE(um.endEffectors().size() == end_effectors.size());
  const unidyn::Partition<double> part(um);
  unidyn::ReducedWorkspace<double> ws(um, part);
  const std::vector<Index>&p = part.passive(), &a = part.active();
  REQUIRE(part.np() > 0);

  std::mt19937 rng(seed);
  std::vector<VectorXd> qs;
  json samples = json::array();
  for (int s = 0; s < kSamples; ++s) {
    qs.push_back(s == 0 ? unidyn::neutral(um) : unidyn::randomConfiguration(um, rng));
    samples.push_back({{"q", toJson(toPinQ(um, map, qs.back()))}});
  }
  const json request = {{"urdf", path},
                        {"base", base},
                        {"quantities", json::array({"crba", "jacobians"})},
                        {"frame_types", json::array({"BODY"})},
                        {"samples", samples}};
  const json reply = callReference(request, tag);
  REQUIRE(reply.at("samples").size() == static_cast<size_t>(kSamples));

  Errors err;
  MatrixXd Jw(6, part.na());
  for (int s = 0; s < kSamples; ++s) {
    const json& rs = reply.at("samples")[static_cast<size_t>(s)];
    const std::string at = name + ", sample " + std::to_string(s) + (s == 0 ? " (neutral q)" : "");
    REQUIRE(toVector(rs.at("q")) == toVector(samples[static_cast<size_t>(s)].at("q")));
    unidyn::reducedInertia(um, ud, ws, qs[static_cast<size_t>(s)]);  // ReferenceFrame::Local

    const MatrixXd Mfull = fromPinM(map, toMatrix(rs.at("crba")));
    const MatrixXd Mbb = Mfull(p, p), Mba = Mfull(p, a), Maa = Mfull(a, a);
    const MatrixXd JD = Mbb.partialPivLu().solve(Mba);  // M_bb^{-1} M_ba
    err.add("Mp", ws.Mp, Mbb, at);
    err.add("Map", ws.Map, Mba, at);
    err.add("Ma", ws.Ma, Maa, at);
    err.add("JD = Mbb^-1 Mba", ws.JD, JD, at);
    err.add("M (Schur complement)", ws.M, MatrixXd(Maa - Mba.transpose() * JD), at);

    for (size_t e = 0; e < end_effectors.size(); ++e) {
      const json* pf = nullptr;
      for (const json& f : rs.at("frames"))
        if (f.at("name").get<std::string>() == end_effectors[e]) pf = &f;
      INFO(name << ": no Pinocchio BODY frame '" << end_effectors[e] << "'");
      REQUIRE(pf);
      const std::string where = at + ", frame " + end_effectors[e];
      for (const char* key : {"J_local", "J_local_world_aligned"}) {
        const MatrixXd Ju = toUJacobian(map, toMatrix(pf->at(key)));
        const MatrixXd J = Ju(Eigen::all, a) - Ju(Eigen::all, p) * JD;  // J_q − J_b M_bb^{-1} M_ba
        if (std::string(key) == "J_local") {
          err.add("J = Jq - Jb JD, LOCAL", ws.J.middleRows(6 * static_cast<Index>(e), 6), J, where);
        } else {
          unidyn::generalizedJacobian(um, ud, ws, um.endEffectors()[e], unidyn::ReferenceFrame::WorldAligned, Jw);
          err.add("J = Jq - Jb JD, LOCAL_WORLD_ALIGNED", Jw, J, where);
        }
      }
    }
  }
  std::cout << name << ": " << kSamples << " states, np " << part.np() << ", na " << part.na() << ", end-effectors";
  for (const std::string& f : end_effectors) std::cout << " " << f;
  std::cout << "\n";
  err.check(name, kTolDynamics);
}

void compareRobot(const Robot& robot, unidyn::BaseMode mode, unsigned seed) {
  const std::string path = std::string(UNIDYN_PIN_ROBOTS) + "/" + robot.path;
  const std::string base = mode == unidyn::BaseMode::Fixed ? "fixed" : "free-floating";
  const std::string name = std::string(robot.name) + ", " + base + " base";
  const std::string tag = std::string(robot.name) + "_" + base;
  INFO(name << ": " << path);
  REQUIRE(std::filesystem::exists(path));

  // unidyn
  unidyn::urdf::LoadOptions opt;
  opt.base = mode;
  std::vector<std::string> warnings;
  opt.warning = [&](const std::string& w) { warnings.push_back(w); };
  unidyn::urdf::LoadReport report;
  const UModel um = unidyn::urdf::loadModel(path, opt, &report);
  UData ud(um);

  // Pinocchio's model: joints and frames, for the conventions
  const json reply0 = callReference({{"urdf", path}, {"base", base}, {"samples", json::array()}}, tag + "_model");
  const json& pm = reply0.at("model");
  const Mapping map = mapJoints(um, pm, name);
  std::cout << name << ": unidyn " << um.bodies() << " bodies, " << um.frames() << " frames, nq " << um.nq() << ", nv "
            << um.nv() << ", " << report.merged_links.size() << " merged links, " << report.mimics.size()
            << " mimic joints (independent); Pinocchio " << reply0.at("pinocchio_version").get<std::string>() << ": "
            << pm.at("njoints").get<int>() - 1 << " joints, nq " << map.pin_nq << ", nv " << map.pin_nv << "\n";
  checkOneUrdfdom(reply0.at("loaded_libraries").get<std::vector<std::string>>(), true, "pinocchio_urdf_reference");

  Errors err;

  // total mass, each joint's lumped inertia
  {
    const double mp = pm.at("total_mass").get<double>();
    INFO(name << ": total mass unidyn " << um.totalMass() << ", Pinocchio " << mp);
    CHECK(std::abs(um.totalMass() - mp) <= kTol * mp);
    err.addValue("total mass (relative)", std::abs(um.totalMass() - mp) / mp, name);
    std::vector<bool> matched(map.pin_joints.size(), false);
    for (Index i = 0; i < um.bodies(); ++i) {
      const int pj = map.joint_of_body[static_cast<size_t>(i)];
      matched[static_cast<size_t>(pj)] = true;
      addInertia(err, um.inertia(i), map.pin_joints[static_cast<size_t>(pj)].inertia,
                 name + ", body " + um.bodyName(i) + " / Pinocchio joint " + map.pin_joints[static_cast<size_t>(pj)].name);
    }
    for (size_t j = 0; j < matched.size(); ++j) {
      if (matched[j]) continue;  // only the universe of a free-floating model: nothing welded to it
      INFO(name << ": Pinocchio joint '" << map.pin_joints[j].name << "' carries no unidyn body but has mass");
      CHECK(map.pin_joints[j].inertia.at("mass").get<double>() == 0.0);
    }
  }

  // frames: Pinocchio's BODY frames and unidyn's, by name, one per URDF link
  std::map<std::string, PinFrame> pin_frames;
  for (const json& f : pm.at("frames")) {
    if (f.at("type").get<std::string>() != "BODY") continue;
    const json& X = f.at("placement");
    PinFrame pf{f.at("id").get<int>(), f.at("parent_joint").get<int>(), f.at("name").get<std::string>(),
                toMatrix(X.at("rotation")), toVector(X.at("translation"))};
    INFO(name << ": two Pinocchio BODY frames named '" << pf.name << "'");
    CHECK(pin_frames.count(pf.name) == 0);
    pin_frames[pf.name] = pf;
  }
  std::set<std::string> u_names;
  for (Index f = 0; f < um.frames(); ++f) {
    const unidyn::Frame<double>& fr = um.frame(f);
    INFO(name << ": two unidyn frames named '" << fr.name << "'");
    CHECK(u_names.insert(fr.name).second);
    const auto it = pin_frames.find(fr.name);
    INFO(name << ": unidyn frame '" << fr.name << "' has no Pinocchio BODY frame of that name");
    CHECK(it != pin_frames.end());
    if (it == pin_frames.end()) continue;
    const int expected_joint = map.joint_of_body[static_cast<size_t>(fr.body)];
    INFO(name << ": frame '" << fr.name << "': Pinocchio parent joint "
              << map.pin_joints[static_cast<size_t>(it->second.parent_joint)].name << ", unidyn body '"
              << um.bodyName(fr.body) << "' is moved by " << map.pin_joints[static_cast<size_t>(expected_joint)].name);
    CHECK(it->second.parent_joint == expected_joint);
    err.add("frame placement in its joint: rotation", fr.placement.rotationMatrix(), it->second.R, name + ", frame " + fr.name);
    err.add("frame placement in its joint: translation", fr.placement.r, it->second.p, name + ", frame " + fr.name);
  }
  for (const auto& [pname, pf] : pin_frames) {
    INFO(name << ": Pinocchio BODY frame '" << pname << "' has no unidyn frame of that name");
    CHECK(u_names.count(pname) == 1);
  }
  CHECK(um.frames() == static_cast<Index>(pin_frames.size()));
  {
    const ::urdf::ModelInterfaceSharedPtr urdf = ::urdf::parseURDFFile(path);  // Debian's urdfdom, as unidyn's loader
    REQUIRE(urdf);
    INFO(name << ": the URDF has " << urdf->links_.size() << " links, unidyn " << um.frames() << " frames");
    CHECK(um.frames() == static_cast<Index>(urdf->links_.size()));
  }

  // the neutral configuration, converted, is Pinocchio's
  err.add("neutral configuration", toPinQ(um, map, unidyn::neutral(um)), toVector(pm.at("neutral")), name);

  // the states: unidyn's random configurations (sample 0: neutral), random v and q̈
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<VectorXd> qs, vs, as;
  json samples = json::array();
  for (int s = 0; s < kSamples; ++s) {
    VectorXd q = s == 0 ? unidyn::neutral(um) : unidyn::randomConfiguration(um, rng);
    VectorXd v(um.nv()), a(um.nv());
    for (Index k = 0; k < um.nv(); ++k) v[k] = U(rng);
    for (Index k = 0; k < um.nv(); ++k) a[k] = U(rng);
    samples.push_back({{"q", toJson(toPinQ(um, map, q))}, {"v", toJson(toPinV(map, v))}, {"a", toJson(toPinV(map, a))}});
    qs.push_back(q);
    vs.push_back(v);
    as.push_back(a);
  }
  const json request = {{"urdf", path},
                        {"base", base},
                        {"quantities", json::array({"placements", "jacobians", "velocities", "accelerations", "com"})},
                        {"frame_types", json::array({"BODY"})},
                        {"samples", samples}};
  const json reply = callReference(request, tag);
  REQUIRE(reply.at("model").at("nq") == pm.at("nq"));
  REQUIRE(reply.at("model").at("nv") == pm.at("nv"));
  REQUIRE(reply.at("samples").size() == static_cast<size_t>(kSamples));

  std::map<std::string, Index> u_frame;
  for (Index f = 0; f < um.frames(); ++f) u_frame[um.frame(f).name] = f;
  MatrixXd Ju(6, um.nv());
  using RF = unidyn::ReferenceFrame;
  size_t inexact = 0, numbers = 0;
  for (int s = 0; s < kSamples; ++s) {
    const json& rs = reply.at("samples")[static_cast<size_t>(s)];
    const std::string at = name + ", sample " + std::to_string(s) + (s == 0 ? " (neutral q)" : "");
    // the numbers crossed the JSON boundary unchanged, both ways
    for (const char* key : {"q", "v", "a"}) {
      const json& sent = samples[static_cast<size_t>(s)].at(key);
      const json& echo = rs.at(key);
      REQUIRE(sent.size() == echo.size());
      for (size_t k = 0; k < sent.size(); ++k, ++numbers)
        if (sent[k].get<double>() != echo[k].get<double>()) ++inexact;  // bit for bit (no NaN here)
    }

    const VectorXd &q = qs[static_cast<size_t>(s)], &v = vs[static_cast<size_t>(s)], &a = as[static_cast<size_t>(s)];
    unidyn::forwardKinematics(um, ud, q, v, a);
    unidyn::updateFramePlacements(um, ud);
    const std::string tag_q = s == 0 ? " (neutral q)" : "";

    size_t seen = 0;
    for (const json& pf : rs.at("frames")) {
      const std::string fname = pf.at("name").get<std::string>();
      const auto it = u_frame.find(fname);
      if (it == u_frame.end()) continue;  // reported above
      ++seen;
      const Index f = it->second;
      const std::string where = at + ", frame " + fname;
      // placement
      const unidyn::Transform<double>& X = ud.X_world_frame[static_cast<size_t>(f)];
      err.add("placement rotation" + tag_q, X.rotationMatrix(), toMatrix(pf.at("oMf").at("rotation")), where);
      err.add("placement position" + tag_q, X.r, toVector(pf.at("oMf").at("translation")), where);
      // Jacobians
      unidyn::frameJacobian(um, ud, f, RF::Local, Ju);
      err.add("Jacobian LOCAL", Ju, toUJacobian(map, toMatrix(pf.at("J_local"))), where);
      unidyn::frameJacobian(um, ud, f, RF::WorldAligned, Ju);
      err.add("Jacobian LOCAL_WORLD_ALIGNED", Ju, toUJacobian(map, toMatrix(pf.at("J_local_world_aligned"))), where);
      // twists and accelerations
      err.add("velocity LOCAL", unidyn::frameVelocity(um, ud, f, RF::Local).data, toU(pf.at("v_local")), where);
      err.add("velocity LOCAL_WORLD_ALIGNED", unidyn::frameVelocity(um, ud, f, RF::WorldAligned).data,
              toU(pf.at("v_local_world_aligned")), where);
      err.add("spatial acceleration LOCAL", unidyn::frameAcceleration(um, ud, f, RF::Local).data, toU(pf.at("a_local")),
              where);
      err.add("classical acceleration LOCAL_WORLD_ALIGNED", unidyn::frameAcceleration(um, ud, f, RF::WorldAligned).data,
              toU(pf.at("a_classical_local_world_aligned")), where);
    }
    INFO(at << ": the reply covers " << seen << " of unidyn's " << um.frames() << " frames");
    CHECK(seen == static_cast<size_t>(um.frames()));

    // centre of mass (every body, the universe-welded ones included)
    const Eigen::Vector3d c = unidyn::centerOfMass(um, ud);
    err.add("centre of mass", c, toVector(rs.at("com").at("all_bodies")), at);
  }
  INFO(name << ": " << inexact << " of " << numbers << " numbers changed crossing JSON");
  CHECK(inexact == 0);
  err.check(name);

  for (bool gravity : {false, true})
    compareDynamics(path, base, robot.name, mode, map, pm, pin_frames, gravity, seed + (gravity ? 2000u : 1000u));
  if (mode == unidyn::BaseMode::FreeFloating && !robot.end_effectors.empty())
    compareReduced(path, base, robot.name, mode, map, robot.end_effectors, seed + 3000u);
}

const Robot kRobots[] = {
    {"Panda", "panda_description/urdf/panda.urdf"},
    {"Baxter", "baxter_description/urdf/baxter.urdf", {"left_gripper", "right_gripper"}},  // the dual-arm robot
    {"Talos", "talos_data/robots/talos_reduced.urdf"},
    {"UR5", "ur_description/urdf/ur5_robot.urdf"},
    // beyond the four, which have no continuous joints (Pinocchio's (cos θ, sin θ) coordinates); TIAGo and PR2
    // have some too, in the sweep over every file below
    {"Kinova", "kinova_description/robots/kinova.urdf"},
};

// Pinocchio's BODY frames by name.
std::map<std::string, PinFrame> bodyFrames(const json& pm) {
  std::map<std::string, PinFrame> out;
  for (const json& f : pm.at("frames")) {
    if (f.at("type").get<std::string>() != "BODY") continue;
    const json& X = f.at("placement");
    out[f.at("name").get<std::string>()] = PinFrame{f.at("id").get<int>(), f.at("parent_joint").get<int>(),
                                                    f.at("name").get<std::string>(), toMatrix(X.at("rotation")),
                                                    toVector(X.at("translation"))};
  }
  return out;
}

// Every example-robot-data URDF (found at run time), free-floating, gravity on, kSweepSamples states: loaded by
// default (keep) or, where a joint moves no inertia, with repair, whose changed bodies' inertias go to Pinocchio
// too; files Pinocchio refuses are skipped with its reason. Two reference calls per robot (model, then all states).
constexpr int kSweepSamples = 3;

void compareEveryRobotFile() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(UNIDYN_PIN_ROBOTS))
    if (e.is_regular_file() && e.path().extension() == ".urdf") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() >= 60);
  static int loaded_keep = 0, loaded_repair = 0, skipped = 0;  // Catch runs the test case once per section
  unsigned seed = 7000;
  for (const std::string& path : files) {
    const std::string rel = std::filesystem::relative(path, UNIDYN_PIN_ROBOTS).string();
    std::string tag = rel;
    std::replace_if(tag.begin(), tag.end(), [](char c) { return !std::isalnum(static_cast<unsigned char>(c)); }, '_');
    seed += 10;
    DYNAMIC_SECTION(rel) {
      std::string refused;
      const json reply0 = callReference({{"urdf", path}, {"base", "free-floating"}, {"samples", json::array()}},
                                        "sweep_" + tag + "_model", &refused);
      if (reply0.is_null()) {
        std::cout << rel << ": skipped, Pinocchio refuses it: " << refused;
        ++skipped;
        continue;
      }
      unidyn::urdf::LoadOptions opt;
      opt.base = unidyn::BaseMode::FreeFloating;
      opt.warning = [](const std::string&) {};
      unidyn::urdf::LoadReport report;
      DynamicsOptions dopt;
      dopt.samples = kSweepSamples;
      dopt.residual_where_singular = true;
      std::string keep_error;
      UModel um = [&] {
        try {
          return unidyn::urdf::loadModel(path, opt, &report);
        } catch (const unidyn::urdf::UrdfError& e) {
          keep_error = e.what();
          INFO(rel << ": " << keep_error);
          REQUIRE(keep_error.find("'repair'") != std::string::npos);  // only a joint that moves no inertia
          opt.inertia = dopt.inertia = unidyn::InertiaPolicy::Repair;
          return unidyn::urdf::loadModel(path, opt, &report);
        }
      }();
      size_t kept = 0;
      std::set<std::string> changed;  // bodies whose inertia repair changed: Pinocchio gets the same
      for (const unidyn::urdf::InertiaIssue& issue : report.inertia) {
        kept += issue.action == "kept as written";
        if (opt.inertia != unidyn::InertiaPolicy::Repair || !changed.insert(issue.body).second) continue;
        const unidyn::RigidInertia<double>& I = um.inertia(um.bodyId(issue.body));
        const Eigen::Matrix3d Ic = I.inertiaAboutCom();
        json rows = json::array();
        for (int r = 0; r < 3; ++r) rows.push_back(toJson(Eigen::Vector3d(Ic.row(r).transpose())));
        dopt.inertias.push_back({{"joint", um.jointName(um.bodyId(issue.body))},
                                 {"mass", I.mass},
                                 {"lever", toJson(Eigen::Vector3d(I.com()))},
                                 {"inertia", rows}});
      }
      const json& pm = reply0.at("model");
      const Mapping map = mapJoints(um, pm, rel);
      std::cout << rel << ": nv " << um.nv() << ", " << (keep_error.empty() ? "keep" : "repair") << ", " << kept
                << " inertias kept as written, " << dopt.inertias.size() << " bodies repaired or bounded\n";
      compareDynamics(path, "free-floating", "sweep_" + tag, unidyn::BaseMode::FreeFloating, map, pm, bodyFrames(pm),
                      /*gravity=*/true, seed, dopt);
      ++(keep_error.empty() ? loaded_keep : loaded_repair);
    }
    if (path == files.back() && static_cast<size_t>(loaded_keep + loaded_repair + skipped) == files.size())
      std::cout << "every robot file: " << files.size() << " URDF files; " << loaded_keep << " by default, "
                << loaded_repair << " with repair, " << skipped << " skipped (Pinocchio refuses them)\n";
  }
}

void compareBothBases(const Robot& robot, unsigned seed) {
  compareRobot(robot, unidyn::BaseMode::Fixed, seed);
  compareRobot(robot, unidyn::BaseMode::FreeFloating, seed + 1u);
}

}  // namespace

TEST_CASE("each process has its own urdfdom: this test Debian's, not the wheel's", "[pinocchio][urdf]") {
  // load a URDF first, so that urdfdom is surely mapped
  unidyn::urdf::LoadOptions opt;
  opt.warning = [](const std::string&) {};  // the mimic joints
  const UModel um = unidyn::urdf::loadModel(std::string(UNIDYN_PIN_ROBOTS) + "/" + kRobots[0].path, opt);
  CHECK(um.nv() > 0);
  checkOneUrdfdom(loadedLibraries(), false, "test_pinocchio_urdf");
}

TEST_CASE("URDF import matches Pinocchio: Panda", "[pinocchio][urdf]") { compareBothBases(kRobots[0], 101u); }
TEST_CASE("URDF import matches Pinocchio: Baxter", "[pinocchio][urdf]") { compareBothBases(kRobots[1], 202u); }
TEST_CASE("URDF import matches Pinocchio: Talos (reduced)", "[pinocchio][urdf]") { compareBothBases(kRobots[2], 303u); }
TEST_CASE("URDF import matches Pinocchio: UR5", "[pinocchio][urdf]") { compareBothBases(kRobots[3], 404u); }
TEST_CASE("URDF import matches Pinocchio: every example-robot-data file Pinocchio loads", "[pinocchio][urdf][sweep]") {
  compareEveryRobotFile();
}
TEST_CASE("URDF import matches Pinocchio: Kinova (continuous joints)", "[pinocchio][urdf]") {
  compareBothBases(kRobots[4], 505u);
}
