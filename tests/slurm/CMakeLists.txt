# The shipped scripts/slurm/*.sbatch on a real, private one-node Slurm cluster that each test starts
# and stops itself (cluster.sh; needs root and the slurm-wlm, munge and MPI packages of
# scripts/setup). One ctest test per case of slurm_test.sh; RESOURCE_LOCK keeps them one at a time
# (each cluster offers the machine's 2 CPUs).
if(SHC_WITH_MPI)
  foreach(case sbatch requeue preempt badinput array)
    add_test(NAME slurm_${case}_test
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh ${case} $<TARGET_FILE:shc> ${PROJECT_SOURCE_DIR})
    set_tests_properties(slurm_${case}_test PROPERTIES LABELS slurm TIMEOUT 420 RESOURCE_LOCK slurm_cluster
                         ENVIRONMENT "OPENBLAS_NUM_THREADS=1")
  endforeach()
endif()
