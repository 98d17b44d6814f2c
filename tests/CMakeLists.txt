# QtTest suites mirroring the source folders, and the benchmarks (label "bench").
foreach(area app core devices engine ethercat package serial sma)
  add_subdirectory(${area})
endforeach()
if(RIASMC_BUILD_GUI)
  add_subdirectory(ui)
endif()
