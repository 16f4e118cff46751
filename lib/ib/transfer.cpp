#include "ib/transfer.hpp"

#include <cmath>

#include "core/log_events.hpp"

namespace rf {

PetscErrorCode IBTransfer::Create(const StaggeredGrid &g, const DeltaKernel &kernel) {
  PetscFunctionBeginUser;
  g_ = &g;
  kernel_ = kernel;
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Grid nodes at (i + offset) h; the weights of the nodes within the support of X.
void IBTransfer::Stencil(double X, double h, double offset, Stencil1D *s) const {
  const double hw = kernel_.HalfWidth();
  const double xi = X / h - offset;  // X in index units of this node family
  PetscInt i = (PetscInt)std::floor(xi - hw) + 1;
  s->start = i;
  s->n = 0;
  for (; (double)i < xi + hw && s->n < 6; ++i) s->w[s->n++] = kernel_((double)i - xi);
}

PetscErrorCode IBTransfer::SetPoints(const std::vector<double> &xy, const std::vector<PointGroup> &groups) {
  PetscFunctionBeginUser;
  const StaggeredGrid &g = *g_;
  const PetscInt n = (PetscInt)(xy.size() / 2);
  pts_.resize(n);
  const double hw = kernel_.HalfWidth();
  for (PetscInt k = 0; k < n; ++k) {
    const double X = xy[2 * k], Y = xy[2 * k + 1];
    if (!(Y - hw * g.dy >= 0.0 && Y + hw * g.dy <= g.y_uniform) || !std::isfinite(X)) {
      std::string who = "a Lagrangian point";
      for (const PointGroup &gr : groups)
        if (k >= gr.offset && k < gr.offset + gr.count)
          who = Format("point %d of '%s'", (int)(k - gr.offset), gr.name.c_str());
      SETERRQ(g.comm, kErrRuntime,
              "%s at (%g, %g): the support of the %s kernel, y in [%g, %g], leaves the uniform band [0, %g] of "
              "the grid (raise -grid_y_uniform, or the body left the region it was set up in)",
              who.c_str(), X, Y, kernel_.Name(), Y - hw * g.dy, Y + hw * g.dy, (double)g.y_uniform);
    }
    PointWeights &p = pts_[k];
    Stencil(X, g.dx, 0.0, &p.ux);  // u: x-faces ...
    Stencil(Y, g.dy, 0.5, &p.uy);  //    ... at y-centres
    Stencil(X, g.dx, 0.5, &p.vx);  // v: x-centres ...
    Stencil(Y, g.dy, 0.0, &p.vy);  //    ... at y-faces
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode IBTransfer::RowSums(PetscInt offset, PetscInt count, const double *ds, Vec fx, Vec fy,
                                   std::vector<double> *r) const {
  PetscFunctionBeginUser;
  const std::vector<double> ones(2 * count, 1.0);
  PetscCall(VecSet(fx, 0.0));
  PetscCall(VecSet(fy, 0.0));
  PetscCall(Spread(offset, count, ones.data(), ds, fx, fy));
  PetscCall(InterpolateRange(fx, fy, offset, count, r));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode IBTransfer::Interpolate(Vec u, Vec v, std::vector<double> *U) const {
  PetscFunctionBeginUser;
  PetscCall(InterpolateRange(u, v, 0, Points(), U));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode IBTransfer::InterpolateRange(Vec u, Vec v, PetscInt offset, PetscInt count,
                                            std::vector<double> *U) const {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().interpolate, 0, 0, 0, 0));
  const StaggeredGrid &g = *g_;
  std::vector<double> part(2 * count, 0.0);
  const PetscScalar **a, **b;
  PetscCall(DMDAVecGetArrayRead(g.da, u, &a));
  PetscCall(DMDAVecGetArrayRead(g.da, v, &b));
  const PetscInt xe = g.xs + g.xm, ye = g.ys + g.ym, nx = g.nx;
  for (PetscInt k = 0; k < count; ++k) {
    const PointWeights &p = pts_[offset + k];
    double su = 0, sv = 0;
    for (int jj = 0; jj < p.uy.n; ++jj) {
      const PetscInt j = p.uy.start + jj;
      if (j < g.ys || j >= ye) continue;
      for (int ii = 0; ii < p.ux.n; ++ii) {
        const PetscInt i = ((p.ux.start + ii) % nx + nx) % nx;
        if (i >= g.xs && i < xe) su += p.ux.w[ii] * p.uy.w[jj] * PetscRealPart(a[j][i]);
      }
    }
    for (int jj = 0; jj < p.vy.n; ++jj) {
      const PetscInt j = p.vy.start + jj;
      if (j < g.ys || j >= ye) continue;
      for (int ii = 0; ii < p.vx.n; ++ii) {
        const PetscInt i = ((p.vx.start + ii) % nx + nx) % nx;
        if (i >= g.xs && i < xe) sv += p.vx.w[ii] * p.vy.w[jj] * PetscRealPart(b[j][i]);
      }
    }
    part[2 * k] = su;
    part[2 * k + 1] = sv;
  }
  PetscCall(DMDAVecRestoreArrayRead(g.da, u, &a));
  PetscCall(DMDAVecRestoreArrayRead(g.da, v, &b));
  U->assign(2 * count, 0.0);
  PetscCallMPI(MPI_Allreduce(part.data(), U->data(), (int)(2 * count), MPI_DOUBLE, MPI_SUM, g.comm));
  PetscCall(PetscLogEventEnd(Events().interpolate, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode IBTransfer::Spread(PetscInt offset, PetscInt count, const double *F, const double *ds, Vec fx,
                                  Vec fy) const {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().spread, 0, 0, 0, 0));
  const StaggeredGrid &g = *g_;
  PetscScalar **a, **b;
  PetscCall(DMDAVecGetArray(g.da, fx, &a));
  PetscCall(DMDAVecGetArray(g.da, fy, &b));
  const PetscInt xe = g.xs + g.xm, ye = g.ys + g.ym, nx = g.nx;
  const double inv_area = 1.0 / (g.dx * g.dy);
  for (PetscInt m = 0; m < count; ++m) {
    const PointWeights &p = pts_[offset + m];
    const double cu = F[2 * m] * ds[m] * inv_area, cv = F[2 * m + 1] * ds[m] * inv_area;
    for (int jj = 0; jj < p.uy.n; ++jj) {
      const PetscInt j = p.uy.start + jj;
      if (j < g.ys || j >= ye) continue;
      for (int ii = 0; ii < p.ux.n; ++ii) {
        const PetscInt i = ((p.ux.start + ii) % nx + nx) % nx;
        if (i >= g.xs && i < xe) a[j][i] += cu * p.ux.w[ii] * p.uy.w[jj];
      }
    }
    for (int jj = 0; jj < p.vy.n; ++jj) {
      const PetscInt j = p.vy.start + jj;
      if (j < g.ys || j >= ye) continue;
      for (int ii = 0; ii < p.vx.n; ++ii) {
        const PetscInt i = ((p.vx.start + ii) % nx + nx) % nx;
        if (i >= g.xs && i < xe) b[j][i] += cv * p.vx.w[ii] * p.vy.w[jj];
      }
    }
  }
  PetscCall(DMDAVecRestoreArray(g.da, fx, &a));
  PetscCall(DMDAVecRestoreArray(g.da, fy, &b));
  PetscCall(PetscLogEventEnd(Events().spread, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
