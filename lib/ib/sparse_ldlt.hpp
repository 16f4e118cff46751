// The sparse symmetric solves of the forcings (ib/joint_forcing.hpp,
// ib/penalty_forcing.hpp): a matrix assembled from triplets (duplicates
// summed) and factored by Eigen's LDL^T, replicated on every rank.
#pragma once

#include <Eigen/SparseCholesky>
#include <memory>
#include <vector>

#include "core/petsc_util.hpp"

namespace rf {

using SparseLDLT = Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>;

// Assembles the n x n matrix of t and factors it into *solver (created if
// null). A failed factorisation is an error that names the matrix (what, with
// the velocity component c: 0 u, 1 v) and the remedy.
PetscErrorCode FactorTriplets(MPI_Comm comm, PetscInt n, const std::vector<Eigen::Triplet<double>> &t, int c,
                              const char *what, const char *remedy, std::unique_ptr<SparseLDLT> *solver);

}  // namespace rf
