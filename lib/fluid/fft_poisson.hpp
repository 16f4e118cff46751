// An exact solver of the pressure Poisson problem, for use as the KSP's
// preconditioner (-pressure_fft): the x-direction is periodic and uniform, so
// the discrete Fourier modes e^{2 pi i k m / nx} diagonalise its part of
// A = -V D G, with eigenvalues (hy_j / dx) (2 - 2 cos(2 pi k / nx)); each mode
// leaves a tridiagonal system in y (the stretched grid's coefficients),
//     (hy_j s_k / dx + dx/hyc_j + dx/hyc_{j+1}) phi_j - dx/hyc_j phi_{j-1} - dx/hyc_{j+1} phi_{j+1} = b_j,
// factored once per mode, and solved for all modes together row by row. The
// k = 0 mode is singular (the constants): the right side's mean is removed
// and the first unknown pinned, then the solution's mean removed, both in
// that mode's coefficients (each row's sum). Real FFTs of the rows by Eigen's
// FFT (kissfft).
//
// Parallel layout: the right-hand side is gathered onto every rank (one
// scatter of the whole vector) and solved there whole, then each rank keeps
// the part it owns. The work is thus not divided among ranks; for the problem
// sizes of this application (3e4 to 2e5 cells) on a few ranks it is far
// cheaper than the parallel AMG it replaces (docs/PERFORMANCE.md).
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
