gestalt_add_library(engine
  SOURCES lines.cc low_level.cc
  DEPS gestalt::kernels)
