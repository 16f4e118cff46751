#include "cases/filament_cases.hpp"

#include <cmath>


namespace rf {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kBeta1 = 1.8751040687119611;  // first root of cos b cosh b = -1
constexpr double kJ0 = 2.4048255576957728;     // first zero of J0

// First cantilever mode w(s) and its slope, normalised to w(1) = 1.
double ModeSlope(double s) {
  const double b = kBeta1, sg = (std::cosh(b) + std::cos(b)) / (std::sinh(b) + std::sin(b));
  auto w = [&](double x) { return std::cosh(b * x) - std::cos(b * x) - sg * (std::sinh(b * x) - std::sin(b * x)); };
  const double dw = b * (std::sinh(b * s) + std::sin(b * s) - sg * (std::cosh(b * s) - std::cos(b * s)));
  return dw / w(1.0);
}
}  // namespace

PetscErrorCode FilamentCase::SetFromOptions(MPI_Comm comm) {
  PetscFunctionBeginUser;
  PetscCall(opt_.SetFromOptions(comm, chain_ ? 1e-3 : 0.0516,
                                chain_ ? Eigen::Vector2d(0, -10) : Eigen::Vector2d(0, 0)));
  PetscOptionsBegin(comm, nullptr, chain_ ? "Hanging chain (case hanging_chain)" : "Cantilever (case cantilever)",
                    nullptr);
  if (chain_)
    PetscCall(PetscOptionsReal("-chain_angle_deg", "Initial angle from the vertical (degrees)", "docs/OPTIONS.md", angle_deg_,
                               &angle_deg_, nullptr));
  else
    PetscCall(PetscOptionsReal("-cantilever_deflection", "Initial tip deflection (first mode shape)", "docs/OPTIONS.md",
                               deflection_, &deflection_, nullptr));
  PetscOptionsEnd();
  if (chain_)
    PetscCheck(opt_.gravity.norm() > 0, comm, kErrInput, "hanging_chain needs gravity (-gravity gx,gy)");
  PetscFunctionReturn(PETSC_SUCCESS);
}

double FilamentCase::ExactPeriod() const {
  if (chain_) return 4 * kPi / (kJ0 * std::sqrt(opt_.gravity.norm()));
  return 2 * kPi / (kBeta1 * kBeta1 * std::sqrt(opt_.gamma));
}

PetscErrorCode FilamentCase::Build(const BuildContext &ctx, CaseBodies *bodies) {
  PetscFunctionBeginUser;
  const PetscInt n = opt_.points;
  const double ds = 1.0 / (n - 1);
  std::vector<double> X(2 * n, 0.0);
  Eigen::Vector2d tau(1, 0);
  if (chain_) {
    const double a = angle_deg_ * kPi / 180;
    tau = Eigen::Vector2d(std::sin(a), -std::cos(a));
    for (PetscInt k = 0; k < n; ++k) {
      X[2 * k] = k * ds * tau[0];
      X[2 * k + 1] = k * ds * tau[1];
    }
  } else {
    for (PetscInt e = 0; e < n - 1; ++e) {  // edges along the mode's slope
      const double th = std::atan(deflection_ * ModeSlope((e + 0.5) * ds));
      X[2 * e + 2] = X[2 * e] + ds * std::cos(th);
      X[2 * e + 3] = X[2 * e + 1] + ds * std::sin(th);
    }
  }
  auto sys = std::make_unique<FilamentSystem>();
  sys->flaps.resize(1);
  PetscCall(sys->flaps[0].Init(ctx.comm, "left", X, opt_.gamma, chain_ ? BaseCondition::Hinged : BaseCondition::Clamped,
                               Eigen::Vector2d(1, 0)));
  sys->flaps[0].bending_damping = opt_.bending_damping;
  sys->flaps[0].time_order = 2;  // the four-level step
  FlapDrive &drive = bodies->flap_drive;
  drive = FlapDrive();
  drive.fluid = false;
  drive.gravity = opt_.gravity;
  drive.damping = opt_.damping;
  drive.length_error_max = opt_.length_error_max;
  bodies->flaps = std::move(sys);
  PetscFunctionReturn(PETSC_SUCCESS);
}

JsonObject FilamentCase::Parameters() const {
  JsonObject o;
  o.Add("gamma", opt_.gamma).Add("points", (long long)opt_.points);
  o.Add("gravity", std::vector<double>{opt_.gravity[0], opt_.gravity[1]}).Add("damping", opt_.damping);
  o.Add("period_exact", ExactPeriod());
  if (chain_) o.Add("initial_angle_deg", angle_deg_);
  else o.Add("initial_tip_deflection", deflection_).Add("omega_exact", 2 * kPi / ExactPeriod());
  return o;
}

PetscErrorCode FilamentCase::AfterStep(const RunState &run) {
  PetscFunctionBeginUser;
  const Filament &f = run.flaps->flaps[0];
  t_.push_back(run.t);
  if (chain_) {
    // Centre of mass x: it weights the first mode about 3.5 times more than the
    // second (by 2 J1(j_n) / j_n), where the tip weights all modes equally.
    const std::vector<double> w = f.Weights();
    double xm = 0;
    for (PetscInt k = 0; k < f.Points(); ++k) xm += w[k] * f.X[2 * k];
    signal_.push_back(xm);
  } else {
    signal_.push_back(f.Tip()[1]);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FilamentCase::AddSummary(const RunState &run, JsonObject *summary) {
  PetscFunctionBeginUser;
  JsonObject o;
  // Upward crossings of the signal about its mean over the record.
  double mean = 0;
  for (double v : signal_) mean += v;
  if (!signal_.empty()) mean /= signal_.size();
  std::vector<double> cross;
  for (size_t k = 1; k < signal_.size(); ++k) {
    const double a = signal_[k - 1] - mean, b = signal_[k] - mean;
    if (a < 0 && b >= 0) cross.push_back(t_[k - 1] + (t_[k] - t_[k - 1]) * (-a) / (b - a));
  }
  const double exact = ExactPeriod();
  o.Add("period_exact", exact).Add("crossings", (long long)cross.size());
  if (cross.size() >= 2) {
    const double measured = (cross.back() - cross.front()) / (cross.size() - 1);
    o.Add("period_measured", measured).Add("period_rel_error", measured / exact - 1);
    if (!chain_) o.Add("omega_measured", 2 * kPi / measured).Add("omega_exact", 2 * kPi / exact);
  } else {
    o.AddNull("period_measured").AddNull("period_rel_error");
  }
  if (!chain_) {
    const double q = -opt_.gravity[1];
    const double tip = run.flaps->flaps[0].Tip()[1];
    o.Add("tip_deflection_final", -tip);
    if (q != 0) {
      const double exact_static = q / (8 * opt_.gamma);
      o.Add("static_deflection_exact", exact_static).Add("static_rel_error", -tip / exact_static - 1);
    }
  }
  summary->Add(chain_ ? "hanging_chain" : "cantilever", o);
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
