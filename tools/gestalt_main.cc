// The `gestalt` command line. Subcommands: detect.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "tools/detect_command.h"

#ifndef GESTALT_VERSION
#define GESTALT_VERSION "unknown"
#endif

int main(int argc, char** argv) {
  CLI::App app{
      "gestalt: anytime perceptual grouping -- lines, junctions and basic 3D shapes "
      "(cubes, cylinders, cones) in camera images.",
      "gestalt"};
  app.set_version_flag("--version", std::string("gestalt ") + GESTALT_VERSION);
  app.require_subcommand(1);

  gestalt::DetectOptions detect;
  std::string out_dir, overlay_dir;
  CLI::App* cmd = app.add_subcommand(
      "detect", "Detect Gestalts in image files or folders; write one JSON (and overlay) each.");
  cmd->add_option("INPUT", detect.inputs, "Image files or folders of images (not recursive)")
      ->required();
  cmd->add_option("--out", out_dir, "Write DIR/<stem>.json (shared/eval/README.md format)");
  cmd->add_option("--overlay", overlay_dir,
                  "Write DIR/<stem>.png: four panels (junctions, closures, rectangles and "
                  "flaps, cubes)");
  cmd->add_option("--threads", detect.threads, "Worker threads; 0 = all cores, 1 = serial")
      ->default_val(0)
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--budget-ms", detect.budget_ms,
                  "Time budget per image in ms: edges, lines and grouping (wall clock)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--budget-cycles", detect.budget_cycles,
                  "Grow exactly this many cycles instead (reproducible: same output at any "
                  "thread count)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", detect.seed, "Seed of the growth order")->capture_default_str();
  std::string layers = "lines,junctions";
  cmd->add_option("--overlay-layers", layers,
                  "Comma-separated overlay layers: lines, junctions, search")
      ->capture_default_str();
  cmd->add_option("--max-pixels", detect.limits.max_pixels,
                  "Reject images with more pixels than this")
      ->default_val(detect.limits.max_pixels)
      ->check(CLI::PositiveNumber);
  cmd->add_flag("-q,--quiet", detect.quiet, "No progress lines, only errors");
  std::string names;
  for (const std::string& n : gestalt::SettingNames())
    names.append(names.empty() ? "" : ", ").append(n);
  cmd->add_option("--set", detect.settings,
                  "NAME=VALUE: override a tuning threshold (repeatable; for ablations): " + names);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (!out_dir.empty()) detect.out_dir = out_dir;
  if (!overlay_dir.empty()) detect.overlay_dir = overlay_dir;
  detect.overlay_layers = {layers.find("lines") != std::string::npos,
                           layers.find("search") != std::string::npos,
                           layers.find("junctions") != std::string::npos};
  return gestalt::RunDetect(detect);
}
