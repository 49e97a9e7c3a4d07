gestalt_add_library(engine
  SOURCES closures.cc cones.cc ellipses.cc cubes.cc cylinders.cc ellipse_verdicts.cc flaps.cc gestalt_tree.cc junctions.cc line_grouping.cc rectangles.cc lines.cc low_level.cc search_index.cc search_lines.cc
  DEPS gestalt::kernels)
