# plugins: the one place that loads libraries on first use (plugins.h: the table and the reason),
# filling the extension points of report and sim, and the rig loader above io and interop
# (rig_loader.h) that the commands and the Python module call.
vergence_module(plugins SOURCES library.cc rig_loader.cc
                DEPS vergence_report vergence_sim vergence_io vergence_util ${CMAKE_DL_LIBS})
