// The pressure Poisson problem on the stretched grid (VALIDATION.md section 1):
// p = cos(2 pi x / Lx) cos(pi y / Ly), periodic in x, homogeneous Neumann in y,
// solved with the application's KSP (CG + hypre BoomerAMG by default) on the
// paper's grid family; the max-norm error must fall at second order.
#include <cmath>

#include "fluid/pressure_solver.hpp"
#include "testing.hpp"

using namespace rf;

static PetscErrorCode SolveOnce(double refine, double *err, PetscInt *its) {
  PetscFunctionBeginUser;
  GridSpec spec;  // the paper's grid: 360 x 76 at refine 1
  spec.refine = refine;
  StaggeredGrid g;
  PetscCall(g.Create(PETSC_COMM_WORLD, spec));
  PressureSolver ps;
  PetscCall(ps.Create(g));
  PetscCall(KSPSetTolerances(ps.ksp, 1e-12, 1e-14, PETSC_DEFAULT, 500));
  const double k = 2 * M_PI / g.lx, l = M_PI / g.ly;
  Vec b, x, exact;
  PetscCall(DMCreateGlobalVector(g.da, &b));
  PetscCall(VecDuplicate(b, &x));
  PetscCall(VecDuplicate(b, &exact));
  PetscScalar **pb, **pe;
  PetscCall(DMDAVecGetArray(g.da, b, &pb));
  PetscCall(DMDAVecGetArray(g.da, exact, &pe));
  for (PetscInt j = g.ys; j < g.ys + g.ym; ++j)
    for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) {
      const double p = std::cos(k * g.xc[i]) * std::cos(l * g.yc[j]);
      pe[j][i] = p;
      pb[j][i] = -g.dx * g.hy[j] * (-(k * k + l * l) * p);  // b = -V lap p
    }
  PetscCall(DMDAVecRestoreArray(g.da, b, &pb));
  PetscCall(DMDAVecRestoreArray(g.da, exact, &pe));
  PetscCall(VecSet(x, 0));
  PetscCall(ps.Solve(b, x, 0));
  *its = ps.last_iterations;
  // Both zero-mean (the solver removes the constant); compare.
  PetscCall(MatNullSpaceRemove(ps.nullspace, exact));
  PetscCall(VecAXPY(x, -1.0, exact));
  PetscReal e;
  PetscCall(VecNorm(x, NORM_INFINITY, &e));
  *err = e;
  PetscCall(VecDestroy(&b));
  PetscCall(VecDestroy(&x));
  PetscCall(VecDestroy(&exact));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestPoisson() {
  PetscFunctionBeginUser;
  std::vector<double> err;
  // The paper's grid and three refinements by its factor 1.5.
  for (double r : {1.0, 1.5, 2.25, 3.375}) {
    double e;
    PetscInt its;
    PetscCall(SolveOnce(r, &e, &its));
    err.push_back(e);
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "refine %g: max error %.4e (%d iterations)\n", r, e, (int)its));
  }
  const auto p = rftest::Orders(err, 1.5);
  for (size_t k = 0; k < p.size(); ++k) {
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "observed order %.3f\n", p[k]));
    RF_CHECK_GE(p[k], 1.8);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

RF_TEST_MAIN(TestPoisson)
