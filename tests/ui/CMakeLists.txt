# GUI tests (offscreen) and the GUI benchmarks (tests/CMakeLists.txt adds this folder with
# the GUI only).
riasmc_add_qtest(tst_main_window SOURCES tst_main_window.cpp LIBS riasmc_ui Qt6::Network LABELS ui
  TIMEOUT 120)
add_dependencies(tst_main_window riasmc-tuner)
# The device-fault test's fake backend (tests/devices), the hardware backends in the device
# panel (and a serial hang-up against the simulator).
add_dependencies(tst_main_window riasmc_device_sim riasmc_test_fake_plugin riasmc_device_serial
  riasmc-serial-sim riasmc_device_ethercat)

riasmc_add_qtest(tst_plot_widgets SOURCES tst_plot_widgets.cpp LIBS riasmc_ui LABELS ui TIMEOUT 60)

riasmc_add_qtest(bench_dashboard SOURCES bench_dashboard.cpp LIBS riasmc_ui LABELS bench TIMEOUT 300)
riasmc_add_qtest(bench_gui_latency SOURCES bench_gui_latency.cpp LIBS riasmc_ui LABELS bench TIMEOUT 300)
add_dependencies(bench_gui_latency riasmc_device_sim)
# The bounded GUI history and its 8 h benchmark.
riasmc_add_qtest(tst_series_store SOURCES tst_series_store.cpp LIBS riasmc_ui LABELS ui TIMEOUT 120)
add_dependencies(tst_series_store riasmc_device_sim) # a real run of the simulated rig
riasmc_add_qtest(bench_series_store SOURCES bench_series_store.cpp LIBS riasmc_ui LABELS bench TIMEOUT 600)
riasmc_add_qtest(bench_gui_session SOURCES bench_gui_session.cpp LIBS riasmc_ui LABELS bench TIMEOUT 900)

# The GUI on a real rig (E-STOP in every state, no wheel edits, truthful screens).
riasmc_add_qtest(tst_scan_bus SOURCES tst_scan_bus.cpp LIBS riasmc_ui riasmc_ethercat_sim LABELS "ui;ethercat"
  TIMEOUT 60)
add_dependencies(tst_scan_bus riasmc_device_ethercat)
riasmc_add_qtest(tst_gui_rig SOURCES tst_gui_rig.cpp LIBS riasmc_ui Qt6::SerialPort LABELS ui TIMEOUT 180)
add_dependencies(tst_gui_rig riasmc_device_sim riasmc_test_fake_plugin riasmc_device_serial
  riasmc_device_ethercat)

# The Tuning tab (a real search, the Pareto scatter, Load into editor, undo).
riasmc_add_qtest(tst_tuning_panel SOURCES tst_tuning_panel.cpp LIBS riasmc_ui LABELS ui TIMEOUT 400)
add_dependencies(tst_tuning_panel riasmc_device_sim riasmc_test_fake_plugin)

# The simulated plant's form from the plant's schema.
riasmc_add_qtest(tst_plant_form SOURCES tst_plant_form.cpp LIBS riasmc_ui riasmc_sim LABELS ui TIMEOUT 120)
add_dependencies(tst_plant_form riasmc_device_sim)

# The GUI without friction: the quit question, live zoom, aligned axes, the preset and overlay
# dialogs, PNG titles, no clipping, readable tuned values, the Γ row, the window title.
# The Health tab driven by clicks on real runs (constant reference, set-point, baseline).
riasmc_add_qtest(tst_health_view SOURCES tst_health_view.cpp LIBS riasmc_ui LABELS ui TIMEOUT 180)
add_dependencies(tst_health_view riasmc_device_sim)
riasmc_add_qtest(tst_gui_friction SOURCES tst_gui_friction.cpp LIBS riasmc_ui LABELS ui TIMEOUT 180)
add_dependencies(tst_gui_friction riasmc_device_sim riasmc_test_fake_plugin)

# The GUI's safety: E-STOP latched in every state, a reset that starts nothing, questions
# bound to their run, screens that follow the loop, records that say what happened.
riasmc_add_qtest(tst_gui_safety SOURCES tst_gui_safety.cpp LIBS riasmc_ui LABELS ui TIMEOUT 400)
add_dependencies(tst_gui_safety riasmc_device_sim riasmc_test_fake_plugin riasmc_device_serial
  riasmc-serial-sim riasmc_device_ethercat riasmc-ethercat-sim)
