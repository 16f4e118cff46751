#include "structure/filament_system.hpp"

#include <cmath>
#include <functional>

namespace rf {

void FilamentSystem::Thomas(const std::vector<double> &lo, const std::vector<double> &di, const std::vector<double> &up,
                            std::vector<double> r, std::vector<double> *x) {
  const size_t n = di.size();
  std::vector<double> c(n);
  double b = di[0];
  c[0] = up[0] / b;
  r[0] /= b;
  for (size_t i = 1; i < n; ++i) {
    b = di[i] - lo[i] * c[i - 1];
    c[i] = up[i] / b;
    r[i] = (r[i] - lo[i] * r[i - 1]) / b;
  }
  x->assign(n, 0.0);
  (*x)[n - 1] = r[n - 1];
  for (size_t i = n - 1; i-- > 0;) (*x)[i] = r[i] - c[i] * (*x)[i + 1];
}

void FilamentSystem::SaveState(StateBag *bag) const {
  for (const Filament &f : flaps) f.SaveState(bag, "flap." + f.name + ".");
  bag->Put("spring", {spring.lambda, spring.active ? 1.0 : 0.0, spring.max_excess, spring.last_excess});
  bag->Put("flaps.last_iterations", (double)last_iterations);
}

PetscErrorCode FilamentSystem::LoadState(MPI_Comm comm, const StateBag &bag) {
  PetscFunctionBeginUser;
  for (Filament &f : flaps) PetscCall(f.LoadState(comm, bag, "flap." + f.name + "."));
  std::vector<double> s;
  PetscCall(bag.Get(comm, "spring", &s));
  spring.lambda = s[0];
  spring.active = s[1] != 0;
  spring.max_excess = s[2];
  spring.last_excess = s[3];
  PetscCall(bag.GetAs(comm, "flaps.last_iterations", &last_iterations));
  PetscFunctionReturn(PETSC_SUCCESS);
}

double FilamentSystem::TipDistance() const {
  if (flaps.size() < 2) return 0;
  return (flaps[0].Tip() - flaps[1].Tip()).norm();
}

Eigen::Vector2d FilamentSystem::TipForce(int flap) const {
  if (!spring.enabled || flaps.size() < 2 || spring.lambda == 0) return {0, 0};
  Eigen::Vector2d d = flaps[0].Tip() - flaps[1].Tip();
  const double len = d.norm();
  if (len == 0) return {0, 0};
  d /= len;
  return (flap == 0 ? -spring.lambda : spring.lambda) * d;
}

// One solve of the linearised constraints at the iterates Y: every flap's edge
// rows (lo, di, up) with right sides rhs and, with the spring stretched, the
// spring's row d_hat . (dX_tip,0 - dX_tip,1) - compliance dlambda = -g, its
// force along the tips' line at the iterate (as the tension). A bordered
// tridiagonal system: each flap's last edge row couples to dlambda, and the
// spring's row to both flaps' last tension unknowns (Schur complement on
// dlambda). Returns the tension increments, dlambda and the tips' displacements.
void FilamentSystem::SolveLinearised(const std::vector<std::vector<double>> &lo,
                                     const std::vector<std::vector<double>> &di,
                                     const std::vector<std::vector<double>> &up,
                                     const std::vector<std::vector<double>> &rhs, bool with_spring, double g,
                                     double compliance, std::vector<std::vector<double>> *dT, double *dlambda,
                                     std::vector<Eigen::Vector2d> *tip_disp) const {
  dT->resize(flaps.size());
  tip_disp->assign(flaps.size(), Eigen::Vector2d(0, 0));
  *dlambda = 0;
  if (!with_spring) {
    for (size_t i = 0; i < flaps.size(); ++i) Thomas(lo[i], di[i], up[i], rhs[i], &(*dT)[i]);
    return;
  }
  const Eigen::Vector2d dcur = flaps[0].Tip(flaps[0].Y) - flaps[1].Tip(flaps[1].Y);
  const Eigen::Vector2d dh = dcur / dcur.norm();
  std::vector<double> x[2], y[2];
  double s_coef[2];
  for (int i = 0; i < 2; ++i) {
    const Filament &fl = flaps[i];
    const PetscInt n = fl.Points(), e = n - 2;
    const double c = fl.StepFactor(), ds = fl.Ds();
    const Eigen::Vector2d E = fl.Node(fl.Y, n - 1) - fl.Node(fl.Y, n - 2);
    const double sign = (i == 0) ? -1.0 : 1.0;  // tip displacement per dlambda: sign * 2c/ds * dh
    std::vector<double> unit(n - 1, 0.0);
    unit[e] = 2.0 * E.dot(sign * 2.0 * c / ds * dh);
    s_coef[i] = (i == 0 ? 1.0 : -1.0) * (2.0 * c / ds) * (-(dh.dot(fl.EdgeDirection(e))));
    Thomas(lo[i], di[i], up[i], rhs[i], &x[i]);
    Thomas(lo[i], di[i], up[i], unit, &y[i]);
  }
  const double s_lambda =
      -(2.0 * flaps[0].StepFactor() / flaps[0].Ds() + 2.0 * flaps[1].StepFactor() / flaps[1].Ds()) - compliance;
  const PetscInt e0 = flaps[0].Points() - 2, e1 = flaps[1].Points() - 2;
  *dlambda = (-g - s_coef[0] * x[0][e0] - s_coef[1] * x[1][e1]) /
             (s_lambda - s_coef[0] * y[0][e0] - s_coef[1] * y[1][e1]);
  for (int i = 0; i < 2; ++i) {
    (*dT)[i].resize(x[i].size());
    for (size_t k = 0; k < x[i].size(); ++k) (*dT)[i][k] = x[i][k] - y[i][k] * *dlambda;
    const double sign = (i == 0) ? -1.0 : 1.0;
    (*tip_disp)[i] = sign * 2.0 * flaps[i].StepFactor() / flaps[i].Ds() * *dlambda * dh;
  }
}

PetscErrorCode FilamentSystem::LinearResponse(const std::vector<std::vector<double>> &da,
                                              std::vector<std::vector<double>> *dV) {
  PetscFunctionBeginUser;
  const size_t nf = flaps.size();
  std::vector<std::vector<double>> dY0(nf), dY(nf), x(nf), lo(nf), di(nf), up(nf), rhs(nf), dT;
  for (size_t i = 0; i < nf; ++i) {
    flaps[i].PredictResponse(da[i], &dY0[i]);
    flaps[i].ConstraintRows(&lo[i], &di[i], &up[i], &rhs[i]);  // the rows at the step's Y
  }
  const bool with_spring = spring.enabled && nf == 2 && spring.active;
  const double compliance = spring.stiffness > 0 ? 1.0 / spring.stiffness : 0.0;
  // y = the displacement x made to satisfy the linearised constraints at Y:
  // x + c D_q(dT) (+ the spring's), dT the constraint forces' increments.
  auto project = [&](const std::vector<std::vector<double>> &in, std::vector<std::vector<double>> *y) {
    for (size_t i = 0; i < nf; ++i) {
      const Filament &fl = flaps[i];
      for (PetscInt e = 0; e < fl.Points() - 1; ++e) {
        const Eigen::Vector2d E = fl.Node(fl.Y, e + 1) - fl.Node(fl.Y, e);
        rhs[i][e] = -2.0 * E.dot(fl.Node(in[i], e + 1) - fl.Node(in[i], e));
      }
    }
    double g = 0, dlambda = 0;
    if (with_spring) {
      const Eigen::Vector2d d = flaps[0].Tip(flaps[0].Y) - flaps[1].Tip(flaps[1].Y);
      g = d.normalized().dot(flaps[0].Tip(in[0]) - flaps[1].Tip(in[1]));
    }
    std::vector<Eigen::Vector2d> tip_disp;
    SolveLinearised(lo, di, up, rhs, with_spring, g, compliance, &dT, &dlambda, &tip_disp);
    *y = in;
    for (size_t i = 0; i < nf; ++i) flaps[i].TensionDisplacement(dT[i], tip_disp[i], &(*y)[i]);
  };
  // The constraint forces turn with the nodes. Step() applies them in
  // Gauss-Newton iterations along the iterates' edges, most of the tension
  // along the prediction's: dY = project(dY0 + c D_dq(T)), dq the edges'
  // change of dY0 (and the spring's force turning with the tips' distance).
  // Against central differences of Step() (tests/unit/test_filament) this is
  // nearer than the final edges' dq (a fixed point) at large tensions.
  x = dY0;
  for (size_t i = 0; i < nf; ++i) flaps[i].TurningDisplacement(dY0[i], &x[i]);
  if (with_spring) {
    const Eigen::Vector2d d = flaps[0].Tip(flaps[0].Y) - flaps[1].Tip(flaps[1].Y), dh = d / d.norm();
    const Eigen::Vector2d dd = flaps[0].Tip(dY0[0]) - flaps[1].Tip(dY0[1]);
    const Eigen::Vector2d dn = (dd - dh * dh.dot(dd)) / d.norm();
    for (int i = 0; i < 2; ++i) {
      const PetscInt tip = flaps[i].Points() - 1;
      const double f = (i == 0 ? -1.0 : 1.0) * 2.0 * flaps[i].StepFactor() / flaps[i].Ds() * spring.lambda;
      x[i][2 * tip] += f * dn[0];
      x[i][2 * tip + 1] += f * dn[1];
    }
  }
  project(x, &dY);
  dV->resize(nf);
  for (size_t i = 0; i < nf; ++i) {
    const double a = flaps[i].VelocityFactor();
    (*dV)[i].resize(dY[i].size());
    for (size_t k = 0; k < dY[i].size(); ++k) (*dV)[i][k] = a * dY[i][k];
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The Newton iteration of the projection with the spring's state fixed.
PetscErrorCode FilamentSystem::Project(double *residual, PetscInt *total,
                                       const std::function<Eigen::Vector2d()> &tip_vector,
                                       const std::function<double()> &residual_of, double compliance, bool coupled) {
  PetscFunctionBeginUser;
  std::vector<std::vector<double>> lo(flaps.size()), di(flaps.size()), up(flaps.size()), rhs(flaps.size()),
      dT(flaps.size());
  for (PetscInt it = 0; it < max_iterations; ++it, ++*total) {
    *residual = residual_of();
    if (*residual < tolerance && it > 0) break;
    for (size_t i = 0; i < flaps.size(); ++i) flaps[i].ConstraintRows(&lo[i], &di[i], &up[i], &rhs[i]);
    // The Newton direction: dT for each flap, dlambda for the spring.
    double dlambda = 0;
    std::vector<Eigen::Vector2d> tip_disp;
    const bool with_spring = coupled && spring.active;
    const double g = with_spring ? tip_vector().norm() - spring.rest - spring.lambda * compliance : 0.0;
    SolveLinearised(lo, di, up, rhs, with_spring, g, compliance, &dT, &dlambda, &tip_disp);
    // Backtracking: halve the step while it does not reduce the residual (the
    // constraints are quadratic in the step; far from the solution a full step
    // can overshoot).
    std::vector<std::vector<double>> Y0(flaps.size()), T0(flaps.size());
    for (size_t i = 0; i < flaps.size(); ++i) {
      Y0[i] = flaps[i].Y;
      T0[i] = flaps[i].T;
    }
    const double lambda0 = spring.lambda;
    double a = 1.0;
    for (int ls = 0;; ++ls) {
      for (size_t i = 0; i < flaps.size(); ++i) {
        std::vector<double> step(dT[i].size());
        for (size_t k = 0; k < step.size(); ++k) step[k] = a * dT[i][k];
        flaps[i].ApplyTension(step, a * tip_disp[i]);
      }
      spring.lambda = lambda0 + a * dlambda;
      if (residual_of() < *residual || ls == 10) break;
      for (size_t i = 0; i < flaps.size(); ++i) {
        flaps[i].Y = Y0[i];
        flaps[i].T = T0[i];
      }
      a *= 0.5;
    }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FilamentSystem::Step(MPI_Comm comm, double dt, const std::vector<Eigen::Vector2d> &bases,
                                    const std::vector<std::vector<double>> &f, double kappa,
                                    const std::vector<std::vector<double>> &U_target, bool commit,
                                    bool *diverged) {
  PetscFunctionBeginUser;
  if (diverged) *diverged = false;
  const bool coupled = spring.enabled && flaps.size() == 2;
  for (size_t i = 0; i < flaps.size(); ++i)
    PetscCall(flaps[i].Predict(dt, bases[i], f[i], kappa, U_target.empty() ? std::vector<double>() : U_target[i],
                               Eigen::Vector2d(0, 0)));
  const double compliance = spring.stiffness > 0 ? 1.0 / spring.stiffness : 0.0;
  auto tip_vector = [&]() {
    return Eigen::Vector2d(flaps[0].Node(flaps[0].Y, flaps[0].Points() - 1) -
                           flaps[1].Node(flaps[1].Y, flaps[1].Points() - 1));
  };
  // Residual of the whole system: the edges, and the spring's equation while it is stretched.
  auto residual_of = [&]() {
    double r = 0;
    for (Filament &fl : flaps) r = std::fmax(r, fl.ConstraintResidual());
    if (coupled && spring.active)
      r = std::fmax(r, std::fabs(tip_vector().norm() - spring.rest - spring.lambda * compliance) / spring.rest);
    return r;
  };
  // Active set of the spring: the Newton iteration runs with the spring either
  // stretched (its equation enforced, lambda free in sign) or slack (lambda = 0);
  // at convergence a negative lambda or a stretched slack spring switches the
  // state and the iteration runs again from the predicted positions (toggling
  // inside the iteration would stall it at the kink |d| = Delta).
  spring.lambda = 0;  // found again by the projection, with the tension
  spring.active = coupled && tip_vector().norm() > spring.rest;
  std::vector<std::vector<double>> Ystart(flaps.size());
  for (size_t i = 0; i < flaps.size(); ++i) Ystart[i] = flaps[i].Y;
  double residual = 0;
  PetscInt total = 0;
  for (int pass = 0; pass < 4; ++pass) {
    PetscCall(Project(&residual, &total, tip_vector, residual_of, compliance, coupled));
    if (!coupled) break;
    const bool switch_off = spring.active && spring.lambda < 0;
    const bool switch_on = !spring.active && tip_vector().norm() > spring.rest * (1 + tolerance);
    if (!switch_off && !switch_on) break;
    spring.active = switch_on;
    spring.lambda = 0;
    for (size_t i = 0; i < flaps.size(); ++i) {
      flaps[i].Y = Ystart[i];
      std::fill(flaps[i].T.begin(), flaps[i].T.end(), 0.0);
    }
  }
  last_iterations = total;
  residual = residual_of();
  if (!(std::isfinite(residual) && residual < 1e3 * tolerance)) {
    if (diverged) {
      *diverged = true;
      PetscFunctionReturn(PETSC_SUCCESS);
    }
    std::string who;
    for (const Filament &fl : flaps) who += Format(" %s: %g;", fl.name.c_str(), fl.ConstraintResidual());
    SETERRQ(comm, kErrRuntime,
            "the flaps diverged: the inextensibility projection did not converge (residual %g after %d iterations;"
            "%s tip spring %s, force %g); reduce -dt",
            residual, (int)total, who.c_str(), spring.active ? "stretched" : "slack", spring.lambda);
  }
  if (commit) Commit(dt);
  PetscFunctionReturn(PETSC_SUCCESS);
}

void FilamentSystem::Commit(double dt) {
  for (Filament &fl : flaps) fl.Commit(dt);
  if (spring.enabled && flaps.size() == 2) {
    spring.last_excess = TipDistance() / spring.rest - 1.0;
    spring.max_excess = std::fmax(spring.max_excess, spring.last_excess);
  }
}

}  // namespace rf
