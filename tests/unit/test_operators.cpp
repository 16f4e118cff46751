// Discrete operators of the MAC scheme on the stretched grid: consistency at
// second order (observed order of the max-norm error against analytic
// derivatives under refinement), and the discrete identities the projection
// relies on (the Poisson matrix is exactly -V D G; the divergence telescopes).
#include <cmath>

#include "fluid/operators.hpp"
#include "fluid/pressure_solver.hpp"
#include "testing.hpp"

using namespace rf;

namespace {

// Analytic fields u = A(x) B(y), v = C(x) D(y) on [0, lx] x [0, ly], periodic in x,
// with du/dy = 0 and v = 0 on both walls (as the free-slip conditions require).
struct Field {
  double k, l, re = 50.0;
  double A(double x) const { return std::sin(k * x + 0.3); }
  double A1(double x) const { return k * std::cos(k * x + 0.3); }
  double A2(double x) const { return -k * k * std::sin(k * x + 0.3); }
  double C(double x) const { return std::cos(k * x); }
  double C1(double x) const { return -k * std::sin(k * x); }
  double C2(double x) const { return -k * k * std::cos(k * x); }
  double B(double y) const { return std::cos(l * y) + 0.5 * std::cos(2 * l * y); }
  double B1(double y) const { return -l * std::sin(l * y) - l * std::sin(2 * l * y); }
  double B2(double y) const { return -l * l * std::cos(l * y) - 2 * l * l * std::cos(2 * l * y); }
  double D(double y) const { return std::sin(l * y) + 0.3 * std::sin(2 * l * y); }
  double D1(double y) const { return l * std::cos(l * y) + 0.6 * l * std::cos(2 * l * y); }
  double D2(double y) const { return -l * l * std::sin(l * y) - 1.2 * l * l * std::sin(2 * l * y); }
  double u(double x, double y) const { return A(x) * B(y); }
  double v(double x, double y) const { return C(x) * D(y); }
  double div(double x, double y) const { return A1(x) * B(y) + C(x) * D1(y); }
  // -d(uu)/dx - d(uv)/dy + lap(u)/Re
  double ru(double x, double y) const {
    return -(2 * A(x) * A1(x) * B(y) * B(y)) - A(x) * C(x) * (B1(y) * D(y) + B(y) * D1(y)) +
           (A2(x) * B(y) + A(x) * B2(y)) / re;
  }
  // -d(uv)/dx - d(vv)/dy + lap(v)/Re
  double rv(double x, double y) const {
    return -(A1(x) * C(x) + A(x) * C1(x)) * B(y) * D(y) - 2 * C(x) * C(x) * D(y) * D1(y) +
           (C2(x) * D(y) + C(x) * D2(y)) / re;
  }
};

PetscErrorCode SetVelocity(const StaggeredGrid &g, const Field &f, Vec u, Vec v) {
  PetscFunctionBeginUser;
  PetscScalar **a, **b;
  PetscCall(DMDAVecGetArray(g.da, u, &a));
  PetscCall(DMDAVecGetArray(g.da, v, &b));
  for (PetscInt j = g.ys; j < g.ys + g.ym; ++j)
    for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) {
      a[j][i] = f.u(g.xf[i], g.yc[j]);
      b[j][i] = (j == 0) ? 0.0 : f.v(g.xc[i], g.yf[j]);
    }
  PetscCall(DMDAVecRestoreArray(g.da, u, &a));
  PetscCall(DMDAVecRestoreArray(g.da, v, &b));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Max-norm errors of D(u, v) and of the momentum right-hand side on one grid.
PetscErrorCode Errors(double refine, double *ediv, double *eru, double *erv) {
  PetscFunctionBeginUser;
  GridSpec spec;  // the paper's domain and stretching, on a coarser base grid
  spec.nx = 60;
  spec.ny_uniform = 15;
  spec.refine = refine;
  StaggeredGrid g;
  PetscCall(g.Create(PETSC_COMM_WORLD, spec));
  Field f;
  f.k = 2 * M_PI / g.lx;
  f.l = M_PI / g.ly;
  Vec u, v, ul, vl, d, ru, rv;
  PetscCall(DMCreateGlobalVector(g.da, &u));
  PetscCall(VecDuplicate(u, &v));
  PetscCall(VecDuplicate(u, &d));
  PetscCall(VecDuplicate(u, &ru));
  PetscCall(VecDuplicate(u, &rv));
  PetscCall(DMCreateLocalVector(g.da, &ul));
  PetscCall(VecDuplicate(ul, &vl));
  PetscCall(SetVelocity(g, f, u, v));
  PetscCall(FillVelocityGhosts(g, u, v, ul, vl));
  PetscCall(Divergence(g, ul, vl, d));
  PetscCall(MomentumRHS(g, ul, vl, 1.0 / f.re, ru, rv));
  double e[3] = {0, 0, 0};
  const PetscScalar **a, **b, **c;
  PetscCall(DMDAVecGetArrayRead(g.da, d, &a));
  PetscCall(DMDAVecGetArrayRead(g.da, ru, &b));
  PetscCall(DMDAVecGetArrayRead(g.da, rv, &c));
  for (PetscInt j = g.ys; j < g.ys + g.ym; ++j)
    for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) {
      e[0] = std::max(e[0], std::fabs(a[j][i] - f.div(g.xc[i], g.yc[j])));
      e[1] = std::max(e[1], std::fabs(b[j][i] - f.ru(g.xf[i], g.yc[j])));
      if (j > 0) e[2] = std::max(e[2], std::fabs(c[j][i] - f.rv(g.xc[i], g.yf[j])));
    }
  PetscCall(DMDAVecRestoreArrayRead(g.da, d, &a));
  PetscCall(DMDAVecRestoreArrayRead(g.da, ru, &b));
  PetscCall(DMDAVecRestoreArrayRead(g.da, rv, &c));
  double eg[3];
  PetscCallMPI(MPI_Allreduce(e, eg, 3, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD));
  *ediv = eg[0];
  *eru = eg[1];
  *erv = eg[2];
  Vec *vecs[] = {&u, &v, &ul, &vl, &d, &ru, &rv};
  for (Vec *x : vecs) PetscCall(VecDestroy(x));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// A p == -V D G p for an arbitrary p, and sum_cells V D(u) == 0 for an arbitrary u.
PetscErrorCode Identities() {
  PetscFunctionBeginUser;
  GridSpec spec;
  spec.nx = 40;
  spec.ny_uniform = 12;
  StaggeredGrid g;
  PetscCall(g.Create(PETSC_COMM_WORLD, spec));
  Mat A;
  PetscCall(DMSetMatrixPreallocateOnly(g.da, PETSC_TRUE));
  PetscCall(DMCreateMatrix(g.da, &A));
  PetscCall(AssemblePoissonMatrix(g, A));
  Vec p, pl, Ap, u, v, ul, vl, d;
  PetscCall(DMCreateGlobalVector(g.da, &p));
  PetscCall(VecDuplicate(p, &Ap));
  PetscCall(VecDuplicate(p, &u));
  PetscCall(VecDuplicate(p, &v));
  PetscCall(VecDuplicate(p, &d));
  PetscCall(DMCreateLocalVector(g.da, &pl));
  PetscCall(VecDuplicate(pl, &ul));
  PetscCall(VecDuplicate(pl, &vl));
  PetscRandom rnd;
  PetscCall(PetscRandomCreate(PETSC_COMM_WORLD, &rnd));
  PetscCall(PetscRandomSetSeed(rnd, 12345));
  PetscCall(PetscRandomSeed(rnd));
  PetscCall(VecSetRandom(p, rnd));
  PetscCall(MatMult(A, p, Ap));
  // -G p as a velocity (u = v = 0, then subtract the gradient), then -V D(-G p) ... = V D G p
  PetscCall(VecSet(u, 0));
  PetscCall(VecSet(v, 0));
  PetscCall(DMGlobalToLocalBegin(g.da, p, INSERT_VALUES, pl));
  PetscCall(DMGlobalToLocalEnd(g.da, p, INSERT_VALUES, pl));
  PetscCall(SubtractGradient(g, pl, 1.0, u, v));  // (u, v) = -G p
  PetscCall(FillVelocityGhosts(g, u, v, ul, vl));
  PetscCall(Divergence(g, ul, vl, d));  // d = -D G p
  {
    PetscScalar **a;
    PetscCall(DMDAVecGetArray(g.da, d, &a));
    for (PetscInt j = g.ys; j < g.ys + g.ym; ++j)
      for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) a[j][i] *= g.dx * g.hy[j];
    PetscCall(DMDAVecRestoreArray(g.da, d, &a));
  }
  PetscReal nAp, ndiff;
  PetscCall(VecNorm(Ap, NORM_INFINITY, &nAp));
  PetscCall(VecAXPY(d, -1.0, Ap));
  PetscCall(VecNorm(d, NORM_INFINITY, &ndiff));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "|A p - (-V D G p)| = %.3e (|A p| = %.3e)\n", (double)ndiff, (double)nAp));
  RF_CHECK(ndiff <= 1e-12 * nAp);
  // Telescoping divergence: its area-weighted sum vanishes for any velocity.
  PetscCall(VecSetRandom(u, rnd));
  PetscCall(VecSetRandom(v, rnd));
  PetscCall(FillVelocityGhosts(g, u, v, ul, vl));
  PetscCall(Divergence(g, ul, vl, d));
  double s = 0, sabs = 0;
  {
    const PetscScalar **a;
    PetscCall(DMDAVecGetArrayRead(g.da, d, &a));
    for (PetscInt j = g.ys; j < g.ys + g.ym; ++j)
      for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) {
        s += a[j][i] * g.dx * g.hy[j];
        sabs += std::fabs(a[j][i]) * g.dx * g.hy[j];
      }
    PetscCall(DMDAVecRestoreArrayRead(g.da, d, &a));
  }
  double gs[2], ls[2] = {s, sabs};
  PetscCallMPI(MPI_Allreduce(ls, gs, 2, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "sum V D(u) = %.3e (sum |V D(u)| = %.3e)\n", gs[0], gs[1]));
  RF_CHECK(std::fabs(gs[0]) <= 1e-12 * gs[1]);
  PetscCall(PetscRandomDestroy(&rnd));
  Vec *vecs[] = {&p, &pl, &Ap, &u, &v, &ul, &vl, &d};
  for (Vec *x : vecs) PetscCall(VecDestroy(x));
  PetscCall(MatDestroy(&A));
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace

static PetscErrorCode TestOperators() {
  PetscFunctionBeginUser;
  std::vector<double> ed, eu, ev;
  for (double r : {1.0, 2.0, 4.0, 8.0}) {
    double a, b, c;
    PetscCall(Errors(r, &a, &b, &c));
    ed.push_back(a);
    eu.push_back(b);
    ev.push_back(c);
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "refine %g: |D u - div|_max %.3e  |R_u - exact| %.3e  |R_v - exact| %.3e\n",
                          r, a, b, c));
  }
  const auto pd = rftest::Orders(ed, 2), pu = rftest::Orders(eu, 2), pv = rftest::Orders(ev, 2);
  for (size_t k = 0; k < pd.size(); ++k)
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "observed orders: divergence %.3f  momentum u %.3f  momentum v %.3f\n",
                          pd[k], pu[k], pv[k]));
  // Second order on the stretched grid, judged on the two finest pairs.
  for (size_t k = 1; k < pd.size(); ++k) {
    RF_CHECK_GE(pd[k], 1.8);
    RF_CHECK_GE(pu[k], 1.8);
    RF_CHECK_GE(pv[k], 1.8);
  }
  PetscCall(Identities());
  PetscFunctionReturn(PETSC_SUCCESS);
}

RF_TEST_MAIN(TestOperators)
