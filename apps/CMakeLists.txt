add_executable(vergence main.cc cli_common.cc map_args.cc cmd_stability_map.cc cmd_compare_bounds.cc cmd_gain_bounds.cc cmd_margin.cc cmd_servo.cc cmd_validate.cc
               cmd_reproduce.cc)
target_sources(vergence PRIVATE cmd_calibrate.cc cmd_simulate_log.cc cmd_track_markers.cc)
target_sources(vergence PRIVATE cmd_batch.cc command_tree.cc)
target_link_libraries(vergence PRIVATE vergence_batch vergence_paper vergence_sim)
target_link_libraries(vergence PRIVATE vergence_calibration)
target_link_libraries(vergence PRIVATE vergence_stability vergence_report vergence_io
                      CLI11::CLI11)
