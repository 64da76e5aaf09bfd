vergence_module(identify SOURCES loop_log.cc identify.cc loop_json.cc loop_timing.cc
                DEPS vergence_stability vergence_sim vergence_io vergence_util
                nlohmann_json::nlohmann_json)
