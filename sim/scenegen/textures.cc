// Procedural textures for generated scenes, drawn with OpenCV from the seed: flat colours with
// sharp edges (tile grout, speckles, plank joints, print), so a Harris detector finds corners
// and PNG stays small. Only integer drawing (no anti-aliasing) and our own random numbers, so
// the pixels do not depend on the platform. Each random draw is its own statement, because C++
// leaves the order of a call's arguments to the compiler; the order is GCC's right-to-left one,
// in which the committed scenes were drawn.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

#include "sim/scenegen/internal.h"

namespace floorbench::sim::scenegen {
namespace {

// An sRGB colour in [0, 1], scaled by `factor`, as an OpenCV BGR pixel.
cv::Scalar Shade(const Eigen::Vector3d& rgb, double factor) {
  auto byte = [&](double c) { return std::clamp(std::round(c * factor * 255.0), 0.0, 255.0); };
  return {byte(rgb.z()), byte(rgb.y()), byte(rgb.x())};
}

// Floor tiles: 4 x 4 per image with grout lines, each tile's tone a little off and speckled.
cv::Mat3b Tiles(const Eigen::Vector3d& color, int n, Random& rng) {
  cv::Mat3b image(n, n, cv::Vec3b(0, 0, 0));
  const int tile = n / 4, grout = std::max(2, n / 96);
  image.setTo(Shade(color, 0.55));
  for (int ty = 0; ty < 4; ++ty) {
    for (int tx = 0; tx < 4; ++tx) {
      const cv::Rect r(tx * tile + grout / 2, ty * tile + grout / 2, tile - grout, tile - grout);
      cv::rectangle(image, r, Shade(color, rng.Uniform(0.88, 1.08)), cv::FILLED, cv::LINE_8);
      for (int k = 0; k < 10; ++k) {
        const int dy = rng.Int(r.height - 4), dx = rng.Int(r.width - 4);
        const double tone = rng.Uniform(0.55, 1.3);
        const int radius = 1 + rng.Int(2);
        cv::circle(image, cv::Point(r.x + 2 + dx, r.y + 2 + dy), radius, Shade(color, tone),
                   cv::FILLED, cv::LINE_8);
      }
    }
  }
  return image;
}

// Carpet or concrete: coarse blotches times fine flecks, in a few levels, on a 2-pixel grid.
cv::Mat3b Carpet(const Eigen::Vector3d& color, int n, Random& rng) {
  const int cell = 2, cells = n / cell, coarse = 8;
  std::vector<double> blotch(static_cast<std::size_t>(coarse * coarse));
  for (double& b : blotch) b = 0.85 + 0.05 * rng.Int(5);
  cv::Mat3b image(n, n, cv::Vec3b(0, 0, 0));
  for (int cy = 0; cy < cells; ++cy) {
    for (int cx = 0; cx < cells; ++cx) {
      const double b =
          blotch[static_cast<std::size_t>((cy * coarse / cells) * coarse + cx * coarse / cells)];
      const double fleck = 0.8 + 0.1 * rng.Int(4);
      cv::rectangle(image, cv::Rect(cx * cell, cy * cell, cell, cell), Shade(color, b * fleck),
                    cv::FILLED, cv::LINE_8);
    }
  }
  return image;
}

// Wood planks along u: 4 per image, each with its tone, wavy grain lines (periodic in u so the
// texture repeats), an end joint and sometimes a knot.
cv::Mat3b Wood(const Eigen::Vector3d& color, int n, Random& rng) {
  cv::Mat3b image(n, n, cv::Vec3b(0, 0, 0));
  const int plank = n / 4;
  for (int p = 0; p < 4; ++p) {
    const int y0 = p * plank;
    const double tone = rng.Uniform(0.8, 1.1);
    cv::rectangle(image, cv::Rect(0, y0, n, plank), Shade(color, tone), cv::FILLED, cv::LINE_8);
    for (int g = 0; g < 7; ++g) {
      const double base = y0 + 3 + rng.Uniform(0, plank - 6), amplitude = rng.Uniform(0.5, 3);
      const int cycles = 1 + rng.Int(3);
      const double phase = rng.Uniform(0, 2 * std::numbers::pi);
      std::vector<cv::Point> line;
      for (int x = 0; x <= n; x += 4) {
        const double y = base + amplitude * std::sin(2 * std::numbers::pi * cycles * x / n + phase);
        line.emplace_back(x,
                          static_cast<int>(std::lround(std::clamp(y, y0 + 1.0, y0 + plank - 2.0))));
      }
      cv::polylines(image, line, false, Shade(color, tone * rng.Uniform(0.6, 0.8)), 1, cv::LINE_8);
    }
    const int joint = rng.Int(n);
    cv::line(image, {joint, y0}, {joint, y0 + plank - 1}, Shade(color, 0.45), 2, cv::LINE_8);
    if (rng.Int(2) == 0) {
      const int dy = rng.Int(plank / 2), x = rng.Int(n);
      const cv::Point c(x, y0 + plank / 4 + dy);
      cv::ellipse(image, c, {4 + rng.Int(5), 2 + rng.Int(3)}, 0, 0, 360, Shade(color, 0.5),
                  cv::FILLED, cv::LINE_8);
    }
    cv::line(image, {0, y0}, {n - 1, y0}, Shade(color, 0.4), 1, cv::LINE_8);
  }
  return image;
}

// Box print: rectangles, discs and rows of "text" bars in contrasting inks.
cv::Mat3b Printed(const Eigen::Vector3d& color, int n, Random& rng) {
  cv::Mat3b image(n, n, cv::Vec3b(0, 0, 0));
  image.setTo(Shade(color, 1.0));
  const Eigen::Vector3d inks[4] = {
      {0.08, 0.08, 0.10}, {0.95, 0.95, 0.92}, {0.75, 0.12, 0.10}, {0.10, 0.25, 0.60}};
  auto ink = [&]() { return Shade(inks[rng.Int(4)], 1.0); };
  for (int k = 0; k < 4; ++k) {
    const int w = n / 8 + rng.Int(n / 3), h = n / 10 + rng.Int(n / 4);
    const cv::Scalar colour = ink();
    const int y = rng.Int(n - h), x = rng.Int(n - w);
    cv::rectangle(image, cv::Rect(x, y, w, h), colour, cv::FILLED, cv::LINE_8);
  }
  for (int k = 0; k < 3; ++k) {
    const cv::Scalar colour = ink();
    const int radius = n / 24 + rng.Int(n / 10);
    const int x = rng.Int(n), y = rng.Int(n);
    cv::circle(image, {x, y}, radius, colour, cv::FILLED, cv::LINE_8);
  }
  for (int row = 0; row < 6; ++row) {
    const int y = rng.Int(n - 6);
    const cv::Scalar text = ink();
    for (int x = rng.Int(n / 4); x < n - 8;) {
      const int w = 3 + rng.Int(10);
      cv::rectangle(image, cv::Rect(x, y, w, 3 + rng.Int(2)), text, cv::FILLED, cv::LINE_8);
      x += w + 2 + rng.Int(4);
    }
  }
  return image;
}

// 8 x 8 squares of the colour and a dark shade of it.
cv::Mat3b Checker(const Eigen::Vector3d& color, int n) {
  cv::Mat3b image(n, n, cv::Vec3b(0, 0, 0));
  const int square = n / 8;
  for (int r = 0; r < 8; ++r) {
    for (int c = 0; c < 8; ++c) {
      cv::rectangle(image, cv::Rect(c * square, r * square, square, square),
                    Shade(color, (r + c) % 2 == 0 ? 1.0 : 0.35), cv::FILLED, cv::LINE_8);
    }
  }
  return image;
}

// The calibration board: square (r, c) at rows r*s.., columns c*s..; black when r + c is even.
cv::Mat3b Board(int rows, int cols) {
  const int s = BoardPixelsPerSquare(rows, cols);
  cv::Mat3b image(rows * s, cols * s);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const unsigned char v = (r + c) % 2 == 0 ? 0 : 255;
      image(cv::Rect(c * s, r * s, s, s)).setTo(cv::Vec3b(v, v, v));
    }
  }
  return image;
}

}  // namespace

double DefaultTextureSize(const std::string& texture) {
  if (texture == "tiles") return 1.2;  // 0.3 m tiles
  if (texture == "carpet") return 0.5;
  if (texture == "wood") return 1.2;  // 0.3 m planks
  if (texture == "printed") return 0.6;
  if (texture == "checker") return 0.4;  // 5 cm squares
  return 1.0;                            // plain: UVs in metres
}

int BoardPixelsPerSquare(int rows, int cols) {
  return std::clamp(512 / std::max(rows, cols), 1, 32);
}

std::string TextureRequest::Key() const {
  std::ostringstream key;
  key << kind;
  if (kind == "board") {
    key << ' ' << rows << 'x' << cols;
  } else {
    const cv::Scalar bgr = Shade(color, 1.0);
    key << ' ' << bgr[2] << ',' << bgr[1] << ',' << bgr[0];
  }
  return key.str();
}

cv::Mat3b MakeTexture(const TextureRequest& request, std::uint64_t seed,
                      const ScenegenOptions& options) {
  Random rng(seed, "texture/" + request.Key());
  const int n = options.texture_px;
  if (request.kind == "tiles") return Tiles(request.color, n, rng);
  if (request.kind == "carpet") return Carpet(request.color, n / 2, rng);
  if (request.kind == "wood") return Wood(request.color, n, rng);
  if (request.kind == "printed") return Printed(request.color, n, rng);
  if (request.kind == "checker") return Checker(request.color, n / 2);
  if (request.kind == "board") return Board(request.rows, request.cols);
  throw std::invalid_argument("MakeTexture: unknown kind " + request.kind);
}

}  // namespace floorbench::sim::scenegen
