# Slurm job arrays with preemption-safe resume (deploy/slurm/), end to end on a single-node Slurm
# started by the test itself (tests/slurm/minicluster.sh). Needs root and Debian's slurmctld,
# slurmd and slurm-client (installed by the test when missing and possible); where Slurm cannot
# run it exits 77 and ctest reports it as skipped, with the reason in its output.
add_test(NAME slurm_array_e2e
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_array_test.sh $<TARGET_FILE:rodd> ${CMAKE_SOURCE_DIR})
set_tests_properties(slurm_array_e2e PROPERTIES
  LABELS "e2e;slurm"
  TIMEOUT 900
  SKIP_RETURN_CODE 77)
