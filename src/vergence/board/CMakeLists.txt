# board: calibration boards (ChArUco, checkerboards, circle grids, AprilTag grids): the model
# with every point's id and board-frame coordinates, vergence.board/1 JSON, Kalibr target files,
# and the printable SVG and PNG. The marker bits from OpenCV's aruco dictionaries and
# libapriltag's families; yaml-cpp and libapriltag stay private.
vergence_module(board SOURCES board.cc board_json.cc dictionary.cc draw.cc kalibr.cc
                DEPS vergence_io vergence_imaging vergence_util nlohmann_json::nlohmann_json
                     opencv_core opencv_aruco)
target_link_libraries(vergence_board PRIVATE yaml-cpp apriltag::apriltag)
