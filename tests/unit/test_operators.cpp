// Discrete operators of the MAC scheme on the stretched grid: consistency at
// second order (observed order of the max-norm error against analytic
// derivatives under refinement), with the free-slip bottom and with the
// no-slip one (a field odd about y = 0, so that the ghost row u_{-1} = -u_0 is
// its exact mirror and a wrong ghost shows as an error growing like 1/dy at the
// wall row; the vorticity on the wall too), an exact discrete check of the
// no-slip wall row (a uniform u), and the discrete identities the projection
// relies on (the Poisson matrix is exactly -V D G; the divergence telescopes).
#include <cmath>

#include "fluid/operators.hpp"
#include "fluid/pressure_solver.hpp"
#include "testing.hpp"

using namespace rf;

namespace {

// Analytic fields u = A(x) B(y), v = C(x) D(y) on [0, lx] x [0, ly], periodic in x,
// with du/dy = 0 and v = 0 on both walls (as the free-slip conditions require)
// or, odd = true, u = 0 and v = 0 at y = 0 (no slip), both odd about y = 0,
// and du/dy = 0, v = 0 at y = ly.
struct Field {
  double k, l, re = 50.0;
  bool odd = false;
  double A(double x) const { return std::sin(k * x + 0.3); }
  double A1(double x) const { return k * std::cos(k * x + 0.3); }
  double A2(double x) const { return -k * k * std::sin(k * x + 0.3); }
  double C(double x) const { return std::cos(k * x); }
  double C1(double x) const { return -k * std::sin(k * x); }
  double C2(double x) const { return -k * k * std::cos(k * x); }
  double B(double y) const {
    return odd ? std::sin(0.5 * l * y) + 0.5 * std::sin(1.5 * l * y) : std::cos(l * y) + 0.5 * std::cos(2 * l * y);
  }
  double B1(double y) const {
    return odd ? 0.5 * l * std::cos(0.5 * l * y) + 0.75 * l * std::cos(1.5 * l * y)
               : -l * std::sin(l * y) - l * std::sin(2 * l * y);
  }
  double B2(double y) const {
    return odd ? -0.25 * l * l * std::sin(0.5 * l * y) - 1.125 * l * l * std::sin(1.5 * l * y)
               : -l * l * std::cos(l * y) - 2 * l * l * std::cos(2 * l * y);
  }
  double D(double y) const { return std::sin(l * y) + 0.3 * std::sin(2 * l * y); }
  double D1(double y) const { return l * std::cos(l * y) + 0.6 * l * std::cos(2 * l * y); }
  double D2(double y) const { return -l * l * std::sin(l * y) - 1.2 * l * l * std::sin(2 * l * y); }
  double u(double x, double y) const { return A(x) * B(y); }
  double v(double x, double y) const { return C(x) * D(y); }
  double div(double x, double y) const { return A1(x) * B(y) + C(x) * D1(y); }
  double omega(double x, double y) const { return C1(x) * D(y) - A(x) * B1(y); }  // dv/dx - du/dy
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

// Max-norm errors of D(u, v), of the momentum right-hand side and of the
// vorticity on the bottom y = 0 on one grid, with a free-slip or a no-slip bottom.
PetscErrorCode Errors(double refine, bool no_slip, double *ediv, double *eru, double *erv, double *ewall) {
  PetscFunctionBeginUser;
  GridSpec spec;  // the paper's domain and stretching, on a coarser base grid
  spec.nx = 60;
  spec.ny_uniform = 15;
  spec.refine = refine;
  spec.no_slip_bottom = no_slip;
  StaggeredGrid g;
  PetscCall(g.Create(PETSC_COMM_WORLD, spec));
  Field f;
  f.k = 2 * M_PI / g.lx;
  f.l = M_PI / g.ly;
  f.odd = no_slip;
  Vec u, v, ul, vl, d, ru, rv, w;
  PetscCall(DMCreateGlobalVector(g.da, &u));
  PetscCall(VecDuplicate(u, &v));
  PetscCall(VecDuplicate(u, &d));
  PetscCall(VecDuplicate(u, &ru));
  PetscCall(VecDuplicate(u, &rv));
  PetscCall(VecDuplicate(u, &w));
  PetscCall(DMCreateLocalVector(g.da, &ul));
  PetscCall(VecDuplicate(ul, &vl));
  PetscCall(SetVelocity(g, f, u, v));
  PetscCall(FillVelocityGhosts(g, u, v, ul, vl));
  PetscCall(Divergence(g, ul, vl, d));
  PetscCall(MomentumRHS(g, ul, vl, 1.0 / f.re, ru, rv));
  PetscCall(Vorticity(g, ul, vl, w));
  double e[4] = {0, 0, 0, 0};
  const PetscScalar **a, **b, **c, **o;
  PetscCall(DMDAVecGetArrayRead(g.da, d, &a));
  PetscCall(DMDAVecGetArrayRead(g.da, ru, &b));
  PetscCall(DMDAVecGetArrayRead(g.da, rv, &c));
  PetscCall(DMDAVecGetArrayRead(g.da, w, &o));
  for (PetscInt j = g.ys; j < g.ys + g.ym; ++j)
    for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) {
      e[0] = std::max(e[0], std::fabs(a[j][i] - f.div(g.xc[i], g.yc[j])));
      e[1] = std::max(e[1], std::fabs(b[j][i] - f.ru(g.xf[i], g.yc[j])));
      if (j > 0) e[2] = std::max(e[2], std::fabs(c[j][i] - f.rv(g.xc[i], g.yf[j])));
      if (j == 0) e[3] = std::max(e[3], std::fabs(o[j][i] - f.omega(g.xf[i], 0.0)));
    }
  PetscCall(DMDAVecRestoreArrayRead(g.da, d, &a));
  PetscCall(DMDAVecRestoreArrayRead(g.da, ru, &b));
  PetscCall(DMDAVecRestoreArrayRead(g.da, rv, &c));
  PetscCall(DMDAVecRestoreArrayRead(g.da, w, &o));
  double eg[4];
  PetscCallMPI(MPI_Allreduce(e, eg, 4, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD));
  *ediv = eg[0];
  *eru = eg[1];
  *erv = eg[2];
  *ewall = eg[3];
  Vec *vecs[] = {&u, &v, &ul, &vl, &d, &ru, &rv, &w};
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

// The no-slip wall row exactly: a uniform u = c, v = 0 has the ghost row -c,
// so R_u = -2 c / (Re dy^2) on the wall row and 0 above it (no advection of a
// uniform flow), and the vorticity on the wall is -2 c / dy (0 above).
PetscErrorCode NoSlipWallRow() {
  PetscFunctionBeginUser;
  GridSpec spec;
  spec.nx = 40;
  spec.ny_uniform = 12;
  spec.no_slip_bottom = true;
  StaggeredGrid g;
  PetscCall(g.Create(PETSC_COMM_WORLD, spec));
  const double c = 0.7, re = 50.0;
  Vec u, v, ul, vl, ru, rv, w;
  PetscCall(DMCreateGlobalVector(g.da, &u));
  PetscCall(VecDuplicate(u, &v));
  PetscCall(VecDuplicate(u, &ru));
  PetscCall(VecDuplicate(u, &rv));
  PetscCall(VecDuplicate(u, &w));
  PetscCall(DMCreateLocalVector(g.da, &ul));
  PetscCall(VecDuplicate(ul, &vl));
  PetscCall(VecSet(u, c));
  PetscCall(VecSet(v, 0));
  PetscCall(FillVelocityGhosts(g, u, v, ul, vl));
  PetscCall(MomentumRHS(g, ul, vl, 1.0 / re, ru, rv));
  PetscCall(Vorticity(g, ul, vl, w));
  double e[3] = {0, 0, 0};  // R_u, R_v, omega against the exact values
  const PetscScalar **a, **b, **o, **ug;
  PetscCall(DMDAVecGetArrayRead(g.da, ru, &a));
  PetscCall(DMDAVecGetArrayRead(g.da, rv, &b));
  PetscCall(DMDAVecGetArrayRead(g.da, w, &o));
  PetscCall(DMDAVecGetArrayRead(g.da, ul, &ug));
  for (PetscInt j = g.ys; j < g.ys + g.ym; ++j)
    for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) {
      const double ru_exact = j == 0 ? -2 * c / (re * g.dy * g.dy) : 0.0, w_exact = j == 0 ? -2 * c / g.dy : 0.0;
      e[0] = std::max(e[0], std::fabs(a[j][i] - ru_exact) / (2 * c / (re * g.dy * g.dy)));
      e[1] = std::max(e[1], std::fabs(b[j][i]));
      e[2] = std::max(e[2], std::fabs(o[j][i] - w_exact) / (2 * c / g.dy));
      if (j == 0) e[0] = std::max(e[0], std::fabs(ug[-1][i] + c) / c);  // the ghost row itself
    }
  PetscCall(DMDAVecRestoreArrayRead(g.da, ru, &a));
  PetscCall(DMDAVecRestoreArrayRead(g.da, rv, &b));
  PetscCall(DMDAVecRestoreArrayRead(g.da, w, &o));
  PetscCall(DMDAVecRestoreArrayRead(g.da, ul, &ug));
  double eg[3];
  PetscCallMPI(MPI_Allreduce(e, eg, 3, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                        "no-slip wall row, uniform u: relative errors R_u %.2e, |R_v| %.2e, omega %.2e\n", eg[0], eg[1],
                        eg[2]));
  RF_CHECK(eg[0] <= 1e-12);
  RF_CHECK(eg[1] <= 1e-12);
  RF_CHECK(eg[2] <= 1e-12);
  Vec *vecs[] = {&u, &v, &ul, &vl, &ru, &rv, &w};
  for (Vec *x : vecs) PetscCall(VecDestroy(x));
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace

static PetscErrorCode TestOperators() {
  PetscFunctionBeginUser;
  for (bool no_slip : {false, true}) {
    const char *bottom = no_slip ? "no-slip bottom" : "free-slip bottom";
    std::vector<double> ed, eu, ev, ew;
    for (double r : {1.0, 2.0, 4.0, 8.0}) {
      double a, b, c, d;
      PetscCall(Errors(r, no_slip, &a, &b, &c, &d));
      ed.push_back(a);
      eu.push_back(b);
      ev.push_back(c);
      ew.push_back(d);
      PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                            "%s, refine %g: |D u - div|_max %.3e  |R_u - exact| %.3e  |R_v - exact| %.3e"
                            "  |omega - exact| on y = 0 %.3e\n",
                            bottom, r, a, b, c, d));
    }
    const auto pd = rftest::Orders(ed, 2), pu = rftest::Orders(eu, 2), pv = rftest::Orders(ev, 2);
    const auto pw = rftest::Orders(ew, 2);
    for (size_t k = 0; k < pd.size(); ++k)
      PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                            "%s, observed orders: divergence %.3f  momentum u %.3f  momentum v %.3f  wall vorticity %s\n",
                            bottom, pd[k], pu[k], pv[k], no_slip ? Format("%.3f", pw[k]).c_str() : "(0 exactly)"));
    // Second order on the stretched grid, judged on the two finest pairs.
    for (size_t k = 1; k < pd.size(); ++k) {
      RF_CHECK_GE(pd[k], 1.8);
      RF_CHECK_GE(pu[k], 1.8);
      RF_CHECK_GE(pv[k], 1.8);
      if (no_slip) RF_CHECK_GE(pw[k], 1.8);
    }
    if (!no_slip)  // a free-slip wall carries no vorticity: the ghost row mirrors u
      for (double x : ew) RF_CHECK(x == 0.0);
  }
  PetscCall(NoSlipWallRow());
  PetscCall(Identities());
  PetscFunctionReturn(PETSC_SUCCESS);
}

RF_TEST_MAIN(TestOperators)
