// The ground-plane geometry of balance: the support polygon (the convex hull of the loaded feet's
// cells) and a point's signed distance to its edge. Fixed-size storage: every call is [RT].
#pragma once

#include <jointd/hal/backend.hpp>

#include <array>
#include <cstddef>
#include <span>

namespace jointd::balance {

// A point on the ground, m.
struct Point {
  double x = 0;
  double y = 0;
};

inline constexpr std::size_t kMaxFeet = 4;
inline constexpr std::size_t kMaxSupportPoints = kMaxFeet * hal::kMaxFootCells;

class SupportPolygon {
 public:
  // The convex hull of `points` (at most kMaxSupportPoints; more are ignored), counter-clockwise.
  void build(std::span<const Point> points) noexcept;
  std::span<const Point> vertices() const noexcept { return {hull_.data(), size_}; }
  // Signed distance (m) of `p` to the polygon's edge: positive inside, negative outside. A
  // polygon of one or two vertices (a single cell, an edge) has no inside: minus the distance to
  // it. No vertices: minus infinity.
  double margin(Point p) const noexcept;
  // The mean of the vertices (a point inside a polygon of area); (0, 0) when empty.
  Point centre() const noexcept;

 private:
  std::array<Point, kMaxSupportPoints + 1> hull_{};
  std::size_t size_ = 0;
};

}  // namespace jointd::balance
