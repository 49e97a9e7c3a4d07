#include "tools/detect_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "tools/result_writer.h"

namespace gestalt {
namespace {

namespace fs = std::filesystem;

struct Job {
  fs::path path;
  std::string error;  // set when the input is unusable before loading
};

// Expands files and folders into jobs, in command-line order (folders sorted by name).
std::vector<Job> ExpandInputs(const std::vector<std::string>& inputs) {
  std::vector<Job> jobs;
  for (const std::string& in : inputs) {
    const fs::path p(in);
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<fs::path> files;
      for (const auto& entry : fs::directory_iterator(p, ec)) {
        if (entry.is_regular_file(ec) && HasImageExtension(entry.path())) {
          files.push_back(entry.path());
        }
      }
      if (ec) {
        jobs.push_back({p, "cannot list directory: " + ec.message()});
        continue;
      }
      if (files.empty()) {
        jobs.push_back({p, "directory contains no image files"});
        continue;
      }
      std::sort(files.begin(), files.end());
      for (auto& f : files) jobs.push_back({std::move(f), {}});
    } else {
      jobs.push_back({p, {}});
    }
  }
  // Two inputs with one stem would overwrite each other's results.
  std::map<std::string, fs::path> seen;
  for (Job& j : jobs) {
    if (!j.error.empty()) continue;
    const auto [it, inserted] = seen.emplace(j.path.stem().string(), j.path);
    if (!inserted) j.error = "output name clashes with " + it->second.string();
  }
  return jobs;
}

Status EnsureDir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    return NotFound("cannot create output directory " + dir.string() + ": " + ec.message());
  }
  return Status::Ok();
}

}  // namespace

namespace {
struct Setting {
  const char* name;
  void (*apply)(StreamOptions&, double);
};
// Booleans take 0 or 1.
constexpr Setting kSettings[] = {
    {"lines.min_length_px",
     [](StreamOptions& o, double v) { o.low_level.lines.min_length_px = static_cast<float>(v); }},
    {"closures.max_paths",
     [](StreamOptions& o, double v) { o.gestalts.closures.max_paths = static_cast<int>(v); }},
    {"closures.max_cost", [](StreamOptions& o, double v) { o.gestalts.closures.max_cost = v; }},
    {"closures.max_settled",
     [](StreamOptions& o, double v) { o.gestalts.closures.max_settled = static_cast<int>(v); }},
    {"rectangles.min_support",
     [](StreamOptions& o, double v) { o.gestalts.rectangles.min_support = v; }},
    {"rectangles.max_side_angle",
     [](StreamOptions& o, double v) { o.gestalts.rectangles.max_side_angle = v; }},
    {"flaps.min_bend", [](StreamOptions& o, double v) { o.gestalts.flaps.min_bend = v; }},
    {"cubes.edge_closing",
     [](StreamOptions& o, double v) { o.gestalts.cubes.edge_closing = v != 0; }},
    {"cubes.two_faces", [](StreamOptions& o, double v) { o.gestalts.cubes.two_faces = v != 0; }},
};
}  // namespace

std::vector<std::string> SettingNames() {
  std::vector<std::string> names;
  for (const Setting& s : kSettings) names.emplace_back(s.name);
  return names;
}

Status ApplySetting(const std::string& setting, StreamOptions& options) {
  const std::size_t eq = setting.find('=');
  const std::string name = setting.substr(0, eq);
  for (const Setting& s : kSettings) {
    if (name != s.name) continue;
    const std::string value = eq == std::string::npos ? "" : setting.substr(eq + 1);
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || end == nullptr || *end != '\0' || !std::isfinite(v)) {
      return InvalidArgument("--set " + name + ": expected a number, got '" + value + "'");
    }
    s.apply(options, v);
    return Status::Ok();
  }
  std::string known;
  for (const Setting& s : kSettings) known.append(known.empty() ? "" : ", ").append(s.name);
  return InvalidArgument("--set: unknown setting '" + name + "' (known: " + known + ")");
}

int RunDetect(const DetectOptions& options) {
  for (const auto& dir : {options.out_dir, options.overlay_dir}) {
    if (!dir) continue;
    if (Status s = EnsureDir(*dir); !s.ok()) {
      std::fprintf(stderr, "gestalt: error: %s\n", s.message().c_str());
      return 1;
    }
  }
  const std::vector<Job> jobs = ExpandInputs(options.inputs);
  StreamOptions stream = options.stream;
  for (const std::string& setting : options.settings) {
    if (Status s = ApplySetting(setting, stream); !s.ok()) {
      std::fprintf(stderr, "gestalt: error: %s\n", s.message().c_str());
      return 2;
    }
  }
  stream.threads = options.threads;
  stream.gestalts.lines.seed = options.seed;
  // A cycle budget alone is reproducible: the clock is then not consulted at all.
  stream.budget = options.budget_cycles >= 0 ? Budget::Cycles(options.budget_cycles)
                                             : Budget::Milliseconds(options.budget_ms);
  if (Status s = stream.Validate(); !s.ok()) {
    std::fprintf(stderr, "gestalt: error: %s\n", s.message().c_str());
    return 2;
  }
  StreamProcessor processor(stream);
  int failures = 0;
  double total_ms = 0;
  std::size_t done = 0;
  auto fail = [&](const fs::path& path, const std::string& message) {
    ++failures;
    std::fprintf(stderr, "gestalt: error: %s: %s\n", path.string().c_str(), message.c_str());
  };

  const LoadFn load = [&](std::size_t i, cv::Mat& image) -> Status {
    const Job& job = jobs[i];
    if (!job.error.empty()) return InvalidArgument(job.error);
    thread_local std::vector<uint8_t> bytes;
    return ReadImageFile(job.path, options.limits, bytes, image);
  };
  const SinkFn sink = [&](const Frame& frame) {
    const Job& job = jobs[frame.index];
    ++done;
    if (!frame.status.ok()) {
      fail(job.path, frame.status.message());
      return;
    }
    const LowLevelSummary& summary = frame.low_level.summary();
    if (summary.width < 2 * kGradientBorder + 1 || summary.height < 2 * kGradientBorder + 1) {
      std::fprintf(stderr,
                   "gestalt: warning: %s: %dx%d is smaller than the %dx%d gradient "
                   "support; no edges can be found\n",
                   job.path.string().c_str(), summary.width, summary.height,
                   2 * kGradientBorder + 1, 2 * kGradientBorder + 1);
    }
    total_ms += frame.total_ms;
    const LineGrouper& grouper = frame.gestalts.grouper();
    const std::vector<Segment2> lines = SegmentsOf(grouper.lines());
    const std::string stem = job.path.stem().string();
    if (options.out_dir) {
      const std::optional<double> budget =
          options.budget_cycles >= 0 ? std::nullopt : std::optional<double>(options.budget_ms);
      ResultHeader header{job.path.filename().string(), summary.width, summary.height, budget,
                          frame.total_ms};
      nlohmann::json doc = ResultJson(
          header, lines,
          {{"low_level", SummaryJson(summary)}, {"grouping", SummaryJson(grouper.summary())}});
      doc["gestalts"]["junctions"] = JunctionsJson(grouper);
      doc["shapes"] = ShapesJson(frame.gestalts);
      AddGestaltsJson(frame.gestalts, doc["gestalts"]);
      const GestaltCounts n = frame.gestalts.counts();
      doc["summary"]["gestalts"] = {{"closures", n.closures},
                                    {"rectangles", n.rectangles},
                                    {"flaps", n.flaps},
                                    {"cubes", n.cubes},
                                    {"closure_searches", n.closure_searches}};
      if (options.budget_cycles >= 0) doc["budget_cycles"] = options.budget_cycles;
      doc["seed"] = options.seed;
      const Status s = WriteJson(*options.out_dir / (stem + ".json"), doc);
      if (!s.ok()) return fail(job.path, s.message());
    }
    if (options.overlay_dir) {
      const Status s = WriteOverlayPanels(*options.overlay_dir / (stem + ".png"), frame.image,
                                          frame.gestalts, options.overlay_layers);
      if (!s.ok()) return fail(job.path, s.message());
    }
    if (!options.quiet) {
      const LineGroupingSummary& g = grouper.summary();
      const CubeStore& cubes = frame.gestalts.cubes();
      uint32_t shown = 0;
      for (uint32_t i = 0; i < cubes.Size(); ++i) shown += cubes.masked(CubeId(i)) ? 0 : 1;
      std::fprintf(stderr,
                   "[%zu/%zu] %s: %u cube%s; %u lines, %u L, %u T, %u collinear, %u closures, "
                   "%u rectangles, %u flaps; %lld cycles (%s), %.2f ms\n",
                   done, jobs.size(), job.path.string().c_str(), shown, shown == 1 ? "" : "s",
                   g.lines, g.l_junctions, g.t_junctions, g.collinearities,
                   frame.gestalts.closures().Size(), frame.gestalts.rectangles().Size(),
                   frame.gestalts.flaps().Size(), static_cast<long long>(g.cycles),
                   StopReasonName(g.stop), frame.total_ms);
    }
  };
  processor.Run(jobs.size(), load, sink);
  if (!options.quiet) {
    const std::size_t ok = jobs.size() - static_cast<std::size_t>(failures);
    std::fprintf(stderr,
                 "gestalt: %zu of %zu images processed (%d failed), mean %.2f ms/image, "
                 "%d thread%s\n",
                 ok, jobs.size(), failures, ok ? total_ms / static_cast<double>(ok) : 0.0,
                 processor.threads(), processor.threads() == 1 ? "" : "s");
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace gestalt
