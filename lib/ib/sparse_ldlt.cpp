#include "ib/sparse_ldlt.hpp"

namespace rf {

PetscErrorCode FactorTriplets(MPI_Comm comm, PetscInt n, const std::vector<Eigen::Triplet<double>> &t, int c,
                              const char *what, const char *remedy, std::unique_ptr<SparseLDLT> *solver) {
  PetscFunctionBeginUser;
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  if (!*solver) *solver = std::make_unique<SparseLDLT>();
  // The pattern changes as the points move: analysed again each time.
  (*solver)->compute(A);
  PetscCheck((*solver)->info() == Eigen::Success, comm, kErrRuntime,
             "%s (%s component, %d points) could not be factored: %s", what, c == 0 ? "u" : "v", (int)n, remedy);
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
