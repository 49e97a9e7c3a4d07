gestalt_add_library(engine
  SOURCES junctions.cc line_grouping.cc lines.cc low_level.cc search_index.cc search_lines.cc
  DEPS gestalt::kernels)
