// The `gestalt` command line. Subcommands: detect.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "pipeline/stream.h"
#include "tools/allocation_hook.h"
#include "tools/bench_command.h"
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
  int camera = -1;
  CLI::App* cmd = app.add_subcommand(
      "detect",
      "Detect Gestalts in image files, folders, a video or a camera; write one JSON result "
      "per frame (and overlays).");
  cmd->add_option("INPUT", detect.inputs,
                  "Image files or folders of images (not recursive), or one video file");
  cmd->add_option("--camera", camera, "Read camera N (a V4L2 device index) instead of files")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--out", detect.out,
                  "Results (shared/eval/README.md format): DIR (images: DIR/<stem>.json; a "
                  "stream: DIR/<stem>.jsonl), FILE.jsonl (JSON Lines, one object per frame), "
                  "or - (JSON Lines on stdout)");
  cmd->add_option("--overlay", detect.overlay,
                  "Overlays of four panels (junctions and arcs, closures, rectangles and flaps, "
                  "cubes, cylinders, cones and ellipses): "
                  "DIR of PNGs, or a video file (.avi, .mp4, ...) of all frames");
  cmd->add_option("--max-in-flight", detect.frames_in_flight,
                  "Frames processed at once (the frame pool); 0 = one per thread")
      ->default_val(0)
      ->check(CLI::Range(0, 64));
  cmd->add_option("--max-frames", detect.max_frames, "Stop after N frames (0 = all)")
      ->default_val(0);
  cmd->add_flag("--reproducible", detect.reproducible,
                "Write clock-dependent fields (elapsed_ms, grouping_ms, timestamps) as 0, so "
                "runs with --budget-cycles are byte-identical");
  cmd->add_flag("-v,--verbose", detect.verbose, "One line per frame on stderr");
  cmd->add_option("--threads", detect.threads, "Worker threads; 0 = all cores, 1 = serial")
      ->default_val(0)
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--budget-ms", detect.budget_ms,
                  "Time budget per image in ms: edges, lines and grouping (wall clock)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--budget-cycles,--cycles", detect.budget_cycles,
                  "Grow exactly this many cycles instead (reproducible: same output at any "
                  "thread count)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", detect.seed, "Seed of the growth order")->capture_default_str();
  std::string layers = "lines,junctions";
  cmd->add_option("--overlay-layers", layers,
                  "Comma-separated overlay layers: lines, junctions, search")
      ->capture_default_str();
  cmd->add_option("--max-size", detect.stream.max_size,
                  "Detect on a copy scaled down so that its longer side is at most this many "
                  "pixels (0 = never); results are in the input's pixels, overlays at the "
                  "working size")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-pixels", detect.limits.max_pixels,
                  "Reject images with more pixels than this")
      ->default_val(detect.limits.max_pixels)
      ->check(CLI::PositiveNumber);
  cmd->add_flag("-q,--quiet", detect.quiet, "No progress bar or summary, only errors");
  std::string names;
  for (const std::string& n : gestalt::SettingNames())
    names.append(names.empty() ? "" : ", ").append(n);
  cmd->add_option("--set", detect.settings,
                  "NAME=VALUE: override a tuning threshold (repeatable; for ablations): " + names)
      ->allow_extra_args(false);  // one value per --set, so INPUT is never swallowed

  gestalt::BenchOptions bench;
  CLI::App* bcmd = app.add_subcommand(
      "bench",
      "Measure throughput, latency, overshoot, time per stage, peak memory and allocations per "
      "frame over a folder or a video, for several thread counts and budgets.");
  bcmd->add_option("INPUT", bench.detect.inputs, "A folder of images, image files, or one video")
      ->required();
  bcmd->add_option("--threads", bench.threads, "Thread counts to run (comma-separated)")
      ->delimiter(',')
      ->allow_extra_args(false)
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  bcmd->add_option("--budgets-ms", bench.budgets_ms, "Budgets per frame in ms (comma-separated)")
      ->delimiter(',')
      ->allow_extra_args(false)
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  bcmd->add_option("--budget-cycles,--cycles", bench.budget_cycles,
                   "One cycle budget instead of the ms budgets")
      ->check(CLI::NonNegativeNumber);
  bcmd->add_option("--max-in-flight", bench.detect.frames_in_flight,
                   "Frames processed at once; 0 = one per thread")
      ->default_val(0)
      ->check(CLI::Range(0, 64));
  bcmd->add_option("--warm-up", bench.warm_up_frames,
                   "Frames at the start of each run left out of the statistics")
      ->capture_default_str();
  bcmd->add_option("--max-frames", bench.detect.max_frames, "Use the first N frames (0 = all)")
      ->default_val(0);
  bcmd->add_option("--seed", bench.detect.seed, "Seed of the growth order")->capture_default_str();
  bcmd->add_option("--max-size", bench.detect.stream.max_size,
                   "Detect on a copy scaled down to this longer side (0 = never)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  bcmd->add_option("--set", bench.detect.settings, "NAME=VALUE: override a tuning threshold")
      ->allow_extra_args(false);
  bcmd->add_option("--json", bench.json, "Also write the results as JSON to FILE (- = stdout)");
  bcmd->add_flag("-q,--quiet", bench.detect.quiet, "No progress lines on stderr");

  // Per-frame allocation counts (Frame::allocations) come from this program's operator new.
  gestalt::SetAllocationProbe(&gestalt::allocation_hook::ProcessAllocations);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (camera >= 0) detect.camera = camera;
  detect.overlay_layers = {layers.find("lines") != std::string::npos,
                           layers.find("search") != std::string::npos,
                           layers.find("junctions") != std::string::npos};
  if (bcmd->parsed()) return gestalt::RunBench(bench);
  return gestalt::RunDetect(detect);
}
