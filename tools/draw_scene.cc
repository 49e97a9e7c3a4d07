// gestalt_draw_scene: draws a small scene of basic shapes -- a shaded cube, a box of one
// colour, a standing and a lying cylinder and a cone on a floor before a wall -- with our own
// code, for the README's quick start (tools/samples/) and for trying the detector without any
// dataset. Flat shading, one light from the upper left, a soft blur and seeded sensor noise.
//
//   gestalt_draw_scene --out FILE [--seed N] [--textured]
//
// The image size is 640 x 480; FILE's extension picks the format (.png, .jpg).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr int kHorizon = 150;        // the wall meets the floor here
constexpr int kShift = 4;            // sub-pixel bits for OpenCV's drawing
constexpr double kBlurSigma = 0.7;   // lens softness, px
constexpr double kNoiseSigma = 2.0;  // sensor noise, grey levels

cv::Point Fixed(double x, double y) {
  return {static_cast<int>(std::lround(x * (1 << kShift))),
          static_cast<int>(std::lround(y * (1 << kShift)))};
}

void Fill(cv::Mat& img, const std::vector<cv::Point2d>& poly, const cv::Scalar& colour) {
  std::vector<cv::Point> p;
  for (const auto& q : poly) p.push_back(Fixed(q.x, q.y));
  cv::fillConvexPoly(img, p, colour, cv::LINE_AA, kShift);
}

void FillEllipse(cv::Mat& img, cv::Point2d c, double a, double b, double angle_deg, double from,
                 double to, const cv::Scalar& colour) {
  // The arc from `from` to `to` degrees (closed through the centre unless whole).
  std::vector<cv::Point> p;
  const double t = angle_deg * CV_PI / 180;
  for (double s = from; s <= to + 1e-9; s += 2) {
    const double r = s * CV_PI / 180;
    const double x = a * std::cos(r), y = b * std::sin(r);
    p.push_back(
        Fixed(c.x + x * std::cos(t) - y * std::sin(t), c.y + x * std::sin(t) + y * std::cos(t)));
  }
  if (to - from < 360) p.push_back(Fixed(c.x, c.y));
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{p}, colour, cv::LINE_AA, kShift);
}

cv::Scalar Shade(const cv::Scalar& base, double light) {
  return {base[0] * light, base[1] * light, base[2] * light};
}

// A cuboid with its three visible faces meeting at c: edges c + e0 (down), c + e1, c + e2.
void Cuboid(cv::Mat& img, cv::Point2d c, cv::Point2d e0, cv::Point2d e1, cv::Point2d e2,
            const cv::Scalar& colour, const double (&light)[3]) {
  Fill(img, {c, c + e1, c + e1 + e2, c + e2}, Shade(colour, light[0]));  // top
  Fill(img, {c, c + e0, c + e0 + e1, c + e1}, Shade(colour, light[1]));  // left
  Fill(img, {c, c + e2, c + e2 + e0, c + e0}, Shade(colour, light[2]));  // right
}

// A standing cylinder: top cap centre, semi-axes a, b, body height h.
void StandingCylinder(cv::Mat& img, cv::Point2d top, double a, double b, double h,
                      const cv::Scalar& colour) {
  const cv::Point2d bottom = top + cv::Point2d(0, h);
  FillEllipse(img, bottom, a, b, 0, 0, 180, Shade(colour, 0.7));
  Fill(img,
       {top + cv::Point2d(-a, 0), top + cv::Point2d(a, 0), bottom + cv::Point2d(a, 0),
        bottom + cv::Point2d(-a, 0)},
       Shade(colour, 0.7));
  FillEllipse(img, top, a, b, 0, 0, 360, Shade(colour, 1.0));
}

// A cylinder lying along the image's x axis, seen from the side and a little from its end:
// the near cap's ellipse on the right.
void LyingCylinder(cv::Mat& img, cv::Point2d far_cap, double length, double a, double b,
                   const cv::Scalar& colour) {
  const cv::Point2d near_cap = far_cap + cv::Point2d(length, 0);
  FillEllipse(img, far_cap, b, a, 0, 90, 270, Shade(colour, 0.8));
  Fill(img,
       {far_cap + cv::Point2d(0, -a), near_cap + cv::Point2d(0, -a), near_cap + cv::Point2d(0, a),
        far_cap + cv::Point2d(0, a)},
       Shade(colour, 0.8));
  FillEllipse(img, near_cap, b, a, 0, 0, 360, Shade(colour, 1.0));
}

void Cone(cv::Mat& img, cv::Point2d apex, cv::Point2d base, double a, double b,
          const cv::Scalar& colour) {
  FillEllipse(img, base, a, b, 0, 0, 180, Shade(colour, 0.85));
  Fill(img, {apex, base + cv::Point2d(a, 0), base + cv::Point2d(-a, 0)}, Shade(colour, 0.85));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Draws a scene of a cube, a box, cylinders and a cone (640 x 480)"};
  std::string out;
  uint32_t seed = 1;
  bool textured = false;
  app.add_option("--out", out, "output image (.png or .jpg)")->required();
  app.add_option("--seed", seed, "seed of the sensor noise and the floor's texture");
  app.add_flag("--textured", textured, "a floor of planks instead of a plain one");
  CLI11_PARSE(app, argc, argv);

  cv::Mat img(kHeight, kWidth, CV_8UC3);
  for (int y = 0; y < kHeight; ++y) {
    const double g = y < kHorizon ? 150 - 0.1 * y : 95 + 0.08 * (y - kHorizon);
    img.row(y).setTo(cv::Scalar(g, g, g * 1.03));
  }
  std::mt19937 rng(seed);
  if (textured) {
    // Planks running away from the camera, each a little lighter or darker.
    std::uniform_real_distribution<double> tone(-12, 12);
    for (int k = -12; k <= 12; ++k) {
      const double x_far = 320 + k * 22, x_near = 320 + k * 70;
      const double x_far2 = x_far + 22, x_near2 = x_near + 70;
      const double t = tone(rng);
      Fill(img, {{x_far, kHorizon}, {x_far2, kHorizon}, {x_near2, kHeight}, {x_near, kHeight}},
           cv::Scalar(100 + t, 110 + t, 125 + t));
    }
  }
  Cuboid(img, {230, 250}, {0, 80}, {-85, -30}, {80, -28}, cv::Scalar(60, 120, 190),
         {1.0, 0.75, 0.55});
  // A box of one colour: its faces barely differ, its outline is all there is.
  Cuboid(img, {470, 215}, {0, 62}, {-55, -20}, {52, -22}, cv::Scalar(110, 40, 60),
         {0.62, 0.58, 0.55});
  StandingCylinder(img, {105, 215}, 26, 9, 110, cv::Scalar(60, 150, 60));
  LyingCylinder(img, {330, 385}, 150, 34, 16, cv::Scalar(150, 70, 40));
  Cone(img, {560, 250}, {560, 395}, 30, 8, cv::Scalar(40, 140, 200));

  cv::GaussianBlur(img, img, cv::Size(0, 0), kBlurSigma);
  cv::Mat noise(img.size(), CV_32FC3);
  cv::theRNG().state = seed;
  cv::randn(noise, 0.0, kNoiseSigma);
  cv::Mat f;
  img.convertTo(f, CV_32FC3);
  f += noise;
  f.convertTo(img, CV_8UC3);
  if (!cv::imwrite(out, img, {cv::IMWRITE_JPEG_QUALITY, 92})) {
    std::fprintf(stderr, "gestalt_draw_scene: error: cannot write %s\n", out.c_str());
    return 1;
  }
  return 0;
}
