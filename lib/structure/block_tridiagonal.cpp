#include "structure/block_tridiagonal.hpp"

#include <cmath>
#include <cstdlib>
#include <utility>

namespace rf {

void BlockTridiagonal::Resize(int blocks) {
  lo_.assign(blocks, Block::Zero());
  di_.assign(blocks, Block::Zero());
  up_.assign(blocks, Block::Zero());
  inv_.assign(blocks, Block::Zero());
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

namespace {
// A^{-1} by Gauss-Jordan elimination with partial pivoting (4 x 4, loops of
// fixed length); false where a pivot is negligible against A's largest
// entry (1e-14: singular) or A is not finite.
bool Invert(const BlockTridiagonal::Block &A, BlockTridiagonal::Block *inv) {
  constexpr int n = BlockTridiagonal::kBlock;
  if (!A.allFinite()) return false;
  const double small = 1e-14 * A.cwiseAbs().maxCoeff();
  double a[n][2 * n];
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      a[i][j] = A(i, j);
      a[i][n + j] = i == j ? 1.0 : 0.0;
    }
  for (int c = 0; c < n; ++c) {
    int p = c;
    for (int i = c + 1; i < n; ++i)
      if (std::fabs(a[i][c]) > std::fabs(a[p][c])) p = i;
    if (!(std::fabs(a[p][c]) > small)) return false;
    if (p != c)
      for (int j = 0; j < 2 * n; ++j) std::swap(a[p][j], a[c][j]);
    const double r = 1.0 / a[c][c];
    for (int j = 0; j < 2 * n; ++j) a[c][j] *= r;
    for (int i = 0; i < n; ++i) {
      if (i == c) continue;
      const double f = a[i][c];
      for (int j = 0; j < 2 * n; ++j) a[i][j] -= f * a[c][j];
    }
  }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) (*inv)(i, j) = a[i][n + j];
  return true;
}
}  // namespace

bool BlockTridiagonal::Factor() {
  const int n = Blocks();
  Block S = n > 0 ? di_[0] : Block::Zero();
  for (int b = 0; b < n; ++b) {
    if (b > 0) S = di_[b] - lo_[b] * w_[b - 1];
    // The block's inverse (Invert): the solves below are then 4 x 4
    // products (Eigen's LU of a 4 x 4 block and its triangular solves take
    // their general paths; by perf the factorisation and the solves were
    // 7.7 % of the production case's step on 1 rank).
    if (!Invert(S, &inv_[b])) return false;
    if (b + 1 < n) w_[b].noalias() = inv_[b] * up_[b];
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
    v.template middleRows<kBlock>(kBlock * b).noalias() = inv_[b] * r;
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
