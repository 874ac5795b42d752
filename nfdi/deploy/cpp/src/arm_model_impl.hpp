// What ArmModel holds: Pinocchio's reduced model, its Data and the state's buffers (shared by
// arm_model.cpp, which builds them, and arm_terms.cpp, which evaluates the terms).
#pragma once

#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>

#include "arm_model.hpp"

namespace nfdi {

struct ArmModel::Impl {
  pinocchio::Model model;
  pinocchio::Data data;
  Eigen::VectorXd q, v, tau;
};

}  // namespace nfdi
