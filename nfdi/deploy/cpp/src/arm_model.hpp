// The arm's dynamics terms from Pinocchio (docs/src/theory.md §0): the reduced model nfdi
// builds (the checked URDF text, locked joints at their positions), its fingerprint, and
// D(q), C(q, q̇), g(q) at one state. The only part of the library that includes Pinocchio
// (one translation unit: Pinocchio's algorithms are the slow part of the build).
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace nfdi {

struct LockedJoint {
  std::string name;
  std::vector<double> position;  // the joint's configuration (nq entries)
};

class ArmModel {
 public:
  // Builds the model; throws ModelError (Pinocchio refused the URDF or the locked joints, or
  // the arm is not a serial chain with one coordinate per joint).
  ArmModel(const std::string& urdf_xml, const std::vector<LockedJoint>& locked);
  ~ArmModel();
  ArmModel(const ArmModel&) = delete;
  ArmModel& operator=(const ArmModel&) = delete;

  int n() const { return n_; }
  const std::vector<std::string>& joint_names() const { return joint_names_; }

  // nfdi.robot.Robot.fingerprint, computed the same way: SHA-256 (16 hex digits) of the
  // joints' short type names and axes, the joint placements, the inertial parameters and
  // gravity, each rounded to 12 decimals (numpy's round: rint(x·1e12)/1e12, −0 made 0).
  std::string fingerprint() const;

  // D (row-major n × n, both triangles: crba's upper triangle mirrored, as nfdi's Robot
  // does), C (row-major n × n), g (n) at (q, q̇); a null output is not computed. No
  // allocation, no exception (the sizes were fixed at construction).
  void terms(const double* q, const double* v, double* D, double* C, double* g) noexcept;

  // The floor of any controller that needs the dynamics: Pinocchio's crba,
  // computeCoriolisMatrix and computeGeneralizedGravity called directly, nothing copied.
  void raw_terms(const double* q, const double* v) noexcept;

  // Replace the inertias of the reduced model's bodies (arm_observer.cpp): per joint j = 1..n,
  // 13 numbers: the mass, the centre of mass (3) and the rotational inertia about it (3 × 3,
  // row-major), as Pinocchio's Inertia(mass, lever, inertia) takes them (a robot nfdi perturbed
  // in memory: nfdi.robot.Robot.perturbed). Throws ModelError on a wrong count.
  void set_inertias(const std::vector<double>& values);

  // q̈ = aba(q, q̇, u) (n each): Pinocchio's articulated-body algorithm, as nfdi's
  // Robot.aba calls it. No allocation, no exception.
  void acceleration(const double* q, const double* v, const double* u, double* qdd) noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int n_ = 0;
  std::vector<std::string> joint_names_;
};

struct ModelError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace nfdi
