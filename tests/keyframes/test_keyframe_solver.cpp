// SPDX-License-Identifier: BSD-3-Clause
// Keyframe optimizer (Eq. 4): pick + place + retract per robot type, re-verified independently.
#include "kf_test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <thread>

using namespace kftest;
using keyframes::Keyframes;
using keyframes::KeyframeSolver;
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

namespace
{
    /** Bit-identical keyframes (no tolerance): the determinism guarantee of KeyframeSolver::solve. */
    void expectIdentical(const Keyframes &a, const Keyframes &b)
    {
        ASSERT_EQ(a.configurations.size(), b.configurations.size());
        for (std::size_t r = 0; r < a.configurations.size(); ++r)
        {
            ASSERT_EQ(a.configurations[r].size(), b.configurations[r].size());
            for (std::size_t j = 0; j < a.configurations[r].size(); ++j)
                EXPECT_TRUE(a.configurations[r][j] == b.configurations[r][j]) << "robot " << r << " switch " << j;
            ASSERT_EQ(a.grasps[r].has_value(), b.grasps[r].has_value());
            if (a.grasps[r])
            {
                EXPECT_EQ(a.grasps[r]->face, b.grasps[r]->face);
                EXPECT_TRUE(a.grasps[r]->X_part_tool.matrix() == b.grasps[r]->X_part_tool.matrix());
            }
        }
        EXPECT_EQ(a.cost, b.cost);
    }

    /** A floor-to-floor brick for the mobile manipulator (the scene of the determinism tests). */
    void brickScene(Scene &s)
    {
        s.addRobot("mm1", robotModel("mobile_manipulator"), "vacuum", pickPlaceRetract());
        s.addPlaced("b0", kBrick, at(1.5, 1.6, 0.075));
        s.world.setAllowedContact(s.partGroup, s.placedGroup);
        s.problem.part.X_world_part_start = at(0.0, 0.0, 0.075);
        s.problem.part.X_world_part_goal = at(1.5, 1.0, 0.075, 0.5);
    }
}  // namespace

TEST(KeyframeSolver, SameSeedSameResult)
{
    // Budgets are counts (restarts, evaluations), not seconds: the same seed must give the same
    // keyframes bit for bit, whatever the machine load and whatever was solved before.
    Scene s;
    brickScene(s);
    const SwitchTimes times{{1, 2, 3}};
    KeyframeSolver solver;
    std::mt19937_64 a(7);
    const auto k1 = solver.solve(s.problem, times, a);
    ASSERT_TRUE(k1.has_value()) << solver.lastStats().failure;
    const keyframes::SolveStats st1 = solver.lastStats();

    // Other problems in between (other seeds, another goal, a failing one), same solver and world.
    std::mt19937_64 other(99);
    keyframes::Subproblem p2 = s.problem;
    p2.part.X_world_part_goal = at(-1.0, 1.5, 0.075, 2.0);
    EXPECT_TRUE(solver.solve(p2, times, other).has_value());
    p2.part.X_world_part_goal = at(1.5, 1.6, 0.075);  // blocked by b0
    EXPECT_FALSE(solver.solve(p2, times, other).has_value());
    std::mt19937_64 b(7);
    const auto k2 = solver.solve(s.problem, times, b);
    ASSERT_TRUE(k2.has_value());
    expectIdentical(*k1, *k2);
    EXPECT_EQ(solver.lastStats().restarts, st1.restarts);
    EXPECT_EQ(solver.lastStats().evaluations, st1.evaluations);

    // A fresh solver on the used world, and a fresh solver on a fresh world.
    KeyframeSolver fresh;
    std::mt19937_64 c(7);
    const auto k3 = fresh.solve(s.problem, times, c);
    ASSERT_TRUE(k3.has_value());
    expectIdentical(*k1, *k3);
    Scene s2;
    brickScene(s2);
    KeyframeSolver fresh2;
    std::mt19937_64 d(7);
    const auto k4 = fresh2.solve(s2.problem, times, d);
    ASSERT_TRUE(k4.has_value());
    expectIdentical(*k1, *k4);
}

namespace
{
    using Job = std::function<void(std::size_t)>;

    /** The solve of brickScene with \a copies copies of its world evaluating keyframes, run by
        \a run (see keyframes::ParallelWorlds); the copies' syncs are counted in \a syncs. */
    std::optional<Keyframes> solveWithCopies(std::size_t copies, std::function<void(const Job &)> run, int &syncs)
    {
        Scene s;
        brickScene(s);
        std::vector<std::unique_ptr<Scene>> worlds;
        for (std::size_t w = 0; w < copies; ++w)
        {
            worlds.push_back(std::make_unique<Scene>());
            brickScene(*worlds.back());
            s.problem.parallel.views.push_back(worlds.back()->problem.world);
        }
        s.problem.parallel.sync = [&syncs] { ++syncs; };
        s.problem.parallel.run = std::move(run);
        KeyframeSolver solver;
        std::mt19937_64 rng(7);
        auto kf = solver.solve(s.problem, SwitchTimes{{1, 2, 3}}, rng);
        if (kf)
            expectVerified(solver, s.problem, *kf);
        return kf;
    }
}  // namespace

TEST(KeyframeSolver, CopiesOfTheWorldGiveTheSameKeyframes)
{
    // Subproblem::parallel: the keyframes' collision rows evaluated in copies of the world, by
    // threads or by one worker alone, give the keyframes of the world alone, bit for bit.
    Scene plain;
    brickScene(plain);
    KeyframeSolver solver;
    std::mt19937_64 rng(7);
    const auto expected = solver.solve(plain.problem, SwitchTimes{{1, 2, 3}}, rng);
    ASSERT_TRUE(expected.has_value()) << solver.lastStats().failure;

    int syncs = 0;
    long helperCalls = 0;
    const auto threads = [&helperCalls](const Job &job) {
        std::vector<std::thread> helpers;
        for (std::size_t w = 1; w <= 2; ++w)
            helpers.emplace_back([&job, w] { job(w); });
        job(0);
        for (std::thread &t : helpers)
            t.join();
        helperCalls += 2;
    };
    const auto withThreads = solveWithCopies(2, threads, syncs);
    ASSERT_TRUE(withThreads.has_value());
    expectIdentical(*expected, *withThreads);
    EXPECT_GT(helperCalls, 0);
    EXPECT_EQ(syncs, 1);  // once per solve

    // Copy 1 takes every keyframe before the caller comes: all rows from the copy.
    const auto copyFirst = solveWithCopies(
        1,
        [](const Job &job) {
            job(1);
            job(0);
        },
        syncs);
    ASSERT_TRUE(copyFirst.has_value());
    expectIdentical(*expected, *copyFirst);

    // No helper comes: the caller evaluates every keyframe.
    const auto callerOnly = solveWithCopies(
        1, [](const Job &job) { job(0); }, syncs);
    ASSERT_TRUE(callerOnly.has_value());
    expectIdentical(*expected, *callerOnly);
}

TEST(KeyframeSolver, ParallelViewMustBeACopy)
{
    Scene s;
    brickScene(s);
    s.problem.parallel.views.push_back(s.problem.world);  // the world itself, not a copy
    s.problem.parallel.run = [](const Job &job) { job(0); };
    KeyframeSolver solver;
    std::mt19937_64 rng(7);
    EXPECT_THROW(solver.solve(s.problem, SwitchTimes{{1, 2, 3}}, rng), std::invalid_argument);
}

TEST(KeyframeSolver, RestartsGoToTheFacesTheToolReaches)
{
    // A brick on the floor: the mobile manipulator's tool reaches its top face, but no horizontal
    // tool comes down to its side faces (they pass only the loose workspace test). Restarts that
    // drew those faces all ended centimetres off; now they draw the closely approached faces
    // except every fourth. Counted over seeds: about 1.5 restarts per solve instead of ~6.
    Scene s;
    brickScene(s);
    const SwitchTimes times{{1, 2, 3}};
    KeyframeSolver solver;
    int restarts = 0;
    const int seeds = 8;
    for (int seed = 1; seed <= seeds; ++seed)
    {
        std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
        const auto kf = solver.solve(s.problem, times, rng);
        ASSERT_TRUE(kf.has_value()) << "seed " << seed << ": " << solver.lastStats().failure;
        ASSERT_TRUE(kf->grasps[0].has_value());
        EXPECT_EQ(kf->grasps[0]->face, 4) << "seed " << seed;
        restarts += solver.lastStats().restarts;
    }
    EXPECT_LE(restarts, 2 * seeds);
}

TEST(KeyframeSolver, FewRestartsWhenNoFaceIsApproachedClosely)
{
    // A brick from the floor to 1.45 m: above the mobile manipulator's tool (its top face is
    // approached only loosely there, its side faces not at the pick). Such solves never verified
    // in 30 restarts (handover_tower's arms at the top levels); now they stop after a few. A place
    // the tool reaches (1.0 m) still solves.
    KeyframeSolver solver;
    for (const double z : {1.0, 1.45})
    {
        Scene s;
        s.addRobot("mm1", robotModel("mobile_manipulator"), "vacuum", pickPlaceRetract());
        s.problem.part.X_world_part_start = at(2.0, -1.5, 0.075);
        s.problem.part.X_world_part_goal = at(2.0, 1.0, z);
        std::mt19937_64 rng(1);
        const auto kf = solver.solve(s.problem, SwitchTimes{{1.0, 2.0, 2.5}}, rng);
        if (z < 1.2)
        {
            ASSERT_TRUE(kf.has_value()) << solver.lastStats().failure;
            expectVerified(solver, s.problem, *kf);
            continue;
        }
        EXPECT_FALSE(kf.has_value());
        EXPECT_LE(solver.lastStats().restarts, 3);
        EXPECT_NE(solver.lastStats().failure.find("approaches no face closely"), std::string::npos)
            << solver.lastStats().failure;
    }
}

TEST(KeyframeSolver, EvaluationBudgetIsACount)
{
    // A total budget smaller than one restart's phases: the solve stops by count (no clock), the
    // same way every time, and reports the budget.
    Scene s;
    brickScene(s);
    keyframes::Options o;
    o.maxTotalEvaluations = 40;
    KeyframeSolver solver(o);
    for (int rep = 0; rep < 2; ++rep)
    {
        std::mt19937_64 rng(3);
        const auto kf = solver.solve(s.problem, SwitchTimes{{1, 2, 3}}, rng);
        EXPECT_LE(solver.lastStats().evaluations, o.maxTotalEvaluations + 1);
        if (!kf)
        {
            EXPECT_NE(solver.lastStats().failure.find("evaluation budget"), std::string::npos)
                << solver.lastStats().failure;
        }
        EXPECT_EQ(solver.lastStats().restarts, 1);
    }
    EXPECT_TRUE(std::isinf(keyframes::Options{}.timeLimit));  // the wall clock is opt-in only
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
    // "Quickly" as a count (a wall-clock bound would be flaky on a loaded machine): rejected by
    // the workspace pre-check, not a single evaluation of Eq. 4.
    EXPECT_FALSE(solver.solve(s.problem, SwitchTimes{{1, 2, 3}}, rng).has_value());
    EXPECT_NE(solver.lastStats().failure.find("cannot reach"), std::string::npos) << solver.lastStats().failure;
    EXPECT_EQ(solver.lastStats().restarts, 0);
    EXPECT_EQ(solver.lastStats().evaluations, 0);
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
