#pragma once
/// unidyn: a header-only unified dynamics library for robot manipulator systems.
/// This header brings in the whole core library (not the reference operators, which are for tests).

#include "unidyn/spatial/types.hpp"
#include "unidyn/spatial/motion.hpp"
#include "unidyn/spatial/transform.hpp"
#include "unidyn/spatial/inertia.hpp"
#include "unidyn/spatial/exp_log.hpp"
#include "unidyn/spatial/quaternion.hpp"
#include "unidyn/model/joint.hpp"
#include "unidyn/model/joint_configuration.hpp"
#include "unidyn/model/model.hpp"
#include "unidyn/model/configuration.hpp"
#include "unidyn/model/builder.hpp"
#include "unidyn/model/data.hpp"
#include "unidyn/model/partition.hpp"
#include "unidyn/algorithm/kinematics.hpp"
#include "unidyn/algorithm/jacobian.hpp"
#include "unidyn/algorithm/rnea.hpp"
#include "unidyn/algorithm/crba.hpp"
#include "unidyn/algorithm/aba.hpp"
#include "unidyn/algorithm/ltdl.hpp"
#include "unidyn/algorithm/energy.hpp"
#include "unidyn/algorithm/passive.hpp"
#include "unidyn/algorithm/dynamics.hpp"
#include "unidyn/algorithm/reduced.hpp"
#include "unidyn/algorithm/cooperative.hpp"
#include "unidyn/algorithm/impact.hpp"

#define UNIDYN_VERSION_MAJOR 0
#define UNIDYN_VERSION_MINOR 1
#define UNIDYN_VERSION_PATCH 0
