#include "own_robot.hpp"

#include "nfdi/dnf.h"

namespace nfdi {

std::unique_ptr<ArmModel> build_own_robot(const OwnRobotData& r, const DnfData& d,
                                          const std::string& what) {
  std::unique_ptr<ArmModel> arm(new ArmModel(r.urdf_xml, r.locked));
  if (arm->n() != d.n)
    throw DataError(NFDI_E_MISMATCH, what + "'s URDF builds an arm of " +
                                         std::to_string(arm->n()) + " joints; the DNF has " +
                                         std::to_string(d.n));
  for (int j = 0; j < d.n; ++j)
    if (arm->joint_names()[j] != d.joint_names[j])
      throw DataError(NFDI_E_MISMATCH, "joint " + std::to_string(j) + " of " + what +
                                           "'s arm is '" + arm->joint_names()[j] +
                                           "'; the DNF's is '" + d.joint_names[j] + "'");
  arm->set_inertias(r.inertias);
  const std::string mine = arm->fingerprint();
  if (mine != r.fingerprint)
    throw DataError(NFDI_E_MISMATCH,
                    what + "'s robot '" + r.name + "' (its URDF with the file's inertias) "
                    "has fingerprint " + mine + ", not " + r.fingerprint +
                    " as the data file says: write the data directory again");
  return arm;
}

}  // namespace nfdi
