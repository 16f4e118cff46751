// Initial guesses for a sequence of solves A x^n = b^n with one symmetric
// positive semi-definite A and slowly changing right sides (the pressure
// Poisson problem of successive steps): the projection of the new solution
// onto the span of the last K solutions in the A-norm,
//     x0 = X c,   (X^T A X) c = X^T b,        X = [x^{n-K}, ..., x^{n-1}],
// the element of that span closest to A^{-1} b in the A-norm (Fischer 1998,
// "Projection techniques for iterative solution of Ax = b with successive
// right-hand sides", Comput. Methods Appl. Mech. Engrg. 163, 193-204,
// doi:10.1016/S0045-7825(98)00012-7; PETSc's KSPGUESSPOD forms the same
// Galerkin projection up to its truncation, without a checkpoint: docs/notebook/
// 2026-12-24-pressure-guess.md). The span holds every polynomial extrapolation of
// the last levels (2 x^n - x^{n-1}, 3 x^n - 3 x^{n-1} + x^{n-2}, ...), so the
// guess is at least as close in the A-norm as any of them. Per solve: the K
// dot products X^T b and one combination of K vectors for the guess, one
// product A x and K dot products for the new row of the Gram matrix
// X^T A X after it. The small system is solved through the Gram matrix's
// eigen-decomposition, without the directions whose eigenvalues are below
// machine epsilon times its trace (the levels are nearly collinear).
//
// The dot products are taken in chronological order whatever the ring's
// slots, and the Gram matrix is kept, so that a run continued from a
// checkpoint (which stores the levels, oldest first, and the Gram matrix)
// forms bitwise the same guesses as the run that wrote it.
#pragma once

#include <petscksp.h>

#include <string>
#include <utility>
#include <vector>

#include "io/checkpoint.hpp"

namespace rf {

class ProjectionGuess {
 public:
  ProjectionGuess() = default;
  ProjectionGuess(const ProjectionGuess &) = delete;
  ProjectionGuess &operator=(const ProjectionGuess &) = delete;
  ~ProjectionGuess();

  // A: the operator (kept, not owned); model: a vector of its layout; size K:
  // the levels kept (0: none, Form() leaves x as it is).
  PetscErrorCode Create(Mat A, Vec model, PetscInt size);
  PetscInt Size() const { return (PetscInt)slots_.size(); }
  PetscInt Count() const { return count_; }

  // x = the projection of A^{-1} b onto the levels kept; with none kept x is
  // left as it is (the caller's guess). b's component along A's null space
  // (the constants) does not matter: the levels have zero mean.
  PetscErrorCode Form(Vec b, Vec x);
  // Adds x, a solution (zero mean), as the newest level; the oldest is
  // dropped when K are kept.
  PetscErrorCode Add(Vec x);
  // Forgets every level.
  void Clear() { count_ = 0; }
  // Levels added so far (a retried step's start records it; Truncate()).
  PetscInt Added() const { return added_; }
  // Forgets the levels added since Added() returned `mark` (a retried step:
  // its failed attempt's solutions; those they displaced are gone as well).
  void Truncate(PetscInt mark);

  // Checkpoint: the levels, oldest first, as name_0, name_1, ...; the count
  // and the Gram matrix in the bag under `key`.
  std::vector<std::pair<std::string, Vec>> CheckpointVecs(const std::string &name) const;
  // Every name CheckpointVecs could return (for reading: the missing ones are
  // optional; an older checkpoint has none).
  std::vector<std::string> AllNames(const std::string &name) const;
  void SaveState(const std::string &key, StateBag *bag) const;
  // After the levels were read into the vectors CheckpointVecs(name) returns
  // for the count LoadState() first sets: call PrepareLoad(), read, then
  // FinishLoad(). A checkpoint without the entry or with another K: no levels.
  PetscErrorCode PrepareLoad(MPI_Comm comm, const std::string &key, const StateBag &bag);
  void FinishLoad(const std::vector<std::string> &missing, const std::string &name);
  // A retried step's start, from the bag SaveState() wrote there: Truncate()
  // to the levels added by then (after PrepareLoad() nothing was added since).
  PetscErrorCode Rewind(MPI_Comm comm, const std::string &key, const StateBag &bag);

 private:
  // The slot of the k-th oldest level (k = 0 the oldest).
  PetscInt Slot(PetscInt k) const {
    const PetscInt K = Size();
    return ((next_ - count_ + k) % K + K) % K;
  }
  Mat A_ = nullptr;
  std::vector<Vec> slots_;      // the ring of levels
  std::vector<double> gram_;    // K x K by slot: gram_[s * K + t] = x_s^T A x_t
  PetscInt next_ = 0;           // the slot the next level goes to
  PetscInt count_ = 0;          // levels kept
  PetscInt added_ = 0;          // levels added in all
  Vec ax_ = nullptr;            // A x of the level being added
  std::vector<Vec> chrono_;     // scratch: the levels oldest first
  std::vector<PetscScalar> dots_;
};

}  // namespace rf
