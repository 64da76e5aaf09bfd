vergence_module(io SOURCES json_text.cc rig_json.cc csv.cc motions_csv.cc points_csv.cc trajectory_csv.cc covariance_json.cc DEPS vergence_geometry nlohmann_json::nlohmann_json)
