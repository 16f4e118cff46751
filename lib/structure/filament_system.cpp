#include "structure/filament_system.hpp"

#include <cmath>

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

PetscErrorCode FilamentSystem::Step(MPI_Comm comm, double dt, const std::vector<Eigen::Vector2d> &bases,
                                    const std::vector<std::vector<double>> &f, double kappa,
                                    const std::vector<std::vector<double>> &U_target) {
  PetscFunctionBeginUser;
  const bool coupled = spring.enabled && flaps.size() == 2;
  for (size_t i = 0; i < flaps.size(); ++i)
    PetscCall(flaps[i].Predict(dt, bases[i], f[i], kappa, U_target.empty() ? std::vector<double>() : U_target[i],
                               Eigen::Vector2d(0, 0)));
  spring.lambda = 0;  // found again by the projection, with the tension
  spring.active = false;

  std::vector<std::vector<double>> lo(flaps.size()), di(flaps.size()), up(flaps.size()), rhs(flaps.size()),
      dT(flaps.size());
  double residual = 0;
  PetscInt it = 0;
  Eigen::Vector2d dn(1, 0);
  if (coupled) dn = (flaps[0].Tip() - flaps[1].Tip()).normalized();
  for (; it < max_iterations; ++it) {
    residual = 0;
    for (Filament &fl : flaps) residual = std::fmax(residual, fl.ConstraintResidual());
    Eigen::Vector2d d(0, 0), dh(0, 0);
    double dist = 0, g = 0;
    if (coupled) {
      d = flaps[0].Node(flaps[0].Y, flaps[0].Points() - 1) - flaps[1].Node(flaps[1].Y, flaps[1].Points() - 1);
      dist = d.norm();
      dh = dn;  // the spring's force acts along the tips' line at t^n (as the tension)
      if (!spring.active && dist > spring.rest) spring.active = true;
      const double compliance = spring.stiffness > 0 ? 1.0 / spring.stiffness : 0.0;
      g = dist - spring.rest - spring.lambda * compliance;
      if (spring.active) residual = std::fmax(residual, std::fabs(g) / spring.rest);
    }
    if (residual < tolerance && it > 0) break;
    for (size_t i = 0; i < flaps.size(); ++i) flaps[i].ConstraintRows(&lo[i], &di[i], &up[i], &rhs[i]);
    if (coupled && spring.active) {
      // Bordered system: each flap's last edge row couples to dlambda, and the
      // spring's row couples to both flaps' last tension unknowns.
      const double compliance = spring.stiffness > 0 ? 1.0 / spring.stiffness : 0.0;
      std::vector<double> x[2], y[2];
      double b_last[2], s_coef[2];
      for (int i = 0; i < 2; ++i) {
        Filament &fl = flaps[i];
        const PetscInt n = fl.Points(), e = n - 2;
        const double c = fl.StepFactor(), ds = fl.Ds();
        const Eigen::Vector2d E = fl.Node(fl.Y, n - 1) - fl.Node(fl.Y, n - 2);
        const double sign = (i == 0) ? -1.0 : 1.0;  // tip displacement per dlambda: sign * 2c/ds * dh
        b_last[i] = 2.0 * E.dot(sign * 2.0 * c / ds * dh);
        s_coef[i] = (i == 0 ? 1.0 : -1.0) * (2.0 * c / ds) * (-(dh.dot(fl.EdgeDirection(e))));
        std::vector<double> unit(n - 1, 0.0);
        unit[e] = b_last[i];
        Thomas(lo[i], di[i], up[i], rhs[i], &x[i]);
        Thomas(lo[i], di[i], up[i], unit, &y[i]);
      }
      const double c0 = flaps[0].StepFactor(), ds0 = flaps[0].Ds(), c1 = flaps[1].StepFactor(), ds1 = flaps[1].Ds();
      const double s_lambda = -(2.0 * c0 / ds0 + 2.0 * c1 / ds1) - compliance;
      const PetscInt e0 = flaps[0].Points() - 2, e1 = flaps[1].Points() - 2;
      const double dlambda = (-g - s_coef[0] * x[0][e0] - s_coef[1] * x[1][e1]) /
                             (s_lambda - s_coef[0] * y[0][e0] - s_coef[1] * y[1][e1]);
      for (int i = 0; i < 2; ++i) {
        dT[i].resize(x[i].size());
        for (size_t k = 0; k < x[i].size(); ++k) dT[i][k] = x[i][k] - y[i][k] * dlambda;
        const double sign = (i == 0) ? -1.0 : 1.0;
        flaps[i].ApplyTension(dT[i], sign * 2.0 * flaps[i].StepFactor() / flaps[i].Ds() * dlambda * dh);
      }
      spring.lambda += dlambda;
      if (spring.lambda < 0) {  // the spring would push: it is slack
        spring.lambda = 0;
        spring.active = false;
      }
    } else {
      for (size_t i = 0; i < flaps.size(); ++i) {
        Thomas(lo[i], di[i], up[i], rhs[i], &dT[i]);
        flaps[i].ApplyTension(dT[i], Eigen::Vector2d(0, 0));
      }
    }
  }
  last_iterations = it;
  PetscCheck(std::isfinite(residual) && residual < 1e3 * tolerance, comm, kErrRuntime,
             "the flaps diverged: the inextensibility projection did not converge (residual %g after %d "
             "iterations); reduce -dt",
             residual, (int)it);
  for (Filament &fl : flaps) fl.Commit(dt);
  if (coupled) {
    spring.last_excess = TipDistance() / spring.rest - 1.0;
    spring.max_excess = std::fmax(spring.max_excess, spring.last_excess);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
