# Runs one JobSpec on the engine: shared by `blendsim run` and the worker.
blendsim_library(blendsim_runner
  SOURCES src/runner.cc src/job_run.cc src/job_kinds.cc src/simulation_kind.cc
          src/blending_kind.cc src/blending_figures.cc src/vessel_charge.cc
          src/drum_test_kind.cc src/heap_test_kind.cc src/ft4_test_kind.cc
          src/tapped_density_kind.cc src/cylinder_bed.cc src/probe.cc
  PUBLIC_DEPS blendsim_proto blendsim_spec blendsim_results absl::status absl::statusor
  PRIVATE_DEPS blendsim_spec_engine blendsim_dem blendsim_blend blendsim_bulk blendsim_results blendsim_figures
               blendsim_common absl::strings absl::str_format)

blendsim_test(runner_test LABELS integration
  SOURCES tests/runner_test.cc
  DEPS blendsim_runner blendsim_spec blendsim_results)

# The FT4 and tapped-density bulk tests on small beds of soft grains (docs/bulk-tests.md): the
# blade's helix in the engine, the BFE against static friction, taps against friction. Whole
# jobs (about 40 s in all), like runner_test: integration, not in the sanitizer pass.
blendsim_test(runner_bulk_kinds_test LABELS integration TIMEOUT 600
  SOURCES tests/ft4_test_kind_test.cc tests/tapped_density_kind_test.cc
  DEPS blendsim_runner blendsim_spec blendsim_results)

# The figures of a blending job (content_cu.png, lacey.png, bed_T<i>.png), decoded with libpng:
# a fresh run and a resumed one on the small drum. Whole jobs, like runner_test: integration.
blendsim_test(runner_figures_test LABELS integration
  SOURCES tests/blending_figures_test.cc
  DEPS blendsim_runner blendsim_spec PNG::PNG)
