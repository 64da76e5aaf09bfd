vergence_module(util SOURCES error.cc format.cc atomic_file.cc grid.cc parallel.cc progress.cc statistics.cc suggest.cc memory.cc extension.cc DEPS Threads::Threads)
