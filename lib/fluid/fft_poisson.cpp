#include "fluid/fft_poisson.hpp"

#include <algorithm>
#include <cmath>

#include "fluid/row_fft.hpp"

namespace rf {

struct FFTPoisson::Impl {
  MPI_Comm comm = MPI_COMM_NULL;
  int size = 1, rank = 0;
  PetscInt nx = 0, ny = 0, nk = 0;
  // The ranks' rows (the DMDA's: whole rows, px = 1) and modes.
  std::vector<PetscInt> row0, rows, mode0, modes;
  PetscInt my_modes = 0;
  // Thomas factors of this rank's modes, row by row (ny x my_modes, the modes
  // contiguous: the elimination runs over them at once, row after row).
  std::vector<double> cp, rden, lo;  // c'_j, 1 / d'_j, and the sub-diagonal as used
  RowFFT fft;                              // the rows' real transforms, all own rows at once
  std::vector<std::complex<double>> mine;  // own rows x all modes (each row's half spectrum)
  std::vector<std::complex<double>> hat;   // all rows x own modes
  std::vector<std::complex<double>> send, recv;
  std::vector<int> count_rm, displ_rm, count_mr, displ_mr;  // in doubles: rows->modes and back
  // Forward(): the pairs of own rows not all zero, their rows packed, their spectra.
  std::vector<PetscInt> live;
  std::vector<double> packed;
  std::vector<std::complex<double>> spectra;
  void Forward(const double *a);
};

// The own rows' half spectra (mine) from their values a. Pairs of rows that
// are zero (the right sides of the constraint coupling's products are zero
// away from the points: on the paper's grid about two thirds of the rows)
// are not transformed: their spectra are zero. The others are transformed
// together, pair by pair as if all were, so the result is the same to the bit.
void FFTPoisson::Impl::Forward(const double *a) {
  const PetscInt own = rows[rank], pairs = (own + 1) / 2;
  live.clear();
  for (PetscInt p = 0; p < pairs; ++p) {
    const double *r = a + 2 * p * nx, *end = a + std::min(2 * p + 2, own) * nx;
    if (std::any_of(r, end, [](double v) { return v != 0.0; })) live.push_back(p);
  }
  if ((PetscInt)live.size() == pairs) {
    fft.Forward((int)own, a, mine.data());
    return;
  }
  // The live pairs' rows one after the other (a last single row stays last).
  const PetscInt last = live.empty() ? 0 : std::min(2 * live.back() + 2, own) - 2 * live.back();
  const PetscInt nrows = live.empty() ? 0 : 2 * (PetscInt)live.size() - 2 + last;
  packed.resize(nrows * nx);
  spectra.resize(nrows * nk);
  for (size_t q = 0; q < live.size(); ++q) {
    const PetscInt r0 = 2 * live[q], nr = std::min(r0 + 2, own) - r0;
    std::copy(a + r0 * nx, a + (r0 + nr) * nx, packed.begin() + 2 * q * nx);
  }
  if (nrows > 0) fft.Forward((int)nrows, packed.data(), spectra.data());
  std::fill(mine.begin(), mine.end(), std::complex<double>(0.0));
  for (size_t q = 0; q < live.size(); ++q) {
    const PetscInt r0 = 2 * live[q], nr = std::min(r0 + 2, own) - r0;
    std::copy(spectra.begin() + 2 * q * nk, spectra.begin() + (2 * q + nr) * nk, mine.begin() + r0 * nk);
  }
}

FFTPoisson::FFTPoisson() : impl_(new Impl) {}

FFTPoisson::~FFTPoisson() = default;

PetscErrorCode FFTPoisson::Create(const StaggeredGrid &g, Vec model) {
  PetscFunctionBeginUser;
  (void)model;
  Impl &m = *impl_;
  m.comm = g.comm;
  PetscCallMPI(MPI_Comm_size(m.comm, &m.size));
  PetscCallMPI(MPI_Comm_rank(m.comm, &m.rank));
  m.nx = g.nx;
  m.ny = g.ny;
  m.nk = g.nx / 2 + 1;
  PetscInt px, py;
  PetscCall(DMDAGetInfo(g.da, nullptr, nullptr, nullptr, nullptr, &px, &py, nullptr, nullptr, nullptr, nullptr,
                        nullptr, nullptr, nullptr));
  PetscCheck(px == 1, m.comm, PETSC_ERR_SUP,
             "the FFT Poisson solver needs whole rows on every rank (the grid's DMDA split in y only)");
  const PetscInt *ly;
  PetscCall(DMDAGetOwnershipRanges(g.da, nullptr, &ly, nullptr));
  m.row0.assign(m.size, 0);
  m.rows.assign(m.size, 0);
  m.mode0.assign(m.size, 0);
  m.modes.assign(m.size, 0);
  for (int r = 0; r < m.size; ++r) {
    m.rows[r] = ly[r];
    if (r > 0) m.row0[r] = m.row0[r - 1] + m.rows[r - 1];
    m.modes[r] = m.nk / m.size + (r < m.nk % m.size ? 1 : 0);
    if (r > 0) m.mode0[r] = m.mode0[r - 1] + m.modes[r - 1];
  }
  m.my_modes = m.modes[m.rank];
  const PetscInt own = m.rows[m.rank], k0 = m.mode0[m.rank], nm = m.my_modes;
  // Alltoallv counts in doubles (2 per complex value): this rank's rows of
  // rank r's modes go to r, and back.
  m.count_rm.assign(m.size, 0);
  m.displ_rm.assign(m.size, 0);
  m.count_mr.assign(m.size, 0);
  m.displ_mr.assign(m.size, 0);
  for (int r = 0; r < m.size; ++r) {
    m.count_rm[r] = (int)(2 * own * m.modes[r]);  // sent rows -> modes (received back modes -> rows)
    m.count_mr[r] = (int)(2 * m.rows[r] * nm);    // received rows -> modes (sent back)
    if (r > 0) {
      m.displ_rm[r] = m.displ_rm[r - 1] + m.count_rm[r - 1];
      m.displ_mr[r] = m.displ_mr[r - 1] + m.count_mr[r - 1];
    }
  }
  // Tridiagonal factors of this rank's modes.
  std::vector<double> lo(m.ny, 0.0), up(m.ny, 0.0);
  for (PetscInt j = 0; j < m.ny; ++j) {
    if (j > 0) lo[j] = -g.dx / g.hyc[j];
    if (j < m.ny - 1) up[j] = -g.dx / g.hyc[j + 1];
  }
  m.cp.assign(nm * m.ny, 0.0);
  m.rden.assign(nm * m.ny, 0.0);
  m.lo.assign(nm * m.ny, 0.0);
  for (PetscInt kk = 0; kk < nm; ++kk) {
    const PetscInt k = k0 + kk;
    const double s = 2.0 - 2.0 * std::cos(2.0 * M_PI * k / m.nx);
    for (PetscInt j = 0; j < m.ny; ++j) {
      double diag = g.hy[j] * s / g.dx - lo[j] - up[j];
      double l = lo[j], u = up[j];
      if (k == 0 && j == 0) {  // pin the constant: phi_0 = 0 for the mean mode
        diag = 1.0;
        u = 0.0;
      }
      if (k == 0 && j == 1) l = 0.0;
      const double d = diag - (j > 0 ? l * m.cp[(j - 1) * nm + kk] : 0.0);
      m.lo[j * nm + kk] = l;
      m.rden[j * nm + kk] = 1.0 / d;
      m.cp[j * nm + kk] = u / d;
    }
  }
  m.fft = RowFFT((int)m.nx);
  m.mine.assign(own * m.nk, 0.0);
  m.hat.assign(m.ny * nm, 0.0);
  m.send.assign(std::max(own * m.nk, m.ny * nm), 0.0);
  m.recv.assign(std::max(own * m.nk, m.ny * nm), 0.0);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FFTPoisson::Solve(Vec b, Vec x) {
  PetscFunctionBeginUser;
  Impl &m = *impl_;
  const PetscInt own = m.rows[m.rank], nm = m.my_modes, nk = m.nk;
  // The own rows to their half spectra.
  const PetscScalar *a;
  PetscCall(VecGetArrayRead(b, &a));
  if (own > 0) m.Forward(a);
  PetscCall(VecRestoreArrayRead(b, &a));
  // Rows -> modes: to rank r its modes of the own rows; from rank r its rows
  // of this rank's modes.
  {
    std::complex<double> *s = m.send.data();
    for (int r = 0; r < m.size; ++r)
      for (PetscInt jj = 0; jj < own; ++jj)
        for (PetscInt k = m.mode0[r]; k < m.mode0[r] + m.modes[r]; ++k) *s++ = m.mine[jj * nk + k];
    PetscCallMPI(MPI_Alltoallv(m.send.data(), m.count_rm.data(), m.displ_rm.data(), MPI_DOUBLE, m.recv.data(),
                               m.count_mr.data(), m.displ_mr.data(), MPI_DOUBLE, m.comm));
    const std::complex<double> *q = m.recv.data();
    for (int r = 0; r < m.size; ++r)
      for (PetscInt jj = 0; jj < m.rows[r]; ++jj)
        for (PetscInt kk = 0; kk < nm; ++kk) m.hat[(m.row0[r] + jj) * nm + kk] = *q++;
  }
  // One tridiagonal solve per mode (real coefficients, complex data), this
  // rank's modes together row by row. The mean mode (rank 0's first):
  // the right side made consistent (its mean removed: the range of A is
  // orthogonal to the constants) in its coefficients, each row's sum; its
  // first unknown pinned; the solution's mean removed the same way.
  const bool mean_mode = m.mode0[m.rank] == 0 && nm > 0;
  auto remove_mean = [&]() {
    double sum = 0;
    for (PetscInt j = 0; j < m.ny; ++j) sum += m.hat[j * nm].real();
    for (PetscInt j = 0; j < m.ny; ++j) m.hat[j * nm] -= sum / m.ny;
  };
  if (mean_mode) {
    remove_mean();
    m.hat[0] = 0.0;
  }
  if (nm > 0) {
    for (PetscInt kk = 0; kk < nm; ++kk) m.hat[kk] *= m.rden[kk];
    for (PetscInt j = 1; j < m.ny; ++j) {
      std::complex<double> *h = &m.hat[j * nm];
      const std::complex<double> *hp = h - nm;
      const double *l = &m.lo[j * nm], *r = &m.rden[j * nm];
      for (PetscInt kk = 0; kk < nm; ++kk) h[kk] = (h[kk] - l[kk] * hp[kk]) * r[kk];
    }
    for (PetscInt j = m.ny - 1; j-- > 0;) {
      std::complex<double> *h = &m.hat[j * nm];
      const std::complex<double> *hn = h + nm;
      const double *c = &m.cp[j * nm];
      for (PetscInt kk = 0; kk < nm; ++kk) h[kk] -= c[kk] * hn[kk];
    }
  }
  if (mean_mode) remove_mean();
  // Modes -> rows, the reverse exchange.
  {
    std::complex<double> *s = m.send.data();
    for (int r = 0; r < m.size; ++r)
      for (PetscInt jj = 0; jj < m.rows[r]; ++jj)
        for (PetscInt kk = 0; kk < nm; ++kk) *s++ = m.hat[(m.row0[r] + jj) * nm + kk];
    PetscCallMPI(MPI_Alltoallv(m.send.data(), m.count_mr.data(), m.displ_mr.data(), MPI_DOUBLE, m.recv.data(),
                               m.count_rm.data(), m.displ_rm.data(), MPI_DOUBLE, m.comm));
    const std::complex<double> *q = m.recv.data();
    for (int r = 0; r < m.size; ++r)
      for (PetscInt jj = 0; jj < own; ++jj)
        for (PetscInt k = m.mode0[r]; k < m.mode0[r] + m.modes[r]; ++k) m.mine[jj * nk + k] = *q++;
  }
  // Back to the own rows.
  PetscScalar *xa;
  PetscCall(VecGetArray(x, &xa));
  if (own > 0) m.fft.Inverse((int)own, m.mine.data(), xa);
  PetscCall(VecRestoreArray(x, &xa));
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
