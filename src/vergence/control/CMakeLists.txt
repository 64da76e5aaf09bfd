vergence_module(control SOURCES reduction.cc DEPS vergence_geometry)
