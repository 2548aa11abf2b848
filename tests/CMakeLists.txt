# Cross-cutting tests. Library unit tests live beside each library (libs/*/tests), service
# tests in tests/service, physics validation in libs/dem/tests (label physics).
find_package(Python3 REQUIRED COMPONENTS Interpreter)

# Includes of the source tree and links of the build's targets (link_graph.txt, written at
# configure time by cmake/BlendsimLinkGraph.cmake).
add_test(NAME layering.tree
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layering.py
                 ${PROJECT_SOURCE_DIR} --links ${PROJECT_BINARY_DIR}/link_graph.txt)
# The check must catch a DEM file that includes gRPC: run it on a bad fixture, expect failure.
add_test(NAME layering.detects_grpc_in_dem
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layering.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/layering/fixture_bad)
# And a server library that links the DEM engine: a bad link graph, expect failure.
add_test(NAME layering.detects_dem_linked_by_server
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layering.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/layering/fixture_bad_links
                 --links ${CMAKE_CURRENT_SOURCE_DIR}/layering/fixture_bad_links/link_graph.txt)
set_tests_properties(layering.detects_grpc_in_dem layering.detects_dem_linked_by_server
                     PROPERTIES WILL_FAIL TRUE)
set_tests_properties(layering.tree layering.detects_grpc_in_dem
                     layering.detects_dem_linked_by_server PROPERTIES LABELS unit)

# Every C++ file is clang-formatted (.clang-format at the root).
find_program(BLENDSIM_CLANG_FORMAT clang-format)
if(NOT BLENDSIM_CLANG_FORMAT)
  message(FATAL_ERROR "blendsim: clang-format not found (test format.tree). Install the Debian "
                      "package 'clang-format' (or run scripts/install-deps.sh).")
endif()
add_test(NAME format.tree
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-format.sh ${BLENDSIM_CLANG_FORMAT}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(format.tree PROPERTIES LABELS unit)

# The Slurm script starts each task's worker with a name of its own.
add_test(NAME deploy.slurm_worker_names
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/slurm_names_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(deploy.slurm_worker_names PROPERTIES LABELS unit)
# `cmake --install` into a temporary prefix; the installed units pass systemd-analyze verify.
add_test(NAME deploy.install
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/install_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(deploy.install PROPERTIES LABELS integration)

add_subdirectory(service)

# The spec reader under libFuzzer (tests/fuzz; clang only, so in a build of its own).
if(BLENDSIM_FUZZ)
  add_subdirectory(fuzz)
endif()
# bench/fuzz_spec.sh configures that build with clang and runs 1e6 inputs (label slow; only
# where clang is installed).
find_program(BLENDSIM_CLANGXX NAMES clang++ clang++-14)
if(BLENDSIM_CLANGXX AND NOT BLENDSIM_FUZZ)
  add_test(NAME fuzz.spec_reader
           COMMAND ${PROJECT_SOURCE_DIR}/bench/fuzz_spec.sh --cxx ${BLENDSIM_CLANGXX}
                   --build ${CMAKE_CURRENT_BINARY_DIR}/fuzz-build
                   --work ${CMAKE_CURRENT_BINARY_DIR}/fuzz_spec)
  set_tests_properties(fuzz.spec_reader PROPERTIES LABELS slow TIMEOUT 3600)
endif()

# The README's demo case through `blendsim run` (minutes): CU falls, Lacey rises. Label slow.
add_test(NAME examples.demo_lab_v_mixes
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/examples/check_demo.py
                 $<TARGET_FILE:blendsim> ${PROJECT_SOURCE_DIR}/examples/demo-lab-v.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/demo-lab-v)
set_tests_properties(examples.demo_lab_v_mixes PROPERTIES LABELS slow TIMEOUT 1800)
# ParaView's own XDMF reader opens the snapshots (skipped without pvpython).
add_test(NAME examples.xdmf_opens_in_paraview
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/examples/check_xdmf_paraview.py
                 $<TARGET_FILE:blendsim> ${CMAKE_CURRENT_SOURCE_DIR}/examples/tiny-drum.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/tiny-drum)
set_tests_properties(examples.xdmf_opens_in_paraview PROPERTIES LABELS slow TIMEOUT 600
                     SKIP_RETURN_CODE 77)
# ParaView's XDMF 3 reader opens a short simulation job's results.xdmf: time steps, particles,
# the paddle mesh wall in its pose at each (seconds; skipped without pvpython).
add_test(NAME xdmf.paraview_reads_posed_vessel
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/xdmf/check_xdmf_reader.py
                 $<TARGET_FILE:blendsim> ${CMAKE_CURRENT_BINARY_DIR}/xdmf-paddle)
set_tests_properties(xdmf.paraview_reads_posed_vessel PROPERTIES LABELS integration TIMEOUT 120
                     SKIP_RETURN_CODE 77)
# The README's quick-start block: every command in it exists with the options it gives, the
# files it names exist, and its seconds-long commands (`run --check`, `admin add-user`) run as
# written. The demo run itself is examples.demo_lab_v_mixes (slow).
add_test(NAME readme.quick_start
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/readme/check_quick_start.py
                 ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(readme.quick_start PROPERTIES LABELS integration TIMEOUT 300)
