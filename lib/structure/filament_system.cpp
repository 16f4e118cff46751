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

FilamentSystem::StepIndex::StepIndex(const std::vector<Filament> &flaps) {
  for (const Filament &fl : flaps) {
    first.push_back(blocks);
    ne.push_back(fl.Points() - 1);
    blocks += (int)(fl.Points() - 1);
  }
}

// The consistent step's equations, one per unknown: node k's
//   Y_k - P_k - c w_k / ds (T_k q_k - T_{k-1} q_{k-1}) - [tip] s_i (2 c / ds) lambda d_hat = 0,
// q_e = E_e / ds, w_k = 1 inside and 2 at the free end (its half mass),
// s_0 = -1, s_1 = +1 (the spring pulls the tips together); edge e's
// |E_e|^2 / ds^2 - 1 = 0 (in the row of T_e, in node e + 1's block); the
// spring's |d| - Delta - lambda / k = 0 (in the row of lambda); the unused
// fourth unknown of every other block is held at zero by an identity row.
void FilamentSystem::Equations(bool with_spring, const std::vector<std::vector<double>> &Ypred, Eigen::VectorXd *r,
                               BlockTridiagonal *J) const {
  const StepIndex idx(flaps);
  r->setZero(idx.Size());
  if (J->Blocks() != idx.blocks)
    J->Resize(idx.blocks);
  else
    J->SetZero();
  const int il = idx.Lambda();
  for (int b = 0; b < idx.blocks; ++b)
    if (!(with_spring && 4 * b + 3 == il)) J->Add(4 * b + 3, 4 * b + 3, 1.0);
  Eigen::Vector2d dvec(0, 0), dh(0, 0);
  double dlen = 1;
  if (with_spring) {
    dvec = flaps[0].Tip(flaps[0].Y) - flaps[1].Tip(flaps[1].Y);
    dlen = dvec.norm();
    dh = dvec / dlen;
  }
  const Eigen::Matrix2d Pn = Eigen::Matrix2d::Identity() - dh * dh.transpose();
  for (size_t i = 0; i < flaps.size(); ++i) {
    const Filament &fl = flaps[i];
    const PetscInt n = fl.Points(), ne = n - 1;
    const double ds = fl.Ds(), c = fl.StepFactor();
    const std::vector<double> &Y = fl.Y, &T = fl.T, &P = Ypred[i];
    auto q = [&](PetscInt e, int d) { return (Y[2 * (e + 1) + d] - Y[2 * e + d]) / ds; };
    for (PetscInt k = 1; k < n; ++k) {
      const double w = (k == n - 1) ? 2.0 : 1.0, cw = c * w / ds;
      const bool right = k <= ne - 1;  // edge k exists
      for (int d = 0; d < 2; ++d) {
        const int row = idx.Y(i, k, d);
        double val = Y[2 * k + d] - P[2 * k + d] + cw * T[k - 1] * q(k - 1, d);
        J->Add(row, row, 1.0 + cw / ds * (T[k - 1] + (right ? T[k] : 0.0)));
        if (k - 1 >= 1) J->Add(row, idx.Y(i, k - 1, d), -cw / ds * T[k - 1]);
        J->Add(row, idx.T(i, k - 1), cw * q(k - 1, d));
        if (right) {
          val -= cw * T[k] * q(k, d);
          J->Add(row, idx.Y(i, k + 1, d), -cw / ds * T[k]);
          J->Add(row, idx.T(i, k), -cw * q(k, d));
        }
        (*r)[row] = val;
      }
    }
    for (PetscInt e = 0; e < ne; ++e) {
      const double ex = Y[2 * e + 2] - Y[2 * e], ey = Y[2 * e + 3] - Y[2 * e + 1], s2 = ds * ds;
      const int row = idx.T(i, e);
      (*r)[row] = (ex * ex + ey * ey) / s2 - 1.0;
      J->Add(row, idx.Y(i, e + 1, 0), 2 * ex / s2);
      J->Add(row, idx.Y(i, e + 1, 1), 2 * ey / s2);
      if (e >= 1) {
        J->Add(row, idx.Y(i, e, 0), -2 * ex / s2);
        J->Add(row, idx.Y(i, e, 1), -2 * ey / s2);
      }
    }
  }
  if (with_spring) {
    const double lam = spring.lambda, comp = spring.stiffness > 0 ? 1.0 / spring.stiffness : 0.0;
    const int tip[2] = {idx.Y(0, idx.ne[0], 0), idx.Y(1, idx.ne[1], 0)};
    for (int i = 0; i < 2; ++i) {
      const double si = (i == 0) ? -1.0 : 1.0, f = si * 2.0 * flaps[i].StepFactor() / flaps[i].Ds();
      for (int d = 0; d < 2; ++d) {
        const int row = tip[i] + d;
        (*r)[row] -= f * lam * dh[d];
        J->Add(row, il, -f * dh[d]);
        // d_hat's turning with the tips: d(d_hat) = Pn (dY_tip0 - dY_tip1) / |d|
        for (int j = 0; j < 2; ++j)
          for (int e = 0; e < 2; ++e) J->Add(row, tip[j] + e, -f * lam * Pn(d, e) / dlen * (j == 0 ? 1.0 : -1.0));
      }
      for (int e = 0; e < 2; ++e) J->Add(il, tip[i] + e, (i == 0 ? 1.0 : -1.0) * dh[e]);
    }
    (*r)[il] = dlen - spring.rest - lam * comp;
    J->Add(il, il, -comp);
  }
}

PetscErrorCode FilamentSystem::Polish(bool with_spring, const std::vector<std::vector<double>> &Ypred, bool *ok) {
  PetscFunctionBeginUser;
  *ok = false;
  kkt_valid_ = false;
  const StepIndex idx(flaps);
  Eigen::VectorXd r, rt;
  // The node equations' round-off: that of the positions (lab-frame x of
  // about 3), not a fraction of ds (1e-13 ds was below it on fine grids).
  double ymax = 0;
  for (const Filament &fl : flaps)
    for (double y : fl.Y) ymax = std::fmax(ymax, std::fabs(y));
  const double node_tol = 1e-14 * (1.0 + ymax);
  // The largest node and constraint residuals, and the residual's size for
  // the line search: the node equations over ds (a fraction of an edge), the
  // constraints as they are, the spring's over Delta.
  auto norms = [&](const Eigen::VectorXd &res, double *rn, double *rc) {
    double m = 0;
    *rn = *rc = 0;
    for (size_t i = 0; i < flaps.size(); ++i) {
      const double ds = flaps[i].Ds();
      for (PetscInt k = 1; k <= idx.ne[i]; ++k)
        for (int d = 0; d < 2; ++d) {
          const double v = res[idx.Y(i, k, d)];
          m += std::pow(v / ds, 2);
          *rn = std::fmax(*rn, std::fabs(v));
        }
      for (PetscInt e = 0; e < idx.ne[i]; ++e) {
        const double v = res[idx.T(i, e)];
        m += v * v;
        *rc = std::fmax(*rc, std::fabs(v));
      }
    }
    if (with_spring) {
      const double v = res[idx.Lambda()] / spring.rest;
      m += v * v;
      *rc = std::fmax(*rc, std::fabs(v));
    }
    return std::sqrt(m);
  };
  auto move = [&](const Eigen::VectorXd &dz, double a) {
    for (size_t i = 0; i < flaps.size(); ++i) {
      Filament &fl = flaps[i];
      for (PetscInt k = 1; k <= idx.ne[i]; ++k)
        for (int d = 0; d < 2; ++d) fl.Y[2 * k + d] += a * dz[idx.Y(i, k, d)];
      for (PetscInt e = 0; e < idx.ne[i]; ++e) fl.T[e] += a * dz[idx.T(i, e)];
    }
    if (with_spring) spring.lambda += a * dz[idx.Lambda()];
  };
  Equations(with_spring, Ypred, &r, &kkt_);
  for (PetscInt it = 0; it < 30; ++it) {
    if (!kkt_.Factor()) break;
    // Converged: the node equations to the positions' round-off, the
    // constraints to the projection's tolerance.
    double rn, rc;
    const double m0 = norms(r, &rn, &rc);
    if (!std::isfinite(m0)) break;
    if (it > 0 && rn <= node_tol && rc <= tolerance) {
      *ok = true;
      kkt_valid_ = true;
      break;
    }
    Eigen::VectorXd dz = -r;
    kkt_.Solve(&dz);
    // Newton's step, halved while the residual does not fall (far from the
    // solution, at tensions with c T / ds^2 of order one).
    double a = 1;
    for (int cut = 0;; ++cut) {
      move(dz, a);
      Equations(with_spring, Ypred, &rt, &kkt_trial_);
      if (norms(rt, &rn, &rc) < m0 || cut == 20 || m0 < 1e-15) break;
      move(dz, -a);
      a *= 0.5;
    }
    r.swap(rt);
    std::swap(kkt_, kkt_trial_);
  }
  if (!*ok) {
    double tmin = INFINITY, tmax = -INFINITY, cmax = 0;
    for (const Filament &fl : flaps) {
      for (double te : fl.T) {
        tmin = std::fmin(tmin, te);
        tmax = std::fmax(tmax, te);
      }
      cmax = std::fmax(cmax, fl.StepFactor() / (fl.Ds() * fl.Ds()));
    }
    PetscCall(PetscInfo(nullptr,
                        "the consistent flap step did not converge: tensions %g to %g (c / ds^2 = %g), spring %s "
                        "(force %g)\n",
                        tmin, tmax, cmax, with_spring ? "stretched" : "slack", spring.lambda));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FilamentSystem::LinearResponse(const std::vector<std::vector<double>> &da,
                                              std::vector<std::vector<double>> *dV) {
  PetscFunctionBeginUser;
  Eigen::Index rows = 0;
  for (const Filament &f : flaps) rows += 2 * f.Points();
  Eigen::MatrixXd a(rows, 1), v;
  rows = 0;
  for (size_t i = 0; i < flaps.size(); ++i) {
    const Eigen::Index n = 2 * flaps[i].Points();
    PetscCheck((Eigen::Index)da[i].size() == n, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
               "LinearResponse: flap %d has %d values, not %d", (int)i, (int)da[i].size(), (int)n);
    a.middleRows(rows, n) = Eigen::Map<const Eigen::VectorXd>(da[i].data(), n);
    rows += n;
  }
  PetscCall(LinearResponse(a, &v));
  dV->resize(flaps.size());
  rows = 0;
  for (size_t i = 0; i < flaps.size(); ++i) {
    const Eigen::Index n = 2 * flaps[i].Points();
    (*dV)[i].assign(v.data() + rows, v.data() + rows + n);
    rows += n;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FilamentSystem::LinearResponse(const Eigen::MatrixXd &da, Eigen::MatrixXd *dV) {
  PetscFunctionBeginUser;
  // The derivative of the consistent step: J dz = (dY_pred, 0, 0), J the
  // Jacobian of its equations at its solution (factored by Polish).
  const size_t nf = flaps.size();
  PetscCheck(consistent && kkt_valid_, PETSC_COMM_SELF, kErrRuntime,
             "LinearResponse needs a consistent step (FilamentSystem::consistent) to linearise about");
  const StepIndex idx(flaps);
  const Eigen::Index K = da.cols();
  Eigen::MatrixXd z = Eigen::MatrixXd::Zero(idx.Size(), K), dp;
  Eigen::Index row = 0;
  for (size_t i = 0; i < nf; ++i) {
    const Eigen::Index rows = 2 * flaps[i].Points();
    flaps[i].PredictResponse(da.middleRows(row, rows), &dp);
    for (PetscInt k = 1; k <= idx.ne[i]; ++k)
      for (int d = 0; d < 2; ++d) z.row(idx.Y(i, k, d)) = dp.row(2 * k + d);
    row += rows;
  }
  PetscCheck(row == da.rows(), PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ, "LinearResponse: %d rows for the flaps' %d values",
             (int)da.rows(), (int)row);
  kkt_.Solve(&z);
  dV->setZero(row, K);
  row = 0;
  for (size_t i = 0; i < nf; ++i) {
    const double a = flaps[i].VelocityFactor();
    for (PetscInt k = 1; k <= idx.ne[i]; ++k)
      for (int d = 0; d < 2; ++d) dV->row(row + 2 * k + d) = a * z.row(idx.Y(i, k, d));
    row += 2 * flaps[i].Points();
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
  kkt_valid_ = false;
  double residual = 0;
  PetscInt total = 0;
  bool polished = true;
  for (int pass = 0; pass < 4; ++pass) {
    PetscCall(Project(&residual, &total, tip_vector, residual_of, compliance, coupled));
    if (consistent) PetscCall(Polish(coupled && spring.active, Ystart, &polished));
    if (!polished) break;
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
  if (!polished || !(std::isfinite(residual) && residual < 1e3 * tolerance)) {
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
