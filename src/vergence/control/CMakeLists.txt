vergence_module(control SOURCES reduction.cc controller.cc DEPS vergence_geometry vergence_util)
