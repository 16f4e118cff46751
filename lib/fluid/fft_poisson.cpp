#include "fluid/fft_poisson.hpp"

#include <unsupported/Eigen/FFT>

#include <cmath>

namespace rf {

struct FFTPoisson::Impl {
  const StaggeredGrid *g = nullptr;
  PetscInt nx = 0, ny = 0, nk = 0;
  VecScatter scatter = nullptr;
  Vec all = nullptr;                 // the whole vector on every rank (PETSc ordering)
  std::vector<PetscInt> natural;     // natural index j*nx + i -> position in 'all'
  std::vector<double> cp, den;       // Thomas factors per mode: nk x ny
  std::vector<double> lo, up;        // off-diagonals (shared by the modes), ny
  Eigen::FFT<double> fft;
  std::vector<double> row;
  std::vector<std::complex<double>> spec;
  std::vector<std::complex<double>> hat;  // nk x ny spectra
};

FFTPoisson::FFTPoisson() : impl_(new Impl) {}

FFTPoisson::~FFTPoisson() {
  (void)VecScatterDestroy(&impl_->scatter);
  (void)VecDestroy(&impl_->all);
}

PetscErrorCode FFTPoisson::Create(const StaggeredGrid &g, Vec model) {
  PetscFunctionBeginUser;
  Impl &m = *impl_;
  m.g = &g;
  m.nx = g.nx;
  m.ny = g.ny;
  m.nk = g.nx / 2 + 1;
  PetscCall(VecScatterCreateToAll(model, &m.scatter, &m.all));
  // Where each natural (i, j) sits in the PETSc ordering of the gathered vector:
  // rank blocks one after the other, each in its own (i fastest) order.
  const PetscInt *lx, *ly;
  PetscInt px, py;
  PetscCall(DMDAGetInfo(g.da, nullptr, nullptr, nullptr, nullptr, &px, &py, nullptr, nullptr, nullptr, nullptr,
                        nullptr, nullptr, nullptr));
  PetscCall(DMDAGetOwnershipRanges(g.da, &lx, &ly, nullptr));
  m.natural.assign(m.nx * m.ny, -1);
  PetscInt offset = 0, y0 = 0;
  for (PetscInt rj = 0; rj < py; ++rj) {
    PetscInt x0 = 0;
    for (PetscInt ri = 0; ri < px; ++ri) {
      for (PetscInt j = 0; j < ly[rj]; ++j)
        for (PetscInt i = 0; i < lx[ri]; ++i) m.natural[(y0 + j) * m.nx + x0 + i] = offset + j * lx[ri] + i;
      offset += lx[ri] * ly[rj];
      x0 += lx[ri];
    }
    y0 += ly[rj];
  }
  // Tridiagonal factors per mode.
  m.lo.assign(m.ny, 0.0);
  m.up.assign(m.ny, 0.0);
  for (PetscInt j = 0; j < m.ny; ++j) {
    if (j > 0) m.lo[j] = -g.dx / g.hyc[j];
    if (j < m.ny - 1) m.up[j] = -g.dx / g.hyc[j + 1];
  }
  m.cp.assign(m.nk * m.ny, 0.0);
  m.den.assign(m.nk * m.ny, 0.0);
  for (PetscInt k = 0; k < m.nk; ++k) {
    const double s = 2.0 - 2.0 * std::cos(2.0 * M_PI * k / m.nx);
    double *cp = &m.cp[k * m.ny], *den = &m.den[k * m.ny];
    for (PetscInt j = 0; j < m.ny; ++j) {
      double diag = g.hy[j] * s / g.dx - m.lo[j] - m.up[j];
      double lo = m.lo[j], up = m.up[j];
      if (k == 0 && j == 0) {  // pin the constant: phi_0 = 0 for the mean mode
        diag = 1.0;
        up = 0.0;
      }
      if (k == 0 && j == 1) lo = 0.0;
      const double d = diag - (j > 0 ? lo * cp[j - 1] : 0.0);
      den[j] = d;
      cp[j] = up / d;
    }
  }
  m.row.assign(m.nx, 0.0);
  m.hat.assign(m.nk * m.ny, 0.0);
  m.fft.SetFlag(Eigen::FFT<double>::HalfSpectrum);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FFTPoisson::Solve(Vec b, Vec x) {
  PetscFunctionBeginUser;
  Impl &m = *impl_;
  const StaggeredGrid &g = *m.g;
  PetscCall(VecScatterBegin(m.scatter, b, m.all, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterEnd(m.scatter, b, m.all, INSERT_VALUES, SCATTER_FORWARD));
  const PetscScalar *a;
  PetscCall(VecGetArrayRead(m.all, &a));
  // Rows to the half spectrum.
  for (PetscInt j = 0; j < m.ny; ++j) {
    for (PetscInt i = 0; i < m.nx; ++i) m.row[i] = PetscRealPart(a[m.natural[j * m.nx + i]]);
    m.fft.fwd(m.spec, m.row);
    for (PetscInt k = 0; k < m.nk; ++k) m.hat[k * m.ny + j] = m.spec[k];
  }
  PetscCall(VecRestoreArrayRead(m.all, &a));
  // One tridiagonal solve per mode (real coefficients, complex data).
  for (PetscInt k = 0; k < m.nk; ++k) {
    std::complex<double> *h = &m.hat[k * m.ny];
    const double *cp = &m.cp[k * m.ny], *den = &m.den[k * m.ny];
    if (k == 0) h[0] = 0.0;
    for (PetscInt j = 0; j < m.ny; ++j) {
      const double lo = (k == 0 && j == 1) ? 0.0 : m.lo[j];
      h[j] = (h[j] - (j > 0 ? lo * h[j - 1] : 0.0)) / den[j];
    }
    for (PetscInt j = m.ny - 1; j-- > 0;) h[j] -= cp[j] * h[j + 1];
  }
  // Back to the rows; keep the owned part.
  PetscScalar **xa;
  PetscCall(DMDAVecGetArray(g.da, x, &xa));
  m.spec.resize(m.nk);
  for (PetscInt j = g.ys; j < g.ys + g.ym; ++j) {
    for (PetscInt k = 0; k < m.nk; ++k) m.spec[k] = m.hat[k * m.ny + j];
    m.fft.inv(m.row, m.spec, m.nx);
    for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) xa[j][i] = m.row[i];
  }
  PetscCall(DMDAVecRestoreArray(g.da, x, &xa));
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
