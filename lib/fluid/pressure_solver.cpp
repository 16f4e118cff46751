#include "fluid/pressure_solver.hpp"

namespace rf {

PressureSolver::~PressureSolver() {
  (void)KSPDestroy(&ksp);
  (void)MatDestroy(&A);
  (void)MatNullSpaceDestroy(&nullspace);
}

PetscErrorCode AssemblePoissonMatrix(const StaggeredGrid &g, Mat A) {
  PetscFunctionBeginUser;
  for (PetscInt j = g.ys; j < g.ys + g.ym; ++j) {
    for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) {
      MatStencil row, col[5];
      PetscScalar val[5];
      PetscInt n = 0;
      row.i = i;
      row.j = j;
      const PetscReal cx = g.hy[j] / g.dx;
      PetscReal diag = 2 * cx;
      col[n].i = i - 1; col[n].j = j; val[n++] = -cx;
      col[n].i = i + 1; col[n].j = j; val[n++] = -cx;
      if (j > 0) {
        const PetscReal cs = g.dx / g.hyc[j];
        col[n].i = i; col[n].j = j - 1; val[n++] = -cs;
        diag += cs;
      }
      if (j < g.ny - 1) {
        const PetscReal cn = g.dx / g.hyc[j + 1];
        col[n].i = i; col[n].j = j + 1; val[n++] = -cn;
        diag += cn;
      }
      col[n].i = i; col[n].j = j; val[n++] = diag;
      PetscCall(MatSetValuesStencil(A, 1, &row, n, col, val, INSERT_VALUES));
    }
  }
  PetscCall(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PressureSolver::Create(const StaggeredGrid &g) {
  PetscFunctionBeginUser;
  g_ = &g;
  // Preallocate only: the DMDA's box stencil would otherwise store explicit
  // zeros for a 9-point pattern, which AMG treats as couplings (denser coarse
  // operators, slower cycles).
  PetscCall(DMSetMatrixPreallocateOnly(g.da, PETSC_TRUE));
  PetscCall(DMCreateMatrix(g.da, &A));
  PetscCall(DMSetMatrixPreallocateOnly(g.da, PETSC_FALSE));
  PetscCall(AssemblePoissonMatrix(g, A));
  PetscCall(MatSetOption(A, MAT_SYMMETRIC, PETSC_TRUE));
  PetscCall(MatSetOption(A, MAT_SPD, PETSC_FALSE));
  PetscCall(MatNullSpaceCreate(g.comm, PETSC_TRUE, 0, nullptr, &nullspace));
  PetscCall(MatSetNullSpace(A, nullspace));
  PetscCall(MatSetTransposeNullSpace(A, nullspace));

  PetscCall(KSPCreate(g.comm, &ksp));
  PetscCall(KSPSetOptionsPrefix(ksp, "pressure_"));
  PetscCall(KSPSetOperators(ksp, A, A));
  // Defaults, overridden by the options database (where every case with a flow
  // puts the tuned settings: FlowDefaults in lib/cases/case.cpp).
  PetscCall(KSPSetType(ksp, KSPCG));
  PC pc;
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PCSetType(pc, PCHYPRE));
  // The hypre type (BoomerAMG, hypre's default here) is left to the options: set
  // here, PETSc 3.18 would not read -pressure_pc_hypre_type.
  // No divergence test by default: a warm start after a large change of the
  // right side (the constraint coupling's start from rest) leaves an initial
  // residual far above |b|, which the default 1e5 |b| would call divergence.
  PetscCall(KSPSetTolerances(ksp, 1e-8, 1e-12, 1e30, 200));
  PetscCall(KSPSetInitialGuessNonzero(ksp, PETSC_TRUE));
  PetscCall(KSPSetFromOptions(ksp));
  PetscBool use_fft = PETSC_FALSE;
  PetscOptionsBegin(g.comm, nullptr, "Pressure Poisson solver", nullptr);
  PetscCall(PetscOptionsBool("-pressure_fft",
                             "Precondition with the exact FFT (x) + tridiagonal (y) solver instead of -pressure_pc_type",
                             "docs/OPTIONS.md", use_fft, &use_fft, nullptr));
  PetscCall(PetscOptionsInt("-pressure_guess_history",
                            "Start each step's solve from the A-norm projection onto the last K solutions (0: from the last one)",
                            "docs/OPTIONS.md", guess_history, &guess_history, nullptr));
  PetscCall(PetscOptionsBool("-pressure_in_predictor",
                             "Include the last pressure gradient in u* while the immersed-boundary forces are computed",
                             "docs/OPTIONS.md", in_predictor, &in_predictor, nullptr));
  PetscOptionsEnd();
  fft = use_fft;
  PetscCheck(guess_history >= 0 && guess_history <= 100, g.comm, kErrInput,
             "-pressure_guess_history must be in 0 .. 100 (got %" PetscInt_FMT ")", guess_history);
  {
    Vec model;
    PetscCall(DMGetGlobalVector(g.da, &model));
    fft_ = std::make_unique<FFTPoisson>();
    PetscCall(fft_->Create(g, model));
    PetscCall(guess.Create(A, model, fft ? 0 : guess_history));  // the FFT solve needs no guess
    PetscCall(DMRestoreGlobalVector(g.da, &model));
  }
  if (fft) {
    PC pc2;
    PetscCall(KSPGetPC(ksp, &pc2));
    PetscCall(PCSetType(pc2, PCSHELL));
    PetscCall(PCShellSetContext(pc2, this));
    PetscCall(PCShellSetApply(pc2, ApplyFFT));
    PetscCall(PCShellSetName(pc2, "retinaflaps FFT (x) + tridiagonal (y) exact solver"));
    // The preconditioner is the exact inverse: one application is the solve.
    PetscCall(KSPSetType(ksp, KSPPREONLY));
    PetscCall(KSPSetInitialGuessNonzero(ksp, PETSC_FALSE));
  }
  PetscCall(KSPSetUp(ksp));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PressureSolver::ApplyFFT(PC pc, Vec b, Vec x) {
  PetscFunctionBeginUser;
  void *ctx;
  PetscCall(PCShellGetContext(pc, &ctx));
  PetscCall(static_cast<PressureSolver *>(ctx)->fft_->Solve(b, x));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PressureSolver::Solve(Vec b, Vec x, PetscInt step) {
  PetscFunctionBeginUser;
  if (fft) {
    // The KSP would be PREONLY with the FFT solver as its preconditioner
    // (Create), and remove b's mean on the way (KSPSolve: the operator's
    // transpose null space): 3 % of the retina case's step at dt 5.2e-4,
    // which the FFT solver does itself in the mean mode's coefficients (x's
    // mean too). A flow that is not finite is caught by the step's health
    // check (Simulation::CheckHealth) or the constraint solve.
    PetscCall(fft_->Solve(b, x));
    last_iterations = 1;
    last_residual = 0;
    total_iterations += 1;
    ++solves;
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  PetscCall(MatNullSpaceRemove(nullspace, b));
  PetscCall(KSPSolve(ksp, b, x));
  KSPConvergedReason reason;
  PetscCall(KSPGetConvergedReason(ksp, &reason));
  PetscCall(KSPGetIterationNumber(ksp, &last_iterations));
  PetscCall(KSPGetResidualNorm(ksp, &last_residual));
  PetscCheck(reason != KSP_DIVERGED_NANORINF, g_->comm, kErrRuntime,
             "the flow diverged at step %" PetscInt_FMT ": the pressure Poisson problem is not finite (NaN or Inf); "
             "reduce -dt",
             step);
  PetscCheck(reason >= 0, g_->comm, kErrRuntime,
             "the pressure Poisson solve of step %" PetscInt_FMT " did not converge: %s after %" PetscInt_FMT
             " iterations (residual %g); check -pressure_ksp_* / -pressure_pc_* or reduce -dt",
             step, KSPConvergedReasons[reason], last_iterations, (double)last_residual);
  // Fix the free constant: zero mean, so that warm starts do not drift.
  PetscCall(MatNullSpaceRemove(nullspace, x));
  total_iterations += last_iterations;
  ++solves;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PressureSolver::SolveExact(Vec b, Vec x) {
  PetscFunctionBeginUser;
  PetscCall(fft_->Solve(b, x));  // b's and x's means removed by the solver
  ++exact_solves;
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
