// Tests of gestalt_plot_curve (tools/plot_curve.cc) and tools/anytime_sweep.sh, run as a user
// runs them: the built binaries (GESTALT_PLOT_CURVE_BINARY, GESTALT_BINARY, set by
// tests/CMakeLists.txt) in a temporary folder. The plotter must write a PNG of the asked size
// from evaluate.py --json output -- also when the detector found nothing (recall 0, precision
// null) -- and exit 2 with a message naming the file and field on unreadable or malformed input.
// The tests that run evaluate.py need GESTALT_SHARED_DIR/eval and python3; the rest need nothing.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/image_files.h"
#include "tests/support/run_program.h"
#include "tests/support/shared_data.h"
#include "tests/support/temp_dir.h"

#ifndef GESTALT_PLOT_CURVE_BINARY
#error "GESTALT_PLOT_CURVE_BINARY must name the built gestalt_plot_curve executable"
#endif
#ifndef GESTALT_BINARY
#error "GESTALT_BINARY must name the built gestalt executable"
#endif

namespace gestalt {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::Quote;
using testing::ReadText;
using testing::RunProgram;
using testing::ScopedTempDir;
using testing::WriteBytes;
using Result = testing::ProgramResult;

// prefix + i + suffix, appended piece by piece: GCC 12 warns falsely (-Wrestrict) on
// "literal" + std::string.
std::string Numbered(const std::string& prefix, std::size_t i, const std::string& suffix = "") {
  std::string s = prefix;
  s.append(std::to_string(i)).append(suffix);
  return s;
}

Result RunPlot(const std::vector<std::string>& args, const ScopedTempDir& dir) {
  return RunProgram(GESTALT_PLOT_CURVE_BINARY, args, dir);
}

// One run of evaluate.py --json output, with the fields the plotter reads (and a few others).
json RunJson(double budget_ms, std::optional<double> cube_recall,
             std::optional<double> cube_precision, const std::string& results_dir) {
  const auto figure = [](std::optional<double> v) { return v ? json(*v) : json(nullptr); };
  json cls = {{"gt", 10},
              {"detected", 0},
              {"recall", figure(cube_recall)},
              {"false_positives", 0},
              {"precision", figure(cube_precision)}};
  json other = {{"gt", 4}, {"detected", 2}, {"recall", 0.5}, {"precision", 1.0}};
  return {{"results_dir", results_dir},
          {"per_class", {{"cube", cls}, {"cylinder", other}, {"cone", other}}},
          {"overall", {{"recall", 0.4}, {"precision", 0.9}, {"mean_elapsed_ms", 3.0}}},
          {"timing", {{"images", 3}, {"budget_ms", budget_ms}, {"images_over_budget", 0}}}};
}

json CurveDoc(const std::string& gt_dir, const std::vector<json>& runs) {
  return {{"gt_dir", gt_dir}, {"settings", {{"iou", 0.5}, {"min_visible", 0.5}}}, {"runs", runs}};
}

fs::path WriteJson(const ScopedTempDir& dir, const std::string& name, const json& doc) {
  const fs::path p = dir.File(name);
  WriteBytes(p, doc.dump(1));
  return p;
}

fs::path RisingCurve(const ScopedTempDir& dir, const std::string& name, const std::string& gt) {
  // In command-line order, not sorted by budget (as evaluate.py writes `runs`).
  return WriteJson(dir, name,
                   CurveDoc(gt, {RunJson(50.0, 0.7, 0.9, "b50"), RunJson(5.0, 0.1, 0.5, "b5"),
                                 RunJson(350.0, 0.95, 0.97, "b350")}));
}

// Pixels close to `bgr` (the plotter's palette colours are exact in the middle of a line).
int CountColour(const cv::Mat& img, const cv::Vec3b& bgr, int tolerance = 12) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - bgr[0]) <= tolerance && std::abs(p[1] - bgr[1]) <= tolerance &&
          std::abs(p[2] - bgr[2]) <= tolerance) {
        ++n;
      }
    }
  }
  return n;
}

const cv::Vec3b kFirstColour(180, 119, 31);   // Palette entry 0 (blue).
const cv::Vec3b kSecondColour(14, 127, 255);  // Palette entry 1 (orange).

TEST(PlotCurveTest, WritesPngOfTheDefaultSizeWithTheCurveDrawn) {
  ScopedTempDir dir;
  const fs::path curve = RisingCurve(dir, "curve.json", "/data/synth/playground/");
  const fs::path png = dir.File("curve.png");
  const Result r = RunPlot({curve.string(), "--out", png.string()}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const cv::Mat img = cv::imread(png.string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 900);
  EXPECT_EQ(img.rows, 560);
  EXPECT_EQ(img.type(), CV_8UC3);
  EXPECT_EQ(img.at<cv::Vec3b>(0, 0), cv::Vec3b(255, 255, 255));  // White background.
  EXPECT_GT(CountColour(img, kFirstColour), 200);                // Recall, precision, legend.
  EXPECT_EQ(CountColour(img, kSecondColour), 0);                 // Only one dataset.
}

TEST(PlotCurveTest, SeveralDatasetsAndTheAskedSize) {
  ScopedTempDir dir;
  const fs::path a = RisingCurve(dir, "a.json", "playground");
  const fs::path b = RisingCurve(dir, "b.json", "clutter");
  const fs::path png = dir.File("both.png");
  const Result r = RunPlot({a.string(), b.string(), "--out", png.string(), "--class", "cylinder",
                            "--title", "two datasets", "--width", "640", "--height", "400"},
                           dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const cv::Mat img = cv::imread(png.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.rows, 400);
  EXPECT_GT(CountColour(img, kFirstColour), 50);
  EXPECT_GT(CountColour(img, kSecondColour), 50);
}

TEST(PlotCurveTest, SameInputGivesTheSamePngBytes) {
  ScopedTempDir dir;
  const fs::path curve = RisingCurve(dir, "curve.json", "playground");
  ASSERT_EQ(RunPlot({curve.string(), "--out", dir.File("1.png").string()}, dir).exit_code, 0);
  ASSERT_EQ(RunPlot({curve.string(), "--out", dir.File("2.png").string()}, dir).exit_code, 0);
  const std::string first = ReadText(dir.File("1.png"));
  EXPECT_FALSE(first.empty());
  EXPECT_EQ(first, ReadText(dir.File("2.png")));
}

// What the detector gives today (no shapes yet): recall 0 and precision null at every budget.
TEST(PlotCurveTest, NoDetectionsAtAllStillGivesAPlot) {
  ScopedTempDir dir;
  const fs::path curve = WriteJson(
      dir, "curve.json",
      CurveDoc("playground",
               {RunJson(5.0, 0.0, std::nullopt, "b5"), RunJson(20.0, 0.0, std::nullopt, "b20")}));
  const fs::path png = dir.File("curve.png");
  const Result r = RunPlot({curve.string(), "--out", png.string()}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const cv::Mat img = cv::imread(png.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.size(), cv::Size(900, 560));
  EXPECT_GT(CountColour(img, kFirstColour), 50);  // The recall line at 0.
}

// A single run, a run without budget (skipped, with a warning) and a budget of 0 (linear axis).
TEST(PlotCurveTest, SingleRunNullBudgetAndZeroBudget) {
  ScopedTempDir dir;
  json no_budget = RunJson(1.0, 0.5, 0.5, "none");
  no_budget["timing"]["budget_ms"] = nullptr;
  const fs::path curve = WriteJson(
      dir, "curve.json", CurveDoc("playground", {RunJson(0.0, 0.2, 0.4, "b0"), no_budget}));
  const Result r = RunPlot({curve.string(), "--out", dir.File("curve.png").string()}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("without a budget_ms"), std::string::npos) << r.err;
  EXPECT_EQ(cv::imread(dir.File("curve.png").string()).size(), cv::Size(900, 560));
}

TEST(PlotCurveTest, MalformedJsonExits2NamingTheFile) {
  ScopedTempDir dir;
  const fs::path bad = dir.File("broken.json");
  WriteBytes(bad, R"({"runs": [{"timing": {"budget_ms": 5)");
  const fs::path png = dir.File("curve.png");
  const Result r = RunPlot({bad.string(), "--out", png.string()}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(bad.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not valid JSON"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(png));
}

TEST(PlotCurveTest, WrongFieldsExit2NamingTheField) {
  ScopedTempDir dir;
  struct Case {
    json doc;
    std::string expected;
  };
  json string_recall =
      CurveDoc("p", {RunJson(5.0, 0.1, 0.2, "b5"), RunJson(10.0, 0.1, 0.2, "b10")});
  string_recall["runs"][1]["per_class"]["cube"]["recall"] = "high";
  json no_class = CurveDoc("p", {RunJson(5.0, 0.1, 0.2, "b5")});
  no_class["runs"][0]["per_class"].erase("cube");
  json big_precision = CurveDoc("p", {RunJson(5.0, 0.1, 1.5, "b5")});
  json negative_budget = CurveDoc("p", {RunJson(-1.0, 0.1, 0.5, "b5")});
  json all_null_budgets = CurveDoc("p", {RunJson(5.0, 0.1, 0.5, "b5")});
  all_null_budgets["runs"][0]["timing"]["budget_ms"] = nullptr;
  const std::vector<Case> cases = {
      {json::array({1, 2}), "expected a JSON object"},
      {json{{"gt_dir", "p"}}, "field 'runs' is missing"},
      {json{{"runs", json::array()}}, "field 'runs' is empty"},
      {json{{"runs", json::array({json{{"timing", 3}}})}},
       "field 'runs[0].timing': expected an object"},
      {string_recall, "field 'runs[1].per_class.cube.recall': expected a number or null"},
      {no_class, "field 'runs[0].per_class.cube' is missing"},
      {big_precision, "field 'runs[0].per_class.cube.precision': 1.5 is out of range"},
      {negative_budget, "field 'runs[0].timing.budget_ms': -1 is out of range"},
      {all_null_budgets, "no run has a budget_ms"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const fs::path f = WriteJson(dir, Numbered("case", i, ".json"), cases[i].doc);
    const Result r = RunPlot({f.string(), "--out", dir.File("x.png").string()}, dir);
    EXPECT_EQ(r.exit_code, 2) << "case " << i << ": " << r.err;
    EXPECT_NE(r.err.find(f.string() + ": "), std::string::npos) << "case " << i << ": " << r.err;
    EXPECT_NE(r.err.find(cases[i].expected), std::string::npos) << "case " << i << ": " << r.err;
  }
  EXPECT_FALSE(fs::exists(dir.File("x.png")));
}

TEST(PlotCurveTest, MissingInputAndBadUsageExit2) {
  ScopedTempDir dir;
  const fs::path good = RisingCurve(dir, "curve.json", "p");
  const std::string png = dir.File("x.png").string();
  Result r = RunPlot({dir.File("absent.json").string(), "--out", png}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("absent.json: no such file"), std::string::npos) << r.err;
  r = RunPlot({dir.path().string(), "--out", png}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("is a folder"), std::string::npos) << r.err;
  EXPECT_EQ(RunPlot({good.string()}, dir).exit_code, 2);  // No --out.
  EXPECT_EQ(RunPlot({"--out", png}, dir).exit_code, 2);   // No input.
  EXPECT_EQ(RunPlot({good.string(), "--out", png, "--class", "sphere"}, dir).exit_code, 2);
  EXPECT_EQ(RunPlot({good.string(), "--out", png, "--width", "10"}, dir).exit_code, 2);
  EXPECT_FALSE(fs::exists(png));
  EXPECT_EQ(RunPlot({"--help"}, dir).exit_code, 0);
}

TEST(PlotCurveTest, UnwritableOutputExits1) {
  ScopedTempDir dir;
  const fs::path good = RisingCurve(dir, "curve.json", "p");
  const Result r = RunPlot({good.string(), "--out", dir.File("no/such/dir/x.png").string()}, dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("cannot write"), std::string::npos) << r.err;
}

// --- with the real evaluator ---

bool HavePython(const ScopedTempDir& dir) {
  return RunProgram("sh", {"-c", "command -v python3"}, dir).exit_code == 0;
}

// A tiny data set: `n` grey images with one cube each (GT as the scene generator writes it).
fs::path WriteTinyDataset(const ScopedTempDir& dir, int n) {
  const fs::path gt = dir.File("tiny");
  fs::create_directories(gt);
  for (int i = 0; i < n; ++i) {
    const std::string stem = Numbered("tiny_", i);
    cv::Mat img(48, 64, CV_8UC1, cv::Scalar(40));
    cv::rectangle(img, cv::Rect(10 + i, 10, 30, 20), cv::Scalar(200), cv::FILLED);
    WriteBytes(gt / (stem + ".png"), testing::EncodeImage(".png", img));
    const json cube = {{"id", 0},
                       {"type", "cube"},
                       {"visible_fraction", 1.0},
                       {"outline", {{10 + i, 10}, {39 + i, 10}, {39 + i, 29}, {10 + i, 29}}}};
    const json doc = {
        {"image", stem + ".png"}, {"width", 64}, {"height", 48}, {"objects", json::array({cube})}};
    WriteBytes(gt / (stem + ".json"), doc.dump());
  }
  return gt;
}

TEST(PlotCurveTest, ReadsWhatEvaluatePyWrites) {
  const std::optional<fs::path> evaluate = testing::SharedPath("eval/evaluate.py");
  if (!evaluate) GTEST_SKIP() << "GESTALT_SHARED_DIR/eval/evaluate.py not present";
  ScopedTempDir dir;
  if (!HavePython(dir)) GTEST_SKIP() << "python3 not found";
  const fs::path gt = WriteTinyDataset(dir, 2);
  // b5: nothing found; b20: the cube of image 0 found, plus one false positive.
  for (const int budget : {20, 5}) {
    const fs::path run = dir.File(Numbered("b", budget));
    fs::create_directories(run);
    for (int i = 0; i < 2; ++i) {
      json shapes = json::array();
      if (budget == 20 && i == 0) {
        shapes.push_back({{"type", "cube"},
                          {"score", 0.9},
                          {"outline", {{10, 10}, {39, 10}, {39, 29}, {10, 29}}}});
        shapes.push_back(
            {{"type", "cube"}, {"score", 0.2}, {"outline", {{50, 40}, {60, 40}, {60, 46}}}});
      }
      const json doc = {{"image", Numbered("tiny_", i, ".png")},
                        {"width", 64},
                        {"height", 48},
                        {"budget_ms", budget},
                        {"elapsed_ms", 1.0},
                        {"shapes", shapes}};
      WriteBytes(run / Numbered("tiny_", i, ".json"), doc.dump());
    }
  }
  const fs::path curve = dir.File("curve.json");
  const Result e = RunProgram("python3",
                              {evaluate->string(), "--gt", gt.string(), dir.File("b20").string(),
                               dir.File("b5").string(), "--json", curve.string(), "--quiet"},
                              dir);
  ASSERT_EQ(e.exit_code, 0) << e.err;
  // The fields the plotter relies on, as evaluate.py writes them today.
  const json doc = json::parse(ReadText(curve));
  ASSERT_EQ(doc.at("runs").size(), 2u);
  EXPECT_EQ(doc["runs"][0]["timing"]["budget_ms"], 20.0);  // Command-line order, not sorted.
  EXPECT_EQ(doc["runs"][0]["per_class"]["cube"]["recall"], 0.5);
  EXPECT_EQ(doc["runs"][0]["per_class"]["cube"]["precision"], 0.5);
  EXPECT_TRUE(doc["runs"][1]["per_class"]["cube"]["precision"].is_null());  // No detections.
  const fs::path png = dir.File("curve.png");
  const Result r = RunPlot({curve.string(), "--out", png.string()}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(cv::imread(png.string()).size(), cv::Size(900, 560));
}

TEST(AnytimeSweepTest, RunsDetectEvaluateAndPlotPerBudget) {
  const std::optional<fs::path> evaluate = testing::SharedPath("eval/evaluate.py");
  if (!evaluate) GTEST_SKIP() << "GESTALT_SHARED_DIR/eval/evaluate.py not present";
  const std::optional<fs::path> source = testing::SourceDir();
  ASSERT_TRUE(source) << "GESTALT_SOURCE_DIR is not set (tests/CMakeLists.txt sets it)";
  ScopedTempDir dir;
  if (!HavePython(dir)) GTEST_SKIP() << "python3 not found";
  const fs::path gt = WriteTinyDataset(dir, 2);
  const fs::path out = dir.File("sweep");
  const std::string script = (*source / "tools" / "anytime_sweep.sh").string();
  const Result r = RunProgram(
      "bash",
      {script, "--gestalt", GESTALT_BINARY, "--plot", GESTALT_PLOT_CURVE_BINARY, "--evaluate",
       evaluate->string(), "--budgets", "5 20", "--out", out.string(), gt.string()},
      dir);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("[tiny] budget 5 ms (1/2)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[tiny] budget 20 ms (2/2)"), std::string::npos) << r.out;
  for (const char* b : {"b5", "b20"}) {
    EXPECT_TRUE(fs::exists(out / "tiny" / b / "tiny_0.json")) << b;
    EXPECT_TRUE(fs::exists(out / "tiny" / b / "tiny_1.json")) << b;
  }
  const json doc = json::parse(ReadText(out / "tiny" / "curve.json"));
  ASSERT_EQ(doc.at("runs").size(), 2u);
  EXPECT_EQ(doc["runs"][0]["timing"]["budget_ms"], 5.0);
  EXPECT_EQ(doc["runs"][1]["timing"]["budget_ms"], 20.0);
  EXPECT_EQ(cv::imread((out / "tiny" / "curve.png").string()).size(), cv::Size(900, 560));

  // Missing pieces are named before anything runs.
  Result bad =
      RunProgram("bash", {script, "--gestalt", dir.File("nope").string(), gt.string()}, dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("gestalt binary not found"), std::string::npos) << bad.err;
  bad = RunProgram("bash",
                   {script, "--gestalt", GESTALT_BINARY, "--evaluate", dir.File("nope.py").string(),
                    gt.string()},
                   dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("evaluate.py not found"), std::string::npos) << bad.err;
  bad = RunProgram("bash",
                   {script, "--gestalt", GESTALT_BINARY, "--evaluate", evaluate->string(),
                    dir.File("no_dataset").string()},
                   dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("dataset not found"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace gestalt
