#include "cases/case.hpp"

#include "cases/filament_cases.hpp"
#include "cases/retina.hpp"
#include "cases/stokes_layer.hpp"
#include "cases/taylor_green.hpp"

namespace rf {

const std::vector<CaseInfo> &CaseRegistry() {
  static const std::vector<CaseInfo> cases = {
      {"retina", "two retinal flaps clamped to the oscillating eye wall over a scleral buckle (the study)",
       [] { return std::unique_ptr<Case>(new RetinaCase()); }},
      {"taylor_green", "Taylor-Green vortex between free-slip walls (flow-solver verification)",
       [] { return std::unique_ptr<Case>(new TaylorGreenCase()); }},
      {"stokes_layer", "Stokes' second problem: the flat wall oscillating under fluid at rest (wall IB verification)",
       [] { return std::unique_ptr<Case>(new StokesLayerCase()); }},
      {"cantilever", "a flap without fluid, clamped horizontally: first-mode vibration, static deflection",
       [] { return std::unique_ptr<Case>(new FilamentCase(false)); }},
      {"hanging_chain", "a hinged flap without fluid swinging under gravity (Huang et al. 2007)",
       [] { return std::unique_ptr<Case>(new FilamentCase(true)); }},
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
