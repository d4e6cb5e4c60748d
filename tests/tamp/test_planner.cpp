// SPDX-License-Identifier: BSD-3-Clause
// End-to-end planning (Alg. 1 + 2): small problems solved, validated, deterministic.
#include <stamp/tamp/AssemblyGraph.h>
#include <stamp/tamp/Planner.h>
#include <stamp/scene/CollisionWorld.h>
#include <stamp/scene/Kinematics.h>
#include <stamp/scene/RobotInstance.h>
#include <stamp/scene/Timeline.h>
#include <stamp/tamp/SceneCheck.h>
#include "TampTestFixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <initializer_list>
#include <set>

#include <ompl/util/Console.h>

using namespace stamp;
using namespace stamp::tamp;
using stamp::tests::at;
using stamp::tests::boxPart;
using stamp::tests::firstParts;
using stamp::tests::mobileManipulator;

namespace
{
    /** One brick on the ground at (2, 0) with its goal at the origin; two robots free at t = 0,
        mm1 5 m from the brick, mm2 beside it. */
    Problem brickBesideTheSecondRobot()
    {
        Problem problem;
        problem.name = "one_brick_two_robots";
        problem.building.name = "one_brick";
        problem.building.parts = {
            boxPart("brick", 0, Eigen::Vector3d(0.3, 0.15, 0.1), at(0.0, 0.0, 0.05), at(2.0, 0.0, 0.05))};
        problem.robots.push_back(mobileManipulator("mm1", -3.0, 0.0, 0.0));
        problem.robots.push_back(mobileManipulator("mm2", 2.8, 0.0, 3.1416));
        return problem;
    }

    std::string describe(const PlanResult &result)
    {
        std::string s = std::string(toString(result.status)) + ": " + result.message;
        for (const InfeasibleChoice &c : result.infeasible)
            s += "\n  " + c.sequence + " [" + c.stage + "] " + c.reason;
        return s;
    }
}  // namespace

TEST(Planner, ThreePartTowerWithOneRobot)
{
    Problem problem;
    problem.name = "tower3";
    problem.building = firstParts(makeTower(), 3);
    problem.robots.push_back(mobileManipulator("mm1", -1.2, 0.0));
    PlannerOptions options;
    options.seed = 7;
    options.budgets.timeLimit = 120.0;
    options.search.placeFromAbove = true;
    const PlanResult result = plan(problem, options);
    ASSERT_TRUE(result.solved()) << describe(result);
    EXPECT_TRUE(result.validation.ok) << result.validation.summary();
    EXPECT_EQ(result.plan.placementOrder.size(), 3u);
    EXPECT_EQ(result.plan.tasks.size(), 9u);  // pick, place, retract per part
    // Every place is approached from above: half a second before it the tool is straight above
    // where it places, the block's height + 2 cm up (0.18 m: its bottom clears the top of its
    // slot), and it comes down along a vertical line (toolLine waypoints, 2 cm apart).
    const scene::RobotModel &model = *problem.robots[0].model;
    scene::Kinematics kinematics = scene::RobotInstance("mm1", problem.robots[0].model).makeKinematics();
    const scene::EndEffector &tool = model.endEffectors().front();
    int places = 0;
    for (const TaskRecord &task : result.plan.tasks)
    {
        if (task.kind != keyframes::TaskKind::Place)
            continue;
        ++places;
        Eigen::VectorXd q;
        scene::interpolate(result.plan.robotTrajectories[0], task.end, q);
        kinematics.update(q);
        const Eigen::Vector3d atPlace = kinematics.toolPose(tool).translation();
        scene::interpolate(result.plan.robotTrajectories[0], task.end - 0.5, q);
        kinematics.update(q);
        const Eigen::Vector3d before = kinematics.toolPose(tool).translation();
        EXPECT_NEAR(before.z() - atPlace.z(), 0.16 + 0.02, 0.005) << "place " << places;
        for (int k = 0; k <= 20; ++k)
        {
            scene::interpolate(result.plan.robotTrajectories[0], task.end - 0.5 + 0.025 * k, q);
            kinematics.update(q);
            const Eigen::Vector3d p = kinematics.toolPose(tool).translation();
            EXPECT_LT((p - atPlace).head<2>().norm(), 0.002) << "place " << places << " at " << k;
            EXPECT_GE(p.z() - atPlace.z(), -1e-6) << "place " << places << " at " << k;
        }
    }
    EXPECT_EQ(places, 3);
    const PlanMetrics &m = result.plan.metrics;
    EXPECT_GT(m.makespan, 0.0);
    std::printf(
        "tower3: makespan %.2f s, total %.2f s (keyframes %.2f, paths %.2f, post %.2f, validation %.2f), "
        "%d tried, %ld keyframe solves, %ld iterations\n",
        m.makespan, m.totalSeconds, m.keyframeSeconds, m.pathPlanningSeconds, m.postprocessSeconds, m.validationSeconds,
        m.subproblemsTried, m.keyframeSolves, m.plannerIterations);
}

namespace
{
    Problem smallWall(std::size_t robots)
    {
        Problem problem;
        problem.name = "wall6";
        problem.building = firstParts(makeWall(), 6, 2.2);
        const double xs[3] = {-1.2, 1.2, 0.0};
        const double ys[3] = {-1.0, -1.0, 1.2};
        for (std::size_t r = 0; r < robots; ++r)
            problem.robots.push_back(mobileManipulator("mm" + std::to_string(r + 1), xs[r], ys[r]));
        return problem;
    }

    void printMetrics(const char *name, const PlanResult &result)
    {
        const PlanMetrics &m = result.plan.metrics;
        std::printf(
            "%s: %s, makespan %.2f s, total %.2f s (keyframes %.2f, paths %.2f, post %.2f, validation %.2f), "
            "%d tried, %d infeasible, %d backtracks, %ld keyframe solves, %ld iterations\n",
            name, toString(result.status), m.makespan, m.totalSeconds, m.keyframeSeconds, m.pathPlanningSeconds,
            m.postprocessSeconds, m.validationSeconds, m.subproblemsTried, m.subproblemsInfeasible, m.backtracks,
            m.keyframeSolves, m.plannerIterations);
        for (const InfeasibleChoice &c : result.infeasible)
            std::printf("  marked: %s [%s] %s\n", c.sequence.c_str(), c.stage.c_str(), c.reason.c_str());
    }

    struct ScenePlan
    {
        Problem problem;
        PlanResult result;
    };

    /** A built-in scene loaded as `stamp plan <scene>` loads it, planned, its metrics printed. */
    ScenePlan planBuiltinScene(const std::string &scene, const PlannerOptions &options, const std::string &label)
    {
        ScenePlan run{loadSceneFile(resolveScenePath(scene)), {}};
        run.result = plan(run.problem, options);
        printMetrics(label.c_str(), run.result);
        return run;
    }
}  // namespace

TEST(Planner, SixBrickWallWithTwoAndThreeRobots)
{
    for (std::size_t robots : {2u, 3u})
    {
        PlannerOptions options;
        options.seed = 3;
        options.budgets.timeLimit = 240.0;
        const PlanResult result = plan(smallWall(robots), options);
        printMetrics(robots == 2 ? "wall6 x2" : "wall6 x3", result);
        ASSERT_TRUE(result.solved()) << describe(result);
        EXPECT_EQ(result.plan.placementOrder.size(), 6u);
        // Every robot works: the schedule uses them all (Eq. 7 picks the one free first).
        std::vector<int> used(robots, 0);
        for (const TaskRecord &t : result.plan.tasks)
            used[t.robot] = 1;
        for (std::size_t r = 0; r < robots; ++r)
            EXPECT_EQ(used[r], 1) << "robot " << r << " never used";
    }
}

TEST(Planner, RobotsWaitForTheirNextTaskOffTheGoalsStillToBeLaid)
{
    // A robot that finished a subproblem used to back off by parking.leaveDistance from the
    // brick it laid, wherever that left it: at wall m = 10 seed 1 (7fe2156) one stayed beside the
    // wall, blocked a later brick's goal for 63 subproblems and was hemmed in at every node by
    // the motion planned around it (tracker issue 25). Now it parks out of the work zone:
    // wherever a robot waits for its next pick (other than at its start), its base is
    // parking.clearRadius or more from the goal of every part not laid before that pick's part,
    // also with a back-off (0.3 m here) that would leave it among the goals.
    const PlannerOptions defaults;
    const double radius = defaults.parking.clearRadius;
    int waits = 0;
    for (unsigned int seed : {3u, 5u})
    {
        PlannerOptions options;
        options.seed = seed;
        options.budgets.timeLimit = 240.0;
        options.parking.leaveDistance = 0.3;
        const Problem problem = smallWall(3);
        const PlanResult result = plan(problem, options);
        printMetrics("wall6 x3 parking", result);
        ASSERT_TRUE(result.solved()) << "seed " << seed << ": " << describe(result);
        EXPECT_TRUE(result.validation.ok) << result.validation.summary();
        const std::vector<std::size_t> &order = result.plan.placementOrder;
        for (const TaskRecord &task : result.plan.tasks)
        {
            if (task.kind != keyframes::TaskKind::Pick)
                continue;
            Eigen::VectorXd q;
            scene::interpolate(result.plan.robotTrajectories[task.robot], task.start, q);
            if ((q - problem.robots[task.robot].initialConfiguration()).cwiseAbs().maxCoeff() < 1e-6)
                continue;
            ++waits;
            const auto first = std::find(order.begin(), order.end(), task.part);
            ASSERT_NE(first, order.end());
            for (auto later = first; later != order.end(); ++later)
            {
                const Eigen::Vector3d goal = problem.building.parts[*later].X_world_goal.translation();
                EXPECT_GE(std::hypot(q[0] - goal.x(), q[1] - goal.y()), radius - 1e-6)
                    << "seed " << seed << ": " << problem.robots[task.robot].name << " waits at (" << q[0] << ", "
                    << q[1] << ") for its pick of " << problem.building.parts[task.part].name << ", near the goal of "
                    << problem.building.parts[*later].name;
            }
        }
    }
    EXPECT_GT(waits, 0) << "no robot waited away from its start: the test checks nothing";
}

TEST(Planner, ALoneRobotBacksOffWithoutTheParkingDetour)
{
    // The parking rules keep robots off the goals still to be laid for the others' sake; a lone
    // robot blocks nobody, so it backs off by parking.leaveDistance beside the wall and goes on to
    // its next pick from there (with the rules: wall m = 1 seed 1, 227.1 -> 295.1 s). The wall's
    // first eight bricks: some of its waits are where the rules would not let a robot among
    // others wait.
    const PlannerOptions defaults;
    const double radius = defaults.parking.clearRadius;
    PlannerOptions options;
    options.seed = 1;
    options.budgets.timeLimit = 240.0;
    SceneOverrides overrides;
    overrides.robots = 1;
    overrides.parts = 8;
    const Problem problem = loadSceneFile(resolveScenePath("wall"), overrides);
    ASSERT_EQ(problem.robots.size(), 1u);
    const PlanResult result = plan(problem, options);
    printMetrics("wall8 x1 parking", result);
    ASSERT_TRUE(result.solved()) << describe(result);
    EXPECT_TRUE(result.validation.ok) << result.validation.summary();
    const std::vector<std::size_t> &order = result.plan.placementOrder;
    int nearLaterGoal = 0;
    for (const TaskRecord &task : result.plan.tasks)
    {
        if (task.kind != keyframes::TaskKind::Pick)
            continue;
        Eigen::VectorXd q;
        scene::interpolate(result.plan.robotTrajectories[task.robot], task.start, q);
        const auto first = std::find(order.begin(), order.end(), task.part);
        ASSERT_NE(first, order.end());
        for (auto later = first; later != order.end(); ++later)
        {
            const Eigen::Vector3d goal = problem.building.parts[*later].X_world_goal.translation();
            if (std::hypot(q[0] - goal.x(), q[1] - goal.y()) < radius - 1e-6)
            {
                ++nearLaterGoal;
                break;
            }
        }
    }
    EXPECT_GT(nearLaterGoal, 0) << "the lone robot always waited parked away from the wall";
}

TEST(Planner, ALaidPartThatShutsANeighboursGoalIsRejectedAtOnce)
{
    // Two bricks whose goals overlap by 3 mm (more than the contact tolerance): whichever is laid
    // first reaches into the other's goal for good. At wall m = 10 seed 8 a brick laid within the
    // keyframe tolerance did that to its neighbour, and the planner found out only 18 placements
    // later (infeasible after 20 backtracks). The choice must be rejected when it is made, with
    // that reason, and nothing must be reported solved.
    Problem problem;
    problem.name = "overlap";
    const Eigen::Vector3d size(0.5, 0.25, 0.15);
    problem.building.name = "overlap";
    problem.building.parts = {boxPart("left", 0, size, at(-0.2485, 0.0, 0.075), at(1.5, -2.0, 0.075)),
                              boxPart("right", 1, size, at(0.2485, 0.0, 0.075), at(-1.5, -2.0, 0.075))};
    problem.robots.push_back(mobileManipulator("mm1", 0.0, -1.2, 1.5708));
    PlannerOptions options;
    options.seed = 2;
    options.budgets.timeLimit = 120.0;
    const PlanResult result = plan(problem, options);
    printMetrics("overlap", result);
    EXPECT_EQ(result.status, PlanStatus::Infeasible) << describe(result);
    int shut = 0;
    for (const InfeasibleChoice &c : result.infeasible)
        if (c.stage == "placement" && c.reason.find("as placed would reach into the goal of") != std::string::npos)
            ++shut;
    EXPECT_GE(shut, 1) << describe(result);
    EXPECT_EQ(result.plan.metrics.backtracks, 0) << describe(result);  // nothing laid that shuts the other
}

namespace
{
    void expectSamePlan(const PlanResult &a, const PlanResult &b)
    {
        ASSERT_TRUE(a.solved()) << describe(a);
        ASSERT_TRUE(b.solved()) << describe(b);
        ASSERT_EQ(a.plan.robotTrajectories.size(), b.plan.robotTrajectories.size());
        for (std::size_t r = 0; r < a.plan.robotTrajectories.size(); ++r)
        {
            const auto &ta = a.plan.robotTrajectories[r], &tb = b.plan.robotTrajectories[r];
            ASSERT_EQ(ta.times, tb.times) << "robot " << r;
            for (std::size_t k = 0; k < ta.positions.size(); ++k)
                ASSERT_EQ(ta.positions[k], tb.positions[k]) << "robot " << r << " point " << k;
        }
        EXPECT_EQ(a.plan.placementOrder, b.plan.placementOrder);
        EXPECT_EQ(a.plan.metrics.plannerIterations, b.plan.metrics.plannerIterations);
    }
}  // namespace

TEST(Planner, SameSeedSamePlan)
{
    PlannerOptions options;
    options.seed = 11;
    const Problem problem = smallWall(2);
    expectSamePlan(plan(problem, options), plan(problem, options));
}

TEST(Planner, SamePlanOnAnyNumberOfThreads)
{
    // The collision checks of a motion or trajectory shared among 1, 2 or 3 threads (each
    // with its copy of the scene) give the answers one thread gives: the same plan, bit for bit.
    PlannerOptions options;
    options.seed = 11;
    const Problem problem = smallWall(2);
    options.threads = 1;
    const PlanResult one = plan(problem, options);
    options.threads = 2;
    expectSamePlan(one, plan(problem, options));
    options.threads = 3;
    expectSamePlan(one, plan(problem, options));
}

namespace
{
    /** Two plans of one problem with one option changed: both solved and validated, and their
        trajectories differ somewhere (the option reaches the searches). */
    void expectBothValidAndDifferent(const PlanResult &a, const PlanResult &b)
    {
        ASSERT_TRUE(a.solved()) << describe(a);
        ASSERT_TRUE(b.solved()) << describe(b);
        EXPECT_TRUE(a.validation.ok);
        EXPECT_TRUE(b.validation.ok);
        bool differ = a.plan.robotTrajectories.size() != b.plan.robotTrajectories.size();
        for (std::size_t r = 0; !differ && r < a.plan.robotTrajectories.size(); ++r)
            differ = a.plan.robotTrajectories[r].times != b.plan.robotTrajectories[r].times;
        EXPECT_TRUE(differ);
    }

    /** The plans of \a problem with \a options but the search option \a field = \a a and = \a b:
        see expectBothValidAndDifferent. */
    void expectOptionChangesThePlan(const Problem &problem, PlannerOptions options, double SearchOptions::*field,
                                    double a, double b)
    {
        options.search.*field = a;
        const PlanResult first = plan(problem, options);
        options.search.*field = b;
        const PlanResult second = plan(problem, options);
        expectBothValidAndDifferent(first, second);
    }

    /** Planner's constructor refuses \a options with the search option \a field set to each of
        \a bad. */
    void expectRefused(const Problem &problem, PlannerOptions options, double SearchOptions::*field,
                       std::initializer_list<double> bad)
    {
        for (const double value : bad)
        {
            options.search.*field = value;
            EXPECT_THROW(Planner(problem, options), std::invalid_argument) << value;
        }
    }
}  // namespace

TEST(Planner, RangeScaleReachesTheSearchAndIsChecked)
{
    // The same seed with STRRT's full default range and with the default half of it: both plans
    // solved and valid, and different (the option reaches every search); out-of-range values
    // are refused before any planning.
    const Problem problem = smallWall(2);
    PlannerOptions options;
    options.seed = 11;
    expectOptionChangesThePlan(problem, options, &SearchOptions::rangeScale, 1.0, 0.5);
    expectRefused(problem, options, &SearchOptions::rangeScale, {0.0, -0.5, 1.5, std::nan("")});
}

TEST(Planner, CollisionResolutionReachesTheSearchAndIsChecked)
{
    // The motion check step of the searches: the default 0.02 and 0.01 (the default before 8a3c9d5) give
    // different valid plans; steps outside [0.001, 0.1] are refused before any planning.
    const Problem problem = smallWall(2);
    PlannerOptions options;
    options.seed = 11;
    expectOptionChangesThePlan(problem, options, &SearchOptions::collisionResolution, 0.01, 0.02);
    expectRefused(problem, options, &SearchOptions::collisionResolution, {0.0, 5e-4, 0.2, std::nan("")});
}

TEST(Planner, YawSampleWindowReachesTheSearchAndIsChecked)
{
    // Base yaw sampled within half a turn + the margin of each segment's start: the default
    // margin (0.3 rad) and the widest (pi) give plans both solved and valid, and different;
    // margins outside [0, pi] are refused.
    const Problem problem = smallWall(2);
    PlannerOptions options;
    options.seed = 11;
    expectOptionChangesThePlan(problem, options, &SearchOptions::yawSampleMargin, 0.3, M_PI);
    expectRefused(problem, options, &SearchOptions::yawSampleMargin, {-0.1, 3.5, std::nan("")});
}

TEST(Planner, EarlyGoalTimesReachTheSearch)
{
    // The searches' time draws log-uniform below the bound, or at the bound (the default): both
    // plans solved and valid, and different.
    const Problem problem = smallWall(2);
    PlannerOptions options;
    options.seed = 11;
    const PlanResult atBound = plan(problem, options);
    options.search.earlyGoalTimes = true;
    const PlanResult early = plan(problem, options);
    expectBothValidAndDifferent(atBound, early);
}

TEST(Planner, ArrivalImprovementReachesTheSearchAndIsChecked)
{
    // Tasks' searches returning their first solutions and going on for twice their iterations
    // (the default): both plans solved and valid, and different; shares outside [0, 10] are
    // refused, for tasks and for moves.
    const Problem problem = smallWall(2);
    PlannerOptions options;
    options.seed = 11;
    expectOptionChangesThePlan(problem, options, &SearchOptions::arrivalImprovement, 0.0, 2.0);
    // The moves' own share reaches their searches (seed 1 with the motion check step 0.01
    // has moves whose search improves; with the default step its moves' first solutions stand).
    // (In the true shapes, issue 29, seed 1's moves' first solutions stand too: the first of
    // seeds 1-6 whose moves' searches improve shows it.)
    options.search.collisionResolution = 0.01;
    bool reached = false;
    for (unsigned int seed = 1; seed <= 6 && !reached; ++seed)
    {
        options.seed = seed;
        options.search.moveArrivalImprovement = 0.0;
        const PlanResult first = plan(problem, options);
        options.search.moveArrivalImprovement = 4.0;
        const PlanResult second = plan(problem, options);
        ASSERT_TRUE(first.solved() && second.solved()) << describe(first) << "\n" << describe(second);
        EXPECT_TRUE(first.validation.ok && second.validation.ok);
        for (std::size_t r = 0; !reached && r < first.plan.robotTrajectories.size(); ++r)
            reached = first.plan.robotTrajectories[r].times != second.plan.robotTrajectories[r].times;
    }
    EXPECT_TRUE(reached);
    for (double SearchOptions::*share : {&SearchOptions::arrivalImprovement, &SearchOptions::moveArrivalImprovement})
        expectRefused(problem, options, share, {-0.1, 10.5, std::nan("")});
}

TEST(Planner, ARobotOnStandbyWorksOnlyWhenTheTeamCannot)
{
    // The brick lies beside mm2, but mm2 is on standby: mm1 drives over and takes it. Offered
    // like the others (--use-standby), mm2 takes it as the nearer robot.
    Problem problem = brickBesideTheSecondRobot();
    problem.robots[1].standby = true;
    for (const bool inReserve : {true, false})
    {
        PlannerOptions options;
        options.seed = 3;
        options.standbyInReserve = inReserve;
        const PlanResult result = plan(problem, options);
        ASSERT_TRUE(result.solved()) << inReserve << ": " << describe(result);
        ASSERT_FALSE(result.plan.tasks.empty());
        EXPECT_TRUE(result.validation.ok) << result.validation.summary();
        for (const TaskRecord &task : result.plan.tasks)
            EXPECT_EQ(task.robot, inReserve ? 0u : 1u) << inReserve;
    }
    // A team that cannot take the part (an arm fixed 4 m away from it) leaves it to the robot on
    // standby: the reserve keeps the search complete.
    RobotSetup arm = makeRobot("arm", "panda");
    arm.X_world_base = at(-4.0, 0.0, 0.0);
    problem.robots[0] = arm;
    PlannerOptions options;
    options.seed = 3;
    const PlanResult result = plan(problem, options);
    ASSERT_TRUE(result.solved()) << describe(result);
    EXPECT_TRUE(result.validation.ok) << result.validation.summary();
    ASSERT_FALSE(result.plan.tasks.empty());
    for (const TaskRecord &task : result.plan.tasks)
        EXPECT_EQ(task.robot, 1u);
}

TEST(Planner, UnreachableGoalIsReportedInfeasibleAtOnce)
{
    Problem problem = smallWall(1);
    problem.building = firstParts(makeWall(), 2, 2.2);
    // Lift the second brick's goal to 3 m on a static column: no mobile manipulator reaches it.
    problem.building.parts[1].X_world_goal = at(0.0, 0.0, 3.0);
    StaticBody column;
    column.name = "column";
    scene::PlacedShape shape;
    shape.shape = scene::Shape::box(Eigen::Vector3d(0.3, 0.3, 2.925));
    column.shapes = {shape};
    column.X_world_body = at(0.0, 0.0, 2.925 / 2.0);
    problem.statics.push_back(column);
    PlannerOptions options;
    options.budgets.timeLimit = 30.0;
    const PlanResult result = plan(problem, options);
    EXPECT_EQ(result.status, PlanStatus::Infeasible) << describe(result);
    EXPECT_NE(result.message.find(problem.building.parts[1].name), std::string::npos) << result.message;
    EXPECT_NE(result.message.find("goal"), std::string::npos) << result.message;
    EXPECT_LT(result.plan.metrics.totalSeconds, 5.0);
}

TEST(Planner, FixedTimeBaselineOnTheSmallWall)
{
    PlannerOptions options;
    options.seed = 5;
    options.timing = SwitchTiming::FixedPeriod;
    options.fixedPeriod = 2.0;
    const PlanResult result = plan(smallWall(2), options);
    printMetrics("wall6 x2 fixed-time", result);
    ASSERT_TRUE(result.solved()) << describe(result);
    // Every switch is on the grid of the period.
    for (const TaskRecord &t : result.plan.tasks)
    {
        const double k = t.end / options.fixedPeriod;
        EXPECT_NEAR(k, std::round(k), 1e-6) << keyframes::toString(t.kind) << " at " << t.end;
    }
}

namespace
{
    StaticBody staticBox(const std::string &name, const Eigen::Vector3d &size, const Eigen::Isometry3d &X_world_body)
    {
        StaticBody body;
        body.name = name;
        scene::PlacedShape shape;
        shape.shape = scene::Shape::box(size);
        body.shapes = {shape};
        body.X_world_body = X_world_body;
        return body;
    }

    StaticBody wall(const std::string &name, const Eigen::Vector3d &size, const Eigen::Vector3d &centre)
    {
        return staticBox(name, size, at(centre.x(), centre.y(), centre.z()));
    }

}  // namespace

TEST(Planner, BacktracksWhenTheGreedyOrderBlocksItself)
{
    // A pocket of static walls open towards -y holds brick B's goal on the floor; the tall block
    // A stands right in front of the opening. Both are on the ground and not in contact, so the
    // heuristic ties and tries A (lower id) first — after which no robot can reach into the
    // pocket any more (the arm cannot reach over a 1 m door and down to the floor behind it). The
    // planner must rewind A, place B, then A.
    Problem problem;
    problem.name = "pocket";
    const Part door = boxPart("door", 0, Eigen::Vector3d(0.56, 0.2, 1.0), at(0.0, -0.12, 0.5), at(-1.5, -2.0, 0.5));
    const Part brick =
        boxPart("brick", 1, Eigen::Vector3d(0.5, 0.25, 0.15), at(0.0, 0.35, 0.075), at(1.5, -2.0, 0.075));
    problem.building.name = "pocket";
    problem.building.parts = {door, brick};
    problem.statics.push_back(wall("left", Eigen::Vector3d(0.1, 0.7, 1.4), Eigen::Vector3d(-0.35, 0.35, 0.7)));
    problem.statics.push_back(wall("right", Eigen::Vector3d(0.1, 0.7, 1.4), Eigen::Vector3d(0.35, 0.35, 0.7)));
    problem.statics.push_back(wall("back", Eigen::Vector3d(0.8, 0.1, 1.4), Eigen::Vector3d(0.0, 0.75, 0.7)));
    problem.robots.push_back(mobileManipulator("mm1", 0.0, -1.5, 1.5708));
    AssemblyGraph graph(problem.building);
    ASSERT_EQ(graph.greedyOrder().front(), 0u) << "the test needs the heuristic to try the door first";

    PlannerOptions options;
    options.seed = 2;
    options.budgets.timeLimit = 300.0;
    const PlanResult result = plan(problem, options);
    printMetrics("pocket", result);
    ASSERT_TRUE(result.solved()) << describe(result);
    EXPECT_GE(result.plan.metrics.backtracks, 1);
    EXPECT_EQ(result.plan.placementOrder, (std::vector<std::size_t>{1, 0}));
}

TEST(Planner, NoRobotStaysWhereTheFinishedBuildingShutsItIn)
{
    // A ring of static segments (inner radius 2.2 m, knee high) with one slot open; the part
    // "gap" closes it, the brick "core" goes to the centre (lower id: the tied heuristic tries it
    // first). A robot drives in to place the core; every robot must end outside: one that backs
    // off further in after the core while the other closes the gap, or that places the gap from
    // inside, is shut in for good. Alone and with two robots.
    constexpr int kSlots = 13;
    constexpr double kInner = 2.2, kThick = 0.15, kHigh = 0.25;
    const double step = 2.0 * M_PI / kSlots, chord = 2.0 * kInner * std::sin(0.5 * step);
    const auto slotPose = [&](int j) {
        const double mid = (j + 0.5) * step, r = kInner * std::cos(0.5 * step) + 0.5 * kThick;
        return at(r * std::cos(mid), r * std::sin(mid), 0.5 * kHigh, mid - 0.5 * M_PI);
    };
    Problem problem;
    problem.name = "enclosure";
    const Eigen::Vector3d segment(chord, kThick, kHigh);
    const Part core = boxPart("core", 0, Eigen::Vector3d(0.4, 0.25, 0.15), at(0.0, 0.0, 0.075), at(3.4, -1.0, 0.075));
    const Part gap = boxPart("gap", 1, segment, slotPose(0), at(3.4, 1.6, 0.5 * kHigh));
    problem.building.name = "enclosure";
    problem.building.parts = {core, gap};
    for (int j = 1; j < kSlots; ++j)
        problem.statics.push_back(staticBox("ring_" + std::to_string(j), segment, slotPose(j)));
    problem.robots.push_back(mobileManipulator("mm1", 3.6, 0.3, M_PI));

    const double outer = kInner + kThick;
    int runs = 0;
    for (unsigned int seed : {1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u})
    {
        if (seed == 5u)
            problem.robots.push_back(mobileManipulator("mm2", 3.2, -2.2, 0.5 * M_PI));
        PlannerOptions options;
        options.seed = seed;
        options.budgets.timeLimit = 120.0;
        const PlanResult result = plan(problem, options);
        printMetrics("enclosure", result);
        ASSERT_TRUE(result.solved()) << "seed " << seed << ": " << describe(result);
        EXPECT_EQ(result.plan.placementOrder, (std::vector<std::size_t>{0, 1})) << "seed " << seed;
        for (std::size_t r = 0; r < problem.robots.size(); ++r)
        {
            const Eigen::VectorXd &last = result.plan.robotTrajectories[r].positions.back();
            EXPECT_GT(std::hypot(last[0], last[1]), outer)
                << "seed " << seed << ": " << problem.robots[r].name << " ends inside the ring at (" << last[0] << ", "
                << last[1] << ")";
        }
        ++runs;
    }
    EXPECT_EQ(runs, 8);
}

namespace
{
    /** A post stands on the floor, which the crane's hook never reaches; its goal is on a 2 m
        stand, above anything the mobile manipulator reaches. Only arm -> crane in the air works:
        the arm holds a side, the crane takes the top (a flat brick could not be handed over: the
        crane only takes top faces and the arm only reaches a brick on the floor from the top). */
    Problem craneHandover()
    {
        Problem problem;
        problem.name = "handover";
        const Part post = boxPart("post", 0, Eigen::Vector3d(0.2, 0.2, 0.6), at(0.0, 2.5, 2.3, 0.4), at(1.5, 0.0, 0.3));
        problem.building.name = "handover";
        problem.building.parts = {post};
        problem.statics.push_back(wall("stand", Eigen::Vector3d(0.6, 0.6, 2.0), Eigen::Vector3d(0.0, 2.5, 1.0)));
        problem.robots.push_back(mobileManipulator("mm1", 2.5, -1.0, 3.1416));
        problem.robots.push_back(makeRobot("crane", "tower_crane", at(-1.5, 0.5, 0.0)));
        return problem;
    }
}  // namespace

TEST(Planner, HandoverArmToCraneWhenNeitherCanAlone)
{
    PlannerOptions options;
    options.seed = 4;
    options.budgets.timeLimit = 300.0;
    const PlanResult result = plan(craneHandover(), options);
    printMetrics("handover", result);
    ASSERT_TRUE(result.solved()) << describe(result);
    // The schedule: the arm picks and gives, the crane takes at the same time and places.
    double give = -1.0, take = -2.0;
    bool cranePlaced = false;
    for (const TaskRecord &t : result.plan.tasks)
    {
        if (t.kind == keyframes::TaskKind::HandoverGive)
        {
            EXPECT_EQ(t.robot, 0u);
            give = t.end;
        }
        if (t.kind == keyframes::TaskKind::HandoverTake)
        {
            EXPECT_EQ(t.robot, 1u);
            take = t.end;
        }
        cranePlaced = cranePlaced || (t.kind == keyframes::TaskKind::Place && t.robot == 1u);
    }
    EXPECT_DOUBLE_EQ(give, take);
    EXPECT_TRUE(cranePlaced);
    // Single-robot choices were rejected before any motion was planned: by the reach bounds
    // (the planner's workspace check, the keyframe solver's face pre-check) or, for the crane
    // whose hook (>= 0.8 m) passes the workspace bound of the post's top (0.6 m), by its keyframe
    // search; those failures are what made the planner try handovers at all.
    bool singleTried = false;
    for (const InfeasibleChoice &c : result.infeasible)
    {
        if (c.sequence.find('|') == std::string::npos)
        {
            singleTried = true;
            EXPECT_TRUE(c.stage == "reach" || c.stage == "keyframes") << c.sequence << ": " << c.stage;
        }
    }
    EXPECT_TRUE(singleTried);
}

TEST(Planner, HandoverTowerSceneIsBuiltWithCraneHandovers)
{
    // The paper's crane experiment (Sec. V-D), the built-in scene as `stamp plan handover_tower`
    // runs it: three arms on bases reach the blocks on the floor but not the top levels, the crane
    // reaches the top but not the floor. Before c03343e seed 1 took 332 s and seed 2 hit the
    // 600 s limit: every give solved for a time too early for the slow crane was thrown away
    // (now kept until the search asks later), and the arms' solves at the top levels ran 30
    // restarts each (now 3). The limit only bounds a regression; here it takes ~15 s.
    PlannerOptions options;
    options.seed = 4;
    options.budgets.timeLimit = 400.0;
    const auto [problem, result] = planBuiltinScene("handover_tower", options, "handover_tower");
    ASSERT_TRUE(result.solved()) << describe(result);
    ASSERT_TRUE(result.validation.ok);
    std::size_t crane = problem.robots.size();
    for (std::size_t r = 0; r < problem.robots.size(); ++r)
        if (problem.robots[r].name == "crane")
            crane = r;
    ASSERT_LT(crane, problem.robots.size());
    std::size_t takes = 0;
    for (const TaskRecord &t : result.plan.tasks)
    {
        if (t.kind == keyframes::TaskKind::HandoverTake)
        {
            EXPECT_EQ(t.robot, crane);
            ++takes;
        }
        // No arm places above its reach (its tool, pointing down, ends below 1.35 m).
        if (t.kind == keyframes::TaskKind::Place &&
            problem.building.parts[t.part].X_world_goal.translation().z() > 1.35)
        {
            EXPECT_EQ(t.robot, crane) << problem.building.parts[t.part].name;
        }
        // The crane's hook never reaches the floor: it picks nothing there.
        if (t.kind == keyframes::TaskKind::Pick)
        {
            EXPECT_NE(t.robot, crane);
        }
    }
    EXPECT_GE(takes, 3u);
}

TEST(Planner, FixedTimeBaselineHandsOverOnItsGrid)
{
    // The baseline's handover: give and take at one time of the period's grid, and the giver's
    // hold until then checked like any motion (the validator passes the plan).
    PlannerOptions options;
    options.timing = SwitchTiming::FixedPeriod;
    options.fixedPeriod = 2.0;
    options.budgets.timeLimit = 300.0;
    for (const std::uint64_t seed : {4u, 5u})
    {
        options.seed = seed;
        const PlanResult result = plan(craneHandover(), options);
        printMetrics("handover fixed-time", result);
        ASSERT_TRUE(result.solved()) << describe(result);
        double give = -1.0, take = -2.0, giveStart = 0.0;
        std::size_t giver = 0;
        for (const TaskRecord &t : result.plan.tasks)
        {
            const double k = t.end / options.fixedPeriod;
            EXPECT_NEAR(k, std::round(k), 1e-6) << keyframes::toString(t.kind) << " at " << t.end;
            if (t.kind == keyframes::TaskKind::HandoverGive)
            {
                give = t.end;
                giveStart = t.start;
                giver = t.robot;
            }
            if (t.kind == keyframes::TaskKind::HandoverTake)
                take = t.end;
        }
        EXPECT_DOUBLE_EQ(give, take);
        // The take is at the give's own grid time when the taker makes it: the giver is still
        // moving half a period before (it does not wait a whole period at every handover).
        ASSERT_LT(giver, result.plan.robotTrajectories.size());
        ASSERT_GT(take - giveStart, 0.5 * options.fixedPeriod);
        Eigen::VectorXd before, at;
        scene::interpolate(result.plan.robotTrajectories[giver], take - 0.5 * options.fixedPeriod, before);
        scene::interpolate(result.plan.robotTrajectories[giver], take, at);
        EXPECT_GT((at - before).cwiseAbs().maxCoeff(), 1e-3) << "seed " << seed;
    }
}

TEST(Planner, FixedTimeBaselineStacksTheTwoArmBoxes)
{
    // The built-in two_arm_stack scene with the baseline: every switch on the period's grid. Each
    // grid time gets its own keyframe solves (before, three failed place solves at the first grid
    // time, the other arm still beside the stack, ended the search and the scene was infeasible
    // at every period).
    PlannerOptions options;
    options.timing = SwitchTiming::FixedPeriod;
    options.fixedPeriod = 2.0;
    options.seed = 1;
    options.budgets.timeLimit = 300.0;
    const PlanResult result = planBuiltinScene("two_arm_stack", options, "two_arm_stack fixed-time").result;
    ASSERT_TRUE(result.solved()) << describe(result);
    ASSERT_TRUE(result.validation.ok);
    std::set<std::size_t> placers;
    for (const TaskRecord &t : result.plan.tasks)
    {
        const double k = t.end / options.fixedPeriod;
        EXPECT_NEAR(k, std::round(k), 1e-6) << keyframes::toString(t.kind) << " at " << t.end;
        if (t.kind == keyframes::TaskKind::Place)
            placers.insert(t.robot);
    }
    EXPECT_EQ(placers.size(), 2u);  // both arms stack
}

TEST(Planner, TheRobotNearerThePartIsOfferedItFirst)
{
    // Two robots free at t = 0; the brick lies beside mm2, mm1 is 5 m away. By arrival and by
    // readiness (the default; the brick can be picked at once) mm2 takes it; by availability
    // alone (Eq. 7) the tie goes to the first robot.
    Problem problem = brickBesideTheSecondRobot();
    for (const RobotOrder order : {RobotOrder::Readiness, RobotOrder::Arrival, RobotOrder::Availability})
    {
        PlannerOptions options;
        options.seed = 3;
        options.robotOrder = order;
        const PlanResult result = plan(problem, options);
        ASSERT_TRUE(result.solved()) << toString(order) << ": " << describe(result);
        ASSERT_FALSE(result.plan.tasks.empty());
        EXPECT_EQ(result.plan.tasks.front().robot, order == RobotOrder::Availability ? 0u : 1u) << toString(order);
        EXPECT_TRUE(result.infeasible.empty()) << toString(order) << ": " << describe(result);
    }
    EXPECT_EQ(parseRobotOrder("availability"), RobotOrder::Availability);
    EXPECT_EQ(parseRobotOrder("arrival"), RobotOrder::Arrival);
    EXPECT_EQ(parseRobotOrder("readiness"), RobotOrder::Readiness);
    EXPECT_STREQ(toString(RobotOrder::Readiness), "readiness");
    EXPECT_THROW(parseRobotOrder("nearest"), std::invalid_argument);
}

TEST(Planner, CancelFlagAndTimeLimitEndTheSolveCleanly)
{
    // Cancelled from the progress callback once the first part is placed: the solve stops at the
    // next check and reports what it has, without a plan claiming success.
    std::atomic<bool> cancel{false};
    PlannerOptions options;
    options.seed = 3;
    options.cancel = &cancel;
    std::vector<std::size_t> placedSeen;
    options.progress = [&](const PlannerProgress &p) {
        placedSeen.push_back(p.partsPlaced);
        EXPECT_EQ(p.partsTotal, 6u);
        if (p.partsPlaced >= 1)
            cancel = true;
    };
    const PlanResult cancelled = plan(smallWall(2), options);
    EXPECT_EQ(cancelled.status, PlanStatus::Cancelled) << describe(cancelled);
    EXPECT_GE(cancelled.plan.placementOrder.size(), 1u);
    EXPECT_LT(cancelled.plan.placementOrder.size(), 6u);
    ASSERT_FALSE(placedSeen.empty());

    // A time limit far too short for six bricks: TimeLimit, with the reason in the message.
    PlannerOptions hurried;
    hurried.budgets.timeLimit = 0.05;
    const PlanResult late = plan(smallWall(2), hurried);
    EXPECT_EQ(late.status, PlanStatus::TimeLimit) << describe(late);
    EXPECT_NE(late.message.find("time limit"), std::string::npos) << late.message;
    EXPECT_LT(late.plan.metrics.totalSeconds, 5.0);
}

TEST(Planner, TenRobotsShoulderToShoulderAroundATowerNeedNoRetries)
{
    // The tower scene's first four slabs with ten mobile manipulators on a 1.5 m ring (0.94 m
    // apart, bases 0.5 m wide), the supply from 3 m. Each slab goes to the robot free first, so
    // every place comes right after the previous robot's place, while it still retracts from
    // where the next slab goes, and robots that are done park among the others. Planned
    // without waiting for the goal to be free and without parking off other robots' homes,
    // 32 of 36 subproblems failed here (142 000 ST-RRT iterations); now none do.
    SceneOverrides overrides;
    overrides.robots = 10;
    overrides.parts = 4;
    Problem problem = loadSceneFile(resolveScenePath("tower"), overrides);
    ASSERT_EQ(problem.robots.size(), 10u);
    for (std::size_t i = 0; i < problem.robots.size(); ++i)
    {
        const double a = 2.0 * M_PI * static_cast<double>(i) / 10.0;
        RobotSetup &robot = problem.robots[i];
        robot.q_initial[0] = 1.5 * std::cos(a);
        robot.q_initial[1] = 1.5 * std::sin(a);
        robot.q_initial[2] = std::remainder(a + M_PI, 2.0 * M_PI);
        robot.standby = false;  // all ten work (the scene's ring holds six)
    }
    PlannerOptions options;
    options.seed = 1;
    options.budgets.timeLimit = 240.0;
    const PlanResult result = plan(problem, options);
    printMetrics("tower4 x10 tight ring", result);
    ASSERT_TRUE(result.solved()) << describe(result);
    EXPECT_LE(result.plan.metrics.subproblemsInfeasible, 1) << describe(result);
    EXPECT_LT(result.plan.metrics.plannerIterations, 40000);
}

TEST(Planner, EveryDocumentedOptionRangeIsCheckedInOnePlace)
{
    EXPECT_NO_THROW(checkOptions(PlannerOptions{}));
    const double nan = std::numeric_limits<double>::quiet_NaN();
    using DoubleField = double &(*)(PlannerOptions &);
    const std::vector<std::pair<DoubleField, std::vector<double>>> doubles = {
        {[](PlannerOptions &options) -> double & { return options.budgets.timeLimit; }, {0.0, -1.0, nan}},
        {[](PlannerOptions &options) -> double & { return options.fixedPeriod; }, {0.09, 61.0, nan}},
        {[](PlannerOptions &options) -> double & { return options.search.rangeScale; }, {0.0, 1.01, nan}},
        {[](PlannerOptions &options) -> double & { return options.search.yawSampleMargin; }, {-0.1, 3.2, nan}},
        {[](PlannerOptions &options) -> double & { return options.search.segmentHorizon; }, {0.5, 2e4, nan}},
        {[](PlannerOptions &options) -> double & { return options.search.waitLead; }, {-1.0, 61.0, nan}},
        {[](PlannerOptions &options) -> double & { return options.search.arrivalImprovement; }, {-0.1, 10.5, nan}},
        {[](PlannerOptions &options) -> double & { return options.search.moveArrivalImprovement; }, {-0.1, 10.5, nan}},
        {[](PlannerOptions &options) -> double & { return options.search.collisionResolution; }, {9e-4, 0.11, nan}},
        {[](PlannerOptions &options) -> double & { return options.search.timeResolution; }, {9e-4, 0.6, nan}},
        {[](PlannerOptions &options) -> double & { return options.search.baseRegionMargin; }, {0.4, 21.0, nan}},
        {[](PlannerOptions &options) -> double & { return options.parking.leaveDistance; }, {-0.1, 5.1, nan}},
        {[](PlannerOptions &options) -> double & { return options.parking.clearRadius; }, {-0.1, 10.1, nan}},
    };
    for (const auto &[field, bad] : doubles)
        for (const double value : bad)
        {
            PlannerOptions options;
            field(options) = value;
            EXPECT_THROW(checkOptions(options), std::invalid_argument) << value;
        }
    using CountField = unsigned int &(*)(PlannerOptions &);
    const std::vector<std::pair<CountField, std::vector<unsigned int>>> counts = {
        {[](PlannerOptions &options) -> unsigned int & { return options.budgets.segmentIterations; }, {99, 10000001}},
        {[](PlannerOptions &options) -> unsigned int & { return options.budgets.moveIterations; }, {99, 10000001}},
        {[](PlannerOptions &options) -> unsigned int & { return options.budgets.goalSolvesPerSegment; }, {0, 101}},
        {[](PlannerOptions &options) -> unsigned int & { return options.budgets.goalFailuresPerSegment; }, {0, 101}},
        {[](PlannerOptions &options) -> unsigned int & { return options.budgets.attemptsPerChoice; }, {0, 21}},
        {[](PlannerOptions &options) -> unsigned int & { return options.budgets.maxRevisits; }, {11}},
        {[](PlannerOptions &options) -> unsigned int & { return options.budgets.maxBacktracks; }, {1001}},
        {[](PlannerOptions &options) -> unsigned int & { return options.threads; }, {65}},
    };
    for (const auto &[field, bad] : counts)
        for (const unsigned int value : bad)
        {
            PlannerOptions options;
            field(options) = value;
            EXPECT_THROW(checkOptions(options), std::invalid_argument) << value;
        }
    // Every range of the table is exercised above, and each row reads its own field.
    EXPECT_EQ(optionRanges().size(), doubles.size() + counts.size());
    for (const OptionRange &range : optionRanges())
    {
        PlannerOptions options;
        EXPECT_TRUE(range.contains(range.value(options))) << range.option << ": its default";
    }
    EXPECT_EQ(optionRange("search.rangeScale").rule(), "in (0, 1]");
    EXPECT_EQ(optionRange("budgets.timeLimit").rule(), "> 0 s");
    EXPECT_THROW(optionRange("search.noSuchOption"), std::out_of_range);
    // The message names the option, its range and the value.
    PlannerOptions options;
    options.search.waitLead = 99.0;
    try
    {
        checkOptions(options);
        ADD_FAILURE() << "waitLead 99 accepted";
    }
    catch (const OptionError &e)
    {
        EXPECT_NE(std::string(e.what()).find("PlannerOptions::search.waitLead must be in [0, 60] s, got 99"),
                  std::string::npos)
            << e.what();
        EXPECT_EQ(std::string(e.range().option), "search.waitLead");
        EXPECT_EQ(e.value(), 99.0);
    }
}

namespace
{
    /** Part pairs of a plan's final state whose true shapes overlap or touch (within 1e-4 m). */
    std::set<std::pair<std::size_t, std::size_t>> touchingAtTheEnd(const Problem &problem, const Plan &plan)
    {
        scene::CollisionWorld world;
        std::vector<scene::BodyId> bodies;
        for (std::size_t p = 0; p < problem.building.parts.size(); ++p)
        {
            scene::PlacedShape shape;
            shape.shape = problem.building.parts[p].shape;
            const scene::GroupId group = world.addGroup("part" + std::to_string(p), scene::BodyKind::Part);
            bodies.push_back(
                world.addBody(group, problem.building.parts[p].name, {shape}, plan.partPhases[p].back().X_world_part));
        }
        std::set<std::pair<std::size_t, std::size_t>> touching;
        for (std::size_t a = 0; a < bodies.size(); ++a)
            for (std::size_t b = a + 1; b < bodies.size(); ++b)
                if (world.distance(bodies[a], bodies[b]).distance < 1e-4)
                    touching.insert({a, b});
        return touching;
    }
}  // namespace

TEST(Planner, RunningBondBrickTouchesOnlyItsDesignedNeighbours)
{
    // Tracker issue 29: parts are checked in their true shapes; only the contacts the building
    // designs may touch (with the contact tolerance, near their goals). The first course and
    // two bricks of the second, in running bond: brick_1_1 rests on brick_0_1 and brick_0_2
    // and sits beside brick_1_0; it must touch those and nothing else.
    Problem problem = smallWall(2);
    problem.name = "wall8";
    problem.building = firstParts(makeWall(), 8, 2.2);
    const std::size_t brick = 7;
    ASSERT_EQ(problem.building.parts[brick].name, "brick_1_1");
    std::set<std::size_t> designed;
    for (const DesignedContact &d : designedContacts(problem))
        if (d.where == DesignedContact::Where::Goal && d.otherPart >= 0 &&
            (d.part == brick || static_cast<std::size_t>(d.otherPart) == brick))
            designed.insert(d.part == brick ? static_cast<std::size_t>(d.otherPart) : d.part);
    EXPECT_EQ(designed, (std::set<std::size_t>{1, 2, 6}));
    // No designed contact with the ground for a brick of the second course.
    for (const DesignedContact &d : designedContacts(problem))
        EXPECT_FALSE(d.part == brick && d.otherPart < 0 && d.where == DesignedContact::Where::Goal);

    PlannerOptions options;
    options.seed = 2;
    options.budgets.timeLimit = 240.0;
    const PlanResult result = plan(problem, options);
    printMetrics("wall8 x2", result);
    ASSERT_TRUE(result.solved()) << describe(result);
    // The planner's own validation passed; a 10x finer step finds nothing it missed.
    ValidationOptions fine;
    fine.timeStep = 0.1 * ValidationOptions{}.timeStep;
    const ValidationReport finer = validatePlan(problem, result.plan, fine);
    EXPECT_TRUE(finer.ok) << finer.summary();
    // At the end brick_1_1 touches exactly its designed neighbours, and every touching pair of
    // the wall is a designed one.
    std::set<std::size_t> touchesBrick;
    const std::vector<DesignedContact> contacts = designedContacts(problem);
    for (const auto &[a, b] : touchingAtTheEnd(problem, result.plan))
    {
        const bool isDesigned =
            std::any_of(contacts.begin(), contacts.end(), [&, a = a, b = b](const DesignedContact &d) {
                return d.where == DesignedContact::Where::Goal && d.part == a && d.otherPart == static_cast<int>(b);
            });
        EXPECT_TRUE(isDesigned) << problem.building.parts[a].name << " / " << problem.building.parts[b].name;
        if (a == brick || b == brick)
            touchesBrick.insert(a == brick ? b : a);
    }
    EXPECT_EQ(touchesBrick, designed);
}

TEST(Planner, TwoArmStackValidAtATenTimesFinerStep)
{
    // A small plan of two arms with two-finger grippers, handovers-free stacking in one tower:
    // whatever the default sweep calls valid stays valid at a tenth of its step.
    PlannerOptions options;
    options.seed = 1;
    options.budgets.timeLimit = 240.0;
    const ScenePlan run = planBuiltinScene("two_arm_stack", options, "two_arm_stack");
    ASSERT_TRUE(run.result.solved()) << describe(run.result);
    ValidationOptions fine;
    fine.timeStep = 0.1 * ValidationOptions{}.timeStep;
    const ValidationReport finer = validatePlan(run.problem, run.result.plan, fine);
    EXPECT_TRUE(finer.ok) << finer.summary();
    EXPECT_GT(finer.timesChecked, run.result.validation.timesChecked);
}
