vergence_module(batch SOURCES commands.cc manifest.cc runner.cc results.cc results_html.cc
                DEPS vergence_report vergence_io vergence_util nlohmann_json::nlohmann_json)
