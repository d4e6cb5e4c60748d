// SPDX-License-Identifier: BSD-3-Clause
// The assembly benchmark's makespan lower bound (benchmarks/MakespanBound.h): exact values on
// hand-checkable problems (the support chains included), never above the makespan of real
// validated plans (stamp and the fixed-time baseline, with and without a handover, and a recorded
// tower m = 10 plan where the chains count), and tighter than the previous bound on the
// benchmark's scenes. Nothing here is timed.
#include "MakespanBound.h"

#include <stamp/tamp/PlanIO.h>
#include <stamp/tamp/Planner.h>
#include <stamp/tamp/PlanValidator.h>
#include <stamp/tamp/SceneCheck.h>

#include <stamp/scene/Kinematics.h>
#include "TampTestFixtures.h"

#include <gtest/gtest.h>

#include <ompl/util/Console.h>

#include <cmath>
#include <string>
#include <vector>

using namespace stamp;
using namespace stamp::tamp;
using stamp::benchmarks::BoundOptions;
using stamp::benchmarks::MakespanBound;
using stamp::benchmarks::makespanLowerBound;
using stamp::tests::at;
using stamp::tests::firstParts;
using stamp::tests::mobileManipulator;

namespace
{
    /** A 0.2 m cube from the floor at \a start to \a goal, its centre \a goalZ high there; \a id
        is its index in the building. */
    Part cube(const std::string &name, const Eigen::Vector2d &start, const Eigen::Vector2d &goal, std::size_t id = 0,
              double goalZ = 0.1)
    {
        Part part;
        part.name = name;
        part.id = id;
        part.shape = scene::Shape::box(Eigen::Vector3d(0.2, 0.2, 0.2));
        part.X_world_start = at(start.x(), start.y(), 0.1);
        part.X_world_goal = at(goal.x(), goal.y(), goalZ);
        return part;
    }

    /** No tolerances at all: the bound's hand values are then exact. */
    BoundOptions exactOptions()
    {
        BoundOptions o;
        o.validation.positionTolerance = 0.0;
        o.validation.angleTolerance = 0.0;
        o.validation.velocityTolerance = 0.0;
        o.validation.velocitySlack = 0.0;
        o.validation.configurationTolerance = 0.0;
        o.validation.jointLimitTolerance = 0.0;
        o.validation.graspTolerance = 0.0;
        return o;
    }

    /** The mobile manipulator's tool, at floor heights [0, 0.2]: its shoulder is 0.7 m above the
        base anchor and 1.2 m of arm follow it, so the tool is at most sqrt(1.2^2 - 0.5^2) from
        the anchor's vertical line. */
    const double kFloorReach = std::sqrt(1.2 * 1.2 - 0.5 * 0.5);

    /** The time every part is at rest at its goal: the start of its last phase. */
    double lastPlace(const Plan &plan)
    {
        double t = 0.0;
        for (const std::vector<scene::PartPhase> &phases : plan.partPhases)
            t = std::max(t, phases.back().start);
        return t;
    }

    /** Plans \a problem, requires a validated plan and checks the bound against its makespan. */
    void expectBelowMakespan(const Problem &problem, const PlannerOptions &options, const char *what,
                             std::size_t expectedExtraPhases = 0)
    {
        const PlanResult result = plan(problem, options);
        ASSERT_TRUE(result.solved()) << what << ": " << toString(result.status) << ": " << result.message;
        ASSERT_TRUE(result.validation.ok) << what << ": " << result.validation.summary();
        const std::size_t extra = stamp::benchmarks::extraPhases(result.plan);
        EXPECT_EQ(extra, expectedExtraPhases) << what;
        const MakespanBound bound = makespanLowerBound(problem);
        const double value = bound.value(extra);
        const double makespan = result.plan.metrics.makespan;
        std::printf(
            "%s: makespan %.2f s (last place %.2f s), bound %.2f s (one part %.2f, work share %.2f, support "
            "chains %.2f), ratio %.2f; previous bound %.2f s\n",
            what, makespan, lastPlace(result.plan), value, bound.single, bound.workShare, bound.chain, makespan / value,
            stamp::benchmarks::speedOnlyBound(problem, extra > 0));
        EXPECT_GT(value, 0.0) << what;
        EXPECT_GE(value, bound.orderFree(extra)) << what;
        EXPECT_LE(value, lastPlace(result.plan)) << what;
        if (extra == 0)
        {
            // Every part's own chain bound holds for its own rest at the goal.
            for (std::size_t j = 0; j < bound.parts.size(); ++j)
                EXPECT_LE(bound.parts[j].chain, result.plan.partPhases[j].back().start + 1e-9) << what << " part " << j;
        }
        EXPECT_LE(value, makespan) << what;
        EXPECT_GE(value, stamp::benchmarks::speedOnlyBound(problem, extra > 0)) << what;
    }
}  // namespace

// ---- hand-checkable values ---------------------------------------------------------------------

TEST(MakespanBound, ToolSpeedOfTheMobileManipulator)
{
    // Per joint: velocity limit x distance of the point from the joint axis. Wrist: the tool
    // origin lies on its axis (0); elbow: forearm + tool, 0.22 + 0.08; shoulder and base yaw:
    // the whole arm, 0.9 + 0.3 (the yaw axis is vertical through the 0.7 m shoulder offset); base
    // x and y: orthogonal, 1 m/s each, sqrt(2) together. A point 0.1 m from the tool adds 0.1 to
    // every revolute radius.
    const RobotSetup mm = mobileManipulator("mm", 0.0, 0.0);
    EXPECT_NEAR(stamp::benchmarks::toolSpeedBound(*mm.model, "vacuum", 0.0), 1.5 * (0.3 + 1.2 + 1.2) + std::sqrt(2.0),
                1e-9);
    EXPECT_NEAR(stamp::benchmarks::toolSpeedBound(*mm.model, "vacuum", 0.1),
                1.5 * (0.1 + 0.4 + 1.3 + 1.3) + std::sqrt(2.0), 1e-9);
}

TEST(MakespanBound, BaseTravelTimeIsPerAxis)
{
    using stamp::benchmarks::baseTravelTime;
    const Eigen::Vector2d v(1.0, 1.0), zero(0.0, 0.0);
    // Along an axis: the distance less the disc, at that axis' speed.
    EXPECT_NEAR(baseTravelTime(Eigen::Vector2d(3.0, 0.0), zero, 1.0, v), 2.0, 1e-9);
    EXPECT_NEAR(baseTravelTime(Eigen::Vector2d(0.0, -3.0), zero, 1.0, Eigen::Vector2d(1.0, 0.5)), 4.0, 1e-9);
    // A rectangle of targets: its near edge.
    EXPECT_NEAR(baseTravelTime(Eigen::Vector2d(3.0, 0.0), Eigen::Vector2d(0.5, 0.2), 1.0, v), 1.5, 1e-9);
    // Diagonally both axes work: (|d| - r) / sqrt(2), faster than one axis alone.
    const double s = 3.0 / std::sqrt(2.0);
    EXPECT_NEAR(baseTravelTime(Eigen::Vector2d(s, s), zero, 1.0, v), 2.0 / std::sqrt(2.0), 1e-9);
    // Already within reach.
    EXPECT_EQ(baseTravelTime(Eigen::Vector2d(0.5, 0.5), zero, 1.0, v), 0.0);
}

TEST(MakespanBound, OneRobotOnePartExact)
{
    // A 0.2 m cube from x = 5 to x = -5 on the floor, the robot's base at the origin. To pick,
    // the base must come within kFloorReach of the cube's near face (x = 4.9): 4.9 - reach at
    // 1 m/s. To place, the base moves with the cube, less the reach at both ends: 10 - 2 reach.
    // Both are far slower than the tool-speed bound (5.46 m/s).
    Problem problem;
    problem.name = "one";
    problem.contactSkin = 0.0;
    problem.building.parts = {cube("c", {5.0, 0.0}, {-5.0, 0.0})};
    problem.robots = {mobileManipulator("mm", 0.0, 0.0)};
    const MakespanBound exact = makespanLowerBound(problem, exactOptions());
    const double approach = 4.9 - kFloorReach, carry = 10.0 - 2.0 * kFloorReach;
    EXPECT_NEAR(exact.parts[0].approach, approach, 1e-9);
    EXPECT_NEAR(exact.parts[0].carry, carry, 1e-9);
    EXPECT_NEAR(exact.single, approach + carry, 1e-9);
    EXPECT_NEAR(exact.workShare, approach + carry, 1e-9);  // m = 1: the only trip is from the start
    EXPECT_NEAR(exact.value(0), approach + carry, 1e-9);
    // A part already at its goal never has to be picked: it adds nothing.
    Problem settled = problem;
    settled.building.parts.push_back(cube("d", {20.0, 0.0}, {20.0, 0.0}, 1));
    const MakespanBound withSettled = makespanLowerBound(settled, exactOptions());
    EXPECT_FALSE(withSettled.parts[1].mustCarry);
    EXPECT_NEAR(withSettled.value(0), approach + carry, 1e-9);
    // With the validator's tolerances the bound gives a few millimetres away.
    problem.contactSkin = 0.003;
    const MakespanBound loose = makespanLowerBound(problem);
    EXPECT_LT(loose.value(0), approach + carry);
    EXPECT_GT(loose.value(0), approach + carry - 0.05);
    // The same trip along the diagonal uses both base axes at once: sqrt(2) faster. The cube's
    // corner nearest the robot is 0.1 sqrt(2) closer than its centre.
    Problem diagonal = problem;
    diagonal.contactSkin = 0.0;
    const double c = 5.0 / std::sqrt(2.0);
    diagonal.building.parts = {cube("c", {c, c}, {-c, -c})};
    const MakespanBound d = makespanLowerBound(diagonal, exactOptions());
    EXPECT_NEAR(d.parts[0].carry, (10.0 - 2.0 * kFloorReach) / std::sqrt(2.0), 1e-9);
    EXPECT_NEAR(d.parts[0].approach, (5.0 - 0.1 * std::sqrt(2.0) - kFloorReach) / std::sqrt(2.0), 1e-9);
}

TEST(MakespanBound, EmptyTripsAreAnAssignment)
{
    // Two cubes on the x axis: A from 5 to -5, B from 6 to -6; robots start at the origin. One
    // robot does one trip from its start and one from a goal: A first (4.9 - r), then from A's
    // goal to B's start (11 - 0.2 - 2 r), cheaper than B first (5.9 - r + 10.8 - 2 r). The
    // per-part minimum would let both trips start at the robot's start.
    Problem problem;
    problem.name = "two";
    problem.contactSkin = 0.0;
    problem.building.parts = {cube("a", {5.0, 0.0}, {-5.0, 0.0}), cube("b", {6.0, 0.0}, {-6.0, 0.0}, 1)};
    problem.robots = {mobileManipulator("mm1", 0.0, 0.0)};
    const double r = kFloorReach;
    const double carries = (10.0 - 2.0 * r) + (12.0 - 2.0 * r);
    const MakespanBound one = makespanLowerBound(problem, exactOptions());
    EXPECT_NEAR(one.emptyTrips, (4.9 - r) + (10.8 - 2.0 * r), 1e-9);
    EXPECT_NEAR(one.workShare, carries + (4.9 - r) + (10.8 - 2.0 * r), 1e-9);
    EXPECT_NEAR(one.single, (5.9 - r) + (12.0 - 2.0 * r), 1e-9);  // B: the farther part
    EXPECT_NEAR(one.value(0), one.workShare, 1e-12);
    // Two robots: both trips from the starts, the work halves, and B's own time dominates.
    problem.robots.push_back(mobileManipulator("mm2", 0.0, 0.0));
    const MakespanBound two = makespanLowerBound(problem, exactOptions());
    EXPECT_EQ(two.carriers, 2u);
    EXPECT_NEAR(two.emptyTrips, (4.9 - r) + (5.9 - r), 1e-9);
    EXPECT_NEAR(two.workShare, (carries + two.emptyTrips) / 2.0, 1e-9);
    EXPECT_NEAR(two.value(0), (5.9 - r) + (12.0 - 2.0 * r), 1e-9);
    // With handovers only the terms for any number of carriers are left, which are lower.
    EXPECT_LE(two.value(1), two.value(0));
    EXPECT_GT(two.value(1), 0.0);
}

// ---- the support chains (c) ---------------------------------------------------------------------

namespace
{
    /** Three cubes stacked at x = -5 (goal centres 0.1, 0.3, 0.5 m high), lying on the floor at
        x = -9 (the bottom one, beyond the goal), 7 and 9; \a robots mobile manipulators at the
        origin. */
    Problem stackOfThree(std::size_t robots)
    {
        Problem problem;
        problem.name = "stack3";
        problem.contactSkin = 0.0;
        problem.building.parts = {cube("bottom", {-9.0, 0.0}, {-5.0, 0.0}, 0, 0.1),
                                  cube("middle", {7.0, 0.0}, {-5.0, 0.0}, 1, 0.3),
                                  cube("top", {9.0, 0.0}, {-5.0, 0.0}, 2, 0.5)};
        for (std::size_t r = 0; r < robots; ++r)
            problem.robots.push_back(mobileManipulator("mm" + std::to_string(r + 1), 0.0, 0.0));
        return problem;
    }

    /** The base reach at the goal heights of stackOfThree: the cube spans [z - 0.1, z + 0.1], the
        shoulder is 0.7 m up and 1.2 m of arm follow. */
    double reachAt(double z)
    {
        const double gap = std::max(0.0, 0.7 - (z + 0.1));
        return std::sqrt(1.2 * 1.2 - gap * gap);
    }
}  // namespace

TEST(MakespanBound, SupportsComeFromTheAssemblyGraph)
{
    const MakespanBound stack = makespanLowerBound(stackOfThree(1), exactOptions());
    ASSERT_EQ(stack.supports.size(), 3u);
    EXPECT_TRUE(stack.supports[0].empty());  // on the ground
    EXPECT_EQ(stack.supports[1], std::vector<std::size_t>{0});
    EXPECT_EQ(stack.supports[2], std::vector<std::size_t>{1});
    // Running bond: a brick of the second course rests on either of the two below it; a brick of
    // the first course on the ground. brick_1_0 spans x in [-1.375, -0.875], over brick_0_0 and 0_1.
    Problem wall;
    wall.name = "wall";
    wall.building = makeWall();
    wall.robots = {mobileManipulator("mm1", 0.0, -2.0)};
    const MakespanBound b = makespanLowerBound(wall);
    const int b00 = wall.findPart("brick_0_0"), b01 = wall.findPart("brick_0_1"), b10 = wall.findPart("brick_1_0");
    EXPECT_TRUE(b.supports[static_cast<std::size_t>(b00)].empty());
    EXPECT_EQ(b.supports[static_cast<std::size_t>(b10)],
              (std::vector<std::size_t>{static_cast<std::size_t>(b00), static_cast<std::size_t>(b01)}));
    EXPECT_EQ(b.chainWindow, 2u);
}

TEST(MakespanBound, OneRobotPlacesAStackInItsOrder)
{
    // One robot must place bottom, middle, top in this order: its start, the bottom cube's supply
    // on the far side of the goal (-9 -> -5), across to the middle one and the top one. Each base
    // leg is the distance less the reach at both ends (per axis, here along x): approach
    // |x| - 0.1 - rf, carry |dx| - rf - r(goal height), empty from a goal box to a start box
    // (dx - 0.2 - r(goal) - rf).
    const double rf = kFloorReach, r1 = reachAt(0.3), r2 = reachAt(0.5);
    const double approach0 = 8.9 - rf, carry0 = 4.0 - 2.0 * rf, carry1 = 12.0 - rf - r1, carry2 = 14.0 - rf - r2;
    const double empty01 = 11.8 - 2.0 * rf, empty12 = 13.8 - r1 - rf;
    const MakespanBound b = makespanLowerBound(stackOfThree(1), exactOptions());
    EXPECT_NEAR(b.parts[0].chain, approach0 + carry0, 1e-9);
    EXPECT_NEAR(b.parts[1].chain, approach0 + carry0 + empty01 + carry1, 1e-9);
    const double ordered = approach0 + carry0 + empty01 + carry1 + empty12 + carry2;
    EXPECT_NEAR(b.chain, ordered, 1e-9);
    EXPECT_NEAR(b.value(0), ordered, 1e-9);
    // Without the order the robot could take the top cube first and sweep back (9 -> -5, then
    // -9 -> -5, 7 -> -5): the assignment of empty trips is about 10 s cheaper, and the order-free
    // bound stays what it was.
    EXPECT_LT(b.workShare, ordered - 5.0);
    EXPECT_NEAR(b.orderFree(0), std::max(b.single, b.workShare), 1e-12);
    // With a handover the carrier of a part is not one robot: (c) does not apply.
    EXPECT_NEAR(b.value(1), b.orderFree(1), 1e-12);
}

TEST(MakespanBound, TwoRobotsShareAStackOnlyThroughThePigeonhole)
{
    // Two robots: bottom and middle may be carried by different robots and come to rest at the
    // same instant (the validator allows it), so the middle cube adds nothing over the bottom
    // one's own trip. Of the three cubes two share a robot: the least of the three pairs' cycles.
    const double rf = kFloorReach, r1 = reachAt(0.3), r2 = reachAt(0.5);
    const double c0 = (8.9 - rf) + (4.0 - 2.0 * rf), c1 = (6.9 - rf) + (12.0 - rf - r1);
    const double c2 = (8.9 - rf) + (14.0 - rf - r2);
    const double carry1 = 12.0 - rf - r1, carry2 = 14.0 - rf - r2;
    const double empty01 = 11.8 - 2.0 * rf, empty02 = 13.8 - 2.0 * rf, empty12 = 13.8 - r1 - rf;
    const MakespanBound b = makespanLowerBound(stackOfThree(2), exactOptions());
    const double l1 = std::max(c0, c1);
    EXPECT_NEAR(b.parts[1].chain, l1, 1e-9);
    const double pairs = std::min({std::max(c2, std::max(l1, c1) + empty12 + carry2),
                                   std::max(c2, c0 + empty02 + carry2), std::max(l1, c0 + empty01 + carry1)});
    EXPECT_NEAR(b.parts[2].chain, std::max({c2, l1, pairs}), 1e-9);
    EXPECT_GT(b.chain, b.single + 1.0);
    // Three robots: no pair has to share a robot, the chain is the slowest part's own trip.
    const MakespanBound three = makespanLowerBound(stackOfThree(3), exactOptions());
    EXPECT_NEAR(three.chain, three.single, 1e-12);
    // A budget of one step falls back to the one-step chain: still a bound, lower.
    BoundOptions capped = exactOptions();
    capped.chainPathBudget = 1;
    const MakespanBound c = makespanLowerBound(stackOfThree(2), capped);
    EXPECT_TRUE(c.chainCapped);
    EXPECT_FALSE(b.chainCapped);
    EXPECT_NEAR(c.chain, std::max({c0, c1, c2}), 1e-9);
}

namespace
{
    /** Mobile manipulator configuration with the tool pointing straight down at height \a h,
        its base moved by (x, y) in its own frame (the arm: tests/tamp/test_plan_validator.cpp). */
    Eigen::VectorXd toolDownAt(double h, double x = 0.0, double y = 0.0)
    {
        const double shoulder = std::acos((h - 0.4) / 0.9);
        Eigen::VectorXd q(6);
        q << x, y, 0.0, shoulder, M_PI - shoulder, 0.0;
        return q;
    }

    Eigen::Isometry3d toolAt(const RobotSetup &robot, const Eigen::VectorXd &q)
    {
        scene::Kinematics kinematics(robot.model, robot.X_world_base);
        kinematics.update(q);
        return kinematics.toolPose(robot.model->endEffector(robot.endEffectorName()));
    }

    scene::PartPhase phase(double t, const Eigen::Isometry3d &X_world_part)
    {
        scene::PartPhase p;
        p.start = t;
        p.mode = scene::PartPhase::Mode::Resting;
        p.X_world_part = X_world_part;
        return p;
    }

    scene::PartPhase carriedBy(double t, std::size_t robot, const Eigen::Isometry3d &X_ee_part)
    {
        scene::PartPhase p;
        p.start = t;
        p.mode = scene::PartPhase::Mode::Carried;
        p.robot = robot;
        p.X_ee_part = X_ee_part;
        return p;
    }
}  // namespace

TEST(MakespanBound, ASupportAndItsLoadMayComeToRestTogether)
{
    // Why (c) charges nothing between two carriers: a hand-built plan the validator accepts in
    // which a brick and the cube it supports reach their goals at the same instant. mm1 (facing
    // +x) grasps the brick's top at its left end, mm2 (facing -x) the cube's top; both pick at
    // t = 2 s, lift (the brick 2 cm, the cube 5 cm above their goals), drive 0.7 m sideways to
    // their goals (3-5 s), wait, and come down together (8-9 s): at t = 9 s both are released.
    Problem problem;
    problem.name = "together";
    problem.robots.push_back(makeRobot("mm1", "mobile_manipulator", at(-1.0, 0.0, 0.0)));
    problem.robots.push_back(makeRobot("mm2", "mobile_manipulator", at(0.0, 0.0, 0.0, M_PI)));
    const Eigen::VectorXd up1 = toolDownAt(0.726, 0.0, -0.7), up2 = toolDownAt(0.726, 0.0, -0.7);
    // The brick (0.5 x 0.25 x 0.15) on the floor; mm1's tool on its top, 0.15 m left of centre.
    const Eigen::Isometry3d T1 = toolAt(problem.robots[0], toolDownAt(0.15));
    Eigen::Isometry3d brickGoal = Eigen::Isometry3d::Identity();
    brickGoal.translation() = T1.translation() + Eigen::Vector3d(0.15, 0.0, -0.075);
    const Eigen::Isometry3d X_ee_brick = T1.inverse() * brickGoal;
    const Eigen::Isometry3d brickStart = toolAt(problem.robots[0], toolDownAt(0.15, 0.0, -0.7)) * X_ee_brick;
    // The cube (0.2) on the brick's right end; mm2's base placed so that its tool is on its top.
    Eigen::Isometry3d cubeGoal = brickGoal;
    cubeGoal.translation() += Eigen::Vector3d(0.15, 0.0, 0.175);
    const Eigen::Vector3d cubeTop = cubeGoal.translation() + Eigen::Vector3d(0.0, 0.0, 0.1);
    problem.robots[1].X_world_base.translation() += cubeTop - toolAt(problem.robots[1], toolDownAt(0.35)).translation();
    const Eigen::Isometry3d T2 = toolAt(problem.robots[1], toolDownAt(0.35));
    const Eigen::Isometry3d X_ee_cube = T2.inverse() * cubeGoal;
    // mm2 faces -x: its base_y = -0.7 is world y = +0.7.
    const Eigen::Isometry3d cubeStart = toolAt(problem.robots[1], toolDownAt(0.2, 0.0, -0.7)) * X_ee_cube;
    problem.robots[0].q_initial = up1;
    problem.robots[1].q_initial = up2;
    problem.building.name = "together";
    problem.building.parts = {
        stamp::tests::boxPart("brick", 0, Eigen::Vector3d(0.5, 0.25, 0.15), brickGoal, brickStart),
        stamp::tests::boxPart("cube", 1, Eigen::Vector3d(0.2, 0.2, 0.2), cubeGoal, cubeStart)};

    Plan plan;
    plan.robotTrajectories.resize(2);
    plan.robotTrajectories[0].times = {0.0, 2.0, 3.0, 5.0, 8.0, 9.0, 10.0};
    plan.robotTrajectories[0].positions = {up1,
                                           toolDownAt(0.15, 0.0, -0.7),
                                           toolDownAt(0.17, 0.0, -0.7),
                                           toolDownAt(0.17),
                                           toolDownAt(0.17),
                                           toolDownAt(0.15),
                                           toolDownAt(0.726)};
    plan.robotTrajectories[1].times = plan.robotTrajectories[0].times;
    plan.robotTrajectories[1].positions = {up2,
                                           toolDownAt(0.2, 0.0, -0.7),
                                           toolDownAt(0.4, 0.0, -0.7),
                                           toolDownAt(0.4),
                                           toolDownAt(0.4),
                                           toolDownAt(0.35),
                                           toolDownAt(0.726)};
    plan.partPhases = {{phase(0.0, brickStart), carriedBy(2.0, 0, X_ee_brick), phase(9.0, brickGoal)},
                       {phase(0.0, cubeStart), carriedBy(2.0, 1, X_ee_cube), phase(9.0, cubeGoal)}};
    plan.placementOrder = {0, 1};
    plan.tasks = {TaskRecord{0, 0, scene::TaskKind::Pick, 0.0, 2.0}, TaskRecord{0, 0, scene::TaskKind::Place, 2.0, 9.0},
                  TaskRecord{1, 1, scene::TaskKind::Pick, 0.0, 2.0},
                  TaskRecord{1, 1, scene::TaskKind::Place, 2.0, 9.0}};
    const ValidationReport report = validatePlan(problem, plan);
    ASSERT_TRUE(report.ok) << report.summary();
    EXPECT_GT(report.timesChecked, 1000u);  // every 10 ms over 10 s, collisions included
    // The order itself is checked: the cube released a moment before the brick is unsupported.
    Plan early = plan;
    early.partPhases[1][2].start = 8.99;
    early.robotTrajectories[1].times = {0.0, 2.0, 3.0, 5.0, 7.99, 8.99, 10.0};
    const ValidationReport unsupported = validatePlan(problem, early);
    ASSERT_FALSE(unsupported.ok);
    EXPECT_EQ(unsupported.violations.front().kind, Violation::Kind::Unsupported) << unsupported.summary();

    // The bound: the cube is supported by the brick only; two carriers, a path of two parts, so
    // the cube's chain bound is the larger of the two parts' own trips, no cycle in between.
    const MakespanBound bound = makespanLowerBound(problem);
    ASSERT_EQ(bound.supports[1], std::vector<std::size_t>{0});
    EXPECT_NEAR(bound.parts[1].chain, std::max(bound.parts[0].firstPlace, bound.parts[1].firstPlace), 1e-12);
    EXPECT_LE(bound.value(0), 9.0);
    // With one carrier for both the cube could only follow a full cycle after the brick.
    Problem alone = problem;
    alone.robots.pop_back();
    const MakespanBound one = makespanLowerBound(alone);
    EXPECT_GT(one.parts[1].chain, one.parts[0].firstPlace + one.parts[1].carry);
}

// ---- never above the makespan of a validated plan -----------------------------------------------

namespace
{
    /** The first three tower slabs with the given robots, planned by stamp and by fixed-time
        sampling (seed 7): the bound stays below both plans' makespans. */
    void expectBelowThreePartTower(const std::vector<RobotSetup> &robots, const std::string &what)
    {
        Problem problem;
        problem.name = "tower3";
        problem.building = firstParts(makeTower(), 3, 2.0);
        problem.robots = robots;
        PlannerOptions options;
        options.seed = 7;
        options.budgets.timeLimit = 120.0;
        expectBelowMakespan(problem, options, (what + " stamp").c_str());
        options.timing = SwitchTiming::FixedPeriod;
        options.fixedPeriod = 2.0;
        expectBelowMakespan(problem, options, (what + " fixed-time").c_str());
    }
}  // namespace

TEST(MakespanBound, BelowThreePartTowerWithOneRobot)
{
    expectBelowThreePartTower({mobileManipulator("mm1", -1.2, 0.0)}, "tower3 x1");
}

TEST(MakespanBound, BelowThreePartTowerWithTwoRobots)
{
    expectBelowThreePartTower({mobileManipulator("mm1", -1.2, 0.0), mobileManipulator("mm2", 1.2, 0.0, M_PI)},
                              "tower3 x2");
}

namespace
{
    Problem smallWall()
    {
        Problem problem;
        problem.name = "wall6";
        problem.building = firstParts(makeWall(), 6, 2.2);
        problem.robots.push_back(mobileManipulator("mm1", -1.2, -1.0));
        problem.robots.push_back(mobileManipulator("mm2", 1.2, -1.0));
        return problem;
    }
}  // namespace

TEST(MakespanBound, BelowSixBrickWallStamp)
{
    PlannerOptions options;
    options.seed = 3;
    options.budgets.timeLimit = 120.0;
    expectBelowMakespan(smallWall(), options, "wall6 x2 stamp");
}

TEST(MakespanBound, BelowSixBrickWallFixedTime)
{
    PlannerOptions options;
    options.seed = 5;
    options.budgets.timeLimit = 120.0;
    options.timing = SwitchTiming::FixedPeriod;
    options.fixedPeriod = 2.0;
    expectBelowMakespan(smallWall(), options, "wall6 x2 fixed-time");
}

TEST(MakespanBound, BelowHandoverPlan)
{
    // tests/tamp/test_planner.cpp's handover: a post from the floor onto a 2 m stand, arm to crane.
    Problem problem;
    problem.name = "handover";
    Part post;
    post.name = "post";
    post.shape = scene::Shape::box(Eigen::Vector3d(0.2, 0.2, 0.6));
    post.X_world_start = at(1.5, 0.0, 0.3);
    post.X_world_goal = at(0.0, 2.5, 2.3, 0.4);
    problem.building.name = "handover";
    problem.building.parts = {post};
    StaticBody stand;
    stand.name = "stand";
    scene::PlacedShape shape;
    shape.shape = scene::Shape::box(Eigen::Vector3d(0.6, 0.6, 2.0));
    stand.shapes = {shape};
    stand.X_world_body = at(0.0, 2.5, 1.0);
    problem.statics.push_back(stand);
    problem.robots.push_back(mobileManipulator("mm1", 2.5, -1.0, 3.1416));
    problem.robots.push_back(makeRobot("crane", "tower_crane", at(-1.5, 0.5, 0.0)));
    PlannerOptions options;
    options.seed = 4;
    options.budgets.timeLimit = 120.0;
    expectBelowMakespan(problem, options, "handover", 1);
}

TEST(MakespanBound, BelowARecordedTowerPlanWhereTheChainsCount)
{
    // tower m = 10 seed 3 as recorded at 6385755 (/work/refplans; the URDF path made relative so
    // that the reader takes resources/robots): 15 slabs, each on the one below, 10 carriers, so
    // of any 11 consecutive slabs two have one carrier and the chain outgrows the work share.
    const std::string file = std::string(STAMP_RESOURCE_DIR) + "/../tests/benchmarks/fixtures/tower_m10_s3_plan.json";
    const PlanFile recorded = readPlanJson(file);
    ASSERT_EQ(recorded.problem.robots.size(), 10u);
    const Plan &plan = recorded.plan;
    ASSERT_EQ(stamp::benchmarks::extraPhases(plan), 0u);
    const MakespanBound bound = makespanLowerBound(recorded.problem);
    std::printf(
        "tower m=10 seed 3 (recorded): makespan %.2f s, bound %.3f s (order-free %.3f, chains %.3f), "
        "ratio %.2f (order-free %.2f)\n",
        plan.metrics.makespan, bound.value(0), bound.orderFree(0), bound.chain, plan.metrics.makespan / bound.value(0),
        plan.metrics.makespan / bound.orderFree(0));
    EXPECT_EQ(bound.chainWindow, 11u);
    EXPECT_GT(bound.chain, 1.1 * bound.orderFree(0));
    EXPECT_LE(bound.value(0), lastPlace(plan));
    EXPECT_LE(bound.value(0), plan.metrics.makespan);
    for (std::size_t j = 0; j < bound.parts.size(); ++j)
        EXPECT_LE(bound.parts[j].chain, plan.partPhases[j].back().start) << "part " << j;
}

// ---- tighter than the previous bound on the benchmark's scenes -----------------------------------

TEST(MakespanBound, TighterThanTheSpeedBoundOnTowerAndWall)
{
    for (const char *scenario : {"tower", "wall"})
        for (const int m : {1, 2, 4, 10})
        {
            SceneOverrides overrides;
            overrides.robots = m;
            const Problem problem = loadSceneFile(resolveScenePath(scenario), overrides);
            const MakespanBound bound = makespanLowerBound(problem);
            const double before = stamp::benchmarks::speedOnlyBound(problem, false);
            const double beforeShared = stamp::benchmarks::speedOnlyBound(problem, true);
            std::printf(
                "%s m=%d: bound %.2f s (one part %.2f, work share %.2f; with handovers %.2f)"
                ", previous %.2f s (with handovers %.2f)\n",
                scenario, m, bound.value(0), bound.single, bound.workShare, bound.value(1), before, beforeShared);
            EXPECT_GT(bound.value(0), 1.2 * before) << scenario << " m=" << m;
            EXPECT_GE(bound.value(1), beforeShared) << scenario << " m=" << m;
        }
}

TEST(MakespanBound, SupportChainsOfTheScenesAreWalkedInFull)
{
    // The support-path walk of (c) stays far inside its budget on every built-in scene, so no
    // part falls back to the weaker one-step chain there.
    for (const char *scenario : {"tower", "wall", "well", "pavilion"})
        for (const int m : {1, 5, 10})
        {
            SceneOverrides overrides;
            overrides.robots = m;
            const Problem problem = loadSceneFile(resolveScenePath(scenario), overrides);
            const MakespanBound bound = makespanLowerBound(problem);
            std::printf("%s m=%d: support chains %.2f s, order-free %.2f s, %zu walk steps\n", scenario, m, bound.chain,
                        bound.orderFree(0), bound.chainSteps);
            EXPECT_FALSE(bound.chainCapped) << scenario << " m=" << m;
            EXPECT_LT(bound.chainSteps, BoundOptions{}.chainPathBudget / 10) << scenario << " m=" << m;
            EXPECT_GE(bound.value(0), bound.orderFree(0)) << scenario << " m=" << m;
        }
}
