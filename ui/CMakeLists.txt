# The Qt Widgets GUI: main window, live plots, parameter editor, device panel.
# Left out with -DRIASMC_BUILD_GUI=OFF (the top-level CMakeLists.txt then skips this folder
# and Qt Widgets/Charts); app/main/ then builds the command line alone (RIASMC_HAVE_GUI=0).
add_library(riasmc_ui STATIC
  series_store.cpp series_store.h
  min_max_decimation.cpp min_max_decimation.h
  plot_view.cpp plot_view_input.cpp plot_view.h axis_ticks.cpp axis_ticks.h
  dashboard.cpp dashboard_overlays.cpp dashboard_readout.cpp dashboard.h dashboard_parts.h
  param_editor.cpp param_editor.h
  device_panel.cpp device_panel.h
  health_panel.cpp health_panel.h
  settings_form.cpp settings_form.h
  plant_form.cpp plant_form.h
  apply_history.cpp apply_history.h
  named_widget.h
  tuning_panel.cpp tuning_panel.h tuning_hooks.cpp
  run_csv.cpp run_csv.h
  app_icon.cpp app_icon.h
  operator_guard.cpp operator_guard.h
  run_panel.cpp run_panel.h
  files_tab.cpp files_tab.h
  run_list.cpp run_list.h
  nonmodal.cpp nonmodal.h
  main_menus.cpp main_menus.h
  plot_setup.cpp plot_setup.h
  main_window.cpp main_window_quit.cpp main_window_files.cpp main_window.h
  gui_main.cpp gui_main.h
)
target_include_directories(riasmc_ui PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(riasmc_ui PUBLIC riasmc_app Qt6::Widgets Qt6::Charts PRIVATE Qt6::SerialPort riasmc_warnings)
# The Tuning tab links to docs/tuning-guide.md: installed beside the program, else (a build
# tree) in the sources.
target_compile_definitions(riasmc_ui PRIVATE RIASMC_DOCS_SOURCE_DIR="${PROJECT_SOURCE_DIR}/docs")
