# The SMA rig in simulation: plant physics, baselines, identification; and its benchmark.
foreach(unit sma_plant identification flc_controller pid_controller sma_riasmc)
  riasmc_add_qtest(tst_${unit} SOURCES tst_${unit}.cpp LIBS riasmc_core TIMEOUT 60)
endforeach()
# Calibration and the twin: one fit of 2 x 60 s recordings (about 20 s of CPU).
find_package(NLopt REQUIRED)
riasmc_add_qtest(tst_sma_calibration SOURCES tst_sma_calibration.cpp
  LIBS riasmc_core NLopt::nlopt LABELS sma TIMEOUT 300)

# Benchmark: prints its figures, asserts nothing about time.
add_executable(bench_sma bench_sma.cpp)
target_link_libraries(bench_sma PRIVATE riasmc_core riasmc_warnings)
add_test(NAME bench_sma COMMAND bench_sma)
set_tests_properties(bench_sma PROPERTIES LABELS bench TIMEOUT 60)
