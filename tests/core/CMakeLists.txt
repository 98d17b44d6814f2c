foreach(t poly diophantine estimator riasmc_controller params metrics reference run_loop minmax_history
    csv_reader csv_format adaptation_health)
  riasmc_add_qtest(tst_${t} SOURCES tst_${t}.cpp LIBS riasmc_core LABELS core)
endforeach()
# Proves that step() never touches the heap: replaces the global operator new.
riasmc_add_qtest(tst_noalloc SOURCES tst_noalloc.cpp LIBS riasmc_core LABELS core)
# Benchmark: ns per step() and per Diophantine solve (label bench; prints, asserts nothing).
add_executable(bench_core bench_core.cpp)
target_link_libraries(bench_core PRIVATE riasmc_core riasmc_warnings)
add_test(NAME bench_core COMMAND bench_core)
set_tests_properties(bench_core PROPERTIES LABELS bench TIMEOUT 300)
# The parameter tables (core/param_table.h) drive validation, JSON, diffs, the engine and the
# editor's form: it follows a row through every consumer, the GUI's editor among them.
if(RIASMC_BUILD_GUI)
  riasmc_add_qtest(tst_param_table SOURCES tst_param_table.cpp LIBS riasmc_ui LABELS core TIMEOUT 60)
endif()
