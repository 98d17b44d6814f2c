# The maths and the loop: C++17 + Eigen, no Qt.
add_library(riasmc_core STATIC
  poly.cpp poly.h
  diophantine.cpp diophantine.h
  deadzone_estimator.cpp deadzone_estimator.h
  riasmc_controller.cpp riasmc_controller.h
  params.cpp params.h
  section5_plant.cpp section5_plant.h
  reference.cpp reference.h
  metrics.cpp metrics.h
  run_loop.cpp run_loop.h
  csv_format.cpp csv_format.h
  minmax_history.h
  controller.h plant.h sample.h cli_args.h
  setting_spec.h plant_schema.cpp plant_schema.h
)
target_include_directories(riasmc_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(riasmc_core PUBLIC Eigen3::Eigen PRIVATE riasmc_warnings)
find_package(Threads REQUIRED)
target_link_libraries(riasmc_core PUBLIC Threads::Threads)

# The control engine: the loop on its own thread with mailbox, safety layer, watchdog,
# telemetry rings, and the crash-safe recorder. Qt-free; uses the device interface.
add_library(riasmc_engine STATIC
  engine.cpp engine.h
  device_io.cpp device_io.h
  recorder.cpp recorder.h
  udp_stream.cpp udp_stream.h
  spsc_ring.h timing_stats.h
)
target_link_libraries(riasmc_engine PUBLIC riasmc_core riasmc_device PRIVATE riasmc_warnings)

# The SMA rig model, the baselines and identification (issue 3) add their sources here.
if(NOT sma IN_LIST RIASMC_EXCLUDE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sma.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/sma.cmake)
  target_compile_definitions(riasmc_core PUBLIC RIASMC_HAVE_SMA=1)
else()
  target_compile_definitions(riasmc_core PUBLIC RIASMC_HAVE_SMA=0)
endif()
