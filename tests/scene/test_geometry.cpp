// SPDX-License-Identifier: BSD-3-Clause
// Geometry.h: the shape constructors and poseFromXyzRpy, the URDF pose that robot sidecars and
// scene files both read.
#include <stamp/scene/Geometry.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace stamp::scene;

TEST(Geometry, ShapeConstructorsSetTheirFields)
{
    const Shape box = Shape::box(Eigen::Vector3d(0.1, 0.2, 0.3));
    EXPECT_EQ(box.type, Shape::Type::Box);
    EXPECT_EQ(box.size, Eigen::Vector3d(0.1, 0.2, 0.3));
    const Shape cylinder = Shape::cylinder(0.05, 0.4);
    EXPECT_EQ(cylinder.type, Shape::Type::Cylinder);
    EXPECT_EQ(cylinder.radius, 0.05);
    EXPECT_EQ(cylinder.length, 0.4);
    EXPECT_EQ(Shape::sphere(0.2).radius, 0.2);
    EXPECT_EQ(Shape::capsule(0.1, 0.3).type, Shape::Type::Capsule);
    EXPECT_EQ(Shape::mesh("a.stl", Eigen::Vector3d(2.0, 2.0, 2.0)).scale, Eigen::Vector3d(2.0, 2.0, 2.0));
}

TEST(Geometry, XyzRpyIsTranslationThenFixedAxisRollPitchYaw)
{
    const Eigen::Vector3d xyz(1.0, -2.0, 0.5);
    EXPECT_TRUE(
        poseFromXyzRpy(xyz, Eigen::Vector3d::Zero()).isApprox(Eigen::Isometry3d(Eigen::Translation3d(xyz)), 0.0));

    // roll = yaw = 90 deg: R = Rz(90) Rx(90) maps x -> y, y -> z, z -> x. The other order,
    // Rx(90) Rz(90), would map x -> z.
    const Eigen::Isometry3d X = poseFromXyzRpy(xyz, Eigen::Vector3d(M_PI / 2, 0.0, M_PI / 2));
    Eigen::Matrix3d expected;
    expected.col(0) = Eigen::Vector3d::UnitY();
    expected.col(1) = Eigen::Vector3d::UnitZ();
    expected.col(2) = Eigen::Vector3d::UnitX();
    EXPECT_TRUE(X.linear().isApprox(expected, 1e-12)) << X.linear();
    EXPECT_EQ(X.translation(), xyz);

    // A general angle triple: R = Rz(yaw) Ry(pitch) Rx(roll), orthonormal.
    const Eigen::Vector3d rpy(0.3, -0.7, 2.1);
    const Eigen::Matrix3d R = poseFromXyzRpy(Eigen::Vector3d::Zero(), rpy).linear();
    const Eigen::Matrix3d byHand =
        (Eigen::AngleAxisd(2.1, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    EXPECT_TRUE(R.isApprox(byHand, 1e-15));
    EXPECT_TRUE((R * R.transpose()).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
    // Pitch alone turns x towards -z (a right-handed rotation about y).
    const Eigen::Matrix3d pitch = poseFromXyzRpy(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, M_PI / 2, 0.0)).linear();
    EXPECT_TRUE((pitch * Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
}
