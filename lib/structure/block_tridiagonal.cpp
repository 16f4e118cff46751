#include "structure/block_tridiagonal.hpp"

#include <cmath>
#include <cstdlib>

namespace rf {

void BlockTridiagonal::Resize(int blocks) {
  lo_.assign(blocks, Block::Zero());
  di_.assign(blocks, Block::Zero());
  up_.assign(blocks, Block::Zero());
  lu_.resize(blocks);
  w_.assign(blocks, Block::Zero());
}

void BlockTridiagonal::SetZero() {
  for (int b = 0; b < Blocks(); ++b) {
    lo_[b].setZero();
    di_[b].setZero();
    up_[b].setZero();
  }
}

void BlockTridiagonal::Add(int row, int col, double v) {
  const int br = row / kBlock, bc = col / kBlock, i = row % kBlock, j = col % kBlock;
  if (bc == br)
    di_[br](i, j) += v;
  else if (bc == br - 1)
    lo_[br](i, j) += v;
  else if (bc == br + 1)
    up_[br](i, j) += v;
  else
    std::abort();  // outside the band: the caller's ordering is wrong
}

bool BlockTridiagonal::Factor() {
  const int n = Blocks();
  Block S = n > 0 ? di_[0] : Block::Zero();
  for (int b = 0; b < n; ++b) {
    if (b > 0) S = di_[b] - lo_[b] * w_[b - 1];
    if (!S.allFinite()) return false;
    lu_[b].compute(S);
    // Singular: a pivot of U negligible against the block's largest entry.
    const double pivot = lu_[b].matrixLU().diagonal().cwiseAbs().minCoeff();
    if (!(pivot > 1e-14 * S.cwiseAbs().maxCoeff())) return false;
    if (b + 1 < n) w_[b] = lu_[b].solve(up_[b]);
  }
  return true;
}

// Forward elimination with the factored diagonal blocks, then back
// substitution; one column (a vector) or many at once.
template <class M>
void BlockTridiagonal::SolveColumns(M *x) const {
  const int n = Blocks();
  M &v = *x;
  for (int b = 0; b < n; ++b) {
    Eigen::Matrix<double, kBlock, M::ColsAtCompileTime> r = v.template middleRows<kBlock>(kBlock * b);
    if (b > 0) r.noalias() -= lo_[b] * v.template middleRows<kBlock>(kBlock * (b - 1));
    v.template middleRows<kBlock>(kBlock * b) = lu_[b].solve(r);
  }
  for (int b = n - 2; b >= 0; --b)
    v.template middleRows<kBlock>(kBlock * b) -= w_[b] * v.template middleRows<kBlock>(kBlock * (b + 1));
}

void BlockTridiagonal::Solve(Eigen::VectorXd *x) const { SolveColumns(x); }

void BlockTridiagonal::Solve(Eigen::MatrixXd *x) const { SolveColumns(x); }

Eigen::SparseMatrix<double> BlockTridiagonal::ToSparse() const {
  std::vector<Eigen::Triplet<double>> t;
  const int n = Blocks();
  auto put = [&](const Block &B, int br, int bc) {
    for (int i = 0; i < kBlock; ++i)
      for (int j = 0; j < kBlock; ++j)
        if (B(i, j) != 0) t.emplace_back(kBlock * br + i, kBlock * bc + j, B(i, j));
  };
  for (int b = 0; b < n; ++b) {
    put(di_[b], b, b);
    if (b > 0) put(lo_[b], b, b - 1);
    if (b + 1 < n) put(up_[b], b, b + 1);
  }
  Eigen::SparseMatrix<double> A(Size(), Size());
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

}  // namespace rf
