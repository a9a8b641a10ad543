#pragma once
// Front-camera preprocessing of MALT-Drive Section 4.1 ("Implementation Details"): each front image is
// resized to 1024x512 and split into two 512x512 horizontal tiles; each tile is resized to 448x448 (the
// InternViT-300M-448px input). OpenCV does the resampling and JPEG coding; it stays private to this module.

#include <string>

namespace cf::exporting {

/// Paper constants (Section 4.1).
inline constexpr int kFrontWidthPx = 1024;
inline constexpr int kFrontHeightPx = 512;
inline constexpr int kTilePx = 448;

/// Two 448x448 tiles (left, right) of one image, JPEG-encoded.
struct FrontTiles {
  std::string left_jpg;
  std::string right_jpg;
};

/// Decodes `image_path` (any OpenCV-readable format), resizes it to 1024x512 (area interpolation when
/// shrinking, linear when enlarging), splits it at x = 512 and resizes each half to 448x448 (area).
/// Returns false with `error` set when the file cannot be read or decoded. Deterministic for a given
/// OpenCV/libjpeg build.
bool make_front_tiles(const std::string& image_path, int jpeg_quality, FrontTiles& out, std::string& error);

/// Width and height in pixels from a PNG (IHDR) or JPEG (SOFn) header without decoding. False when the
/// file cannot be read or is neither format.
bool read_image_size(const std::string& path, int& width_px, int& height_px);

}  // namespace cf::exporting
