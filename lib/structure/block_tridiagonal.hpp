// A block-tridiagonal matrix of 4 x 4 blocks, factored by block elimination
// (block Thomas; each diagonal Schur block inverted by Gauss-Jordan elimination
// with partial pivoting, no pivoting between blocks):
//     S_0 = D_0,  W_b = S_b^{-1} U_b,  S_{b+1} = D_{b+1} - L_{b+1} W_b.
// The consistent flap step's Jacobian (structure/filament_system.hpp) has this
// shape when both flaps are ordered as one chain, base to tip and then tip to
// base, so that the tip spring couples neighbouring blocks only: O(blocks)
// work per factorisation and per solve (a general sparse LU of the same
// matrix cost about 10 times more per step). Entries are set by their global
// row and column, 4 per block.
#pragma once

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <vector>

namespace rf {

class BlockTridiagonal {
 public:
  using Block = Eigen::Matrix4d;
  static constexpr int kBlock = 4;

  // blocks x blocks blocks, every entry zero.
  void Resize(int blocks);
  void SetZero();
  int Blocks() const { return (int)di_.size(); }
  int Size() const { return kBlock * Blocks(); }
  // Adds v to entry (row, col); the entry must lie in the tridiagonal band of
  // blocks (a programming error otherwise: PETSc's error handler is not used
  // here, the matrix is a plain container).
  void Add(int row, int col, double v);
  // Factors in place; false where a diagonal Schur block is singular (a pivot
  // below 1e-14 of its largest entry) or not finite.
  bool Factor();
  // Solves A x = b in place (after Factor()).
  void Solve(Eigen::VectorXd *b) const;
  // The same for every column of B (Size() x K) at once.
  void Solve(Eigen::MatrixXd *B) const;
  // The matrix as assembled (before Factor()), for tests.
  Eigen::SparseMatrix<double> ToSparse() const;

 private:
  template <class M>
  void SolveColumns(M *x) const;  // both Solve()s
  std::vector<Block> lo_, di_, up_;  // lo_[b] couples block b to b - 1, up_[b] to b + 1
  std::vector<Block> inv_;  // S_b^{-1}
  std::vector<Block> w_;  // S_b^{-1} U_b
};

}  // namespace rf
