# Benchmarks mirroring the library layers (Google Benchmark) and the peer line- and
# ellipse-detector runners. Run from the build folder, e.g.
# `bench/kernels_edges_benchmark --benchmark_min_time=0.05`; bench/run_line_comparison.sh
# scores gestalt against LSD, EDLines and FastLineDetector, bench/run_ellipse_comparison.sh
# scores EDCircles on the ellipse data sets.

# FastLineDetector and EdgeDrawing live in opencv_contrib's ximgproc.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs ximgproc)

# Benchmark inputs: seeded synthetic scenes and, when present, real photographs.
gestalt_add_library(bench_inputs
  SOURCES support/bench_inputs.cc
  DEPS gestalt::kernels opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs)
target_compile_definitions(gestalt_bench_inputs
  PRIVATE GESTALT_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

gestalt_add_benchmark(kernels edges_benchmark
  SOURCES kernels/edges_benchmark.cc
  DEPS gestalt::kernels gestalt::bench_inputs)
gestalt_add_benchmark(kernels lines_benchmark
  SOURCES kernels/lines_benchmark.cc
  DEPS gestalt::kernels gestalt::bench_inputs)
gestalt_add_benchmark(kernels conic_fit_benchmark
  SOURCES kernels/conic_fit_benchmark.cc
  DEPS gestalt::kernels gestalt::bench_inputs)
# CutArcs takes its real segments from the engine's low-level stage (run before timing).
gestalt_add_benchmark(kernels arcs_benchmark
  SOURCES kernels/arcs_benchmark.cc
  DEPS gestalt::engine gestalt::bench_inputs)
gestalt_add_benchmark(pipeline low_level_benchmark
  SOURCES pipeline/low_level_benchmark.cc
  DEPS gestalt::pipeline gestalt::bench_inputs)
gestalt_add_benchmark(pipeline area_scaler_benchmark
  SOURCES pipeline/area_scaler_benchmark.cc
  DEPS gestalt::pipeline gestalt::bench_inputs opencv_imgproc)

add_executable(peer_lines tools/peer_lines.cc)
target_link_libraries(peer_lines PRIVATE gestalt::tools_lib CLI11::CLI11 opencv_ximgproc
                                         opencv_imgproc opencv_imgcodecs)
gestalt_set_warnings(peer_lines)

# The peer ellipse-detector runner (bench/run_ellipse_comparison.sh) and the check of its
# reading of EDCircles' output, registered with CTest as "bench/peer_ellipses_test".
add_executable(peer_ellipses tools/peer_ellipses.cc)
target_link_libraries(peer_ellipses PRIVATE gestalt::tools_lib CLI11::CLI11 opencv_ximgproc
                                            opencv_imgproc opencv_imgcodecs)
gestalt_set_warnings(peer_ellipses)
if(GESTALT_BUILD_TESTS)
  add_executable(peer_ellipses_test tools/peer_ellipses_test.cc)
  target_include_directories(peer_ellipses_test PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(peer_ellipses_test PRIVATE opencv_ximgproc opencv_imgproc opencv_core
                                                   GTest::gtest GTest::gtest_main)
  gestalt_set_warnings(peer_ellipses_test)
  add_test(NAME bench/peer_ellipses_test COMMAND peer_ellipses_test)
  set_tests_properties(bench/peer_ellipses_test PROPERTIES LABELS "bench")
endif()

# Index vs the reference vote image (tests/support/vote_image.h, header-only).
gestalt_add_benchmark(engine search_index_benchmark
  SOURCES engine/search_index_benchmark.cc
  DEPS gestalt::engine gestalt::bench_inputs)
# EllipseFinder::Run, and the curve vs the line branch of the low-level stage at 1 and 2
# threads (pipeline Executor).
gestalt_add_benchmark(engine ellipses_benchmark
  SOURCES engine/ellipses_benchmark.cc
  DEPS gestalt::pipeline gestalt::bench_inputs)
# The cylinder ways that run once per frame before growth (drums, engine/cylinders.h).
gestalt_add_benchmark(engine drums_benchmark
  SOURCES engine/drums_benchmark.cc
  DEPS gestalt::engine gestalt::bench_inputs)

# Largest GestaltTree::Used() counts over image folders (GestaltCapacity's defaults) and the
# Gestalt stage's allocations per frame, with or without that reservation. Counts operator new
# through the program's own hook, like the `gestalt` tool.
add_executable(engine_capacity_survey engine/capacity_survey.cc
                                      ${PROJECT_SOURCE_DIR}/tools/allocation_hook.cc)
target_link_libraries(engine_capacity_survey PRIVATE gestalt::pipeline)
gestalt_set_warnings(engine_capacity_survey)
