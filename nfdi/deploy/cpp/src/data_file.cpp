#include "data_file.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "json.hpp"
#include "nfdi/dnf.h"
#include "sha256.hpp"

namespace nfdi {

namespace {

const char* kFormat = "nfdi.deploy.dnf";

// Every DNFGains field of the law this library implements (nfdi.control.gains.DNFGains at
// LAW_VERSION 4: alpha_M_margin c arrives already applied, in resolved.alpha_M = c α_M). A
// field the file has and this list lacks is a choice added to the Python law later: refused
// by name, never ignored.
const std::set<std::string> kGainFields = {
    "lam", "r0", "r", "eta", "eta_scale", "sigma", "alpha_M", "weight_bound",
    "weight_bound_min", "weight_bound_max", "vsc_gain", "vsc_gain_min", "vsc_gain_max",
    "alpha0", "vsc_adaptation", "sector_denominator", "learning_law", "learning_regressor",
    "anti_windup", "after_clip", "use_un", "a", "theta_source", "weight_init",
    "weight_init_scale", "seed", "delta", "alpha_M_margin"};
const std::set<std::string> kTopFields = {
    "format", "format_version", "law_version", "written_by", "robot", "delta", "gains",
    "resolved", "model", "priors", "weights", "velocity_estimate", "predictor"};
struct Reader {
  std::string file;  // for messages

  [[noreturn]] void fail(int status, const std::string& what) const {
    throw DataError(status, file + ": " + what);
  }
  [[noreturn]] void bad(const std::string& what) const { fail(NFDI_E_FORMAT, what); }

  const Json& field(const Json& obj, const std::string& key, const std::string& where) const {
    if (!obj.is_object()) bad(where + " must be an object, got " + obj.describe());
    if (!obj.has(key)) bad(where + " has no field \"" + key + "\"");
    return obj.at(key, where);
  }

  double number(const Json& v, const std::string& where) const {
    if (!v.is_number()) bad(where + " must be a number, got " + v.describe());
    double x = v.number(where);
    if (!std::isfinite(x)) bad(where + " = " + v.describe() + " is not finite");
    return x;
  }

  int integer(const Json& v, const std::string& where) const {
    if (!v.is_integer()) bad(where + " must be an integer, got " + v.describe());
    double x = v.number(where);
    if (std::fabs(x) > 1e9) bad(where + " = " + v.describe() + " is out of range");
    return static_cast<int>(x);
  }

  std::string text(const Json& v, const std::string& where) const {
    if (!v.is_string()) bad(where + " must be a string, got " + v.describe());
    return v.string(where);
  }

  bool flag(const Json& v, const std::string& where) const {
    if (!v.is_bool()) bad(where + " must be true or false, got " + v.describe());
    return v.boolean(where);
  }

  std::vector<double> vector(const Json& v, size_t size, const std::string& where) const {
    if (!v.is_array()) bad(where + " must be an array of " + std::to_string(size) +
                           " numbers, got " + v.describe());
    const auto& items = v.array(where);
    if (items.size() != size)
      bad(where + " has " + std::to_string(items.size()) + " entries; expected " +
          std::to_string(size));
    std::vector<double> out;
    for (size_t i = 0; i < items.size(); ++i)
      out.push_back(number(items[i], where + "[" + std::to_string(i) + "]"));
    return out;
  }

  // {"shape": [...], "data": [...]} (row-major), checked against the expected shape
  std::vector<double> array(const Json& v, const std::vector<int>& shape,
                            const std::string& where) const {
    const Json& s = field(v, "shape", where);
    if (!s.is_array()) bad(where + ".shape must be an array");
    std::vector<int> got;
    for (size_t i = 0; i < s.array(where).size(); ++i)
      got.push_back(integer(s.array(where)[i], where + ".shape[" + std::to_string(i) + "]"));
    if (got != shape) {
      auto str = [](const std::vector<int>& d) {
        std::string t = "(";
        for (size_t i = 0; i < d.size(); ++i) t += (i ? ", " : "") + std::to_string(d[i]);
        return t + ")";
      };
      bad(where + " has shape " + str(got) + "; the model needs " + str(shape));
    }
    size_t count = 1;
    for (int d : shape) count *= static_cast<size_t>(d);
    return vector(field(v, "data", where), count, where + ".data");
  }

  std::string choice(const Json& gains, const std::string& key,
                     const std::vector<std::string>& valid) const {
    std::string value = text(field(gains, key, "gains"), "gains." + key);
    for (const auto& c : valid)
      if (value == c) return value;
    std::string list;
    for (const auto& c : valid) list += (list.empty() ? "'" : ", '") + c + "'";
    fail(NFDI_E_UNSUPPORTED, "DNFGains." + key + " = '" + value +
                                 "' is not a choice this library implements (" + list + ")");
  }
};

std::string read_file(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DataError(NFDI_E_FILE, "cannot open " + what + " '" + path + "'");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw DataError(NFDI_E_FILE, "cannot read " + what + " '" + path + "'");
  return buffer.str();
}

// `where`.urdf (a file of the directory, its SHA-256 checked) and `where`.locked_joints
void read_urdf(const Reader& rd, const Json& robot, const std::string& where,
               const std::string& directory, std::string& urdf_xml,
               std::vector<LockedJoint>& out) {
  std::string urdf = rd.text(rd.field(robot, "urdf", where), where + ".urdf");
  if (urdf.empty() || urdf.find('/') != std::string::npos || urdf.find('\\') != std::string::npos)
    rd.bad(where + ".urdf must name a file of the data directory, got \"" + urdf + "\"");
  std::string path = directory + "/" + urdf;
  urdf_xml = read_file(path, "the URDF");
  std::string want = rd.text(rd.field(robot, "urdf_sha256", where), where + ".urdf_sha256");
  Sha256 h;
  h.update(urdf_xml);
  std::string got = h.hexdigest();
  if (got != want)
    throw DataError(NFDI_E_MISMATCH, path + " is not the URDF text nfdi wrote (SHA-256 " +
                                         got + ", the data file says " + want +
                                         "); write the data directory again");
  const std::string lw = where + ".locked_joints";
  const Json& locked = rd.field(robot, "locked_joints", where);
  if (!locked.is_array()) rd.bad(lw + " must be an array");
  for (const Json& lj : locked.array(lw)) {
    LockedJoint j;
    j.name = rd.text(rd.field(lj, "name", lw + "[]"), lw + "[].name");
    const Json& pos = rd.field(lj, "position", lw + "[" + j.name + "]");
    if (!pos.is_array()) rd.bad(lw + "[" + j.name + "].position must be an array");
    j.position = rd.vector(pos, pos.array("position").size(), lw + "[" + j.name + "].position");
    out.push_back(j);
  }
}

void read_robot(const Reader& rd, const Json& robot, const std::string& directory,
                DnfData& d) {
  d.robot_name = rd.text(rd.field(robot, "name", "robot"), "robot.name");
  d.n = rd.integer(rd.field(robot, "n", "robot"), "robot.n");
  if (d.n < 1) rd.bad("robot.n must be ≥ 1");
  const Json& names = rd.field(robot, "joint_names", "robot");
  if (!names.is_array() || names.array("robot.joint_names").size() != size_t(d.n))
    rd.bad("robot.joint_names must list the " + std::to_string(d.n) + " moving joints");
  for (const Json& nm : names.array("robot.joint_names"))
    d.joint_names.push_back(rd.text(nm, "robot.joint_names[]"));
  d.fingerprint = rd.text(rd.field(robot, "fingerprint", "robot"), "robot.fingerprint");
  read_urdf(rd, robot, "robot", directory, d.urdf_xml, d.locked);
  const Json& effort = rd.field(robot, "effort_limit", "robot");
  if (!effort.is_array() || effort.array("robot.effort_limit").size() != size_t(d.n))
    rd.bad("robot.effort_limit must have " + std::to_string(d.n) + " entries (null: unlimited)");
  for (const Json& e : effort.array("robot.effort_limit")) {
    double v = e.is_null() ? INFINITY : rd.number(e, "robot.effort_limit[]");
    if (!(v > 0)) rd.bad("robot.effort_limit entries must be > 0 (null: unlimited)");
    d.effort_limit.push_back(v);
  }
}

void read_gains(const Reader& rd, const Json& gains, const Json& resolved, DnfData& d) {
  if (!gains.is_object()) rd.bad("gains must be an object");
  for (const std::string& key : gains.keys())
    if (!kGainFields.count(key))
      rd.fail(NFDI_E_UNSUPPORTED,
              "DNFGains." + key + " = " + gains.at(key, "gains").describe() +
                  " is a choice of a newer DNF law that this library (law version " +
                  std::to_string(NFDI_DNF_LAW_VERSION) + ") does not implement");
  for (const std::string& key : kGainFields)
    if (!gains.has(key)) rd.bad("gains has no field \"" + key + "\"");
  const int n = d.n;
  d.delta = rd.number(rd.field(resolved, "delta", "resolved"), "resolved.delta");
  if (!(d.delta > 0)) rd.bad("resolved.delta (δ) must be > 0");
  d.lam = rd.vector(rd.field(resolved, "lam", "resolved"), n, "resolved.lam");
  d.r0 = rd.vector(rd.field(resolved, "r0", "resolved"), n, "resolved.r0");
  d.r = rd.vector(rd.field(resolved, "r", "resolved"), n, "resolved.r");
  d.eta = rd.vector(rd.field(resolved, "eta", "resolved"), n, "resolved.eta");
  d.a = rd.vector(rd.field(resolved, "a", "resolved"), n, "resolved.a");
  d.alpha_M = rd.number(rd.field(resolved, "alpha_M", "resolved"), "resolved.alpha_M");
  if (!(d.alpha_M > 0)) rd.bad("resolved.alpha_M (α_M) must be > 0");
  for (int l = 0; l < n; ++l)
    if (!(d.r[l] > 0 && d.r[l] < 1 && d.lam[l] > 0))
      rd.bad("resolved: joint " + std::to_string(l) + " needs λ > 0 and 0 < r < 1");
  auto num = [&](const char* key) { return rd.number(rd.field(gains, key, "gains"),
                                                     std::string("gains.") + key); };
  d.sigma = num("sigma");
  d.alpha0 = num("alpha0");
  d.p_min = num("weight_bound_min");
  d.p_max = num("weight_bound_max");
  d.h_min = num("vsc_gain_min");
  d.h_max = num("vsc_gain_max");
  const Json& p0 = rd.field(gains, "weight_bound", "gains");
  d.p_start = p0.is_null() ? d.p_min : rd.number(p0, "gains.weight_bound");
  const Json& h0 = rd.field(gains, "vsc_gain", "gains");
  d.h_start = h0.is_null() ? d.h_min : rd.number(h0, "gains.vsc_gain");
  d.adaptive = rd.choice(gains, "vsc_adaptation", {"adaptive", "constant"}) == "adaptive";
  d.derived = rd.choice(gains, "sector_denominator", {"printed", "derived"}) == "derived";
  std::string law = rd.choice(gains, "learning_law", {"normalized", "printed", "off"});
  d.learning_law = law == "normalized" ? LearningLaw::Normalized
                   : law == "printed"  ? LearningLaw::Printed
                                       : LearningLaw::Off;
  d.previous_regressor =
      rd.choice(gains, "learning_regressor", {"previous", "current"}) == "previous";
  d.theta_measured = rd.choice(gains, "theta_source", {"measured", "dnf"}) == "measured";
  rd.choice(gains, "weight_init", {"w0", "random"});  // Ŵ(0) is in the file as an array
  d.anti_windup = rd.flag(rd.field(gains, "anti_windup", "gains"), "gains.anti_windup");
  d.realign = rd.choice(gains, "after_clip", {"realign", "assigned"}) == "realign";
  d.use_un = rd.flag(rd.field(gains, "use_un", "gains"), "gains.use_un");
}

void read_model(const Reader& rd, const Json& model, DnfData& d) {
  std::string structure = rd.text(rd.field(model, "structure", "model"), "model.structure");
  if (structure == "product") d.structure = Structure::Product;
  else if (structure == "additive") d.structure = Structure::Additive;
  else rd.fail(NFDI_E_UNSUPPORTED, "model.structure = '" + structure +
                                       "' is not a rule structure this library implements "
                                       "('product', 'additive')");
  const Json& premises = rd.field(model, "premises", "model");
  std::string kind = rd.text(rd.field(premises, "kind", "model.premises"), "model.premises.kind");
  if (kind == "entries") {
    d.premise_kind = PremiseKind::Entries;
    const Json& entries = rd.field(premises, "entries", "model.premises");
    if (!entries.is_array()) rd.bad("model.premises.entries must be an array");
    for (const Json& e : entries.array("entries")) {
      if (!e.is_array() || e.array("entry").size() != 3)
        rd.bad("model.premises.entries: each entry must be [group, a, b]");
      const auto& t = e.array("entry");
      std::string g = rd.text(t[0], "model.premises.entries[][0]");
      Entry en{g.empty() ? '?' : g[0], rd.integer(t[1], "entry a"), rd.integer(t[2], "entry b")};
      if (g.size() != 1 || (en.group != 'D' && en.group != 'C' && en.group != 'g'))
        rd.bad("model.premises.entries: group must be 'D', 'C' or 'g', got \"" + g + "\"");
      if (en.group == 'g') en.b = 0;
      if (en.a < 0 || en.a >= d.n || en.b < 0 || en.b >= d.n ||
          (en.group == 'D' && en.a > en.b))
        rd.bad("model.premises.entries: " + g + "[" + std::to_string(en.a) + "," +
               std::to_string(en.b) + "] is out of range (D entries need a ≤ b)");
      d.entries.push_back(en);
    }
    d.p = static_cast<int>(d.entries.size());
  } else if (kind == "paper") {
    d.premise_kind = PremiseKind::Paper;
    if (d.n != 2) rd.bad("model.premises.kind 'paper' is the two-link arm's; robot.n = " +
                         std::to_string(d.n));
    const Json& c = rd.field(premises, "coefficients", "model.premises");
    const char* names[6] = {"beta_c", "beta_s", "a4", "b4", "a5", "b5"};
    for (int i = 0; i < 6; ++i)
      d.paper[i] = rd.number(rd.field(c, names[i], "model.premises.coefficients"),
                             std::string("model.premises.coefficients.") + names[i]);
    d.p = 5;
  } else {
    rd.fail(NFDI_E_UNSUPPORTED, "model.premises.kind = '" + kind +
                                    "' is not a premise kind this library implements "
                                    "('entries', 'paper')");
  }
  if (d.structure == Structure::Additive && d.p == 0)
    rd.bad("model.structure 'additive' needs at least one premise");
  if (d.structure == Structure::Product && d.p > 20)
    rd.fail(NFDI_E_UNSUPPORTED, "a product rule base of " + std::to_string(d.p) +
                                    " premises (2^p rules) is too large for this library");
  d.m = d.structure == Structure::Product ? (1 << d.p) : 2 * d.p;
  d.z_lower = rd.vector(rd.field(model, "lower", "model"), d.p, "model.lower");
  d.z_upper = rd.vector(rd.field(model, "upper", "model"), d.p, "model.upper");
  for (int j = 0; j < d.p; ++j)
    if (!(d.z_upper[j] > d.z_lower[j]))
      rd.bad("model: premise " + std::to_string(j) + " needs upper > lower");
  const Json& box = rd.field(model, "box", "model");
  if (!box.is_null()) {
    d.box_lower = rd.vector(rd.field(box, "lower", "model.box"), 2 * d.n, "model.box.lower");
    d.box_upper = rd.vector(rd.field(box, "upper", "model.box"), 2 * d.n, "model.box.upper");
  }
}

void read_arrays(const Reader& rd, const Json& priors, const Json& weights, DnfData& d) {
  const int n = d.n, m = d.m, nr = (3 * n + 1) * m;
  d.M0 = rd.array(rd.field(priors, "M", "priors"), {m, n, n}, "priors.M");
  d.A0 = rd.array(rd.field(priors, "A", "priors"), {m, n, 2 * n}, "priors.A");
  d.b0 = rd.array(rd.field(priors, "b", "priors"), {m, n}, "priors.b");
  const Json& w0 = rd.field(weights, "W0", "weights");
  if (!w0.is_null()) d.W0 = rd.array(w0, {n, nr}, "weights.W0");
  d.W_start = rd.array(rd.field(weights, "W_start", "weights"), {n, nr}, "weights.W_start");
}

// L = d δ + ρ, 0 ≤ ρ < δ, as nfdi.control.latency_predictor.split_latency computes it (ρ within
// 1e-9 δ of 0 or δ snapped to a whole period; nearbyint rounds half to even, as Python's round)
void split_latency(double latency, double delta, int& periods, double& remainder) {
  const double ratio = latency / delta, whole = std::nearbyint(ratio);
  if (std::fabs(ratio - whole) <= 1e-9 * std::fmax(1.0, ratio)) {
    periods = static_cast<int>(whole);
    remainder = 0.0;
    return;
  }
  const double d = std::floor(ratio);
  periods = static_cast<int>(d);
  remainder = latency - d * delta;
}

// The most periods of latency this library holds torques for (the ring is allocated at
// construction: (d + 1) n doubles)
constexpr double kMaxPeriods = 100000;

// `where` (a model of velocity_estimate or predictor): the robot model its kind names
// (RobotModel only), the robot's URDF, locked joints, per-body inertias and fingerprint
void read_own_robot(const Reader& rd, const Json& model, const std::string& mw,
                    const std::string& directory, int n, OwnRobotData& r) {
  std::string mkind = rd.text(rd.field(model, "kind", mw), mw + ".kind");
  if (mkind != "RobotModel")
    rd.fail(NFDI_E_UNSUPPORTED, mw + ".kind = '" + mkind + "': this library runs a "
                                     "controller's own model on a robot only (RobotModel; "
                                     "the rule model is not implemented)");
  r.name = rd.text(rd.field(model, "name", mw), mw + ".name");
  r.fingerprint = rd.text(rd.field(model, "fingerprint", mw), mw + ".fingerprint");
  read_urdf(rd, model, mw, directory, r.urdf_xml, r.locked);
  r.inertias = rd.array(rd.field(model, "inertias", mw), {n, 13}, mw + ".inertias");
}

// velocity_estimate: null, or the extended-state observer on a robot model (theory.md §9.9)
void read_estimate(const Reader& rd, const Json& ve, const std::string& directory,
                   DnfData& d) {
  if (ve.is_null()) return;
  const std::string w = "velocity_estimate";
  VelocityEstimateData& e = d.estimate;
  std::string kind = rd.text(rd.field(ve, "kind", w), w + ".kind");
  if (kind != "extended-state observer")
    rd.fail(NFDI_E_UNSUPPORTED, w + ".kind = '" + kind + "' is not the extended-state observer "
                                    "this library implements");
  e.torque_latency = rd.number(rd.field(ve, "torque_latency", w), w + ".torque_latency");
  if (!(e.torque_latency >= 0)) rd.bad(w + ".torque_latency (L) must be ≥ 0 seconds");
  if (e.torque_latency / d.delta > kMaxPeriods)
    rd.fail(NFDI_E_UNSUPPORTED, w + ".torque_latency = " + std::to_string(e.torque_latency) +
                                    " s is more than 100000 control periods");
  split_latency(e.torque_latency, d.delta, e.periods, e.remainder);
  e.bandwidth = rd.number(rd.field(ve, "bandwidth", w), w + ".bandwidth");
  if (!(e.bandwidth > 0)) rd.bad(w + ".bandwidth must be > 0");
  std::vector<double> l = rd.vector(rd.field(ve, "gains", w), 3, w + ".gains");
  e.l1 = l[0], e.l2 = l[1], e.l3 = l[2];
  const double p = std::exp(-e.bandwidth * d.delta), dl = d.delta;
  const double want[3] = {1.0 - p * p * p, 3.0 * (1.0 - p) * (1.0 - p) * (1.0 + p) / (2.0 * dl),
                          (1.0 - p) * (1.0 - p) * (1.0 - p) / (dl * dl)};
  for (int i = 0; i < 3; ++i)
    if (!(std::fabs(l[i] - want[i]) <= 1e-9 * std::fabs(want[i])))
      rd.bad(w + ".gains[" + std::to_string(i) + "] is not the gain of the bandwidth " +
             std::to_string(e.bandwidth) + " rad/s at delta " + std::to_string(dl));
  read_own_robot(rd, rd.field(ve, "model", w), w + ".model", directory, d.n, e.robot);
  e.on = true;
}


// predictor: null, or the state predictor on a robot model (theory.md §9.10)
void read_predictor(const Reader& rd, const Json& pr, const std::string& directory,
                    DnfData& d) {
  if (pr.is_null()) return;
  const std::string w = "predictor";
  PredictorData& p = d.predictor;
  std::string kind = rd.text(rd.field(pr, "kind", w), w + ".kind");
  if (kind != "state predictor")
    rd.fail(NFDI_E_UNSUPPORTED, w + ".kind = '" + kind + "' is not the state predictor this "
                                    "library implements");
  for (const char* key : {"horizon", "torques"}) {
    const std::string want = std::string(key) == "horizon" ? "min(t_k, L)"
                                                           : "applied (after the clip)";
    std::string got = rd.text(rd.field(pr, key, w), w + "." + key);
    if (got != want)
      rd.fail(NFDI_E_UNSUPPORTED, w + "." + key + " = '" + got + "' is not what this library "
                                      "implements ('" + want + "')");
  }
  p.latency = rd.number(rd.field(pr, "latency", w), w + ".latency");
  if (!(p.latency >= 0)) rd.bad(w + ".latency (L) must be ≥ 0 seconds");
  if (p.latency / d.delta > kMaxPeriods)
    rd.fail(NFDI_E_UNSUPPORTED, w + ".latency = " + std::to_string(p.latency) + " s is more "
                                    "than 100000 control periods");
  const int periods = rd.integer(rd.field(pr, "periods", w), w + ".periods");
  const double remainder = rd.number(rd.field(pr, "remainder", w), w + ".remainder");
  split_latency(p.latency, d.delta, p.periods, p.remainder);
  if (periods != p.periods)
    rd.bad(w + ".periods = " + std::to_string(periods) + " is not the whole periods of the "
           "latency (" + std::to_string(p.periods) + " at delta " + std::to_string(d.delta) +
           ")");
  if (remainder != p.remainder)
    rd.bad(w + ".remainder is not latency - periods * delta (" + std::to_string(p.remainder) +
           " s)");
  read_own_robot(rd, rd.field(pr, "model", w), w + ".model", directory, d.n, p.robot);
  p.on = true;
}

}  // namespace

DnfData read_data_directory(const std::string& directory) {
  Reader rd{directory + "/dnf.json"};
  Json doc;
  try {
    doc = Json::parse(read_file(rd.file, "the data file"));
  } catch (const JsonError& e) {
    rd.bad(e.what());
  }
  if (!doc.is_object()) rd.bad("the document must be a JSON object");
  std::string format = rd.text(rd.field(doc, "format", "the document"), "format");
  if (format != kFormat)
    rd.bad("format is \"" + format + "\", not \"" + kFormat + "\": not a DNF data file");
  int version = rd.integer(rd.field(doc, "format_version", "the document"), "format_version");
  if (version != NFDI_DNF_FORMAT_VERSION)
    rd.fail(NFDI_E_UNSUPPORTED, "format_version " + std::to_string(version) +
                                    " is not the version this library reads (" +
                                    std::to_string(NFDI_DNF_FORMAT_VERSION) + ")");
  int law = rd.integer(rd.field(doc, "law_version", "the document"), "law_version");
  if (law != NFDI_DNF_LAW_VERSION)
    rd.fail(NFDI_E_MISMATCH,
            "the file was written for the DNF law version " + std::to_string(law) +
                " (nfdi.control.dnf.LAW_VERSION); this library implements version " +
                std::to_string(NFDI_DNF_LAW_VERSION) +
                ": use the C++ sources of the nfdi that wrote the file");
  for (const std::string& key : doc.keys())
    if (!kTopFields.count(key))
      rd.fail(NFDI_E_UNSUPPORTED, "field \"" + key + "\" is not part of format version " +
                                      std::to_string(NFDI_DNF_FORMAT_VERSION));
  for (const char* key : {"velocity_estimate", "predictor"})  // null: not run
    if (!doc.has(key)) rd.bad(std::string("the document has no field \"") + key + "\"");
  DnfData d;
  read_robot(rd, rd.field(doc, "robot", "the document"), directory, d);
  read_gains(rd, rd.field(doc, "gains", "the document"), rd.field(doc, "resolved", "the document"),
             d);
  double delta = rd.number(rd.field(doc, "delta", "the document"), "delta");
  if (delta != d.delta) rd.bad("delta and resolved.delta differ");
  read_model(rd, rd.field(doc, "model", "the document"), d);
  read_arrays(rd, rd.field(doc, "priors", "the document"), rd.field(doc, "weights", "the document"),
              d);
  read_estimate(rd, rd.field(doc, "velocity_estimate", "the document"), directory, d);
  read_predictor(rd, rd.field(doc, "predictor", "the document"), directory, d);
  return d;
}

}  // namespace nfdi
