// The constraint coupling (coupling/constraint.hpp) on two clamped flaps in a
// shear flow above a no-slip wall, without a buckle:
//  * after every step the fluid's velocity at the flaps' points of the step,
//    interpolated by a transfer of the test's own, equals the flaps' new
//    velocity to the solver's tolerance (the slip is the solve's residual);
//  * the force on the fluid is the opposite of the force on the flaps
//    (momentum error to round-off);
//  * the velocity stays divergence free (Poisson tolerance);
//  * the preconditioner's projection factors (u, v) are the least-squares
//    multiples of the flaps' Gram block J S that fit their exact block J P S
//    at the first step's points (assembled here with the test's own transfer,
//    one projection per unknown), and c J S is closer to J P S than J S is
//    over the whole block (Frobenius norm), the long-range entries included.
// It prints the Newton and GMRES iterations and the Poisson solves per step.
#include <cmath>

#include <Eigen/Dense>

#include "coupling/constraint.hpp"
#include "fluid/operators.hpp"
#include "testing.hpp"

using namespace rf;

static PetscErrorCode TestConstraint() {
  PetscFunctionBeginUser;
  GridSpec spec;
  spec.lx = 2.0;
  spec.ly = 1.0;
  spec.nx = 120;
  spec.y_uniform = 1.0;
  spec.ny_uniform = 60;
  spec.no_slip_bottom = true;
  StaggeredGrid g;
  PetscCall(g.Create(PETSC_COMM_WORLD, spec));
  FluidSolver fluid;
  PetscCall(fluid.Create(g, 100.0));
  PetscCall(KSPSetTolerances(fluid.pressure.ksp, 1e-10, 1e-14, PETSC_DEFAULT, 200));
  // A shear flow u = y (divergence free), the flaps at rest in it.
  {
    PetscScalar **u;
    PetscCall(DMDAVecGetArray(g.da, fluid.u, &u));
    for (PetscInt j = g.ys; j < g.ys + g.ym; ++j)
      for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) u[j][i] = g.yc[j];
    PetscCall(DMDAVecRestoreArray(g.da, fluid.u, &u));
  }
  const PetscInt n = 40;
  const double ct = 5.0 / 6, st = std::sqrt(1 - ct * ct), y0 = 0.0;
  FilamentSystem flaps;
  flaps.flaps.resize(2);
  auto straight = [&](double x0, double dir) {
    std::vector<double> X(2 * n);
    for (PetscInt k = 0; k < n; ++k) {
      X[2 * k] = x0 + dir * ct * k / (n - 1.0);
      X[2 * k + 1] = y0 + st * k / (n - 1.0);
    }
    return X;
  };
  PetscCall(flaps.flaps[0].Init(PETSC_COMM_WORLD, "left", straight(1 - 1.0 / 6 - ct, 1), 0.05,
                                BaseCondition::Clamped, {ct, st}));
  PetscCall(flaps.flaps[1].Init(PETSC_COMM_WORLD, "right", straight(1 + 1.0 / 6 + ct, -1), 0.05,
                                BaseCondition::Clamped, {-ct, st}));
  flaps.spring.enabled = true;
  flaps.spring.rest = 1.0 / 3;
  flaps.spring.stiffness = 1e4;
  FlapDrive drive;
  drive.eps = 0.018;
  CouplingTargets tg;
  tg.comm = PETSC_COMM_WORLD;
  tg.grid = &g;
  tg.fluid = &fluid;
  tg.flaps = &flaps;
  tg.drive = &drive;
  ConstraintCoupling coupling;
  PetscCall(coupling.Setup(tg));
  IBTransfer check;
  PetscCall(check.Create(g, tg.kernel));
  // The flaps' exact block A = J P S and Gram block G = J S at X^0 (the
  // points from node 1, their Lagrangian weights), per component.
  Eigen::MatrixXd A, G;
  {
    std::vector<double> xy0, ds0;
    for (const Filament &f : flaps.flaps) {
      xy0.insert(xy0.end(), f.X.begin() + 2, f.X.end());
      const std::vector<double> w = f.Weights();
      ds0.insert(ds0.end(), w.begin() + 1, w.end());
    }
    const PetscInt np = (PetscInt)ds0.size(), m = 2 * np;
    PetscCall(check.SetPoints(xy0, {{"flaps", 0, np}}));
    Vec fx, fy;
    PetscCall(DMCreateGlobalVector(g.da, &fx));
    PetscCall(VecDuplicate(fx, &fy));
    A.resize(m, m);
    G = Eigen::MatrixXd::Zero(m, m);
    std::vector<double> e(m, 0.0), col;
    for (PetscInt j = 0; j < m; ++j) {
      PetscCall(VecSet(fx, 0.0));
      PetscCall(VecSet(fy, 0.0));
      e[j] = 1.0;
      PetscCall(check.Spread(0, np, e.data(), ds0.data(), fx, fy, 1.0));
      e[j] = 0.0;
      PetscCall(fluid.ProjectField(fx, fy));
      PetscCall(check.Interpolate(fx, fy, &col));
      A.col(j) = Eigen::Map<const Eigen::VectorXd>(col.data(), m);
    }
    PetscCall(VecDestroy(&fx));
    PetscCall(VecDestroy(&fy));
    std::vector<GramEntry> entries;
    for (int c = 0; c < 2; ++c) {
      entries.clear();
      check.AppendGram(check, c, 0, 0, &entries);
      for (const GramEntry &ge : entries) G(2 * ge.row + c, 2 * ge.col + c) += ge.value * ds0[ge.col];
    }
  }
  const double h = 2.5e-4, tol = coupling.options.tol;
  double worst = 0, worst_reported = 0;
  for (int step = 0; step < 40; ++step) {
    PetscCall(fluid.Predict(h));
    PetscCall(coupling.AfterPredictor(step * h, h));
    std::vector<double> xy, U, V;
    for (const Filament &f : flaps.flaps) {
      xy.insert(xy.end(), f.X_old.begin() + 2, f.X_old.end());  // the step's points X^n, from node 1
      V.insert(V.end(), f.V.begin() + 2, f.V.end());
    }
    PetscCall(check.SetPoints(xy, {{"flaps", 0, (PetscInt)(xy.size() / 2)}}));
    PetscCall(check.Interpolate(fluid.u, fluid.v, &U));
    double slip = 0;
    for (size_t k = 0; k < U.size() / 2; ++k) slip = std::fmax(slip, std::hypot(U[2 * k] - V[2 * k], U[2 * k + 1] - V[2 * k + 1]));
    worst = std::fmax(worst, slip);
    worst_reported = std::fmax(worst_reported, coupling.FlapSlip().max);
    std::vector<double> cols;
    coupling.ColumnValues(&cols);
    if (step % 10 == 0 || step == 39)
      PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                            "step %2d: slip %.2e (reported %.2e), Newton %g, GMRES %g, Poisson solves %g, momentum "
                            "error %.1e, spring %s\n",
                            step + 1, slip, cols[0], cols[1], cols[2], cols[3], cols[4],
                            flaps.spring.active ? "taut" : "slack"));
    RF_CHECK(cols[4] < 1e-12);
    if (step == 0) {
      // The fit over the Gram's entries, component by component, against the coupling's.
      const std::array<double, 2> &c = coupling.ProjectionFactors();
      Eigen::MatrixXd cG = G;
      for (int d = 0; d < 2; ++d) {
        double num = 0, den = 0;
        for (Eigen::Index i = d; i < G.rows(); i += 2)
          for (Eigen::Index j = d; j < G.cols(); j += 2) {
            num += A(i, j) * G(i, j);
            den += G(i, j) * G(i, j);
          }
        RF_CHECK_NEAR(c[d], num / den, 1e-9 * num / den);
        for (Eigen::Index i = d; i < G.rows(); i += 2)
          for (Eigen::Index j = d; j < G.cols(); j += 2) cG(i, j) *= c[d];
      }
      const double e0 = (A - G).norm(), e1 = (A - cG).norm();
      PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                            "projection factors %.4f (u), %.4f (v); |J P S - J S| / |J P S| %.3f, |J P S - c J S| / "
                            "|J P S| %.3f\n",
                            c[0], c[1], e0 / A.norm(), e1 / A.norm()));
      RF_CHECK(c[0] > 0 && c[0] < 1 && c[1] > 0 && c[1] < 1);
      RF_CHECK(e1 < 0.75 * e0);
    }
  }
  PetscReal div;
  PetscCall(fluid.MaxDivergence(&div));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "largest slip over 40 steps %.2e (tolerance %.0e), reported %.2e; max |D u| %.1e\n",
                        worst, tol, worst_reported, (double)div));
  RF_CHECK(worst <= tol);
  RF_CHECK_NEAR(worst, worst_reported, 1e-12);
  RF_CHECK(div < 1e-8);
  PetscFunctionReturn(PETSC_SUCCESS);
}

RF_TEST_MAIN(TestConstraint)
