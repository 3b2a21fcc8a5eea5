#pragma once
/// A rigidly held object and the grasps that hold it (paper sections 5.4 and 7): the object is a free rigid body
/// outside the robot's tree; each grasp welds a named robot frame (6D) to a grasp frame on the object. Any subset
/// of the robot's frames may grasp; the rest stay free.
///
/// Conventions (the paper's, notes section 3): every grasp frame's twist Ve and wrench fe in its own axes at its
/// origin, angular (moment) first; the object's twist Vo and wrench fo in the object frame. A grasp's `placement`
/// is the Transform from the robot frame to the object frame (the object frame's pose in the robot frame; object
/// pose = frame pose · placement). With W_e = placement_e^{-1} (object → grasp frame e) the grasp matrix
///   Ve = W Vo,  fo = W^T fe,  W = [W_1; …; W_m]  (6m × 6)
/// is constant (Ẇ Vo = 0 of Eq. 45 vanishes): a rigid grasp in body coordinates. fe is the wrench robot frame e
/// exerts on the object; the object exerts −fe on the robot.
///
/// CooperativeSystem is built once (it allocates) and read-only after, like Model; it keeps a reference to the
/// robot's Model, which must outlive it.

#include <string>
#include <vector>

#include "unidyn/algorithm/kinematics.hpp"
#include "unidyn/model/inertia_check.hpp"
#include "unidyn/spatial/exp_log.hpp"

namespace unidyn {

/// The held object: a free rigid body. `com` in the object frame; `inertia` about the centre of mass, object axes.
template <typename S>
struct RigidObject {
  S mass = S(1);
  Vector3<S> com = Vector3<S>::Zero();
  Matrix3<S> inertia = Matrix3<S>::Identity();
  /// Mo: the spatial inertia about the object frame's origin, object coordinates.
  RigidInertia<S> spatialInertia() const { return RigidInertia<S>::fromMassComInertia(mass, com, inertia); }
};

/// One rigid 6D grasp: robot frame `frame` (a Model frame id) welded to the object; `placement` is the Transform
/// from that frame to the object frame.
template <typename S>
struct Grasp {
  Index frame = 0;
  Transform<S> placement;
};

template <typename S>
class CooperativeSystem {
 public:
  /// Throws ModelError for an inconsistent object (naming `object.mass`, `object.inertia`, ...), no grasp, a frame
  /// id out of range, two grasps on one frame, or a non-finite placement (naming `grasps[e]`).
  CooperativeSystem(const Model<S>& robot, const RigidObject<S>& object, std::vector<Grasp<S>> grasps)
      : robot_(&robot), object_(object), grasps_(std::move(grasps)) {
    checkObject();
    const Index m = static_cast<Index>(grasps_.size());
    if (m == 0) throw ModelError("unidyn: cooperative system: no grasp (grasps is empty)");
    std::vector<char> support(static_cast<size_t>(robot.bodies()), 0);
    for (Index e = 0; e < m; ++e) {
      const Grasp<S>& g = grasps_[static_cast<size_t>(e)];
      const std::string where = "grasps[" + std::to_string(e) + "]";
      if (g.frame < 0 || g.frame >= robot.frames())
        throw ModelError("unidyn: cooperative system: " + where + ".frame: frame id " + std::to_string(g.frame) +
                         " is out of range [0, " + std::to_string(robot.frames()) + ")");
      for (Index k = 0; k < e; ++k)
        if (grasps_[static_cast<size_t>(k)].frame == g.frame)
          throw ModelError("unidyn: cooperative system: " + where + ".frame: frame '" + robot.frame(g.frame).name +
                           "' already grasps (grasps[" + std::to_string(k) + "])");
      if (!g.placement.E.allFinite() || !g.placement.r.allFinite() ||
          !(g.placement.E * g.placement.E.transpose()).isIdentity(S(1e-9)))
        throw ModelError("unidyn: cooperative system: " + where + ".placement is not a finite rigid transform");
      frames_.push_back(g.frame);
      X_og_.push_back(g.placement.inverse());
      for (Index i = robot.frame(g.frame).body; i >= 0; i = robot.parent(i)) support[static_cast<size_t>(i)] = 1;
    }
    for (Index i = 0; i < robot.bodies(); ++i)
      if (support[static_cast<size_t>(i)]) support_.push_back(i);

    Mo_ = object_.spatialInertia().toMatrix();
    Mo_inv_ = Mo_.inverse();
    W_.resize(6 * m, 6);
    for (Index e = 0; e < m; ++e) W_.middleRows(6 * e, 6) = X_og_[static_cast<size_t>(e)].toMatrix();
    // W Mo^{-1} W^T: the object's part of the grasps' inverse inertia, constant in body coordinates
    WMoinvWt_ = W_ * Mo_inv_ * W_.transpose();
    // Internal wrenches: grasp e pushes with unit wrench u_k, grasp 0 with the opposite wrench carried to its frame,
    // f_0 = −W_0^{-T} W_e^T u_k, so W^T f = W_e^T u_k − W_0^T W_0^{-T} W_e^T u_k = 0. 6(m−1) independent columns
    // (one grasp e each), in physical units: a squeeze between grasp e and grasp 0.
    E_int_ = MatrixX<S>::Zero(6 * m, 6 * (m - 1));
    const Matrix6<S> W0_invT = X_og_[0].inverse().toMatrix().transpose();  // W_0^{-T}: force, object → grasp 0
    for (Index e = 1; e < m; ++e) {
      E_int_.block(6 * e, 6 * (e - 1), 6, 6).setIdentity();
      E_int_.block(0, 6 * (e - 1), 6, 6) = -W0_invT * W_.middleRows(6 * e, 6).transpose();
    }
  }

  const Model<S>& robot() const { return *robot_; }
  const RigidObject<S>& object() const { return object_; }
  Index grasps() const { return static_cast<Index>(grasps_.size()); }  // m
  const Grasp<S>& grasp(Index e) const { return grasps_[static_cast<size_t>(e)]; }
  /// The grasping frames' ids, in grasp order (the rows 6e..6e+5 of every stacked quantity; pass them to
  /// ReducedWorkspace to get the reduced operators of these frames).
  const std::vector<Index>& frames() const { return frames_; }
  /// W_e = placement_e^{-1}: the Transform from the object frame to grasp frame e.
  const Transform<S>& objectToGrasp(Index e) const { return X_og_[static_cast<size_t>(e)]; }
  /// Mo (6 × 6, about the object frame's origin, object coordinates) and its inverse.
  const Matrix6<S>& objectInertia() const { return Mo_; }
  const Matrix6<S>& objectInertiaInverse() const { return Mo_inv_; }
  /// W (6m × 6): Ve = W Vo, fo = W^T fe.
  const MatrixX<S>& graspMatrix() const { return W_; }
  /// W Mo^{-1} W^T (6m × 6m): the object's share of H + W Mo^{-1} W^T, the matrix solved for fe.
  const MatrixX<S>& objectInverseInertiaAtGrasps() const { return WMoinvWt_; }
  /// A basis of the internal wrenches, the null space of W^T (6m × 6(m−1)): column block e−1 squeezes between grasp
  /// e and grasp 0 (not orthonormal; its columns have the units of a wrench).
  const MatrixX<S>& internalWrenchBasis() const { return E_int_; }
  /// The bodies on the paths from the root to the grasping frames, ascending (parents before children).
  const std::vector<Index>& supportBodies() const { return support_; }

  /// The object frame's placement (world → object) through grasp e: placement_e · (world → frame e). After
  /// forwardKinematics.
  Transform<S> objectPlacement(const Data<S>& data, Index e = 0) const {
    const Frame<S>& fr = robot_->frame(frames_[static_cast<size_t>(e)]);
    return grasps_[static_cast<size_t>(e)].placement * (fr.placement * data.X_world[fr.body]);
  }
  /// The object's twist (object coordinates) through grasp e. After forwardKinematics with v.
  Motion<S> objectTwist(const Data<S>& data, Index e = 0) const {
    const Frame<S>& fr = robot_->frame(frames_[static_cast<size_t>(e)]);
    return grasps_[static_cast<size_t>(e)].placement.apply(fr.placement.apply(data.V[fr.body]));
  }

 private:
  void checkObject() const {
    const auto bad = [](const std::string& what) { throw ModelError("unidyn: cooperative system: " + what); };
    if (!(object_.mass > S(0)) || !std::isfinite(detail::valueAsDouble(object_.mass)))
      bad("object.mass must be finite and > 0, got " + std::to_string(detail::valueAsDouble(object_.mass)));
    if (!object_.com.allFinite()) bad("object.com is not finite");
    if (!object_.inertia.allFinite()) bad("object.inertia is not finite");
    if (!object_.inertia.isApprox(object_.inertia.transpose(), S(1e-9)))
      bad("object.inertia is not symmetric");
    const std::string v = inertiaViolation(object_.spatialInertia());
    if (!v.empty()) bad("object.inertia is not physically consistent: " + v);
    if (!(principalMoments(object_.spatialInertia()).eigenvalues()[0] > S(0)))
      bad("object.inertia must be positive definite (a free object needs rotational inertia about every axis)");
  }

  const Model<S>* robot_;
  RigidObject<S> object_;
  std::vector<Grasp<S>> grasps_;
  std::vector<Index> frames_;
  std::vector<Transform<S>> X_og_;
  std::vector<Index> support_;
  Matrix6<S> Mo_, Mo_inv_;
  MatrixX<S> W_, WMoinvWt_, E_int_;
};

}  // namespace unidyn
