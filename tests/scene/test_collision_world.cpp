// SPDX-License-Identifier: BSD-3-Clause
// CollisionWorld against hand-computed cases: distances, witness points, normals (and that the
// normal is the gradient), margins, allowed contacts, self-collision, meshes.
#include <stamp/scene/CollisionWorld.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include <fcl/fcl.h>

using namespace stamp::scene;

namespace
{
    // Local shape makers (independent of the Geometry.h factories, which live with the robot
    // model).
    PlacedShape box(double x, double y, double z, const Eigen::Isometry3d &X = Eigen::Isometry3d::Identity())
    {
        PlacedShape s;
        s.shape.type = Shape::Type::Box;
        s.shape.size = Eigen::Vector3d(x, y, z);
        s.X_parent_shape = X;
        return s;
    }
    PlacedShape sphere(double r, const Eigen::Isometry3d &X = Eigen::Isometry3d::Identity())
    {
        PlacedShape s;
        s.shape.type = Shape::Type::Sphere;
        s.shape.radius = r;
        s.X_parent_shape = X;
        return s;
    }
    PlacedShape capsule(double r, double length, const Eigen::Isometry3d &X = Eigen::Isometry3d::Identity())
    {
        PlacedShape s;
        s.shape.type = Shape::Type::Capsule;
        s.shape.radius = r;
        s.shape.length = length;
        s.X_parent_shape = X;
        return s;
    }
    PlacedShape cylinder(double r, double length, const Eigen::Isometry3d &X = Eigen::Isometry3d::Identity())
    {
        PlacedShape s;
        s.shape.type = Shape::Type::Cylinder;
        s.shape.radius = r;
        s.shape.length = length;
        s.X_parent_shape = X;
        return s;
    }
    Eigen::Isometry3d at(double x, double y, double z)
    {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = Eigen::Vector3d(x, y, z);
        return X;
    }
    Eigen::Isometry3d rotZ(double angle)
    {
        return Eigen::Isometry3d(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()));
    }

    /** Two single-body groups A and B. */
    struct Pair
    {
        CollisionWorld world;
        GroupId ga, gb;
        BodyId a, b;
        Pair(const PlacedShape &sa, const Eigen::Isometry3d &Xa, const PlacedShape &sb, const Eigen::Isometry3d &Xb)
        {
            ga = world.addGroup("A", BodyKind::Part);
            gb = world.addGroup("B", BodyKind::Part);
            a = world.addBody(ga, "a", {sa}, Xa);
            b = world.addBody(gb, "b", {sb}, Xb);
        }
    };

    void expectConsistent(const DistanceResult &d)
    {
        EXPECT_NEAR(d.normal.norm(), 1.0, 1e-9);
        EXPECT_NEAR(d.distance, d.normal.dot(d.pointA - d.pointB), 1e-6);
    }

    /** The normal must be the gradient of the distance w.r.t. translating body A. */
    void expectNormalIsGradient(CollisionWorld &world, BodyId a, BodyId b, double tolerance)
    {
        const DistanceResult d0 = world.distance(a, b);
        const Eigen::Isometry3d X0 = world.bodyPose(a);
        const double h = 1e-5;
        for (int axis = 0; axis < 3; ++axis)
        {
            Eigen::Isometry3d Xp = X0, Xm = X0;
            Xp.translation()[axis] += h;
            Xm.translation()[axis] -= h;
            world.setBodyPose(a, Xp);
            const double dp = world.distance(a, b).distance;
            world.setBodyPose(a, Xm);
            const double dm = world.distance(a, b).distance;
            EXPECT_NEAR((dp - dm) / (2 * h), d0.normal[axis], tolerance) << "axis " << axis;
        }
        world.setBodyPose(a, X0);
    }
}  // namespace

TEST(CollisionWorld, BoxBoxSeparatedExactDistanceAndWitnesses)
{
    Pair p(box(1, 1, 1), at(0, 0, 0), box(1, 1, 1), at(3, 0.2, 0));
    const DistanceResult d = p.world.distance(p.a, p.b);
    EXPECT_NEAR(d.distance, 2.0, 1e-9);
    EXPECT_NEAR(d.pointA.x(), 0.5, 1e-9);
    EXPECT_NEAR(d.pointB.x(), 2.5, 1e-9);
    // Face-face: any pair on the overlapping face patch is a valid witness.
    EXPECT_GE(d.pointA.y(), -0.3 - 1e-9);
    EXPECT_LE(d.pointA.y(), 0.5 + 1e-9);
    EXPECT_NEAR(d.pointA.y(), d.pointB.y(), 1e-9);
    EXPECT_TRUE(d.normal.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-9));  // from B towards A
    expectConsistent(d);
    EXPECT_FALSE(p.world.inCollision(p.a));
    EXPECT_FALSE(p.world.inCollision(p.ga));
}

TEST(CollisionWorld, BoxBoxCornerDistance)
{
    // Corner (0.5, 0.5, 0.5) of A to corner (1.5, 1.5, 1.5) of B.
    Pair p(box(1, 1, 1), at(0, 0, 0), box(1, 1, 1), at(2, 2, 2));
    const DistanceResult d = p.world.distance(p.a, p.b);
    EXPECT_NEAR(d.distance, std::sqrt(3.0), 1e-6);
    EXPECT_TRUE(d.pointA.isApprox(Eigen::Vector3d(0.5, 0.5, 0.5), 1e-6));
    EXPECT_TRUE(d.pointB.isApprox(Eigen::Vector3d(1.5, 1.5, 1.5), 1e-6));
    EXPECT_TRUE(d.normal.isApprox(-Eigen::Vector3d::Ones().normalized(), 1e-6));
    expectConsistent(d);
}

TEST(CollisionWorld, BoxBoxOverlapGivesNegativePenetration)
{
    Pair p(box(2, 2, 2), at(0, 0, 0), box(2, 2, 2), at(1.7, 0.5, 0));
    const DistanceResult d = p.world.distance(p.a, p.b);
    EXPECT_NEAR(d.distance, -0.3, 1e-6);
    EXPECT_NEAR(d.pointA.x(), 1.0, 1e-6);  // A's face, inside B
    EXPECT_NEAR(d.pointB.x(), 0.7, 1e-6);  // B's face, inside A
    EXPECT_TRUE(d.normal.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-6));
    expectConsistent(d);
    EXPECT_TRUE(p.world.inCollision(p.a));
    EXPECT_TRUE(p.world.inCollision(p.gb));
}

TEST(CollisionWorld, RotatedBoxBoxPenetrationBySeparatingAxes)
{
    // B (unit cube) turned 45 deg about z, centred at x = 1.2: its edge reaches x = 1.2 - sqrt(0.5)
    // into A (unit cube at the origin), the least overlap of all 15 axes: depth 0.5 - (1.2 - 0.70711).
    Eigen::Isometry3d Xb = rotZ(M_PI / 4);
    Xb.translation() = Eigen::Vector3d(1.2, 0.0, 0.0);
    Pair p(box(1, 1, 1), at(0, 0, 0), box(1, 1, 1), Xb);
    const DistanceResult d = p.world.distance(p.a, p.b);
    const double depth = 0.5 - (1.2 - std::sqrt(0.5));
    EXPECT_NEAR(d.distance, -depth, 1e-9);
    EXPECT_TRUE(d.normal.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-9));
    EXPECT_NEAR(d.pointA.x(), 0.5, 1e-9);                   // A's face
    EXPECT_NEAR(d.pointB.x(), 1.2 - std::sqrt(0.5), 1e-9);  // B's edge inside A
    expectConsistent(d);
    expectNormalIsGradient(p.world, p.a, p.b, 1e-4);
    EXPECT_TRUE(p.world.inCollision(p.ga));
}

TEST(CollisionWorld, SphereSphereSeparatedAndPenetrating)
{
    Pair p(sphere(1.0), at(0, 0, 0), sphere(1.0), at(3, 0, 0));
    DistanceResult d = p.world.distance(p.a, p.b);
    EXPECT_NEAR(d.distance, 1.0, 1e-12);
    EXPECT_TRUE(d.pointA.isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
    EXPECT_TRUE(d.pointB.isApprox(Eigen::Vector3d(2, 0, 0), 1e-12));
    EXPECT_TRUE(d.normal.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-12));

    p.world.setBodyPose(p.b, at(1.5, 0, 0));
    d = p.world.distance(p.a, p.b);
    EXPECT_NEAR(d.distance, -0.5, 1e-12);  // -penetration depth
    EXPECT_TRUE(d.pointA.isApprox(Eigen::Vector3d(1.0, 0, 0), 1e-12));
    EXPECT_TRUE(d.pointB.isApprox(Eigen::Vector3d(0.5, 0, 0), 1e-12));
    // The normal does not flip when the bodies start to penetrate.
    EXPECT_TRUE(d.normal.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-12));
    expectConsistent(d);
    EXPECT_TRUE(p.world.inCollision(p.a));
}

TEST(CollisionWorld, BoxSphereSeparatedAndPenetrating)
{
    Pair p(box(2, 2, 2), at(0, 0, 0), sphere(0.5), at(2.0, 0, 0));
    DistanceResult d = p.world.distance(p.a, p.b);
    EXPECT_NEAR(d.distance, 0.5, 1e-9);
    EXPECT_TRUE(d.pointA.isApprox(Eigen::Vector3d(1, 0, 0), 1e-6));
    EXPECT_TRUE(d.pointB.isApprox(Eigen::Vector3d(1.5, 0, 0), 1e-6));
    EXPECT_TRUE(d.normal.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-6));

    p.world.setBodyPose(p.b, at(1.2, 0, 0));
    d = p.world.distance(p.a, p.b);
    EXPECT_NEAR(d.distance, -0.3, 1e-6);
    EXPECT_NEAR(d.pointA.x(), 1.0, 1e-4);  // box face, inside the sphere
    EXPECT_NEAR(d.pointB.x(), 0.7, 1e-4);  // deepest sphere point, inside the box
    EXPECT_TRUE(d.normal.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-3));
    expectConsistent(d);

    // Sphere centre inside the box: depth = distance to the nearest face + radius.
    p.world.setBodyPose(p.b, at(0.8, 0, 0));
    d = p.world.distance(p.a, p.b);
    EXPECT_NEAR(d.distance, -(0.2 + 0.5), 1e-5);
    EXPECT_TRUE(d.normal.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-3));
}

TEST(CollisionWorld, CapsuleCapsuleExact)
{
    // Crossing capsules along x (at z = 0) and along y (at z = 0.5), radii 0.1 and 0.2.
    const Eigen::Isometry3d alongX(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
    const Eigen::Isometry3d alongY(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()));
    Pair p(capsule(0.1, 2.0, alongX), at(0, 0, 0), capsule(0.2, 2.0, alongY), at(0.3, 0.4, 0.5));
    DistanceResult d = p.world.distance(p.a, p.b);
    EXPECT_NEAR(d.distance, 0.5 - 0.3, 1e-12);
    EXPECT_TRUE(d.pointA.isApprox(Eigen::Vector3d(0.3, 0, 0.1), 1e-12));
    EXPECT_TRUE(d.pointB.isApprox(Eigen::Vector3d(0.3, 0, 0.3), 1e-12));
    EXPECT_TRUE(d.normal.isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));

    p.world.setBodyPose(p.b, at(0.3, 0.4, 0.25));
    d = p.world.distance(p.a, p.b);
    EXPECT_NEAR(d.distance, 0.25 - 0.3, 1e-12);
    EXPECT_TRUE(d.normal.isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));
    expectConsistent(d);
}

TEST(CollisionWorld, CapsuleBoxAndCylinderBox)
{
    // Vertical capsule (radius 0.1, segment z in [-0.5, 0.5]) next to a unit box.
    Pair p(capsule(0.1, 1.0), at(0.8, 0, 0), box(1, 1, 1), at(0, 0, 0));
    DistanceResult d = p.world.distance(p.a, p.b);
    EXPECT_NEAR(d.distance, 0.2, 1e-6);
    EXPECT_TRUE(d.normal.isApprox(Eigen::Vector3d(1, 0, 0), 1e-6));
    p.world.setBodyPose(p.a, at(0.55, 0, 0));
    d = p.world.distance(p.a, p.b);
    EXPECT_NEAR(d.distance, -0.05, 1e-6);
    EXPECT_TRUE(d.normal.isApprox(Eigen::Vector3d(1, 0, 0), 1e-3));
    expectConsistent(d);

    Pair c(cylinder(0.2, 1.0), at(0, 0, 1.3), box(1, 1, 1), at(0, 0, 0));
    d = c.world.distance(c.a, c.b);
    EXPECT_NEAR(d.distance, 0.3, 1e-6);  // cylinder bottom at z = 0.8, box top at 0.5
    EXPECT_TRUE(d.normal.isApprox(Eigen::Vector3d(0, 0, 1), 1e-6));
}

TEST(CollisionWorld, RotatedBoxAndMultiShapeBody)
{
    // A unit box turned 45 degrees about z reaches sqrt(2)/2 along x.
    CollisionWorld world;
    const GroupId g1 = world.addGroup("g1", BodyKind::Part);
    const GroupId g2 = world.addGroup("g2", BodyKind::Static);
    const BodyId a = world.addBody(g1, "a", {box(1, 1, 1, rotZ(M_PI / 4))}, at(0, 0, 0));
    const BodyId b = world.addBody(g2, "b", {sphere(0.5)}, at(2, 0, 0));
    EXPECT_NEAR(world.distance(a, b).distance, 2 - std::sqrt(0.5) - 0.5, 1e-6);

    // A body of two spheres: the distance is the minimum over its shapes.
    const BodyId c = world.addBody(g2, "c", {sphere(0.1, at(0, 0, 5)), sphere(0.1, at(0, 0, 1.0))}, at(0, 0, 0));
    EXPECT_NEAR(world.distance(a, c).distance, 1.0 - 0.5 - 0.1, 1e-6);
    EXPECT_EQ(world.minDistance(a).bodyB, c);
}

TEST(CollisionWorld, NormalIsTheDistanceGradient)
{
    const Eigen::Isometry3d tilt = Eigen::Isometry3d(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
    {
        Pair p(box(0.4, 0.3, 0.2), tilt * at(0.1, 0.2, 0.3), box(0.5, 0.25, 0.15), at(0.7, 0.3, 0.1));
        expectNormalIsGradient(p.world, p.a, p.b, 1e-4);  // separated
        p.world.setBodyPose(p.a, at(0.45, 0.32, 0.12) * tilt);
        ASSERT_LT(p.world.distance(p.a, p.b).distance, 0.0);
        expectNormalIsGradient(p.world, p.a, p.b, 1e-3);  // penetrating (EPA)
    }
    {
        Pair p(capsule(0.05, 0.4), tilt * at(0, 0, 0), sphere(0.1), at(0.3, 0.1, 0.2));
        expectNormalIsGradient(p.world, p.a, p.b, 1e-6);
        p.world.setBodyPose(p.b, at(0.08, 0.05, 0.1));
        ASSERT_LT(p.world.distance(p.a, p.b).distance, 0.0);
        expectNormalIsGradient(p.world, p.a, p.b, 1e-6);
    }
}

TEST(CollisionWorld, ClearanceMargin)
{
    Pair p(box(1, 1, 1), at(0, 0, 0), box(1, 1, 1), at(1.05, 0, 0));  // 5 cm apart
    EXPECT_FALSE(p.world.inCollision(p.a, 0.0));
    EXPECT_FALSE(p.world.inCollision(p.a, 0.04));
    EXPECT_TRUE(p.world.inCollision(p.a, 0.06));
    EXPECT_TRUE(p.world.inCollision(p.ga, 0.06));
    EXPECT_EQ(p.world.collidingPairs(p.ga, 0.06).size(), 1u);
    EXPECT_TRUE(p.world.collidingPairs(p.ga, 0.04).empty());

    Pair s(sphere(0.5), at(0, 0, 0), capsule(0.5, 1.0), at(1.1, 0, 0));  // 10 cm apart (analytic path)
    EXPECT_FALSE(s.world.inCollision(s.a, 0.09));
    EXPECT_TRUE(s.world.inCollision(s.a, 0.11));
    EXPECT_THROW(s.world.inCollision(s.a, -0.1), std::invalid_argument);
}

TEST(CollisionWorld, ContactToleranceLetsAPairOverlapThatMuch)
{
    // A brick 0.5 mm into its support: a collision of the true shapes, none with a 1 mm
    // contact tolerance; 1.5 mm into it is one either way.
    for (const double depth : {0.0005, 0.0015})
    {
        Pair p(box(1, 1, 1), at(0, 0, 0), box(1, 1, 1), at(0, 0, 1.0 - depth));
        EXPECT_TRUE(p.world.inCollision(p.a));
        p.world.setContactTolerance(p.a, p.b, 0.001);
        EXPECT_DOUBLE_EQ(p.world.contactTolerance(p.b, p.a), 0.001);
        EXPECT_EQ(p.world.inCollision(p.a), depth > 0.001) << depth;
        EXPECT_EQ(p.world.collidingPairs(p.ga).size(), depth > 0.001 ? 1u : 0u) << depth;
        // A margin counts from the tolerance on; distances see the pair that much farther.
        EXPECT_TRUE(p.world.inCollision(p.a, 0.001));
        EXPECT_NEAR(p.world.minDistance(p.a).distance, 0.001 - depth, 1e-9);
        EXPECT_NEAR(p.world.distance(p.a, p.b).distance, -depth, 1e-9);  // the true one
        ASSERT_EQ(p.world.distancesBelow(p.ga, 0.01).size(), 1u);
        EXPECT_NEAR(p.world.distancesBelow(p.ga, 0.01).front().distance, 0.001 - depth, 1e-9);
        p.world.setContactTolerance(p.a, p.b, 0.0);
        EXPECT_TRUE(p.world.inCollision(p.a));
    }
    // Cylinders take the exact penetration depth too (0.5 mm into a box).
    Pair c(cylinder(0.1, 0.4), at(0, 0, 0.2 - 0.0005), box(1, 1, 0.1), at(0, 0, -0.05));
    EXPECT_TRUE(c.world.inCollision(c.a));
    c.world.setContactTolerance(c.a, c.b, 0.001);
    EXPECT_FALSE(c.world.inCollision(c.a));
    Pair bad(box(1, 1, 1), at(0, 0, 0), box(1, 1, 1), at(2, 0, 0));
    EXPECT_THROW(bad.world.setContactTolerance(bad.a, bad.a, 0.001), std::invalid_argument);
    EXPECT_THROW(bad.world.setContactTolerance(bad.a, bad.b, -0.001), std::invalid_argument);
    EXPECT_THROW(bad.world.setContactTolerance(bad.a, bad.b, std::nan("")), std::invalid_argument);
}

TEST(CollisionWorld, ContactToleranceOnlyNearItsPoses)
{
    // The tolerance holds while body a is within 2 cm / 0.1 rad of its design pose (and b of
    // its own, where given): a brick set on its support, not one dragged along it.
    Pair p(box(1, 1, 1), at(0, 0, 0), box(1, 1, 1), at(0, 0, 0.9995));
    ContactPose pose;
    pose.X_world_a = at(0, 0, 0);
    p.world.setContactTolerance(p.a, p.b, 0.001, {pose}, 0.02, 0.1);
    EXPECT_FALSE(p.world.inCollision(p.a));
    p.world.setBodyPose(p.a, at(0.015, 0, 0));  // slid 1.5 cm: still near
    EXPECT_FALSE(p.world.inCollision(p.a));
    p.world.setBodyPose(p.a, at(0.025, 0, 0));  // 2.5 cm: no tolerance, the overlap collides
    EXPECT_TRUE(p.world.inCollision(p.a));
    EXPECT_DOUBLE_EQ(p.world.contactTolerance(p.a, p.b), 0.0);
    p.world.setBodyPose(p.a, at(0, 0, 0) * rotZ(0.2));  // turned too far
    EXPECT_TRUE(p.world.inCollision(p.a));
    // With b's pose too: both must be near.
    pose.withB = true;
    pose.X_world_b = at(0, 0, 0.9995);
    p.world.setBodyPose(p.a, at(0, 0, 0));
    p.world.setContactTolerance(p.a, p.b, 0.001, {pose}, 0.02, 0.1);
    EXPECT_FALSE(p.world.inCollision(p.b));
    p.world.setBodyPose(p.b, at(0.03, 0, 0.9995));
    EXPECT_TRUE(p.world.inCollision(p.b));
}

TEST(CollisionWorld, AllowedContacts)
{
    CollisionWorld world;
    const GroupId robot = world.addGroup("robot", BodyKind::RobotLink);
    const GroupId part = world.addGroup("part", BodyKind::Part);
    const GroupId support = world.addGroup("support", BodyKind::Part);
    const BodyId base = world.addBody(robot, "base", {box(0.5, 0.5, 0.2)}, at(5, 0, 0));
    const BodyId gripper = world.addBody(robot, "gripper", {sphere(0.05)}, at(0, 0, 0.2));
    const BodyId p = world.addBody(part, "p", {box(0.5, 0.25, 0.15)}, at(0, 0, 0.1));
    const BodyId s = world.addBody(support, "s", {box(1, 1, 0.1)}, at(0, 0, 0.0));  // overlaps the part by 2.5 cm

    EXPECT_TRUE(world.inCollision(gripper));
    EXPECT_TRUE(world.inCollision(p));

    // Gripper touching the part it holds: a body-group exclusion.
    world.setAllowedContact(gripper, part);
    EXPECT_TRUE(world.isContactAllowed(gripper, p));
    EXPECT_TRUE(world.isContactAllowed(p, gripper));
    EXPECT_FALSE(world.inCollision(gripper));
    EXPECT_FALSE(world.inCollision(robot));
    EXPECT_FALSE(world.isContactAllowed(base, p));

    // Placed part resting on its support: group-group.
    EXPECT_TRUE(world.inCollision(part));
    world.setAllowedContact(part, support);
    EXPECT_FALSE(world.inCollision(part));
    EXPECT_FALSE(world.minDistance(part, 10.0).bodyB == s);

    // Body-body, and removing an allowance again.
    world.setAllowedContact(gripper, part, false);
    EXPECT_TRUE(world.inCollision(gripper));
    world.setAllowedContact(gripper, p);
    EXPECT_FALSE(world.inCollision(gripper));
    world.setAllowedContact(gripper, p, false);
    EXPECT_TRUE(world.inCollision(gripper));

    // Disabled bodies are ignored.
    world.setBodyEnabled(p, false);
    EXPECT_FALSE(world.inCollision(gripper));
    world.setBodyEnabled(p, true);

    // The explicit two-body distance ignores allowances.
    world.setAllowedContact(gripper, p);
    EXPECT_LT(world.distance(gripper, p).distance, 0.0);
    world.clearAllowedContacts();
    EXPECT_FALSE(world.isContactAllowed(gripper, p));
}

TEST(CollisionWorld, IgnoredGroupsAreLeftOutAndTakenBackWithTheirOwnFlags)
{
    // Two robots and a part around a probe: an ignored group is left out of every query kind
    // (robot groups go through the per-robot boxes, parts through the tree), taking it back
    // restores the answers, and a body the caller disabled stays disabled through it.
    CollisionWorld world;
    const GroupId probe = world.addGroup("probe", BodyKind::RobotLink);
    const GroupId other = world.addGroup("other", BodyKind::RobotLink);
    const GroupId part = world.addGroup("part", BodyKind::Part);
    world.addBody(probe, "tip", {sphere(0.1)}, at(0, 0, 1));
    const BodyId arm = world.addBody(other, "arm", {capsule(0.05, 0.4)}, at(0.12, 0, 1));
    world.addBody(other, "base", {box(0.3, 0.3, 0.3)}, at(3, 0, 0.15));
    const BodyId brick = world.addBody(part, "brick", {box(0.2, 0.1, 0.1)}, at(-0.14, 0, 1));
    EXPECT_FALSE(world.groupIgnored(other));
    ASSERT_EQ(world.collidingPairs(probe).size(), 2u);
    world.setGroupIgnored(other, true);
    EXPECT_TRUE(world.groupIgnored(other));
    ASSERT_EQ(world.collidingPairs(probe).size(), 1u);
    EXPECT_EQ(world.collidingPairs(probe).front().b, brick);
    EXPECT_EQ(world.distancesBelow(probe, 0.5).size(), 1u);
    EXPECT_EQ(world.minDistance(probe, 1.0).bodyB, brick);
    world.setGroupIgnored(part, true);
    EXPECT_FALSE(world.inCollision(probe, 0.05));
    EXPECT_FALSE(world.minDistance(probe, 1.0).found());
    EXPECT_TRUE(world.bodyEnabled(arm));  // the bodies' own flags are untouched
    world.setGroupIgnored(other, false);
    world.setGroupIgnored(part, false);
    EXPECT_EQ(world.collidingPairs(probe).size(), 2u);
    world.setBodyEnabled(arm, false);
    world.setGroupIgnored(other, true);
    world.setGroupIgnored(other, false);
    EXPECT_FALSE(world.bodyEnabled(arm));
    ASSERT_EQ(world.collidingPairs(probe).size(), 1u);
    EXPECT_EQ(world.collidingPairs(probe).front().b, brick);
}

TEST(CollisionWorld, SelfCollisionWithExcludedLinkPairs)
{
    CollisionWorld world;
    const GroupId robot = world.addGroup("arm", BodyKind::RobotLink);
    EXPECT_TRUE(world.selfCollision(robot));
    // A chain of capsules along x, each touching the next (adjacent links overlap at joints).
    const Eigen::Isometry3d alongX(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
    world.addBody(robot, "l0", {capsule(0.05, 0.4, alongX)}, at(0.0, 0, 1));
    world.addBody(robot, "l1", {capsule(0.05, 0.4, alongX)}, at(0.45, 0, 1));
    const BodyId l2 = world.addBody(robot, "l2", {capsule(0.05, 0.4, alongX)}, at(0.9, 0, 1));
    EXPECT_TRUE(world.inCollision(robot));
    world.setAllowedContacts(robot, {{"l0", "l1"}, {"l1", "l2"}});
    EXPECT_FALSE(world.inCollision(robot));
    EXPECT_GT(world.minDistance(robot).distance, 0.0);

    // Fold l2 back onto l0: a non-adjacent self-collision.
    world.setBodyPose(l2, at(0.05, 0, 1.05));
    EXPECT_TRUE(world.inCollision(robot));
    const auto pairs = world.collidingPairs(robot);
    ASSERT_EQ(pairs.size(), 1u);
    EXPECT_EQ(world.bodyName(pairs[0].a), "l0");
    EXPECT_EQ(world.bodyName(pairs[0].b), "l2");
    EXPECT_LT(world.minDistance(robot).distance, 0.0);
    // A single link's query never looks at its own group.
    EXPECT_FALSE(world.inCollision(l2));
    world.setSelfCollision(robot, false);
    EXPECT_FALSE(world.inCollision(robot));
    EXPECT_THROW(world.setAllowedContacts(robot, {{"l0", "nope"}}), std::invalid_argument);
}

TEST(CollisionWorld, MinDistanceAndDistancesBelow)
{
    CollisionWorld world;
    const GroupId robot = world.addGroup("robot", BodyKind::RobotLink);
    const GroupId env = world.addGroup("env", BodyKind::Static);
    world.setSelfCollision(robot, false);
    const BodyId link = world.addBody(robot, "link", {sphere(0.1)}, at(0, 0, 0));
    const BodyId near = world.addBody(env, "near", {box(0.2, 0.2, 0.2)}, at(0.5, 0, 0));  // 0.3
    const BodyId mid = world.addBody(env, "mid", {box(0.2, 0.2, 0.2)}, at(0, 0.8, 0));    // 0.6
    world.addBody(env, "far", {box(0.2, 0.2, 0.2)}, at(0, 0, 3.0));                       // 2.8

    const DistanceResult d = world.minDistance(robot);
    EXPECT_EQ(d.bodyA, link);
    EXPECT_EQ(d.bodyB, near);
    EXPECT_NEAR(d.distance, 0.3, 1e-9);
    EXPECT_TRUE(d.normal.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-9));

    EXPECT_FALSE(world.minDistance(robot, 0.25).found());
    EXPECT_TRUE(std::isinf(world.minDistance(robot, 0.25).distance));
    EXPECT_TRUE(world.minDistance(robot, 0.35).found());

    auto below = world.distancesBelow(robot, 1.0);
    ASSERT_EQ(below.size(), 2u);
    std::sort(below.begin(), below.end(),
              [](const DistanceResult &x, const DistanceResult &y) { return x.distance < y.distance; });
    EXPECT_EQ(below[0].bodyB, near);
    EXPECT_EQ(below[1].bodyB, mid);
    EXPECT_NEAR(below[1].distance, 0.6, 1e-9);
    EXPECT_TRUE(world.distancesBelow(robot, 0.1).empty());
}

TEST(CollisionWorld, MovedBodiesAreSeenByTheBroadPhase)
{
    CollisionWorld world;
    const GroupId parts = world.addGroup("parts", BodyKind::Part);
    const GroupId robot = world.addGroup("robot", BodyKind::RobotLink);
    std::vector<BodyId> ids;
    for (int i = 0; i < 20; ++i)
        ids.push_back(world.addBody(parts, "p" + std::to_string(i), {box(0.5, 0.25, 0.15)}, at(i, 0, 0)));
    const BodyId link = world.addBody(robot, "link", {capsule(0.05, 0.3)}, at(0, 5, 0));
    EXPECT_FALSE(world.inCollision(robot));
    // Move the robot onto part 7, then move part 7 away, then bring part 3 to the robot.
    world.setBodyPose(link, at(7, 0, 0));
    EXPECT_TRUE(world.inCollision(robot));
    world.setBodyPose(ids[7], at(7, 10, 0));
    EXPECT_FALSE(world.inCollision(robot));
    world.setBodyPose(ids[3], at(7, 0.1, 0));
    EXPECT_TRUE(world.inCollision(robot));
    EXPECT_EQ(world.minDistance(link).bodyB, ids[3]);
}

TEST(CollisionWorld, AllowedContactsKeptCurrentThroughEveryKindOfRule)
{
    // Rules of all three kinds switched on and off in random order, with queries in between (so
    // that the pair matrix is current when the next rule changes): every pair is allowed exactly
    // when some rule allows it.
    CollisionWorld world;
    std::vector<GroupId> groups;
    std::vector<BodyId> bodies;
    for (int g = 0; g < 3; ++g)
    {
        groups.push_back(world.addGroup("g" + std::to_string(g), g == 0 ? BodyKind::RobotLink : BodyKind::Part));
        for (int b = 0; b < 4; ++b)
            bodies.push_back(world.addBody(groups.back(), "b" + std::to_string(b), {box(0.1, 0.1, 0.1)}, at(g, b, 0)));
    }
    std::set<std::pair<std::uint32_t, std::uint32_t>> bodyRules, groupRules;  // unordered pairs
    std::set<std::pair<std::uint32_t, std::uint32_t>> bodyGroupRules;         // (body, group)
    const auto unordered = [](std::uint32_t a, std::uint32_t b) {
        return std::make_pair(std::min(a, b), std::max(a, b));
    };
    const auto expected = [&](BodyId a, BodyId b) {
        const std::uint32_t ga = world.bodyGroup(a).value, gb = world.bodyGroup(b).value;
        return bodyRules.count(unordered(a.value, b.value)) != 0 || bodyGroupRules.count({a.value, gb}) != 0 ||
               bodyGroupRules.count({b.value, ga}) != 0 || groupRules.count(unordered(ga, gb)) != 0;
    };
    std::mt19937 rng(11);
    const auto pick = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
    for (int step = 0; step < 400; ++step)
    {
        const bool on = pick(2) == 0;
        const BodyId a = bodies[pick(bodies.size())];
        const std::size_t kind = pick(5);  // body-group rules (the carriers' switch) most often
        if (kind == 0)
        {
            const BodyId b = bodies[pick(bodies.size())];
            world.setAllowedContact(a, b, on);
            on ? (void)bodyRules.insert(unordered(a.value, b.value))
               : (void)bodyRules.erase(unordered(a.value, b.value));
        }
        else if (kind == 1)
        {
            const GroupId g = groups[pick(groups.size())], h = groups[pick(groups.size())];
            world.setAllowedContact(g, h, on);
            on ? (void)groupRules.insert(unordered(g.value, h.value))
               : (void)groupRules.erase(unordered(g.value, h.value));
        }
        else
        {
            const GroupId g = groups[pick(groups.size())];
            world.setAllowedContact(a, g, on);
            on ? (void)bodyGroupRules.insert({a.value, g.value}) : (void)bodyGroupRules.erase({a.value, g.value});
        }
        for (const BodyId x : bodies)
            for (const BodyId y : bodies)
                ASSERT_EQ(world.isContactAllowed(x, y), expected(x, y)) << "step " << step;
    }
}

TEST(CollisionWorld, PairsComeOutInOneOrderWhateverMovedBefore)
{
    // Two worlds with the same bodies at the same poses, one of which saw its parts carried
    // around and put back: the queries list the same pairs in the same order (the planner's
    // decisions and messages may follow the first pair reported).
    const auto build = [](CollisionWorld &world) {
        const GroupId robot = world.addGroup("robot", BodyKind::RobotLink);
        std::vector<BodyId> parts;
        for (int i = 0; i < 30; ++i)
        {
            const GroupId g = world.addGroup("part" + std::to_string(i), BodyKind::Part);
            parts.push_back(world.addBody(g, "p", {box(0.3, 0.3, 0.3)}, at(0.05 * i, 0.02 * (i % 5), 0)));
        }
        world.addBody(robot, "link", {capsule(0.2, 1.0)}, at(0.7, 0, 0));
        return std::make_pair(robot, parts);
    };
    CollisionWorld fresh, moved;
    const auto [robotA, partsA] = build(fresh);
    const auto [robotB, partsB] = build(moved);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> far(5.0, 20.0);
    for (int round = 0; round < 200; ++round)
    {
        const BodyId p = partsB[static_cast<std::size_t>(round * 7) % partsB.size()];
        const Eigen::Isometry3d back = moved.bodyPose(p);
        moved.setBodyPose(p, at(far(rng), far(rng), 0));
        EXPECT_FALSE(moved.collidingPairs(robotB, 0.0).empty());
        moved.setBodyPose(p, back);
    }
    const auto bodies = [](const std::vector<CollisionPair> &pairs) {
        std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
        for (const CollisionPair &pair : pairs)
            out.emplace_back(pair.a.value, pair.b.value);
        return out;
    };
    ASSERT_GT(fresh.collidingPairs(robotA, 0.0).size(), 5u);
    EXPECT_EQ(bodies(fresh.collidingPairs(robotA, 0.0)), bodies(moved.collidingPairs(robotB, 0.0)));
    const auto distancesA = fresh.distancesBelow(robotA, 0.5);
    const auto distancesB = moved.distancesBelow(robotB, 0.5);
    ASSERT_EQ(distancesA.size(), distancesB.size());
    for (std::size_t k = 0; k < distancesA.size(); ++k)
        EXPECT_EQ(distancesA[k].bodyB.value, distancesB[k].bodyB.value) << k;
}

TEST(CollisionWorld, MeshBodies)
{
    // A unit cube as OBJ, read through assimp into a BVH model.
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "stamp_test_collision_mesh";
    std::filesystem::create_directories(dir);
    const std::string path = (dir / "cube.obj").string();
    {
        std::ofstream f(path);
        f << "v -0.5 -0.5 -0.5\nv 0.5 -0.5 -0.5\nv 0.5 0.5 -0.5\nv -0.5 0.5 -0.5\n"
             "v -0.5 -0.5 0.5\nv 0.5 -0.5 0.5\nv 0.5 0.5 0.5\nv -0.5 0.5 0.5\n"
             "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\n"
             "f 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";
    }
    PlacedShape mesh;
    mesh.shape.type = Shape::Type::Mesh;
    mesh.shape.meshPath = path;
    mesh.shape.scale = Eigen::Vector3d(2, 2, 2);  // 2 m cube

    Pair p(mesh, at(0, 0, 0), box(1, 1, 1), at(2.0, 0, 0));
    DistanceResult d = p.world.distance(p.a, p.b);
    EXPECT_NEAR(d.distance, 0.5, 1e-6);
    EXPECT_TRUE(d.normal.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-6));
    EXPECT_FALSE(p.world.inCollision(p.a));
    EXPECT_TRUE(p.world.inCollision(p.a, 0.6));

    // Penetration with a mesh: FCL has no EPA for BVH models, the depth comes from contacts
    // (an estimate). Check sign, rough depth and the normal direction.
    p.world.setBodyPose(p.b, at(1.3, 0, 0));
    EXPECT_TRUE(p.world.inCollision(p.a));
    d = p.world.distance(p.a, p.b);
    EXPECT_LT(d.distance, 0.0);
    EXPECT_GT(d.distance, -0.5);  // true depth 0.2; contact-based depths of meshes are estimates
    EXPECT_GT(-d.normal.x(), 0.9);
    expectConsistent(d);

    // FCL treats meshes as triangle soups, not solids: a box wholly inside the closed cube mesh
    // touches no triangle and is not in collision (documented limitation: use primitives or
    // convex decompositions for parts that can swallow others).
    p.world.setBodyPose(p.b, at(0.1, 0, 0));
    EXPECT_FALSE(p.world.inCollision(p.a));

    PlacedShape missing = mesh;
    missing.shape.meshPath = (dir / "nope.stl").string();
    CollisionWorld world;
    const GroupId g = world.addGroup("g", BodyKind::Static);
    EXPECT_THROW(world.addBody(g, "m", {missing}), std::runtime_error);
    EXPECT_EQ(world.numBodies(), 0u);
    std::filesystem::remove_all(dir);
}

TEST(CollisionWorld, RejectsBadInput)
{
    CollisionWorld world;
    const GroupId g = world.addGroup("g", BodyKind::Static);
    EXPECT_THROW(world.addGroup("g", BodyKind::Part), std::invalid_argument);
    EXPECT_THROW(world.addBody(g, "b", {}), std::invalid_argument);
    EXPECT_THROW(world.addBody(g, "b", {box(1, 0, 1)}), std::invalid_argument);
    EXPECT_THROW(world.addBody(g, "b", {sphere(-1)}), std::invalid_argument);
    EXPECT_THROW(world.addBody(g, "b", {capsule(0.1, std::nan(""))}), std::invalid_argument);
    world.addBody(g, "b", {box(1, 1, 1)});
    EXPECT_THROW(world.addBody(g, "b", {box(1, 1, 1)}), std::invalid_argument);
    EXPECT_THROW(world.setBodyPose(BodyId{42}, at(0, 0, 0)), std::out_of_range);
    EXPECT_THROW(world.setGroupPoses(g, {}), std::invalid_argument);
    EXPECT_EQ(world.findGroup("g"), g);
    EXPECT_FALSE(world.findGroup("h").valid());
    EXPECT_FALSE(world.findBody(g, "c").valid());
    EXPECT_THROW(world.distancesBelow(g, std::numeric_limits<double>::infinity()), std::invalid_argument);
}

TEST(CollisionWorld, ClosedFormSweptSphereBoxIsExact)
{
    // Capsules and spheres against boxes are computed in closed form. References: for separated
    // pairs a ternary search on the (convex) segment-to-box distance, exact to ~1e-12; FCL's
    // libccd GJK/EPA as a second opinion (GJK converges from above, with errors up to ~1e-4 m
    // here: the closed form must never be above it).
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    auto randomRotation = [&]() {
        Eigen::Quaterniond q(u(rng), u(rng), u(rng), u(rng));
        q.normalize();
        return Eigen::Isometry3d(q);
    };
    int separated = 0, penetrating = 0;
    for (int i = 0; i < 300; ++i)
    {
        const Eigen::Vector3d size(0.2 + 0.5 * std::abs(u(rng)), 0.2 + 0.5 * std::abs(u(rng)),
                                   0.2 + 0.5 * std::abs(u(rng)));
        const double r = 0.05 + 0.1 * std::abs(u(rng));
        const double length = i % 3 == 0 ? 0.0 : 0.6 * std::abs(u(rng));
        const PlacedShape swept = length == 0.0 ? sphere(r) : capsule(r, length);
        const Eigen::Isometry3d X_box = at(0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng)) * randomRotation();
        const Eigen::Isometry3d X_swept = at(0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng)) * randomRotation();
        Pair p(swept, X_swept, box(size.x(), size.y(), size.z()), X_box);
        const DistanceResult d = p.world.distance(p.a, p.b);
        const DistanceResult swapped = p.world.distance(p.b, p.a);
        expectConsistent(d);
        EXPECT_NEAR(swapped.distance, d.distance, 1e-6);
        EXPECT_TRUE(swapped.normal.isApprox(-d.normal, 1e-3));

        // Exact reference of the axis-to-box distance.
        const Eigen::Vector3d h = 0.5 * size;
        const Eigen::Vector3d s0 = X_box.inverse() * (X_swept * Eigen::Vector3d(0, 0, -0.5 * length));
        const Eigen::Vector3d s1 = X_box.inverse() * (X_swept * Eigen::Vector3d(0, 0, 0.5 * length));
        auto axisDistance = [&](double t) {
            const Eigen::Vector3d q = s0 + t * (s1 - s0);
            return (q - q.cwiseMax(-h).cwiseMin(h)).norm();
        };
        double lo = 0.0, hi = 1.0;
        for (int k = 0; k < 200; ++k)
        {
            const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
            (axisDistance(m1) < axisDistance(m2) ? hi : lo) = (axisDistance(m1) < axisDistance(m2) ? m2 : m1);
        }
        const double exactAxis = axisDistance(0.5 * (lo + hi));

        fcl::CollisionObjectd oa(length == 0.0
                                     ? std::shared_ptr<fcl::CollisionGeometryd>(std::make_shared<fcl::Sphered>(r))
                                     : std::make_shared<fcl::Capsuled>(r, length),
                                 X_swept);
        fcl::CollisionObjectd ob(std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z()), X_box);
        fcl::DistanceRequestd request(true, true);
        fcl::DistanceResultd reference;
        fcl::distance(&oa, &ob, request, reference);

        if (exactAxis > 1e-6)
        {
            // Axis outside the box: the closed form applies, separated or penetrating.
            EXPECT_NEAR(d.distance, exactAxis - r, 1e-9) << "pair " << i;
            EXPECT_LE(d.distance, reference.min_distance + 1e-9) << "pair " << i;
            EXPECT_NEAR(d.distance, reference.min_distance, 2e-4) << "pair " << i;
            // Witnesses: on the box surface and on the capsule surface.
            const Eigen::Vector3d b = X_box.inverse() * d.pointB;
            EXPECT_LE((b.cwiseAbs() - h).maxCoeff(), 1e-9);
            EXPECT_NEAR((b.cwiseAbs() - h).maxCoeff(), 0.0, 1e-9);
            const Eigen::Vector3d a = X_box.inverse() * d.pointA;
            const double ta = std::clamp((a - s0).dot(s1 - s0) / std::max((s1 - s0).squaredNorm(), 1e-300), 0.0, 1.0);
            EXPECT_NEAR((a - (s0 + ta * (s1 - s0))).norm(), r, 1e-9) << "pair " << i;
        }
        else
        {
            // Axis inside the box: our support-function penetration depth. FCL's EPA as a second
            // opinion: it approximates the capsule from inside, so its depth is a little short.
            EXPECT_LE(d.distance, reference.min_distance + 1e-9) << "pair " << i;
            EXPECT_NEAR(d.distance, reference.min_distance, 1e-5) << "pair " << i;
        }
        separated += d.distance > 1e-3 ? 1 : 0;
        penetrating += d.distance < -1e-3 ? 1 : 0;
        EXPECT_EQ(p.world.inCollision(p.a), d.distance < 0.0) << "pair " << i << " d " << d.distance;
    }
    EXPECT_GT(separated, 50);
    EXPECT_GT(penetrating, 50);
}

TEST(CollisionWorld, SeveralGroupsAsOneQuery)
{
    // A robot carrying a part: the part's contacts with the world count, the gripper-part contact
    // is allowed, other robot-part contacts are collisions.
    CollisionWorld world;
    const GroupId robot = world.addGroup("robot", BodyKind::RobotLink);
    const GroupId part = world.addGroup("part", BodyKind::Part);
    const GroupId env = world.addGroup("env", BodyKind::Static);
    const BodyId arm = world.addBody(robot, "arm", {capsule(0.05, 1.0)}, at(0, 0, 1.2));
    const BodyId gripper = world.addBody(robot, "gripper", {sphere(0.06)}, at(0, 0, 0.6));
    world.setAllowedContact(arm, gripper);
    const BodyId p = world.addBody(part, "p", {box(0.5, 0.25, 0.15)}, at(0, 0, 0.5));
    const BodyId wall = world.addBody(env, "wall", {box(0.1, 2, 2)}, at(0.5, 0, 1));
    world.setAllowedContact(gripper, part);

    const std::vector<GroupId> both{robot, part};
    EXPECT_FALSE(world.inCollision(robot));
    EXPECT_FALSE(world.inCollision(both));
    EXPECT_GT(world.minDistance(both).distance, 0.0);

    // The part swings into the wall: only the joint query (and the part's own) sees it.
    world.setBodyPose(p, at(0.3, 0, 0.5));
    EXPECT_FALSE(world.inCollision(robot));
    EXPECT_TRUE(world.inCollision(both));
    const auto pairs = world.collidingPairs(both);
    ASSERT_EQ(pairs.size(), 1u);
    EXPECT_EQ(pairs[0].a, p);
    EXPECT_EQ(pairs[0].b, wall);
    EXPECT_LT(world.minDistance(both).distance, 0.0);
    EXPECT_EQ(world.minDistance(both).bodyB, wall);

    // The part hits the arm (not the gripper): a pair between two groups of the query.
    world.setBodyPose(p, at(0, 0, 0.9));
    EXPECT_TRUE(world.inCollision(both));
    const auto inner = world.collidingPairs(both);
    ASSERT_EQ(inner.size(), 1u);
    EXPECT_EQ(inner[0].a, arm);
    EXPECT_EQ(inner[0].b, p);
    EXPECT_EQ(world.distancesBelow(both, 0.0).size(), 1u);
    // Duplicates in the list are harmless.
    EXPECT_TRUE(world.inCollision(std::vector<GroupId>{robot, part, robot}));
}
