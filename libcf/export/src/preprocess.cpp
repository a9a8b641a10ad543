// Section 4.1 preprocessing with OpenCV; image-size sniffing from PNG/JPEG headers.

#include "cf/export/preprocess.hpp"

#include <cstdint>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace cf::exporting {

bool make_front_tiles(const std::string& image_path, int jpeg_quality, FrontTiles& out, std::string& error) {
  const cv::Mat img = cv::imread(image_path, cv::IMREAD_COLOR);
  if (img.empty()) {
    error = "cannot read or decode image " + image_path;
    return false;
  }
  cv::Mat front;
  const bool shrink = img.cols >= kFrontWidthPx && img.rows >= kFrontHeightPx;
  cv::resize(img, front, cv::Size(kFrontWidthPx, kFrontHeightPx), 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  const std::vector<int> params = {cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
  for (int side = 0; side < 2; ++side) {
    const cv::Mat half = front(cv::Rect(side * kFrontHeightPx, 0, kFrontHeightPx, kFrontHeightPx));
    cv::Mat tile;
    cv::resize(half, tile, cv::Size(kTilePx, kTilePx), 0, 0, cv::INTER_AREA);
    std::vector<unsigned char> buf;
    if (!cv::imencode(".jpg", tile, buf, params)) {
      error = "cannot encode a tile of " + image_path;
      return false;
    }
    (side == 0 ? out.left_jpg : out.right_jpg).assign(buf.begin(), buf.end());
  }
  return true;
}

bool read_image_size(const std::string& path, int& width_px, int& height_px) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::vector<unsigned char> h(64 * 1024);
  in.read(reinterpret_cast<char*>(h.data()), static_cast<std::streamsize>(h.size()));
  h.resize(static_cast<std::size_t>(in.gcount()));
  auto be16 = [&](std::size_t i) { return (int(h[i]) << 8) | int(h[i + 1]); };
  auto be32 = [&](std::size_t i) {
    return static_cast<int>((std::uint32_t(h[i]) << 24) | (std::uint32_t(h[i + 1]) << 16) |
                            (std::uint32_t(h[i + 2]) << 8) | std::uint32_t(h[i + 3]));
  };
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
  if (h.size() >= 24 && std::equal(kPng, kPng + 8, h.begin())) {
    width_px = be32(16);
    height_px = be32(20);
    return true;
  }
  if (h.size() < 4 || h[0] != 0xff || h[1] != 0xd8) return false;
  std::size_t i = 2;
  while (i + 9 < h.size()) {
    if (h[i] != 0xff) return false;
    const int marker = h[i + 1];
    if (marker == 0xff) {
      ++i;
      continue;
    }
    const int len = be16(i + 2);
    // SOF0..SOF15 except DHT (c4), JPG (c8) and DAC (cc).
    if (marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc) {
      height_px = be16(i + 5);
      width_px = be16(i + 7);
      return true;
    }
    i += 2 + static_cast<std::size_t>(len);
  }
  return false;
}

}  // namespace cf::exporting
