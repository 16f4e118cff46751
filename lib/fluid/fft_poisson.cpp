#include "fluid/fft_poisson.hpp"

#include <unsupported/Eigen/FFT>

#include <algorithm>
#include <cmath>

namespace rf {

struct FFTPoisson::Impl {
  const StaggeredGrid *g = nullptr;
  PetscInt nx = 0, ny = 0, nk = 0;
  VecScatter scatter = nullptr;
  Vec all = nullptr;                 // the whole vector on every rank (PETSc ordering)
  std::vector<PetscInt> natural;     // natural index j*nx + i -> position in 'all'
  // Thomas factors of every mode, row by row (ny x nk, the modes contiguous:
  // the elimination runs over all modes at once, row after row).
  std::vector<double> cp, rden, lo;  // c'_j, 1 / d'_j, and the sub-diagonal as used
  Eigen::FFT<double> fft;
  std::vector<double> row;
  std::vector<std::complex<double>> spec;
  std::vector<std::complex<double>> hat;  // ny x nk spectra (each row's half spectrum)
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
  std::vector<double> lo(m.ny, 0.0), up(m.ny, 0.0);
  for (PetscInt j = 0; j < m.ny; ++j) {
    if (j > 0) lo[j] = -g.dx / g.hyc[j];
    if (j < m.ny - 1) up[j] = -g.dx / g.hyc[j + 1];
  }
  m.cp.assign(m.nk * m.ny, 0.0);
  m.rden.assign(m.nk * m.ny, 0.0);
  m.lo.assign(m.nk * m.ny, 0.0);
  for (PetscInt k = 0; k < m.nk; ++k) {
    const double s = 2.0 - 2.0 * std::cos(2.0 * M_PI * k / m.nx);
    for (PetscInt j = 0; j < m.ny; ++j) {
      double diag = g.hy[j] * s / g.dx - lo[j] - up[j];
      double l = lo[j], u = up[j];
      if (k == 0 && j == 0) {  // pin the constant: phi_0 = 0 for the mean mode
        diag = 1.0;
        u = 0.0;
      }
      if (k == 0 && j == 1) l = 0.0;
      const double d = diag - (j > 0 ? l * m.cp[(j - 1) * m.nk + k] : 0.0);
      m.lo[j * m.nk + k] = l;
      m.rden[j * m.nk + k] = 1.0 / d;
      m.cp[j * m.nk + k] = u / d;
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
    std::copy(m.spec.begin(), m.spec.begin() + m.nk, m.hat.begin() + j * m.nk);
  }
  PetscCall(VecRestoreArrayRead(m.all, &a));
  // One tridiagonal solve per mode (real coefficients, complex data), all
  // modes together row by row.
  const PetscInt nk = m.nk;
  // The right side made consistent (its mean removed: the range of A is
  // orthogonal to the constants), in the mean mode: each row's coefficient
  // is that row's sum.
  double sum = 0;
  for (PetscInt j = 0; j < m.ny; ++j) sum += m.hat[j * nk].real();
  for (PetscInt j = 0; j < m.ny; ++j) m.hat[j * nk] -= sum / m.ny;
  m.hat[0] = 0.0;  // the mean mode's pinned value
  for (PetscInt k = 0; k < nk; ++k) m.hat[k] *= m.rden[k];
  for (PetscInt j = 1; j < m.ny; ++j) {
    std::complex<double> *h = &m.hat[j * nk];
    const std::complex<double> *hp = h - nk;
    const double *l = &m.lo[j * nk], *r = &m.rden[j * nk];
    for (PetscInt k = 0; k < nk; ++k) h[k] = (h[k] - l[k] * hp[k]) * r[k];
  }
  for (PetscInt j = m.ny - 1; j-- > 0;) {
    std::complex<double> *h = &m.hat[j * nk];
    const std::complex<double> *hn = h + nk;
    const double *c = &m.cp[j * nk];
    for (PetscInt k = 0; k < nk; ++k) h[k] -= c[k] * hn[k];
  }
  // The solution's mean removed (the free constant), in the mean mode too.
  sum = 0;
  for (PetscInt j = 0; j < m.ny; ++j) sum += m.hat[j * nk].real();
  for (PetscInt j = 0; j < m.ny; ++j) m.hat[j * nk] -= sum / m.ny;
  // Back to the rows; keep the owned part.
  PetscScalar **xa;
  PetscCall(DMDAVecGetArray(g.da, x, &xa));
  m.spec.resize(m.nk);
  for (PetscInt j = g.ys; j < g.ys + g.ym; ++j) {
    std::copy(m.hat.begin() + j * m.nk, m.hat.begin() + (j + 1) * m.nk, m.spec.begin());
    m.fft.inv(m.row, m.spec, m.nx);
    for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) xa[j][i] = m.row[i];
  }
  PetscCall(DMDAVecRestoreArray(g.da, x, &xa));
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
