# blendsim_dem: the DEM engine (contact laws, walls and meshes, neighbour search, integration,
# checkpoints). Depends on blendsim_common, Abseil and OpenMP only (see docs/dem.md).
blendsim_library(blendsim_dem
  SOURCES
    src/backend_registry.cc
    src/checkpoint.cc
    src/chunk_plan.cc
    src/config_validation.cc
    src/cpu_backend.cc
    src/force_pass.cc
    src/contact/batch_kernel.cc
    src/contact/registry.cc
    src/materials.cc
    src/neighbor.cc
    src/physical_state.cc
    src/rebuild.cc
    src/simulation.cc
    src/stl.cc
    src/wall_contacts.cc
    src/wall_geometry.cc
  PUBLIC_DEPS blendsim_common absl::status absl::statusor
  PRIVATE_DEPS OpenMP::OpenMP_CXX absl::strings absl::str_format absl::flat_hash_map
               absl::flat_hash_set)
target_include_directories(blendsim_dem PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# The force loop is the hot path: -O3 regardless of the build type's default.
target_compile_options(blendsim_dem PRIVATE -O3)

# The contact laws' batch kernels, one variant per instruction set
# (src/contact/batch_kernel.h): the same source compiled with each variant's flags into
# differently named functions. The variants link blendsim_flags, not blendsim_warnings:
# -march=native would override their instruction sets. The laws' EvaluateBatch call the
# variant ChooseBatchKernel picks (cpu_supports there checks the same flags as below).
if(NOT CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  message(FATAL_ERROR "blendsim_dem's batch kernel has variants for x86-64 only, "
                      "not ${CMAKE_SYSTEM_PROCESSOR}")
endif()
set(_kernel_flags_Sse2 -march=x86-64)
set(_kernel_flags_Avx2 -march=x86-64 -mavx2 -mfma)
set(_kernel_flags_Avx512 -march=x86-64 -mavx2 -mfma -mavx512f -mavx512cd -mavx512vl -mavx512bw
                         -mavx512dq)
foreach(variant Sse2 Avx2 Avx512)
  set(kernel blendsim_dem_kernel_${variant})
  add_library(${kernel} OBJECT src/contact/batch_kernel_body.cc)
  target_include_directories(${kernel} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src
                                               ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(${kernel} PRIVATE blendsim_flags blendsim_common absl::status
                                          absl::statusor)
  target_compile_definitions(${kernel} PRIVATE BLENDSIM_BATCH_VARIANT=${variant})
  target_compile_options(${kernel} PRIVATE -O3 ${_kernel_flags_${variant}})
  if(BLENDSIM_NATIVE AND NOT BLENDSIM_SANITIZE)
    target_compile_options(${kernel} PRIVATE -mtune=native)
  endif()
  # The kernel passes GCC vector types between its internal functions; GCC warns that their
  # ABI depends on the ISA. None leaves the compilation, so the warning does not apply.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${kernel} PRIVATE -Wno-psabi)
  endif()
  target_sources(blendsim_dem PRIVATE $<TARGET_OBJECTS:${kernel}>)
endforeach()

add_subdirectory(tests)
