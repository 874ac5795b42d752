// A controller's own robot model (nfdi.control.own_model.RobotModel, docs/src/theory.md §9.9):
// the robot of the file's OwnRobotData built as nfdi builds it (its URDF text and locked
// joints), its bodies' inertias replaced by the file's, its joints and fingerprint checked
// against the file. Shared by the velocity estimate and the latency predictor.
#pragma once

#include <memory>
#include <string>

#include "arm_model.hpp"
#include "data_file.hpp"

namespace nfdi {

// `what` names the model in the messages ("the velocity estimate", "the latency predictor");
// throws DataError (NFDI_E_MISMATCH) or ModelError.
std::unique_ptr<ArmModel> build_own_robot(const OwnRobotData& robot, const DnfData& d,
                                          const std::string& what);

}  // namespace nfdi
