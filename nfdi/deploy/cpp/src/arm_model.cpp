// Building the arm: the URDF parsed by Pinocchio, locked joints, the fingerprint.
#include "arm_model.hpp"

#include <cmath>
#include <cstring>

#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include "arm_model_impl.hpp"
#include "sha256.hpp"

namespace nfdi {

namespace {

// The suffix nfdi's Python side gives, during the reduction, to a frame that is named like a
// locked joint but is not that joint's frame (Pinocchio finds a locked joint's frame by name
// alone: so100's link "gripper" and joint "gripper"); see nfdi/robot/robot.py.
const std::string kTemporary = std::string("\0nfdi", 5);

pinocchio::Model reduced_model(pinocchio::Model& full, const std::vector<LockedJoint>& locked) {
  std::vector<pinocchio::JointIndex> ids;
  Eigen::VectorXd q_lock = pinocchio::neutral(full);
  for (const LockedJoint& lj : locked) {
    if (!full.existJointName(lj.name))
      throw ModelError("the URDF has no joint '" + lj.name + "' to lock");
    pinocchio::JointIndex id = full.getJointId(lj.name);
    int nq = full.nqs[id], iq = full.idx_qs[id];
    if (static_cast<int>(lj.position.size()) != nq)
      throw ModelError("locked joint '" + lj.name + "' has " + std::to_string(nq) +
                       " coordinates; the data file gives " +
                       std::to_string(lj.position.size()));
    for (int i = 0; i < nq; ++i) q_lock[iq + i] = lj.position[i];
    ids.push_back(id);
  }
  if (ids.empty()) return full;
  std::vector<size_t> renamed;
  for (pinocchio::JointIndex id : ids)
    for (size_t f = 0; f < full.frames.size(); ++f)
      if (full.frames[f].name == full.names[id] &&
          full.frames[f].type != pinocchio::FrameType::JOINT) {
        full.frames[f].name += kTemporary;
        renamed.push_back(f);
      }
  pinocchio::Model reduced;
  try {
    pinocchio::buildReducedModel(full, ids, q_lock, reduced);
  } catch (const std::exception& e) {
    throw ModelError(std::string("Pinocchio cannot lock the joints: ") + e.what());
  }
  for (size_t f : renamed) full.frames[f].name.resize(full.frames[f].name.size() - 5);
  return reduced;
}

void check_serial(const pinocchio::Model& model) {
  if (model.njoints <= 1) throw ModelError("the arm has no moving joint");
  for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(model.njoints); ++j) {
    if (model.nqs[j] != model.nvs[j] || model.nvs[j] != 1)
      throw ModelError("joint '" + model.names[j] + "' has " + std::to_string(model.nqs[j]) +
                       " coordinates and " + std::to_string(model.nvs[j]) +
                       " velocities; nfdi needs one of each per joint");
    if (model.parents[j] != j - 1)
      throw ModelError("not a serial chain at joint '" + model.names[j] + "'");
  }
}

// numpy's round(x, 12) + 0.0: rint(x · 10¹²) / 10¹² (rint rounds half to even), −0 → 0
void put_canonical(Sha256& h, const double* values, size_t count) {
  for (size_t i = 0; i < count; ++i) {
    double y = std::nearbyint(values[i] * 1e12) / 1e12 + 0.0;
    unsigned char bytes[sizeof(double)];
    std::memcpy(bytes, &y, sizeof y);  // numpy's tobytes(): native byte order
    h.update(bytes, sizeof bytes);
  }
}

const Eigen::Vector3d* joint_axis(const pinocchio::JointModel& joint) {
  // the joint types whose Python binding has an ``axis`` (the Python fingerprint hashes it)
  const auto& variant = joint.toVariant();
  if (auto* r = boost::get<pinocchio::JointModelRevoluteUnaligned>(&variant)) return &r->axis;
  if (auto* p = boost::get<pinocchio::JointModelPrismaticUnaligned>(&variant)) return &p->axis;
  if (auto* hl = boost::get<pinocchio::JointModelHelicalUnaligned>(&variant)) return &hl->axis;
  return nullptr;
}

}  // namespace

ArmModel::ArmModel(const std::string& urdf_xml, const std::vector<LockedJoint>& locked)
    : impl_(new Impl) {
  pinocchio::Model full;
  try {
    pinocchio::urdf::buildModelFromXML(urdf_xml, full);
  } catch (const std::exception& e) {
    throw ModelError(std::string("Pinocchio cannot build the model from the URDF: ") + e.what());
  }
  impl_->model = reduced_model(full, locked);
  check_serial(impl_->model);
  impl_->data = pinocchio::Data(impl_->model);
  n_ = impl_->model.nv;
  impl_->q = Eigen::VectorXd::Zero(n_);
  impl_->v = Eigen::VectorXd::Zero(n_);
  impl_->tau = Eigen::VectorXd::Zero(n_);
  for (int j = 1; j < impl_->model.njoints; ++j) joint_names_.push_back(impl_->model.names[j]);
}

ArmModel::~ArmModel() = default;

std::string ArmModel::fingerprint() const {
  const pinocchio::Model& model = impl_->model;
  Sha256 h;
  for (int j = 1; j < model.njoints; ++j) {
    const pinocchio::JointModel& joint = model.joints[j];
    h.update(joint.shortname());
    if (const Eigen::Vector3d* axis = joint_axis(joint)) put_canonical(h, axis->data(), 3);
    Eigen::Matrix<double, 4, 4, Eigen::RowMajor> placement =
        model.jointPlacements[j].toHomogeneousMatrix();
    put_canonical(h, placement.data(), 16);
  }
  std::vector<double> parameters;
  for (int j = 1; j <= n_; ++j) {
    Eigen::Matrix<double, 10, 1> pi = model.inertias[j].toDynamicParameters();
    parameters.insert(parameters.end(), pi.data(), pi.data() + 10);
  }
  put_canonical(h, parameters.data(), parameters.size());
  Eigen::Vector3d gravity = model.gravity.linear();
  put_canonical(h, gravity.data(), 3);
  return h.hexdigest().substr(0, 16);
}

}  // namespace nfdi
