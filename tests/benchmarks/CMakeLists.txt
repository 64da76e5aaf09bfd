add_executable(bench_stability_map map_benchmark.cc)
target_link_libraries(bench_stability_map PRIVATE vergence_stability vergence_report vergence_testing benchmark::benchmark)
add_executable(bench_calibration calibration_benchmark.cc)
target_link_libraries(bench_calibration PRIVATE vergence_calibration vergence_testing benchmark::benchmark)
add_executable(bench_imaging imaging_benchmark.cc)
target_link_libraries(bench_imaging PRIVATE vergence_imaging vergence_testing benchmark::benchmark)
add_executable(bench_servo servo_benchmark.cc ${PROJECT_SOURCE_DIR}/tests/testing/install_plugins.cc)
target_link_libraries(bench_servo PRIVATE vergence_sim vergence_plugins vergence_testing benchmark::benchmark)
add_executable(bench_calibration_quality calibration_quality_benchmark.cc)
target_link_libraries(bench_calibration_quality PRIVATE vergence_planning vergence_calibration vergence_testing
                      benchmark::benchmark)
# Not Google Benchmark: one pass over a large recording with its peak memory
# (scripts/bench_recording.sh writes the recordings and runs it).
add_executable(bench_recording_read recording_read.cc)
target_link_libraries(bench_recording_read PRIVATE vergence_recording)
# Board detection: 1280 x 720 ChArUco images on one core.
add_executable(bench_board board_benchmark.cc)
target_link_libraries(bench_board PRIVATE vergence_calibration vergence_board benchmark::benchmark)
# The calibration of whole recordings: writes a simulated board recording of any size
# (scripts/bench_large_calibration.sh writes it once and times `vergence calibrate` on it).
add_executable(bench_board_recording board_recording_writer.cc
               ${PROJECT_SOURCE_DIR}/tests/testing/board_recording.cc)
target_link_libraries(bench_board_recording PRIVATE vergence_calibration vergence_board vergence_testing)
