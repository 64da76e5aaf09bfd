# Every test's time limit is multiplied by VERGENCE_TEST_TIMEOUT_SCALE, and so are the
# subprocess limits of the script checks (environment variable of the same name): the
# ASan + UBSan build sets 10 (scripts/sanitize-config.sh), where Eigen-heavy code runs up to
# 25 times slower (reports/reliability.md §2).
set(VERGENCE_TEST_TIMEOUT_SCALE 1 CACHE STRING "multiplies every test's time limit")
if(NOT VERGENCE_TEST_TIMEOUT_SCALE MATCHES "^[1-9][0-9]*$")
  message(FATAL_ERROR "VERGENCE_TEST_TIMEOUT_SCALE: a whole number >= 1, got '${VERGENCE_TEST_TIMEOUT_SCALE}'")
endif()
math(EXPR VERGENCE_TIMEOUT_300 "300 * ${VERGENCE_TEST_TIMEOUT_SCALE}")
math(EXPR VERGENCE_TIMEOUT_600 "600 * ${VERGENCE_TEST_TIMEOUT_SCALE}")
set(VERGENCE_TIMEOUT_ENV "VERGENCE_TEST_TIMEOUT_SCALE=${VERGENCE_TEST_TIMEOUT_SCALE}")

# One test executable per module; every TEST is registered with ctest.
# TIMEOUT: the time limit of each of its tests in seconds (default 300), scaled like the rest.
function(vergence_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS" ${ARGN})
  if(ARG_TIMEOUT)
    math(EXPR timeout "${ARG_TIMEOUT} * ${VERGENCE_TEST_TIMEOUT_SCALE}")
  else()
    set(timeout ${VERGENCE_TIMEOUT_300})
  endif()
  add_executable(${name} ${ARG_SOURCES} ${PROJECT_SOURCE_DIR}/tests/testing/install_plugins.cc)
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} vergence_testing vergence_plugins GTest::gtest
                        GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    VERGENCE_BINARY="$<TARGET_FILE:vergence>"
    VERGENCE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} vergence)
  # LABELS: the executable's name, so that a suite can be chosen (ctest -L, scripts/test.sh
  # --sanitize-ci).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${timeout} LABELS ${name})
endfunction()

vergence_test(geometry_test SOURCES geometry/camera_test.cc geometry/stereo_test.cc
              geometry/perturb_test.cc geometry/rig_test.cc geometry/rig_parameter_test.cc
              geometry/matrix3_test.cc
              DEPS vergence_geometry vergence_io)
vergence_test(control_test SOURCES control/controller_test.cc control/reduction_test.cc
              control/point_status_test.cc
              DEPS vergence_control vergence_stability)
vergence_test(io_test SOURCES io/rig_json_test.cc io/csv_test.cc io/points_csv_test.cc
              io/covariance_json_test.cc DEPS vergence_io)
vergence_test(stability_test SOURCES stability/closed_loop_test.cc stability/planar_test.cc
              stability/map_test.cc stability/discrete_test.cc stability/margin_test.cc stability/probability_test.cc
              stability/compare_test.cc stability/criteria_test.cc stability/sampled_kernel_test.cc
              stability/sampled_plant_test.cc
              stability/geometry_property_test.cc stability/accuracy_test.cc DEPS vergence_stability vergence_io)
vergence_test(certify_test SOURCES stability/certify_test.cc stability/interval_test.cc
              DEPS vergence_stability vergence_io vergence_sim)
vergence_test(report_test SOURCES report/plot_test.cc report/plot_layout_test.cc report/contour_test.cc
              DEPS vergence_report vergence_imaging opencv_core opencv_imgproc)
vergence_test(identify_test SOURCES identify/identify_test.cc
              DEPS vergence_identify vergence_sim)
vergence_test(sim_test SOURCES sim/servo_loop_test.cc sim/validate_test.cc sim/robot_test.cc
              sim/faults_test.cc sim/scene_layout_test.cc DEPS vergence_sim vergence_io)
# image_file_test compares libpng/libjpeg with OpenCV's own codecs (opencv_imgcodecs: here only).
vergence_test(imaging_test SOURCES imaging/render_test.cc imaging/tracker_test.cc imaging/scene_test.cc
              imaging/image_file_test.cc DEPS vergence_imaging vergence_io opencv_imgcodecs)
vergence_test(cli_test SOURCES cli/cli_test.cc cli/words_cli_test.cc cli/map_cli_test.cc DEPS vergence_util
              nlohmann_json::nlohmann_json)
vergence_test(certify_cli_test SOURCES cli/certify_cli_test.cc DEPS nlohmann_json::nlohmann_json)
# Boards against OpenCV's ChArUco board and detectors, libapriltag's detector, Kalibr's
# aprilgrid formulas and tinyxml2 (the SVG); their detection in images rendered at known poses.
vergence_test(board_test SOURCES board/board_test.cc board/draw_test.cc calibration/board_detect_test.cc
              DEPS vergence_board vergence_calibration opencv_aruco opencv_calib3d opencv_features2d apriltag::apriltag
              tinyxml2::tinyxml2 nlohmann_json::nlohmann_json)
vergence_test(motions_csv_test SOURCES io/motions_csv_test.cc DEPS vergence_io)
vergence_test(calibration_test SOURCES calibration/calibrate_test.cc
              calibration/reprojection_error_test.cc calibration/real_data_test.cc
              calibration/quality_test.cc calibration/handeye_baseline_test.cc
              calibration/time_offset_test.cc
              calibration/streaming_test.cc ${PROJECT_SOURCE_DIR}/tests/testing/board_recording.cc
              DEPS vergence_calibration vergence_evidence vergence_calibration_report vergence_report)
vergence_test(evidence_test SOURCES evidence/plan_evidence_test.cc
              DEPS vergence_evidence vergence_planning vergence_io)
# Calibration with a board on the tool against the simulator's truth and the single marker.
vergence_test(board_calibrate_test SOURCES calibration/board_calibrate_test.cc
              DEPS vergence_calibration vergence_board vergence_evidence opencv_calib3d)
vergence_test(planning_test SOURCES planning/plan_test.cc planning/task_test.cc
              planning/request_test.cc
              DEPS vergence_planning vergence_calibration vergence_calibration_report vergence_report)
vergence_test(calibrate_cli_test SOURCES cli/calibrate_cli_test.cc DEPS nlohmann_json::nlohmann_json)
# The README's board cell, its commands as written, on a simulated cell's rendered recording.
vergence_test(readme_board_cell_test SOURCES cli/readme_board_cell_test.cc
              DEPS vergence_evidence vergence_calibration vergence_board vergence_io
                   nlohmann_json::nlohmann_json)
vergence_test(plan_cli_test SOURCES cli/plan_cli_test.cc DEPS nlohmann_json::nlohmann_json)
vergence_test(latency_cli_test SOURCES cli/latency_cli_test.cc DEPS nlohmann_json::nlohmann_json)
vergence_test(loop_cli_test SOURCES cli/loop_cli_test.cc DEPS nlohmann_json::nlohmann_json)
vergence_test(identified_robot_test SOURCES paper/identified_robot_test.cc DEPS vergence_paper)
vergence_test(board_cli_test SOURCES cli/board_cli_test.cc DEPS vergence_board vergence_io
              opencv_imgproc nlohmann_json::nlohmann_json)
# Rendered board recordings (simulate-log --board) detected by track-markers --board, against
# the true camera's projection of the board's points: about 5 minutes on the loaded 2 cores
# (some 200 rendered 1280 x 720 images).
vergence_test(board_sim_cli_test SOURCES cli/board_sim_cli_test.cc DEPS vergence_board vergence_io
              vergence_geometry nlohmann_json::nlohmann_json TIMEOUT 900)
vergence_test(convert_cli_test SOURCES cli/convert_cli_test.cc DEPS nlohmann_json::nlohmann_json)
vergence_test(batch_test SOURCES batch/batch_test.cc DEPS vergence_batch)
vergence_test(batch_cli_test SOURCES cli/batch_cli_test.cc DEPS nlohmann_json::nlohmann_json)
# The whole paper report and reports/calibration.md (the planner's held-out experiments on two
# rigs are most of it): a few minutes on 2 cores.
vergence_test(reproduce_cli_test SOURCES cli/reproduce_cli_test.cc DEPS vergence_util nlohmann_json::nlohmann_json TIMEOUT 900)
vergence_test(progress_cli_test SOURCES cli/progress_cli_test.cc)
vergence_test(plugins_test SOURCES plugins/library_test.cc DEPS vergence_plugins vergence_util)
vergence_test(util_test SOURCES util/atomic_file_test.cc util/error_test.cc util/parallel_test.cc
              util/statistics_test.cc util/grid_test.cc util/progress_test.cc
              util/suggest_test.cc DEPS vergence_util)
vergence_test(interop_test SOURCES interop/rig_formats_test.cc DEPS vergence_interop vergence_plugins vergence_io)
# The recording readers against files the real writers make while the test runs (@mcap/core
# under Node.js, Python's sqlite3; tests/recording/make_*): written once into the build folder.
# The ROS 1 readers and decoders likewise (python3-rosbag; @foxglove/rosmsg2-serialization and
# @foxglove/cdr: npm ci --prefix tests/recording/node).
find_program(VERGENCE_NODE node)
vergence_test(recording_test SOURCES recording/mcap_test.cc recording/rosbag2_test.cc
              recording/fixtures.cc recording/ros1_bag_test.cc recording/decode_test.cc
              recording/tf_tree_test.cc recording/import_test.cc
              DEPS vergence_recording nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc)
target_compile_definitions(recording_test PRIVATE VERGENCE_NODE="${VERGENCE_NODE}"
  VERGENCE_RECORDING_FIXTURES="${CMAKE_CURRENT_BINARY_DIR}/recording_fixtures")
vergence_test(distortion_test SOURCES geometry/distortion_test.cc
              DEPS vergence_geometry Ceres::ceres opencv_core opencv_calib3d)

# Independent reference: a NumPy implementation of the planar map (angles instead of
# projection rows) must give the same valid/stable flags and eigenvalues.
add_test(NAME numpy_planar_cross_check
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/numpy_planar_check.py
                 --repeat 1 --x=-3:3:201 --z 0.05:6:200 --binary $<TARGET_FILE:vergence>)
set_tests_properties(numpy_planar_cross_check PROPERTIES TIMEOUT ${VERGENCE_TIMEOUT_300}
                      ENVIRONMENT ${VERGENCE_TIMEOUT_ENV})

# Every JSON document the commands write against its schema in docs/schemas/ (Debian
# python3-jsonschema), with broken documents that must be rejected.
add_test(NAME schemas_validate_outputs
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/schemas/validate_outputs.py
                 --binary $<TARGET_FILE:vergence> --source-dir ${PROJECT_SOURCE_DIR})
set_tests_properties(schemas_validate_outputs PROPERTIES TIMEOUT ${VERGENCE_TIMEOUT_300}
                      ENVIRONMENT ${VERGENCE_TIMEOUT_ENV})

# The installed tree and the CMake package (find_package(vergence)): install into a scratch
# root, build examples/consumer against it, compare its map with the installed CLI's.
add_test(NAME install_consumer
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/install/consumer_test.sh ${CMAKE_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} "${CMAKE_EXE_LINKER_FLAGS}")
set_tests_properties(install_consumer PROPERTIES TIMEOUT ${VERGENCE_TIMEOUT_600}
                      ENVIRONMENT ${VERGENCE_TIMEOUT_ENV})

# The Debian package (cpack -G DEB), installed by dpkg into a scratch root and run.
add_test(NAME install_debian_package
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/install/deb_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(install_debian_package PROPERTIES TIMEOUT ${VERGENCE_TIMEOUT_600}
                      ENVIRONMENT ${VERGENCE_TIMEOUT_ENV})

# .vti volumes for ParaView read back by VTK itself (Debian python3-vtk9) against the CSV.
add_test(NAME vti_read_by_vtk
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/report/vti_check.py
                 --binary $<TARGET_FILE:vergence> --source-dir ${PROJECT_SOURCE_DIR})
set_tests_properties(vti_read_by_vtk PROPERTIES TIMEOUT ${VERGENCE_TIMEOUT_300}
                      ENVIRONMENT ${VERGENCE_TIMEOUT_ENV})

# The interactive HTML pages opened from disk in headless Chromium (Debian chromium,
# chromium-driver, python3-selenium): no console error or request, every plot drawn, the
# embedded and plotted numbers equal to the CSV, hover and sliders, hostile names inert.
# One test per page module (tests/html/*_pages.py), so that they run side by side.
foreach(pages map_pages analysis_pages calibration_pages batch_pages)
  add_test(NAME html_${pages}_in_browser
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/html/pages_check.py
                   --binary $<TARGET_FILE:vergence> --source-dir ${PROJECT_SOURCE_DIR}
                   --only ${pages})
  set_tests_properties(html_${pages}_in_browser PROPERTIES TIMEOUT ${VERGENCE_TIMEOUT_600}
                        ENVIRONMENT ${VERGENCE_TIMEOUT_ENV})
endforeach()

# Rig files against the real parsers: OpenCV's cv2.FileStorage and
# cv2.stereoCalibrate (python3-opencv), ROS camera_calibration_parsers (Python, and the C++
# library's reader and writer through ros_camera_info_tool), and the conventions through a
# NumPy composition compared with the vergence module's projection.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(ROS_CCP QUIET IMPORTED_TARGET camera_calibration_parsers)
endif()
set(ros_tool_arg "")
if(ROS_CCP_FOUND)
  add_executable(ros_camera_info_tool interop/ros_camera_info_tool.cc)
  target_link_libraries(ros_camera_info_tool PRIVATE PkgConfig::ROS_CCP)
  # ROS 1's message headers use std::allocator<void>::rebind, gone in C++20.
  set_target_properties(ros_camera_info_tool PROPERTIES CXX_STANDARD 17)
  set(ros_tool_arg --ros-tool $<TARGET_FILE:ros_camera_info_tool>)
else()
  message(STATUS "vergence: ROS camera_calibration_parsers (C++) not found: the interop check "
                 "uses its Python reader only (libcamera-calibration-parsers-dev)")
endif()
if(VERGENCE_PYTHON)
  add_test(NAME interop_real_parsers
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/interop/real_parsers_check.py
                   --binary $<TARGET_FILE:vergence> --source-dir ${PROJECT_SOURCE_DIR}
                   --python-dir ${CMAKE_BINARY_DIR}/python ${ros_tool_arg})
  set_tests_properties(interop_real_parsers PROPERTIES TIMEOUT ${VERGENCE_TIMEOUT_300}
                      ENVIRONMENT ${VERGENCE_TIMEOUT_ENV})
endif()

# Hostile and unusual input files against the real binary: exit codes, messages
# naming file/line/field, no output created or changed on rejection. `--write-report` (run by
# hand) regenerates the table in reports/reliability.md.
add_test(NAME hostile_inputs
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/reliability/hostile_inputs.py
                 --binary $<TARGET_FILE:vergence> --source-dir ${PROJECT_SOURCE_DIR})
set_tests_properties(hostile_inputs PROPERTIES TIMEOUT ${VERGENCE_TIMEOUT_300} LABELS hostile_inputs
                      ENVIRONMENT ${VERGENCE_TIMEOUT_ENV})
# From a recording to a rig: data/real packed into an image folder, MCAP (@mcap/core), rosbag2
# SQLite and a ROS 1 bag (python3-rosbag) by tests/recording/make_import_*, then
# import-recording -> track-markers --recording -> calibrate against the hand-made log.
vergence_test(recording_cli_test SOURCES cli/recording_cli_test.cc
              DEPS nlohmann_json::nlohmann_json Eigen3::Eigen)

# Library sources name parameters, never command-line flags, in their strings (util/error.h).
add_test(NAME library_names_no_flags
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_library_flags.py
                 --source-dir ${PROJECT_SOURCE_DIR})
set_tests_properties(library_names_no_flags PROPERTIES TIMEOUT 60 LABELS library_names_no_flags)

# A check of the source tree by a script in scripts/ (--source-dir) and the script's
# self-test (--self-test: planted cases in a scratch tree), both under the label NAME.
function(vergence_source_check name script)
  add_test(NAME ${name} COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/${script}
                                --source-dir ${PROJECT_SOURCE_DIR})
  add_test(NAME ${name}_self_test
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/${script} --self-test)
  set_tests_properties(${name} ${name}_self_test PROPERTIES TIMEOUT 60 LABELS ${name})
endfunction()

# Reports, comments, tests, scripts and claims describe the thing itself and cite none of the
# project's issues (the patterns: scripts/check_no_issue_citations.py); the self-test plants
# citations and look-alikes in a scratch tree and requires exactly the citations found.
vergence_source_check(no_issue_citations check_no_issue_citations.py)

# Every figure a report states as "measured" is produced by the command that regenerates the
# report, or its section carries the date and the commit it was measured on (the rule is in
# the script's docstring); the self-test requires the rule to catch reports that break it.
vergence_source_check(measured_figures_dated check_measured_figures.py)
