#include "ib/transfer.hpp"

#include <algorithm>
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
  for (; (double)i < xi + hw && s->n < Stencil1D::kMax; ++i) s->w[s->n++] = kernel_((double)i - xi);
}

// The no-slip extension's transpose (see the header): node j < first of a
// y-stencil is folded onto its mirror unknown with the reflection's sign -1:
// u (first = 0, y-centres): j -> -1 - j; v (first = 1, y-faces): j -> -j, and
// the wall face j = 0 (v = 0 there, not an unknown) is dropped. Exact zeros at
// the ends of the folded stencil are trimmed (a point on the wall keeps none).
void IBTransfer::FoldAtWall(bool faces, Stencil1D *s) const {
  const PetscInt first = faces ? 1 : 0;
  if (s->start >= first) return;
  double f[Stencil1D::kMax] = {0, 0, 0, 0, 0, 0};
  int n = 0;  // folded nodes first .. first + n - 1
  auto add = [&](PetscInt j, double w) {
    const int m = (int)(j - first);
    // The mirror of a node in the support lies in the support (Y >= 0), so
    // the folded stencil is never longer than the original one.
    if (m >= Stencil1D::kMax) return;
    f[m] += w;
    n = std::max(n, m + 1);
  };
  for (int jj = 0; jj < s->n; ++jj) {
    const PetscInt j = s->start + jj;
    if (j >= first) add(j, s->w[jj]);
    else if (!faces) add(-1 - j, -s->w[jj]);
    else if (j < 0) add(-j, -s->w[jj]);
    // else: the wall face j = 0, dropped
  }
  int lo = 0;
  while (lo < n && f[lo] == 0.0) ++lo;
  while (n > lo && f[n - 1] == 0.0) --n;
  s->start = first + lo;
  s->n = n - lo;
  for (int k = 0; k < Stencil1D::kMax; ++k) s->w[k] = k < s->n ? f[lo + k] : 0.0;
}

void IBTransfer::AddEntries(const Stencil1D &sx, const Stencil1D &sy, std::vector<Entry> *out) const {
  const StaggeredGrid &g = *g_;
  for (int jj = 0; jj < sy.n; ++jj) {
    const PetscInt j = sy.start + jj;
    if (j < g.ys || j >= g.ys + g.ym) continue;
    for (int ii = 0; ii < sx.n; ++ii) {
      const PetscInt i = WrapX(sx.start + ii);
      if (i >= g.xs && i < g.xs + g.xm) out->push_back({(j - g.ys) * g.xm + (i - g.xs), sx.w[ii] * sy.w[jj]});
    }
  }
}

PetscErrorCode IBTransfer::SetPoints(const std::vector<double> &xy, const std::vector<PointGroup> &groups) {
  PetscFunctionBeginUser;
  const StaggeredGrid &g = *g_;
  // The leading points where they were at the last call (the constraint
  // coupling's buckle, at rest in the wall's frame: 48 of the production
  // case's 108 points) keep their weights; the others are computed again.
  const PetscInt n = (PetscInt)(xy.size() / 2);
  PetscInt kept = 0;
  while (kept < std::min(n, valid_) && xy[2 * kept] == xy_[2 * kept] && xy[2 * kept + 1] == xy_[2 * kept + 1]) ++kept;
  valid_ = kept;  // until this call succeeds (a point it rejects leaves the others unset)
  npoints_ = n;
  ++generation_;
  const double hw = kernel_.HalfWidth();
  entries_u_.resize(kept > 0 ? first_u_[kept] : 0);
  entries_v_.resize(kept > 0 ? first_v_[kept] : 0);
  first_u_.resize(npoints_ + 1, 0);  // first_[0] = 0 and, up to kept, as before
  first_v_.resize(npoints_ + 1, 0);
  for (auto &st : stencils_) st.resize(npoints_);
  for (PetscInt k = kept; k < npoints_; ++k) {
    const double X = xy[2 * k], Y = xy[2 * k + 1];
    // With the no-slip bottom a support may cross the wall (folded below),
    // but the point itself must lie in the fluid.
    const bool below = g.no_slip_bottom ? !(Y >= 0.0) : !(Y - hw * g.dy >= 0.0);
    if (below || !(Y + hw * g.dy <= g.y_uniform) || !std::isfinite(X)) {
      std::string who = "a Lagrangian point";
      for (const PointGroup &gr : groups)
        if (k >= gr.offset && k < gr.offset + gr.count)
          who = Format("point %d of '%s'", (int)(k - gr.offset), gr.name.c_str());
      if (g.no_slip_bottom && Y < 0.0 && std::isfinite(X))
        SETERRQ(g.comm, kErrRuntime,
                "%s at (%g, %g) lies below the wall y = 0 (the no-slip bottom of the grid; the body left the "
                "region it was set up in)",
                who.c_str(), X, Y);
      if (g.no_slip_bottom)
        SETERRQ(g.comm, kErrRuntime,
                "%s at (%g, %g): the support of the %s kernel reaches y = %g, above the uniform band [0, %g] of "
                "the grid (raise -grid_y_uniform, or the body left the region it was set up in)",
                who.c_str(), X, Y, kernel_.Name(), Y + hw * g.dy, (double)g.y_uniform);
      SETERRQ(g.comm, kErrRuntime,
              "%s at (%g, %g): the support of the %s kernel, y in [%g, %g], leaves the uniform band [0, %g] of "
              "the grid (raise -grid_y_uniform, or the body left the region it was set up in)",
              who.c_str(), X, Y, kernel_.Name(), Y - hw * g.dy, Y + hw * g.dy, (double)g.y_uniform);
    }
    Stencil1D ux, uy, vx, vy;
    Stencil(X, g.dx, 0.0, &ux);  // u: x-faces ...
    Stencil(Y, g.dy, 0.5, &uy);  //    ... at y-centres
    Stencil(X, g.dx, 0.5, &vx);  // v: x-centres ...
    Stencil(Y, g.dy, 0.0, &vy);  //    ... at y-faces
    if (g.no_slip_bottom) {      // supports crossing the wall: the no-slip extension
      FoldAtWall(false, &uy);
      FoldAtWall(true, &vy);
    }
    stencils_[0][k] = ux;
    stencils_[1][k] = uy;
    stencils_[2][k] = vx;
    stencils_[3][k] = vy;
    AddEntries(ux, uy, &entries_u_);
    AddEntries(vx, vy, &entries_v_);
    first_u_[k + 1] = (PetscInt)entries_u_.size();
    first_v_[k + 1] = (PetscInt)entries_v_.size();
  }
  xy_ = xy;
  valid_ = npoints_;
  PetscFunctionReturn(PETSC_SUCCESS);
}

void IBTransfer::Rows(PetscInt offset, PetscInt count, PetscInt *j0, PetscInt *j1) const {
  PetscInt lo = PETSC_MAX_INT, hi = PETSC_MIN_INT;
  for (PetscInt k = offset; k < offset + count; ++k)
    for (const Stencil1D &st : {stencils_[1][k], stencils_[3][k]}) {  // uy, vy
      if (st.n == 0) continue;
      lo = std::min(lo, st.start);
      hi = std::max(hi, st.start + st.n);
    }
  *j0 = lo <= hi ? lo : 0;
  *j1 = lo <= hi ? hi : 0;
}

// sum_i a.w[i] b.w[i - d] over the common nodes of two 1-D stencils whose
// starts differ by d = b.start - a.start (in x reduced modulo the period).
static double Overlap(const double *wa, int na, const double *wb, int nb, PetscInt d) {
  double s = 0;
  for (int i = 0; i < na; ++i) {
    const PetscInt j = i - d;
    if (j >= 0 && j < nb) s += wa[i] * wb[j];
  }
  return s;
}

void IBTransfer::AppendGram(const IBTransfer &other, int c, PetscInt row0, PetscInt col0,
                            std::vector<GramEntry> *out) const {
  const StaggeredGrid &g = *g_;
  const std::vector<Stencil1D> &ax = stencils_[2 * c], &ay = stencils_[2 * c + 1];
  const std::vector<Stencil1D> &bx = other.stencils_[2 * c], &by = other.stencils_[2 * c + 1];
  const double c0 = 1.0 / (g.dx * g.dy);
  // other's points by the first x-index of their stencil (wrapped), so that
  // each point meets only those within a stencil's width.
  std::vector<std::vector<PetscInt>> by_start(g.nx);
  for (PetscInt l = 0; l < other.npoints_; ++l) by_start[WrapX(bx[l].start)].push_back(l);
  const int w = Stencil1D::kMax;
  for (PetscInt k = 0; k < npoints_; ++k) {
    for (PetscInt d = -w + 1; d < w; ++d) {
      if (d >= ax[k].n) break;
      for (PetscInt l : by_start[WrapX(ax[k].start + d)]) {
        if (-d >= bx[l].n) continue;
        const PetscInt dy = by[l].start - ay[k].start;
        if (dy >= ay[k].n || -dy >= by[l].n) continue;
        const double v = Overlap(ax[k].w, ax[k].n, bx[l].w, bx[l].n, d) * Overlap(ay[k].w, ay[k].n, by[l].w, by[l].n, dy);
        if (v != 0) out->push_back({row0 + k, col0 + l, v * c0});
      }
    }
  }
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
  PetscCall(InterpolateWith(entries_u_, first_u_, entries_v_, first_v_, u, v, offset, count, U));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode IBTransfer::InterpolateWith(const std::vector<Entry> &eu, const std::vector<PetscInt> &fu,
                                           const std::vector<Entry> &ev, const std::vector<PetscInt> &fv, Vec u,
                                           Vec v, PetscInt offset, PetscInt count, std::vector<double> *U) const {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().interpolate, 0, 0, 0, 0));
  std::vector<double> part(2 * count, 0.0);
  const PetscScalar *a, *b;
  PetscCall(VecGetArrayRead(u, &a));
  PetscCall(VecGetArrayRead(v, &b));
  for (PetscInt m = 0; m < count; ++m) {
    const PetscInt k = offset + m;
    double su = 0, sv = 0;
    for (PetscInt e = fu[k]; e < fu[k + 1]; ++e) su += eu[e].w * PetscRealPart(a[eu[e].index]);
    for (PetscInt e = fv[k]; e < fv[k + 1]; ++e) sv += ev[e].w * PetscRealPart(b[ev[e].index]);
    part[2 * m] = su;
    part[2 * m + 1] = sv;
  }
  PetscCall(VecRestoreArrayRead(u, &a));
  PetscCall(VecRestoreArrayRead(v, &b));
  U->assign(2 * count, 0.0);
  PetscCallMPI(MPI_Allreduce(part.data(), U->data(), (int)(2 * count), MPI_DOUBLE, MPI_SUM, g_->comm));
  PetscCall(PetscLogEventEnd(Events().interpolate, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode IBTransfer::Spread(PetscInt offset, PetscInt count, const double *F, const double *ds, Vec fx,
                                  Vec fy, double scale) const {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().spread, 0, 0, 0, 0));
  const StaggeredGrid &g = *g_;
  PetscScalar *a, *b;
  PetscCall(VecGetArray(fx, &a));
  PetscCall(VecGetArray(fy, &b));
  const double c0 = scale / (g.dx * g.dy);
  for (PetscInt m = 0; m < count; ++m) {
    const PetscInt k = offset + m;
    const double cu = F[2 * m] * ds[m] * c0, cv = F[2 * m + 1] * ds[m] * c0;
    for (PetscInt e = first_u_[k]; e < first_u_[k + 1]; ++e) a[entries_u_[e].index] += cu * entries_u_[e].w;
    for (PetscInt e = first_v_[k]; e < first_v_[k + 1]; ++e) b[entries_v_[e].index] += cv * entries_v_[e].w;
  }
  PetscCall(VecRestoreArray(fx, &a));
  PetscCall(VecRestoreArray(fy, &b));
  PetscCall(PetscLogEventEnd(Events().spread, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
