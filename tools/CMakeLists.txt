gestalt_add_library(tools_lib
  SOURCES result_writer.cc detect_command.cc
  DEPS gestalt::pipeline nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc)

add_executable(gestalt gestalt_main.cc)
target_link_libraries(gestalt PRIVATE gestalt::tools_lib CLI11::CLI11)
target_compile_definitions(gestalt PRIVATE GESTALT_VERSION="${PROJECT_VERSION}")
gestalt_set_warnings(gestalt)
