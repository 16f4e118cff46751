#include "cases/case.hpp"

#include "cases/stokes_layer.hpp"
#include "cases/taylor_green.hpp"

namespace rf {

const std::vector<CaseInfo> &CaseRegistry() {
  static const std::vector<CaseInfo> cases = {
      {"taylor_green", "Taylor-Green vortex between free-slip walls (flow-solver verification)",
       [] { return std::unique_ptr<Case>(new TaylorGreenCase()); }},
      {"stokes_layer", "Stokes' second problem: the flat wall oscillating under fluid at rest (wall IB verification)",
       [] { return std::unique_ptr<Case>(new StokesLayerCase()); }},
  };
  return cases;
}

PetscErrorCode CreateCase(MPI_Comm comm, const std::string &name, std::unique_ptr<Case> *c) {
  PetscFunctionBeginUser;
  std::vector<std::string> names;
  for (const CaseInfo &info : CaseRegistry()) {
    if (info.name == name) {
      *c = info.create();
      PetscFunctionReturn(PETSC_SUCCESS);
    }
    names.push_back(info.name);
  }
  SETERRQ(comm, kErrInput, "unknown -case '%s'; valid cases: %s", name.c_str(), Join(names).c_str());
}

}  // namespace rf
