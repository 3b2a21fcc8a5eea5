#pragma once
/// The URDF loader's inertia policy (LoadOptions::inertia, `--inertia keep|repair|reject`), applied per link and
/// then per joint; core library (no urdfdom).
///
/// Per link (its inertia as written, in the link frame; rules in model/inertia_check.hpp, relative to tr I, so
/// rounding never counts; an explicit mass 0 with no inertia is a massless link, as a missing <inertial> is):
///   keep    load it as written (as Pinocchio does, so results stay comparable with it), one warning per link
///   repair  nearestConsistentInertia (same mass and COM, principal moments projected onto the triangle
///           inequality's cone), reported; mass 0 with rotational inertia becomes massless
///   reject  error naming the link
/// Per joint, on the loaded model: a joint that moves no inertia (jointsMovingNoInertia: the dynamics would be
/// singular, e.g. Romeo's fingertips) is an error under keep and reject, naming it; repair bounds the inertia of
/// its body (boundInertia, MuJoCo's boundmass/boundinertia: LoadOptions::bound_mass, bound_inertia), reported.
/// Each change or warning is a LoadReport::InertiaIssue and a line of LoadReport::warnings.

#include <string>
#include <vector>

#include "unidyn/model/inertia_check.hpp"

namespace unidyn::urdf {

/// What the inertia policy found: a link (or, for a joint that moves no inertia, the joint's body) and what was done.
struct InertiaIssue {
  std::string link;     // the URDF link whose inertia violates consistency ("" for a joint's issue)
  std::string joint;    // the joint that moves no inertia ("" for a link's issue)
  std::string body;     // the model body that carries it
  std::string problem;  // the violation
  std::string action;   // "kept as written", "repaired: ...", "bounded: ..."
  std::string message;  // the warning, as in LoadReport::warnings
};

namespace detail {

/// The inertia of link `link` (carried by body `body`) under `policy`; issues and warnings appended.
inline RigidInertia<double> linkInertiaUnderPolicy(const RigidInertia<double>& M, InertiaPolicy policy,
                                                   const std::string& link, const std::string& body,
                                                   std::vector<InertiaIssue>& issues, std::vector<std::string>& warnings) {
  const std::string problem = inertiaViolation(M);
  if (problem.empty()) return M;
  const std::string what = "link '" + link + "'";
  if (policy == InertiaPolicy::Reject) validate::fail(what + ": " + problem);
  if (policy == InertiaPolicy::Keep) {
    warnings.push_back(what + ": " + problem +
                       "; loaded as written, as Pinocchio does (inertia policy 'repair' replaces it by the nearest "
                       "physically consistent inertia, 'reject' refuses it)");
    issues.push_back({link, "", body, problem, "kept as written", warnings.back()});
    return M;
  }
  const RigidInertia<double> R = nearestConsistentInertia(M);
  const std::string action =
      R.mass == 0.0 ? std::string("repaired: made massless (its rotational inertia dropped)")
                    : "repaired: principal moments " + validate::vec(principalMoments(M).eigenvalues()) + " -> " +
                          validate::vec(principalMoments(R).eigenvalues()) + " (same mass, centre of mass and axes)";
  warnings.push_back(what + ": " + problem + "; " + action);
  issues.push_back({link, "", body, problem, action, warnings.back()});
  return R;
}

/// The message for joint `i` of `m` moving no inertia, under keep or reject.
inline std::string movesNoInertia(const Model<double>& m, Index i) {
  return "joint '" + m.jointName(i) + "' (body '" + m.bodyName(i) +
         "'): the bodies it moves have no inertia along its motion, which makes the dynamics singular; the inertia "
         "policy 'repair' (--inertia repair) bounds its body's inertia";
}

}  // namespace detail
}  // namespace unidyn::urdf
