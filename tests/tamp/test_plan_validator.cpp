// SPDX-License-Identifier: BSD-3-Clause
// The independent plan validator on hand-built plans with the real mobile manipulator: valid pick
// and place, stacking and handover plans pass; each kind of fault injected into them is reported
// first, with its time and bodies.
#include <stamp/tamp/PlanValidator.h>

#include <stamp/scene/Kinematics.h>
#include "TampTestFixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

using namespace stamp;
using namespace stamp::tamp;
using Kind = Violation::Kind;
using scene::PartPhase;

namespace
{
    constexpr double kPi = 3.14159265358979323846;
    const Eigen::Vector3d kBrick(0.5, 0.25, 0.15);

    Eigen::Isometry3d pose(double x, double y, double z, double yaw = 0.0)
    {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = Eigen::Vector3d(x, y, z);
        X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        return X;
    }

    /** Mobile manipulator with the tool pointing straight down (shoulder + elbow = pi): the tool
        is 0.9 sin(s) in front of the base centre at height 0.4 + 0.9 cos(s) (see the URDF). */
    Eigen::VectorXd armDown(double shoulder, double yaw = 0.0)
    {
        Eigen::VectorXd q(6);
        q << 0.0, 0.0, yaw, shoulder, kPi - shoulder, 0.0;
        return q;
    }

    /** The shoulder angle that puts the pointing-down tool at height h. */
    double shoulderForToolHeight(double h)
    {
        return std::acos((h - 0.4) / 0.9);
    }

    Eigen::Isometry3d toolPose(const RobotSetup &robot, const Eigen::VectorXd &q)
    {
        scene::Kinematics kinematics(robot.model, robot.X_world_base);
        kinematics.update(q);
        return kinematics.toolPose(robot.model->endEffector(robot.endEffectorName()));
    }

    Part brick(const std::string &name, std::size_t id, const Eigen::Isometry3d &start, const Eigen::Isometry3d &goal)
    {
        return stamp::tests::boxPart(name, id, kBrick, goal, start);
    }

    PartPhase resting(double t, const Eigen::Isometry3d &X_world_part)
    {
        PartPhase phase;
        phase.start = t;
        phase.mode = PartPhase::Mode::Resting;
        phase.X_world_part = X_world_part;
        return phase;
    }

    PartPhase carried(double t, std::size_t robot, const Eigen::Isometry3d &X_ee_part)
    {
        PartPhase phase;
        phase.start = t;
        phase.mode = PartPhase::Mode::Carried;
        phase.robot = robot;
        phase.X_ee_part = X_ee_part;
        return phase;
    }

    struct Scenario
    {
        Problem problem;
        Plan plan;
    };

    enum class Stack
    {
        None,          // one brick, picked off the floor and put down beside the robot
        OnPlacedPart,  // the brick goes on top of a second one that rests at its goal from t = 0
        OnMissingPart  // the same, but the lower brick is elsewhere and never moved
    };

    /** Robot "mm1" at the origin picks "brick" in front of it (t = 3 s), turns by 90 deg and puts
        it down (t = 7 s): on the floor, or on "base_brick". `graspOffset` (world, at the pick)
        moves the brick away from under the tool, consistently everywhere. */
    Scenario pickAndPlace(Stack stack = Stack::None, const Eigen::Vector3d &graspOffset = Eigen::Vector3d::Zero())
    {
        Scenario s;
        s.problem.name = "pick_and_place";
        s.problem.robots.push_back(makeRobot("mm1", "mobile_manipulator"));
        const RobotSetup &robot = s.problem.robots[0];

        const double above = 1.2;  // tool 0.73 m high
        const double pick = shoulderForToolHeight(kBrick.z());
        const double place = shoulderForToolHeight(stack == Stack::None ? kBrick.z() : 2.0 * kBrick.z());
        const Eigen::VectorXd qPick = armDown(pick);
        const Eigen::VectorXd qPlace = armDown(place, kPi / 2.0);

        Eigen::Isometry3d start = toolPose(robot, qPick);
        start.linear() = Eigen::AngleAxisd(kPi / 2.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        start.translation() += Eigen::Vector3d(0.0, 0.0, -0.5 * kBrick.z()) + graspOffset;
        const Eigen::Isometry3d X_ee_part = toolPose(robot, qPick).inverse() * start;
        const Eigen::Isometry3d goal = toolPose(robot, qPlace) * X_ee_part;
        s.problem.building.parts.push_back(brick("brick", 0, start, goal));

        s.plan.robotTrajectories.resize(1);
        s.plan.robotTrajectories[0].times = {0.0, 2.0, 3.0, 4.0, 6.0, 7.0, 8.0};
        s.plan.robotTrajectories[0].positions = {
            robot.initialConfiguration(), armDown(above), qPick, armDown(above), armDown(above, kPi / 2.0), qPlace,
            armDown(above, kPi / 2.0)};
        s.plan.partPhases.push_back({resting(0.0, start), carried(3.0, 0, X_ee_part), resting(7.0, goal)});

        if (stack != Stack::None)
        {
            Eigen::Isometry3d lowerGoal = goal;
            lowerGoal.translation().z() -= kBrick.z();
            const Eigen::Isometry3d lowerStart = stack == Stack::OnPlacedPart ? lowerGoal : pose(-1.5, 0.0, 0.075);
            s.problem.building.parts.push_back(brick("base_brick", 1, lowerStart, lowerGoal));
            s.plan.partPhases.push_back({resting(0.0, lowerStart)});
        }
        s.plan.placementOrder = {0};
        s.plan.tasks = {TaskRecord{0, 0, scene::TaskKind::Pick, 0.0, 3.0},
                        TaskRecord{0, 0, scene::TaskKind::Place, 3.0, 7.0}};
        return s;
    }

    /** "mm1" picks the brick (t = 3 s) and lifts it; "mm2", facing it, takes it by the other end of
        its top face (t = 6 s) and puts it on the floor (t = 8 s). */
    Scenario handover()
    {
        Scenario s;
        s.problem.name = "handover";
        const double pick = shoulderForToolHeight(kBrick.z());
        const double take = shoulderForToolHeight(0.6);
        const double reachTake = 0.9 * std::sin(take);
        s.problem.robots.push_back(makeRobot("mm1", "mobile_manipulator", pose(0.0, -0.15, 0.0)));
        s.problem.robots.push_back(makeRobot("mm2", "mobile_manipulator", pose(2.0 * reachTake, 0.15, 0.0, kPi)));
        const RobotSetup &giver = s.problem.robots[0];
        const RobotSetup &taker = s.problem.robots[1];

        Eigen::Isometry3d start = pose(0.9 * std::sin(pick), 0.0, 0.5 * kBrick.z(), kPi / 2.0);
        const Eigen::Isometry3d X_ee1_part = toolPose(giver, armDown(pick)).inverse() * start;
        const Eigen::Isometry3d atHandover = toolPose(giver, armDown(take)) * X_ee1_part;
        const Eigen::Isometry3d X_ee2_part = toolPose(taker, armDown(take)).inverse() * atHandover;
        const Eigen::Isometry3d goal = toolPose(taker, armDown(pick)) * X_ee2_part;
        s.problem.building.parts.push_back(brick("brick", 0, start, goal));

        s.plan.robotTrajectories.resize(2);
        s.plan.robotTrajectories[0].times = {0.0, 2.0, 3.0, 5.0, 6.0, 7.0};
        s.plan.robotTrajectories[0].positions = {
            giver.initialConfiguration(), armDown(1.2), armDown(pick), armDown(take), armDown(take), armDown(1.0)};
        s.plan.robotTrajectories[1].times = {0.0, 4.0, 6.0, 8.0, 9.0};
        s.plan.robotTrajectories[1].positions = {taker.initialConfiguration(), armDown(1.1), armDown(take),
                                                 armDown(pick), armDown(1.2)};
        s.plan.partPhases.push_back(
            {resting(0.0, start), carried(3.0, 0, X_ee1_part), carried(6.0, 1, X_ee2_part), resting(8.0, goal)});
        s.plan.placementOrder = {0};
        return s;
    }

    ValidationOptions collectAll()
    {
        ValidationOptions options;
        options.collectAll = true;
        return options;
    }

    bool hasKind(const ValidationReport &report, Kind kind)
    {
        return std::any_of(report.violations.begin(), report.violations.end(),
                           [&](const Violation &v) { return v.kind == kind; });
    }

    /** The first violation (the test fails, rather than crashes, if there is none). */
    Violation first(const ValidationReport &report)
    {
        EXPECT_FALSE(report.ok);
        EXPECT_FALSE(report.violations.empty());
        return report.violations.empty() ? Violation{} : report.violations.front();
    }
}  // namespace

TEST(PlanValidator, AcceptsPickAndPlace)
{
    const Scenario s = pickAndPlace();
    const ValidationReport report = validatePlan(s.problem, s.plan);
    EXPECT_TRUE(report.ok) << report.summary();
    EXPECT_GE(report.timesChecked, 801u);  // every 10 ms over 8 s
    EXPECT_GT(report.collisionQueries, 500u);
    EXPECT_NE(report.summary().find("plan valid"), std::string::npos);
}

TEST(PlanValidator, AcceptsStackOnPlacedPart)
{
    const Scenario s = pickAndPlace(Stack::OnPlacedPart);
    const ValidationReport report = validatePlan(s.problem, s.plan, collectAll());
    EXPECT_TRUE(report.ok) << report.summary();
}

TEST(PlanValidator, AcceptsHandover)
{
    const Scenario s = handover();
    const ValidationReport report = validatePlan(s.problem, s.plan, collectAll());
    EXPECT_TRUE(report.ok) << report.summary();
}

namespace
{
    /** pickAndPlace with a pillar where the arm swings the brick round (at 45 deg, t = 5 s). */
    Scenario pickAndPlaceIntoPillar()
    {
        Scenario s = pickAndPlace();
        StaticBody pillar;
        pillar.name = "pillar";
        scene::PlacedShape shape;
        shape.shape = scene::Shape::box(Eigen::Vector3d(0.2, 0.2, 1.5));
        pillar.shapes = {shape};
        pillar.X_world_body = pose(0.6, 0.6, 0.75);
        s.problem.statics.push_back(pillar);
        return s;
    }
}  // namespace

TEST(PlanValidator, CatchesCollisionWithStaticBox)
{
    const Scenario s = pickAndPlaceIntoPillar();
    const ValidationReport report = validatePlan(s.problem, s.plan);
    const Violation v = first(report);
    EXPECT_EQ(v.kind, Kind::Collision) << v.message;
    EXPECT_TRUE(v.subjectA == "pillar" || v.subjectB == "pillar") << v.message;
    EXPECT_GT(v.time, 4.0);
    EXPECT_LT(v.time, 5.0);
    EXPECT_NE(v.message.find("static body 'pillar'"), std::string::npos) << v.message;
    // Found as the bodies come within the validator's clearance: certified clear until then.
    EXPECT_GT(v.value, -ValidationOptions{}.clearance - 1e-9);
    EXPECT_LT(v.value, 1e-3);
    // Without collision checks the plan is fine otherwise.
    ValidationOptions noCollisions;
    noCollisions.checkCollisions = false;
    EXPECT_TRUE(validatePlan(s.problem, s.plan, noCollisions).ok);
}

TEST(PlanValidator, CatchesCollisionWithIdleRobot)
{
    // A second robot that never moves stands where the brick swings round: only what moves is
    // queried after t = 0, so this is found through the moving brick and arm.
    Scenario s = pickAndPlace();
    s.problem.robots.push_back(makeRobot("mm2", "mobile_manipulator", pose(0.6, 0.6, 0.0)));
    scene::Trajectory idle;
    idle.times = {0.0};
    idle.positions = {s.problem.robots[1].initialConfiguration()};
    s.plan.robotTrajectories.push_back(idle);
    const Violation v = first(validatePlan(s.problem, s.plan));
    EXPECT_EQ(v.kind, Kind::Collision) << v.message;
    EXPECT_TRUE(v.subjectA.rfind("mm2/", 0) == 0 || v.subjectB.rfind("mm2/", 0) == 0) << v.message;
    EXPECT_GT(v.time, 4.0);
    EXPECT_LT(v.time, 5.0);
}

TEST(PlanValidator, CatchesPartsOverlapping)
{
    Scenario s = pickAndPlace();
    // A second brick lying half over the first one, never moved (its goal is where it lies).
    const Eigen::Isometry3d X = s.problem.building.parts[0].X_world_start * pose(0.1, 0.0, 0.0);
    s.problem.building.parts.push_back(brick("intruder", 1, X, X));
    s.plan.partPhases.push_back({resting(0.0, X)});
    const Violation v = first(validatePlan(s.problem, s.plan));
    EXPECT_EQ(v.kind, Kind::Collision) << v.message;
    EXPECT_EQ(v.time, 0.0);
    EXPECT_TRUE((v.subjectA == "brick" && v.subjectB == "intruder") ||
                (v.subjectA == "intruder" && v.subjectB == "brick"))
        << v.message;
    // Box against box is exact: the smallest overlap is the full height of the true shapes.
    EXPECT_NEAR(v.value, kBrick.z(), 1e-6);
    EXPECT_NE(v.message.find("(depth 0.15000 m)"), std::string::npos) << v.message;
}

TEST(PlanValidator, CatchesVelocityViolation)
{
    Scenario s = pickAndPlace();
    // The turn by 90 deg, planned from 4 to 6 s, now has to happen by 4.5 s.
    s.plan.robotTrajectories[0].times[4] = 4.5;
    const Violation v = first(validatePlan(s.problem, s.plan));
    EXPECT_EQ(v.kind, Kind::Velocity) << v.message;
    EXPECT_EQ(v.subjectA, "mm1/base_yaw");
    EXPECT_DOUBLE_EQ(v.time, 4.0);
    EXPECT_NEAR(v.value, kPi, 1e-9);
    EXPECT_DOUBLE_EQ(v.limit, 1.5);
}

TEST(PlanValidator, CatchesJointLimitAndWrongStart)
{
    Scenario s = pickAndPlace();
    s.plan.robotTrajectories[0].positions[6][5] = 3.5;   // wrist beyond pi at the end
    s.plan.robotTrajectories[0].positions[0][0] = 0.01;  // base 1 cm off the initial configuration
    const ValidationReport report = validatePlan(s.problem, s.plan, collectAll());
    const Violation v = first(report);
    EXPECT_EQ(v.kind, Kind::Discontinuity) << v.message;
    EXPECT_EQ(v.subjectA, "mm1/base_x");
    EXPECT_TRUE(std::any_of(report.violations.begin(), report.violations.end(), [](const Violation &w) {
        return w.kind == Kind::JointLimit && w.subjectA == "mm1/wrist" && w.time == 8.0 && w.value == 3.5;
    })) << report.summary();
}

TEST(PlanValidator, CatchesTeleportWhileResting)
{
    Scenario s = pickAndPlace();
    std::vector<PartPhase> &phases = s.plan.partPhases[0];
    phases.insert(phases.begin() + 1, resting(1.0, phases[0].X_world_part * pose(0.3, 0.0, 0.0)));
    const Violation v = first(validatePlan(s.problem, s.plan));
    EXPECT_EQ(v.kind, Kind::Teleport) << v.message;
    EXPECT_DOUBLE_EQ(v.time, 1.0);
    EXPECT_EQ(v.subjectA, "brick");
    EXPECT_NEAR(v.value, 0.3, 1e-9);
}

TEST(PlanValidator, CatchesTeleportAtPick)
{
    Scenario s = pickAndPlace();
    // The grasp does not match where the brick lies: it jumps 5 cm into the tool's hold.
    s.plan.partPhases[0][1].X_ee_part = pose(0.05, 0.0, 0.0) * s.plan.partPhases[0][1].X_ee_part;
    const Violation v = first(validatePlan(s.problem, s.plan));
    EXPECT_EQ(v.kind, Kind::Teleport) << v.message;
    EXPECT_DOUBLE_EQ(v.time, 3.0);
    EXPECT_NEAR(v.value, 0.05, 1e-6);
    EXPECT_NE(v.message.find("when robot 'mm1' picks it"), std::string::npos) << v.message;
}

TEST(PlanValidator, CatchesTeleportAtPlace)
{
    Scenario s = pickAndPlace();
    // The brick lands 2 cm beside where the tool lets go of it (and the goal is there).
    const Eigen::Isometry3d shifted = pose(0.02, 0.0, 0.0) * s.plan.partPhases[0][2].X_world_part;
    s.plan.partPhases[0][2].X_world_part = shifted;
    s.problem.building.parts[0].X_world_goal = shifted;
    // (The brick also lands on the ground away from a designed contact: not what is tested.)
    ValidationOptions noCollisions;
    noCollisions.checkCollisions = false;
    const Violation v = first(validatePlan(s.problem, s.plan, noCollisions));
    EXPECT_EQ(v.kind, Kind::Teleport) << v.message;
    EXPECT_DOUBLE_EQ(v.time, 7.0);
    EXPECT_NEAR(v.value, 0.02, 1e-6);
    EXPECT_NE(v.message.find("places it"), std::string::npos) << v.message;
}

TEST(PlanValidator, CatchesTeleportAtHandover)
{
    Scenario s = handover();
    s.plan.partPhases[0][2].X_ee_part = pose(0.0, 0.0, 0.03) * s.plan.partPhases[0][2].X_ee_part;
    // (The taker's tool then also meets the part off its grasp: not what is tested.)
    ValidationOptions noCollisions;
    noCollisions.checkCollisions = false;
    const Violation v = first(validatePlan(s.problem, s.plan, noCollisions));
    EXPECT_EQ(v.kind, Kind::Teleport) << v.message;
    EXPECT_DOUBLE_EQ(v.time, 6.0);
    EXPECT_NE(v.message.find("robot 'mm2' takes it from robot 'mm1'"), std::string::npos) << v.message;
}

TEST(PlanValidator, CatchesGraspNotTouchingThePart)
{
    // The brick lies 20 cm further out than the tool reaches, and is carried that way throughout:
    // no pose jumps, but the tool never touches it (the tool origin is 7.5 cm beside its edge).
    const Scenario s = pickAndPlace(Stack::None, Eigen::Vector3d(0.2, 0.0, 0.0));
    const Violation v = first(validatePlan(s.problem, s.plan));
    EXPECT_EQ(v.kind, Kind::GraspDetached) << v.message;
    EXPECT_DOUBLE_EQ(v.time, 3.0);
    EXPECT_NEAR(v.value, 0.2 - 0.5 * kBrick.y(), 1e-6);
}

TEST(PlanValidator, CatchesUnsupportedPlacement)
{
    // The upper brick of a 2-level stack is placed while the lower one still lies in the supply.
    const Scenario s = pickAndPlace(Stack::OnMissingPart);
    const Violation v = first(validatePlan(s.problem, s.plan));
    EXPECT_EQ(v.kind, Kind::Unsupported) << v.message;
    EXPECT_DOUBLE_EQ(v.time, 7.0);
    EXPECT_EQ(v.subjectA, "brick");
    const ValidationReport all = validatePlan(s.problem, s.plan, collectAll());
    ASSERT_EQ(all.violations.size(), 2u) << all.summary();
    EXPECT_EQ(all.violations[1].kind, Kind::NotAtGoal);
    EXPECT_EQ(all.violations[1].subjectA, "base_brick");
    EXPECT_DOUBLE_EQ(all.violations[1].time, 8.0);
}

TEST(PlanValidator, StaticBodiesSupportParts)
{
    // The lower brick's place is taken by a static stand of the same size: the upper brick is
    // supported by it.
    Scenario s = pickAndPlace(Stack::OnMissingPart);
    StaticBody stand;
    stand.name = "stand";
    scene::PlacedShape shape;
    shape.shape = scene::Shape::box(kBrick);
    stand.shapes = {shape};
    stand.X_world_body = s.problem.building.parts[1].X_world_goal;
    s.problem.statics.push_back(stand);
    s.problem.building.parts.pop_back();
    s.plan.partPhases.pop_back();
    const ValidationReport report = validatePlan(s.problem, s.plan);
    EXPECT_TRUE(report.ok) << report.summary();
}

TEST(PlanValidator, CatchesPartNotAtGoal)
{
    Scenario s = pickAndPlace();
    s.problem.building.parts[0].X_world_goal = pose(0.1, 0.0, 0.0) * s.problem.building.parts[0].X_world_goal;
    // (The brick then rests on the ground 10 cm off its designed contact: not what is tested.)
    ValidationOptions noCollisions;
    noCollisions.checkCollisions = false;
    const Violation v = first(validatePlan(s.problem, s.plan, noCollisions));
    EXPECT_EQ(v.kind, Kind::NotAtGoal) << v.message;
    EXPECT_DOUBLE_EQ(v.time, 8.0);
    EXPECT_NEAR(v.value, 0.1, 1e-6);

    // Still carried at the end.
    Scenario c = pickAndPlace();
    c.plan.partPhases[0].pop_back();
    const Violation w = first(validatePlan(c.problem, c.plan));
    EXPECT_EQ(w.kind, Kind::NotAtGoal) << w.message;
    EXPECT_NE(w.message.find("still carried by robot 'mm1'"), std::string::npos) << w.message;
}

TEST(PlanValidator, CatchesPartLeavingItsGoal)
{
    Scenario s = pickAndPlace(Stack::OnPlacedPart);
    // The lower brick, at its goal from the start, is picked up at 3 s too (by the same tool).
    const Eigen::Isometry3d X_ee_part = s.plan.partPhases[0][1].X_ee_part;
    s.plan.partPhases[1].push_back(carried(3.5, 0, X_ee_part));
    const ValidationReport report = validatePlan(s.problem, s.plan, collectAll());
    EXPECT_TRUE(std::any_of(report.violations.begin(), report.violations.end(), [](const Violation &v) {
        return v.kind == Kind::NotAtGoal && v.subjectA == "base_brick" && v.time == 3.5;
    })) << report.summary();
    // ... while the robot holds the other brick.
    EXPECT_TRUE(std::any_of(report.violations.begin(), report.violations.end(), [](const Violation &v) {
        return v.kind == Kind::Structure && v.time == 3.5 && v.message.find("holds parts") != std::string::npos;
    })) << report.summary();
}

TEST(PlanValidator, CatchesStructureErrors)
{
    // Errors that make the plan impossible to evaluate stop the validation before the sweep.
    const auto expectStructure = [](const Scenario &s, const std::string &fragment, bool evaluable = false) {
        const ValidationReport report = validatePlan(s.problem, s.plan);
        const Violation v = first(report);
        EXPECT_EQ(v.kind, Kind::Structure) << v.message;
        EXPECT_NE(v.message.find(fragment), std::string::npos) << v.message;
        if (!evaluable)
        {
            EXPECT_EQ(report.collisionQueries, 0u) << fragment;
        }
    };
    {
        Scenario s = pickAndPlace();
        s.plan.robotTrajectories.clear();
        expectStructure(s, "0 robot trajectories for 1 robots");
    }
    {
        Scenario s = pickAndPlace();
        s.plan.partPhases.clear();
        expectStructure(s, "0 part phase lists for 1 parts");
    }
    {
        Scenario s = pickAndPlace();
        s.plan.robotTrajectories[0].positions[3].conservativeResize(5);
        expectStructure(s, "point 3 has 5 values, the model has 6 joints");
    }
    {
        Scenario s = pickAndPlace();
        s.plan.robotTrajectories[0].times[0] = 0.5;
        expectStructure(s, "starts at 0.500000 s, not at 0");
    }
    {
        Scenario s = pickAndPlace();
        s.plan.robotTrajectories[0].times[3] = 2.5;  // before the point at 3 s
        expectStructure(s, "not strictly increasing");
    }
    {
        Scenario s = pickAndPlace();
        s.plan.partPhases[0][1].robot = 4;
        expectStructure(s, "carried by robot 4, which does not exist");
    }
    {
        Scenario s = pickAndPlace();
        s.plan.partPhases[0][2].start = 3.0;  // the place at the same time as the pick
        expectStructure(s, "phase starts must increase strictly");
    }
    {
        Scenario s = pickAndPlace();
        s.plan.partPhases[0].erase(s.plan.partPhases[0].begin());  // no resting start phase
        expectStructure(s, "the first phase must rest at the start pose");
    }
    {
        Scenario s = pickAndPlace();
        s.problem.robots[0].model = nullptr;
        expectStructure(s, "invalid problem");
    }
    {
        Scenario s = pickAndPlace();
        s.plan.placementOrder = {0, 0};
        expectStructure(s, "placement order names part 0 twice", true);
    }
    {
        // A jump at zero duration is a discontinuity.
        Scenario s = pickAndPlace();
        s.plan.robotTrajectories[0].times[3] = 3.0;
        const Violation v = first(validatePlan(s.problem, s.plan));
        EXPECT_EQ(v.kind, Kind::Discontinuity) << v.message;
        EXPECT_DOUBLE_EQ(v.time, 3.0);
    }
    {
        Scenario s = pickAndPlace();
        s.plan.robotTrajectories[0].positions[2][3] = std::nan("");
        EXPECT_EQ(first(validatePlan(s.problem, s.plan)).kind, Kind::Discontinuity);
    }
}

TEST(PlanValidator, ChecksTwoFingerGrasps)
{
    // A Panda standing still holds a box between its fingers from t = 1 s to 2 s, where it was
    // floating and stays (only the grasp is of interest here: no collisions, no support).
    const auto graspViolations = [](const Eigen::Vector3d &size, const Eigen::Isometry3d &X_ee_part) {
        Problem problem;
        problem.robots.push_back(makeRobot("panda", "panda"));
        const Eigen::Isometry3d X = toolPose(problem.robots[0], problem.robots[0].initialConfiguration()) * X_ee_part;
        Part part = brick("box", 0, X, X);
        part.shape = scene::Shape::box(size);
        problem.building.parts.push_back(part);
        Plan plan;
        plan.robotTrajectories.resize(1);
        plan.robotTrajectories[0].times = {0.0};
        plan.robotTrajectories[0].positions = {problem.robots[0].initialConfiguration()};
        plan.partPhases.push_back({resting(0.0, X), carried(1.0, 0, X_ee_part), resting(2.0, X)});
        ValidationOptions options = collectAll();
        options.checkCollisions = false;
        std::vector<Violation> found;
        for (const Violation &v : validatePlan(problem, plan, options).violations)
            if (v.kind == Kind::GraspDetached)
                found.push_back(v);
        return found;
    };
    const Eigen::Vector3d small(0.05, 0.05, 0.05);
    EXPECT_TRUE(graspViolations(small, Eigen::Isometry3d::Identity()).empty());
    // The fingers close along the tool's y axis: 0.1 m along y does not fit, along x it does.
    const std::vector<Violation> wide =
        graspViolations(Eigen::Vector3d(0.05, 0.1, 0.05), Eigen::Isometry3d::Identity());
    ASSERT_EQ(wide.size(), 1u);
    EXPECT_NEAR(wide[0].value, 0.1, 1e-9);
    EXPECT_NE(wide[0].message.find("across a width of 0.1000 m"), std::string::npos) << wide[0].message;
    EXPECT_TRUE(graspViolations(Eigen::Vector3d(0.1, 0.05, 0.05), Eigen::Isometry3d::Identity()).empty());
    // Gripper centre 5 cm beside the box (2.5 cm outside it).
    const std::vector<Violation> beside = graspViolations(small, pose(0.05, 0.0, 0.0));
    ASSERT_EQ(beside.size(), 1u);
    EXPECT_NEAR(beside[0].value, 0.025, 1e-9);
}

TEST(PlanValidator, ReportsEarliestViolationFirst)
{
    Scenario s = pickAndPlace();
    s.plan.robotTrajectories[0].times[4] = 4.5;                                                    // velocity at 4 s
    s.plan.partPhases[0][1].X_ee_part = pose(0.05, 0.0, 0.0) * s.plan.partPhases[0][1].X_ee_part;  // teleport at 3 s
    const ValidationReport report = validatePlan(s.problem, s.plan, collectAll());
    ASSERT_GE(report.violations.size(), 2u);
    for (std::size_t i = 1; i < report.violations.size(); ++i)
        EXPECT_LE(report.violations[i - 1].time, report.violations[i].time);
    EXPECT_TRUE(hasKind(report, Kind::Velocity));
    EXPECT_EQ(report.violations.front().kind, Kind::Teleport);
    const Violation v = first(validatePlan(s.problem, s.plan));
    EXPECT_EQ(v.kind, Kind::Teleport);
    EXPECT_NE(report.summary().find("plan invalid: t = 3.000 s"), std::string::npos) << report.summary();
}

TEST(PlanValidator, RejectsBadOptions)
{
    const Scenario s = pickAndPlace();
    ValidationOptions options;
    options.timeStep = 0.0;
    EXPECT_THROW(validatePlan(s.problem, s.plan, options), std::invalid_argument);
    options = {};
    options.positionTolerance = -1.0;
    EXPECT_THROW(validatePlan(s.problem, s.plan, options), std::invalid_argument);
}

TEST(PlanValidator, RejectsBadSweepOptions)
{
    const Scenario s = pickAndPlace();
    for (const double bad : {0.0, -1.0, std::nan("")})
    {
        ValidationOptions options;
        options.maxPointMotion = bad;
        EXPECT_THROW(validatePlan(s.problem, s.plan, options), std::invalid_argument) << bad;
        options = {};
        options.clearance = bad == 0.0 ? 0.02 : bad;
        EXPECT_THROW(validatePlan(s.problem, s.plan, options), std::invalid_argument) << bad;
    }
}

namespace
{
    /** mm1 stands still at the origin; mm2's base passes its corner diagonally at 1.41 m/s
        (both base joints at their limit), from (0.494, 0.504) at t = 1.00 s to (0.504, 0.494)
        at t = 1.01 s: the 0.5 m square bases overlap from 1.004 to 1.006 s, by 1 mm at 1.005 s
        (overlap = min(0.5 - x, 0.5 - y)), and are 4 mm apart at both trajectory points, which
        are also points of the validator's 10 ms grid. */
    Scenario basesPassing(double offset = 0.0)
    {
        Scenario s;
        s.problem.name = "bases_passing";
        s.problem.robots.push_back(makeRobot("mm1", "mobile_manipulator"));
        s.problem.robots.push_back(makeRobot("mm2", "mobile_manipulator"));
        // Anything to build: a brick nobody touches, far away.
        s.problem.building.parts.push_back(brick("brick", 0, pose(-3.0, 0.0, 0.075), pose(-3.0, 0.0, 0.075)));
        s.plan.partPhases.push_back({resting(0.0, pose(-3.0, 0.0, 0.075))});
        const Eigen::VectorXd home = s.problem.robots[1].initialConfiguration();
        Eigen::VectorXd a = home, b = home;
        a[0] = 0.494 + offset;
        a[1] = 0.504 + offset;
        b[0] = 0.504 + offset;
        b[1] = 0.494 + offset;
        s.problem.robots[1].q_initial = a;
        s.plan.robotTrajectories.resize(2);
        s.plan.robotTrajectories[0].times = {0.0, 2.0};
        s.plan.robotTrajectories[0].positions = {s.problem.robots[0].initialConfiguration(),
                                                 s.problem.robots[0].initialConfiguration()};
        s.plan.robotTrajectories[1].times = {0.0, 1.0, 1.01, 2.0};
        s.plan.robotTrajectories[1].positions = {a, a, b, b};
        s.plan.placementOrder = {0};
        return s;
    }
}  // namespace

TEST(PlanValidator, CatchesAMillimetreOverlapOfTwoBasesBetweenSamples)
{
    // Tracker issue 29: a 1.5 mm overlap of two bases for ~3 ms went unseen between the old
    // 10 ms samples. Neither end of the pass collides; the sweep must certify its way into it.
    const Scenario s = basesPassing();
    const ValidationReport report = validatePlan(s.problem, s.plan);
    const Violation v = first(report);
    EXPECT_EQ(v.kind, Kind::Collision) << v.message;
    EXPECT_TRUE((v.subjectA == "mm1/base_link" && v.subjectB == "mm2/base_link") ||
                (v.subjectA == "mm2/base_link" && v.subjectB == "mm1/base_link"))
        << v.message;
    // Found as the bases come within the clearance, just before they overlap at 1.004 s.
    EXPECT_GT(v.time, 1.0035);
    EXPECT_LT(v.time, 1.0045);
    // The same pass 5 mm farther out (never closer than 4 mm... 3.5 mm) is valid: the sweep
    // does not call a near miss a collision.
    const Scenario miss = basesPassing(0.005);
    const ValidationReport clear = validatePlan(miss.problem, miss.plan);
    EXPECT_TRUE(clear.ok) << clear.summary();
    // Every checked time between 1.00 and 1.01 s is an addition to the grid and the points.
    EXPECT_GT(report.timesChecked, 100u + 2u);
}

TEST(PlanValidator, ThreadsGiveTheOneThreadReport)
{
    // ValidationOptions::threads cuts the sweep into stretches: valid plans get the one-thread
    // counts (times checked, queries: idle stretches included), plans with a collision the
    // one-thread violations (the sweep falls back to one thread), with or without collectAll.
    const Scenario pillar = pickAndPlaceIntoPillar();
    const std::vector<std::pair<std::string, Scenario>> cases = {{"pick and place", pickAndPlace()},
                                                                 {"handover", handover()},
                                                                 {"pillar", pillar},
                                                                 {"bases overlapping", basesPassing()},
                                                                 {"bases passing", basesPassing(0.005)}};
    for (const auto &[name, s] : cases)
        for (const bool all : {false, true})
        {
            ValidationOptions one = all ? collectAll() : ValidationOptions{};
            one.timeStep = s.plan.endTime() / 8500.0;  // enough base times for four threads
            const ValidationReport expected = validatePlan(s.problem, s.plan, one);
            EXPECT_EQ(expected.sweepThreads, 1u);
            for (const std::size_t threads : {2u, 3u, 4u})
            {
                ValidationOptions options = one;
                options.threads = threads;
                const ValidationReport report = validatePlan(s.problem, s.plan, options);
                const std::string what = name + (all ? ", all" : "") + ", " + std::to_string(threads) + " threads";
                EXPECT_EQ(report.ok, expected.ok) << what;
                EXPECT_EQ(report.sweepThreads, expected.ok ? threads : 1u) << what;
                EXPECT_EQ(report.timesChecked, expected.timesChecked) << what;
                EXPECT_EQ(report.collisionQueries, expected.collisionQueries) << what;
                ASSERT_EQ(report.violations.size(), expected.violations.size()) << what;
                for (std::size_t i = 0; i < report.violations.size(); ++i)
                {
                    EXPECT_EQ(report.violations[i].time, expected.violations[i].time) << what;
                    EXPECT_EQ(report.violations[i].message, expected.violations[i].message) << what;
                }
            }
        }
    ValidationOptions bad;
    bad.threads = 0;
    EXPECT_THROW(validatePlan(pillar.problem, pillar.plan, bad), std::invalid_argument);
}

TEST(PlanValidator, FinerTimeStepFindsNothingTheDefaultMissed)
{
    // The sweep is certified between its checked times: a 10x finer step changes how often it
    // looks, not what it finds (the same first violation, or none).
    ValidationOptions fine;
    fine.timeStep = 0.1 * ValidationOptions{}.timeStep;
    for (const Scenario &s :
         {pickAndPlace(), pickAndPlace(Stack::OnPlacedPart), handover(), basesPassing(), basesPassing(0.005)})
    {
        const ValidationReport coarse = validatePlan(s.problem, s.plan);
        const ValidationReport finer = validatePlan(s.problem, s.plan, fine);
        EXPECT_EQ(coarse.ok, finer.ok) << s.problem.name << ": " << coarse.summary() << " / " << finer.summary();
        if (!coarse.ok && !finer.ok)
        {
            EXPECT_EQ(coarse.violations.front().kind, finer.violations.front().kind) << s.problem.name;
            EXPECT_NEAR(coarse.violations.front().time, finer.violations.front().time, 1e-3) << s.problem.name;
        }
        EXPECT_GT(finer.timesChecked, coarse.timesChecked) << s.problem.name;
    }
}

TEST(PlanValidator, DesignedContactsOnlyNearTheirPoses)
{
    // The stacked brick rests on base_brick by design, with the contact tolerance.
    Scenario s = pickAndPlace(Stack::OnPlacedPart);
    ASSERT_TRUE(validatePlan(s.problem, s.plan).ok);
    // 0.8 mm into it: within the 1 mm tolerance at the goal.
    Scenario deeper = pickAndPlace(Stack::OnPlacedPart);
    deeper.problem.building.parts[1].X_world_goal.translation().z() += 0.0008;
    deeper.problem.building.parts[1].X_world_start = deeper.problem.building.parts[1].X_world_goal;
    deeper.plan.partPhases[1][0].X_world_part = deeper.problem.building.parts[1].X_world_goal;
    EXPECT_TRUE(validatePlan(deeper.problem, deeper.plan).ok) << validatePlan(deeper.problem, deeper.plan).summary();
    // 1.5 mm: deeper than the tolerance.
    Scenario tooDeep = pickAndPlace(Stack::OnPlacedPart);
    tooDeep.problem.building.parts[1].X_world_goal.translation().z() += 0.0015;
    tooDeep.problem.building.parts[1].X_world_start = tooDeep.problem.building.parts[1].X_world_goal;
    tooDeep.plan.partPhases[1][0].X_world_part = tooDeep.problem.building.parts[1].X_world_goal;
    const Violation v = first(validatePlan(tooDeep.problem, tooDeep.plan));
    EXPECT_EQ(v.kind, Kind::Collision) << v.message;
    EXPECT_NE(v.message.find("designed contact tolerance"), std::string::npos) << v.message;
    // Without the design (the lower brick's goal elsewhere) the same touch is a collision.
    Scenario undesigned = pickAndPlace(Stack::OnPlacedPart);
    undesigned.problem.building.parts[1].X_world_goal = pose(-1.5, 0.0, 0.075);
    const ValidationReport report = validatePlan(undesigned.problem, undesigned.plan, collectAll());
    EXPECT_TRUE(std::any_of(report.violations.begin(), report.violations.end(), [](const Violation &w) {
        return w.kind == Kind::Collision && (w.subjectA == "base_brick" || w.subjectB == "base_brick");
    })) << report.summary();
}

// Timing at the scale of the paper's pavilion (113 parts, 3 robots, 400 s): not a check of
// correctness (the motion is a random walk and the parts jump), run by hand with
// --gtest_also_run_disabled_tests --gtest_filter='PlanValidator.DISABLED_*'.
TEST(PlanValidator, DISABLED_TimingAtPavilionScale)
{
    Problem problem;
    problem.name = "pavilion_timing";
    problem.building = makePavilion();
    const std::size_t nR = 3;
    const Eigen::Isometry3d bases[nR] = {pose(2.6, 0.0, 0.0, kPi), pose(-2.6, 0.0, 0.0), pose(0.0, 2.6, 0.0, -kPi / 2)};
    Plan plan;
    std::srand(7);
    const auto noise = [](double amplitude) { return amplitude * (2.0 * std::rand() / RAND_MAX - 1.0); };
    const double duration = 400.0, knotStep = 2.0;
    for (std::size_t r = 0; r < nR; ++r)
    {
        problem.robots.push_back(makeRobot("mm" + std::to_string(r + 1), "mobile_manipulator", bases[r]));
        scene::Trajectory trajectory;
        Eigen::VectorXd q = problem.robots[r].initialConfiguration();
        for (double t = 0.0; t <= duration; t += knotStep)
        {
            trajectory.times.push_back(t);
            trajectory.positions.push_back(q);
            for (Eigen::Index j = 0; j < q.size(); ++j)
                q[j] += noise(j < 2 ? 0.1 : 0.8);
            q = problem.robots[r].model->clampToLimits(q);
        }
        plan.robotTrajectories.push_back(trajectory);
    }
    const std::size_t nP = problem.building.parts.size();
    for (std::size_t p = 0; p < nP; ++p)
    {
        const Part &part = problem.building.parts[p];
        const double pick = 1.0 + static_cast<double>(p / nR) * 10.5;
        plan.partPhases.push_back({resting(0.0, part.X_world_start), carried(pick, p % nR, pose(0.0, 0.0, 0.05)),
                                   resting(pick + 10.0, part.X_world_goal)});
    }
    ValidationOptions options = collectAll();
    options.maxViolations = 100000;
    const ValidationReport report = validatePlan(problem, plan, options);
    std::printf("%zu parts, %zu robots, %.0f s: %s\n", nP, nR, plan.endTime(), report.summary().c_str());
    std::size_t collisions = 0;
    for (const Violation &v : report.violations)
        collisions += v.kind == Kind::Collision ? 1 : 0;
    std::printf("%zu violations, %zu collision pairs\n", report.violations.size(), collisions);
}
