#pragma once
// cf::render — bird's-eye-view pictures of scenes and their tuples (`cfgen render`, `cfgen audit --render`).
//
// The picture is north-up: world +x (east) points right, world +y (north) points up. The map panel is a
// square of `size_px` pixels covering `range_m` metres, centred on the ego reference position at t0 (or
// `center`); a legend panel is appended BELOW the map panel, so map pixels and world positions are related
// by WorldToPixel alone. OpenCV is a private dependency: images cross this interface as plain RGB bytes.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cf/scene/scene.hpp"

namespace cf::render {

/// An 8-bit RGB colour.
struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

/// An 8-bit RGB image, row-major, 3 bytes per pixel, row 0 at the top.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< width * height * 3 bytes
  Rgb at(int col, int row) const {
    const std::size_t i = (static_cast<std::size_t>(row) * static_cast<std::size_t>(width) + static_cast<std::size_t>(col)) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

/// World (metres, scene frame) -> pixel (column, row; continuous, pixel centres at integer + 0.5) of the
/// map panel: col = (x - cx) * s + size/2, row = size/2 - (y - cy) * s with s = size_px / range_m.
class WorldToPixel {
 public:
  /// Precondition: range_m > 0, size_px > 0.
  WorldToPixel(const Eigen::Vector2d& center_m, double range_m, int size_px);
  Eigen::Vector2d operator()(const Eigen::Vector2d& world_m) const;
  /// Inverse: pixel (col, row) -> world.
  Eigen::Vector2d to_world(const Eigen::Vector2d& pixel) const;
  double pixels_per_metre() const { return scale_; }
  int size_px() const { return size_px_; }
  const Eigen::Vector2d& center() const { return center_; }

 private:
  Eigen::Vector2d center_;
  double scale_ = 1.0;
  int size_px_ = 1;
};

/// The fixed colour scheme (tests compare decoded pixels against these).
struct Palette {
  Rgb background{34, 48, 34};        ///< off-road
  Rgb drivable{58, 58, 62};          ///< drivable-area polygons
  Rgb lane{72, 72, 78};              ///< lane areas (drawn over the drivable area)
  Rgb marking_white{235, 235, 235};  ///< solid / dashed / botts dots
  Rgb marking_yellow{240, 200, 40};  ///< double lines (solid or dashed)
  Rgb road_edge{200, 120, 40};       ///< curb / edge of the road (thick)
  Rgb crosswalk{190, 190, 190};      ///< zebra stripes
  Rgb junction{110, 110, 140};       ///< junction / conflict zone outline
  Rgb stop_red{230, 30, 30};
  Rgb stop_yellow{250, 210, 0};
  Rgb stop_green{30, 200, 60};
  Rgb stop_unknown{150, 150, 150};   ///< signal off / unknown
  Rgb stop_sign{255, 255, 255};      ///< stop-sign line
  Rgb yield_line{120, 200, 255};     ///< yield line
  Rgb vehicle{60, 120, 230};
  Rgb pedestrian{255, 150, 40};
  Rgb cyclist{40, 220, 220};
  Rgb static_obstacle{150, 110, 80};
  Rgb ego{250, 250, 250};
  Rgb ego_outline{20, 20, 20};
  Rgb route{90, 160, 255};           ///< route polyline (thin)
  Rgb executable{0, 230, 90};        ///< executable candidate path
  Rgb rejected{255, 60, 200};        ///< rejected candidate path (magenta: apart from the red stop line)
  Rgb reference{0, 200, 255};        ///< expert (reference) path
  Rgb fallback{255, 170, 0};         ///< conservative fallback path (dashed)
  Rgb text{240, 240, 240};
  Rgb legend_background{20, 20, 24};
};

/// One path to draw over the scene (a tuple's candidate or fallback target).
struct PathOverlay {
  /// Ego-frame points at t0 (x forward, y left of the ego reference pose at t0), metres; the path is drawn
  /// from the ego reference position through these points.
  std::vector<Eigen::Vector2d> path_ego_m;
  enum class Kind { kExecutable, kRejected, kReference, kFallback } kind = Kind::kExecutable;
  std::string label;          ///< legend text, e.g. "12 turn_left"
  std::string deciding_rule;  ///< for kRejected: the first failing rule (shown in the legend)
};

/// Renderer options.
struct RenderOptions {
  int size_px = 800;          ///< map panel width = height (pixels), >= 64
  double range_m = 80.0;      ///< metres covered by the map panel width, > 0
  std::optional<Eigen::Vector2d> center_m;  ///< default: ego reference position at t0
  bool legend = true;         ///< append the legend panel below the map
  std::string title;          ///< default: the scene id
  Palette palette;
};

/// The transform render_scene uses for `scene` and `options` (for tests and overlays).
WorldToPixel world_to_pixel(const scene::Scene& scene, const RenderOptions& options);

/// Draws the scene: drivable area, lanes, markings by type (solid, dashed, double, road edge, botts dots),
/// crosswalks, junction outlines, stop lines coloured by signal state at t0 (stop signs white, yield lines
/// light blue), the route, agents as boxes with their future centre tracks (dots every second), the ego
/// footprint, the overlays (executable green, rejected magenta, reference cyan, fallback dashed orange), a
/// scale bar, a north arrow, and a legend panel (one entry per overlay, rejected ones with the deciding
/// rule). Deterministic. Throws std::invalid_argument for options out of range.
Image render_scene(const scene::Scene& scene, const std::vector<PathOverlay>& overlays, const RenderOptions& options);

/// Tiles images (each scaled to `tile_px` wide, keeping aspect) into a grid of `columns` columns, row-major,
/// with a 4-pixel gap. Throws std::invalid_argument for an empty list or non-positive sizes.
Image contact_sheet(const std::vector<Image>& tiles, int columns, int tile_px);

/// PNG bytes of an image. Throws std::runtime_error when encoding fails.
std::string encode_png(const Image& image);
/// Decodes PNG (or any format OpenCV reads) bytes to RGB; nullopt when undecodable.
std::optional<Image> decode_image(const std::string& bytes);

}  // namespace cf::render
