# The simulated SMA rig, the FLC and PID baselines and ARX identification (paper Section VI),
# added to the Qt-free core library. Included from core/CMakeLists.txt.
target_sources(riasmc_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/sma_plant.cpp ${CMAKE_CURRENT_LIST_DIR}/sma_plant.h
  ${CMAKE_CURRENT_LIST_DIR}/flc_controller.cpp ${CMAKE_CURRENT_LIST_DIR}/flc_controller.h
  ${CMAKE_CURRENT_LIST_DIR}/pid_controller.cpp ${CMAKE_CURRENT_LIST_DIR}/pid_controller.h
  ${CMAKE_CURRENT_LIST_DIR}/identification.cpp ${CMAKE_CURRENT_LIST_DIR}/identification.h
)
