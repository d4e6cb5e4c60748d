// SPDX-License-Identifier: BSD-3-Clause
// Tests of ompl_st::SpaceTimePathSimplifier on hand-made paths of the "2d_door" demo problem:
// [0, 10]^2, vmax 1, start (0.5, 5), goal (9.5, 5); a wall x in [2.9, 3.1] whose door
// y in [4.5, 5.5] opens at t = 3; a disc of radius 0.5 at x = 6 moving up, y(t) = -1 + t.
#include <gtest/gtest.h>

#include <ompl/base/SpaceInformation.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <cmath>
#include <string>
#include <vector>

#include "ompl_st/SpaceTimeMotionValidator.h"
#include "ompl_st/SpaceTimePathSimplifier.h"
#include "problems/SpaceTimeDemoProblems.h"
#include "st_test_util.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;
using ompl_st::SpaceTimePathSimplifier;
using ompl_st::demo::DemoProblem;
using st_test::makePath;
using st_test::timeOf;

namespace
{
    using Waypoints = std::vector<std::vector<double>>;

    // Goes straight along y = 5. Waits at (2, 5) from 2 to 3.5 although leaving at ~1.83 would
    // do (reaching x = 2.9 right when the door opens), then waits at (5, 5) until 8 so that the
    // disc passes (it crosses y = 5 around t = 6).
    const Waypoints kWaitingPath = {{0.5, 5, 0.0}, {2.0, 5, 2.0}, {2.0, 5, 3.5}, {4.0, 5, 5.5},
                                    {5.0, 5, 6.5}, {5.0, 5, 8.0}, {9.5, 5, 12.5}};

    // A detour through (1.5, 8) and (7, 2): plenty of room for shortcuts.
    const Waypoints kZigZagPath = {{0.5, 5, 0.0}, {1.5, 8, 3.2},  {2.5, 5, 6.4}, {3.5, 5, 7.4},
                                   {5.0, 5, 8.9}, {7.0, 2, 12.6}, {9.5, 5, 16.6}};

    // Partial path that is (almost) as early as the door allows: at x = 2.5 by t = 2 at full speed,
    // waits until 2.65 and crosses x = 2.9 at t = 3.05, then on at full speed to (3.5, 5) at 3.65.
    // No path along y = 5 can be at x = 3.5 before 3 + 0.6 = 3.6.
    const Waypoints kDoorPath = {{0.5, 5, 0.0}, {2.5, 5, 2.0}, {2.5, 5, 2.65}, {3.5, 5, 3.65}};

    class SpaceTimePathSimplifierTest : public ::testing::Test
    {
    protected:
        void SetUp() override
        {
            ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
            p_ = ompl_st::demo::makeProblem("2d_door");
        }

        og::PathGeometric path(const Waypoints &w) const { return makePath(p_.si, w); }

        /** Ground truth for a possibly partial path (validatePath insists on ending at the goal). */
        std::string groundTruth(const og::PathGeometric &path) const
        {
            return st_test::checkPathDense(path, {1.0, 1.0}, p_.isFree, 1e-3);
        }

        void expectValidFullPath(const og::PathGeometric &path) const
        {
            const auto check = ompl_st::demo::validatePath(p_, path);
            EXPECT_TRUE(check.valid) << check.reason << "\n" << st_test::describe(*p_.space, path);
        }

        static void expectTimeMonotonic(const og::PathGeometric &path)
        {
            for (std::size_t i = 1; i < path.getStateCount(); ++i)
                EXPECT_LE(timeOf(path.getState(i - 1)), timeOf(path.getState(i))) << "at state " << i;
        }

        void expectPrefixKept(const og::PathGeometric &before, const og::PathGeometric &after, std::size_t k) const
        {
            ASSERT_GE(after.getStateCount(), k);
            for (std::size_t i = 0; i < k; ++i)
                EXPECT_TRUE(st_test::bitIdentical(*p_.space, before.getState(i), after.getState(i)))
                    << "fixed state " << i << " changed\n"
                    << st_test::describe(*p_.space, after);
        }

        void expectEndpointsKept(const og::PathGeometric &before, const og::PathGeometric &after) const
        {
            EXPECT_TRUE(st_test::bitIdentical(*p_.space, before.getState(0), after.getState(0)));
            EXPECT_TRUE(st_test::bitIdentical(*p_.space, before.getState(before.getStateCount() - 1),
                                              after.getState(after.getStateCount() - 1)));
        }

        double length(const og::PathGeometric &path) const { return st_test::spatialLength(*p_.space, path); }

        DemoProblem p_;
    };
}  // namespace

TEST_F(SpaceTimePathSimplifierTest, HandMadePathsAreValid)
{
    // Preconditions of the other tests: the hand-made paths are valid by ground truth and for the
    // simplifier's (the SpaceInformation's) checks.
    SpaceTimePathSimplifier simplifier(p_.si, 1);
    for (const Waypoints *w : {&kWaitingPath, &kZigZagPath})
    {
        const og::PathGeometric pth = path(*w);
        expectValidFullPath(pth);
        EXPECT_TRUE(simplifier.isValid(pth)) << st_test::describe(*p_.space, pth);
    }
    const og::PathGeometric door = path(kDoorPath);
    EXPECT_EQ(groundTruth(door), "");
    EXPECT_TRUE(simplifier.isValid(door));
}

TEST_F(SpaceTimePathSimplifierTest, ArrivalTime)
{
    EXPECT_DOUBLE_EQ(SpaceTimePathSimplifier::arrivalTime(path(kWaitingPath)), 12.5);
    EXPECT_DOUBLE_EQ(SpaceTimePathSimplifier::arrivalTime(path(kZigZagPath)), 16.6);
    EXPECT_TRUE(std::isnan(SpaceTimePathSimplifier::arrivalTime(og::PathGeometric(p_.si))));
}

TEST_F(SpaceTimePathSimplifierTest, IsValidRejectsBadPaths)
{
    SpaceTimePathSimplifier simplifier(p_.si, 1);
    // 2 units in 1 s at vmax 1.
    EXPECT_FALSE(simplifier.isValid(path({{0.5, 5, 0}, {2.5, 5, 1}})));
    // Back in time.
    EXPECT_FALSE(simplifier.isValid(path({{0.5, 5, 1}, {1.0, 5, 0.5}})));
    EXPECT_FALSE(simplifier.isValid(path({{0.5, 5, 0}, {1.0, 5, 1}, {1.0, 5, 0.9}})));
    // Through the door before it opens.
    EXPECT_FALSE(simplifier.isValid(path({{2.5, 5, 0}, {3.5, 5, 1}})));
    // Into the wall away from the door.
    EXPECT_FALSE(simplifier.isValid(path({{2.5, 2, 5}, {3.0, 2, 6}})));
    // Waiting at x = 6, y = 5 while the disc passes.
    EXPECT_FALSE(simplifier.isValid(path({{6.0, 5, 4}, {6.0, 5, 7}})));
    // The same positions, later, are fine.
    EXPECT_TRUE(simplifier.isValid(path({{2.5, 5, 3}, {3.5, 5, 4}})));
    EXPECT_TRUE(simplifier.isValid(path({{6.0, 5, 7}, {6.0, 5, 9}})));
}

TEST_F(SpaceTimePathSimplifierTest, ShortcutKeepsValidityEndpointsAndShortens)
{
    for (std::uint32_t seed = 1; seed <= 20; ++seed)
    {
        SCOPED_TRACE("seed " + std::to_string(seed));
        SpaceTimePathSimplifier simplifier(p_.si, seed);
        const og::PathGeometric original = path(kZigZagPath);
        og::PathGeometric pth = original;
        const unsigned int applied = simplifier.shortcut(pth, 0, 100);
        EXPECT_GT(applied, 0u);
        expectValidFullPath(pth);
        EXPECT_TRUE(simplifier.isValid(pth));
        expectTimeMonotonic(pth);
        expectEndpointsKept(original, pth);
        EXPECT_LT(length(pth), length(original) - 1e-6);
        // Shortcuts never add length: the straight line is at most the path it replaces.
        const double l1 = length(pth);
        simplifier.shortcut(pth, 0, 50);
        EXPECT_LE(length(pth), l1 + 1e-9);
        expectValidFullPath(pth);
        // Shortcutting does not retime the goal state.
        EXPECT_DOUBLE_EQ(SpaceTimePathSimplifier::arrivalTime(pth), 16.6);
    }
}

TEST_F(SpaceTimePathSimplifierTest, ShortcutKeepsTheFixedPrefix)
{
    for (std::uint32_t seed = 1; seed <= 10; ++seed)
    {
        SCOPED_TRACE("seed " + std::to_string(seed));
        SpaceTimePathSimplifier simplifier(p_.si, seed);
        const og::PathGeometric original = path(kZigZagPath);
        og::PathGeometric pth = original;
        simplifier.shortcut(pth, 3, 100);
        expectPrefixKept(original, pth, 3);
        expectEndpointsKept(original, pth);
        expectValidFullPath(pth);
        expectTimeMonotonic(pth);
        EXPECT_LE(length(pth), length(original) + 1e-9);
        // The detour through (1.5, 8) is in the prefix and stays.
        EXPECT_DOUBLE_EQ(
            pth.getState(1)->as<ob::CompoundState>()->as<ob::RealVectorStateSpace::StateType>(0)->values[1], 8.0);
    }
    // A prefix covering the whole path leaves it untouched.
    SpaceTimePathSimplifier simplifier(p_.si, 3);
    const og::PathGeometric original = path(kZigZagPath);
    og::PathGeometric pth = original;
    EXPECT_EQ(simplifier.shortcut(pth, original.getStateCount(), 100), 0u);
    ASSERT_EQ(pth.getStateCount(), original.getStateCount());
    expectPrefixKept(original, pth, original.getStateCount());
}

TEST_F(SpaceTimePathSimplifierTest, RetimeLowersAnUnnecessaryWait)
{
    SpaceTimePathSimplifier simplifier(p_.si, 1);
    const og::PathGeometric original = path(kWaitingPath);
    og::PathGeometric pth = original;
    EXPECT_TRUE(simplifier.retimeToEarliestArrival(pth));
    const double t = SpaceTimePathSimplifier::arrivalTime(pth);
    EXPECT_LT(t, 12.5);
    // Along y = 5 nothing can arrive before 3 (door) + 6.6 (from x = 2.9 to 9.5 at speed 1).
    EXPECT_GE(t, 9.6 - 1e-3);
    expectValidFullPath(pth);
    expectTimeMonotonic(pth);
    EXPECT_TRUE(st_test::bitIdentical(*p_.space, original.getState(0), pth.getState(0)));
}

TEST_F(SpaceTimePathSimplifierTest, RetimeKeepsTheGeometricPath)
{
    // SpaceTimePathSimplifier.h: "Configurations are unchanged, so the geometric path stays the
    // same; only waiting is removed". The zig-zag has corners that could be cut validly: retiming
    // must not cut them (that is shortcut()'s job).
    SpaceTimePathSimplifier simplifier(p_.si, 1);
    const og::PathGeometric original = path(kZigZagPath);
    og::PathGeometric pth = original;
    simplifier.retimeToEarliestArrival(pth);
    expectValidFullPath(pth);
    EXPECT_NEAR(length(pth), length(original), 1e-9) << st_test::describe(*p_.space, pth);
}

TEST_F(SpaceTimePathSimplifierTest, RetimeCannotBeatTheDoor)
{
    SpaceTimePathSimplifier simplifier(p_.si, 1);
    const og::PathGeometric original = path(kDoorPath);
    og::PathGeometric pth = original;
    simplifier.retimeToEarliestArrival(pth);
    const double t = SpaceTimePathSimplifier::arrivalTime(pth);
    EXPECT_LE(t, 3.65 + 1e-12);
    EXPECT_GE(t, 3.6 - 1e-3) << "arrived at x = 3.5 before the door allows\n" << st_test::describe(*p_.space, pth);
    EXPECT_EQ(groundTruth(pth), "") << st_test::describe(*p_.space, pth);
    EXPECT_TRUE(simplifier.isValid(pth));
    expectEndpointsKept(original, pth);  // the last state keeps its time here
}

TEST_F(SpaceTimePathSimplifierTest, RetimeKeepsTheFixedPrefix)
{
    SpaceTimePathSimplifier simplifier(p_.si, 1);
    const og::PathGeometric original = path(kWaitingPath);
    og::PathGeometric pth = original;
    simplifier.retimeToEarliestArrival(pth, 3);
    // States 0..2 (including the unnecessary wait until 3.5) stay exactly as they are.
    expectPrefixKept(original, pth, 3);
    EXPECT_LE(SpaceTimePathSimplifier::arrivalTime(pth), 12.5);
    expectValidFullPath(pth);
    expectTimeMonotonic(pth);
    // The whole path fixed: nothing may change.
    og::PathGeometric all = original;
    EXPECT_FALSE(simplifier.retimeToEarliestArrival(all, original.getStateCount()));
    ASSERT_EQ(all.getStateCount(), original.getStateCount());
    expectPrefixKept(original, all, original.getStateCount());
}

TEST_F(SpaceTimePathSimplifierTest, RetimeRespectsTheGoalCheck)
{
    SpaceTimePathSimplifier simplifier(p_.si, 1);
    unsigned int calls = 0;
    const auto notBefore11 = [&calls](const ob::State *s) {
        ++calls;
        return timeOf(s) >= 11.0;
    };
    og::PathGeometric pth = path(kWaitingPath);
    simplifier.retimeToEarliestArrival(pth, 0, notBefore11);
    EXPECT_GT(calls, 0u);
    const double t = SpaceTimePathSimplifier::arrivalTime(pth);
    EXPECT_GE(t, 11.0);
    EXPECT_LE(t, 12.5);
    expectValidFullPath(pth);

    // A goal that is satisfied at no other time: the arrival stays.
    og::PathGeometric fixedArrival = path(kWaitingPath);
    simplifier.retimeToEarliestArrival(fixedArrival, 0, [](const ob::State *s) { return timeOf(s) == 12.5; });
    EXPECT_DOUBLE_EQ(SpaceTimePathSimplifier::arrivalTime(fixedArrival), 12.5);
    expectValidFullPath(fixedArrival);
}

TEST_F(SpaceTimePathSimplifierTest, RemoveRedundantStates)
{
    SpaceTimePathSimplifier simplifier(p_.si, 1);
    // (1.5, 5, 1) and (2, 5, 1.5) are on the space-time line between their neighbours, and the
    // latter is duplicated: all three go.
    og::PathGeometric pth = path({{0.5, 5, 0}, {1.5, 5, 1}, {2.0, 5, 1.5}, {2.0, 5, 1.5}, {2.5, 5, 2}});
    EXPECT_EQ(simplifier.removeRedundantStates(pth), 3u) << st_test::describe(*p_.space, pth);
    ASSERT_EQ(pth.getStateCount(), 2u);
    EXPECT_EQ(st_test::reals(*p_.space, pth.getState(0)), (std::vector<double>{0.5, 5, 0}));
    EXPECT_EQ(st_test::reals(*p_.space, pth.getState(1)), (std::vector<double>{2.5, 5, 2}));
    EXPECT_TRUE(simplifier.isValid(pth));
    // With a fixed prefix of 3 only the duplicate after it can go.
    og::PathGeometric prefixed = path({{0.5, 5, 0}, {1.5, 5, 1}, {2.0, 5, 1.5}, {2.0, 5, 1.5}, {2.5, 5, 2}});
    EXPECT_EQ(simplifier.removeRedundantStates(prefixed, 3), 1u);
    EXPECT_EQ(prefixed.getStateCount(), 4u);
    EXPECT_EQ(st_test::reals(*p_.space, prefixed.getState(1)), (std::vector<double>{1.5, 5, 1}));
}

TEST_F(SpaceTimePathSimplifierTest, RemoveRedundantStatesKeepsCorners)
{
    // SpaceTimePathSimplifier.h: only duplicates and waypoints on the straight space-time line
    // between their neighbours are removed. (1.5, 8, 3.2) is a spatial corner and (2.5, 5, 2) a
    // space-time corner (a wait follows); both must stay even though their neighbours connect.
    SpaceTimePathSimplifier simplifier(p_.si, 1);
    og::PathGeometric corner = path({{0.5, 5, 0}, {1.5, 8, 3.2}, {2.5, 5, 6.4}});
    EXPECT_EQ(simplifier.removeRedundantStates(corner), 0u);
    EXPECT_EQ(corner.getStateCount(), 3u);
    og::PathGeometric wait = path({{0.5, 5, 0}, {2.5, 5, 2}, {2.5, 5, 3.5}});
    EXPECT_EQ(simplifier.removeRedundantStates(wait), 0u);
    EXPECT_EQ(wait.getStateCount(), 3u);
}

namespace
{
    /** door2d (the door |y| <= 0.2 in the wall |x| <= 0.1 opens at t = 3; exact checker, default
        resolution): the straight run, 10 s slow. */
    og::PathGeometric slowStraightRun(const DemoProblem &door2d)
    {
        return makePath(door2d.si, {{-0.8, 0.0, 0.0}, {0.8, 0.0, 10.0}});
    }

    SpaceTimePathSimplifier::RetimeOptions legacyRetime()
    {
        SpaceTimePathSimplifier::RetimeOptions o;
        o.marginSteps = 0.0;
        o.certifyFactor = 1;
        o.bisectionSteps = 0;
        o.waits = false;
        return o;
    }
}  // namespace

TEST(SpaceTimePathSimplifierRetime, WaitsRightBeforeALateDoorInsteadOfCrawling)
{
    const DemoProblem p = ompl_st::demo::makeProblem("door2d");
    SpaceTimePathSimplifier simplifier(p.si, 1);
    // One motion only: it reaches the wall (x = -0.1) at 7/16 of its duration, which has to be
    // >= 3, so without waits the arrival stays at about 3 * 16 / 7 = 6.86 (the plain retiming, no
    // margin, lands at 6.85: into the wall 4 ms before the door opens, between two checks).
    og::PathGeometric crawl = slowStraightRun(p);
    simplifier.retimeToEarliestArrival(crawl, 1, {}, legacyRetime());
    EXPECT_GE(SpaceTimePathSimplifier::arrivalTime(crawl), 6.8);
    // Cut into pieces, with waits: wait just before the wall until the door opens, then on at
    // full speed: the optimum is 3.9 (at the wall face at 3, then 0.9 m).
    SpaceTimePathSimplifier::RetimeOptions o;
    o.maxPieceLength = 0.005 * p.space->getSpaceComponentSpace()->getMaximumExtent();
    og::PathGeometric waits = slowStraightRun(p);
    EXPECT_TRUE(simplifier.retimeToEarliestArrival(waits, 1, {}, o));
    const double t = SpaceTimePathSimplifier::arrivalTime(waits);
    EXPECT_GE(t, 3.9 - 1e-9);
    EXPECT_LE(t, 4.0) << st_test::describe(*p.space, waits);
    for (double factor : {1.0, 10.0, 100.0})
    {
        const auto check = ompl_st::demo::checkFiner(p, waits, factor);
        EXPECT_TRUE(check.valid) << factor << "x: " << check.reason << "\n" << st_test::describe(*p.space, waits);
    }
    EXPECT_TRUE(ompl_st::demo::validatePath(p, waits).valid) << ompl_st::demo::validatePath(p, waits).reason;
    EXPECT_EQ(st_test::bitIdentical(*p.space, waits.getState(0), crawl.getState(0)), true);
}

TEST(SpaceTimePathSimplifierRetime, MarginKeepsTheRetimedPathValidWhenCheckedFiner)
{
    // Over many slow runs with a wait in the middle, the retimed paths must pass the problem's own
    // checker 10x and 100x finer than the motion validator (before the margin and the refined
    // re-check, retiming put states on the first time the coarse check passed, i.e. just past the
    // door's opening as the check sees it).
    const DemoProblem p = ompl_st::demo::makeProblem("door2d");
    SpaceTimePathSimplifier simplifier(p.si, 1);
    ompl::RNG rng;
    rng.setLocalSeed(28);
    unsigned int moved = 0, legacyRejected = 0;
    for (int i = 0; i < 100; ++i)
    {
        const double y = rng.uniformReal(-0.19, 0.19), xw = rng.uniformReal(-0.6, -0.15);
        const double t1 = rng.uniformReal(3.2, 6.0), t2 = t1 + rng.uniformReal(0.5, 4.0);
        og::PathGeometric path = makePath(p.si, {{-0.8, 0.0, 0.0}, {xw, y, t1 - 0.5}, {0.0, y, t1}, {0.8, 0.0, t2}});
        if (!simplifier.isValid(path))
            continue;
        const double before = SpaceTimePathSimplifier::arrivalTime(path);
        og::PathGeometric legacy = path;
        simplifier.retimeToEarliestArrival(legacy, 1, {}, legacyRetime());
        legacyRejected += ompl_st::demo::checkFiner(p, legacy, 100.0).valid ? 0u : 1u;
        simplifier.retimeToEarliestArrival(path, 1);
        moved += SpaceTimePathSimplifier::arrivalTime(path) < before ? 1u : 0u;
        for (double factor : {10.0, 100.0})
        {
            const auto check = ompl_st::demo::checkFiner(p, path, factor);
            EXPECT_TRUE(check.valid) << "path " << i << ", " << factor << "x: " << check.reason << "\n"
                                     << st_test::describe(*p.space, path);
        }
    }
    EXPECT_GT(moved, 50u);
    // The same paths retimed without margin, waits or refined re-checks: some are rejected.
    EXPECT_GT(legacyRejected, 0u);
}

TEST(SpaceTimePathSimplifierRetime, AFixedPrefixLongerThanThePathChangesNothing)
{
    const DemoProblem p = ompl_st::demo::makeProblem("door2d");
    SpaceTimePathSimplifier simplifier(p.si, 1);
    SpaceTimePathSimplifier::RetimeOptions o;
    o.maxPieceLength = 0.01;
    const og::PathGeometric original = slowStraightRun(p);
    og::PathGeometric path = original;
    EXPECT_FALSE(simplifier.retimeToEarliestArrival(path, original.getStateCount() + 3, {}, o));
    ASSERT_EQ(path.getStateCount(), original.getStateCount());
    for (std::size_t i = 0; i < path.getStateCount(); ++i)
        EXPECT_TRUE(st_test::bitIdentical(*p.space, path.getState(i), original.getState(i)));
}

TEST(SpaceTimePathSimplifierRetime, PiecesOnlyWhereThePathCrawls)
{
    // door2d: 0.3 m at full speed, then a crawl to the goal (at the wall at t = 3.28). Only the crawl gains from pieces (a
    // wait right before the wall); cutting the full-speed motion too changes nothing but the work.
    const DemoProblem p = ompl_st::demo::makeProblem("door2d");
    SpaceTimePathSimplifier simplifier(p.si, 1);
    const auto *mv = p.si->getMotionValidator().get();
    SpaceTimePathSimplifier::RetimeOptions everywhere;
    everywhere.maxPieceLength = 0.005 * p.space->getSpaceComponentSpace()->getMaximumExtent();
    SpaceTimePathSimplifier::RetimeOptions slowOnly = everywhere;
    slowOnly.piecesOnlyWhereSlow = true;
    double arrival[2];
    unsigned int checks[2];
    int i = 0;
    for (const auto &o : {everywhere, slowOnly})
    {
        og::PathGeometric path = makePath(p.si, {{-0.8, 0.0, 0.0}, {-0.5, 0.0, 0.3}, {0.8, 0.0, 10.0}});
        ASSERT_TRUE(ompl_st::demo::checkFiner(p, path, 100.0).valid);
        const unsigned int before = mv->getValidMotionCount() + mv->getInvalidMotionCount();
        EXPECT_TRUE(simplifier.retimeToEarliestArrival(path, 1, {}, o));
        checks[i] = mv->getValidMotionCount() + mv->getInvalidMotionCount() - before;
        arrival[i] = SpaceTimePathSimplifier::arrivalTime(path);
        const auto finer = ompl_st::demo::checkFiner(p, path, 100.0);
        EXPECT_TRUE(finer.valid) << finer.reason << "\n" << st_test::describe(*p.space, path);
        ++i;
    }
    EXPECT_LE(arrival[0], 4.0);
    EXPECT_NEAR(arrival[1], arrival[0], 1e-9);
    EXPECT_LT(checks[1], checks[0]);
    // A path at full speed all the way is not cut at all.
    og::PathGeometric fast = makePath(p.si, {{-0.8, 0.0, 0.0}, {-0.5, 0.0, 0.3}});
    const unsigned int before = mv->getValidMotionCount() + mv->getInvalidMotionCount();
    EXPECT_FALSE(simplifier.retimeToEarliestArrival(fast, 1, {}, slowOnly));
    EXPECT_EQ(fast.getStateCount(), 2u);
    EXPECT_LE(mv->getValidMotionCount() + mv->getInvalidMotionCount() - before, 3u);
}
