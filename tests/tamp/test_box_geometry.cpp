// SPDX-License-Identifier: BSD-3-Clause
// Exact box-box distances on hand-computable configurations.
#include <stamp/tamp/BoxGeometry.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace stamp::tamp;

namespace
{
    OrientedBox box(const Eigen::Vector3d &size, const Eigen::Vector3d &t, double yaw = 0.0,
                    const Eigen::Vector3d &axis = Eigen::Vector3d::UnitZ())
    {
        OrientedBox b;
        b.half = 0.5 * size;
        b.X_world_box = Eigen::Isometry3d::Identity();
        b.X_world_box.linear() = Eigen::AngleAxisd(yaw, axis).toRotationMatrix();
        b.X_world_box.translation() = t;
        return b;
    }
}  // namespace

TEST(BoxGeometry, FaceToFaceSeparation)
{
    const auto a = box(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d::Zero());
    const auto b = box(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(1.3, 0.2, -0.1));
    EXPECT_NEAR(signedDistance(a, b), 0.3, 1e-12);
    EXPECT_NEAR(signedDistance(b, a), 0.3, 1e-12);
}

TEST(BoxGeometry, TouchingFacesAreDistanceZero)
{
    const auto a = box(Eigen::Vector3d(0.5, 0.25, 0.15), Eigen::Vector3d::Zero());
    const auto b = box(Eigen::Vector3d(0.5, 0.25, 0.15), Eigen::Vector3d(0.25, 0.0, 0.15));
    EXPECT_NEAR(signedDistance(a, b), 0.0, 1e-12);
}

TEST(BoxGeometry, PenetrationDepthIsSmallestOverlap)
{
    const auto a = box(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d::Zero());
    const auto b = box(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(0.9, 0.5, 0.0));
    EXPECT_NEAR(signedDistance(a, b), -0.1, 1e-12);
}

TEST(BoxGeometry, EdgeToEdgeDistance)
{
    // b turned 45 deg about x and lifted: its lowest edge runs along x at height h - sqrt(2)/2;
    // a's top face is at 0.5, so the closest features are a face and an edge.
    const double h = 2.0;
    const auto a = box(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d::Zero());
    const auto b = box(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(0, 0, h), M_PI / 4, Eigen::Vector3d::UnitX());
    EXPECT_NEAR(signedDistance(a, b), h - std::sqrt(0.5) - 0.5, 1e-12);
    // Crossed edges: a turned 45 deg about y, b about x, stacked; the two edges cross at right angles.
    const auto c = box(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d::Zero(), M_PI / 4, Eigen::Vector3d::UnitY());
    EXPECT_NEAR(signedDistance(c, b), h - 2.0 * std::sqrt(0.5), 1e-12);
}

TEST(BoxGeometry, CornerToCornerDistance)
{
    const auto a = box(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d::Zero());
    const auto b = box(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(2, 2, 2));
    EXPECT_NEAR(signedDistance(a, b), std::sqrt(3.0), 1e-12);
}

TEST(BoxGeometry, MinMaxZOfTurnedBox)
{
    const auto b = box(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(0, 0, 1), M_PI / 4, Eigen::Vector3d::UnitX());
    EXPECT_NEAR(b.minZ(), 1.0 - std::sqrt(0.5), 1e-12);
    EXPECT_NEAR(b.maxZ(), 1.0 + std::sqrt(0.5), 1e-12);
}
