# The test suite: one binary per unit, CTest names mirror the folders ("engine/low_level_test"),
# so `ctest -R engine/` selects a layer. Shared research data is optional: tests that need it
# skip when GESTALT_SHARED_DIR does not hold it.

# Helpers every test may use: synthetic images, temporary folders, shared-data lookup.
add_library(gestalt_test_support STATIC
  support/image_files.cc
  support/run_program.cc
  support/synthetic_images.cc
  support/shared_data.cc
  support/temp_dir.cc)
target_include_directories(gestalt_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gestalt_test_support PUBLIC gestalt::engine opencv_core opencv_imgproc
                                                  opencv_imgcodecs)
gestalt_set_warnings(gestalt_test_support)

# --- kernels ---
gestalt_add_test(kernels edges_test
  SOURCES kernels/edges_test.cc
  DEPS gestalt::kernels gestalt_test_support)
gestalt_add_test(kernels lines_test
  SOURCES kernels/lines_test.cc
  DEPS gestalt::kernels)
gestalt_add_test(kernels bresenham_test
  SOURCES kernels/bresenham_test.cc
  DEPS gestalt::kernels)
gestalt_add_test(kernels conic_fit_test
  SOURCES kernels/conic_fit_test.cc
  DEPS gestalt::kernels)
gestalt_add_test(kernels arcs_test
  SOURCES kernels/arcs_test.cc
  DEPS gestalt::kernels)

# --- engine ---
gestalt_add_test(engine ids_test
  SOURCES engine/ids_test.cc
  DEPS gestalt::engine)
gestalt_add_test(engine lines_test
  SOURCES engine/lines_test.cc
  DEPS gestalt::engine gestalt_test_support)
gestalt_add_test(engine low_level_test
  SOURCES engine/low_level_test.cc
  DEPS gestalt::engine gestalt_test_support)
gestalt_add_test(engine search_index_test
  SOURCES engine/search_index_test.cc
  DEPS gestalt::engine gestalt_test_support opencv_imgcodecs)
gestalt_add_test(engine gestalt_tree_test
  SOURCES engine/gestalt_tree_test.cc
  DEPS gestalt::engine gestalt_test_support)
gestalt_add_test(engine line_grouping_test
  SOURCES engine/line_grouping_test.cc
  DEPS gestalt::engine gestalt_test_support)
gestalt_add_test(engine curved_shapes_test
  SOURCES engine/curved_shapes_test.cc
  DEPS gestalt::engine gestalt_test_support opencv_imgproc)
gestalt_add_test(engine ellipses_test
  SOURCES engine/ellipses_test.cc
  DEPS gestalt::engine gestalt_test_support opencv_imgproc)
# The allocation hook replaces the global operator new: it is linked into this binary only.
gestalt_add_test(engine low_level_alloc_test
  SOURCES engine/low_level_alloc_test.cc support/allocation_counter.cc
          ${PROJECT_SOURCE_DIR}/tools/allocation_hook.cc
  DEPS gestalt::engine gestalt_test_support)

# --- pipeline ---
gestalt_add_test(pipeline image_io_test
  SOURCES pipeline/image_io_test.cc
  DEPS gestalt::pipeline gestalt_test_support opencv_imgcodecs)
gestalt_add_test(pipeline area_scaler_test
  SOURCES pipeline/area_scaler_test.cc support/allocation_counter.cc
          ${PROJECT_SOURCE_DIR}/tools/allocation_hook.cc
  DEPS gestalt::pipeline gestalt_test_support opencv_imgproc)
gestalt_add_test(pipeline image_decode_test
  SOURCES pipeline/image_decode_test.cc
  DEPS gestalt::pipeline gestalt_test_support opencv_imgcodecs PNG::PNG JPEG::JPEG)
gestalt_add_test(pipeline low_level_stage_test
  SOURCES pipeline/low_level_stage_test.cc
  DEPS gestalt::pipeline gestalt_test_support)
gestalt_add_test(pipeline stream_test
  SOURCES pipeline/stream_test.cc
  DEPS gestalt::pipeline gestalt_test_support)
gestalt_add_test(pipeline detector_test
  SOURCES pipeline/detector_test.cc
  DEPS gestalt::pipeline gestalt_test_support)
gestalt_add_test(pipeline grouping_stream_test
  SOURCES pipeline/grouping_stream_test.cc
  DEPS gestalt::pipeline gestalt_test_support)

# --- tools: the built `gestalt` binary, run as a user would ---
gestalt_add_test(tools detect_command_test
  SOURCES tools/detect_command_test.cc
  DEPS gestalt_test_support nlohmann_json::nlohmann_json opencv_imgcodecs)
target_compile_definitions(tools_detect_command_test PRIVATE
  GESTALT_BINARY="$<TARGET_FILE:gestalt>"
  GESTALT_DRAW_SCENE_BINARY="$<TARGET_FILE:gestalt_draw_scene>")
add_dependencies(tools_detect_command_test gestalt gestalt_draw_scene)
gestalt_add_test(tools stream_command_test
  SOURCES tools/stream_command_test.cc
  DEPS gestalt_test_support nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc
       opencv_videoio)
target_compile_definitions(tools_stream_command_test PRIVATE
  GESTALT_BINARY="$<TARGET_FILE:gestalt>")
add_dependencies(tools_stream_command_test gestalt)
gestalt_add_test(tools result_writer_test
  SOURCES tools/result_writer_test.cc
  DEPS gestalt::tools_lib nlohmann_json::nlohmann_json)
gestalt_add_test(tools plot_curve_test
  SOURCES tools/plot_curve_test.cc
  DEPS gestalt_test_support nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc)
target_compile_definitions(tools_plot_curve_test PRIVATE
  GESTALT_PLOT_CURVE_BINARY="$<TARGET_FILE:gestalt_plot_curve>"
  GESTALT_BINARY="$<TARGET_FILE:gestalt>")
add_dependencies(tools_plot_curve_test gestalt_plot_curve gestalt)

# Format check over every C++ file of ours; skipped (exit 77) when clang-format is absent.
find_program(GESTALT_CLANG_FORMAT NAMES clang-format clang-format-19 clang-format-18
             clang-format-17 clang-format-16 clang-format-15 clang-format-14)
add_test(NAME tools/clang_format
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_format.sh "${GESTALT_CLANG_FORMAT}"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(tools/clang_format PROPERTIES SKIP_RETURN_CODE 77 LABELS "tools;format")
add_subdirectory(install)  # install/consumer: find_package(gestalt) from an installed copy
