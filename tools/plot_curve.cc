// gestalt_plot_curve: draws the anytime curve -- recall and precision of one class against the
// time budget -- as a PNG, from the JSON files that `shared/eval/evaluate.py --json` writes.
//
//   gestalt_plot_curve CURVE_JSON... --out PNG [--class cube] [--title T]
//
// Each CURVE_JSON is one dataset (one evaluate.py call over the result folders of all budgets);
// several files give several datasets in one plot, told apart by colour in the legend (the label
// is the last component of the file's `gt_dir`). Recall is drawn solid with filled dots,
// precision dashed with open squares, against `budget_ms` on a log axis (linear when a budget is
// 0). The figures are read from `runs[i].per_class.<class>` (or `runs[i].overall` for --class
// overall) and `runs[i].timing.budget_ms`, not from the top-level `anytime` list: that list holds
// only the pooled figures and exists only when evaluate.py was given two or more folders. A
// `null` figure (e.g. precision with no detections at all) leaves a gap in its line; runs whose
// budget_ms is null are skipped with a warning. Exit status: 0 success, 2 bad usage or an
// unreadable / malformed curve file (the message names the file and the field), 1 when the PNG
// cannot be written. Drawing is deterministic: the same input gives the same PNG bytes.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A curve file that cannot be used; the message names the file (and the field).
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CurvePoint {
  double budget_ms = 0.0;
  std::optional<double> recall;
  std::optional<double> precision;
};

struct Curve {
  std::string label;
  std::vector<CurvePoint> points;  // Sorted by budget_ms.
};

std::string FormatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

// "runs[2].timing" + "budget_ms" -> "runs[2].timing.budget_ms".
std::string FieldPath(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}

// The member `key` of `obj` (an object found at field path `where`), or an InputError.
const json& Member(const json& obj, const std::string& key, const std::string& file,
                   const std::string& where) {
  const auto it = obj.find(key);
  if (it == obj.end()) {
    throw InputError(file + ": field '" + FieldPath(where, key) + "' is missing");
  }
  return *it;
}

const json& ObjectMember(const json& obj, const std::string& key, const std::string& file,
                         const std::string& where) {
  const json& v = Member(obj, key, file, where);
  if (!v.is_object()) {
    throw InputError(file + ": field '" + FieldPath(where, key) + "': expected an object, got " +
                     v.type_name());
  }
  return v;
}

// A number or null; a fraction must lie in [0, 1], a budget must be >= 0.
std::optional<double> NumberOrNull(const json& obj, const std::string& key, const std::string& file,
                                   const std::string& where, bool fraction) {
  const json& v = Member(obj, key, file, where);
  if (v.is_null()) return std::nullopt;
  const std::string field = FieldPath(where, key);
  if (!v.is_number()) {
    throw InputError(file + ": field '" + field + "': expected a number or null, got " +
                     v.type_name());
  }
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < 0.0 || (fraction && x > 1.0)) {
    throw InputError(file + ": field '" + field + "': " + FormatNumber(x) + " is out of range (" +
                     (fraction ? "expected 0..1" : "expected >= 0") + ")");
  }
  return x;
}

// The dataset name: the last component of `gt_dir`, else the file name without extension.
std::string CurveLabel(const json& doc, const fs::path& file) {
  const auto it = doc.find("gt_dir");
  if (it != doc.end() && it->is_string()) {
    fs::path gt = it->get<std::string>();
    if (!gt.has_filename()) gt = gt.parent_path();  // "data/playground/" -> "playground".
    const std::string name = gt.filename().string();
    if (!name.empty() && name != "." && name != "..") return name;
  }
  return file.stem().string();
}

Curve LoadCurve(const fs::path& path, const std::string& cls) {
  const std::string file = path.string();
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(file + ": no such file");
  if (fs::is_directory(path, ec)) throw InputError(file + ": is a folder, expected a JSON file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(file + ": cannot open for reading");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(file + ": read error");
  json doc;
  try {
    doc = json::parse(ss.str());
  } catch (const json::parse_error& e) {
    throw InputError(file + ": not valid JSON (" + e.what() + ")");
  }
  if (!doc.is_object()) {
    throw InputError(file + ": expected a JSON object (as written by evaluate.py --json), got " +
                     std::string(doc.type_name()));
  }
  const json& runs = Member(doc, "runs", file, "");
  if (!runs.is_array()) {
    throw InputError(file + ": field 'runs': expected a list, got " +
                     std::string(runs.type_name()));
  }
  if (runs.empty()) throw InputError(file + ": field 'runs' is empty");

  Curve curve;
  curve.label = CurveLabel(doc, path);
  int skipped = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::string where = "runs[" + std::to_string(i) + "]";
    const json& run = runs[i];
    if (!run.is_object()) {
      throw InputError(file + ": field '" + where + "': expected an object, got " +
                       run.type_name());
    }
    const json& timing = ObjectMember(run, "timing", file, where);
    const std::optional<double> budget =
        NumberOrNull(timing, "budget_ms", file, where + ".timing", false);
    const json* figures = nullptr;
    std::string fig_where;
    if (cls == "overall") {
      figures = &ObjectMember(run, "overall", file, where);
      fig_where = where + ".overall";
    } else {
      const json& per_class = ObjectMember(run, "per_class", file, where);
      figures = &ObjectMember(per_class, cls, file, where + ".per_class");
      fig_where = where + ".per_class." + cls;
    }
    CurvePoint p;
    p.recall = NumberOrNull(*figures, "recall", file, fig_where, true);
    p.precision = NumberOrNull(*figures, "precision", file, fig_where, true);
    if (!budget) {
      ++skipped;
      continue;
    }
    p.budget_ms = *budget;
    curve.points.push_back(p);
  }
  if (skipped > 0) {
    std::fprintf(stderr, "warning: %s: %d run(s) without a budget_ms (null) are not plotted\n",
                 file.c_str(), skipped);
  }
  if (curve.points.empty()) {
    throw InputError(file + ": no run has a budget_ms (all are null): nothing to plot");
  }
  std::stable_sort(
      curve.points.begin(), curve.points.end(),
      [](const CurvePoint& a, const CurvePoint& b) { return a.budget_ms < b.budget_ms; });
  return curve;
}

// --- drawing ---

const cv::Scalar kWhite(255, 255, 255);
const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kAxisGrey(90, 90, 90);
const cv::Scalar kGridGrey(225, 225, 225);
const cv::Scalar kNoteGrey(110, 110, 110);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr int kShift = 4;  // Sub-pixel bits for cv::line / cv::circle.
constexpr double kSub = 1 << kShift;

// Tableau-10 colours, BGR.
const cv::Scalar kPalette[] = {{180, 119, 31},  {14, 127, 255}, {44, 160, 44},   {40, 39, 214},
                               {189, 103, 148}, {75, 86, 140},  {194, 119, 227}, {127, 127, 127},
                               {34, 189, 188},  {207, 190, 23}};

cv::Scalar CurveColour(std::size_t i) { return kPalette[i % std::size(kPalette)]; }

cv::Point Fixed(cv::Point2d p) {
  return {static_cast<int>(std::lround(p.x * kSub)), static_cast<int>(std::lround(p.y * kSub))};
}

void Line(cv::Mat& img, cv::Point2d a, cv::Point2d b, const cv::Scalar& c, int thickness) {
  cv::line(img, Fixed(a), Fixed(b), c, thickness, cv::LINE_AA, kShift);
}

// A dashed polyline; the dash pattern runs on across the vertices.
void DashedPolyline(cv::Mat& img, const std::vector<cv::Point2d>& pts, const cv::Scalar& c,
                    int thickness, double dash, double gap) {
  double phase = 0.0;  // Position in the dash + gap period.
  const double period = dash + gap;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const cv::Point2d a = pts[i - 1], d = pts[i] - pts[i - 1];
    const double len = std::hypot(d.x, d.y);
    if (len <= 0.0) continue;
    double t = 0.0;
    while (t < len) {
      const bool on = phase < dash;
      const double step = std::min(len - t, on ? dash - phase : period - phase);
      if (on) Line(img, a + d * (t / len), a + d * ((t + step) / len), c, thickness);
      t += step;
      phase += step;
      if (phase >= period - 1e-9) phase = 0.0;
    }
  }
}

void DotMarker(cv::Mat& img, cv::Point2d p, const cv::Scalar& c, double radius) {
  cv::circle(img, Fixed(p), static_cast<int>(std::lround(radius * kSub)), c, cv::FILLED,
             cv::LINE_AA, kShift);
}

void SquareMarker(cv::Mat& img, cv::Point2d p, const cv::Scalar& c, double half, int thickness) {
  const cv::Point tl = Fixed(p - cv::Point2d(half, half)), br = Fixed(p + cv::Point2d(half, half));
  cv::rectangle(img, tl, br, kWhite, cv::FILLED, cv::LINE_AA, kShift);
  cv::rectangle(img, tl, br, c, thickness, cv::LINE_AA, kShift);
}

struct TextStyle {
  double scale = 0.5;
  int thickness = 1;
};

cv::Size TextSize(const std::string& text, const TextStyle& s) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, s.scale, s.thickness, &baseline);
}

// Draws `text` with its anchor at `p`: ax, ay in {0, 0.5, 1} = left/centre/right, top/middle/
// bottom of the text's box.
void Text(cv::Mat& img, const std::string& text, cv::Point2d p, double ax, double ay,
          const TextStyle& s, const cv::Scalar& c) {
  const cv::Size sz = TextSize(text, s);
  const cv::Point org(static_cast<int>(std::lround(p.x - ax * sz.width)),
                      static_cast<int>(std::lround(p.y + (1.0 - ay) * sz.height)));
  cv::putText(img, text, org, kFont, s.scale, c, s.thickness, cv::LINE_AA);
}

// Maps budget_ms to the x pixel: log10 when every budget is > 0, else linear.
class XAxis {
 public:
  XAxis(double min_b, double max_b, double left_px, double right_px)
      : log_(min_b > 0.0), left_(left_px), right_(right_px) {
    if (log_) {
      lo_ = std::log10(min_b);
      hi_ = std::log10(max_b);
      const double pad = hi_ > lo_ ? 0.06 * (hi_ - lo_) : std::log10(2.0);
      lo_ -= pad;
      hi_ += pad;
    } else {
      lo_ = min_b;
      hi_ = max_b;
      const double pad = hi_ > lo_ ? 0.05 * (hi_ - lo_) : std::max(1.0, 0.1 * hi_);
      lo_ -= pad;
      hi_ += pad;
    }
  }
  bool log() const { return log_; }
  double lo_ms() const { return log_ ? std::pow(10.0, lo_) : lo_; }
  double hi_ms() const { return log_ ? std::pow(10.0, hi_) : hi_; }
  double Px(double budget) const {
    const double v = log_ ? std::log10(budget) : budget;
    return left_ + (v - lo_) / (hi_ - lo_) * (right_ - left_);
  }

 private:
  bool log_;
  double left_, right_, lo_ = 0.0, hi_ = 1.0;
};

// True when the labels of `ticks` (sorted) do not overlap on the axis.
bool TicksFit(const std::vector<double>& ticks, const XAxis& x, const TextStyle& s) {
  for (std::size_t i = 1; i < ticks.size(); ++i) {
    const double need = 0.5 * (TextSize(FormatNumber(ticks[i - 1]), s).width +
                               TextSize(FormatNumber(ticks[i]), s).width) +
                        8.0;
    if (x.Px(ticks[i]) - x.Px(ticks[i - 1]) < need) return false;
  }
  return true;
}

// The x ticks: the budgets themselves when their labels fit, else "nice" values (1-2-5 or
// decades on a log axis, a 1-2-5 step on a linear one), else every k-th budget.
std::vector<double> XTicks(const std::vector<double>& budgets, const XAxis& x, const TextStyle& s) {
  if (TicksFit(budgets, x, s)) return budgets;
  const double lo = x.lo_ms(), hi = x.hi_ms();
  std::vector<std::vector<double>> candidates;
  if (x.log()) {
    for (const std::vector<double>& mantissas :
         {std::vector<double>{1, 2, 5}, std::vector<double>{1}}) {
      std::vector<double> ticks;
      for (int e = static_cast<int>(std::floor(std::log10(lo))); e <= std::ceil(std::log10(hi));
           ++e) {
        for (const double m : mantissas) {
          const double v = m * std::pow(10.0, e);
          if (v >= lo && v <= hi) ticks.push_back(v);
        }
      }
      candidates.push_back(ticks);
    }
  } else {
    const double raw = (hi - lo) / 6.0;
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    for (const double m : {1.0, 2.0, 5.0, 10.0, 20.0}) {
      std::vector<double> ticks;
      const double step = m * mag;
      for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) {
        ticks.push_back(std::abs(v) < 1e-9 * step ? 0.0 : v);
      }
      candidates.push_back(ticks);
    }
  }
  for (const std::vector<double>& t : candidates) {
    if (t.size() >= 2 && TicksFit(t, x, s)) return t;
  }
  for (std::size_t k = 2; k < budgets.size(); ++k) {
    std::vector<double> t;
    for (std::size_t i = 0; i < budgets.size(); i += k) t.push_back(budgets[i]);
    if (TicksFit(t, x, s)) return t;
  }
  return {budgets.front()};
}

// The split of a series into runs of consecutive points with a value (nulls break the line).
std::vector<std::vector<cv::Point2d>> Segments(const std::vector<std::optional<cv::Point2d>>& p) {
  std::vector<std::vector<cv::Point2d>> out(1);
  for (const std::optional<cv::Point2d>& q : p) {
    if (q) {
      out.back().push_back(*q);
    } else if (!out.back().empty()) {
      out.emplace_back();
    }
  }
  if (out.back().empty()) out.pop_back();
  return out;
}

struct PlotOptions {
  std::string cls = "cube";
  std::string title;
  int width = 900;
  int height = 560;
};

cv::Mat DrawPlot(const std::vector<Curve>& curves, const PlotOptions& opt) {
  cv::Mat img(opt.height, opt.width, CV_8UC3, kWhite);
  const double ui = std::clamp(std::min(opt.width / 900.0, opt.height / 560.0), 0.6, 3.0);
  const int thin = std::max(1, static_cast<int>(std::lround(ui)));
  const int thick = std::max(2, static_cast<int>(std::lround(2.0 * ui)));
  const TextStyle tick{0.45 * ui, thin};
  const TextStyle label{0.5 * ui, thin};
  const TextStyle title{0.7 * ui, thin};
  const TextStyle note{0.4 * ui, thin};

  // Legend entries decide the right margin.
  std::vector<std::string> notes(curves.size());
  for (std::size_t i = 0; i < curves.size(); ++i) {
    int no_precision = 0, no_recall = 0;
    for (const CurvePoint& p : curves[i].points) {
      no_precision += p.precision ? 0 : 1;
      no_recall += p.recall ? 0 : 1;
    }
    const int n = static_cast<int>(curves[i].points.size());
    if (no_precision > 0) {
      notes[i] = "precision n/a " + (no_precision == n ? std::string("(no detections)")
                                                       : "at " + std::to_string(no_precision) +
                                                             " of " + std::to_string(n));
    }
    if (no_recall > 0) {
      notes[i] += (notes[i].empty() ? "" : "; ") + std::string("recall n/a (no GT)");
    }
  }
  const double swatch = 34.0 * ui;
  double legend_w = TextSize("precision", label).width + swatch;
  for (std::size_t i = 0; i < curves.size(); ++i) {
    legend_w = std::max<double>(legend_w, swatch + TextSize(curves[i].label, label).width);
    if (!notes[i].empty()) legend_w = std::max<double>(legend_w, TextSize(notes[i], note).width);
  }
  legend_w = std::min(legend_w, 0.4 * opt.width);

  const double margin = 14.0 * ui;
  const double left = margin + TextSize("0.0", tick).width + 14.0 * ui;
  const double right = opt.width - margin - legend_w - 18.0 * ui;
  const double top =
      margin + TextSize("Ag", title).height + 2.0 * TextSize("Ag", label).height + 10.0 * ui;
  const double bottom = opt.height - margin - 2.0 * TextSize("0", tick).height - 18.0 * ui;
  const double inset = 8.0 * ui;  // Keeps y = 0 and y = 1 off the frame.
  const auto y_px = [&](double v) { return bottom - inset - v * (bottom - top - 2.0 * inset); };

  std::vector<double> budgets;
  for (const Curve& c : curves) {
    for (const CurvePoint& p : c.points) budgets.push_back(p.budget_ms);
  }
  std::sort(budgets.begin(), budgets.end());
  budgets.erase(std::unique(budgets.begin(), budgets.end()), budgets.end());
  const XAxis x(budgets.front(), budgets.back(), left + inset, right - inset);

  // Title and axis captions.
  const std::string title_text =
      opt.title.empty() ? "Anytime curve: " + opt.cls + " recall and precision vs. time budget"
                        : opt.title;
  Text(img, title_text, {0.5 * (left + right), margin}, 0.5, 0.0, title, kBlack);
  Text(img,
       opt.cls == "overall" ? "recall, precision (all classes pooled)"
                            : "recall, precision (" + opt.cls + ")",
       {left, top - 8.0 * ui}, 0.0, 1.0, label, kAxisGrey);
  Text(img, x.log() ? "time budget per image (ms, log scale)" : "time budget per image (ms)",
       {0.5 * (left + right), opt.height - margin}, 0.5, 1.0, label, kAxisGrey);

  // Grid, ticks and the frame.
  for (int k = 0; k <= 5; ++k) {
    const double v = 0.2 * k, y = y_px(v);
    Line(img, {left, y}, {right, y}, kGridGrey, thin);
    Line(img, {left - 5.0 * ui, y}, {left, y}, kAxisGrey, thin);
    char buf[8];
    std::snprintf(buf, sizeof(buf), "%.1f", v);
    Text(img, buf, {left - 8.0 * ui, y}, 1.0, 0.5, tick, kAxisGrey);
  }
  for (const double b : XTicks(budgets, x, tick)) {
    const double px = x.Px(b);
    Line(img, {px, top}, {px, bottom}, kGridGrey, thin);
    Line(img, {px, bottom}, {px, bottom + 5.0 * ui}, kAxisGrey, thin);
    Text(img, FormatNumber(b), {px, bottom + 9.0 * ui}, 0.5, 0.0, tick, kAxisGrey);
  }
  cv::rectangle(img, Fixed({left, top}), Fixed({right, bottom}), kAxisGrey, thin, cv::LINE_AA,
                kShift);

  // The curves: precision first, so recall (the headline figure) lies on top.
  const double dot = 4.0 * ui, square = 3.5 * ui;
  for (std::size_t i = 0; i < curves.size(); ++i) {
    std::vector<std::optional<cv::Point2d>> prec;
    for (const CurvePoint& p : curves[i].points) {
      prec.push_back(p.precision
                         ? std::optional<cv::Point2d>({x.Px(p.budget_ms), y_px(*p.precision)})
                         : std::nullopt);
    }
    for (const std::vector<cv::Point2d>& seg : Segments(prec)) {
      DashedPolyline(img, seg, CurveColour(i), thick, 9.0 * ui, 6.0 * ui);
      for (const cv::Point2d& q : seg) SquareMarker(img, q, CurveColour(i), square, thin + 1);
    }
  }
  for (std::size_t i = 0; i < curves.size(); ++i) {
    std::vector<std::optional<cv::Point2d>> rec;
    for (const CurvePoint& p : curves[i].points) {
      rec.push_back(p.recall ? std::optional<cv::Point2d>({x.Px(p.budget_ms), y_px(*p.recall)})
                             : std::nullopt);
    }
    for (const std::vector<cv::Point2d>& seg : Segments(rec)) {
      for (std::size_t k = 1; k < seg.size(); ++k)
        Line(img, seg[k - 1], seg[k], CurveColour(i), thick);
      for (const cv::Point2d& q : seg) DotMarker(img, q, CurveColour(i), dot);
    }
  }

  // Legend: one colour per dataset, then the two line styles.
  const double lx = right + 18.0 * ui;
  const double row = 1.9 * TextSize("Ag", label).height + 4.0 * ui;
  double ly = top + 0.5 * row;
  for (std::size_t i = 0; i < curves.size(); ++i) {
    Line(img, {lx, ly}, {lx + swatch - 10.0 * ui, ly}, CurveColour(i), thick);
    DotMarker(img, {lx + 0.5 * (swatch - 10.0 * ui), ly}, CurveColour(i), dot);
    Text(img, curves[i].label, {lx + swatch, ly}, 0.0, 0.5, label, kBlack);
    ly += row;
    if (!notes[i].empty()) {
      Text(img, notes[i], {lx, ly - 0.35 * row}, 0.0, 0.5, note, kNoteGrey);
      ly += 0.6 * row;
    }
  }
  ly += 0.5 * row;
  Line(img, {lx, ly}, {lx + swatch - 10.0 * ui, ly}, kAxisGrey, thick);
  DotMarker(img, {lx + 0.5 * (swatch - 10.0 * ui), ly}, kAxisGrey, dot);
  Text(img, "recall", {lx + swatch, ly}, 0.0, 0.5, label, kBlack);
  ly += row;
  DashedPolyline(img, {{lx, ly}, {lx + swatch - 10.0 * ui, ly}}, kAxisGrey, thick, 9.0 * ui,
                 6.0 * ui);
  SquareMarker(img, {lx + 0.5 * (swatch - 10.0 * ui), ly}, kAxisGrey, square, thin + 1);
  Text(img, "precision", {lx + swatch, ly}, 0.0, 0.5, label, kBlack);
  return img;
}

// Writes the PNG; false (with a message) on failure.
bool WritePng(const cv::Mat& img, const fs::path& out) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", img, bytes)) {
    std::fprintf(stderr, "error: PNG encoding failed\n");
    return false;
  }
  std::ofstream f(out, std::ios::binary | std::ios::trunc);
  if (f)
    f.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  f.close();
  if (!f) {
    std::error_code ec;
    const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
    std::fprintf(stderr, "error: %s: cannot write%s\n", out.c_str(),
                 fs::is_directory(parent, ec) ? "" : " (its folder does not exist)");
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Draw the anytime curve (recall and precision of one class vs. the time budget) as a PNG "
      "from the JSON files of `shared/eval/evaluate.py --json`; one file per dataset.",
      "gestalt_plot_curve"};
  std::vector<std::string> inputs;
  std::string out;
  PlotOptions opt;
  app.add_option("CURVE_JSON", inputs, "evaluate.py --json output, one per dataset")->required();
  app.add_option("--out", out, "The PNG to write")->required();
  app.add_option("--class", opt.cls, "Class to plot: cube, cylinder, cone or overall (pooled)")
      ->capture_default_str()
      ->check(CLI::IsMember({"cube", "cylinder", "cone", "overall"}));
  app.add_option("--title", opt.title, "Plot title (default names the class)");
  app.add_option("--width", opt.width, "Image width in pixels")
      ->capture_default_str()
      ->check(CLI::Range(320, 8000));
  app.add_option("--height", opt.height, "Image height in pixels")
      ->capture_default_str()
      ->check(CLI::Range(240, 8000));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  std::vector<Curve> curves;
  try {
    for (const std::string& in : inputs) curves.push_back(LoadCurve(in, opt.cls));
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  cv::Mat img;
  try {
    img = DrawPlot(curves, opt);
  } catch (const cv::Exception& e) {
    std::fprintf(stderr, "error: drawing failed: %s\n", e.what());
    return 1;
  }
  return WritePng(img, out) ? 0 : 1;
}
