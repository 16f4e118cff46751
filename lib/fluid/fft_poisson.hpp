// An exact solver of the pressure Poisson problem, for use as the KSP's
// preconditioner (-pressure_fft): the x-direction is periodic and uniform, so
// the discrete Fourier modes e^{2 pi i k m / nx} diagonalise its part of
// A = -V D G, with eigenvalues (hy_j / dx) (2 - 2 cos(2 pi k / nx)); each mode
// leaves a tridiagonal system in y (the stretched grid's coefficients),
//     (hy_j s_k / dx + dx/hyc_j + dx/hyc_{j+1}) phi_j - dx/hyc_j phi_{j-1} - dx/hyc_{j+1} phi_{j+1} = b_j,
// factored once per mode, and solved for all modes together row by row. The
// k = 0 mode is singular (the constants): the right side's mean is removed
// and the first unknown pinned, then the solution's mean removed, both in
// that mode's coefficients (each row's sum). The rows' real FFTs all at once
// (fluid/row_fft.hpp).
//
// Parallel layout: every rank owns whole rows (the grid's DMDA is split in y
// only: StaggeredGrid). Each rank transforms its own rows, one all-to-all
// exchange gives each rank all rows of its share of the modes, which it
// solves, and a second one returns the rows' spectra for the inverse
// transforms: the work divides among the ranks, the data exchanged is the
// field twice.
#pragma once

#include <complex>
#include <memory>
#include <vector>

#include "grid/staggered_grid.hpp"

namespace rf {

class FFTPoisson {
 public:
  FFTPoisson();
  ~FFTPoisson();
  FFTPoisson(const FFTPoisson &) = delete;
  FFTPoisson &operator=(const FFTPoisson &) = delete;

  PetscErrorCode Create(const StaggeredGrid &g, Vec model);
  // x = A^{-1} (b - mean(b)) with mean(x) = 0. b, x: global vectors of g.da.
  PetscErrorCode Solve(Vec b, Vec x);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rf
