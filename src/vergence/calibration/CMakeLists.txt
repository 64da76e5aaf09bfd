# calibration: from logged motions to a rig (Ceres), its quality, simulated logs, marker tracking
# and the classic hand-eye solvers; nothing of the loop's stability (planning/ knows both).
vergence_module(calibration SOURCES calibrate.cc handeye_baseline.cc information.cc initialise.cc problem.cc quality.cc simulate.cc solver_log.cc time_offset.cc trajectory.cc
                track_markers.cc board_detect.cc board_views.cc board_simulate.cc half_turn.cc large_log.cc streaming.cc
                DEPS vergence_board vergence_geometry vergence_io vergence_imaging vergence_util Ceres::ceres
                     opencv_core opencv_calib3d opencv_imgproc opencv_aruco opencv_features2d)
target_link_libraries(vergence_calibration PRIVATE apriltag::apriltag)
