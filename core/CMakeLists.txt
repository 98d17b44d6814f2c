# The maths and the loop: C++17 + Eigen, no Qt. The plants (the paper's Section V example and
# the simulated SMA rig), the controllers (RIASMC and the FLC and PID baselines) and ARX
# identification (paper Section VI).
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
  paired_stats.cpp paired_stats.h
  run_loop.cpp run_loop.h
  csv_format.cpp csv_format.h
  csv_reader.cpp csv_reader.h
  plant_factory.cpp plant_factory.h
  sma_plant.cpp sma_plant.h
  flc_controller.cpp flc_controller.h
  pid_controller.cpp pid_controller.h
  identification.cpp identification.h
  sma_calibration.cpp sma_calibration.h excitation_controller.h
  sma_twin.cpp sma_twin.h
  minmax_history.h spsc_ring.h timing_stats.h
  controller.h baseline_controller.h plant.h sample.h cli_args.h
  setting_spec.cpp setting_spec.h plant_schema.cpp plant_schema.h plant_table.cpp plant_table.h
  option_set.cpp option_set.h
  adaptation_health.cpp adaptation_health.h sample_monitor.h
)
target_include_directories(riasmc_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(riasmc_core PUBLIC Eigen3::Eigen PRIVATE riasmc_warnings)
# {fmt}: the shortest round-trip digits of the CSV writer (Dragonbox).
find_package(fmt REQUIRED)
target_link_libraries(riasmc_core PRIVATE fmt::fmt)
find_package(Threads REQUIRED)
target_link_libraries(riasmc_core PUBLIC Threads::Threads)

