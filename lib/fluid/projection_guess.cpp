#include "fluid/projection_guess.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <limits>

namespace rf {

ProjectionGuess::~ProjectionGuess() {
  for (Vec &x : slots_) (void)VecDestroy(&x);
  (void)VecDestroy(&ax_);
}

PetscErrorCode ProjectionGuess::Create(Mat A, Vec model, PetscInt size) {
  PetscFunctionBeginUser;
  PetscCheck(slots_.empty(), PETSC_COMM_SELF, PETSC_ERR_ORDER, "ProjectionGuess::Create() called twice");
  A_ = A;
  slots_.assign(size, nullptr);
  for (Vec &x : slots_) PetscCall(VecDuplicate(model, &x));
  if (size > 0) PetscCall(VecDuplicate(model, &ax_));
  gram_.assign(size * size, 0.0);
  chrono_.resize(size);
  dots_.resize(size);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ProjectionGuess::Form(Vec b, Vec x) {
  PetscFunctionBeginUser;
  const PetscInt n = count_;
  if (n == 0) PetscFunctionReturn(PETSC_SUCCESS);
  for (PetscInt k = 0; k < n; ++k) chrono_[k] = slots_[Slot(k)];
  PetscCall(VecMDot(b, n, chrono_.data(), dots_.data()));  // X^T b
  const PetscInt K = Size();
  Eigen::MatrixXd G(n, n);
  Eigen::VectorXd w(n);
  for (PetscInt i = 0; i < n; ++i) {
    w(i) = dots_[i];
    for (PetscInt j = 0; j < n; ++j) G(i, j) = gram_[Slot(i) * K + Slot(j)];
  }
  // G is symmetric positive semi-definite; its eigenvalues below eps times the
  // trace are rounding (nearly collinear levels) and are left out.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(G);
  const Eigen::VectorXd &lam = es.eigenvalues();
  const double floor = std::numeric_limits<double>::epsilon() * std::max(G.trace(), 0.0);
  Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
  for (PetscInt i = 0; i < n; ++i)
    if (lam(i) > floor) {
      const Eigen::VectorXd v = es.eigenvectors().col(i);
      c += v * (v.dot(w) / lam(i));
    }
  for (PetscInt k = 0; k < n; ++k) dots_[k] = c(k);
  PetscCall(VecSet(x, 0.0));
  PetscCall(VecMAXPY(x, n, dots_.data(), chrono_.data()));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ProjectionGuess::Add(Vec x) {
  PetscFunctionBeginUser;
  const PetscInt K = Size();
  if (K == 0) PetscFunctionReturn(PETSC_SUCCESS);
  const PetscInt s = next_;
  PetscCall(VecCopy(x, slots_[s]));
  next_ = (next_ + 1) % K;
  count_ = std::min(count_ + 1, K);
  ++added_;
  // The new row of X^T A X, the dots in chronological order (the newest last).
  PetscCall(MatMult(A_, slots_[s], ax_));
  const PetscInt n = count_;
  for (PetscInt k = 0; k < n; ++k) chrono_[k] = slots_[Slot(k)];
  PetscCall(VecMDot(ax_, n, chrono_.data(), dots_.data()));
  for (PetscInt k = 0; k < n; ++k) {
    const PetscInt t = Slot(k);
    gram_[s * K + t] = gram_[t * K + s] = dots_[k];
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

void ProjectionGuess::Truncate(PetscInt mark) {
  const PetscInt K = Size();
  if (K == 0 || added_ <= mark) return;
  const PetscInt drop = std::min(added_ - mark, count_);
  count_ -= drop;
  next_ = ((next_ - drop) % K + K) % K;
  added_ = mark;
}

std::vector<std::pair<std::string, Vec>> ProjectionGuess::CheckpointVecs(const std::string &name) const {
  std::vector<std::pair<std::string, Vec>> v;
  for (PetscInt k = 0; k < count_; ++k) v.emplace_back(name + "_" + std::to_string(k), slots_[Slot(k)]);
  return v;
}

std::vector<std::string> ProjectionGuess::AllNames(const std::string &name) const {
  std::vector<std::string> v;
  for (PetscInt k = 0; k < Size(); ++k) v.push_back(name + "_" + std::to_string(k));
  return v;
}

void ProjectionGuess::SaveState(const std::string &key, StateBag *bag) const {
  // {K, count, added, then the Gram matrix count x count, oldest first}
  std::vector<double> d = {(double)Size(), (double)count_, (double)added_};
  const PetscInt K = Size();
  for (PetscInt i = 0; i < count_; ++i)
    for (PetscInt j = 0; j < count_; ++j) d.push_back(gram_[Slot(i) * K + Slot(j)]);
  bag->Put(key, d);
}

PetscErrorCode ProjectionGuess::PrepareLoad(MPI_Comm comm, const std::string &key, const StateBag &bag) {
  PetscFunctionBeginUser;
  count_ = next_ = 0;
  const PetscInt K = Size();
  if (K == 0 || !bag.Has(key)) PetscFunctionReturn(PETSC_SUCCESS);
  std::vector<double> d;
  PetscCall(bag.Get(comm, key, &d));
  const PetscInt k = d.size() >= 3 ? (PetscInt)d[0] : -1, n = d.size() >= 3 ? (PetscInt)d[1] : -1;
  // Another -pressure_guess_history, or an entry of another shape: no levels
  // (the next solves start from the pressure itself; the same answer to the
  // solver's tolerance).
  if (k != K || n < 0 || n > K || (PetscInt)d.size() != 3 + n * n) PetscFunctionReturn(PETSC_SUCCESS);
  count_ = n;
  next_ = n % K;
  added_ = (PetscInt)d[2];
  for (PetscInt i = 0; i < n; ++i)
    for (PetscInt j = 0; j < n; ++j) gram_[Slot(i) * K + Slot(j)] = d[3 + i * n + j];
  PetscFunctionReturn(PETSC_SUCCESS);
}

void ProjectionGuess::FinishLoad(const std::vector<std::string> &missing, const std::string &name) {
  for (const std::string &m : missing)
    if (m.rfind(name + "_", 0) == 0) count_ = next_ = 0;
}

PetscErrorCode ProjectionGuess::Rewind(MPI_Comm comm, const std::string &key, const StateBag &bag) {
  PetscFunctionBeginUser;
  if (!bag.Has(key)) PetscFunctionReturn(PETSC_SUCCESS);
  std::vector<double> d;
  PetscCall(bag.Get(comm, key, &d));
  if (d.size() >= 3) Truncate((PetscInt)d[2]);  // {K, count, added, ...}: SaveState()
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
