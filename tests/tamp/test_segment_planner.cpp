// SPDX-License-Identifier: BSD-3-Clause
// SegmentPlanner::sceneClearAt, the check of the times a subproblem adds (its waypoints and phase
// starts) for every pair of bodies, as the independent validator samples them.
#include "SegmentPlanner.h"

#include <stamp/scene/Scene.h>
#include <stamp/tamp/Planner.h>

#include <gtest/gtest.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <algorithm>
#include <cmath>
#include <cstdint>

#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

using namespace stamp;

namespace
{
    Eigen::Isometry3d at(double x, double y)
    {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = Eigen::Vector3d(x, y, 0.0);
        return X;
    }

    /** Mobile manipulators at home: "waiting" at the origin, "driving" from x = 2 through it to
        x = -1 during [1, 3] s (1.5 m/s; bases 0.5 m wide, the arms reach out: in contact from
        between t = 1.9 and 2.3 s on), optionally "far" at x = 10 first. */
    struct DriveThrough
    {
        std::shared_ptr<const scene::RobotModel> model =
            scene::RobotModel::loadFile(std::string(STAMP_RESOURCE_DIR) + "/robots/mobile_manipulator.urdf");
        Eigen::VectorXd home = model->home();
        scene::Scene scene;
        std::size_t waiting{0}, driver{0};

        explicit DriveThrough(bool farRobot)
        {
            if (farRobot)
                scene.addRobot(scene::RobotInstance("far", model, at(10.0, 0.0)), home);
            waiting = scene.addRobot(scene::RobotInstance("waiting", model, at(0.0, 0.0)), home);
            driver = scene.addRobot(scene::RobotInstance("driving", model, at(2.0, 0.0)), home);
            const int baseX = model->variableIndex("base_x");
            if (baseX < 0)
                throw std::runtime_error("mobile_manipulator has no base_x");
            Eigen::VectorXd end = home;
            end[baseX] = -3.0;
            scene.timeline().appendTrajectory(driver, {1.0, 3.0}, {home, end});
        }

        /** The waiting robot's goal: 3 m away along y, reached within [tLo, tHi], 8000 iterations. */
        tamp::detail::SegmentGoal goalAway(double tLo, double tHi) const
        {
            const int baseY = model->variableIndex("base_y");
            if (baseY < 0)
                throw std::runtime_error("mobile_manipulator has no base_y");
            tamp::detail::SegmentGoal goal;
            goal.tLo = tLo;
            goal.tHi = tHi;
            Eigen::VectorXd away = home;
            away[baseY] = 3.0;
            goal.configuration = away;
            goal.workPoints = {Eigen::Vector3d(0.0, 3.0, 0.0)};
            goal.iterationBudget = 8000;
            return goal;
        }
    };
}  // namespace

TEST(SegmentPlanner, SceneClearAtChecksEveryPairAtTheGivenTimes)
{
    // Robot 0 far away; robot 1 waits at the origin; robot 2 drives through it (in contact
    // around t = 2.3). The contact involves neither robot 0 nor any robot being planned: only a
    // check of all robots sees it.
    DriveThrough world(true);
    scene::Scene &scene = world.scene;

    tamp::PlannerOptions options;
    tamp::detail::SegmentPlanner segments(scene, options);
    std::string why;
    EXPECT_TRUE(segments.sceneClearAt({0.0, 0.5, 1.5, 1.9, 2.8, 4.0}, &why)) << why;
    EXPECT_TRUE(why.empty());
    EXPECT_FALSE(segments.sceneClearAt({0.5, 1.5, 2.3, 4.0}, &why));
    EXPECT_NE(why.find("t = 2.3"), std::string::npos) << why;
    EXPECT_NE(why.find("base_link"), std::string::npos) << why;
    // Only the given times count: a contact between them is not this check's business.
    EXPECT_TRUE(segments.sceneClearAt({1.9, 2.8}));
}

TEST(SegmentPlanner, AStartThatIsRunIntoGivesUpEarly)
{
    // The driving robot passes at 1.5 m/s through where the waiting one stands (contact from about
    // t = 2 s); planned from t = 1.95, the waiting robot (at most 1 m/s per base axis) cannot get
    // out of the way in time whatever it does: no motion from its start is valid. (From t = 1.85
    // it can: fleeing ahead of the driver and sideways, turning, which the search found once it
    // sampled yaw near the start.) The search says so after a few hundred iterations instead of
    // spending its budget (measured at wall m = 10: 15k iterations).
    DriveThrough world(false);
    scene::Scene &scene = world.scene;
    const Eigen::VectorXd &home = world.home;
    const std::size_t waiting = world.waiting;

    tamp::PlannerOptions options;
    tamp::detail::SegmentPlanner segments(scene, options);
    tamp::detail::SegmentGoal goal = world.goalAway(1.95, std::numeric_limits<double>::infinity());
    const double keyframeSeconds = 0.0;
    const tamp::detail::SegmentResult hemmed =
        segments.plan(waiting, home, 1.95, goal, 7, keyframeSeconds, [] { return false; });
    EXPECT_FALSE(hemmed.ok);
    EXPECT_NE(hemmed.failure.find("hemmed in at the start"), std::string::npos) << hemmed.failure;
    EXPECT_LT(hemmed.stats.iterations, 1000) << hemmed.failure;

    // Planned from t = 0.5 instead, it has time to drive off first.
    goal.tLo = 0.5;
    const tamp::detail::SegmentResult escaped =
        segments.plan(waiting, home, 0.5, goal, 7, keyframeSeconds, [] { return false; });
    EXPECT_TRUE(escaped.ok) << escaped.failure;
}

TEST(SegmentPlanner, AStartThatCannotMoveWithNoValidGoalGivesUpEarly)
{
    // Nothing runs into the waiting robot (planned from t = 0, the driver comes at t = 2 s), but
    // the goal, 3 m away, must be reached by t = 0.05: no motion from the start fits into the time
    // left, and no goal sample is reachable in time. Without a goal to connect to either, the
    // search ends after a few hundred iterations instead of spending its budget.
    DriveThrough world(false);
    tamp::PlannerOptions options;
    tamp::detail::SegmentPlanner segments(world.scene, options);
    const tamp::detail::SegmentGoal goal = world.goalAway(0.0, 0.05);
    const double keyframeSeconds = 0.0;
    const tamp::detail::SegmentResult stuck =
        segments.plan(world.waiting, world.home, 0.0, goal, 7, keyframeSeconds, [] { return false; });
    EXPECT_FALSE(stuck.ok);
    EXPECT_NE(stuck.failure.find("and no valid goal"), std::string::npos) << stuck.failure;
    EXPECT_LT(stuck.stats.iterations, 2000) << stuck.failure;
}

TEST(SegmentPlanner, HoldClearUntilFindsWhenCommittedMotionRunsIntoAHold)
{
    // The waiting robot holding still at home is run into by the driver (contact from between
    // t = 1.9 and 2.3 s on): a handover's giver holding so until the take must hand over before.
    DriveThrough world(false);
    tamp::PlannerOptions options;
    tamp::detail::SegmentPlanner segments(world.scene, options);
    const double inf = std::numeric_limits<double>::infinity();
    const double runInto = segments.holdClearUntil(world.waiting, world.home, 0.0, inf);
    EXPECT_GT(runInto, 1.85);
    EXPECT_LT(runInto, 2.35);
    // On the validator's grid from tFrom on.
    const double step = options.validation.timeStep;
    EXPECT_NEAR(std::remainder(runInto, step), 0.0, 1e-9);
    // Only [tFrom, tUntil] counts: a wait ending before the contact, or starting after the driver
    // has passed, is clear.
    EXPECT_EQ(segments.holdClearUntil(world.waiting, world.home, 0.0, 1.8), inf);
    EXPECT_EQ(segments.holdClearUntil(world.waiting, world.home, 3.1, inf), inf);
    // The same hold, checked densely as the planner commits a giver's wait, fails there too.
    scene::Trajectory hold;
    hold.times = {0.0, 2.5};
    hold.positions = {world.home, world.home};
    std::string why;
    EXPECT_FALSE(segments.trajectoryValid(world.waiting, hold, &why, false));
    EXPECT_NE(why.find("collision at t = "), std::string::npos) << why;
}

TEST(SegmentPlanner, APartLaidIsCheckedAgainstMotionPassingBetweenTheSamples)
{
    // A brick rests at (-2.5, 0); the driver's base sweeps from x = 2 to x = -3 within
    // [1, 1.004] s, through the brick, and is clear of it at every sample of the validator's
    // grid and at both of its waypoints: only a check certified between the samples (the
    // others' motion bound over each interval) sees it. Laid after the drive, it rests clear.
    scene::Scene scene;
    std::shared_ptr<const scene::RobotModel> model =
        scene::RobotModel::loadFile(std::string(STAMP_RESOURCE_DIR) + "/robots/mobile_manipulator.urdf");
    const Eigen::VectorXd home = model->home();
    const std::size_t driver = scene.addRobot(scene::RobotInstance("driving", model, at(2.0, 0.0)), home);
    const std::size_t brick =
        scene.addPart("brick", {scene::PlacedShape{scene::Shape::box({0.2, 0.2, 0.1}), Eigen::Isometry3d::Identity()}},
                      at(-2.5, 0.0) * Eigen::Translation3d(0.0, 0.0, 0.05));
    Eigen::VectorXd end = home;
    end[model->variableIndex("base_x")] = -5.0;
    scene.timeline().appendTrajectory(driver, {1.0, 1.004}, {home, end});
    tamp::PlannerOptions options;
    tamp::detail::SegmentPlanner segments(scene, options);
    ASSERT_GT(options.validation.timeStep, 0.004);
    for (const double t : {0.0, 0.5, 1.0, 1.004, 1.01, 2.0})
    {
        scene.setTime(t);
        EXPECT_FALSE(scene.world().inCollision(scene.partGroup(brick), options.search.clearance)) << t;
    }
    EXPECT_FALSE(segments.partRestsClear(brick, 0.5));
    EXPECT_TRUE(segments.partRestsClear(brick, 1.01));  // laid after the drive
}

TEST(SegmentPlanner, HoldClearFromFindsTheEarliestArrivalToStayAt)
{
    // The waiting robot's home is passed by the driver (contact from between t = 1.9 and 2.3 s
    // on, clear again by t = 3.1): a robot arriving there to stay must come after the last contact.
    DriveThrough world(false);
    tamp::PlannerOptions options;
    tamp::detail::SegmentPlanner segments(world.scene, options);
    const double from = segments.holdClearFrom(world.waiting, world.home, 0.0);
    EXPECT_GT(from, 2.3);
    EXPECT_LE(from, 3.1);
    // Just after the last contact: touching a moment before it, clear from it on, as densely as
    // trajectoryValid() checks a hold.
    // The hold check is certified between its times (the driver may not move farther than it is
    // away), so the arrival is at most a step or two after the contact itself.
    const double step = segments.gridStep();
    bool touched = false;
    for (double t = from - 2.0 * step; t < from; t += 0.05 * step)
        touched = touched || world.scene.robotInCollisionAt(world.waiting, world.home, t, options.search.clearance);
    EXPECT_TRUE(touched);
    scene::Trajectory arrive;
    arrive.times = {from};
    arrive.positions = {world.home};
    EXPECT_TRUE(segments.trajectoryValid(world.waiting, arrive));
    arrive.times = {from - 2.0 * step};
    EXPECT_FALSE(segments.trajectoryValid(world.waiting, arrive));
    // From a time after the pass, nothing comes: that time itself.
    EXPECT_EQ(segments.holdClearFrom(world.waiting, world.home, 3.2), 3.2);
    // Where the driver comes to rest (world x = -1) is blocked for good, and the contact named.
    Eigen::VectorXd atRest = world.home;
    atRest[world.model->variableIndex("base_x")] = -1.0;
    std::string why;
    EXPECT_EQ(segments.holdClearFrom(world.waiting, atRest, 0.0, &why), std::numeric_limits<double>::infinity());
    EXPECT_NE(why.find("touches"), std::string::npos) << why;
}

TEST(SegmentPlanner, AMoveToAPlaceRunIntoArrivesAfterItOrFailsAtOnce)
{
    // The waiting robot, free from t = 0, goes to world x = 1, on the driver's way (it passes
    // there at about t = 1.7 s): arriving at the shortest travel time (1 s) it would be run
    // into, a failure only the dense re-check of the hold would find after a whole search.
    DriveThrough world(false);
    tamp::PlannerOptions options;
    tamp::detail::SegmentPlanner segments(world.scene, options);
    Eigen::VectorXd onTheWay = world.home;
    onTheWay[world.model->variableIndex("base_x")] = 1.0;
    tamp::detail::SegmentGoal goal;
    goal.tLo = 0.0;
    goal.tHi = std::numeric_limits<double>::infinity();
    goal.configuration = onTheWay;
    goal.workPoints = {Eigen::Vector3d(1.0, 0.0, 0.0)};
    goal.iterationBudget = 8000;
    const double clearFrom = segments.holdClearFrom(world.waiting, onTheWay, 0.0);
    ASSERT_GT(clearFrom, 1.5);
    ASSERT_TRUE(std::isfinite(clearFrom));
    const double keyframeSeconds = 0.0;
    const auto never = [] { return false; };
    // (A search's path may still clip the driver between its own motion checks; the dense
    // re-check, certified between its times, then fails it: a few seeds, the first that holds.)
    tamp::detail::SegmentResult moved;
    for (std::uint32_t seed = 7; seed < 12 && !moved.ok; ++seed)
        moved = segments.plan(world.waiting, world.home, 0.0, goal, seed, keyframeSeconds, never);
    ASSERT_TRUE(moved.ok) << moved.failure;
    EXPECT_GE(moved.trajectory.times.back(), clearFrom);
    EXPECT_TRUE(segments.trajectoryValid(world.waiting, moved.trajectory));
    // A move that may not wait that long beyond its travel time fails at once.
    goal.maxHoldWait = 0.25;
    const tamp::detail::SegmentResult refused =
        segments.plan(world.waiting, world.home, 0.0, goal, 7, keyframeSeconds, never);
    EXPECT_FALSE(refused.ok);
    EXPECT_NE(refused.failure.find("too long a wait"), std::string::npos) << refused.failure;
    EXPECT_EQ(refused.stats.iterations, 0);
    // Nor is a goal window that closes before the pass searched.
    goal.maxHoldWait = std::numeric_limits<double>::infinity();
    goal.tHi = 1.5;
    const tamp::detail::SegmentResult late =
        segments.plan(world.waiting, world.home, 0.0, goal, 7, keyframeSeconds, never);
    EXPECT_FALSE(late.ok);
    EXPECT_NE(late.failure.find("after the goal window"), std::string::npos) << late.failure;
    EXPECT_EQ(late.stats.iterations, 0);
}

namespace
{
    /** The samplers with their RNG seeded the way STRRT seeds them (rng_ is protected). */
    struct SeededRealSampler : ompl::base::RealVectorStateSampler
    {
        SeededRealSampler(const ompl::base::StateSpace *space, std::uint32_t seed)
          : ompl::base::RealVectorStateSampler(space)
        {
            rng_.setLocalSeed(seed);
        }
    };
    struct SeededWindowedSampler : tamp::detail::WindowedJointSampler
    {
        SeededWindowedSampler(const ompl::base::StateSpace *space, unsigned int joint, double lo, double hi,
                              std::uint32_t seed)
          : tamp::detail::WindowedJointSampler(space, joint, lo, hi)
        {
            rng_.setLocalSeed(seed);
        }
    };

    std::shared_ptr<ompl::base::RealVectorStateSpace> boxSpace()
    {
        auto space = std::make_shared<ompl::base::RealVectorStateSpace>(4);
        ompl::base::RealVectorBounds bounds(4);
        const double lo[4] = {-3.0, -1.0, -2.0 * M_PI, 0.0}, hi[4] = {2.0, 4.0, 2.0 * M_PI, 0.5};
        for (unsigned int i = 0; i < 4; ++i)
        {
            bounds.setLow(i, lo[i]);
            bounds.setHigh(i, hi[i]);
        }
        space->setBounds(bounds);
        return space;
    }
}  // namespace

TEST(WindowedJointSampler, AWindowAsWideAsTheBoundsDrawsWhatOmplDraws)
{
    // The claim the planner's default rests on: with the whole joint range as the window, the
    // same seed gives OMPL's RealVectorStateSampler's samples exactly.
    const auto space = boxSpace();
    SeededRealSampler omplSampler(space.get(), 7);
    SeededWindowedSampler windowed(space.get(), 2, -2.0 * M_PI, 2.0 * M_PI, 7);
    ompl::base::ScopedState<ompl::base::RealVectorStateSpace> a(space), b(space);
    for (int k = 0; k < 200; ++k)
    {
        omplSampler.sampleUniform(a.get());
        windowed.sampleUniform(b.get());
        for (unsigned int i = 0; i < 4; ++i)
            ASSERT_EQ(a[i], b[i]) << "sample " << k << " joint " << i;
    }
}

TEST(WindowedJointSampler, TheWindowedJointStaysInItsWindowTheOthersInTheirBounds)
{
    const auto space = boxSpace();
    SeededWindowedSampler windowed(space.get(), 2, 0.4, 1.1, 3);
    ompl::base::ScopedState<ompl::base::RealVectorStateSpace> s(space), near(space);
    double yawMin = 10.0, yawMax = -10.0;
    for (int k = 0; k < 500; ++k)
    {
        windowed.sampleUniform(s.get());
        EXPECT_TRUE(space->satisfiesBounds(s.get()));
        yawMin = std::min(yawMin, s[2]);
        yawMax = std::max(yawMax, s[2]);
    }
    EXPECT_GE(yawMin, 0.4);
    EXPECT_LE(yawMax, 1.1);
    EXPECT_LT(yawMin, 0.5);  // the window is covered, not a point of it
    EXPECT_GT(yawMax, 1.0);
    // Near and Gaussian samples stay within the bounds (they ignore the window).
    for (unsigned int i = 0; i < 4; ++i)
        near[i] = space->getBounds().high[i];
    for (int k = 0; k < 100; ++k)
    {
        windowed.sampleUniformNear(s.get(), near.get(), 0.3);
        EXPECT_TRUE(space->satisfiesBounds(s.get()));
        windowed.sampleGaussian(s.get(), near.get(), 0.3);
        EXPECT_TRUE(space->satisfiesBounds(s.get()));
    }
    EXPECT_THROW(tamp::detail::WindowedJointSampler(space.get(), 4, 0.0, 1.0), std::invalid_argument);
    EXPECT_THROW(tamp::detail::WindowedJointSampler(space.get(), 1, 1.0, 0.0), std::invalid_argument);
}
