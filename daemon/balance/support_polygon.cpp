#include "balance/support_polygon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace jointd::balance {
namespace {

// > 0 when o -> a -> b turns counter-clockwise.
double cross(Point o, Point a, Point b) noexcept {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

double distance_to_segment(Point p, Point a, Point b) noexcept {
  const double dx = b.x - a.x;
  const double dy = b.y - a.y;
  const double length_sq = dx * dx + dy * dy;
  const double t =
      length_sq > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / length_sq, 0.0, 1.0) : 0.0;
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

}  // namespace

// Andrew's monotone chain over a sorted copy of the points.
void SupportPolygon::build(std::span<const Point> points) noexcept {
  std::array<Point, kMaxSupportPoints> sorted{};
  const std::size_t n = std::min(points.size(), sorted.size());
  std::copy_n(points.begin(), n, sorted.begin());
  std::sort(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(n),
            [](Point a, Point b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  size_ = 0;
  if (n < 2) {
    if (n == 1) hull_[size_++] = sorted[0];
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {  // lower hull
    while (size_ >= 2 && cross(hull_[size_ - 2], hull_[size_ - 1], sorted[i]) <= 0) --size_;
    hull_[size_++] = sorted[i];
  }
  const std::size_t lower = size_ + 1;
  for (std::size_t i = n - 1; i-- > 0;) {  // upper hull
    while (size_ >= lower && cross(hull_[size_ - 2], hull_[size_ - 1], sorted[i]) <= 0) --size_;
    hull_[size_++] = sorted[i];
  }
  --size_;  // the first point closed the loop
}

double SupportPolygon::margin(Point p) const noexcept {
  if (size_ == 0) return -std::numeric_limits<double>::infinity();
  if (size_ == 1) return -std::hypot(p.x - hull_[0].x, p.y - hull_[0].y);
  double nearest = std::numeric_limits<double>::infinity();
  bool inside = size_ >= 3;
  for (std::size_t i = 0; i < size_; ++i) {
    const Point a = hull_[i];
    const Point b = hull_[(i + 1) % size_];
    nearest = std::min(nearest, distance_to_segment(p, a, b));
    inside = inside && cross(a, b, p) >= 0;
  }
  return inside ? nearest : -nearest;
}

Point SupportPolygon::centre() const noexcept {
  Point sum;
  for (std::size_t i = 0; i < size_; ++i) {
    sum.x += hull_[i].x;
    sum.y += hull_[i].y;
  }
  if (size_ > 0) {
    sum.x /= static_cast<double>(size_);
    sum.y /= static_cast<double>(size_);
  }
  return sum;
}

}  // namespace jointd::balance
