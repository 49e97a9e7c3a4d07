#include "tools/detect_command.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <string>

#include "pipeline/video_source.h"
#include "tools/result_writer.h"

namespace gestalt {
namespace fs = std::filesystem;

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

namespace {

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
  // Booleans take 0 or 1, integers whole numbers within int's range; the rest any finite number.
  enum class Kind { kNumber, kInteger, kBool };
  const char* name;
  void (*apply)(StreamOptions&, double);
  Kind kind = Kind::kNumber;
};
using Kind = Setting::Kind;
constexpr Setting kSettings[] = {
    {"edges.colour", [](StreamOptions& o, double v) { o.low_level.edges.colour = v != 0; },
     Kind::kBool},
    {"edges.colour_weight",
     [](StreamOptions& o, double v) { o.low_level.edges.colour_weight = static_cast<float>(v); }},
    {"edges.high_factor",
     [](StreamOptions& o, double v) { o.low_level.edges.high_factor = static_cast<float>(v); }},
    {"edges.noise_sigmas",
     [](StreamOptions& o, double v) { o.low_level.edges.noise_sigmas = static_cast<float>(v); }},
    {"edges.low_ratio",
     [](StreamOptions& o, double v) { o.low_level.edges.low_ratio = static_cast<float>(v); }},
    {"lines.min_length_px",
     [](StreamOptions& o, double v) { o.low_level.lines.min_length_px = static_cast<float>(v); }},
    {"closures.max_paths",
     [](StreamOptions& o, double v) { o.gestalts.closures.max_paths = static_cast<int>(v); },
     Kind::kInteger},
    {"closures.max_cost", [](StreamOptions& o, double v) { o.gestalts.closures.max_cost = v; }},
    {"closures.max_settled",
     [](StreamOptions& o, double v) { o.gestalts.closures.max_settled = static_cast<int>(v); },
     Kind::kInteger},
    {"rectangles.min_support",
     [](StreamOptions& o, double v) { o.gestalts.rectangles.min_support = v; }},
    {"rectangles.max_side_angle",
     [](StreamOptions& o, double v) { o.gestalts.rectangles.max_side_angle = v; }},
    {"rectangles.crossings",
     [](StreamOptions& o, double v) { o.gestalts.rectangles.crossings = v != 0; }, Kind::kBool},
    {"rectangles.crossing_min_cover",
     [](StreamOptions& o, double v) { o.gestalts.rectangles.crossing_min_cover = v; }},
    {"rectangles.crossing_margin",
     [](StreamOptions& o, double v) { o.gestalts.rectangles.crossing_margin = v; }},
    {"flaps.min_bend", [](StreamOptions& o, double v) { o.gestalts.flaps.min_bend = v; }},
    {"flaps.max_gap_fraction",
     [](StreamOptions& o, double v) { o.gestalts.flaps.max_gap_fraction = v; }},
    {"flaps.thin_face_fraction",
     [](StreamOptions& o, double v) { o.gestalts.flaps.thin_face_fraction = v; }},
    {"flaps.upright_tolerance",
     [](StreamOptions& o, double v) { o.gestalts.flaps.upright_tolerance = v; }},
    {"flaps.nested_tops", [](StreamOptions& o, double v) { o.gestalts.flaps.nested_tops = v != 0; },
     Kind::kBool},
    {"flaps.min_sig_fraction",
     [](StreamOptions& o, double v) { o.gestalts.flaps.min_sig_fraction = v; }},
    {"cubes.edge_closing",
     [](StreamOptions& o, double v) { o.gestalts.cubes.edge_closing = v != 0; }, Kind::kBool},
    {"cubes.two_faces", [](StreamOptions& o, double v) { o.gestalts.cubes.two_faces = v != 0; },
     Kind::kBool},
    {"cubes.cut_faces", [](StreamOptions& o, double v) { o.gestalts.cubes.cut_faces = v != 0; },
     Kind::kBool},
    {"cubes.max_cut_fraction",
     [](StreamOptions& o, double v) { o.gestalts.cubes.max_cut_fraction = v; }},
    {"cubes.min_edge_step", [](StreamOptions& o, double v) { o.gestalts.cubes.min_edge_step = v; }},
    {"cubes.fold_extension",
     [](StreamOptions& o, double v) { o.gestalts.cubes.fold_extension = v; }},
    {"cubes.mask_overlap", [](StreamOptions& o, double v) { o.gestalts.cubes.mask_overlap = v; }},
    {"cubes.max_front_shading",
     [](StreamOptions& o, double v) { o.gestalts.cubes.max_front_shading = v; }},
    {"cubes.weak_cubes_claim",
     [](StreamOptions& o, double v) { o.gestalts.cubes.weak_cubes_claim = v != 0; }, Kind::kBool},
    {"cubes.silhouettes", [](StreamOptions& o, double v) { o.gestalts.cubes.silhouettes = v != 0; },
     Kind::kBool},
    {"cubes.silhouette_min_turn",
     [](StreamOptions& o, double v) { o.gestalts.cubes.silhouette_min_turn = v; }},
    {"cubes.silhouette_max_angle",
     [](StreamOptions& o, double v) { o.gestalts.cubes.silhouette_max_angle = v; }},
    {"cubes.silhouette_max_length_ratio",
     [](StreamOptions& o, double v) { o.gestalts.cubes.silhouette_max_length_ratio = v; }},
    {"arcs.min_sagitta_px",
     [](StreamOptions& o, double v) { o.low_level.arcs.min_sagitta_px = static_cast<float>(v); }},
    {"arcs.trials",
     [](StreamOptions& o, double v) { o.low_level.arcs.trials = static_cast<int>(v); },
     Kind::kInteger},
    {"arcs.tolerance_px",
     [](StreamOptions& o, double v) { o.low_level.arcs.tolerance_px = static_cast<float>(v); }},
    {"ellipses.group_tolerance_px",
     [](StreamOptions& o, double v) {
       o.low_level.ellipses.group_tolerance_px = static_cast<float>(v);
     }},
    {"ellipses.max_link_gap_px",
     [](StreamOptions& o, double v) {
       o.low_level.ellipses.max_link_gap_px = static_cast<float>(v);
     }},
    {"ellipses.max_link_turn",
     [](StreamOptions& o, double v) {
       o.low_level.ellipses.max_link_turn = static_cast<float>(v);
     }},
    {"ellipses.min_semi_minor_px",
     [](StreamOptions& o, double v) {
       o.low_level.ellipses.min_semi_minor_px = static_cast<float>(v);
     }},
    {"ellipses.min_perimeter_px",
     [](StreamOptions& o, double v) {
       o.low_level.ellipses.min_perimeter_px = static_cast<float>(v);
     }},
    {"ellipses.max_rms_noise",
     [](StreamOptions& o, double v) {
       o.low_level.ellipses.max_rms_noise = static_cast<float>(v);
     }},
    {"ellipses.min_coverage",
     [](StreamOptions& o, double v) { o.low_level.ellipses.min_coverage = static_cast<float>(v); }},
    {"ellipses.min_support",
     [](StreamOptions& o, double v) { o.low_level.ellipses.min_support = static_cast<float>(v); }},
    {"ellipses.min_partial",
     [](StreamOptions& o, double v) { o.low_level.ellipses.min_partial = static_cast<float>(v); }},
    {"ellipses.min_partial_supported_px",
     [](StreamOptions& o, double v) {
       o.low_level.ellipses.min_partial_supported_px = static_cast<float>(v);
     }},
    {"ellipses.cap_partial",
     [](StreamOptions& o, double v) { o.low_level.ellipses.cap_partial = static_cast<float>(v); }},
    {"ellipses.cap_partial_supported_px",
     [](StreamOptions& o, double v) {
       o.low_level.ellipses.cap_partial_supported_px = static_cast<float>(v);
     }},
    {"ellipses.strip_cap_supported_px",
     [](StreamOptions& o, double v) {
       o.low_level.ellipses.strip_cap_supported_px = static_cast<float>(v);
     }},
    {"ellipses.cap_seed_retry",
     [](StreamOptions& o, double v) { o.low_level.ellipses.cap_seed_retry = v != 0; }, Kind::kBool},
    {"ellipses.strips", [](StreamOptions& o, double v) { o.low_level.ellipses.strips = v != 0; },
     Kind::kBool},
    {"ellipses.strips_reported",
     [](StreamOptions& o, double v) { o.low_level.ellipses.strips_reported = v != 0; },
     Kind::kBool},
    {"ellipses.strip_max_angle",
     [](StreamOptions& o, double v) {
       o.low_level.ellipses.strip_max_angle = static_cast<float>(v);
     }},
    {"ellipses.strip_min_line_px",
     [](StreamOptions& o, double v) {
       o.low_level.ellipses.strip_min_line_px = static_cast<float>(v);
     }},
    {"ellipses.strip_max_width_px",
     [](StreamOptions& o, double v) {
       o.low_level.ellipses.strip_max_width_px = static_cast<float>(v);
     }},
    {"ellipses.edge_confirmed_support",
     [](StreamOptions& o, double v) {
       o.low_level.ellipses.edge_confirmed_support = static_cast<float>(v);
     }},
    {"ellipses.edge_confirmed_coverage",
     [](StreamOptions& o, double v) {
       o.low_level.ellipses.edge_confirmed_coverage = static_cast<float>(v);
     }},
    {"ellipses.stroke_centres",
     [](StreamOptions& o, double v) { o.low_level.ellipses.stroke_centres = v != 0; }, Kind::kBool},
    {"ellipses.stroke_max_width_px",
     [](StreamOptions& o, double v) {
       o.low_level.ellipses.stroke_max_width_px = static_cast<float>(v);
     }},
    {"ellipses.stroke_max_width_fraction",
     [](StreamOptions& o, double v) {
       o.low_level.ellipses.stroke_max_width_fraction = static_cast<float>(v);
     }},
    {"ellipses.stroke_min_share",
     [](StreamOptions& o, double v) {
       o.low_level.ellipses.stroke_min_share = static_cast<float>(v);
     }},
    {"ellipses.support_max_angle",
     [](StreamOptions& o, double v) {
       o.low_level.ellipses.support_max_angle = static_cast<float>(v);
     }},
    {"curves", [](StreamOptions& o, double v) { o.low_level.curves = v != 0; }, Kind::kBool},
    {"ejunctions.min_angle",
     [](StreamOptions& o, double v) { o.gestalts.lines.min_ejunction_angle = v; }},
    {"ejunctions.max_gap",
     [](StreamOptions& o, double v) { o.gestalts.lines.max_ejunction_gap = v; }},
    {"ejunctions.max_behind",
     [](StreamOptions& o, double v) { o.gestalts.lines.max_ejunction_behind = v; }},
    {"growth.tangent_odds",
     [](StreamOptions& o, double v) { o.gestalts.lines.tangent_odds = static_cast<int>(v); },
     Kind::kInteger},
    {"growth.normal_length_factor",
     [](StreamOptions& o, double v) { o.gestalts.lines.normal_length_factor = v; }},
    {"junctions.max_behind_px",
     [](StreamOptions& o, double v) { o.gestalts.lines.max_behind_px = v; }},
    {"junctions.grey_factor",
     [](StreamOptions& o, double v) { o.gestalts.lines.grey_factor = v != 0; }, Kind::kBool},
    {"junctions.min_grey_factor",
     [](StreamOptions& o, double v) { o.gestalts.lines.min_grey_factor = v; }},
    {"apexes.min_angle", [](StreamOptions& o, double v) { o.gestalts.lines.min_apex_angle = v; }},
    {"apexes.max_gap", [](StreamOptions& o, double v) { o.gestalts.lines.max_apex_gap = v; }},
    {"cylinders.max_angle", [](StreamOptions& o, double v) { o.gestalts.cylinders.max_angle = v; }},
    {"cylinders.min_side_balance",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.min_side_balance = v; }},
    {"cylinders.max_one_cap_geometry",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.max_one_cap_geometry = v; }},
    {"cylinders.min_far_support",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.min_far_support = v; }},
    {"cylinders.max_interior_edges",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.max_interior_edges = v; }},
    {"cylinders.min_polarity",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.min_polarity = v; }},
    {"cones.min_polarity", [](StreamOptions& o, double v) { o.gestalts.cones.min_polarity = v; }},
    {"cylinders.one_cap", [](StreamOptions& o, double v) { o.gestalts.cylinders.one_cap = v != 0; },
     Kind::kBool},
    {"cylinders.min_body_shading",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.min_body_shading = v; }},
    {"cylinders.max_shading_along",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.max_shading_along = v; }},
    {"cylinders.silhouettes",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.silhouettes = v != 0; }, Kind::kBool},
    {"cylinders.rims", [](StreamOptions& o, double v) { o.gestalts.cylinders.rims = v != 0; },
     Kind::kBool},
    {"cylinders.near_rims",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.near_rims = v != 0; }, Kind::kBool},
    {"cylinders.min_near_rim_radius",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.min_near_rim_radius = v; }},
    {"cylinders.min_rim_span",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.min_rim_span = v; }},
    {"cylinders.min_near_rim_span",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.min_near_rim_span = v; }},
    {"cylinders.min_rim_radius_ratio",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.min_rim_radius_ratio = v; }},
    {"cylinders.max_rim_axis_angle",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.max_rim_axis_angle = v; }},
    {"cylinders.max_rims_body_edges",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.max_rims_body_edges = v; }},
    {"cylinders.max_rims_body_along",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.max_rims_body_along = v; }},
    {"cylinders.min_inner_support",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.min_inner_support = v; }},
    {"cylinders.min_silhouette_roundness",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.min_silhouette_roundness = v; }},
    {"cylinders.max_silhouette_roundness",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.max_silhouette_roundness = v; }},
    {"cylinders.silhouettes_on_cap_candidates",
     [](StreamOptions& o,
        double v) { o.gestalts.cylinders.silhouettes_on_cap_candidates = v != 0; },
     Kind::kBool},
    {"cylinders.max_cap_face_edges",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.max_cap_face_edges = v; }},
    {"cylinders.min_inner_contrast",
     [](StreamOptions& o, double v) { o.gestalts.cylinders.min_inner_contrast = v; }},
    {"cones.min_side_balance",
     [](StreamOptions& o, double v) { o.gestalts.cones.min_side_balance = v; }},
    {"cones.max_apex_angle",
     [](StreamOptions& o, double v) { o.gestalts.cones.max_apex_angle = v; }},
    {"cones.min_base_support",
     [](StreamOptions& o, double v) { o.gestalts.cones.min_base_support = v; }},
    {"cones.min_base_depth_px",
     [](StreamOptions& o, double v) { o.gestalts.cones.min_base_depth_px = v; }},
    {"verdicts.silhouettes",
     [](StreamOptions& o, double v) { o.gestalts.verdicts.silhouettes = v != 0; }, Kind::kBool},
    {"verdicts.silhouette_overlap",
     [](StreamOptions& o, double v) { o.gestalts.verdicts.silhouette_overlap = v; }},
    {"verdicts.strip_caps",
     [](StreamOptions& o, double v) { o.gestalts.verdicts.strip_caps = v != 0; }, Kind::kBool},
    {"verdicts.min_axis_ratio",
     [](StreamOptions& o, double v) { o.gestalts.verdicts.min_axis_ratio = v; }},
    {"verdicts.flat_max_minor_px",
     [](StreamOptions& o, double v) { o.gestalts.verdicts.flat_max_minor_px = v; }},
    {"verdicts.max_interior_shading",
     [](StreamOptions& o, double v) { o.gestalts.verdicts.max_interior_shading = v; }},
    {"verdicts.two_cap_caps",
     [](StreamOptions& o, double v) { o.gestalts.verdicts.two_cap_caps = v != 0; }, Kind::kBool},
    {"verdicts.min_arc_cap_support",
     [](StreamOptions& o, double v) { o.gestalts.verdicts.min_arc_cap_support = v; }},
    {"verdicts.duplicate_overlap",
     [](StreamOptions& o, double v) { o.gestalts.verdicts.duplicate_overlap = v; }},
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
    if (s.kind == Kind::kBool && v != 0 && v != 1) {
      return InvalidArgument("--set " + name + ": expected 0 or 1, got '" + value + "'");
    }
    if (s.kind == Kind::kInteger && (v != std::floor(v) || v < std::numeric_limits<int>::min() ||
                                     v > std::numeric_limits<int>::max())) {
      return InvalidArgument("--set " + name + ": expected a whole number, got '" + value + "'");
    }
    s.apply(options, v);
    return Status::Ok();
  }
  std::string known;
  for (const Setting& s : kSettings) known.append(known.empty() ? "" : ", ").append(s.name);
  return InvalidArgument("--set: unknown setting '" + name + "' (known: " + known + ")");
}

Status MakeStreamOptions(const DetectOptions& options, StreamOptions& stream) {
  stream = options.stream;
  for (const std::string& setting : options.settings) {
    if (Status s = ApplySetting(setting, stream); !s.ok()) return s;
  }
  stream.threads = options.threads;
  stream.frames_in_flight = options.frames_in_flight;
  stream.gestalts.lines.seed = options.seed;
  // A cycle budget alone is reproducible: the clock is then not consulted at all.
  stream.budget = options.budget_cycles >= 0 ? Budget::Cycles(options.budget_cycles)
                                             : Budget::Milliseconds(options.budget_ms);
  return stream.Validate();
}

ImageListSource::ImageListSource(const std::vector<Job>& jobs, const ImageLimits& limits,
                                 std::size_t max_frames, const std::atomic<bool>* stop)
    : jobs_(jobs),
      limits_(limits),
      count_(max_frames > 0 ? std::min(max_frames, jobs.size()) : jobs.size()),
      stop_(stop) {
  // The largest file, so that each thread's read buffer is sized once, on its first file, and
  // a larger file later in the stream does not allocate.
  for (std::size_t i = 0; i < count_; ++i) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(jobs[i].path, ec);
    if (!ec) max_bytes_ = std::max<std::size_t>(max_bytes_, static_cast<std::size_t>(size));
  }
}

Status ImageListSource::Read(std::size_t i, cv::Mat& image, double&, bool& end) {
  if (i >= count_ || (stop_ && stop_->load())) {
    end = true;
    return Status::Ok();
  }
  const Job& job = jobs_[i];
  if (!job.error.empty()) return InvalidArgument(job.error);
  thread_local std::vector<uint8_t> bytes;
  if (bytes.capacity() < max_bytes_) bytes.reserve(max_bytes_);
  return ReadImageFile(job.path, limits_, bytes, image);
}

cv::Size WarmUpSize(const VideoSource* video, const std::vector<Job>& jobs,
                    const ImageLimits& limits, cv::Size fallback) {
  if (video) return video->frame_size().area() > 0 ? video->frame_size() : fallback;
  if (jobs.empty() || !jobs[0].error.empty()) return fallback;
  // Folders hold frames of one camera, usually: its first image's size (one decode, before any
  // budget runs).
  std::vector<uint8_t> bytes;
  cv::Mat first;
  if (!ReadImageFile(jobs[0].path, limits, bytes, first).ok() || first.empty()) return fallback;
  return first.size();
}

namespace {

std::atomic<bool> g_interrupted{false};
std::atomic<int> g_signal{0};  // the signal that stopped the run

extern "C" void OnInterrupt(int signal) {
  g_signal.store(signal);
  g_interrupted.store(true);
  std::signal(signal, SIG_DFL);  // a second one ends the process at once
}

// SIGINT (Ctrl-C) and SIGTERM (kill, systemd) end a run gracefully: no new frames are read,
// the frames in flight are finished and written. A signal the parent made us ignore (a
// background job of a shell, nohup) stays ignored.
class GracefulStop {
 public:
  GracefulStop() {
    for (int k = 0; k < 2; ++k) {
      previous_[k] = std::signal(kSignals[k], OnInterrupt);
      if (previous_[k] == SIG_IGN) std::signal(kSignals[k], SIG_IGN);
    }
  }
  ~GracefulStop() {
    for (int k = 0; k < 2; ++k) {
      std::signal(kSignals[k], previous_[k] == SIG_ERR ? SIG_DFL : previous_[k]);
    }
  }
  GracefulStop(const GracefulStop&) = delete;
  GracefulStop& operator=(const GracefulStop&) = delete;

 private:
  static constexpr int kSignals[2] = {SIGINT, SIGTERM};
  void (*previous_[2])(int) = {SIG_DFL, SIG_DFL};
};

// Where results go: one JSON file per image, or JSON Lines (a file or stdout).
class ResultOutput {
 public:
  Status Open(const std::string& out, bool stream_input, const std::string& stream_stem) {
    if (out.empty()) return Status::Ok();
    if (out == "-") {
      lines_ = stdout;
      return Status::Ok();
    }
    fs::path file;
    if (HasJsonLinesExtension(out)) {
      file = out;
      if (file.has_parent_path()) {
        if (Status s = EnsureDir(file.parent_path()); !s.ok()) return s;
      }
    } else {
      if (Status s = EnsureDir(out); !s.ok()) return s;
      if (!stream_input) {
        dir_ = fs::path(out);
        return Status::Ok();
      }
      file = fs::path(out) / (stream_stem + ".jsonl");
    }
    owned_ = std::fopen(file.string().c_str(), "w");
    if (!owned_) return NotFound("cannot write " + file.string() + ": " + std::strerror(errno));
    lines_ = owned_;
    path_ = file;
    return Status::Ok();
  }
  ~ResultOutput() {
    if (owned_) std::fclose(owned_);
  }
  bool enabled() const { return lines_ || dir_; }
  bool lines() const { return lines_ != nullptr; }
  // Writes one frame's document; `stem` names the file in folder mode.
  Status Write(const nlohmann::json& doc, const std::string& stem) {
    if (dir_) return WriteJson(*dir_ / (stem + ".json"), doc);
    if (!lines_) return Status::Ok();
    const std::string text = doc.dump() + "\n";
    if (std::fwrite(text.data(), 1, text.size(), lines_) != text.size() ||
        std::fflush(lines_) != 0) {
      return DataLoss("cannot write " + (path_.empty() ? std::string("stdout") : path_.string()));
    }
    return Status::Ok();
  }

 private:
  static bool HasJsonLinesExtension(const std::string& out) {
    return out.size() > 6 && out.compare(out.size() - 6, 6, ".jsonl") == 0;
  }
  std::optional<fs::path> dir_;
  FILE* lines_ = nullptr;
  FILE* owned_ = nullptr;
  fs::path path_;
};

// Overlays: one PNG per frame in a folder, or one overlay video.
class OverlayOutput {
 public:
  Status Open(const std::string& overlay, double fps) {
    if (overlay.empty()) return Status::Ok();
    if (HasVideoExtension(overlay)) {
      video_path_ = overlay;
      fps_ = fps > 0 && fps < 1000 ? fps : kDefaultFps;
      const fs::path parent = video_path_->parent_path();
      return parent.empty() ? Status::Ok() : EnsureDir(parent);
    }
    dir_ = fs::path(overlay);
    return EnsureDir(*dir_);
  }
  bool enabled() const { return dir_ || video_path_; }
  // Draws the frame's panels; `stem` names the PNG. Warnings (resized frames) go to `warn`.
  Status Write(const Frame& frame, const OverlayLayers& layers, const std::string& stem,
               std::string& warn) {
    // Overlays are drawn at the working size, where the Gestalts' coordinates are.
    const cv::Mat* image = &frame.image;
    if (frame.scale_x != 1 || frame.scale_y != 1) {
      cv::resize(frame.image, scaled_, frame.gray.size(), 0, 0, cv::INTER_AREA);
      image = &scaled_;
    }
    if (dir_)
      return WriteOverlayPanels(*dir_ / (stem + ".png"), *image, frame.gestalts, layers,
                                &frame.low_level, &frame.ellipse_verdicts);
    if (!video_path_ || failed_) return Status::Ok();
    if (Status s = DrawOverlayPanels(*image, frame.gestalts, layers, panels_, &frame.low_level,
                                     &frame.ellipse_verdicts);
        !s.ok()) {
      return s;
    }
    if (!writer_) {
      size_ = panels_.size();
      MediaApi* media = nullptr;
      Status s = LoadMedia(media);
      if (s.ok())
        s = media->OpenVideoWriter(*video_path_, CodecOf(*video_path_), fps_, size_, writer_);
      if (!s.ok()) {
        failed_ = true;
        return s;
      }
    }
    if (panels_.size() != size_) {
      if (!warned_size_) {
        warn = "frames change size (" + std::to_string(panels_.cols / 2) + "x" +
               std::to_string(panels_.rows / 2) + " after " + std::to_string(size_.width / 2) +
               "x" + std::to_string(size_.height / 2) +
               "); the overlay video shows them scaled to the first size";
        warned_size_ = true;
      }
      cv::resize(panels_, resized_, size_, 0, 0, cv::INTER_AREA);
      writer_->Write(resized_);
    } else {
      writer_->Write(panels_);
    }
    return Status::Ok();
  }

 private:
  static constexpr double kDefaultFps = 10;  // image folders have no frame rate
  static int CodecOf(const fs::path& p) {
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".mp4" || ext == ".m4v" || ext == ".mov") return FourCc('m', 'p', '4', 'v');
    if (ext == ".webm") return FourCc('V', 'P', '8', '0');
    return FourCc('M', 'J', 'P', 'G');
  }
  std::optional<fs::path> dir_, video_path_;
  double fps_ = kDefaultFps;
  std::unique_ptr<MediaVideoWriter> writer_;
  cv::Size size_;
  cv::Mat panels_, resized_, scaled_;
  bool failed_ = false, warned_size_ = false;
};

// A progress bar on stderr (frames done, fps, ETA), redrawn at most every kRedrawMs; only
// when stderr is a terminal.
class ProgressBar {
 public:
  ProgressBar(bool enabled, std::size_t total) : enabled_(enabled), total_(total) {}
  void Update(std::size_t done, std::size_t failed, bool force = false) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    const double since = std::chrono::duration<double, std::milli>(now - last_).count();
    if (!force && drawn_ && since < kRedrawMs) return;
    last_ = now;
    drawn_ = true;
    const double secs = std::chrono::duration<double>(now - start_).count();
    const double fps = secs > 0 ? static_cast<double>(done) / secs : 0;
    std::string line = "\r";
    char buf[160];
    if (total_ > 0) {
      constexpr int kWidth = 24;
      const int filled =
          static_cast<int>(kWidth * static_cast<double>(done) / static_cast<double>(total_));
      line += "[" + std::string(static_cast<std::size_t>(filled), '#') +
              std::string(static_cast<std::size_t>(kWidth - filled), '.') + "] ";
      const double eta = fps > 0 ? static_cast<double>(total_ - std::min(done, total_)) / fps : 0;
      std::snprintf(buf, sizeof buf, "%zu/%zu frames, %.1f fps, ETA %d:%02d", done, total_, fps,
                    static_cast<int>(eta) / 60, static_cast<int>(eta) % 60);
    } else {
      std::snprintf(buf, sizeof buf, "%zu frames, %.1f fps", done, fps);
    }
    line += buf;
    if (failed > 0) line += ", " + std::to_string(failed) + " failed";
    line += "\x1b[K";  // clear the rest of the line
    std::fputs(line.c_str(), stderr);
    std::fflush(stderr);
  }
  // Clears the bar so that a message can be printed on its own line.
  void Clear() {
    if (enabled_ && drawn_) std::fputs("\r\x1b[K", stderr);
  }
  void Finish(std::size_t done, std::size_t failed) {
    if (!enabled_) return;
    Update(done, failed, true);
    std::fputc('\n', stderr);
  }

 private:
  static constexpr double kRedrawMs = 100;  // 10 redraws per second are smooth enough
  bool enabled_;
  std::size_t total_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_ = start_;
};

// Fields whose value depends on the clock.
void ZeroTimings(nlohmann::json& doc) {
  doc["elapsed_ms"] = 0;
  if (doc.contains("timestamp_ms") && doc["timestamp_ms"].is_number()) doc["timestamp_ms"] = 0;
  nlohmann::json& summary = doc["summary"];
  if (summary.contains("grouping")) summary["grouping"]["grouping_ms"] = 0;
}

}  // namespace

int RunDetect(const DetectOptions& options) {
  StreamOptions stream;
  if (Status s = MakeStreamOptions(options, stream); !s.ok()) {
    std::fprintf(stderr, "gestalt: error: %s\n", s.message().c_str());
    return kExitUsage;
  }
  // What comes in: a camera, one video, or image files and folders.
  const bool camera = options.camera.has_value();
  bool video = false;
  for (const std::string& in : options.inputs) {
    if (!HasVideoExtension(in)) continue;
    if (options.inputs.size() > 1 || camera) {
      std::fprintf(stderr, "gestalt: error: a video (%s) must be the only input\n", in.c_str());
      return kExitUsage;
    }
    video = true;
  }
  if (camera && !options.inputs.empty()) {
    std::fprintf(stderr, "gestalt: error: --camera takes no INPUT files\n");
    return kExitUsage;
  }
  if (!camera && options.inputs.empty()) {
    std::fprintf(stderr,
                 "gestalt: error: no INPUT (image files, folders, a video, or --camera N)\n");
    return kExitUsage;
  }
  const bool is_stream = camera || video;

  std::unique_ptr<VideoSource> video_source;
  std::vector<Job> jobs;
  std::string stream_name, stream_stem;
  if (is_stream) {
    const Status s = camera ? VideoSource::OpenCamera(*options.camera, video_source)
                            : VideoSource::OpenFile(options.inputs[0], video_source);
    stream_name = camera ? "camera " + std::to_string(*options.camera) : options.inputs[0];
    if (!s.ok()) {
      std::fprintf(stderr, "gestalt: error: %s: %s\n", stream_name.c_str(), s.message().c_str());
      return s.code() == StatusCode::kInvalidArgument ? kExitUsage : kExitInputUnavailable;
    }
    stream_stem = camera ? "camera" + std::to_string(*options.camera)
                         : fs::path(options.inputs[0]).stem().string();
    video_source->set_max_frames(options.max_frames);
    video_source->set_stop_flag(&g_interrupted);
  } else {
    jobs = ExpandInputs(options.inputs);
  }
  ImageListSource image_source(jobs, options.limits, options.max_frames, &g_interrupted);
  FrameSource& source = is_stream ? static_cast<FrameSource&>(*video_source) : image_source;

  ResultOutput results;
  OverlayOutput overlays;
  if (Status s = results.Open(options.out, is_stream, stream_stem); !s.ok()) {
    std::fprintf(stderr, "gestalt: error: %s\n", s.message().c_str());
    return kExitFrameErrors;
  }
  if (Status s = overlays.Open(options.overlay, video_source ? video_source->fps() : 0); !s.ok()) {
    std::fprintf(stderr, "gestalt: error: %s\n", s.message().c_str());
    return kExitFrameErrors;
  }

  stream.warm_up_size = WarmUpSize(video_source.get(), jobs, options.limits, stream.warm_up_size);
  StreamProcessor processor(stream);
  const std::size_t total = is_stream
                                ? (video_source->announced_frames() > 0
                                       ? static_cast<std::size_t>(video_source->announced_frames())
                                       : 0)
                                : image_source.count();
  const std::size_t shown_total =
      options.max_frames > 0 && (total == 0 || options.max_frames < total) ? options.max_frames
                                                                           : total;
  ProgressBar progress(
      !options.quiet && isatty(STDERR_FILENO) != 0 && (is_stream || jobs.size() > 1), shown_total);
  std::size_t failures = 0, done = 0;
  double total_ms = 0;
  const auto started = std::chrono::steady_clock::now();
  // Name of frame i on stderr and in file names.
  auto frame_name = [&](std::size_t i) {
    return is_stream ? stream_name + " frame " + std::to_string(i) : jobs[i].path.string();
  };
  auto frame_stem = [&](std::size_t i) {
    if (!is_stream) return jobs[i].path.stem().string();
    char buf[32];
    std::snprintf(buf, sizeof buf, "_%06zu", i);
    return stream_stem + buf;
  };
  auto message = [&](const char* level, const std::string& what, const std::string& text) {
    progress.Clear();
    std::fprintf(stderr, "gestalt: %s: %s: %s\n", level, what.c_str(), text.c_str());
  };
  auto fail = [&](std::size_t i, const std::string& text) {
    ++failures;
    message("error", frame_name(i), text);
  };
  std::optional<GracefulStop> graceful(std::in_place);

  const SinkFn sink = [&](const Frame& frame) {
    const std::size_t i = frame.index;
    ++done;
    const std::string image_name =
        is_stream ? fs::path(stream_name).filename().string() : jobs[i].path.filename().string();
    if (!frame.status.ok()) {
      fail(i, frame.status.message());
      if (results.lines()) {
        nlohmann::json doc = {
            {"frame", i}, {"image", image_name}, {"error", frame.status.message()}};
        (void)results.Write(doc, frame_stem(i));
      }
      progress.Update(done, failures);
      return;
    }
    const LowLevelSummary& summary = frame.low_level.summary();
    if (summary.width < 2 * kGradientBorder + 1 || summary.height < 2 * kGradientBorder + 1) {
      message("warning", frame_name(i),
              std::to_string(summary.width) + "x" + std::to_string(summary.height) +
                  " is smaller than the gradient support; no edges can be found");
    }
    total_ms += frame.total_ms;
    const LineGrouper& grouper = frame.gestalts.grouper();
    if (results.enabled()) {
      const std::optional<double> budget =
          options.budget_cycles >= 0 ? std::nullopt : std::optional<double>(options.budget_ms);
      // The input's size: with a scaled-down working image (StreamOptions::max_size) the
      // geometry is mapped back to it below.
      const bool scaled = frame.scale_x != 1 || frame.scale_y != 1;
      ResultHeader header{image_name, scaled ? frame.image.cols : summary.width,
                          scaled ? frame.image.rows : summary.height, budget, frame.total_ms};
      nlohmann::json doc = ResultJson(
          header, SegmentsOf(grouper.lines()),
          {{"low_level", SummaryJson(summary)}, {"grouping", SummaryJson(grouper.summary())}});
      if (results.lines()) {
        doc["frame"] = i;
        doc["timestamp_ms"] =
            frame.timestamp_ms >= 0 ? nlohmann::json(frame.timestamp_ms) : nlohmann::json();
      }
      doc["gestalts"]["junctions"] = JunctionsJson(grouper);
      doc["shapes"] = ShapesJson(frame.gestalts);
      AddGestaltsJson(frame.gestalts, doc["gestalts"]);
      AddCurvesJson(frame.low_level, doc["gestalts"], &frame.ellipse_verdicts);
      const GestaltCounts n = frame.gestalts.counts();
      doc["summary"]["gestalts"] = {{"closures", n.closures},
                                    {"rectangles", n.rectangles},
                                    {"flaps", n.flaps},
                                    {"cubes", n.cubes},
                                    {"closure_searches", n.closure_searches}};
      if (options.budget_cycles >= 0) doc["budget_cycles"] = options.budget_cycles;
      doc["seed"] = options.seed;
      if (scaled) {
        ToInputPixels(doc, frame.scale_x, frame.scale_y);
        doc["working_size"] = {summary.width, summary.height};
      }
      if (options.reproducible) ZeroTimings(doc);
      if (Status s = results.Write(doc, frame_stem(i)); !s.ok()) {
        fail(i, s.message());
        return;
      }
    }
    if (overlays.enabled()) {
      std::string warn;
      const Status s = overlays.Write(frame, options.overlay_layers, frame_stem(i), warn);
      if (!warn.empty() && !options.quiet) message("warning", frame_name(i), warn);
      if (!s.ok()) {
        fail(i, s.message());
        return;
      }
    }
    if (options.verbose) {
      const LineGroupingSummary& g = grouper.summary();
      const CubeStore& cubes = frame.gestalts.cubes();
      uint32_t shown = 0;
      for (uint32_t c = 0; c < cubes.Size(); ++c) shown += cubes.masked(CubeId(c)) ? 0 : 1;
      progress.Clear();
      std::fprintf(stderr,
                   "[%zu] %s: %u cube%s; %u lines, %u L, %u T, %u collinear, %u closures, "
                   "%u rectangles, %u flaps; %lld cycles (%s), %.2f ms\n",
                   i + 1, frame_name(i).c_str(), shown, shown == 1 ? "" : "s", g.lines,
                   g.l_junctions, g.t_junctions, g.collinearities, frame.gestalts.closures().Size(),
                   frame.gestalts.rectangles().Size(), frame.gestalts.flaps().Size(),
                   static_cast<long long>(g.cycles), StopReasonName(g.stop), frame.total_ms);
    }
    progress.Update(done, failures);
  };
  processor.Run(source, sink);
  graceful.reset();
  progress.Finish(done, failures);

  int status = failures == 0 ? kExitOk : kExitFrameErrors;
  if (is_stream) {
    if (video_source->ending() == StreamEnding::kBroken) {
      message("error", stream_name, video_source->ending_message());
      status = kExitStreamBroken;
    }
  }
  if (g_interrupted.load()) {
    const int signal = g_signal.load();
    message("warning", is_stream ? stream_name : "gestalt",
            std::string(signal == SIGTERM ? "terminated" : "interrupted") + "; the " +
                std::to_string(done) + " frames read are written");
    status = signal == SIGTERM ? kExitTerminated : kExitInterrupted;
  }
  if (!options.quiet) {
    const std::size_t ok = done - failures;
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    std::fprintf(stderr,
                 "gestalt: %zu of %zu frames processed (%zu failed), mean %.2f ms/frame, "
                 "%.1f frames/s, %d thread%s\n",
                 ok, done, failures, ok ? total_ms / static_cast<double>(ok) : 0.0,
                 secs > 0 ? static_cast<double>(done) / secs : 0.0, processor.threads(),
                 processor.threads() == 1 ? "" : "s");
  }
  return status;
}

}  // namespace gestalt
