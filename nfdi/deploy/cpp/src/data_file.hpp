// The data directory nfdi writes for one arm's DNF controller (docs/src/deploy.md):
// dnf.json (format, law version, robot, gains, the sector model's antecedents, the priors,
// the weights) and the URDF text it names. read_data_directory checks every field and
// returns the values the law needs; it throws DataError naming the file and the field.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "arm_model.hpp"

namespace nfdi {

struct DataError : std::runtime_error {
  DataError(int status, const std::string& message)
      : std::runtime_error(message), status(status) {}
  int status;  // an nfdi_status
};

enum class LearningLaw { Normalized, Printed, Off };
enum class Structure { Product, Additive };
enum class PremiseKind { Entries, Paper };

struct Entry {
  char group;  // 'D', 'C' or 'g'
  int a, b;    // 0-based; b = 0 for g; a <= b for D
};

// A robot a controller's own model runs on (nfdi.control.own_model.RobotModel): the robot the
// DNF's physical priors were fitted to, built from its URDF text and locked joints, its bodies'
// inertias replaced by the file's (the perturbed robot exists only in memory on the Python
// side), its fingerprint checked (own_robot.hpp).
struct OwnRobotData {
  std::string name, fingerprint, urdf_xml;
  std::vector<LockedJoint> locked;
  std::vector<double> inertias;       // n × 13: mass, centre of mass (3), inertia (3 × 3)
};

// The velocity estimate of docs/src/theory.md §9.9 (nfdi.control.velocity_estimate): an
// extended-state observer on the robot the DNF's physical priors were fitted to.
struct VelocityEstimateData {
  bool on = false;                    // the file's DNF runs it (velocity_estimate not null)
  double bandwidth = 0.0;             // ω_o (rad/s)
  double l1 = 0.0, l2 = 0.0, l3 = 0.0;  // the observer gains (poles at exp(−ω_o δ))
  // the loop latency L = d δ + ρ the DNF is told: the observer is fed the torque held over the
  // period its measurement closes (0: u(k−1))
  double torque_latency = 0.0, remainder = 0.0;
  int periods = 0;
  OwnRobotData robot;                 // the observer's own model
};

// The latency predictor of docs/src/theory.md §9.10 (nfdi.control.latency_predictor): the
// DNF's own robot model run forward over min(t_k, L) from the delayed measurement.
struct PredictorData {
  bool on = false;                    // the file's DNF runs it (predictor not null)
  double latency = 0.0;               // L (s), the latency the DNF is told
  int periods = 0;                    // d, L = d δ + ρ
  double remainder = 0.0;             // ρ, 0 ≤ ρ < δ
  OwnRobotData robot;                 // the predictor's own model
};

struct DnfData {
  // robot
  std::string robot_name;
  int n = 0;
  std::vector<std::string> joint_names;
  std::string fingerprint;
  std::string urdf_xml;
  std::vector<LockedJoint> locked;
  std::vector<double> effort_limit;  // n, +inf where not limited
  // gains: the resolved per-joint values (nfdi.control.gains.ResolvedGains) and the choices
  double delta = 0.0;                      // δ
  std::vector<double> lam, r0, r, eta, a;  // Λ, r_0, r, η, a(k)
  double alpha_M = 0.0;                    // α_M
  double sigma = 0.0;                      // σ
  double alpha0 = 0.0;                     // α_0
  double p_start = 0.0, p_min = 0.0, p_max = 0.0;  // p (weight bound)
  double h_start = 0.0, h_min = 0.0, h_max = 0.0;  // h (G = h I)
  bool adaptive = true;         // vsc_adaptation
  bool derived = false;         // sector_denominator
  LearningLaw learning_law = LearningLaw::Normalized;
  bool previous_regressor = true;  // learning_regressor
  bool anti_windup = true;
  bool realign = true;          // after_clip: "realign" (true) or "assigned"
  bool use_un = true;
  bool theta_measured = true;  // theta_source
  // the sector model's antecedents
  Structure structure = Structure::Product;
  PremiseKind premise_kind = PremiseKind::Entries;
  std::vector<Entry> entries;   // premise_kind == Entries
  double paper[6] = {0, 0, 0, 0, 0, 0};  // beta_c, beta_s, a4, b4, a5, b5
  int p = 0;                    // premises
  int m = 0;                    // rules
  std::vector<double> z_lower, z_upper;        // p
  std::vector<double> box_lower, box_upper;    // 2n, empty: no box
  // priors M_i^0 (m, n, n), A_i^0 (m, n, 2n), b_i^0 (m, n), row-major
  std::vector<double> M0, A0, b0;
  // weights in the paper's layout (n, (3n+1) m), row-major: W_0 (empty: 0) and Ŵ(0)
  std::vector<double> W0, W_start;
  VelocityEstimateData estimate;
  PredictorData predictor;
};

DnfData read_data_directory(const std::string& directory);

}  // namespace nfdi
