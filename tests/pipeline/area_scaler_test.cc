// AreaScaler (pipeline/image_io.h): scaling grey frames down by area averaging, as OpenCV's
// INTER_AREA does, without allocating once its tables are sized.
#include <gtest/gtest.h>

#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <random>

#include "pipeline/image_io.h"
#include "pipeline/stream.h"
#include "tests/support/allocation_counter.h"

namespace gestalt {
namespace {

cv::Mat RandomGrey(cv::Size size, uint32_t seed) {
  cv::Mat image(size, CV_8UC1);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> grey(0, 255);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) image.at<uint8_t>(y, x) = static_cast<uint8_t>(grey(rng));
  }
  return image;
}

// Largest difference from OpenCV's INTER_AREA, in grey levels.
double FromOpenCv(const cv::Mat& in, cv::Size size) {
  AreaScaler scaler;
  cv::Mat ours, theirs;
  EXPECT_TRUE(scaler.Scale(in, size, ours).ok());
  cv::resize(in, theirs, size, 0, 0, cv::INTER_AREA);
  double worst = 0;
  cv::minMaxLoc(cv::abs(cv::Mat_<int>(ours) - cv::Mat_<int>(theirs)), nullptr, &worst);
  return worst;
}

TEST(AreaScaler, AgreesWithOpenCvsAreaResizeForWholeAndPartBlocks) {
  const cv::Mat in = RandomGrey({192, 108}, 7);
  EXPECT_LE(FromOpenCv(in, {96, 54}), 0.0);   // 2 x 2 blocks
  EXPECT_LE(FromOpenCv(in, {64, 36}), 0.0);   // 3 x 3 blocks
  EXPECT_LE(FromOpenCv(in, {100, 57}), 1.0);  // parts of pixels: rounding may differ by 1
  EXPECT_LE(FromOpenCv(in, {150, 80}), 1.0);
  EXPECT_LE(FromOpenCv(in, {192, 108}), 0.0);  // the same size: a copy
}

TEST(AreaScaler, AFlatImageStaysFlatAndAStepKeepsItsPlace) {
  AreaScaler scaler;
  cv::Mat out;
  ASSERT_TRUE(scaler.Scale(cv::Mat(90, 120, CV_8UC1, cv::Scalar(77)), {50, 37}, out).ok());
  EXPECT_EQ(cv::countNonZero(out != 77), 0);
  // Left half 0, right half 200: at 3:2, output column 40 covers input 60-61.5, all bright;
  // column 39 covers 58.5-60, all dark.
  cv::Mat step(60, 120, CV_8UC1, cv::Scalar(0));
  step(cv::Rect(60, 0, 60, 60)).setTo(200);
  ASSERT_TRUE(scaler.Scale(step, {80, 40}, out).ok());
  EXPECT_EQ(out.at<uint8_t>(10, 39), 0);
  EXPECT_EQ(out.at<uint8_t>(10, 40), 200);
}

TEST(AreaScaler, RejectsScalingUpAndOtherDepths) {
  AreaScaler scaler;
  cv::Mat out;
  EXPECT_FALSE(scaler.Scale(cv::Mat(10, 10, CV_8UC1), {11, 10}, out).ok());
  EXPECT_FALSE(scaler.Scale(cv::Mat(10, 10, CV_8UC1), {0, 5}, out).ok());
  EXPECT_FALSE(scaler.Scale(cv::Mat(10, 10, CV_16UC1), {5, 5}, out).ok());
  EXPECT_FALSE(scaler.Scale(cv::Mat(), {5, 5}, out).ok());
}

TEST(AreaScaler, ScalingAgainAtTheSameSizesAllocatesNothing) {
  const cv::Mat in = RandomGrey({300, 200}, 3);
  AreaScaler scaler;
  cv::Mat out;
  for (const cv::Size size : {cv::Size(170, 113), cv::Size(150, 100)}) {
    ASSERT_TRUE(scaler.Scale(in, size, out).ok());  // sizes the tables and `out`
    testing::AllocationCount count;
    ASSERT_TRUE(scaler.Scale(in, size, out).ok());
    EXPECT_EQ(count.count(), 0) << size;
  }
}

TEST(WorkingSize, ScalesTheLongerSideDownToTheBoundOnly) {
  EXPECT_EQ(WorkingSize({1920, 1080}, 960), cv::Size(960, 540));
  EXPECT_EQ(WorkingSize({1080, 1920}, 960), cv::Size(540, 960));
  EXPECT_EQ(WorkingSize({1280, 720}, 960), cv::Size(960, 540));
  EXPECT_EQ(WorkingSize({640, 480}, 960), cv::Size(640, 480));
  EXPECT_EQ(WorkingSize({1920, 1080}, 0), cv::Size(1920, 1080));
  EXPECT_EQ(WorkingSize({5000, 3}, 100), cv::Size(100, 1));
}

}  // namespace
}  // namespace gestalt
