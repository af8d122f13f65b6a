#include "myoknee/solve/comak.h"

#include "myoknee/error.h"
#include "myoknee/io/degrees_rule.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/model/tree_dynamics.h"
#include "myoknee/muscle/activation.h"
#include "myoknee/muscle/path.h"
#include "myoknee/solve/psd_projection.h"
#include "myoknee/units.h"

#include <Eigen/LU>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace myoknee::solve {

int ComakResult::unconverged() const {
  return static_cast<int>(std::count_if(frames.begin(), frames.end(), [](const ComakFrameReport& f) { return !f.converged(); }));
}

namespace {

using model::CoordinateId;

/// What is fixed over the trial: the coordinate classes, the optimised actuators and their cost.
struct Problem {
  std::vector<CoordinateId> primary, secondary, rows;
  std::vector<char> translationalRow;
  std::vector<int> muscles, reserves, reserveRow;
  Eigen::VectorXd volume;      ///< V̂ per optimised muscle
  Eigen::VectorXd maxChange;   ///< per secondary coordinate
  Eigen::VectorXd lowerQ, upperQ;  ///< the secondary coordinates' ranges
  std::vector<const ComakMuscleParameters*> parameters;  ///< per optimised muscle (null: defaults)
  std::vector<muscle::ActivationFilter> filters;  ///< per optimised muscle (activation dynamics)
  Eigen::VectorXd shapeFactor;                    ///< per optimised muscle (activation dynamics)
  std::vector<int> rowU;       ///< Simbody u index of each row
  int nm() const { return static_cast<int>(muscles.size()); }
  int nr() const { return static_cast<int>(reserves.size()); }
  int ns() const { return static_cast<int>(secondary.size()); }
  int variables() const { return nm() + nr() + ns(); }
};

/// COMAK's default secondary coordinates (names without their side) and max_change.
const ComakSecondaryCoordinate kDefaultSecondary[] = {
    {"knee_add", 0.01}, {"knee_rot", 0.01}, {"knee_tx", 0.05},  {"knee_ty", 0.05},
    {"knee_tz", 0.05},  {"pf_flex", 0.01},  {"pf_rot", 0.01},   {"pf_tilt", 0.01},
    {"pf_tx", 0.005},   {"pf_ty", 0.005},   {"pf_tz", 0.005}};

/// The defaults on `side` that `model` has.
std::vector<ComakSecondaryCoordinate> defaultSecondaryOn(const model::Model& model, model::KneeSide side) {
  std::vector<ComakSecondaryCoordinate> out;
  for (const auto& d : kDefaultSecondary)
    if (model.findCoordinate(model::onSide(d.name, side))) out.push_back({model::onSide(d.name, side), d.maxChange});
  return out;
}

/// The classes of the coordinates, checked (each at most once; primary and secondary free).
void classifyCoordinates(const model::Model& model, const ComakSettings& s, Problem& p) {
  const std::string where = "COMAK settings";
  std::set<int> seen;
  const auto take = [&](const std::string& name, const char* kind) {
    const CoordinateId c = model.requireCoordinate(name, where);
    const model::Coordinate& coord = model.coordinate(c);
    if (!seen.insert(c.value).second)
      throw InputError(inputMessage(where, std::string(kind) + " coordinate " + name, "a coordinate listed only once"));
    if (coord.locked || coord.dependent)
      throw InputError(inputMessage(where, std::string(kind) + " coordinate " + name,
                                    "a free coordinate of model " + model.name() + " (it is locked or coupler-dependent)"));
    return c;
  };
  // The defaults' side: the settings', else the model's 12-DoF knee (only looked up when needed).
  const auto side = [&] { return s.side ? *s.side : model::twelveDofKneeSide(model); };
  const std::vector<std::string> primary = s.primary.empty() ? model::comakDefaultPrimary(side()) : s.primary;
  for (const auto& n : primary) p.primary.push_back(take(n, "primary"));
  std::vector<ComakSecondaryCoordinate> secondary = s.secondary;
  if (secondary.empty()) {
    const model::KneeSide k = side();
    secondary = defaultSecondaryOn(model, k);
    if (secondary.empty())
      throw InputError(inputMessage(model.spec().file, "JointSet",
                                    fmt::format("secondary knee coordinates (knee_add_{0}, …, pf_tz_{0} of joints knee_{0} and pf_{0}): "
                                                "model '{1}' has none, so COMAK has nothing to solve for; list them in the settings",
                                                model::sideSuffix(k), model.name())));
  }
  p.maxChange.resize(static_cast<Eigen::Index>(secondary.size()));
  p.lowerQ.resize(p.maxChange.size());
  p.upperQ.resize(p.maxChange.size());
  for (size_t i = 0; i < secondary.size(); ++i) {
    const CoordinateId c = take(secondary[i].name, "secondary");
    if (!(secondary[i].maxChange > 0))
      throw InputError(inputMessage(where, "secondary coordinate " + secondary[i].name, "max_change > 0"));
    p.secondary.push_back(c);
    p.maxChange[static_cast<Eigen::Index>(i)] = secondary[i].maxChange;
    p.lowerQ[static_cast<Eigen::Index>(i)] = model.coordinate(c).rangeMin;
    p.upperQ[static_cast<Eigen::Index>(i)] = model.coordinate(c).rangeMax;
  }
  p.rows = p.primary;
  p.rows.insert(p.rows.end(), p.secondary.begin(), p.secondary.end());
  for (CoordinateId c : p.rows) {
    p.translationalRow.push_back(model.coordinate(c).motionType == model::MotionType::Translational ? 1 : 0);
    p.rowU.push_back(static_cast<int>(model.coordinate(c).q));
  }
}

Problem buildProblem(const model::Model& model, const mechanics::Trial& trial, const ComakSettings& s) {
  Problem p;
  classifyCoordinates(model, s, p);
  // Every force-applying muscle; reserves on the primary and secondary coordinates.
  double maxVolume = 0;
  for (size_t j = 0; j < model.muscles().size(); ++j) {
    const model::Muscle& mu = model.muscles()[j];
    if (!mu.appliesForce) continue;
    p.muscles.push_back(static_cast<int>(j));
    maxVolume = std::max(maxVolume, mu.parameters.maxIsometricForce * mu.parameters.optimalFibreLength);
  }
  p.volume.resize(p.nm());
  p.parameters.assign(p.muscles.size(), nullptr);
  for (int j = 0; j < p.nm(); ++j) {
    const model::Muscle& mu = model.muscles()[static_cast<size_t>(p.muscles[static_cast<size_t>(j)])];
    p.volume[j] = (s.volumeWeighted && maxVolume > 0) ? mu.parameters.maxIsometricForce * mu.parameters.optimalFibreLength / maxVolume : 1.0;
  }
  for (const ComakMuscleParameters& mp : s.muscleParameters) {
    bool found = false;
    for (int j = 0; j < p.nm(); ++j)
      if (model.muscles()[static_cast<size_t>(p.muscles[static_cast<size_t>(j)])].name == mp.muscle) {
        p.parameters[static_cast<size_t>(j)] = &mp;
        found = true;
      }
    if (!found)
      throw InputError(inputMessage("COMAK settings", "COMAKCostFunctionParameter " + mp.muscle,
                                    "the name of a force-applying muscle of model " + model.name()));
  }
  for (size_t a = 0; a < model.actuators().size(); ++a) {
    const auto it = std::find(p.rows.begin(), p.rows.end(), model.actuators()[a].coordinate);
    if (it == p.rows.end()) continue;
    p.reserves.push_back(static_cast<int>(a));
    p.reserveRow.push_back(static_cast<int>(it - p.rows.begin()));
  }
  if (s.activationDynamics.enabled) {
    const ComakActivationDynamics& ad = s.activationDynamics;
    p.filters.assign(p.muscles.size(), muscle::makeActivationFilter(ad.c1, ad.c2, "COMAK activation dynamics"));
    p.shapeFactor = Eigen::VectorXd::Constant(p.nm(), ad.shapeFactor);
    for (const ComakMuscleActivation& m : ad.muscles) {
      int found = -1;
      for (int j = 0; j < p.nm(); ++j)
        if (model.muscles()[static_cast<size_t>(p.muscles[static_cast<size_t>(j)])].name == m.muscle) found = j;
      if (found < 0)
        throw InputError(inputMessage("COMAK settings", "activation dynamics of " + m.muscle,
                                      "the name of a force-applying muscle of model " + model.name()));
      p.filters[static_cast<size_t>(found)] = muscle::makeActivationFilter(m.c1, m.c2, ("COMAK activation dynamics of " + m.muscle).c_str());
      p.shapeFactor[found] = m.shapeFactor;
    }
    for (auto& f : p.filters) f.clampExcitation = false;  // the bounds hold u; a clamp would break the linearity in u
  }
  if (s.emgWeight > 0 && trial.emg.size() == 0)
    throw InputError(inputMessage("COMAK settings", "EMG weight", "EMG in the trial (an excitation table) when the EMG weight is > 0"));
  return p;
}

double valueAt(const std::shared_ptr<const model::Function1D>& f, double t, double fallback) {
  return f ? f->calc(t, 0) : fallback;
}

/// One frame's optimisation (buffers sized once). Variables z = (a, c, Δq_s), Δq_s relative to the
/// iterate xBase.
class FrameSolver {
 public:
  FrameSolver(const model::Model& model, const Problem& p, const ComakSettings& s)
      : model_(model), p_(p), s_(s), ws_(model, p.secondary, p.rows), qp_(p.variables(), static_cast<int>(p.rows.size())) {
    const Eigen::Index nrow = static_cast<Eigen::Index>(p.rows.size());
    const int n = p.variables();
    r_ = R_ = rTrial_ = RTrial_ = udot_ = Eigen::VectorXd::Zero(nrow);
    J_ = Eigen::MatrixXd::Zero(nrow, p.ns());
    Am_ = Eigen::MatrixXd::Zero(nrow, p.nm());
    armAll_ = Eigen::VectorXd::Zero(model.numCoordinates());
    perActivation_ = passive_ = Eigen::VectorXd::Zero(p.nm());
    qp_p_.H = Eigen::MatrixXd::Zero(n, n);
    qp_p_.g = Eigen::VectorXd::Zero(n);
    qp_p_.A = Eigen::MatrixXd::Zero(nrow, n);
    qp_p_.b = Eigen::VectorXd::Zero(nrow);
    qp_p_.lower = qp_p_.upper = Eigen::VectorXd::Zero(n);
    z_ = zTrial_ = step_ = Eigen::VectorXd::Zero(n);
    xBase_ = xEval_ = Eigen::VectorXd::Zero(p.ns());
    lower_ = upper_ = weight_ = desired_ = emg_ = Eigen::VectorXd::Zero(p.nm());
    dynamics_ = s.activationDynamics.enabled;
    proximal_ = s.proximalWeight;
    if (dynamics_) neural_.assign(static_cast<size_t>(p.nm()), muscle::NeuralState{});
    history_ = activation_ = gain_ = Eigen::VectorXd::Zero(p.nm());
    if (s.muscleForce == ComakMuscleForce::RigidTendon) {
      loads_.activation = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.muscles().size()));
      loads_.passiveMuscleForce = s.passiveMuscleForce;
    } else {
      loads_.tension = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.muscles().size()));
    }
    loads_.external.reserve(8);
    options_ = s.forces;
    options_.fdStep = s.fdStep;
    Mff_ = Eigen::MatrixXd::Zero(nrow, nrow);
    hessQ_ = Eigen::MatrixXd::Zero(p.ns(), p.ns());
    psd_ = PsdProjection(p.ns());
    lu_ = Eigen::PartialPivLU<Eigen::MatrixXd>(static_cast<Eigen::Index>(nrow));
  }

  /// Solves frame `f`: data.q, data.qdot, data.qddot hold the trial's row on entry. x: the secondary
  /// coordinates (in: start; out: solution); xPrevious: those of the previous frame (their speed
  /// is (x − xPrevious)/Δt); act: activations and controls (in: warm start; out: solution).
  ComakFrameReport solve(model::Data& data, const mechanics::Trial& trial, int f, double dt, const Eigen::VectorXd& xPrevious,
                         Eigen::VectorXd& x, Eigen::VectorXd& act);
  /// Ends frame `f` at its solution (x, act) after the last solve: with `reevaluate` (the solution
  /// kept is not the last solve's), the forces per activation are evaluated at it again; the
  /// activations are set and, with dynamics, the neural activations become the filter's history.
  void finishFrame(model::Data& data, int f, const Eigen::VectorXd& x, const Eigen::VectorXd& act, bool reevaluate);
  /// μ of the next solves (ComakSettings::proximalWeight, times a retry's factor).
  void setProximalWeight(double mu) { proximal_ = mu; }

  /// Per optimised muscle at the last evaluation: force per unit activation and passive force [N].
  const Eigen::VectorXd& perActivation() const { return perActivation_; }
  const Eigen::VectorXd& passive() const { return passive_; }
  /// Per optimised muscle: the activation of the last frame's solution (its excitation through the
  /// activation dynamics, or the unknown itself without them).
  const Eigen::VectorXd& activation() const { return activation_; }

 private:
  void setFrameCost(const mechanics::Trial& trial, int f);
  /// Activation of optimised muscle j for excitation u at this frame, and da/du (dynamics only).
  double activationOf(int j, double u) const {
    return muscle::exponentialActivation(gain_[j] * u + history_[j], p_.shapeFactor[j]);
  }
  double activationSlope(int j, double u) const {
    return gain_[j] * muscle::exponentialActivationSlope(gain_[j] * u + history_[j], p_.shapeFactor[j]);
  }
  void evaluate(model::Data& data, const Eigen::VectorXd& z, Eigen::VectorXd& r, Eigen::VectorXd& R, double& energy,
                ComakFrameReport& rep);
  void calcMuscleColumns(model::Data& data);
  void buildQP(const Eigen::Ref<const Eigen::VectorXd>& act);
  double cost(const Eigen::VectorXd& z) const;
  void calcUdotError(model::Data& data, const Eigen::VectorXd& R, ComakFrameReport& rep);
  bool secondOrderCorrection(model::Data& data, const Eigen::VectorXd& x, double merit0, double slope, double rho, double& energy,
                             ComakFrameReport& rep);

  const model::Model& model_;
  const Problem& p_;
  const ComakSettings& s_;
  mechanics::ResidualWorkspace ws_;
  mechanics::EquilibriumLoads loads_;
  mechanics::ResidualOptions options_;
  const mechanics::Trial* trial_ = nullptr;
  int frame_ = 0;
  double dt_ = 0.01;
  const Eigen::VectorXd* xPrevious_ = nullptr;
  double proximal_ = 1;
  QPSolver qp_;
  QPProblem qp_p_;
  Eigen::VectorXd r_, R_, rTrial_, RTrial_, udot_, armAll_, perActivation_, passive_, z_, zTrial_, step_, xBase_, xEval_;
  Eigen::VectorXd lower_, upper_, weight_, desired_, emg_;
  Eigen::MatrixXd J_, Am_, Mff_, hessQ_;
  // Activation dynamics (each muscle's filter and shape in the problem): each muscle's state
  // (previous frames' n and u), this frame's history term h and gain (α, or 1 at the first frame:
  // the filter at rest).
  bool dynamics_ = false;
  std::vector<muscle::NeuralState> neural_;
  Eigen::VectorXd history_, activation_, gain_;
  PsdProjection psd_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
};

void FrameSolver::setFrameCost(const mechanics::Trial& trial, int f) {
  const double t = trial.time[static_cast<size_t>(f)];
  for (int j = 0; j < p_.nm(); ++j) {
    const ComakMuscleParameters* mp = p_.parameters[static_cast<size_t>(j)];
    weight_[j] = mp ? valueAt(mp->weight, t, 1.0) : 1.0;
    desired_[j] = mp ? valueAt(mp->desiredActivation, t, 0.0) : 0.0;
    lower_[j] = mp ? valueAt(mp->lowerBound, t, s_.defaultLowerBound) : s_.defaultLowerBound;
    upper_[j] = mp ? valueAt(mp->upperBound, t, s_.defaultUpperBound) : s_.defaultUpperBound;
    const int mj = p_.muscles[static_cast<size_t>(j)];
    emg_[j] = (s_.emgWeight > 0 && trial.hasEmg[static_cast<size_t>(mj)]) ? trial.emg(f, mj) : std::nan("");
  }
}

double FrameSolver::cost(const Eigen::VectorXd& z) const {
  double J = 0;
  for (int j = 0; j < p_.nm(); ++j) {
    const double d = z[j] - desired_[j];
    J += weight_[j] * p_.volume[j] * d * d;
    if (!std::isnan(emg_[j])) J += s_.emgWeight * (z[j] - emg_[j]) * (z[j] - emg_[j]);
  }
  for (int k = 0; k < p_.nr(); ++k) J += s_.reserveWeight * z[p_.nm() + k] * z[p_.nm() + k];
  return J;
}

void FrameSolver::evaluate(model::Data& data, const Eigen::VectorXd& z, Eigen::VectorXd& r, Eigen::VectorXd& R, double& energy,
                           ComakFrameReport& rep) {
  // Secondary coordinates, their speeds from the previous frame, zero accelerations.
  const int off = p_.nm() + p_.nr();
  for (int i = 0; i < p_.ns(); ++i) {
    const int c = p_.secondary[static_cast<size_t>(i)].value;
    xEval_[i] = xBase_[i] + z[off + i];
    data.q[c] = xEval_[i];
    data.qdot[c] = (xEval_[i] - (*xPrevious_)[i]) / dt_;
    data.qddot[c] = 0;
  }
  // The external loads at these poses (points fixed in their own frames, e.g. ground).
  loads_.external.clear();
  if (trial_->loads) {
    mechanics::calcPositionKinematics(model_, data);
    trial_->loads->calcLoads(model_, data, trial_->time[static_cast<size_t>(frame_)], loads_.external);
  }
  for (int j = 0; j < p_.nm(); ++j) {
    const int mj = p_.muscles[static_cast<size_t>(j)];
    const double a = dynamics_ ? activationOf(j, z[j]) : z[j];
    if (s_.muscleForce == ComakMuscleForce::MaxIsometric)
      loads_.tension[mj] = a * model_.muscles()[static_cast<size_t>(mj)].parameters.maxIsometricForce;
    else
      loads_.activation[mj] = a;
  }
  mechanics::calcEquilibriumResidual(model_, data, loads_, options_, ws_, r, true);
  R = r;
  for (int k = 0; k < p_.nr(); ++k)
    R[p_.reserveRow[static_cast<size_t>(k)]] +=
        model_.actuators()[static_cast<size_t>(p_.reserves[static_cast<size_t>(k)])].optimalForce * z[p_.nm() + k];
  energy = 0;
  for (const auto& c : data.contacts) energy += c.total.energy;
  ++rep.residualEvaluations;
}

void FrameSolver::calcMuscleColumns(model::Data& data) {
  // At the state of the last evaluation (realized to Velocity): r_m·F_m on every row.
  for (int j = 0; j < p_.nm(); ++j) {
    const int mj = p_.muscles[static_cast<size_t>(j)];
    const model::Muscle& mu = model_.muscles()[static_cast<size_t>(mj)];
    muscle::calcPathState(model_, data, mu.path, true, data.pathState);
    if (s_.muscleForce == ComakMuscleForce::MaxIsometric) {
      perActivation_[j] = mu.parameters.maxIsometricForce;
      passive_[j] = 0;
    } else {
      const muscle::RigidTendonState st = muscle::rigidTendonState(ws_.curves[static_cast<size_t>(mj)],
                                                                   ws_.muscleParams[static_cast<size_t>(mj)],
                                                                   data.pathState.length, data.pathState.lengtheningSpeed);
      perActivation_[j] = st.activeForcePerActivation;
      passive_[j] = s_.passiveMuscleForce ? st.passiveForce : 0.0;
    }
    muscle::calcMomentArms(model_, data, mu.path, data.pathState, armAll_);
    for (size_t i = 0; i < p_.rows.size(); ++i)
      Am_(static_cast<Eigen::Index>(i), j) = armAll_[p_.rows[i].value] * perActivation_[j];
  }
}

void FrameSolver::buildQP(const Eigen::Ref<const Eigen::VectorXd>& act) {
  const int nm = p_.nm(), nr = p_.nr(), ns = p_.ns();
  // Cost: ½ zᵀHz + gᵀz.
  qp_p_.H.setZero();
  qp_p_.g.setZero();
  for (int j = 0; j < nm; ++j) {
    qp_p_.H(j, j) = 2 * weight_[j] * p_.volume[j];
    qp_p_.g[j] = -2 * weight_[j] * p_.volume[j] * desired_[j];
    if (!std::isnan(emg_[j])) {
      qp_p_.H(j, j) += 2 * s_.emgWeight;
      qp_p_.g[j] -= 2 * s_.emgWeight * emg_[j];
    }
  }
  for (int k = 0; k < nr; ++k) qp_p_.H(nm + k, nm + k) = 2 * s_.reserveWeight;
  // Δq: the contact energy's curvature γ·∇²U = −γ·(contact stiffness), its symmetric positive part
  // (the QP needs H > 0; the linearised U of COMAK has none), plus the proximal 2μ.
  if (s_.contactEnergyWeight > 0) {
    hessQ_ = -0.5 * (ws_.contactStiffness + ws_.contactStiffness.transpose());
    psd_.project(hessQ_);  // V·max(Λ, 0)·Vᵀ
    qp_p_.H.bottomRightCorner(ns, ns) = s_.contactEnergyWeight * hessQ_;
  }
  for (int i = 0; i < ns; ++i) {
    qp_p_.H(nm + nr + i, nm + nr + i) += 2 * proximal_;
    // ∂U/∂q_s = −(contact generalized force).
    const int u = static_cast<int>(model_.coordinate(p_.secondary[static_cast<size_t>(i)]).q);
    qp_p_.g[nm + nr + i] = -s_.contactEnergyWeight * ws_.contactGeneralizedForce[u];
  }
  // Constraints: A_m a + O c + J Δq = A_m a_k − r_k.
  // With activation dynamics the unknowns are u: A_u = A_m·diag(da/du) at u_k, and
  // R ≈ r_k + A_u (u − u_k) + O c + J Δq.
  if (dynamics_) {
    for (int j = 0; j < nm; ++j) qp_p_.A.col(j) = Am_.col(j) * activationSlope(j, act[j]);
  } else {
    qp_p_.A.leftCols(nm) = Am_;
  }
  qp_p_.A.middleCols(nm, nr).setZero();
  for (int k = 0; k < nr; ++k)
    qp_p_.A(p_.reserveRow[static_cast<size_t>(k)], nm + k) =
        model_.actuators()[static_cast<size_t>(p_.reserves[static_cast<size_t>(k)])].optimalForce;
  qp_p_.A.rightCols(ns) = J_;
  if (dynamics_) qp_p_.b.noalias() = qp_p_.A.leftCols(nm) * act.head(nm);
  else qp_p_.b.noalias() = Am_ * act.head(nm);
  qp_p_.b -= r_;
  // Bounds: activations, reserve controls (COMAK's ±1000 within the actuator's own), Δq in the
  // trust region and the coordinate range.
  for (int j = 0; j < nm; ++j) qp_p_.lower[j] = lower_[j], qp_p_.upper[j] = upper_[j];
  for (int k = 0; k < nr; ++k) {
    const model::CoordinateActuator& a = model_.actuators()[static_cast<size_t>(p_.reserves[static_cast<size_t>(k)])];
    qp_p_.lower[nm + k] = std::max(a.minControl, -s_.reserveBound);
    qp_p_.upper[nm + k] = std::min(a.maxControl, s_.reserveBound);
  }
  for (int i = 0; i < ns; ++i) {
    qp_p_.lower[nm + nr + i] = std::max(-p_.maxChange[i], p_.lowerQ[i] - xBase_[i]);
    qp_p_.upper[nm + nr + i] = std::min(p_.maxChange[i], p_.upperQ[i] - xBase_[i]);
  }
}

void FrameSolver::calcUdotError(model::Data& data, const Eigen::VectorXd& R, ComakFrameReport& rep) {
  // The acceleration error of the free (primary, secondary) coordinates with the prescribed ones
  // held: M_ff ü = R.
  model::calcMassMatrixBlock(model_.matter(), data.state, p_.rowU, data.tree, Mff_);
  const Eigen::Index n = static_cast<Eigen::Index>(p_.rows.size());
  lu_.compute(Mff_);
  udot_ = lu_.solve(R);
  rep.maxPrimaryUdotError = rep.maxSecondaryUdotError = rep.maxResidualForce = rep.maxResidualMoment = 0;
  double worst = -1;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double e = std::abs(udot_[i]);
    double& m = i < static_cast<Eigen::Index>(p_.primary.size()) ? rep.maxPrimaryUdotError : rep.maxSecondaryUdotError;
    m = std::max(m, e);
    double& f = p_.translationalRow[static_cast<size_t>(i)] ? rep.maxResidualForce : rep.maxResidualMoment;
    f = std::max(f, std::abs(R[i]));
    if (e > worst) worst = e, rep.worstRow = static_cast<int>(i);
  }
}

/// After a rejected full step to x (the QP's solution; RTrial_ holds R there): the second-order
/// correction re-solves the QP with the constraints shifted by that residual (A(x − x_k) = −R_k −
/// R(x)), which cancels the curvature of R the linearisation missed (the Maratos effect: near the
/// solution the ℓ1 merit otherwise rejects full steps and the iterates crawl). Accepts the
/// corrected point when it meets the Armijo condition of the full step; leaves zTrial_, rTrial_,
/// RTrial_ and data at it. False: the line search goes on along the original step.
bool FrameSolver::secondOrderCorrection(model::Data& data, const Eigen::VectorXd& x, double merit0, double slope, double rho,
                                        double& energy, ComakFrameReport& rep) {
  const int off = p_.nm() + p_.nr(), ns = p_.ns();
  qp_p_.b -= RTrial_;
  const QPResult& soc = qp_.solve(qp_p_, 500, QPStart::Warm);
  qp_p_.b += RTrial_;
  rep.qpIterations += soc.iterations;
  if (soc.status != QPStatus::Optimal) return false;
  (void)x;
  zTrial_.head(off) = soc.x.head(off);
  zTrial_.tail(ns) = soc.x.tail(ns);
  evaluate(data, zTrial_, rTrial_, RTrial_, energy, rep);
  const double m = cost(zTrial_) + s_.contactEnergyWeight * energy + rho * RTrial_.cwiseAbs().sum();
  return m <= merit0 + 1e-4 * std::min(slope, 0.0);
}

ComakFrameReport FrameSolver::solve(model::Data& data, const mechanics::Trial& trial, int f, double dt,
                                    const Eigen::VectorXd& xPrevious, Eigen::VectorXd& x, Eigen::VectorXd& act) {
  ComakFrameReport rep;
  rep.time = trial.time[static_cast<size_t>(f)];
  trial_ = &trial;
  frame_ = f;
  dt_ = dt;
  xPrevious_ = &xPrevious;
  options_.speedPerPosition = 1 / dt;  // q̇_s = (q_s − q_s,previous)/Δt
  setFrameCost(trial, f);
  const int nm = p_.nm(), nr = p_.nr(), ns = p_.ns(), off = nm + nr;
  for (int j = 0; j < nm; ++j) act[j] = std::clamp(act[j], lower_[j], upper_[j]);
  // This frame's filter step: n = gain·u + h, gain = α and h = −β1·n(t−1) − β2·n(t−2) (the kernel
  // at zero excitation); the first frame starts at rest, n = u.
  if (dynamics_) {
    for (int j = 0; j < nm; ++j) {
      const muscle::ActivationFilter& filter = p_.filters[static_cast<size_t>(j)];
      gain_[j] = f == 0 ? 1.0 : filter.alpha;
      history_[j] = f == 0 ? 0.0 : muscle::neuralActivation(filter, neural_[static_cast<size_t>(j)], 0.0);
    }
  }

  // The iterate: z = (a, c, 0) about xBase = x.
  xBase_ = x;
  z_.head(off) = act;
  z_.tail(ns).setZero();
  double energy = 0, energyTrial = 0;
  evaluate(data, z_, r_, R_, energy, rep);
  double rho = 0;
  rep.status = SolveStatus::IterationLimit;
  for (int it = 0; it < s_.maxIterations; ++it) {
    rep.iterations = it + 1;
    // Linearisation at the iterate: ∂R/∂q_s (contact stiffness + differences) and the muscle columns.
    mechanics::calcEquilibriumJacobian(model_, data, loads_, options_, ws_, r_, J_, true);
    ++rep.jacobianEvaluations;
    calcMuscleColumns(data);
    buildQP(z_.head(off));
    const QPResult& res = qp_.solve(qp_p_, 500, QPStart::Warm);
    rep.qpIterations += res.iterations;
    if (res.status != QPStatus::Optimal) {
      rep.status = SolveStatus::QPFailed;
      break;
    }
    // Step and the ℓ1 merit J + γU + ρ‖R‖₁ (ρ above the multipliers).
    step_.head(off) = res.x.head(off) - z_.head(off);
    step_.tail(ns) = res.x.tail(ns);
    rho = std::max(rho, 1.5 * res.lambda.cwiseAbs().maxCoeff() + 1e-8);
    const double merit0 = cost(z_) + s_.contactEnergyWeight * energy + rho * R_.cwiseAbs().sum();
    double slope = 0;
    for (int j = 0; j < off; ++j) slope += (qp_p_.H(j, j) * z_[j] + qp_p_.g[j]) * step_[j];
    for (int i = 0; i < ns; ++i) slope += qp_p_.g[off + i] * step_[off + i];
    slope -= rho * R_.cwiseAbs().sum();
    double alpha = 1;
    bool accepted = false;
    const auto merit = [&](const Eigen::VectorXd& z, const Eigen::VectorXd& R, double U) {
      return cost(z) + s_.contactEnergyWeight * U + rho * R.cwiseAbs().sum();
    };
    for (int b = 0; b <= s_.maxBacktracks; ++b) {
      zTrial_ = z_ + alpha * step_;
      evaluate(data, zTrial_, rTrial_, RTrial_, energyTrial, rep);
      if (!s_.lineSearch || merit(zTrial_, RTrial_, energyTrial) <= merit0 + 1e-4 * alpha * std::min(slope, 0.0)) {
        accepted = true;
        break;
      }
      if (b == 0 && s_.lineSearch && secondOrderCorrection(data, res.x, merit0, slope, rho, energyTrial, rep)) {
        accepted = true;
        break;
      }
      alpha *= 0.5;
    }
    if (!accepted) {
      // Back to the iterate (its evaluation is needed by the next Jacobian).
      evaluate(data, z_, r_, R_, energy, rep);
      rep.status = SolveStatus::LineSearchFailed;
      break;
    }
    // Accept: the new iterate about its own base.
    rep.lastStep = zTrial_.tail(ns).cwiseAbs().maxCoeff();
    xBase_ = xEval_;
    z_.head(off) = zTrial_.head(off);
    z_.tail(ns).setZero();
    std::swap(r_, rTrial_);
    std::swap(R_, RTrial_);
    energy = energyTrial;
    calcUdotError(data, R_, rep);
    if (std::max(rep.maxPrimaryUdotError, rep.maxSecondaryUdotError) < s_.udotTolerance && rep.lastStep < s_.stepTolerance) {
      rep.status = SolveStatus::Converged;
      break;
    }
  }
  if (rep.status != SolveStatus::Converged) calcUdotError(data, R_, rep);
  rep.objective = cost(z_) + s_.contactEnergyWeight * energy;
  x = xBase_;
  act = z_.head(off);
  return rep;
}

void FrameSolver::finishFrame(model::Data& data, int f, const Eigen::VectorXd& x, const Eigen::VectorXd& act, bool reevaluate) {
  const int nm = p_.nm(), off = nm + p_.nr(), ns = p_.ns();
  if (reevaluate) {
    ComakFrameReport ignored;
    double energy = 0;
    xBase_ = x;
    z_.head(off) = act;
    z_.tail(ns).setZero();
    evaluate(data, z_, r_, R_, energy, ignored);
  }
  // The solution's activations; with dynamics, its neural activations become the history.
  for (int j = 0; j < nm; ++j) {
    if (!dynamics_) {
      activation_[j] = act[j];
      continue;
    }
    const double n = gain_[j] * act[j] + history_[j];
    activation_[j] = muscle::exponentialActivation(n, p_.shapeFactor[j]);
    muscle::NeuralState& st = neural_[static_cast<size_t>(j)];
    if (f == 0) st = {n, n, act[j], act[j], 3};
    else muscle::pushNeural(st, n, act[j]);
  }
}

}  // namespace

ComakResult solveComak(const model::Model& model, const mechanics::Trial& trial, const ComakSettings& settings,
                       const ComakProgress& progress) {
  if (trial.frames() < 1) throw InputError(inputMessage("COMAK", "trial", "at least one frame"));
  const Problem p = buildProblem(model, trial, settings);
  ComakResult out;
  out.primary = p.primary;
  out.secondary = p.secondary;
  out.rows = p.rows;
  out.muscles = p.muscles;
  out.reserves = p.reserves;
  out.time = trial.time;
  out.q = trial.q;
  out.qdot = trial.qdot;
  const int nf = trial.frames(), nm = p.nm(), nr = p.nr(), ns = p.ns();
  out.activation = Eigen::MatrixXd::Zero(nf, nm + nr);
  out.force = Eigen::MatrixXd::Zero(nf, nm + nr);
  if (settings.activationDynamics.enabled) out.excitation = Eigen::MatrixXd::Zero(nf, nm);
  out.frames.resize(static_cast<size_t>(nf));

  model::Data data(model);
  Eigen::VectorXd x(ns), xPrevious(ns), xBefore(ns), act = Eigen::VectorXd::Zero(nm + nr);
  Eigen::VectorXd xStart(ns), actStart(nm + nr), xBest(ns), actBest(nm + nr);  // a frame's retries
  for (int i = 0; i < ns; ++i) x[i] = trial.q(0, p.secondary[static_cast<size_t>(i)].value);
  act.head(nm).setConstant(settings.initialActivation);

  // Settle at the first frame: static equilibrium with muscle forces settleActivation·Fmax, no
  // external loads, zero speeds and accelerations (COMAK's settle simulation comes to rest there).
  if (settings.settle) {
    data.q = trial.q.row(0).transpose();
    data.qdot.setZero();
    data.qddot.setZero();
    mechanics::EquilibriumOptions eo;
    eo.secondary = p.secondary;
    eo.residual = settings.forces;
    mechanics::EquilibriumWorkspace ews(model, eo);
    mechanics::EquilibriumLoads sl;
    sl.tension = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.muscles().size()));
    for (int j : p.muscles) sl.tension[j] = settings.settleActivation * model.muscles()[static_cast<size_t>(j)].parameters.maxIsometricForce;
    out.settle = mechanics::solveKneeEquilibrium(model, data, sl, eo, ews);
    if (!out.settle.converged())
      out.warnings.push_back(fmt::format("the settle at the first frame did not converge ({}, residual {:.3g}): its last iterate "
                                         "starts the first frame", mechanics::toString(out.settle.status), out.settle.residualNorm));
    for (int i = 0; i < ns; ++i) x[i] = data.q[p.secondary[static_cast<size_t>(i)].value];
  }
  xPrevious = x;
  xBefore = x;

  FrameSolver solver(model, p, settings);
  for (int f = 0; f < nf; ++f) {
    const double dt = nf > 1 ? (f > 0 ? trial.time[static_cast<size_t>(f)] - trial.time[static_cast<size_t>(f - 1)]
                                      : trial.time[1] - trial.time[0])
                             : 0.01;
    // Start: the previous frame extrapolated at its speed.
    if (f > 0) x = xPrevious + (xPrevious - xBefore);
    data.q = trial.q.row(f).transpose();
    data.qdot = trial.qdot.row(f).transpose();
    data.qddot = trial.qddot.row(f).transpose();
    xStart = x;
    actStart = act;
    ComakFrameReport rep = solver.solve(data, trial, f, dt, xPrevious, x, act);
    // Retries from the same start with another proximal weight; the best attempt is kept, with
    // the counts of them all.
    ComakFrameReport best = rep;
    bool lastKept = true;
    for (size_t k = 0; k < settings.retryProximalFactors.size() && !best.converged(); ++k) {
      if (lastKept) xBest = x, actBest = act;
      x = xStart;
      act = actStart;
      solver.setProximalWeight(settings.proximalWeight * settings.retryProximalFactors[k]);
      const ComakFrameReport retry = solver.solve(data, trial, f, dt, xPrevious, x, act);
      const auto udot = [](const ComakFrameReport& r) { return std::max(r.maxPrimaryUdotError, r.maxSecondaryUdotError); };
      lastKept = retry.converged() || udot(retry) <= udot(best);
      const ComakFrameReport counts = best;
      if (lastKept) best = retry;
      best.attempts = counts.attempts + 1;
      best.iterations = counts.iterations + retry.iterations;
      best.residualEvaluations = counts.residualEvaluations + retry.residualEvaluations;
      best.jacobianEvaluations = counts.jacobianEvaluations + retry.jacobianEvaluations;
      best.qpIterations = counts.qpIterations + retry.qpIterations;
    }
    rep = best;
    if (!lastKept) x = xBest, act = actBest;
    solver.setProximalWeight(settings.proximalWeight);
    solver.finishFrame(data, f, x, act, !lastKept);
    // Record the frame.
    for (int i = 0; i < ns; ++i) {
      const int c = p.secondary[static_cast<size_t>(i)].value;
      out.q(f, c) = x[i];
      out.qdot(f, c) = (x[i] - xPrevious[i]) / dt;
    }
    for (int j = 0; j < nm; ++j) {
      const double a = solver.activation()[j];
      out.activation(f, j) = a;
      out.force(f, j) = a * solver.perActivation()[j] + solver.passive()[j];
      if (out.excitation.size() > 0) out.excitation(f, j) = act[j];
    }
    for (int k = 0; k < nr; ++k) {
      out.activation(f, nm + k) = act[nm + k];
      out.force(f, nm + k) = act[nm + k] * model.actuators()[static_cast<size_t>(p.reserves[static_cast<size_t>(k)])].optimalForce;
    }
    out.frames[static_cast<size_t>(f)] = rep;
    if (progress) progress(rep, f, nf);
    xBefore = xPrevious;
    xPrevious = x;
  }
  return out;
}

std::vector<std::string> comakDefaultSecondary(const model::Model& model, std::optional<model::KneeSide> side) {
  if (!side) side = model::findTwelveDofKneeSide(model);
  std::vector<std::string> out;
  if (!side) return out;
  for (const auto& d : defaultSecondaryOn(model, *side)) out.push_back(d.name);
  return out;
}

/// COMAK's convergence file, with the errors split by kind.
io::Table comakConvergenceTable(const ComakResult& r) {
  io::Table t = io::makeTable("COMAK Convergence",
                          {"converged", "iterations", "max_udot_error", "max_primary_udot_error", "max_secondary_udot_error",
                           "max_residual_force", "max_residual_moment", "last_step", "status", "attempts"},
                          r.time);
  for (size_t f = 0; f < r.frames.size(); ++f) {
    const ComakFrameReport& p = r.frames[f];
    t.data.row(static_cast<Eigen::Index>(f)) << (p.converged() ? 1 : 0), p.iterations,
        std::max(p.maxPrimaryUdotError, p.maxSecondaryUdotError), p.maxPrimaryUdotError, p.maxSecondaryUdotError,
        p.maxResidualForce, p.maxResidualMoment, p.lastStep, static_cast<double>(p.status), p.attempts;
  }
  t.comments = {"udot errors in rad/s^2 (rotations) or m/s^2 (translations): M_ff^-1 times the generalized-force residual; "
                "residuals in N and N m; status " + std::string(solveStatusCodes()) + "; "
                "attempts: 1 + the retries with another proximal weight (iterations count them all)"};
  return t;
}

/// The optimised actuators' activations (a, then reserve controls) or forces, COMAK's names.
io::Table comakActuatorTable(const model::Model& model, const ComakResult& r, bool forces) {
  std::vector<std::string> labels;
  for (int j : r.muscles) labels.push_back("/forceset/" + model.muscles()[static_cast<size_t>(j)].name);
  for (int k : r.reserves) labels.push_back("/forceset/" + model.actuators()[static_cast<size_t>(k)].name);
  io::Table t = io::makeTable(forces ? "COMAK Actuator Forces" : "COMAK Actuator Activations", labels, r.time);
  t.data = forces ? r.force : r.activation;
  return t;
}

io::Table comakValuesTable(const model::Model& model, const ComakResult& r) {
  std::vector<std::string> labels;
  for (const auto& c : model.coordinates()) labels.push_back(c.name);
  io::Table t = io::makeTable("COMAK Model Values", labels, r.time);
  t.inDegrees = true;
  io::markOpenSim4DegreesRule(t);
  for (int c = 0; c < model.numCoordinates(); ++c) {
    const auto& mc = model.coordinates()[static_cast<size_t>(c)];
    t.data.col(c) = r.q.col(c) * (io::inDegreesUnder(io::DegreesRule::OpenSim4, mc.motionType, mc.opensim4MotionType) ? kRadToDeg : 1.0);
  }
  return t;
}

}  // namespace myoknee::solve
