# The maths and the loop: C++17 + Eigen, no Qt.
add_library(riasmc_core STATIC
  poly.cpp poly.h
  diophantine.cpp diophantine.h
  deadzone_estimator.cpp deadzone_estimator.h
  riasmc_controller.cpp riasmc_controller.h
  params.cpp params.h
  param_table.cpp param_table.h
  section5_plant.cpp section5_plant.h
  reference.cpp reference.h
  metrics.cpp metrics.h
  run_loop.cpp run_loop.h
  csv_format.cpp csv_format.h
  minmax_history.h spsc_ring.h timing_stats.h
  controller.h plant.h sample.h cli_args.h
)
target_include_directories(riasmc_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(riasmc_core PUBLIC Eigen3::Eigen PRIVATE riasmc_warnings)
find_package(Threads REQUIRED)
target_link_libraries(riasmc_core PUBLIC Threads::Threads)

# The SMA rig model, the baselines and identification (issue 3) add their sources here.
if(NOT sma IN_LIST RIASMC_EXCLUDE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sma.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/sma.cmake)
  target_compile_definitions(riasmc_core PUBLIC RIASMC_HAVE_SMA=1)
else()
  target_compile_definitions(riasmc_core PUBLIC RIASMC_HAVE_SMA=0)
endif()
