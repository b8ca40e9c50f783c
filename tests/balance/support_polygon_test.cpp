// The support polygon and the signed margin, on shapes whose answers are known by hand.
#include "balance/support_polygon.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace jointd::balance {
namespace {

SupportPolygon polygon(std::vector<Point> points) {
  SupportPolygon p;
  p.build(points);
  return p;
}

TEST(SupportPolygon, HullOfTwoFeetDropsTheInnerCorners) {
  // Two 16 x 8 cm soles side by side, 4 cm apart: the hull is the outer rectangle.
  const SupportPolygon p = polygon({{0.11, 0.10},
                                    {0.11, 0.02},
                                    {-0.05, 0.10},
                                    {-0.05, 0.02},
                                    {0.11, -0.02},
                                    {0.11, -0.10},
                                    {-0.05, -0.02},
                                    {-0.05, -0.10}});
  ASSERT_EQ(p.vertices().size(), 4u);
  EXPECT_NEAR(p.centre().x, 0.03, 1e-12);
  EXPECT_NEAR(p.centre().y, 0.0, 1e-12);
  // Centre: 8 cm to the front and back edges, 10 cm to the sides.
  EXPECT_NEAR(p.margin({0.03, 0.0}), 0.08, 1e-12);
  EXPECT_NEAR(p.margin({0.10, 0.0}), 0.01, 1e-12);
  EXPECT_NEAR(p.margin({0.03, 0.095}), 0.005, 1e-12);
  // Outside: minus the distance to the nearest edge, or corner.
  EXPECT_NEAR(p.margin({0.13, 0.0}), -0.02, 1e-12);
  EXPECT_NEAR(p.margin({0.14, 0.14}), -0.05, 1e-12);
}

TEST(SupportPolygon, CollinearAndRepeatedPointsLeaveTheCorners) {
  const SupportPolygon p =
      polygon({{0, 0}, {1, 0}, {0.5, 0}, {1, 1}, {0, 1}, {1, 1}, {0.5, 0.5}, {0, 0.5}});
  EXPECT_EQ(p.vertices().size(), 4u);
  EXPECT_NEAR(p.margin({0.5, 0.5}), 0.5, 1e-12);
}

TEST(SupportPolygon, DegenerateSupportHasNoInside) {
  EXPECT_NEAR(polygon({{0, 0}, {1, 0}}).margin({0.5, 0.0}), 0.0, 1e-12);
  EXPECT_NEAR(polygon({{0, 0}, {1, 0}}).margin({0.5, 0.2}), -0.2, 1e-12);
  EXPECT_NEAR(polygon({{0, 0}, {0.5, 0}, {1, 0}}).margin({2, 0}), -1.0, 1e-12);
  EXPECT_NEAR(polygon({{1, 1}}).margin({1, 2}), -1.0, 1e-12);
  EXPECT_TRUE(std::isinf(polygon({}).margin({0, 0})));
}

}  // namespace
}  // namespace jointd::balance
