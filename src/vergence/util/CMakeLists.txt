vergence_module(util SOURCES error.cc atomic_file.cc grid.cc parallel.cc progress.cc statistics.cc suggest.cc memory.cc library.cc DEPS Threads::Threads ${CMAKE_DL_LIBS})
