#include "grid/staggered_grid.hpp"

#include <algorithm>
#include <cmath>

namespace rf {

PetscErrorCode GridSpec::SetFromOptions(MPI_Comm comm) {
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, nullptr, "Grid (staggered MAC grid, stretched in y)", nullptr);
  PetscCall(PetscOptionsReal("-grid_lx", "Domain length in x (periodic)", "docs/OPTIONS.md", lx, &lx, nullptr));
  PetscCall(PetscOptionsReal("-grid_ly", "Domain height in y", "docs/OPTIONS.md", ly, &ly, nullptr));
  PetscCall(PetscOptionsInt("-grid_nx", "Cells in x before refinement", "docs/OPTIONS.md", nx, &nx, nullptr));
  PetscCall(PetscOptionsReal("-grid_y_uniform", "Top of the uniform band in y", "docs/OPTIONS.md", y_uniform,
                             &y_uniform, nullptr));
  PetscCall(PetscOptionsInt("-grid_ny_uniform", "Cells in the uniform band before refinement",
                            "docs/OPTIONS.md", ny_uniform, &ny_uniform, nullptr));
  PetscCall(PetscOptionsReal("-grid_stretch_ratio", "Geometric ratio of cell heights above the band",
                             "docs/OPTIONS.md", stretch_ratio, &stretch_ratio, nullptr));
  PetscCall(PetscOptionsReal("-grid_refine",
                             "Refinement factor: multiplies every cell count (ratio -> ratio^(1/r))",
                             "docs/OPTIONS.md", refine, &refine, nullptr));
  PetscOptionsEnd();
  PetscCall(Validate(comm));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode GridSpec::Validate(MPI_Comm comm) const {
  PetscFunctionBeginUser;
  PetscCheck(lx > 0, comm, kErrInput, "-grid_lx must be positive (got %g)", (double)lx);
  PetscCheck(ly > 0, comm, kErrInput, "-grid_ly must be positive (got %g)", (double)ly);
  PetscCheck(nx > 0, comm, kErrInput, "-grid_nx must be positive (got %" PetscInt_FMT ")", nx);
  PetscCheck(ny_uniform > 0, comm, kErrInput, "-grid_ny_uniform must be positive (got %" PetscInt_FMT ")",
             ny_uniform);
  PetscCheck(y_uniform > 0 && y_uniform <= ly * (1 + 1e-12), comm, kErrInput,
             "-grid_y_uniform must lie in (0, -grid_ly] = (0, %g] (got %g)", (double)ly, (double)y_uniform);
  PetscCheck(stretch_ratio >= 1.0, comm, kErrInput,
             "-grid_stretch_ratio must be >= 1 (cells grow away from the band; got %g)", (double)stretch_ratio);
  PetscCheck(stretch_ratio <= 2.0, comm, kErrInput,
             "-grid_stretch_ratio above 2 ruins the accuracy of the stretched region (got %g)",
             (double)stretch_ratio);
  PetscCheck(refine > 0, comm, kErrInput, "-grid_refine must be positive (got %g)", (double)refine);
  const PetscInt nxr = (PetscInt)std::lround(refine * nx);
  const PetscInt nyr = (PetscInt)std::lround(refine * ny_uniform);
  PetscCheck(nxr >= 4 && nyr >= 4, comm, kErrInput,
             "-grid_refine %g leaves %" PetscInt_FMT " x %" PetscInt_FMT
             " cells (x, uniform band); at least 4 are needed in each",
             (double)refine, nxr, nyr);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StretchedLayer(PetscReal h, PetscReal length, PetscReal q0, PetscInt *n, PetscReal *q) {
  PetscFunctionBeginUser;
  *n = 0;
  *q = 1.0;  // no stretched layer
  if (length <= 1e-12 * h) PetscFunctionReturn(PETSC_SUCCESS);
  // Count with the nominal ratio, rounded to the nearest integer.
  PetscReal nreal;
  if (q0 - 1.0 < 1e-12) nreal = length / h;
  else nreal = std::log(1.0 + length * (q0 - 1.0) / (h * q0)) / std::log(q0);
  *n = std::max<PetscInt>(1, (PetscInt)std::lround(nreal));
  PetscCall(StretchedLayerWithCount(h, length, *n, q));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StretchedLayerWithCount(PetscReal h, PetscReal length, PetscInt n, PetscReal *q) {
  PetscFunctionBeginUser;
  // S(q) = h sum_{k=1..n} q^k is increasing in q > 0; bisect.
  auto S = [&](PetscReal r) {
    PetscReal s = 0, t = 1;
    for (PetscInt k = 1; k <= n; ++k) {
      t *= r;
      s += t;
    }
    return h * s;
  };
  PetscReal lo = 1e-3, hi = 10.0;
  PetscCheck(S(lo) < length && S(hi) > length, PETSC_COMM_SELF, kErrInput,
             "cannot stretch %" PetscInt_FMT " cells of %g over %g", n, (double)h, (double)length);
  for (int it = 0; it < 200; ++it) {
    const PetscReal mid = 0.5 * (lo + hi);
    if (S(mid) < length) lo = mid;
    else hi = mid;
  }
  *q = 0.5 * (lo + hi);
  PetscFunctionReturn(PETSC_SUCCESS);
}

StaggeredGrid::~StaggeredGrid() { (void)DMDestroy(&da); }

PetscErrorCode StaggeredGrid::Create(MPI_Comm c, const GridSpec &spec) {
  PetscFunctionBeginUser;
  PetscCall(spec.Validate(c));
  comm = c;
  refine = spec.refine;
  no_slip_bottom = spec.no_slip_bottom;
  lx = spec.lx;
  ly = spec.ly;
  nx = (PetscInt)std::lround(spec.refine * spec.nx);
  ny_uniform = (PetscInt)std::lround(spec.refine * spec.ny_uniform);
  y_uniform = std::min(spec.y_uniform, spec.ly);
  dx = lx / nx;
  dy = y_uniform / ny_uniform;
  // The unrefined grid fixes the stretched cell count; a refined grid has r times
  // as many cells, with the ratio (close to q^(1/r)) that lands them on ly.
  const PetscReal dy_base = y_uniform / spec.ny_uniform;
  PetscInt n_base;
  PetscReal q_base;
  PetscCall(StretchedLayer(dy_base, ly - y_uniform, spec.stretch_ratio, &n_base, &q_base));
  if (n_base > 0 && spec.refine != 1.0) {
    const PetscInt n_ref = std::max<PetscInt>(1, (PetscInt)std::lround(spec.refine * n_base));
    PetscCall(StretchedLayerWithCount(dy, ly - y_uniform, n_ref, &stretch_used));
    ny_stretched = n_ref;
  } else {
    ny_stretched = n_base;
    stretch_used = q_base;
  }
  ny = ny_uniform + ny_stretched;

  xf.resize(nx + 1);
  xc.resize(nx);
  for (PetscInt i = 0; i <= nx; ++i) xf[i] = i * dx;
  for (PetscInt i = 0; i < nx; ++i) xc[i] = (i + 0.5) * dx;
  yf.resize(ny + 1);
  for (PetscInt j = 0; j <= ny_uniform; ++j) yf[j] = j * dy;
  PetscReal h = dy;
  for (PetscInt k = 1; k <= ny_stretched; ++k) {
    h *= stretch_used;
    yf[ny_uniform + k] = yf[ny_uniform + k - 1] + h;
  }
  yf[ny_uniform] = y_uniform;  // exact values at the band top and the domain top
  yf[ny] = ly;
  yc.resize(ny);
  hy.resize(ny);
  hyc.resize(ny);
  for (PetscInt j = 0; j < ny; ++j) {
    yc[j] = 0.5 * (yf[j] + yf[j + 1]);
    hy[j] = yf[j + 1] - yf[j];
  }
  hyc[0] = 2 * yc[0];
  for (PetscInt j = 1; j < ny; ++j) hyc[j] = yc[j] - yc[j - 1];

  PetscCall(DMDestroy(&da));
  // Split in y only (whole rows on every rank): the FFT Poisson solver
  // transforms its own rows (fluid/fft_poisson.hpp).
  PetscMPIInt size;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCheck(ny >= size, comm, kErrInput,
             "the grid has %" PetscInt_FMT " rows, fewer than the %d MPI ranks it is split over (in y): use fewer "
             "ranks or a finer grid (-grid_ny_uniform, -grid_refine)",
             ny, (int)size);
  PetscCall(DMDACreate2d(comm, DM_BOUNDARY_PERIODIC, DM_BOUNDARY_GHOSTED, DMDA_STENCIL_BOX, nx, ny, 1,
                         PETSC_DECIDE, 1, 1, nullptr, nullptr, &da));
  PetscCall(DMSetUp(da));
  PetscCall(DMDAGetCorners(da, &xs, &ys, nullptr, &xm, &ym, nullptr));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscReal StaggeredGrid::MinDy() const { return *std::min_element(hy.begin(), hy.end()); }
PetscReal StaggeredGrid::MaxDy() const { return *std::max_element(hy.begin(), hy.end()); }

}  // namespace rf
