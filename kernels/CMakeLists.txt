gestalt_add_library(kernels
  SOURCES arcs.cc conic_fit.cc edges.cc lines.cc
  DEPS Eigen3::Eigen)
# Lets sqrt vectorise in the gradient loop (we never read errno).
target_compile_options(gestalt_kernels PRIVATE -fno-math-errno)
