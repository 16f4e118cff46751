# The library: everything but main(), grouped by physics (see docs/DESIGN.md).
add_library(retinaflaps_lib STATIC
  core/errors.cpp
  core/log_events.cpp
  core/options_files.cpp
  core/signals.cpp
  core/petsc_util.cpp
  grid/staggered_grid.cpp
  fluid/operators.cpp
  fluid/projection_guess.cpp
  fluid/pressure_solver.cpp
  fluid/row_fft.cpp
  fluid/fft_poisson.cpp
  fluid/fluid_solver.cpp
  io/json.cpp
  io/files.cpp
  io/field_writer.cpp
  run/run_options.cpp
  run/simulation.cpp
  run/setup.cpp
  run/output.cpp
  run/summary.cpp
  run/checkpointing.cpp
  coupling/constraint.cpp
  cases/case.cpp
  cases/taylor_green.cpp
  cases/stokes_layer.cpp
  cases/flap_options.cpp
  cases/filament_cases.cpp
  cases/retina.cpp
  ib/delta_kernel.cpp
  ib/transfer.cpp
  ib/direct_forcing.cpp
  ib/feedback.cpp
  ib/penalty_forcing.cpp
  coupling/coupling.cpp
  coupling/paper_scheme.cpp
  structure/filament.cpp
  structure/filament_system.cpp
  structure/block_tridiagonal.cpp
  body/buckle.cpp
  body/wall.cpp
  physics/parameters.cpp
  io/probes.cpp
  io/checkpoint.cpp
  io/h5_serial.cpp
  ${CMAKE_BINARY_DIR}/generated/git_revision.cpp
)
set_source_files_properties(${CMAKE_BINARY_DIR}/generated/git_revision.cpp PROPERTIES GENERATED TRUE)
add_dependencies(retinaflaps_lib git_revision)
target_include_directories(retinaflaps_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(retinaflaps_lib PUBLIC PkgConfig::PETSC PkgConfig::HDF5MPI MPI::MPI_CXX Eigen3::Eigen)
target_compile_options(retinaflaps_lib PRIVATE -Wall -Wextra -Wno-unused-parameter)
