// The pressure Poisson problem on the stretched grid (VALIDATION.md section 1):
// p = cos(2 pi x / Lx) cos(pi y / Ly), periodic in x, homogeneous Neumann in y,
// solved with the application's KSP (CG + hypre BoomerAMG by default) on the
// paper's grid family; the max-norm error must fall at second order. And the
// exact FFT-tridiagonal solver (fluid/fft_poisson.hpp) against the assembled
// matrix: x = A^{-1} (A x0 + c) returns a random zero-mean x0 to round-off
// (the constant c, outside A's range, removed by the solver).
#include <cmath>

#include "fluid/fft_poisson.hpp"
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

static PetscErrorCode FFTRoundTrip(double refine, double *err) {
  PetscFunctionBeginUser;
  GridSpec spec;
  spec.refine = refine;
  StaggeredGrid g;
  PetscCall(g.Create(PETSC_COMM_WORLD, spec));
  PressureSolver ps;
  PetscCall(ps.Create(g));
  FFTPoisson fft;
  Vec x0, b, x;
  PetscCall(DMCreateGlobalVector(g.da, &x0));
  PetscCall(VecDuplicate(x0, &b));
  PetscCall(VecDuplicate(x0, &x));
  PetscScalar **a;
  PetscCall(DMDAVecGetArray(g.da, x0, &a));
  for (PetscInt j = g.ys; j < g.ys + g.ym; ++j)  // a rank-independent pseudo-random field
    for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) a[j][i] = std::sin(12.9898 * i + 78.233 * j + 0.5 * i * j);
  PetscCall(DMDAVecRestoreArray(g.da, x0, &a));
  PetscCall(MatNullSpaceRemove(ps.nullspace, x0));
  PetscCall(MatMult(ps.A, x0, b));
  PetscCall(VecShift(b, 3.0));  // an inconsistent constant: the solver removes it
  PetscCall(fft.Create(g, b));
  PetscCall(fft.Solve(b, x));   // zero mean, as x0
  PetscCall(VecAXPY(x, -1.0, x0));
  PetscReal e, n0;
  PetscCall(VecNorm(x, NORM_INFINITY, &e));
  PetscCall(VecNorm(x0, NORM_INFINITY, &n0));
  *err = e / n0;
  PetscCall(VecDestroy(&x0));
  PetscCall(VecDestroy(&b));
  PetscCall(VecDestroy(&x));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestPoisson() {
  PetscFunctionBeginUser;
  for (double r : {1.0, 1.5}) {
    double e;
    PetscCall(FFTRoundTrip(r, &e));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "FFT solver, refine %g: |A^-1 (A x0 + c) - x0| / |x0| = %.2e\n", r, e));
    RF_CHECK(e < 1e-10);
  }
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
