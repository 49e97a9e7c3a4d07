// Where GestaltCapacity's defaults come from, and the check that they hold: runs one reused
// LowLevelFrame + GestaltTree (as a stream's frame slot) over every image of the given
// folders, in name order, and prints
//   - per folder, the operator-new calls of the Gestalt stage (Prepare + Run) per frame after
//     the first --skip frames (and of the low-level stage);
//   - over all folders, the largest GestaltTree::Used() count of every GestaltCapacity field
//     and the frame that reached it;
//   - with --reserve, the tree first reserves GestaltCapacity{} (as StreamProcessor::WarmUp
//     does), and the heap bytes that reservation takes.
//
//   bench/engine_capacity_survey [--reserve] [--skip N] BUDGET DIR...
//   BUDGET: N (growth cycles per frame) or Nms (wall-clock milliseconds of GestaltTree::Run;
//   a stream's millisecond budget also covers the low-level stage, so this grows further).
#include <malloc.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/gestalt_tree.h"
#include "engine/low_level.h"
#include "pipeline/image_io.h"
#include "tools/allocation_hook.h"

namespace {

namespace fs = std::filesystem;
using gestalt::GestaltCapacity;

struct Field {
  const char* name;
  uint32_t GestaltCapacity::*top = nullptr;
  uint32_t gestalt::LineGroupingCapacity::*grouping = nullptr;
  uint32_t Get(const GestaltCapacity& c) const { return top ? c.*top : c.grouping.*grouping; }
};

const Field kFields[] = {
    {"lines", nullptr, &gestalt::LineGroupingCapacity::lines},
    {"line_pieces", nullptr, &gestalt::LineGroupingCapacity::line_pieces},
    {"collinearities", nullptr, &gestalt::LineGroupingCapacity::collinearities},
    {"l_junctions", nullptr, &gestalt::LineGroupingCapacity::l_junctions},
    {"t_junctions", nullptr, &gestalt::LineGroupingCapacity::t_junctions},
    {"line_end_links", nullptr, &gestalt::LineGroupingCapacity::line_end_links},
    {"step_hits", nullptr, &gestalt::LineGroupingCapacity::step_hits},
    {"overflow_words", nullptr, &gestalt::LineGroupingCapacity::overflow_words},
    {"e_junctions", nullptr, &gestalt::LineGroupingCapacity::e_junctions},
    {"apexes", nullptr, &gestalt::LineGroupingCapacity::apexes},
    {"ellipses", nullptr, &gestalt::LineGroupingCapacity::ellipses},
    {"closures", &GestaltCapacity::closures},
    {"closure_steps", &GestaltCapacity::closure_steps},
    {"closure_lines", &GestaltCapacity::closure_lines},
    {"closure_heap", &GestaltCapacity::closure_heap},
    {"rectangles", &GestaltCapacity::rectangles},
    {"rectangle_keys", &GestaltCapacity::rectangle_keys},
    {"flaps", &GestaltCapacity::flaps},
    {"cubes", &GestaltCapacity::cubes},
    {"cube_keys", &GestaltCapacity::cube_keys},
    {"cube_candidates", &GestaltCapacity::cube_candidates},
    {"cylinders", &GestaltCapacity::cylinders},
    {"cylinder_keys", &GestaltCapacity::cylinder_keys},
    {"rim_arcs", &GestaltCapacity::rim_arcs},
    {"cones", &GestaltCapacity::cones},
};
constexpr std::size_t kFieldCount = sizeof(kFields) / sizeof(kFields[0]);

std::size_t HeapBytes() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

int64_t Count(const auto& fn) {
  gestalt::allocation_hook::StartThreadCount();
  fn();
  gestalt::allocation_hook::StopThreadCount();
  return gestalt::allocation_hook::ThreadAllocations();
}

}  // namespace

int main(int argc, char** argv) {
  bool reserve = false;
  int skip = 5;
  std::vector<std::string> args;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--reserve") == 0) {
      reserve = true;
    } else if (std::strcmp(argv[i], "--skip") == 0 && i + 1 < argc) {
      skip = std::stoi(argv[++i]);
    } else {
      args.emplace_back(argv[i]);
    }
  }
  if (args.size() < 2) {
    std::fprintf(stderr, "usage: %s [--reserve] [--skip N] BUDGET DIR...\n", argv[0]);
    return 2;
  }
  const std::string& b = args[0];
  const bool ms = b.size() > 2 && b.compare(b.size() - 2, 2, "ms") == 0;
  const gestalt::Budget budget =
      ms ? gestalt::Budget::Milliseconds(std::stod(b)) : gestalt::Budget::Cycles(std::stoll(b));

  gestalt::LowLevelFrame frame;
  gestalt::GestaltTree tree;
  const gestalt::GestaltOptions options;
  if (reserve) {
    const std::size_t before = HeapBytes();
    tree.Reserve(GestaltCapacity{});
    std::printf("Reserve(GestaltCapacity{}): %.2f MB of heap\n",
                static_cast<double>(HeapBytes() - before) / 1e6);
  }
  uint32_t top[kFieldCount] = {};
  std::string where[kFieldCount];
  std::vector<uint8_t> bytes;
  cv::Mat image, gray;
  for (std::size_t d = 1; d < args.size(); ++d) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(args[d])) {
      if (gestalt::HasImageExtension(e.path())) files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    int64_t total = 0, low_level = 0, worst = 0, frames = 0, with = 0;
    long last = -1;
    double longest_ms = 0;
    for (std::size_t i = 0; i < files.size(); ++i) {
      if (!gestalt::ReadImageFile(files[i], {}, bytes, image).ok() ||
          !gestalt::ToGray8(image, gray).ok()) {
        std::fprintf(stderr, "cannot read %s\n", files[i].c_str());
        return 1;
      }
      const int64_t ll =
          Count([&] { gestalt::RunLowLevelSerial(gestalt::ViewOf(gray), {}, frame); });
      const int64_t n = Count([&] {
        tree.Prepare(frame, options);
        longest_ms = std::max(longest_ms, tree.Run(budget).elapsed_ms);
      });
      const GestaltCapacity used = tree.Used();
      for (std::size_t k = 0; k < kFieldCount; ++k) {
        if (kFields[k].Get(used) > top[k]) {
          top[k] = kFields[k].Get(used);
          where[k] = files[i].filename().string();
        }
      }
      if (static_cast<int>(i) < skip) continue;
      ++frames;
      total += n;
      low_level += ll;
      worst = std::max(worst, n);
      if (n > 0) {
        ++with;
        last = static_cast<long>(i);
      }
    }
    std::printf(
        "%s at %s%s: %lld frames after the first %d: %lld allocations (%.2f per frame), in %lld "
        "frames (last: frame %ld), at most %lld in one; low-level stage %lld; longest Run "
        "%.1f ms\n",
        args[d].c_str(), b.c_str(), reserve ? ", reserved" : "", static_cast<long long>(frames),
        skip, static_cast<long long>(total),
        frames ? static_cast<double>(total) / static_cast<double>(frames) : 0.0,
        static_cast<long long>(with), last, static_cast<long long>(worst),
        static_cast<long long>(low_level), longest_ms);
  }
  const GestaltCapacity defaults;
  std::printf("%-16s %9s %9s  %s\n", "largest", "used", "default", "frame");
  for (std::size_t k = 0; k < kFieldCount; ++k) {
    std::printf("%-16s %9u %9u  %s\n", kFields[k].name, top[k], kFields[k].Get(defaults),
                where[k].c_str());
  }
  return 0;
}
