# vergence_cli: the command line and the analysis commands (maps, bounds, margins, servo,
# validate, batch): no Ceres, no OpenCV. vergence_cli_calibration: calibrate, simulate-log,
# track-markers, reproduce and convert, loaded by the command line when it needs them (run.cc). The
# binary is main.cc alone.
add_library(vergence_cli SHARED run.cc cli_common.cc map_args.cc command_tree.cc
            cmd_stability_map.cc cmd_accuracy_map.cc cmd_compare_bounds.cc cmd_gain_bounds.cc cmd_margin.cc
            cmd_servo.cc cmd_validate.cc cmd_batch.cc cmd_identify_loop.cc)
target_link_libraries(vergence_cli PUBLIC CLI11::CLI11 vergence_plugins vergence_batch vergence_report vergence_sim
                      vergence_identify vergence_stability vergence_io vergence_util)

add_library(vergence_cli_calibration SHARED calibration_commands.cc cmd_calibrate.cc
            cmd_simulate_log.cc cmd_plan_calibration.cc cmd_track_markers.cc cmd_reproduce.cc
            cmd_convert.cc rig_output.cc cmd_import_recording.cc cmd_board.cc)
target_link_libraries(vergence_cli_calibration PRIVATE vergence_cli vergence_paper
                      vergence_calibration vergence_planning vergence_evidence vergence_calibration_report vergence_interop vergence_io
                      vergence_recording vergence_board
                      vergence_util)

add_executable(vergence main.cc)
target_link_libraries(vergence PRIVATE vergence_cli vergence_plugins)
# The libraries loaded on use are built with the binary.
add_dependencies(vergence vergence_cli_calibration vergence_render vergence_sim_images
                 vergence_interop)
install(TARGETS vergence vergence_cli vergence_cli_calibration
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
