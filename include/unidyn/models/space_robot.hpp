#pragma once
/// The project's synthetic space robot family: a 500 kg cube base carrying m identical 7-DoF revolute arms
/// (m = 1, 2, 4, 8 in the tests and benchmarks; any m in 1..8 is accepted). Every number below is ours, written
/// out here and in the code, so the model is deterministic and reproducible. The URDF files in models/ are
/// generated from it (examples/make_space_robot_urdfs.cpp) and load back to the identical model.
///
///   const Model<double> robot = unidyn::models::spaceRobot<double>({/*arms=*/2});
///
/// Base: body `base`, a uniform 1 m cube of 500 kg, COM at its centre, inertia m (a² + a²) / 12 = 250/3 kg m²
/// about each axis (no products). Its joint is named `root_joint` (the name the URDF loader gives it, so the
/// URDF files load to an identical model); base mode and gravity come from SpaceRobotOptions.
///
/// Arms: arm i (1-based) has links `arm<i>_link1` … `arm<i>_link7` on revolute joints `arm<i>_joint1` …
/// `arm<i>_joint7`, and ends in the end-effector frame `arm<i>_ee` (declared end_effector = true, so
/// model.endEffectors() lists them in arm order) 0.1 m beyond the last joint along link 7's z axis.
/// Joint 1 sits at the arm's mount point on a cube face, its frame's z axis the outward face normal; joint k + 1
/// sits L_k along link k's z axis; so at q = 0 every arm is straight and points outward along its face normal,
/// its end-effector 2.4 m from the face. Joint axes, in the joint frames: z, y, z, y, z, y, z.
///
/// Arm parameters (the same for every arm). L: from joint k to joint k + 1 (link 7: to the end-effector).
/// COM c and inertia about the COM in link-k axes (full, non-diagonal, triangle inequality satisfied).
/// Limits: position ±q_max, velocity, effort.
///
///   k  axis  L [m]  mass [kg]  COM c [m]                 Ixx     Iyy     Izz     Ixy      Ixz      Iyz     [kg m²]  q_max  vel   effort
///   1  z     0.30   12         ( 0.010, -0.005, 0.150)   0.100   0.095   0.022    0.002   -0.003    0.001           3.0    2.0   150
///   2  y     0.50   11         (-0.008,  0.006, 0.250)   0.240   0.235   0.020   -0.002    0.004   -0.003           2.0    2.0   150
///   3  z     0.45   10         ( 0.006,  0.008, 0.225)   0.178   0.172   0.018    0.0015  -0.002    0.003           3.0    2.0   100
///   4  y     0.40    9         (-0.005, -0.007, 0.200)   0.128   0.124   0.016   -0.001    0.002    0.0015          2.0    2.0   100
///   5  z     0.35    8         ( 0.007,  0.004, 0.175)   0.089   0.086   0.014    0.001   -0.0015  -0.001           3.0    2.5    60
///   6  y     0.30    6         (-0.004,  0.006, 0.150)   0.050   0.048   0.011   -0.0008   0.001    0.0012          2.0    2.5    40
///   7  z     0.10    4         ( 0.003, -0.002, 0.050)   0.0070  0.0068  0.0072   0.0002  -0.0003   0.0001          3.0    2.5    40
///
/// One arm: 60 kg, 2.3 m from joint 1 to joint 7 plus 0.1 m to the end-effector. Total mass 500 + 60 m kg.
///
/// Mount points (base coordinates) and mount frames (the columns x', y', z' of the rotation from the joint-1
/// frame to the base; z' is the outward normal of the face). Arm i uses row i, whatever m is, so the model
/// with m arms is the first m arms of the 8-arm one: m = 2 is a symmetric dual-arm robot (±y faces), m = 4 adds
/// the ±x faces, m = 8 uses all six face centres plus two off-centre points on the ±x faces.
///
///   arm  face  point p [m]            x'          y'          z' (normal)
///   1    +y    ( 0,     0.5,   0   )  ( 1, 0, 0)  ( 0, 0,-1)  ( 0, 1, 0)
///   2    -y    ( 0,    -0.5,   0   )  ( 1, 0, 0)  ( 0, 0, 1)  ( 0,-1, 0)
///   3    +x    ( 0.5,   0,     0   )  ( 0, 0,-1)  ( 0, 1, 0)  ( 1, 0, 0)
///   4    -x    (-0.5,   0,     0   )  ( 0, 0, 1)  ( 0, 1, 0)  (-1, 0, 0)
///   5    +z    ( 0,     0,     0.5 )  ( 1, 0, 0)  ( 0, 1, 0)  ( 0, 0, 1)
///   6    -z    ( 0,     0,    -0.5 )  ( 1, 0, 0)  ( 0,-1, 0)  ( 0, 0,-1)
///   7    +x    ( 0.5,   0.25,  0.25)  ( 0, 1, 0)  ( 0, 0, 1)  ( 1, 0, 0)
///   8    -x    (-0.5,  -0.25, -0.25)  ( 0,-1, 0)  ( 0, 0, 1)  (-1, 0, 0)
///
/// Bodies are in arm order (depth first: base, arm1_link1 … arm1_link7, arm2_link1 …); q and v follow it.
/// Sizes: 1 + 7 m bodies; nq = 7 + 7 m and nv = 6 + 7 m for a 6-DoF base, nq = nv = 7 m for a fixed base.

#include <array>
#include <string>

#include "unidyn/model/builder.hpp"

namespace unidyn::models {

struct SpaceRobotOptions {
  int arms = 2;                                         // m, 1 to 8
  BaseMode base = BaseMode::FreeFloating;               // Mobile: a planar base joint (x, y, θ)
  Vector3<double> gravity = Vector3<double>::Zero();    // world coordinates; zero in orbit
  Matrix6<double> base_stiffness = Matrix6<double>::Zero();  // Kb, BaseMode::Flexible only (rest pose: identity)
  Matrix6<double> base_damping = Matrix6<double>::Zero();    // Db, BaseMode::Flexible only
};

/// "space_robot_1arm", "space_robot_2arms", … : the robot's name, and the stem of its URDF file in models/.
inline std::string spaceRobotName(int arms) {
  return "space_robot_" + std::to_string(arms) + (arms == 1 ? "arm" : "arms");
}

namespace detail {

struct SpaceRobotLink {
  double length, mass;
  double com[3];
  double ixx, iyy, izz, ixy, ixz, iyz;
  char axis;  // 'y' or 'z'
  double q_max, velocity, effort;
};

// The arm table of the header comment, row k − 1 for link k.
inline const std::array<SpaceRobotLink, 7>& spaceRobotArm() {
  static const std::array<SpaceRobotLink, 7> arm{{
      {0.30, 12.0, {0.010, -0.005, 0.150}, 0.100, 0.095, 0.022, 0.002, -0.003, 0.001, 'z', 3.0, 2.0, 150.0},
      {0.50, 11.0, {-0.008, 0.006, 0.250}, 0.240, 0.235, 0.020, -0.002, 0.004, -0.003, 'y', 2.0, 2.0, 150.0},
      {0.45, 10.0, {0.006, 0.008, 0.225}, 0.178, 0.172, 0.018, 0.0015, -0.002, 0.003, 'z', 3.0, 2.0, 100.0},
      {0.40, 9.0, {-0.005, -0.007, 0.200}, 0.128, 0.124, 0.016, -0.001, 0.002, 0.0015, 'y', 2.0, 2.0, 100.0},
      {0.35, 8.0, {0.007, 0.004, 0.175}, 0.089, 0.086, 0.014, 0.001, -0.0015, -0.001, 'z', 3.0, 2.5, 60.0},
      {0.30, 6.0, {-0.004, 0.006, 0.150}, 0.050, 0.048, 0.011, -0.0008, 0.001, 0.0012, 'y', 2.0, 2.5, 40.0},
      {0.10, 4.0, {0.003, -0.002, 0.050}, 0.0070, 0.0068, 0.0072, 0.0002, -0.0003, 0.0001, 'z', 3.0, 2.5, 40.0},
  }};
  return arm;
}

struct SpaceRobotMount {
  double p[3];
  double x[3], y[3], z[3];  // columns of the rotation joint-1 frame → base
};

// The mount table of the header comment, row i − 1 for arm i.
inline const std::array<SpaceRobotMount, 8>& spaceRobotMounts() {
  static const std::array<SpaceRobotMount, 8> mounts{{
      {{0.0, 0.5, 0.0}, {1, 0, 0}, {0, 0, -1}, {0, 1, 0}},
      {{0.0, -0.5, 0.0}, {1, 0, 0}, {0, 0, 1}, {0, -1, 0}},
      {{0.5, 0.0, 0.0}, {0, 0, -1}, {0, 1, 0}, {1, 0, 0}},
      {{-0.5, 0.0, 0.0}, {0, 0, 1}, {0, 1, 0}, {-1, 0, 0}},
      {{0.0, 0.0, 0.5}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
      {{0.0, 0.0, -0.5}, {1, 0, 0}, {0, -1, 0}, {0, 0, -1}},
      {{0.5, 0.25, 0.25}, {0, 1, 0}, {0, 0, 1}, {1, 0, 0}},
      {{-0.5, -0.25, -0.25}, {0, -1, 0}, {0, 0, 1}, {-1, 0, 0}},
  }};
  return mounts;
}

constexpr double kSpaceRobotBaseMass = 500.0;  // kg
constexpr double kSpaceRobotBaseEdge = 1.0;    // m, cube edge a
constexpr double kSpaceRobotToolOffset = 0.1;  // m, last joint → end-effector along link 7's z

}  // namespace detail

/// The space robot with `options.arms` arms (see the header comment for every parameter).
/// Throws ModelError if arms is not in 1..8, or if base_stiffness or base_damping is set for a base that is
/// not flexible.
template <typename S>
Model<S> spaceRobot(const SpaceRobotOptions& options = {}) {
  const int m = options.arms;
  if (m < 1 || m > 8)
    throw ModelError("unidyn: spaceRobot: the number of arms must be 1 to 8, got " + std::to_string(m));

  ModelBuilder<S> b;
  const double a = detail::kSpaceRobotBaseEdge, mb = detail::kSpaceRobotBaseMass;
  const S Ib = S(mb * (a * a + a * a) / 12.0);
  b.setBase("base", RigidInertia<S>::fromMassComInertia(S(mb), Vector3<S>::Zero(), Matrix3<S>(Ib * Matrix3<S>::Identity())),
            options.base, Joint<S>::planar(), "root_joint");
  if (options.base != BaseMode::Flexible && !(options.base_stiffness.isZero(0.0) && options.base_damping.isZero(0.0)))
    throw ModelError(std::string("unidyn: spaceRobot: base_stiffness and base_damping are for a flexible base, not a ") +
                     toString(options.base) + " one");
  if (options.base == BaseMode::Flexible)
    b.setBaseSpring(options.base_stiffness.template cast<S>(), options.base_damping.template cast<S>());

  const auto& arm = detail::spaceRobotArm();
  const auto& mounts = detail::spaceRobotMounts();
  for (int i = 1; i <= m; ++i) {
    const std::string prefix = "arm" + std::to_string(i) + "_";
    const detail::SpaceRobotMount& mt = mounts[i - 1];
    Matrix3<S> R;
    for (int r = 0; r < 3; ++r) {
      R(r, 0) = S(mt.x[r]);
      R(r, 1) = S(mt.y[r]);
      R(r, 2) = S(mt.z[r]);
    }
    std::string parent = "base";
    for (int k = 1; k <= 7; ++k) {
      const detail::SpaceRobotLink& l = arm[k - 1];
      const std::string link = prefix + "link" + std::to_string(k), joint = prefix + "joint" + std::to_string(k);
      const Transform<S> X_T = k == 1 ? Transform<S>::fromPose(R, Vector3<S>(S(mt.p[0]), S(mt.p[1]), S(mt.p[2])))
                                      : Transform<S>::translation(Vector3<S>(S(0), S(0), S(arm[k - 2].length)));
      Matrix3<S> Ic;
      Ic << S(l.ixx), S(l.ixy), S(l.ixz),  //
          S(l.ixy), S(l.iyy), S(l.iyz),    //
          S(l.ixz), S(l.iyz), S(l.izz);
      const Vector3<S> c(S(l.com[0]), S(l.com[1]), S(l.com[2]));
      b.addBody(link, parent, joint, Joint<S>::revolute(l.axis == 'z' ? Vector3<S>::UnitZ() : Vector3<S>::UnitY()), X_T,
                RigidInertia<S>::fromMassComInertia(S(l.mass), c, Ic));
      const auto one = [](double x) { return VectorX<S>::Constant(1, S(x)); };
      b.setLimits(joint, one(-l.q_max), one(l.q_max), one(l.velocity), one(l.effort));
      parent = link;
    }
    b.addFrame(prefix + "ee", parent, Transform<S>::translation(Vector3<S>(S(0), S(0), S(detail::kSpaceRobotToolOffset))),
               /*end_effector=*/true);
  }
  b.setGravity(options.gravity.template cast<S>());
  return b.build();
}

}  // namespace unidyn::models
