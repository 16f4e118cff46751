// The pressure Poisson problem of the projection step,
//     -V D G phi = -V D u* / dt     (V the cell areas),
// on the stretched staggered grid: periodic in x, homogeneous Neumann in y
// (G_y phi = 0 on the walls, where v is prescribed). The matrix is symmetric
// positive semi-definite with the constants as null space; it is assembled
// once. Solved by KSP with the options prefix -pressure_ (defaults: CG with
// hypre BoomerAMG tuned by the flow's defaults of lib/cases/case.cpp); FluidSolver starts
// each step's solve from the projection onto the last solutions (`guess`,
// fluid/projection_guess.hpp). Every solve checks the convergence reason. With
// -pressure_fft the preconditioner is the exact FFT-tridiagonal solver of
// fluid/fft_poisson.hpp (the KSP then converges in one iteration); that solver
// also serves SolveExact, with either choice.
#pragma once

#include <petscksp.h>

#include <memory>

#include "fluid/fft_poisson.hpp"
#include "fluid/projection_guess.hpp"
#include "grid/staggered_grid.hpp"

namespace rf {

class PressureSolver {
 public:
  PressureSolver() = default;
  PressureSolver(const PressureSolver &) = delete;
  PressureSolver &operator=(const PressureSolver &) = delete;
  ~PressureSolver();

  // Assembles the matrix, creates the KSP (prefix "pressure_"), reads its options
  // and sets it up (so that the preconditioner is built once, here).
  PetscErrorCode Create(const StaggeredGrid &g);

  // Solves A x = b; x holds the initial guess on entry. b is made consistent
  // (its null-space component removed). Errors out, naming the reason, if the
  // KSP does not converge. With -pressure_fft the FFT solver directly (one
  // iteration counted; b is not changed).
  // step names the time step in the error message.
  PetscErrorCode Solve(Vec b, Vec x, PetscInt step);
  // x = A^{-1} b by the exact FFT-tridiagonal solver of fluid/fft_poisson.hpp
  // (the grid is periodic and uniform in x), whatever the KSP: the constraint
  // coupling's projected increments (FluidSolver::ProjectField). Of b its
  // consistent part (mean removed) is solved for; x has zero mean; b is not
  // changed. Counted in exact_solves, not in solves.
  PetscErrorCode SolveExact(Vec b, Vec x);

  Mat A = nullptr;
  KSP ksp = nullptr;
  MatNullSpace nullspace = nullptr;
  PetscInt last_iterations = 0;
  PetscInt total_iterations = 0;
  PetscInt solves = 0;
  PetscInt exact_solves = 0;
  PetscReal last_residual = 0;  // preconditioned or unpreconditioned norm, as the KSP reports
  bool fft = false;             // -pressure_fft: the exact FFT-tridiagonal solver as preconditioner
  // -pressure_guess_history K: the iterative solves of the steps start from
  // the projection of the solution onto the last K solutions (FluidSolver::
  // Project; not with -pressure_fft, whose solve is direct).
  PetscInt guess_history = 10;
  ProjectionGuess guess;
  // -pressure_in_predictor: u* carries -dt G p^n while the body forces see it (FluidSolver)
  PetscBool in_predictor = PETSC_TRUE;

 private:
  static PetscErrorCode ApplyFFT(PC pc, Vec b, Vec x);
  const StaggeredGrid *g_ = nullptr;
  std::unique_ptr<FFTPoisson> fft_;
};

// Assembles -V D G into A (a matrix of g.da), for tests and the solver.
PetscErrorCode AssemblePoissonMatrix(const StaggeredGrid &g, Mat A);

}  // namespace rf
