#include "fluid/operators.hpp"

#include <cmath>

namespace rf {

PetscErrorCode FillVelocityGhosts(const StaggeredGrid &g, Vec u, Vec v, Vec ul, Vec vl) {
  PetscFunctionBeginUser;
  // One scatter at a time: the DMDA's star forest cannot run two at once.
  PetscCall(DMGlobalToLocalBegin(g.da, u, INSERT_VALUES, ul));
  PetscCall(DMGlobalToLocalEnd(g.da, u, INSERT_VALUES, ul));
  PetscCall(DMGlobalToLocalBegin(g.da, v, INSERT_VALUES, vl));
  PetscCall(DMGlobalToLocalEnd(g.da, v, INSERT_VALUES, vl));
  PetscInt gxs, gxm;
  PetscCall(DMDAGetGhostCorners(g.da, &gxs, nullptr, nullptr, &gxm, nullptr, nullptr));
  PetscScalar **a, **b;
  PetscCall(DMDAVecGetArray(g.da, ul, &a));
  PetscCall(DMDAVecGetArray(g.da, vl, &b));
  if (g.ys == 0) {
    // The mirror row j = -1 lies hyc[0] = 2 yc[0] below the first centre: u
    // even about the wall (free slip, du/dy = 0) or odd (no slip, u = 0 at
    // y = 0 with the wall at rest).
    const PetscReal su = g.no_slip_bottom ? -1.0 : 1.0;
    for (PetscInt i = gxs; i < gxs + gxm; ++i) {
      a[-1][i] = su * a[0][i];
      b[-1][i] = -b[1][i];   // v odd about the wall
      b[0][i] = 0.0;         // v = 0 on the wall
    }
  }
  if (g.ys + g.ym == g.ny) {
    for (PetscInt i = gxs; i < gxs + gxm; ++i) {
      a[g.ny][i] = a[g.ny - 1][i];
      b[g.ny][i] = 0.0;  // the top face
    }
  }
  PetscCall(DMDAVecRestoreArray(g.da, ul, &a));
  PetscCall(DMDAVecRestoreArray(g.da, vl, &b));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode MomentumRHS(const StaggeredGrid &g, Vec ul, Vec vl, PetscReal inv_re, Vec ru, Vec rv) {
  PetscFunctionBeginUser;
  const PetscScalar **u, **v;
  PetscScalar **fu, **fv;
  PetscCall(DMDAVecGetArrayRead(g.da, ul, &u));
  PetscCall(DMDAVecGetArrayRead(g.da, vl, &v));
  PetscCall(DMDAVecGetArray(g.da, ru, &fu));
  PetscCall(DMDAVecGetArray(g.da, rv, &fv));
  const PetscReal idx = 1.0 / g.dx, idx2 = idx * idx;
  const PetscInt ny = g.ny;
  const PetscReal *hy = g.hy.data(), *hyc = g.hyc.data();
  const bool no_slip = g.no_slip_bottom;
  for (PetscInt j = g.ys; j < g.ys + g.ym; ++j) {
    // Interpolation weights of u from the centres yc_{j-1}, yc_j to the face yf_j,
    // and from yc_j, yc_{j+1} to yf_{j+1}; the row's reciprocal spacings and
    // the walls' cases set per row, so that the inner loops only multiply
    // (on the paper's grid about 0.28 -> 0.15 ms per call, by perf).
    const bool north = j < ny - 1, south = j > 0;
    const PetscReal ws = south ? 0.5 * hy[j - 1] / hyc[j] : 0.0;
    const PetscReal wn = north ? 0.5 * hy[j] / hyc[j + 1] : 0.0;
    const PetscReal ihy = 1.0 / hy[j], ihycn = north ? 1.0 / hyc[j + 1] : 0.0;
    // The wall y = 0 (j = 0): no flux of momentum through it (v = 0), the
    // viscous flux from the ghost row (u_{-1} = -u_0) under no slip; under
    // free slip both vanish.
    const PetscReal ihycs = (south || no_slip) ? 1.0 / hyc[j] : 0.0;
    const PetscScalar *uj = u[j], *un_ = north ? u[j + 1] : u[j], *us_ = (south || no_slip) ? u[j - 1] : u[j];
    const PetscScalar *vn_ = v[j + 1], *vj = v[j];
    const PetscReal an = north ? 1.0 : 0.0, as = south ? 1.0 : 0.0;
    PetscScalar *fuj = fu[j];
    // ---- u-momentum at (xf_i, yc_j)
    for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) {
      const PetscReal ue = 0.5 * (uj[i] + uj[i + 1]);
      const PetscReal uw = 0.5 * (uj[i - 1] + uj[i]);
      const PetscReal un = uj[i] + wn * (un_[i] - uj[i]);
      const PetscReal fn = an * un * 0.5 * (vn_[i - 1] + vn_[i]);
      const PetscReal dn = (un_[i] - uj[i]) * ihycn;
      const PetscReal us = us_[i] + ws * (uj[i] - us_[i]);
      const PetscReal fs = as * us * 0.5 * (vj[i - 1] + vj[i]);
      const PetscReal ds = (uj[i] - us_[i]) * ihycs;
      const PetscReal adv = (ue * ue - uw * uw) * idx + (fn - fs) * ihy;
      const PetscReal lap = (uj[i + 1] - 2 * uj[i] + uj[i - 1]) * idx2 + (dn - ds) * ihy;
      fuj[i] = -adv + inv_re * lap;
    }
    // ---- v-momentum at (xc_i, yf_j), j >= 1 (v = 0 on the wall)
    PetscScalar *fvj = fv[j];
    if (j == 0) {
      for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) fvj[i] = 0.0;
      continue;
    }
    const PetscReal w = 0.5 * hy[j - 1] / hyc[j];  // yc_{j-1} -> yf_j
    const PetscReal ihyc = 1.0 / hyc[j], ihys = 1.0 / hy[j - 1];
    const PetscScalar *ujm = u[j - 1], *vjm = v[j - 1];
    for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) {
      const PetscReal uE = ujm[i + 1] + w * (uj[i + 1] - ujm[i + 1]);
      const PetscReal uW = ujm[i] + w * (uj[i] - ujm[i]);
      const PetscReal fe = uE * 0.5 * (vj[i] + vj[i + 1]);
      const PetscReal fw = uW * 0.5 * (vj[i - 1] + vj[i]);
      const PetscReal vn = 0.5 * (vj[i] + vn_[i]);
      const PetscReal vs = 0.5 * (vjm[i] + vj[i]);
      const PetscReal adv = (fe - fw) * idx + (vn * vn - vs * vs) * ihyc;
      const PetscReal lap = (vj[i + 1] - 2 * vj[i] + vj[i - 1]) * idx2 +
                            ((vn_[i] - vj[i]) * ihy - (vj[i] - vjm[i]) * ihys) * ihyc;
      fvj[i] = -adv + inv_re * lap;
    }
  }
  PetscCall(DMDAVecRestoreArrayRead(g.da, ul, &u));
  PetscCall(DMDAVecRestoreArrayRead(g.da, vl, &v));
  PetscCall(DMDAVecRestoreArray(g.da, ru, &fu));
  PetscCall(DMDAVecRestoreArray(g.da, rv, &fv));
  PetscFunctionReturn(PETSC_SUCCESS);
}

namespace {
// D(u, v) with row j times scale(j) (Divergence, ProjectionSource).
template <class RowScale>
PetscErrorCode ScaledDivergence(const StaggeredGrid &g, Vec ul, Vec vl, Vec div, RowScale scale) {
  PetscFunctionBeginUser;
  const PetscScalar **u, **v;
  PetscScalar **d;
  PetscCall(DMDAVecGetArrayRead(g.da, ul, &u));
  PetscCall(DMDAVecGetArrayRead(g.da, vl, &v));
  PetscCall(DMDAVecGetArray(g.da, div, &d));
  const PetscReal idx = 1.0 / g.dx;
  const PetscInt i0 = g.xs, i1 = g.xs + g.xm;
  for (PetscInt j = g.ys; j < g.ys + g.ym; ++j) {
    const PetscReal ihy = 1.0 / g.hy[j];
    DivergenceRow(u[j], u[j][i1], v[j], v[j + 1], idx, ihy, scale(j), i0, i1, d[j]);
  }
  PetscCall(DMDAVecRestoreArrayRead(g.da, ul, &u));
  PetscCall(DMDAVecRestoreArrayRead(g.da, vl, &v));
  PetscCall(DMDAVecRestoreArray(g.da, div, &d));
  PetscFunctionReturn(PETSC_SUCCESS);
}
}  // namespace

PetscErrorCode Divergence(const StaggeredGrid &g, Vec ul, Vec vl, Vec div) {
  return ScaledDivergence(g, ul, vl, div, [](PetscInt) { return 1.0; });  // times 1: exact
}

PetscErrorCode ProjectionSource(const StaggeredGrid &g, Vec ul, Vec vl, PetscReal dt, Vec rhs) {
  return ScaledDivergence(g, ul, vl, rhs, [&](PetscInt j) { return ProjectionRowScale(g, j, dt); });
}

PetscErrorCode SubtractGradient(const StaggeredGrid &g, Vec pl, PetscReal scale, Vec uvec, Vec vvec) {
  PetscFunctionBeginUser;
  const PetscScalar **p;
  PetscScalar **u, **v;
  PetscCall(DMDAVecGetArrayRead(g.da, pl, &p));
  PetscCall(DMDAVecGetArray(g.da, uvec, &u));
  PetscCall(DMDAVecGetArray(g.da, vvec, &v));
  const PetscReal sx = scale / g.dx;
  const PetscInt i0 = g.xs, i1 = g.xs + g.xm;
  for (PetscInt j = g.ys; j < g.ys + g.ym; ++j) {
    // Rows as restrict pointers and the two components in loops of their own:
    // they vectorise (the arithmetic unchanged).
    const PetscScalar *__restrict pr = p[j];
    PetscScalar *__restrict ur = u[j];
    for (PetscInt i = i0; i < i1; ++i) ur[i] -= sx * (pr[i] - pr[i - 1]);
    if (j == 0) continue;  // v on the wall is prescribed
    const PetscReal sy = scale / g.hyc[j];
    const PetscScalar *__restrict ps = p[j - 1];
    PetscScalar *__restrict vr = v[j];
    for (PetscInt i = i0; i < i1; ++i) vr[i] -= sy * (pr[i] - ps[i]);
  }
  PetscCall(DMDAVecRestoreArrayRead(g.da, pl, &p));
  PetscCall(DMDAVecRestoreArray(g.da, uvec, &u));
  PetscCall(DMDAVecRestoreArray(g.da, vvec, &v));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Vorticity(const StaggeredGrid &g, Vec ul, Vec vl, Vec omega) {
  PetscFunctionBeginUser;
  const PetscScalar **u, **v;
  PetscScalar **w;
  PetscCall(DMDAVecGetArrayRead(g.da, ul, &u));
  PetscCall(DMDAVecGetArrayRead(g.da, vl, &v));
  PetscCall(DMDAVecGetArray(g.da, omega, &w));
  // On the wall row j = 0, v = 0 and du/dy is taken from the ghost row: zero
  // under free slip, -2 u_0 / dy under no slip.
  for (PetscInt j = g.ys; j < g.ys + g.ym; ++j)
    for (PetscInt i = g.xs; i < g.xs + g.xm; ++i)
      w[j][i] = (j == 0 && !g.no_slip_bottom) ? 0.0
                                             : (v[j][i] - v[j][i - 1]) / g.dx - (u[j][i] - u[j - 1][i]) / g.hyc[j];
  PetscCall(DMDAVecRestoreArrayRead(g.da, ul, &u));
  PetscCall(DMDAVecRestoreArrayRead(g.da, vl, &v));
  PetscCall(DMDAVecRestoreArray(g.da, omega, &w));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CellCentredVelocity(const StaggeredGrid &g, Vec ul, Vec vl, Vec uc, Vec vc) {
  PetscFunctionBeginUser;
  const PetscScalar **u, **v;
  PetscScalar **a, **b;
  PetscCall(DMDAVecGetArrayRead(g.da, ul, &u));
  PetscCall(DMDAVecGetArrayRead(g.da, vl, &v));
  PetscCall(DMDAVecGetArray(g.da, uc, &a));
  PetscCall(DMDAVecGetArray(g.da, vc, &b));
  for (PetscInt j = g.ys; j < g.ys + g.ym; ++j)
    for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) {
      a[j][i] = 0.5 * (u[j][i] + u[j][i + 1]);
      b[j][i] = 0.5 * (v[j][i] + v[j + 1][i]);
    }
  PetscCall(DMDAVecRestoreArrayRead(g.da, ul, &u));
  PetscCall(DMDAVecRestoreArrayRead(g.da, vl, &v));
  PetscCall(DMDAVecRestoreArray(g.da, uc, &a));
  PetscCall(DMDAVecRestoreArray(g.da, vc, &b));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ComputeFlowNorms(const StaggeredGrid &g, Vec uvec, Vec vvec, FlowNorms *n) {
  PetscFunctionBeginUser;
  const PetscScalar **u, **v;
  PetscCall(DMDAVecGetArrayRead(g.da, uvec, &u));
  PetscCall(DMDAVecGetArrayRead(g.da, vvec, &v));
  PetscReal loc[4] = {0, 0, 0, 0};  // energy, then maxima
  PetscReal ke = 0, sums[3] = {0, 0, 0};
  for (PetscInt j = g.ys; j < g.ys + g.ym; ++j) {
    const PetscReal au = g.dx * g.hy[j], av = g.dx * g.hyc[j], idx = 1.0 / g.dx, ihy = 1.0 / g.hy[j];
    for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) {
      const PetscReal uu = PetscRealPart(u[j][i]), vv = PetscRealPart(v[j][i]);
      ke += 0.5 * uu * uu * au;
      sums[1] += uu * au;
      sums[2] += au;
      if (j > 0) ke += 0.5 * vv * vv * av;
      loc[1] = PetscMax(loc[1], PetscAbsReal(uu));
      loc[2] = PetscMax(loc[2], PetscAbsReal(vv));
      loc[3] = PetscMax(loc[3], PetscAbsReal(uu) * idx + PetscAbsReal(vv) * ihy);
    }
  }
  sums[0] = ke;
  PetscCall(DMDAVecRestoreArrayRead(g.da, uvec, &u));
  PetscCall(DMDAVecRestoreArrayRead(g.da, vvec, &v));
  PetscReal sum[3];
  PetscCallMPI(MPI_Allreduce(sums, sum, 3, MPIU_REAL, MPIU_SUM, g.comm));
  PetscReal mx[3];
  PetscCallMPI(MPI_Allreduce(&loc[1], mx, 3, MPIU_REAL, MPIU_MAX, g.comm));
  n->kinetic_energy = sum[0];
  n->momentum_x = sum[1];
  n->area = sum[2];
  n->max_u = mx[0];
  n->max_v = mx[1];
  n->cfl_rate = mx[2];
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
