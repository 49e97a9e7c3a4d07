// End-to-end tests of the `gestalt` command line (tools/detect_command.h), run as a user runs
// it: the built binary (GESTALT_BINARY, set by tests/CMakeLists.txt) in a temporary folder.
// Bad inputs give one stderr line each, naming the file and the problem, without stopping the
// other inputs; results follow shared/eval/README.md, and the line, ellipse and shape scorers
// accept them.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/image_files.h"
#include "tests/support/run_program.h"
#include "tests/support/shared_data.h"
#include "tests/support/synthetic_images.h"
#include "tests/support/temp_dir.h"

#ifndef GESTALT_DRAW_SCENE_BINARY
#error "GESTALT_DRAW_SCENE_BINARY must name the built gestalt_draw_scene executable"
#endif
#ifndef GESTALT_BINARY
#error "GESTALT_BINARY must name the built gestalt executable"
#endif

namespace gestalt {
namespace {

namespace fs = std::filesystem;
using testing::Quote;
using testing::ReadText;
using testing::RunProgram;
using testing::ScopedTempDir;
using testing::WriteBytes;
using Result = testing::ProgramResult;

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

Result RunGestalt(const std::vector<std::string>& args, const ScopedTempDir& dir) {
  return RunProgram(GESTALT_BINARY, args, dir);
}

// The rectangle every valid run detects: area-sampled, so its sides are exactly here.
const testing::RectF kRect{120.3, 90.7, 200.0, 120.0};

cv::Mat RectangleImage(cv::Size size = {640, 480}) {
  return testing::DrawFilledRectangle(size, kRect, 50, 200, /*anti_aliased=*/true);
}

void WriteImage(const fs::path& path, const cv::Mat& image) {
  ASSERT_TRUE(cv::imwrite(path.string(), image)) << path;
}

nlohmann::json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  return nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
}

// Runs shared/eval/evaluate.py on the results in `out` against the ground truth in
// dir/gt (every image must have a result); `figures` gets its --json output, `report` its
// printed tables.
void RunShapeEvaluator(const fs::path& evaluator, const ScopedTempDir& dir, const fs::path& out,
                       nlohmann::json& figures, std::string& report) {
  const Result eval = RunProgram("python3",
                                 {evaluator.string(), "--gt", dir.File("gt").string(), out.string(),
                                  "--json", dir.File("eval.json").string(), "--require-all"},
                                 dir);
  ASSERT_EQ(eval.exit_code, 0) << eval.out << eval.err;
  figures = ReadJson(dir.File("eval.json"));
  report = eval.out;
  ASSERT_TRUE(figures["runs"].is_array() && !figures["runs"].empty()) << figures.dump();
}

TEST(GestaltCli, HelpExitsZero) {
  ScopedTempDir dir;
  const Result top = RunGestalt({"--help"}, dir);
  EXPECT_EQ(top.exit_code, 0) << top.err;
  EXPECT_NE(top.out.find("detect"), std::string::npos) << top.out;
  const Result sub = RunGestalt({"detect", "--help"}, dir);
  EXPECT_EQ(sub.exit_code, 0) << sub.err;
  EXPECT_NE(sub.out.find("--budget-ms"), std::string::npos) << sub.out;
}

TEST(GestaltCli, VersionExitsZero) {
  ScopedTempDir dir;
  const Result r = RunGestalt({"--version"}, dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("gestalt ", 0), 0u) << r.out;
}

TEST(GestaltCli, UsageErrorsExitNonZero) {
  ScopedTempDir dir;
  EXPECT_NE(RunGestalt({}, dir).exit_code, 0);
  EXPECT_NE(RunGestalt({"detect"}, dir).exit_code, 0);  // no INPUT
  EXPECT_NE(RunGestalt({"detect", "--threads", "-1", "x.png"}, dir).exit_code, 0);
  EXPECT_NE(RunGestalt({"detect", "--budget-ms", "-5", "x.png"}, dir).exit_code, 0);
  const Result small = RunGestalt({"detect", "--max-size", "10", "x.png"}, dir);
  EXPECT_NE(small.exit_code, 0);
  EXPECT_NE(small.err.find("max_size"), std::string::npos) << small.err;
  EXPECT_NE(RunGestalt({"frobnicate"}, dir).exit_code, 0);
}

TEST(GestaltCli, ValidRunWritesJsonAndOverlay) {
  ScopedTempDir dir;
  WriteImage(dir.File("rect.png"), RectangleImage());
  const fs::path out = dir.File("out"), overlay = dir.File("overlay");
  const Result r = RunGestalt({"detect", "--out", out.string(), "--overlay", overlay.string(),
                               "--budget-ms", "50", dir.File("rect.png").string()},
                              dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const nlohmann::json doc = ReadJson(out / "rect.json");
  ASSERT_TRUE(doc.is_object()) << ReadText(out / "rect.json");
  for (const char* key :
       {"image", "width", "height", "budget_ms", "elapsed_ms", "shapes", "gestalts"}) {
    EXPECT_TRUE(doc.contains(key)) << key;
  }
  EXPECT_EQ(doc.value("image", ""), "rect.png");
  EXPECT_EQ(doc.value("width", 0), 640);
  EXPECT_EQ(doc.value("height", 0), 480);
  ASSERT_TRUE(doc["budget_ms"].is_number());
  EXPECT_EQ(doc["budget_ms"].get<double>(), 50.0);
  ASSERT_TRUE(doc["elapsed_ms"].is_number());
  EXPECT_GE(doc["elapsed_ms"].get<double>(), 0.0);
  EXPECT_TRUE(doc["shapes"].is_array());
  ASSERT_TRUE(doc["gestalts"].is_object());
  const nlohmann::json& lines = doc["gestalts"]["lines"];
  ASSERT_TRUE(lines.is_array());
  EXPECT_EQ(lines.size(), 4u);  // the rectangle's sides (engine/low_level_test.cc)
  for (const nlohmann::json& l : lines) {
    ASSERT_TRUE(l.is_array());
    ASSERT_EQ(l.size(), 4u);
    for (const nlohmann::json& v : l) EXPECT_TRUE(v.is_number());
  }

  const cv::Mat drawn = cv::imread((overlay / "rect.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(drawn.empty()) << "no overlay PNG";
  // Four panels of the image's size, 2 x 2 (Fig. 8 of the paper).
  EXPECT_EQ(drawn.size(), cv::Size(2 * 640, 2 * 480));
  EXPECT_EQ(drawn.channels(), 3);
  // Every level of the tree is written (how many a 50 ms run finds depends on the machine; the
  // cycle-budget test below checks the counts).
  for (const char* key : {"closures", "rectangles", "flaps", "cubes"}) {
    EXPECT_TRUE(doc["gestalts"][key].is_array()) << key;
  }
}

TEST(GestaltCli, BudgetDefaultsToTheDocumentedMilliseconds) {
  ScopedTempDir dir;
  WriteImage(dir.File("rect.png"), RectangleImage());
  const Result r = RunGestalt(
      {"detect", "-q", "--out", dir.File("out").string(), dir.File("rect.png").string()}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << "-q prints nothing on success: " << r.err;
  const nlohmann::json doc = ReadJson(dir.File("out") / "rect.json");
  ASSERT_TRUE(doc.contains("budget_ms"));
  EXPECT_EQ(doc["budget_ms"], 100.0);  // DetectOptions::budget_ms, documented in the README
}

TEST(GestaltCli, CycleBudgetHasNoMillisecondBudget) {
  ScopedTempDir dir;
  WriteImage(dir.File("rect.png"), RectangleImage());
  const Result r = RunGestalt({"detect", "-q", "--budget-cycles", "500", "--out",
                               dir.File("out").string(), dir.File("rect.png").string()},
                              dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json doc = ReadJson(dir.File("out") / "rect.json");
  EXPECT_TRUE(doc["budget_ms"].is_null());
  EXPECT_EQ(doc["budget_cycles"], 500);
  EXPECT_LE(doc["summary"]["grouping"]["cycles"].get<int64_t>(), 500);
}

TEST(GestaltCli, FolderInputProcessesItsImages) {
  ScopedTempDir dir;
  fs::create_directory(dir.File("in"));
  WriteImage(dir.File("in") / "b.png", RectangleImage({320, 240}));
  WriteImage(dir.File("in") / "a.jpg", RectangleImage({320, 240}));
  WriteBytes(dir.File("in") / "readme.txt", "not an image, and not picked up\n");
  const Result r = RunGestalt({"detect", "-q", "--threads", "2", "--out", dir.File("out").string(),
                               dir.File("in").string()},
                              dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir.File("out") / "a.json"));
  EXPECT_TRUE(fs::exists(dir.File("out") / "b.json"));
  EXPECT_FALSE(fs::exists(dir.File("out") / "readme.json"));
}

// One bad input: how to make it, the words its error line must contain, extra arguments.
struct BadInput {
  std::string name;  // test name suffix
  std::string file;  // the input, relative to the temporary folder
  std::function<void(const ScopedTempDir&)> make;
  std::string problem;
  std::vector<std::string> extra_args;
};

std::vector<BadInput> BadInputs() {
  return {
      {"MissingFile", "missing.png", [](const ScopedTempDir&) {}, "no such file", {}},
      {"TextFileNamedPng",
       "notes.png",
       [](const ScopedTempDir& d) { WriteBytes(d.File("notes.png"), "hello, world\n"); },
       "not an image",
       {}},
      {"TruncatedJpeg",
       "half.jpg",
       [](const ScopedTempDir& d) {
         const std::string jpeg = testing::EncodeImage(".jpg", RectangleImage());
         WriteBytes(d.File("half.jpg"), jpeg.substr(0, jpeg.size() / 2));
       },
       "truncated JPEG",
       {}},
      {"EmptyFile",
       "empty.png",
       [](const ScopedTempDir& d) { WriteBytes(d.File("empty.png"), ""); },
       "empty",
       {}},
      {"OverThePixelLimit",
       "big.png",
       [](const ScopedTempDir& d) {
         WriteImage(d.File("big.png"), RectangleImage({100, 100}));
       },
       "over the limit",
       {"--max-pixels", "5000"}},
      {"ZeroSizePng",
       "zero.png",
       [](const ScopedTempDir& d) { WriteBytes(d.File("zero.png"), testing::PngHeaderOnly(0, 0)); },
       "zero size",
       {}},
      {"DirectoryWithoutImages",
       "nothing_here",
       [](const ScopedTempDir& d) {
         fs::create_directory(d.File("nothing_here"));
         WriteBytes(d.File("nothing_here") / "notes.txt", "no images\n");
       },
       "no image files",
       {}},
      {"ClashingOutputName",
       "sub/good1.jpg",
       [](const ScopedTempDir& d) {
         fs::create_directory(d.File("sub"));
         WriteBytes(d.File("sub") / "good1.jpg",
                    testing::EncodeImage(".jpg", RectangleImage({60, 50})));
       },
       "clashes",
       {}},
  };
}

void PrintTo(const BadInput& b, std::ostream* os) { *os << b.name; }

// The good inputs around the bad one: small (under --max-pixels 5000), with a rectangle.
void MakeGoodInputs(const ScopedTempDir& dir) {
  for (const char* name : {"good1.png", "good2.png"}) {
    WriteImage(dir.File(name), RectangleImage({60, 50}));
  }
}

class BadInputTest : public ::testing::TestWithParam<std::tuple<BadInput, int>> {};

TEST_P(BadInputTest, OneErrorLineAndTheOtherInputsAreProcessed) {
  const auto& [bad, threads] = GetParam();
  ScopedTempDir dir;
  MakeGoodInputs(dir);
  bad.make(dir);
  const fs::path out = dir.File("out");
  std::vector<std::string> args = {"detect", "-q",        "--threads", std::to_string(threads),
                                   "--out",  out.string()};
  args.insert(args.end(), bad.extra_args.begin(), bad.extra_args.end());
  const fs::path bad_path = dir.File(bad.file);
  for (const std::string& in :
       {dir.File("good1.png").string(), bad_path.string(), dir.File("good2.png").string()}) {
    args.push_back(in);
  }
  const Result r = RunGestalt(args, dir);
  EXPECT_NE(r.exit_code, 0);
  const std::vector<std::string> err = Lines(r.err);
  ASSERT_EQ(err.size(), 1u) << r.err;
  EXPECT_NE(err[0].find(bad_path.string()), std::string::npos) << err[0];
  EXPECT_NE(err[0].find(bad.problem), std::string::npos) << err[0];
  EXPECT_TRUE(fs::exists(out / "good1.json"));
  EXPECT_TRUE(fs::exists(out / "good2.json"));
  if (bad.name != "ClashingOutputName") {  // a clash is named after the file that exists
    EXPECT_FALSE(fs::exists(out / (bad_path.stem().string() + ".json")));
  }
}

INSTANTIATE_TEST_SUITE_P(GestaltCli, BadInputTest,
                         ::testing::Combine(::testing::ValuesIn(BadInputs()),
                                            ::testing::Values(1, 2)),
                         [](const ::testing::TestParamInfo<std::tuple<BadInput, int>>& p) {
                           return std::get<0>(p.param).name + "Threads" +
                                  std::to_string(std::get<1>(p.param));
                         });

TEST(GestaltCli, EveryBadInputInOneRunGetsItsOwnLine) {
  ScopedTempDir dir;
  MakeGoodInputs(dir);
  std::vector<std::string> args = {"detect",
                                   "-q",
                                   "--threads",
                                   "2",
                                   "--out",
                                   dir.File("out").string(),
                                   dir.File("good1.png").string()};
  std::vector<BadInput> bad = BadInputs();
  std::erase_if(bad, [](const BadInput& b) { return !b.extra_args.empty(); });
  for (const BadInput& b : bad) {
    b.make(dir);
    args.push_back(dir.File(b.file).string());
  }
  args.push_back(dir.File("good2.png").string());
  const Result r = RunGestalt(args, dir);
  EXPECT_NE(r.exit_code, 0);
  const std::vector<std::string> err = Lines(r.err);
  ASSERT_EQ(err.size(), bad.size()) << r.err;
  // In input order, one line each.
  for (std::size_t i = 0; i < bad.size(); ++i) {
    EXPECT_NE(err[i].find(dir.File(bad[i].file).string()), std::string::npos) << err[i];
    EXPECT_NE(err[i].find(bad[i].problem), std::string::npos) << err[i];
  }
  EXPECT_TRUE(fs::exists(dir.File("out") / "good1.json"));
  EXPECT_TRUE(fs::exists(dir.File("out") / "good2.json"));
}

TEST(GestaltCli, SetOverridesAThresholdAndRejectsUnknownNamesAndBadValues) {
  ScopedTempDir dir;
  WriteImage(dir.File("rect.png"), RectangleImage());
  const std::string img = dir.File("rect.png").string();
  EXPECT_EQ(RunGestalt({"detect", "-q", "--budget-cycles", "100", "--set",
                        "closures.max_settled=16", "--set", "cubes.edge_closing=0", img},
                       dir)
                .exit_code,
            0);
  const Result unknown = RunGestalt({"detect", "-q", "--set", "nosuch.knob=1", img}, dir);
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("nosuch.knob"), std::string::npos) << unknown.err;
  EXPECT_NE(unknown.err.find("rectangles.min_support"), std::string::npos) << unknown.err;
  const Result bad = RunGestalt({"detect", "-q", "--set", "flaps.min_bend=abc", img}, dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("flaps.min_bend"), std::string::npos) << bad.err;
  const Result range = RunGestalt({"detect", "-q", "--set", "closures.max_paths=0", img}, dir);
  EXPECT_EQ(range.exit_code, 2);
  EXPECT_NE(range.err.find("max_paths"), std::string::npos) << range.err;
  const Result support =
      RunGestalt({"detect", "-q", "--set", "cylinders.min_inner_support=1.5", img}, dir);
  EXPECT_EQ(support.exit_code, 2);
  EXPECT_NE(support.err.find("cylinders.min_inner_support must be in [0"), std::string::npos)
      << support.err;
  const Result apex = RunGestalt({"detect", "-q", "--set", "cones.max_apex_angle=-1", img}, dir);
  EXPECT_EQ(apex.exit_code, 2);
  EXPECT_NE(apex.err.find("cones.max_apex_angle"), std::string::npos) << apex.err;
  // Integers must be whole, booleans 0 or 1: neither is rounded or read as "not zero".
  const Result half = RunGestalt({"detect", "-q", "--set", "growth.tangent_odds=1.5", img}, dir);
  EXPECT_EQ(half.exit_code, 2);
  EXPECT_NE(half.err.find("growth.tangent_odds: expected a whole number"), std::string::npos)
      << half.err;
  const Result huge = RunGestalt({"detect", "-q", "--set", "arcs.trials=1e12", img}, dir);
  EXPECT_EQ(huge.exit_code, 2);
  EXPECT_NE(huge.err.find("arcs.trials: expected a whole number"), std::string::npos) << huge.err;
  const Result two = RunGestalt({"detect", "-q", "--set", "ellipses.stroke_centres=2", img}, dir);
  EXPECT_EQ(two.exit_code, 2);
  EXPECT_NE(two.err.find("ellipses.stroke_centres: expected 0 or 1"), std::string::npos) << two.err;
  EXPECT_EQ(RunGestalt({"detect", "-q", "--budget-cycles", "100", "--set", "growth.tangent_odds=2",
                        "--set", "ellipses.stroke_centres=0", img},
                       dir)
                .exit_code,
            0);
}

TEST(GestaltCli, UnusableOutputFolderIsAnError) {
  ScopedTempDir dir;
  MakeGoodInputs(dir);
  WriteBytes(dir.File("taken"), "a file where the output folder should go\n");
  const Result r = RunGestalt(
      {"detect", "-q", "--out", dir.File("taken").string(), dir.File("good1.png").string()}, dir);
  EXPECT_NE(r.exit_code, 0);
  const std::vector<std::string> err = Lines(r.err);
  ASSERT_EQ(err.size(), 1u) << r.err;
  EXPECT_NE(err[0].find(dir.File("taken").string()), std::string::npos) << err[0];
}

// The line scorer of shared/eval accepts our output and finds the rectangle: precision and
// recall within 2 px and 10 degrees of its four sides (README.md, "Lines and ellipses").
constexpr double kMinRectangleF = 0.9;

TEST(GestaltCli, LineScorerAcceptsOutputAndFindsTheRectangle) {
  const std::optional<fs::path> scorer = testing::SharedPath("eval/evaluate_lines.py");
  if (!scorer) GTEST_SKIP() << "GESTALT_SHARED_DIR/eval/evaluate_lines.py not present";
  ScopedTempDir dir;
  if (RunProgram("sh", {"-c", "command -v python3"}, dir).exit_code != 0) {
    GTEST_SKIP() << "python3 not found";
  }
  WriteImage(dir.File("rect.png"), RectangleImage());
  fs::create_directory(dir.File("gt"));
  const double x0 = kRect.x, y0 = kRect.y, x1 = kRect.x + kRect.width, y1 = kRect.y + kRect.height;
  std::ostringstream gt;
  gt << "# the four sides of the drawn rectangle, 0-based pixel centres\n";
  gt << x0 << ' ' << y0 << ' ' << x1 << ' ' << y0 << '\n';
  gt << x1 << ' ' << y0 << ' ' << x1 << ' ' << y1 << '\n';
  gt << x1 << ' ' << y1 << ' ' << x0 << ' ' << y1 << '\n';
  gt << x0 << ' ' << y1 << ' ' << x0 << ' ' << y0 << '\n';
  WriteBytes(dir.File("gt") / "rect_gt.txt", gt.str());

  const fs::path out = dir.File("out");
  const Result detect =
      RunGestalt({"detect", "-q", "--out", out.string(), dir.File("rect.png").string()}, dir);
  ASSERT_EQ(detect.exit_code, 0) << detect.err;
  const Result eval = RunProgram(
      "python3", {scorer->string(), "--gt-dir", dir.File("gt").string(), out.string()}, dir);
  ASSERT_EQ(eval.exit_code, 0) << eval.out << eval.err;

  // A header row naming the columns, then one row per results folder.
  const std::vector<std::string> rows = Lines(eval.out);
  ASSERT_GE(rows.size(), 2u) << eval.out;
  auto tokens = [](const std::string& row) {
    std::istringstream in(row);
    std::vector<std::string> t;
    for (std::string s; in >> s;) t.push_back(s);
    return t;
  };
  const std::vector<std::string> header = tokens(rows[0]);
  const std::vector<std::string> values = tokens(rows[1]);
  const auto column = std::find(header.begin(), header.end(), "F");
  ASSERT_NE(column, header.end()) << rows[0];
  ASSERT_EQ(values.size(), header.size()) << rows[1];
  const std::string f_text = values[static_cast<std::size_t>(column - header.begin())];
  ASSERT_NE(f_text, "-") << eval.out;
  EXPECT_GT(std::stod(f_text), kMinRectangleF) << eval.out;
}

// The ellipse scorer of shared/eval (evaluate_ellipses.py) accepts our gestalts.ellipses and
// matches a drawn ellipse: one true positive, no false positive, against a ground-truth file
// in the benchmark's text format (gt_<image file name>.txt: N, then N lines xc yc a b theta,
// theta in radians).
TEST(GestaltCli, EllipseScorerAcceptsOutputAndFindsTheDrawnEllipse) {
  const std::optional<fs::path> scorer = testing::SharedPath("eval/evaluate_ellipses.py");
  if (!scorer) GTEST_SKIP() << "GESTALT_SHARED_DIR/eval/evaluate_ellipses.py not present";
  ScopedTempDir dir;
  if (RunProgram("sh", {"-c", "command -v python3"}, dir).exit_code != 0) {
    GTEST_SKIP() << "python3 not found";
  }
  // A filled 90 x 50 ellipse at 30 degrees, antialiased, mildly blurred.
  constexpr double kCx = 300.4, kCy = 230.7, kA = 90, kB = 50, kAngleDegrees = 30;
  constexpr int kShift = 8;
  cv::Mat image = testing::FlatImage({640, 480}, 200);
  cv::ellipse(image,
              cv::Point(static_cast<int>(std::lround(kCx * (1 << kShift))),
                        static_cast<int>(std::lround(kCy * (1 << kShift)))),
              cv::Size(static_cast<int>(kA * (1 << kShift)), static_cast<int>(kB * (1 << kShift))),
              kAngleDegrees, 0, 360, cv::Scalar(60), cv::FILLED, cv::LINE_AA, kShift);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.0);
  fs::create_directory(dir.File("img"));
  fs::create_directory(dir.File("gt"));
  WriteImage(dir.File("img") / "ellipse.png", image);
  std::ostringstream gt;
  gt.precision(17);
  gt << "1\n"
     << kCx << ' ' << kCy << ' ' << kA << ' ' << kB << ' ' << kAngleDegrees * std::numbers::pi / 180
     << '\n';
  WriteBytes(dir.File("gt") / "gt_ellipse.png.txt", gt.str());

  const fs::path out = dir.File("out");
  const Result detect =
      RunGestalt({"detect", "-q", "--out", out.string(), dir.File("img").string()}, dir);
  ASSERT_EQ(detect.exit_code, 0) << detect.err;
  const nlohmann::json doc = ReadJson(out / "ellipse.json");
  const nlohmann::json& ellipses = doc["gestalts"]["ellipses"];
  ASSERT_TRUE(ellipses.is_array()) << doc.dump();
  ASSERT_EQ(ellipses.size(), 1u) << ellipses.dump();
  ASSERT_TRUE(ellipses[0].is_array() && ellipses[0].size() == 5u) << ellipses.dump();
  // [cx, cy, a, b, angle_deg]; the drawn boundary is about 0.6 px outside the nominal axes
  // (tests/engine/ellipses_test.cc, DrawnEllipse).
  EXPECT_NEAR(ellipses[0][0].get<double>(), kCx, 0.5);
  EXPECT_NEAR(ellipses[0][1].get<double>(), kCy, 0.5);
  EXPECT_NEAR(ellipses[0][2].get<double>(), kA, 1.0);
  EXPECT_NEAR(ellipses[0][3].get<double>(), kB, 1.0);
  EXPECT_NEAR(ellipses[0][4].get<double>(), kAngleDegrees, 1.0);
  // No cylinder here: the frame reports the stage's one ellipse, with its id and no verdict.
  EXPECT_EQ(doc["gestalts"]["stage_ellipses"], ellipses);
  EXPECT_EQ(doc["gestalts"]["ellipse_ids"], nlohmann::json::array({0}));
  EXPECT_TRUE(doc["gestalts"]["ellipse_verdicts"].empty()) << doc["gestalts"].dump();
  ASSERT_TRUE(doc["gestalts"]["arcs"].is_array());
  EXPECT_FALSE(doc["gestalts"]["arcs"].empty());
  for (const nlohmann::json& arc : doc["gestalts"]["arcs"]) {
    ASSERT_TRUE(arc.is_array() && arc.size() == 5u) << arc.dump();  // cx, cy, r, start, span
  }

  const Result eval = RunProgram("python3",
                                 {scorer->string(), "--gt", dir.File("gt").string(), "--json",
                                  dir.File("eval.json").string(), out.string()},
                                 dir);
  ASSERT_EQ(eval.exit_code, 0) << eval.out << eval.err;
  const nlohmann::json figures = ReadJson(dir.File("eval.json"));
  ASSERT_TRUE(figures.is_array() && figures.size() == 1u) << figures.dump();
  EXPECT_EQ(figures[0]["GT"], 1) << eval.out;
  EXPECT_EQ(figures[0]["TP"], 1) << eval.out;
  EXPECT_EQ(figures[0]["FP"], 0) << eval.out;
}

// The shape evaluator of shared/eval accepts our output (shapes, gestalts) and matches the
// drawn cube: a cube image with a GT file made from the drawn silhouette gives recall 1.
TEST(GestaltCli, ShapeEvaluatorAcceptsOutputAndFindsTheDrawnCube) {
  const std::optional<fs::path> evaluator = testing::SharedPath("eval/evaluate.py");
  if (!evaluator) GTEST_SKIP() << "GESTALT_SHARED_DIR/eval/evaluate.py not present";
  ScopedTempDir dir;
  if (RunProgram("sh", {"-c", "command -v python3"}, dir).exit_code != 0) {
    GTEST_SKIP() << "python3 not found";
  }
  // Three flat-shaded faces meeting at c, edges c -> c + e[k].
  const cv::Point2d c(330, 250);
  const cv::Point2d e[3] = {{2, 92}, {-104, -28}, {96, -36}};
  cv::Mat image = testing::FlatImage({640, 480}, 40);
  const uint8_t greys[3] = {140, 210, 90};
  for (int k = 0; k < 3; ++k) {
    const cv::Point2d a = e[k], b = e[(k + 1) % 3];
    testing::FillPolygon(image, {c, c + a, c + a + b, c + b}, greys[k]);
  }
  fs::create_directory(dir.File("gt"));
  fs::create_directory(dir.File("img"));
  WriteImage(dir.File("img") / "cube.png", image);
  nlohmann::json outline = nlohmann::json::array();
  // The silhouette, in the evaluator's orientation (it takes the hull anyway).
  for (const cv::Point2d& p :
       {c + e[0], c + e[0] + e[1], c + e[1], c + e[1] + e[2], c + e[2], c + e[2] + e[0]}) {
    outline.push_back({p.x, p.y});
  }
  const nlohmann::json gt = {
      {"image", "cube.png"},
      {"width", 640},
      {"height", 480},
      {"objects",
       {{{"id", 0}, {"type", "cube"}, {"visible_fraction", 1.0}, {"outline", outline}}}}};
  WriteBytes(dir.File("gt") / "cube.json", gt.dump());

  const fs::path out = dir.File("out");
  const Result detect = RunGestalt(
      {"detect", "-q", "--budget-cycles", "40000", "--out", out.string(), dir.File("img").string()},
      dir);
  ASSERT_EQ(detect.exit_code, 0) << detect.err;
  const nlohmann::json doc = ReadJson(out / "cube.json");
  ASSERT_TRUE(doc["shapes"].is_array());
  ASSERT_FALSE(doc["shapes"].empty());
  for (const char* key : {"closures", "rectangles", "flaps", "cubes"}) {
    EXPECT_TRUE(doc["gestalts"][key].is_array()) << key;
  }
  nlohmann::json figures;
  std::string report;
  ASSERT_NO_FATAL_FAILURE(RunShapeEvaluator(*evaluator, dir, out, figures, report));
  const nlohmann::json& cube = figures["runs"][0]["per_class"]["cube"];
  EXPECT_EQ(cube["recall"], 1.0) << report;
  EXPECT_EQ(cube["precision"], 1.0) << report;
}

// A frame larger than --max-size is detected on a copy scaled down to it, and its results are
// in the input's pixels: the cube drawn at twice the size of the test above is found at its own
// vertices, and the document says at which working size it was detected.
TEST(GestaltCli, LargeFramesAreDetectedScaledDownAndReportedInTheirOwnPixels) {
  ScopedTempDir dir;
  const cv::Point2d c(660.5, 500.5);
  const cv::Point2d e[3] = {{4, 184}, {-208, -56}, {192, -72}};
  cv::Mat image = testing::FlatImage({1280, 960}, 40);
  const uint8_t greys[3] = {140, 210, 90};
  std::vector<cv::Point2d> corners = {c};
  for (int k = 0; k < 3; ++k) {
    const cv::Point2d a = e[k], b = e[(k + 1) % 3];
    testing::FillPolygon(image, {c, c + a, c + a + b, c + b}, greys[k]);
    corners.push_back(c + a);
    corners.push_back(c + a + b);
  }
  fs::create_directory(dir.File("img"));
  WriteImage(dir.File("img") / "cube.png", image);
  for (const int max_size : {640, 0}) {
    SCOPED_TRACE(max_size);
    const fs::path out = dir.File("out" + std::to_string(max_size));
    const Result detect =
        RunGestalt({"detect", "-q", "--budget-cycles", "40000", "--max-size",
                    std::to_string(max_size), "--out", out.string(), dir.File("img").string()},
                   dir);
    ASSERT_EQ(detect.exit_code, 0) << detect.err;
    const nlohmann::json doc = ReadJson(out / "cube.json");
    EXPECT_EQ(doc["width"], 1280);
    EXPECT_EQ(doc["height"], 960);
    if (max_size > 0) {
      EXPECT_EQ(doc["working_size"], nlohmann::json::array({640, 480}));
    } else {
      EXPECT_FALSE(doc.contains("working_size"));
    }
    if (max_size == 0) continue;  // at full size the faces' lines are another matter
    const nlohmann::json* cube = nullptr;
    for (const auto& shape : doc["shapes"]) {
      if (shape["type"] == "cube") cube = &shape;
    }
    ASSERT_NE(cube, nullptr) << doc["shapes"].dump();
    ASSERT_EQ((*cube)["vertices"].size(), 7u);
    // Within 2 px at the working size: 4 px here.
    for (const auto& v : (*cube)["vertices"]) {
      const cv::Point2d p(v[0].get<double>(), v[1].get<double>());
      double nearest = 1e9;
      for (const cv::Point2d& q : corners) nearest = std::min(nearest, cv::norm(p - q));
      EXPECT_LT(nearest, 4.0) << v.dump();
    }
    // Lines too are in the input's pixels: every one inside the 1280 x 960 frame, and some
    // beyond the working size's 640 x 480.
    double reach = 0;
    for (const auto& l : doc["gestalts"]["lines"]) {
      for (int k = 0; k < 4; ++k) {
        EXPECT_LE(l[k].get<double>(), k % 2 == 0 ? 1279.5 : 959.5);
        reach = std::max(reach, l[k].get<double>());
      }
    }
    EXPECT_GT(reach, 700);
  }
}

// A drawn standing cylinder and a cone: both in `shapes`, both found by the evaluator (issue 6:
// the JSON passes the evaluator).
TEST(GestaltCli, ShapeEvaluatorFindsTheDrawnCylinderAndCone) {
  const std::optional<fs::path> evaluator = testing::SharedPath("eval/evaluate.py");
  if (!evaluator) GTEST_SKIP() << "GESTALT_SHARED_DIR/eval/evaluate.py not present";
  ScopedTempDir dir;
  if (RunProgram("sh", {"-c", "command -v python3"}, dir).exit_code != 0) {
    GTEST_SKIP() << "python3 not found";
  }
  const auto ellipse = [](double cx, double cy, double a, double b) {
    std::vector<cv::Point2d> p;
    for (int k = 0; k < 64; ++k) {
      const double t = 2 * 3.14159265358979323846 * k / 64;
      p.push_back({cx + a * std::cos(t), cy + b * std::sin(t)});
    }
    return p;
  };
  const auto hull = [](const std::vector<cv::Point2d>& p) {
    std::vector<cv::Point2f> f(p.begin(), p.end()), h;
    cv::convexHull(f, h);
    return std::vector<cv::Point2d>(h.begin(), h.end());
  };
  cv::Mat image = testing::FlatImage({640, 480}, 200);
  std::vector<cv::Point2d> cylinder = ellipse(200, 150, 40, 18);
  for (const auto& p : ellipse(200, 290, 40, 18)) cylinder.push_back(p);
  cylinder = hull(cylinder);
  testing::FillPolygon(image, cylinder, 90);
  testing::FillPolygon(image, ellipse(200, 150, 40, 18), 150);
  std::vector<cv::Point2d> cone = ellipse(450, 300, 36, 9);
  cone.push_back({450, 120});
  cone = hull(cone);
  // Grey 130: a cone of far higher contrast (70 on 200) lifts the adaptive edge threshold of
  // the whole image (reference 2.1: the mean suppressed magnitude) above the cap's lower rim
  // (150 on 90), and the cap is then no ellipse (docs/RESULTS.md, "Cylinders and cones").
  testing::FillPolygon(image, cone, 130);
  fs::create_directory(dir.File("gt"));
  fs::create_directory(dir.File("img"));
  WriteImage(dir.File("img") / "curved.png", image);
  const auto outline = [](const std::vector<cv::Point2d>& p) {
    nlohmann::json o = nlohmann::json::array();
    for (const auto& q : p) o.push_back({q.x, q.y});
    return o;
  };
  const nlohmann::json gt = {
      {"image", "curved.png"},
      {"width", 640},
      {"height", 480},
      {"objects",
       {{{"id", 0},
         {"type", "cylinder"},
         {"visible_fraction", 1.0},
         {"outline", outline(cylinder)}},
        {{"id", 1}, {"type", "cone"}, {"visible_fraction", 1.0}, {"outline", outline(cone)}}}}};
  WriteBytes(dir.File("gt") / "curved.json", gt.dump());
  const fs::path out = dir.File("out");
  const Result detect = RunGestalt(
      {"detect", "-q", "--budget-cycles", "40000", "--out", out.string(), dir.File("img").string()},
      dir);
  ASSERT_EQ(detect.exit_code, 0) << detect.err;
  const nlohmann::json doc = ReadJson(out / "curved.json");
  for (const char* key : {"e_junctions", "ext_ellipses", "apexes", "cylinders", "cones"}) {
    EXPECT_TRUE(doc["gestalts"][key].is_array()) << key;
  }
  nlohmann::json figures;
  std::string report;
  ASSERT_NO_FATAL_FAILURE(RunShapeEvaluator(*evaluator, dir, out, figures, report));
  for (const char* cls : {"cylinder", "cone"}) {
    const nlohmann::json& m = figures["runs"][0]["per_class"][cls];
    EXPECT_EQ(m["recall"], 1.0) << cls << "\n" << report;
    EXPECT_EQ(m["precision"], 1.0) << cls << "\n" << report;
  }
}

// The quick start's sample scene (tools/samples/scene_plain.jpg, drawn by
// gestalt_draw_scene): every shape in it is found, and nothing else -- the shaded cube by its
// three faces, the box of one colour by its silhouette, both cylinders and the cone, and no box
// on the lying cylinder's cap.
TEST(GestaltCli, DrawnSampleSceneGivesEveryShapeOnce) {
  ScopedTempDir dir;
  const fs::path image = dir.File("scene.jpg");
  const Result draw = RunProgram(GESTALT_DRAW_SCENE_BINARY, {"--out", image.string()}, dir);
  ASSERT_EQ(draw.exit_code, 0) << draw.err;
  const fs::path out = dir.File("out");
  const Result detect = RunGestalt(
      {"detect", "-q", "--budget-cycles", "40000", "--out", out.string(), image.string()}, dir);
  ASSERT_EQ(detect.exit_code, 0) << detect.err;
  const nlohmann::json doc = ReadJson(out / "scene.json");
  std::map<std::string, int> kinds, types;
  for (const auto& shape : doc["shapes"]) {
    const std::string type = shape["type"];
    ++types[type];
    ++kinds[type + "/" + shape["kind"].get<std::string>()];
  }
  EXPECT_EQ(kinds["cube/three_flaps"], 1) << doc["shapes"].dump();
  EXPECT_EQ(kinds["cube/silhouette"], 1) << doc["shapes"].dump();
  EXPECT_EQ(doc["shapes"].size(), 5u) << doc["shapes"].dump();  // + 2 cylinders and a cone
  EXPECT_EQ(types["cylinder"], 2);
  EXPECT_EQ(types["cone"], 1);
}

}  // namespace
}  // namespace gestalt
