// The pressure Poisson problem on the stretched grid (VALIDATION.md section 1):
// p = cos(2 pi x / Lx) cos(pi y / Ly), periodic in x, homogeneous Neumann in y,
// solved with the application's KSP (CG + hypre BoomerAMG by default) on the
// paper's grid family; the max-norm error must fall at second order. And the
// exact FFT-tridiagonal solver (fluid/fft_poisson.hpp) against the assembled
// matrix: x = A^{-1} (A x0 + c) returns a random zero-mean x0 to round-off
// (the constant c, outside A's range, removed by the solver), also for right
// sides zero outside a band of rows (its zero rows not transformed). And the
// successive solves' initial guess (fluid/projection_guess.hpp): exact for
// levels on a quadratic in time, the error A-orthogonal to the levels and
// below the last level's and the quadratic extrapolation's in the A-norm, the
// ring of K levels, Truncate(), and a checkpoint's round trip forming bitwise
// the same guess.
#include <cmath>

#include "fluid/fft_poisson.hpp"
#include "fluid/pressure_solver.hpp"
#include "fluid/projection_guess.hpp"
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

// The grid refined by refine, its pressure solver (the assembled A and its
// null space) and three vectors of the grid (FFTRoundTrip, FFTCompactSupport).
static PetscErrorCode FFTSetup(double refine, StaggeredGrid *g, PressureSolver *ps, Vec v[3]) {
  PetscFunctionBeginUser;
  GridSpec spec;
  spec.refine = refine;
  PetscCall(g->Create(PETSC_COMM_WORLD, spec));
  PetscCall(ps->Create(*g));
  PetscCall(DMCreateGlobalVector(g->da, &v[0]));
  PetscCall(VecDuplicate(v[0], &v[1]));
  PetscCall(VecDuplicate(v[0], &v[2]));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode FFTRoundTrip(double refine, double *err) {
  PetscFunctionBeginUser;
  StaggeredGrid g;
  PressureSolver ps;
  FFTPoisson fft;
  Vec v[3];
  PetscCall(FFTSetup(refine, &g, &ps, v));
  Vec x0 = v[0], b = v[1], x = v[2];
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

// The FFT solver with right sides that are zero outside a band of rows
// [j0, j1) (as the constraint coupling's products': the rows' pairs that are
// zero are not transformed): A x = b - mean(b) to round-off, and x = 0 for
// b = 0.
static PetscErrorCode FFTCompactSupport(double refine, double *worst) {
  PetscFunctionBeginUser;
  StaggeredGrid g;
  PressureSolver ps;
  FFTPoisson fft;
  Vec v[3];
  PetscCall(FFTSetup(refine, &g, &ps, v));
  Vec b = v[0], x = v[1], r = v[2];
  PetscCall(fft.Create(g, b));
  *worst = 0;
  const PetscInt ny = g.ny;
  const PetscInt bands[][2] = {{0, 5}, {3, 4}, {ny - 1, ny}, {10, 45}, {0, ny}, {0, 0}};
  for (const auto &band : bands) {
    PetscScalar **a;
    PetscCall(DMDAVecGetArray(g.da, b, &a));
    for (PetscInt j = g.ys; j < g.ys + g.ym; ++j)
      for (PetscInt i = g.xs; i < g.xs + g.xm; ++i)
        a[j][i] = (j >= band[0] && j < band[1]) ? std::sin(12.9898 * i + 78.233 * j + 0.5 * i * j) : 0.0;
    PetscCall(DMDAVecRestoreArray(g.da, b, &a));
    PetscCall(fft.Solve(b, x));
    PetscCall(MatNullSpaceRemove(ps.nullspace, b));
    PetscCall(MatMult(ps.A, x, r));
    PetscCall(VecAXPY(r, -1.0, b));
    PetscReal e, nb, nx;
    PetscCall(VecNorm(r, NORM_INFINITY, &e));
    PetscCall(VecNorm(b, NORM_INFINITY, &nb));
    PetscCall(VecNorm(x, NORM_INFINITY, &nx));
    const double rel = band[1] > band[0] ? e / nb : nx;  // b = 0: x itself
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "FFT solver, refine %g, right side in rows [%d, %d): |A x - b| / |b| = %.2e\n",
                          refine, (int)band[0], (int)band[1], rel));
    *worst = std::fmax(*worst, rel);
  }
  PetscCall(VecDestroy(&b));
  PetscCall(VecDestroy(&x));
  PetscCall(VecDestroy(&r));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// ||x||_A for A positive semi-definite.
static PetscErrorCode ANorm(Mat A, Vec x, Vec w, double *n) {
  PetscFunctionBeginUser;
  PetscScalar d;
  PetscCall(MatMult(A, x, w));
  PetscCall(VecDot(x, w, &d));
  *n = std::sqrt(std::max(0.0, (double)d));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestProjectionGuess() {
  PetscFunctionBeginUser;
  GridSpec spec;  // the paper's grid coarsened by 2: 180 x 38
  spec.refine = 0.5;
  StaggeredGrid g;
  PetscCall(g.Create(PETSC_COMM_WORLD, spec));
  PressureSolver ps;
  PetscCall(ps.Create(g));
  Mat A = ps.A;
  const PetscInt K = 4;
  Vec a, b, c, d, x, y, rhs, w, e;
  PetscCall(DMCreateGlobalVector(g.da, &a));
  for (Vec *v : {&b, &c, &d, &x, &y, &rhs, &w, &e}) PetscCall(VecDuplicate(a, v));
  PetscRandom rnd;
  PetscCall(PetscRandomCreate(PETSC_COMM_WORLD, &rnd));
  PetscCall(PetscRandomSetSeed(rnd, 20261224));
  PetscCall(PetscRandomSeed(rnd));
  for (Vec v : {a, b, c, d}) {
    PetscCall(VecSetRandom(v, rnd));
    PetscCall(MatNullSpaceRemove(ps.nullspace, v));
  }
  PetscCall(VecScale(d, 1e-3));
  // The level of "time" k: a + k b + k^2 c (zero mean).
  auto level = [&](double k, Vec out) {
    PetscFunctionBeginUser;
    PetscCall(VecCopy(a, out));
    PetscCall(VecAXPBYPCZ(out, k, k * k, 1.0, b, c));
    PetscFunctionReturn(PETSC_SUCCESS);
  };
  ProjectionGuess pg;
  PetscCall(pg.Create(A, a, K));
  // No level: x is left as it is.
  PetscCall(VecSet(x, 7.0));
  PetscCall(level(0, y));
  PetscCall(MatMult(A, y, rhs));
  PetscCall(pg.Form(rhs, x));
  PetscReal xmin, xmax;
  PetscCall(VecMin(x, nullptr, &xmin));
  PetscCall(VecMax(x, nullptr, &xmax));
  RF_CHECK(xmin == 7.0 && xmax == 7.0);
  // Three levels on a quadratic: the fourth is in their span, the guess exact.
  for (int k = 0; k < 3; ++k) {
    PetscCall(level(k, y));
    PetscCall(pg.Add(y));
  }
  PetscCall(level(3, y));
  PetscCall(MatMult(A, y, rhs));
  PetscCall(VecShift(rhs, 0.5));  // a constant, outside A's range: it must not matter
  PetscCall(pg.Form(rhs, x));
  double ey, ny;
  PetscCall(VecWAXPY(e, -1.0, y, x));
  PetscCall(ANorm(A, e, w, &ey));
  PetscCall(ANorm(A, y, w, &ny));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "projection guess, levels on a quadratic: |x0 - x|_A / |x|_A = %.2e\n",
                        ey / ny));
  RF_CHECK(ey <= 1e-9 * ny);
  // The ring: K levels kept.
  for (int k = 3; k < 6; ++k) {
    PetscCall(level(k, y));
    PetscCall(pg.Add(y));
  }
  RF_CHECK(pg.Count() == K);
  // A solution off the span (levels 2 .. 5 kept): the error is A-orthogonal to
  // the levels and below the last level's and the quadratic extrapolation's.
  PetscCall(level(6, y));
  PetscCall(VecAXPY(y, 1.0, d));
  PetscCall(MatMult(A, y, rhs));
  PetscCall(pg.Form(rhs, x));
  PetscCall(VecWAXPY(e, -1.0, y, x));
  PetscCall(ANorm(A, e, w, &ey));
  PetscCall(ANorm(A, y, w, &ny));
  double worst = 0;
  Vec z;
  PetscCall(VecDuplicate(a, &z));
  PetscCall(MatMult(A, e, w));
  for (int k = 2; k < 6; ++k) {
    PetscScalar dot;
    double nz;
    PetscCall(level(k, z));
    PetscCall(VecDot(z, w, &dot));
    Vec w2;
    PetscCall(VecDuplicate(a, &w2));
    PetscCall(ANorm(A, z, w2, &nz));
    PetscCall(VecDestroy(&w2));
    worst = std::max(worst, std::fabs((double)dot) / (nz * ey));
  }
  double e_last, e_quad;
  PetscCall(level(5, z));
  PetscCall(VecAXPY(z, -1.0, y));
  PetscCall(ANorm(A, z, w, &e_last));
  PetscCall(level(5, z));  // 3 x5 - 3 x4 + x3 - y
  PetscCall(VecScale(z, 3.0));
  PetscCall(level(4, w));
  PetscCall(VecAXPY(z, -3.0, w));
  PetscCall(level(3, w));
  PetscCall(VecAXPY(z, 1.0, w));
  PetscCall(VecAXPY(z, -1.0, y));
  PetscCall(ANorm(A, z, w, &e_quad));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                        "projection guess off the span: |e|_A / |x|_A = %.3e (last level %.3e, quadratic "
                        "extrapolation %.3e); largest |x_k^T A e| / (|x_k|_A |e|_A) = %.2e\n",
                        ey / ny, e_last / ny, e_quad / ny, worst));
  RF_CHECK(worst <= 1e-8);
  // (the optimum can equal the extrapolation to the digits shown: e = x0 - y
  // loses 5 digits to cancellation, so 1e-9 relative)
  RF_CHECK(ey <= e_quad * (1 + 1e-9) && ey < e_last);
  // A checkpoint's round trip: the same guess, bitwise.
  StateBag bag;
  pg.SaveState("guess", &bag);
  ProjectionGuess back;
  PetscCall(back.Create(A, a, K));
  PetscCall(back.PrepareLoad(PETSC_COMM_WORLD, "guess", bag));
  const auto from = pg.CheckpointVecs("p"), to = back.CheckpointVecs("p");
  RF_CHECK(from.size() == (size_t)K && to.size() == (size_t)K);
  for (size_t k = 0; k < std::min(from.size(), to.size()); ++k) {
    RF_CHECK(from[k].first == to[k].first);
    PetscCall(VecCopy(from[k].second, to[k].second));
  }
  back.FinishLoad({}, "p");
  PetscCall(back.Form(rhs, z));
  PetscCall(VecAXPY(z, -1.0, x));
  PetscReal diff;
  PetscCall(VecNorm(z, NORM_INFINITY, &diff));
  RF_CHECK(diff == 0.0);
  // A checkpoint with a level missing: none kept, x left as it is.
  back.FinishLoad({"p_2"}, "p");
  RF_CHECK(back.Count() == 0);
  // Truncate: the levels a failed attempt added are forgotten; the guess is
  // that of the levels left (3 and 4 of 2 .. 5 after two more, then dropped).
  const PetscInt mark = pg.Added();
  PetscCall(pg.Add(d));
  PetscCall(pg.Add(a));
  pg.Truncate(mark);
  RF_CHECK(pg.Count() == K - 2 && pg.Added() == mark);
  ProjectionGuess two;
  PetscCall(two.Create(A, a, K));
  for (int k = 4; k < 6; ++k) {
    PetscCall(level(k, z));
    PetscCall(two.Add(z));
  }
  PetscCall(pg.Form(rhs, x));
  PetscCall(two.Form(rhs, z));
  PetscCall(VecAXPY(z, -1.0, x));
  PetscReal nx;
  PetscCall(VecNorm(z, NORM_INFINITY, &diff));
  PetscCall(VecNorm(x, NORM_INFINITY, &nx));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "after Truncate: |x0 - x0 of the two levels kept| / |x0| = %.2e\n",
                        diff / nx));
  RF_CHECK(diff <= 1e-10 * nx);
  for (Vec *v : {&a, &b, &c, &d, &x, &y, &rhs, &w, &e, &z}) PetscCall(VecDestroy(v));
  PetscCall(PetscRandomDestroy(&rnd));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestPoisson() {
  PetscFunctionBeginUser;
  PetscCall(TestProjectionGuess());
  for (double r : {1.0, 1.5}) {
    double e;
    PetscCall(FFTRoundTrip(r, &e));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "FFT solver, refine %g: |A^-1 (A x0 + c) - x0| / |x0| = %.2e\n", r, e));
    RF_CHECK(e < 1e-10);
  }
  for (double r : {1.0, 1.5}) {  // 1.5: 57 rows per rank on 2, a last single row
    double e;
    PetscCall(FFTCompactSupport(r, &e));
    RF_CHECK(e < 1e-12);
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
