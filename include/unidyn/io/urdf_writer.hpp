#pragma once
/// URDF export (core library: no urdfdom, plain text): a Model<double> to URDF text that unidyn::urdf::loadModel
/// (io/urdf.hpp) loads back to the same model — same body and joint names, parents, joint types, axes,
/// placements, inertias, frames and limits; numbers are written with 17 significant digits, so they parse back
/// to the same doubles. Rotations come back to ~1e-15 (a few units in the last place: each rpy angle, rounded to
/// a double, is already off by up to ~3.5e-16 rad), inertias to ~1e-16 relative (written about the COM, stored
/// about the body origin).
///
///   const std::string xml = unidyn::urdf::toUrdf(model, "my_robot");
///
/// What is written:
/// - The root link is body 0 (the base). The base joint (joint 0) is not written: the base mode, and for a
///   mobile base its joint, are the loader's caller's choice (LoadOptions::base, mobile_joint); the loader names
///   the base joint `root_joint`, so no other joint may have that name (ModelError).
/// - One link per body, with an <inertial> whose origin is the centre of mass (rpy 0 0 0) and whose inertia is
///   about the centre of mass in the link's axes. Bodies of mass 0 (massless links) get no <inertial>.
/// - One joint per non-base body; origin = the joint placement X_T (xyz = r, rpy of X_T.rotationMatrix()):
///     revolute with finite lower and upper limits → `revolute`, <limit lower upper effort velocity>;
///     revolute with no position limits (both ±∞)   → `continuous` (the loader maps it back to a revolute joint
///                                                     with infinite position limits), with <limit effort velocity>
///                                                     if those are finite, without <limit> if both are infinite;
///     prismatic → `prismatic`, <limit lower upper effort velocity>;
///     free      → `floating`;  planar → `planar` with axis 0 0 1;
///     fixed     → `fixed`: the loader merges such a body into its moving parent (its inertia lumped exactly,
///                 the link kept as a frame), so the loaded model is the merged equivalent, not the same tree.
///   URDF cannot express an infinite number, and its <limit> needs effort and velocity (and, for revolute and
///   prismatic joints, is compulsory), so the limits must be representable exactly: both position limits finite
///   or (revolute only) both infinite, effort and velocity both finite or (continuous only, then no <limit>) both
///   infinite, and no limits at all on free and planar joints. Anything else — e.g. a prismatic joint without
///   position limits — is a ModelError naming the joint rather than a silently different model.
///   Helical, spherical and general joints have no URDF counterpart: ModelError naming the joint.
/// - Every frame that is not a body's own frame becomes a massless link on a fixed joint `<frame>_joint` (made
///   unique with a numeric suffix if that name is taken), so the loader turns it back into a frame.
/// - Rotations as rpy in URDF's convention R = Rz(yaw) Ry(pitch) Rx(roll) (rotationToRpy, accurate at and near
///   pitch = ±π/2 too). Names are XML-escaped. −0 is written as 0.
///
/// Not representable in URDF, hence not written: the base mode and base springs, force laws and spring–damper
/// constants (LoadOptions::passive), rest configurations, gravity (LoadOptions::gravity) and end-effector flags.
/// Order: urdfdom lists a link's child joints by joint name, and the loader numbers bodies depth first in that
/// order; the loaded model keeps the body (and so q, v) order only if sibling joints' names sort (bytewise) in
/// the model's order — otherwise it is the same tree numbered differently. Frames may also come back in another
/// order (look them up by name).

#include <cmath>
#include <iomanip>
#include <locale>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "unidyn/model/model.hpp"

namespace unidyn::urdf {

/// URDF's rotation from roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll) (fixed axes x, y, z).
inline Matrix3<double> rpyToRotation(const Vector3<double>& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vector3<double>::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vector3<double>::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vector3<double>::UnitX()))
      .toRotationMatrix();
}

/// (roll, pitch, yaw) with rpyToRotation(rpy) = R, pitch in [−π/2, π/2]. Extracted one angle at a time — yaw
/// from the first column, then pitch and roll from the residual rotation Rz(yaw)^T R = Ry(pitch) Rx(roll) — so
/// the angles reproduce R to rounding also at and near pitch = ±π/2, where roll and yaw are individually
/// ill-determined (at pitch = ±π/2 exactly, yaw = 0).
inline Vector3<double> rotationToRpy(const Matrix3<double>& R) {
  const auto pos = [](double x) { return x + 0.0; };  // −0 → +0, for canonical angles (atan2(−0, −1) = −π)
  const double yaw = std::atan2(pos(R(1, 0)), pos(R(0, 0)));
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  // N = Rz(yaw)^T R = [cp, sp sr, sp cr; 0, cr, −sr; −sp, cp sr, cp cr]
  const double n00 = cy * R(0, 0) + sy * R(1, 0);
  const double n11 = -sy * R(0, 1) + cy * R(1, 1);
  const double n12 = -sy * R(0, 2) + cy * R(1, 2);
  const double pitch = std::atan2(pos(-R(2, 0)), pos(n00));
  const double roll = std::atan2(pos(-n12), pos(n11));
  return Vector3<double>(pos(roll), pos(pitch), pos(yaw));
}

namespace writer_detail {

inline std::string escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

class Writer {
 public:
  Writer() {
    os_.imbue(std::locale::classic());
    os_ << std::setprecision(17);
  }
  std::ostringstream& os() { return os_; }
  /// A number in full precision (17 significant digits), −0 as 0.
  Writer& num(double x) {
    os_ << (x == 0.0 ? 0.0 : x);
    return *this;
  }
  Writer& vec(const Vector3<double>& v) {
    num(v.x());
    os_ << ' ';
    num(v.y());
    os_ << ' ';
    num(v.z());
    return *this;
  }
  Writer& origin(const Transform<double>& X, const char* indent) {
    os_ << indent << "<origin xyz=\"";
    vec(X.r);
    os_ << "\" rpy=\"";
    vec(rotationToRpy(X.rotationMatrix()));
    os_ << "\"/>\n";
    return *this;
  }

 private:
  std::ostringstream os_;
};

[[noreturn]] inline void fail(const std::string& msg) { throw ModelError("unidyn: toUrdf: " + msg); }

inline std::string jointWhat(const Model<double>& model, Index i) {
  return "joint '" + model.jointName(i) + "' (body '" + model.bodyName(i) + "')";
}

inline std::string limitText(double x) {
  std::ostringstream os;
  os.imbue(std::locale::classic());
  os << std::setprecision(17) << x;
  return os.str();
}

}  // namespace writer_detail

/// URDF text for `model` (see the header comment for the mapping), with <robot name="robot_name">.
/// Throws ModelError naming the joint when the model has no exact URDF form.
inline std::string toUrdf(const Model<double>& model, const std::string& robot_name) {
  using writer_detail::escape;
  using writer_detail::fail;
  using writer_detail::jointWhat;
  using writer_detail::limitText;
  const auto finite = [](double x) { return std::isfinite(x); };

  // checks first, so that nothing is written for a model that cannot be
  std::set<std::string> joint_names;
  for (Index i = 1; i < model.bodies(); ++i) {
    const Joint<double>& j = model.joint(i);
    const std::string what = jointWhat(model, i);
    if (model.jointName(i) == "root_joint")
      fail(what + ": the URDF loader gives the base joint the name 'root_joint', so no other joint can have it");
    joint_names.insert(model.jointName(i));
    const Index iq = model.qIndex(i), iv = model.vIndex(i);
    switch (j.type) {
      case JointType::Helical:
      case JointType::Spherical:
      case JointType::General:
        fail(what + " is " + toString(j.type) + ", which has no URDF counterpart");
      case JointType::Revolute:
      case JointType::Prismatic: {
        const double lo = model.lowerLimits()[iq], hi = model.upperLimits()[iq];
        const double vel = model.velocityLimits()[iv], eff = model.effortLimits()[iv];
        const bool unlimited = j.type == JointType::Revolute && std::isinf(lo) && lo < 0 && std::isinf(hi) && hi > 0;
        const bool rates_finite = finite(vel) && finite(eff), rates_infinite = std::isinf(vel) && std::isinf(eff);
        const std::string got = " (lower " + limitText(lo) + ", upper " + limitText(hi) + ", velocity " + limitText(vel) +
                                ", effort " + limitText(eff) + ")";
        if (!unlimited && !(finite(lo) && finite(hi)))
          fail(what + ": URDF needs both position limits finite" +
               (j.type == JointType::Revolute ? std::string(", or both infinite (continuous),") : std::string()) +
               " and cannot write infinity" + got);
        if (!rates_finite && !(unlimited && rates_infinite))
          fail(what + ": URDF needs finite velocity and effort limits (infinite ones only on a revolute joint without "
                      "position limits, written as continuous without <limit>)" + got);
        break;
      }
      case JointType::Free:
      case JointType::Planar: {
        for (Index k = iq; k < iq + j.nq; ++k)
          if (finite(model.lowerLimits()[k]) || finite(model.upperLimits()[k]))
            fail(what + ": URDF " + (j.type == JointType::Free ? "floating" : "planar") + " joints have no position limits");
        for (Index k = iv; k < iv + j.nv; ++k)
          if (finite(model.velocityLimits()[k]) || finite(model.effortLimits()[k]))
            fail(what + ": URDF " + (j.type == JointType::Free ? "floating" : "planar") +
                 " joints have no velocity or effort limits");
        break;
      }
      case JointType::Fixed: break;
    }
  }
  // fixed joints of the frames (frames 0 … bodies() − 1 are the bodies' own): "<frame>_joint", made unique
  std::vector<std::string> frame_joint(static_cast<size_t>(model.frames()));
  for (Index f = model.bodies(); f < model.frames(); ++f) {
    std::string name = model.frame(f).name + "_joint";
    for (int k = 1; joint_names.count(name) || name == "root_joint"; ++k)
      name = model.frame(f).name + "_joint_" + std::to_string(k);
    joint_names.insert(name);
    frame_joint[static_cast<size_t>(f)] = name;
  }

  std::vector<std::vector<Index>> frames_of(static_cast<size_t>(model.bodies()));  // each body's declared frames
  for (Index f = model.bodies(); f < model.frames(); ++f) frames_of[static_cast<size_t>(model.frame(f).body)].push_back(f);

  writer_detail::Writer w;
  std::ostringstream& os = w.os();
  os << "<?xml version=\"1.0\"?>\n";
  os << "<!-- written by unidyn::urdf::toUrdf (include/unidyn/io/urdf_writer.hpp) -->\n";
  os << "<robot name=\"" << escape(robot_name) << "\">\n";
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<double>& j = model.joint(i);
    if (i > 0) {
      const char* type = "fixed";
      const Index iq = model.qIndex(i), iv = model.vIndex(i);
      const bool continuous = j.type == JointType::Revolute && std::isinf(model.lowerLimits()[iq]);
      switch (j.type) {
        case JointType::Revolute: type = continuous ? "continuous" : "revolute"; break;
        case JointType::Prismatic: type = "prismatic"; break;
        case JointType::Free: type = "floating"; break;
        case JointType::Planar: type = "planar"; break;
        default: type = "fixed";
      }
      os << "  <joint name=\"" << escape(model.jointName(i)) << "\" type=\"" << type << "\">\n";
      os << "    <parent link=\"" << escape(model.bodyName(model.parent(i))) << "\"/>\n";
      os << "    <child link=\"" << escape(model.bodyName(i)) << "\"/>\n";
      w.origin(model.jointPlacement(i), "    ");
      if (j.type == JointType::Revolute || j.type == JointType::Prismatic) {
        os << "    <axis xyz=\"";
        w.vec(j.axis);
        os << "\"/>\n";
        if (!continuous) {
          os << "    <limit lower=\"";
          w.num(model.lowerLimits()[iq]);
          os << "\" upper=\"";
          w.num(model.upperLimits()[iq]);
          os << "\" effort=\"";
          w.num(model.effortLimits()[iv]);
          os << "\" velocity=\"";
          w.num(model.velocityLimits()[iv]);
          os << "\"/>\n";
        } else if (std::isfinite(model.effortLimits()[iv])) {
          os << "    <limit effort=\"";
          w.num(model.effortLimits()[iv]);
          os << "\" velocity=\"";
          w.num(model.velocityLimits()[iv]);
          os << "\"/>\n";
        }
      } else if (j.type == JointType::Planar) {
        os << "    <axis xyz=\"0 0 1\"/>\n";
      }
      os << "  </joint>\n";
    }
    const RigidInertia<double>& M = model.inertia(i);
    if (M.mass == 0.0) {
      os << "  <link name=\"" << escape(model.bodyName(i)) << "\"/>\n";
    } else {
      const Matrix3<double> Ic = M.inertiaAboutCom();
      const auto sym = [&](int r, int c) { return 0.5 * (Ic(r, c) + Ic(c, r)); };
      os << "  <link name=\"" << escape(model.bodyName(i)) << "\">\n";
      os << "    <inertial>\n";
      w.origin(Transform<double>::translation(M.com()), "      ");
      os << "      <mass value=\"";
      w.num(M.mass);
      os << "\"/>\n";
      os << "      <inertia";
      const std::pair<const char*, double> moments[] = {{"ixx", Ic(0, 0)},   {"ixy", sym(0, 1)}, {"ixz", sym(0, 2)},
                                                        {"iyy", Ic(1, 1)},   {"iyz", sym(1, 2)}, {"izz", Ic(2, 2)}};
      for (const auto& [name, value] : moments) {
        os << ' ' << name << "=\"";
        w.num(value);
        os << '"';
      }
      os << "/>\n";
      os << "    </inertial>\n";
      os << "  </link>\n";
    }
    for (Index f : frames_of[static_cast<size_t>(i)]) {
      const Frame<double>& fr = model.frame(f);
      os << "  <joint name=\"" << escape(frame_joint[static_cast<size_t>(f)]) << "\" type=\"fixed\">\n";
      os << "    <parent link=\"" << escape(model.bodyName(i)) << "\"/>\n";
      os << "    <child link=\"" << escape(fr.name) << "\"/>\n";
      w.origin(fr.placement, "    ");
      os << "  </joint>\n";
      os << "  <link name=\"" << escape(fr.name) << "\"/>\n";
    }
  }
  os << "</robot>\n";
  return os.str();
}

}  // namespace unidyn::urdf
