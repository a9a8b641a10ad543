// Section 4.1 tiling: 1024x512 resize, split into two 512x512 halves, each 448x448.
#include "cf/export/preprocess.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "export_test_util.hpp"

namespace cf::exporting {
namespace {

using namespace cf::exporting::test;

TEST(Preprocess, TilesAreTheLeftAndRightHalvesAt448) {
  TempDir d("tiles");
  // 1600x900 (Bench2Drive front camera): left half red, right half blue, a green bar at the far right.
  cv::Mat img(900, 1600, CV_8UC3, cv::Scalar(0, 0, 255));
  img(cv::Rect(800, 0, 800, 900)).setTo(cv::Scalar(255, 0, 0));
  img(cv::Rect(1500, 0, 100, 900)).setTo(cv::Scalar(0, 255, 0));
  const std::string src = d.str("front.png");
  ASSERT_TRUE(cv::imwrite(src, img));
  FrontTiles t;
  std::string err;
  ASSERT_TRUE(make_front_tiles(src, 95, t, err)) << err;
  const cv::Mat l = cv::imdecode(std::vector<unsigned char>(t.left_jpg.begin(), t.left_jpg.end()), cv::IMREAD_COLOR);
  const cv::Mat r = cv::imdecode(std::vector<unsigned char>(t.right_jpg.begin(), t.right_jpg.end()), cv::IMREAD_COLOR);
  ASSERT_EQ(l.size(), cv::Size(448, 448));
  ASSERT_EQ(r.size(), cv::Size(448, 448));
  const cv::Vec3b lc = l.at<cv::Vec3b>(224, 224), rc = r.at<cv::Vec3b>(224, 100), bar = r.at<cv::Vec3b>(224, 420);
  EXPECT_GT(lc[2], 230);  // red (BGR)
  EXPECT_LT(lc[0], 25);
  EXPECT_GT(rc[0], 230);  // blue
  EXPECT_LT(rc[2], 25);
  EXPECT_GT(bar[1], 230);  // the bar is the last 1/8 of the right half: x in [392, 448) of the right tile
  EXPECT_GT(r.at<cv::Vec3b>(224, 380)[0], 230);
  // JPEG sizes are readable without decoding.
  write_text(d.str("l.jpg"), t.left_jpg);
  int w = 0, h = 0;
  ASSERT_TRUE(read_image_size(d.str("l.jpg"), w, h));
  EXPECT_EQ(w, 448);
  EXPECT_EQ(h, 448);
  ASSERT_TRUE(read_image_size(src, w, h));
  EXPECT_EQ(w, 1600);
  EXPECT_EQ(h, 900);
}

TEST(Preprocess, UnreadableImageIsAnError) {
  TempDir d("badimg");
  write_text(d.str("x.jpg"), "not an image");
  FrontTiles t;
  std::string err;
  EXPECT_FALSE(make_front_tiles(d.str("x.jpg"), 95, t, err));
  EXPECT_NE(err.find("x.jpg"), std::string::npos);
  int w = 0, h = 0;
  EXPECT_FALSE(read_image_size(d.str("x.jpg"), w, h));
  EXPECT_FALSE(read_image_size(d.str("missing.png"), w, h));
}

}  // namespace
}  // namespace cf::exporting
