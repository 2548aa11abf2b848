# Service tests (label service): real blendsim-server, blendsim-worker and blendsim processes
# on 127.0.0.1, one temporary directory and port per test. The benchmark (label bench) measures
# submit and claim throughput and the time from a worker's death to its job running again.
if(NOT TARGET blendsim-worker OR NOT TARGET blendsim_results)
  message(STATUS "tests/service: skipped until blendsim-worker and blendsim_results exist")
  return()
endif()

add_library(blendsim_service_harness STATIC harness.cc)
target_link_libraries(blendsim_service_harness
  PUBLIC blendsim_service_proto blendsim_rpc blendsim_common GTest::gtest absl::strings absl::str_format
  PRIVATE blendsim_warnings)
target_compile_definitions(blendsim_service_harness PRIVATE
  BLENDSIM_SERVER_EXE="$<TARGET_FILE:blendsim-server>"
  BLENDSIM_WORKER_EXE="$<TARGET_FILE:blendsim-worker>"
  BLENDSIM_CLIENT_EXE="$<TARGET_FILE:blendsim>")

blendsim_test(service_test LABELS service TIMEOUT 900
  SOURCES service_test.cc
  DEPS blendsim_service_harness blendsim_results blendsim_rpc blendsim_common)
add_dependencies(service_test blendsim-server blendsim-worker blendsim)

blendsim_test(job_files_test LABELS service TIMEOUT 600
  SOURCES job_files_test.cc
  DEPS blendsim_service_harness blendsim_results blendsim_spec_engine blendsim_blend blendsim_dem
       blendsim_common)
add_dependencies(job_files_test blendsim-server blendsim-worker blendsim)
target_compile_definitions(job_files_test PRIVATE
  BLENDSIM_SERVER_EXE="$<TARGET_FILE:blendsim-server>")

blendsim_test(service_bench LABELS bench TIMEOUT 900
  SOURCES service_bench.cc
  DEPS blendsim_service_harness blendsim_rpc)
add_dependencies(service_bench blendsim-server blendsim-worker blendsim)

blendsim_test(service_tls_test LABELS service TIMEOUT 300
  SOURCES tls_test.cc
  DEPS blendsim_service_harness blendsim_rpc)
add_dependencies(service_tls_test blendsim-server blendsim-worker blendsim)

# Hostile input (docs/service.md, "Threat model"): the real binaries, some started by hand.
blendsim_test(service_security_test LABELS service TIMEOUT 600
  SOURCES security_test.cc
  DEPS blendsim_service_harness blendsim_rpc)
add_dependencies(service_security_test blendsim-server blendsim-worker blendsim)
target_compile_definitions(service_security_test PRIVATE
  BLENDSIM_SERVER_EXE="$<TARGET_FILE:blendsim-server>")

# The token and loopback rules and the CLI's terminal escaping, without processes.
blendsim_test(rpc_address_test LABELS unit
  SOURCES address_test.cc
  DEPS blendsim_rpc blendsim_service_proto blendsim_client_text)

# What a new user meets at the command line (issue 18): series format, JSON, warnings,
# --version, a misspelt command, download defaults.
blendsim_test(service_cli_test LABELS service TIMEOUT 600
  SOURCES cli_test.cc
  DEPS blendsim_service_harness blendsim_common)
add_dependencies(service_cli_test blendsim-server blendsim-worker blendsim)
target_compile_definitions(service_cli_test PRIVATE
  BLENDSIM_SERVER_EXE="$<TARGET_FILE:blendsim-server>"
  BLENDSIM_WORKER_EXE="$<TARGET_FILE:blendsim-worker>"
  BLENDSIM_CLIENT_EXE="$<TARGET_FILE:blendsim>")

# Parent jobs: a sweep's children through server and worker kills, cancel, refusal at submit.
blendsim_test(parent_jobs_test LABELS service TIMEOUT 600
  SOURCES parent_jobs_test.cc
  DEPS blendsim_service_harness)
add_dependencies(parent_jobs_test blendsim-server blendsim-worker blendsim)

blendsim_test(calibration_test LABELS service TIMEOUT 900
  SOURCES calibration_test.cc
  DEPS blendsim_service_harness blendsim_rpc blendsim_common)
add_dependencies(calibration_test blendsim-server blendsim-worker blendsim)

# Studies (issue 21): a scale-up and a virtual DoE through server kills, with their reports.
blendsim_test(study_test LABELS service TIMEOUT 900
  SOURCES study_test.cc
  DEPS blendsim_service_harness blendsim_chromium_test_support blendsim_rpc blendsim_common)
add_dependencies(study_test blendsim-server blendsim-worker blendsim)

# The example studies end to end (about an hour on two cores): label slow.
blendsim_test(study_slow_test LABELS slow TIMEOUT 10800
  SOURCES study_slow_test.cc
  DEPS blendsim_service_harness blendsim_chromium_test_support blendsim_rpc blendsim_common)
add_dependencies(study_slow_test blendsim-server blendsim-worker blendsim)
target_compile_definitions(study_slow_test PRIVATE BLENDSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
