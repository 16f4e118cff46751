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

namespace {

// The flow solver's defaults for every case with a flow: the pressure solver
// tuned for this 2-D stretched problem (docs/PERFORMANCE.md: CG on the
// unpreconditioned residual, rtol 1e-6, one BoomerAMG V-cycle with HMIS
// coarsening, ext+i interpolation truncated to 4 entries, Jacobi smoothing;
// the hypre settings only where the preconditioner is hypre's) and a
// progress line every 200 steps.
std::vector<OptionDefault> FlowDefaults() {
  std::vector<OptionDefault> d = {{"-pressure_ksp_type", "cg"},
                                  {"-pressure_ksp_norm_type", "unpreconditioned"},
                                  {"-pressure_ksp_rtol", "1e-6"},
                                  {"-pressure_ksp_atol", "1e-12"},
                                  {"-pressure_ksp_max_it", "200"},
                                  {"-run_monitor_interval", "200"}};
  char pc[64] = "hypre";
  PetscBool set = PETSC_FALSE;
  (void)PetscOptionsGetString(nullptr, nullptr, "-pressure_pc_type", pc, sizeof pc, &set);
  if (std::string(pc) == "hypre") {
    const std::vector<OptionDefault> amg = {{"-pressure_pc_type", "hypre"},
                                            {"-pressure_pc_hypre_type", "boomeramg"},
                                            {"-pressure_pc_hypre_boomeramg_coarsen_type", "HMIS"},
                                            {"-pressure_pc_hypre_boomeramg_interp_type", "ext+i"},
                                            {"-pressure_pc_hypre_boomeramg_P_max", "4"},
                                            {"-pressure_pc_hypre_boomeramg_relax_type_all", "Jacobi"},
                                            {"-pressure_pc_hypre_boomeramg_relax_type_coarse", "Jacobi"}};
    d.insert(d.end(), amg.begin(), amg.end());
  }
  return d;
}

PetscErrorCode ApplyCaseDefaults(const Case &c, PetscInt *applied) {
  PetscFunctionBeginUser;
  *applied = 0;
  std::vector<OptionDefault> all = c.DefaultOptions();
  if (c.HasFluid()) {
    const std::vector<OptionDefault> flow = FlowDefaults();
    all.insert(all.end(), flow.begin(), flow.end());
  }
  for (const OptionDefault &d : all) {
    PetscBool has = PETSC_FALSE;
    PetscCall(PetscOptionsHasName(nullptr, nullptr, d.name.c_str(), &has));
    for (const std::string &u : d.unless) {
      PetscBool other = PETSC_FALSE;
      PetscCall(PetscOptionsHasName(nullptr, nullptr, u.c_str(), &other));
      has = has || other ? PETSC_TRUE : PETSC_FALSE;
    }
    if (has) continue;
    PetscCall(PetscOptionsSetValue(nullptr, d.name.c_str(), d.value.c_str()));
    ++*applied;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace

PetscErrorCode CreateCaseFromOptions(MPI_Comm comm, const std::string &default_name, std::unique_ptr<Case> *c) {
  PetscFunctionBeginUser;
  char buf[256];
  PetscBool set = PETSC_FALSE;
  PetscCall(PetscOptionsGetString(nullptr, nullptr, "-case", buf, sizeof buf, &set));
  const std::string name = set ? std::string(buf) : default_name;
  PetscCall(CreateCase(comm, name, c));
  PetscInt applied;
  PetscCall(ApplyCaseDefaults(**c, &applied));
  PetscCall(PetscInfo(nullptr, "case '%s': %d of its defaults applied\n", name.c_str(), (int)applied));
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
