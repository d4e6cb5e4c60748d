// SPDX-License-Identifier: BSD-3-Clause
// Keyframes (Eq. 4) for a cassette high up in a barrel vault (the pavilion's geometry): its inner
// face points down over open space, and a vacuum cup from below is the only way to hold it there.
// A face that points down is not excluded as a grasp for that alone; it is excluded when the part
// rests on it (a support right under it).
#include "kf_test_util.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace kftest;
using keyframes::KeyframeSolver;
using keyframes::SwitchTimes;

namespace
{
    constexpr double kRadius = 1.75;     // inner radius of the vault (the pavilion's)
    constexpr double kThickness = 0.06;  // cassette thickness
    constexpr double kLength = 0.45;     // cassette length along the vault axis (x)

    /** A cassette spanning the arc from phi0 to phi1 (rad, from +y towards +z) in the y-z plane:
        box x along the axis, y along the chord, z inwards (towards the axis); the inner face
        (+z, face 4) is the chord, the cassette lies outside it. As tamp::makePavilion builds them. */
    struct Cassette
    {
        Eigen::Vector3d size;
        Eigen::Isometry3d X_world;
    };
    Cassette cassette(double phi0, double phi1)
    {
        const Eigen::Vector3d a(0.0, kRadius * std::cos(phi0), kRadius * std::sin(phi0));
        const Eigen::Vector3d e(0.0, kRadius * std::cos(phi1), kRadius * std::sin(phi1));
        const Eigen::Vector3d along = (e - a).normalized();
        const Eigen::Vector3d outward = along.cross(Eigen::Vector3d::UnitX());
        Cassette c;
        c.size = Eigen::Vector3d(kLength, (e - a).norm(), kThickness);
        c.X_world = Eigen::Isometry3d::Identity();
        c.X_world.linear().col(0) = Eigen::Vector3d::UnitX();
        c.X_world.linear().col(1) = along;
        c.X_world.linear().col(2) = -outward;
        c.X_world.translation() = 0.5 * (a + e) + 0.5 * kThickness * outward;
        return c;
    }

    // The upper cassette: its inner face normal points 62 deg below the horizontal (|n_z| > 0.7,
    // which the old "faces down = rests on something" rule took for a resting face). The lower one
    // is placed already and touches it along their shared chord end (an edge).
    const double kPhi0 = 1.0, kPhi1 = 1.26, kPhiLow = 0.74;

    /** Robot at the vault's axis, the cassette flat in the supply (inner face up) and its goal
        up in the vault, next to a placed lower cassette. Tolerances as the planner's. */
    void vaultScene(Scene &s, KeyframeSolver &solver)
    {
        s.addRobot("mm1", robotModel("mobile_manipulator"), "vacuum", pickPlaceRetract());
        const Cassette upper = cassette(kPhi0, kPhi1), lower = cassette(kPhiLow, kPhi0);
        s.problem.part.size = upper.size;
        s.problem.part.X_world_part_goal = upper.X_world;
        s.problem.part.X_world_part_start = at(0.5, -2.5, 0.5 * kThickness, 0.3);
        s.addPlaced("lower", lower.size, lower.X_world);
        s.world.setAllowedContact(s.partGroup, s.placedGroup);
        keyframes::Options o;
        o.positionTolerance = 5e-4;
        o.angleTolerance = 0.2 * M_PI / 180.0;
        solver.setOptions(o);
    }
}  // namespace

TEST(KeyframeVault, InclinedCassettePlacedFromBelowOnItsInnerFace)
{
    Scene s(cassette(kPhi0, kPhi1).size);
    KeyframeSolver solver;
    vaultScene(s, solver);
    const Eigen::Vector3d n_inner = s.problem.part.X_world_part_goal.linear().col(2);
    ASSERT_LT(n_inner.z(), -0.7);  // the case at hand: the inner face points down at the goal
    std::mt19937_64 rng(1);
    const auto kf = solver.solve(s.problem, SwitchTimes{{1.0, 5.0, 6.0}}, rng);
    ASSERT_TRUE(kf.has_value()) << solver.lastStats().failure;
    const auto v = solver.verify(s.problem, *kf);
    EXPECT_TRUE(v.ok) << v.message;
    EXPECT_LE(v.maxPositionError, 5e-4);
    EXPECT_LE(v.maxAngleError, 0.2 * M_PI / 180.0);
    ASSERT_TRUE(kf->grasps[0].has_value());
    // The inner face: up in the supply (picked from above), facing down into the vault at the
    // goal (held from below, the tool pointing up and out).
    EXPECT_EQ(kf->grasps[0]->face, 4);
    auto toolAxis = [&](const Eigen::VectorXd &q) {
        auto k = s.robots[0]->makeKinematics();
        k.update(q);
        return k.toolPose(s.robots[0]->model().endEffectors().front()).linear().col(2).eval();
    };
    EXPECT_LT(toolAxis(kf->configurations[0][0]).z(), -0.99);  // pick: straight down
    EXPECT_GT(toolAxis(kf->configurations[0][1]).z(), 0.7);    // place: up into the vault
}

namespace
{
    /** A centring block filling the space under the cassette's inner face at its goal: 2 mm
        smaller than the face in its plane, 1 mm below it. */
    void addCentring(Scene &s)
    {
        const Eigen::Isometry3d &X_goal = s.problem.part.X_world_part_goal;
        const double depth = 0.2;
        Eigen::Isometry3d X_block = X_goal;
        X_block.translation() += X_goal.linear().col(2) * (0.5 * kThickness + 0.001 + 0.5 * depth);
        s.addStatic("centring", Eigen::Vector3d(kLength - 0.004, s.problem.part.size.y() - 0.004, depth), X_block);
    }

    const Eigen::Vector3d kTop = Eigen::Vector3d::UnitZ(), kBottom = -Eigen::Vector3d::UnitZ();
}  // namespace

TEST(KeyframeVault, RestsOnFaceNeedsASupportUnderTheFace)
{
    Scene s(cassette(kPhi0, kPhi1).size);
    KeyframeSolver solver;
    vaultScene(s, solver);
    const auto &part = s.problem.part;
    // In the supply, flat on the ground: it rests on its outer face (down), not on the inner one.
    EXPECT_TRUE(keyframes::restsOnFace(s.world, s.part, part.size, part.X_world_part_start, kBottom));
    EXPECT_FALSE(keyframes::restsOnFace(s.world, s.part, part.size, part.X_world_part_start, kTop));
    // At the goal the inner face points down over open space; the placed lower cassette touches
    // only along the shared edge. The outer face points up.
    EXPECT_FALSE(keyframes::restsOnFace(s.world, s.part, part.size, part.X_world_part_goal, kTop));
    EXPECT_FALSE(keyframes::restsOnFace(s.world, s.part, part.size, part.X_world_part_goal, kBottom));
    // The part body is left where it was put.
    EXPECT_TRUE(s.world.bodyPose(s.part).isApprox(part.X_world_part_goal));
    // With a centring block under the inner face, the cassette rests on it.
    addCentring(s);
    EXPECT_TRUE(keyframes::restsOnFace(s.world, s.part, part.size, part.X_world_part_goal, kTop));
}

TEST(KeyframeVault, RestsOnFaceOfAStackedBrick)
{
    // A brick on two bricks (running bond), parts shrunk by a 3 mm contact skin as tamp does:
    // the bottom face rests on them; the side faces and the top do not.
    const Eigen::Vector3d brick(0.5, 0.25, 0.15), shrunk = brick - Eigen::Vector3d::Constant(0.006);
    Scene s(shrunk);
    s.addPlaced("b0", shrunk, at(0.25, 0.0, 0.075));
    s.addPlaced("b1", shrunk, at(-0.25, 0.0, 0.075));
    s.addPlaced("beside", shrunk, at(0.5, 0.0, 0.225));
    const Eigen::Isometry3d X = at(0.0, 0.0, 0.225);
    EXPECT_TRUE(keyframes::restsOnFace(s.world, s.part, brick, X, kBottom));
    EXPECT_FALSE(keyframes::restsOnFace(s.world, s.part, brick, X, kTop));
    EXPECT_FALSE(keyframes::restsOnFace(s.world, s.part, brick, X, Eigen::Vector3d::UnitX()));
    // Disabled bodies are no supports.
    s.world.setGroupEnabled(s.placedGroup, false);
    EXPECT_FALSE(keyframes::restsOnFace(s.world, s.part, brick, X, kBottom));
}

TEST(KeyframeVault, FaceOnASupportIsNoGrasp)
{
    // The cassette of the first test on a centring block: its only graspable face at the goal is
    // gone, so the solve must not hold it by that face (it finds no keyframes, or another face).
    Scene s(cassette(kPhi0, kPhi1).size);
    KeyframeSolver solver;
    vaultScene(s, solver);
    addCentring(s);
    std::mt19937_64 rng(1);
    const auto kf = solver.solve(s.problem, SwitchTimes{{1.0, 5.0, 6.0}}, rng);
    if (kf)
    {
        ASSERT_TRUE(kf->grasps[0].has_value());
        EXPECT_NE(kf->grasps[0]->face, 4);
        EXPECT_TRUE(solver.verify(s.problem, *kf).ok);
    }
}
