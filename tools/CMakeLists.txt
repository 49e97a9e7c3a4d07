gestalt_add_library(tools_lib
  SOURCES result_writer.cc detect_command.cc bench_command.cc
  DEPS gestalt::pipeline nlohmann_json::nlohmann_json opencv_imgproc)

# The counting operator new (allocations per frame in `gestalt bench`) is part of the program,
# never of the libraries.
add_executable(gestalt gestalt_main.cc allocation_hook.cc)
target_link_libraries(gestalt PRIVATE gestalt::tools_lib CLI11::CLI11)
target_compile_definitions(gestalt PRIVATE GESTALT_VERSION="${PROJECT_VERSION}")
gestalt_set_warnings(gestalt)

# Draws the anytime curve from evaluate.py --json output (used by tools/anytime_sweep.sh).
add_executable(gestalt_plot_curve plot_curve.cc)
target_link_libraries(gestalt_plot_curve PRIVATE nlohmann_json::nlohmann_json opencv_imgproc
                                                 opencv_imgcodecs CLI11::CLI11)
gestalt_set_warnings(gestalt_plot_curve)

# Draws the bundled sample scenes (tools/samples/README.md).
add_executable(gestalt_draw_scene draw_scene.cc)
target_link_libraries(gestalt_draw_scene PRIVATE opencv_imgproc opencv_imgcodecs CLI11::CLI11)
gestalt_set_warnings(gestalt_draw_scene)
