// SPDX-License-Identifier: BSD-3-Clause
// Keyframe optimizer (Eq. 4): pick + place + retract per robot type, re-verified independently.
#include "kf_test_util.h"

#include <gtest/gtest.h>

#include <chrono>

using namespace kftest;
using keyframes::KeyframeSolver;
using keyframes::Keyframes;
using keyframes::SwitchTimes;
using keyframes::TaskKind;

namespace
{
    const Eigen::Vector3d kBrick(0.5, 0.25, 0.15);

    void expectVerified(const KeyframeSolver &solver, const keyframes::Subproblem &p, const Keyframes &kf)
    {
        const auto v = solver.verify(p, kf);
        EXPECT_TRUE(v.ok) << v.message;
        EXPECT_LE(v.maxPositionError, 1e-3);
        EXPECT_LE(v.maxAngleError, 0.5 * M_PI / 180);
    }
}  // namespace

TEST(KeyframeSolver, MobileManipulatorBrickFloorToWallCourse)
{
    Scene s;
    s.addRobot("mm1", robotModel("mobile_manipulator"), "vacuum", pickPlaceRetract());
    s.problem.part.X_world_part_start = at(2.0, -1.5, 0.075);
    // Goal: second course of a wall, on top of two placed bricks (running bond).
    s.addPlaced("b0", kBrick, at(2.25, 1.0, 0.075));
    s.addPlaced("b1", kBrick, at(1.75, 1.0, 0.075));
    s.problem.part.X_world_part_goal = at(2.0, 1.0, 0.225);
    s.world.setAllowedContact(s.partGroup, s.placedGroup);
    KeyframeSolver solver;
    std::mt19937_64 rng(1);
    const auto kf = solver.solve(s.problem, SwitchTimes{{1.0, 2.0, 2.5}}, rng);
    ASSERT_TRUE(kf.has_value()) << solver.lastStats().failure;
    expectVerified(solver, s.problem, *kf);
    ASSERT_TRUE(kf->grasps[0].has_value());
    // Grasp unchanged between pick and place: the same X_part_tool drives both (checked by verify);
    // the tool points down onto the top face for this robot.
    EXPECT_EQ(kf->grasps[0]->face, 4);
}

TEST(KeyframeSolver, SameSeedSameResult)
{
    Scene s;
    s.addRobot("mm1", robotModel("mobile_manipulator"), "vacuum", pickPlaceRetract());
    s.problem.part.X_world_part_start = at(0.0, 0.0, 0.075);
    s.problem.part.X_world_part_goal = at(1.5, 1.0, 0.075, 0.5);
    KeyframeSolver solver;
    std::mt19937_64 a(7), b(7);
    const auto k1 = solver.solve(s.problem, SwitchTimes{{1, 2, 3}}, a);
    const auto k2 = solver.solve(s.problem, SwitchTimes{{1, 2, 3}}, b);
    ASSERT_TRUE(k1 && k2);
    for (std::size_t j = 0; j < 3; ++j)
        EXPECT_TRUE(k1->configurations[0][j].isApprox(k2->configurations[0][j], 1e-12));
}

TEST(KeyframeSolver, OutOfReachIsInfeasibleQuickly)
{
    Scene s;
    auto model = std::make_shared<scene::RobotModel>(*robotModel("mobile_manipulator"));
    model->setPositionLimits("base_x", -2, 2);
    model->setPositionLimits("base_y", -2, 2);
    s.addRobot("mm1", model, "vacuum", pickPlaceRetract());
    s.problem.part.X_world_part_start = at(0.5, 0.0, 0.075);
    s.problem.part.X_world_part_goal = at(6.0, 0.0, 0.075);  // base cannot get there
    KeyframeSolver solver;
    std::mt19937_64 rng(1);
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_FALSE(solver.solve(s.problem, SwitchTimes{{1, 2, 3}}, rng).has_value());
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.01);
    EXPECT_NE(solver.lastStats().failure.find("cannot reach"), std::string::npos) << solver.lastStats().failure;
    EXPECT_EQ(solver.lastStats().restarts, 0);
}

TEST(KeyframeSolver, BlockedGoalIsInfeasible)
{
    Scene s;
    s.addRobot("mm1", robotModel("mobile_manipulator"), "vacuum", pickPlaceRetract());
    s.problem.part.X_world_part_start = at(0.0, 0.0, 0.075);
    s.problem.part.X_world_part_goal = at(1.5, 0.0, 0.075);
    s.addStatic("crate", Eigen::Vector3d(0.4, 0.4, 0.4), at(1.6, 0.0, 0.2));
    KeyframeSolver solver;
    std::mt19937_64 rng(1);
    EXPECT_FALSE(solver.solve(s.problem, SwitchTimes{{1, 2, 3}}, rng).has_value());
    EXPECT_NE(solver.lastStats().failure.find("blocked"), std::string::npos) << solver.lastStats().failure;
    EXPECT_FALSE(solver.placementFeasible(s.problem, 2.0, rng));
}

TEST(KeyframeSolver, PlacementLowerBound)
{
    Scene s;
    s.addRobot("mm1", robotModel("mobile_manipulator"), "vacuum", pickPlaceRetract());
    s.problem.part.X_world_part_start = at(0.0, 0.0, 0.075);
    s.problem.part.X_world_part_goal = at(1.5, 0.0, 0.075);
    KeyframeSolver solver;
    std::mt19937_64 rng(3);
    EXPECT_TRUE(solver.placementFeasible(s.problem, 1.0, rng));
    // Too high for the mobile manipulator (tool height <= 1.2 m).
    s.problem.part.X_world_part_goal = at(1.5, 0.0, 2.5);
    EXPECT_FALSE(solver.placementFeasible(s.problem, 1.0, rng));
}
