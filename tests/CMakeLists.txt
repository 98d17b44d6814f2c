# QtTest suites mirroring the source folders, and the benchmarks (label "bench").
foreach(area app core devices engine ethercat package serial sma)
  add_subdirectory(${area})
endforeach()
if(RIASMC_BUILD_GUI)
  add_subdirectory(ui)
endif()

# The layers of the README's Layout, checked on the sources (no build needed).
add_test(NAME tst_layers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.sh
  ${PROJECT_SOURCE_DIR})
set_tests_properties(tst_layers PROPERTIES LABELS "core" TIMEOUT 60)
