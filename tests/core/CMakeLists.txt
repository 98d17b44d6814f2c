foreach(t poly diophantine estimator riasmc_controller params metrics reference run_loop)
  riasmc_add_qtest(tst_${t} SOURCES tst_${t}.cpp LIBS riasmc_core LABELS core)
endforeach()
# Proves that step() never touches the heap: replaces the global operator new.
riasmc_add_qtest(tst_noalloc SOURCES tst_noalloc.cpp LIBS riasmc_core LABELS core)
