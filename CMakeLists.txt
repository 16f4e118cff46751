cmake_minimum_required(VERSION 3.18)
project(retinaflaps VERSION 0.1.0 LANGUAGES C CXX)

# A computational model of detached retinal flaps in liquefied vitreous
# (Kheirandish et al. 2022). See README.md and docs/.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "" FORCE)

# ---------------------------------------------------------------- dependencies
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)

# PETSc 3.18 through pkg-config. Debian ships PETSc.pc under PETSC_DIR; make it
# visible when the user has not put it on PKG_CONFIG_PATH already.
set(_petsc_dirs "$ENV{PETSC_DIR}" "/usr/lib/petsc" "/usr/lib/petscdir/petsc3.18/x86_64-linux-gnu-real")
foreach(_d IN LISTS _petsc_dirs)
  if(_d AND EXISTS "${_d}/lib/pkgconfig/PETSc.pc")
    set(ENV{PKG_CONFIG_PATH} "${_d}/lib/pkgconfig:$ENV{PKG_CONFIG_PATH}")
  endif()
endforeach()
pkg_search_module(PETSC IMPORTED_TARGET PETSc petsc)
if(NOT PETSC_FOUND)
  message(FATAL_ERROR
    "PETSc was not found through pkg-config (module PETSc or petsc).\n"
    "On Debian 12 install it with: apt-get install petsc-dev  (or run scripts/setup-debian.sh),\n"
    "or point PKG_CONFIG_PATH at the directory holding PETSc.pc.")
endif()
if(PETSC_VERSION VERSION_LESS 3.18 OR PETSC_VERSION VERSION_GREATER_EQUAL 3.19)
  message(WARNING "retinaflaps is developed against PETSc 3.18; found ${PETSC_VERSION}.")
endif()

# petscviewerhdf5.h needs HDF5's headers, which PETSc.pc does not carry.
pkg_search_module(HDF5MPI IMPORTED_TARGET hdf5-openmpi hdf5-mpi)
if(NOT HDF5MPI_FOUND)
  message(FATAL_ERROR
    "The MPI build of HDF5 was not found (pkg-config module hdf5-openmpi).\n"
    "On Debian 12: apt-get install libhdf5-openmpi-dev")
endif()

# PETSc must have been built with hypre (BoomerAMG for the pressure Poisson
# problem) and HDF5 (field output). Check its configuration header.
find_file(PETSC_CONF_H petscconf.h PATHS ${PETSC_INCLUDE_DIRS} NO_DEFAULT_PATH)
if(NOT PETSC_CONF_H)
  message(FATAL_ERROR "petscconf.h not found in ${PETSC_INCLUDE_DIRS}")
endif()
file(READ "${PETSC_CONF_H}" _petscconf)
foreach(_feature HYPRE HDF5)
  if(NOT _petscconf MATCHES "#define PETSC_HAVE_${_feature} 1")
    message(FATAL_ERROR
      "The PETSc found at ${PETSC_CONF_H} was built without ${_feature}; "
      "retinaflaps needs a PETSc with hypre and HDF5 (Debian's petsc-dev has both).")
  endif()
endforeach()
message(STATUS "PETSc ${PETSC_VERSION} with hypre and HDF5: ${PETSC_CONF_H}")

# ---------------------------------------------------------------- git revision
# Regenerated at every build, rewritten only when the revision changes.
add_custom_target(git_revision ALL
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/git_revision.cpp
          -P ${CMAKE_SOURCE_DIR}/cmake/GitRevision.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/git_revision.cpp
  COMMENT "Recording the git revision")

add_subdirectory(lib)
add_subdirectory(app)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
