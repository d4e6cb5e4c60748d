// SPDX-License-Identifier: BSD-3-Clause
// Stress test of ompl_st::STRRT: many seeds in first-solution mode, every path validated against
// the problem's ground truth (ompl_st::demo::validatePath).
#include <gtest/gtest.h>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>

#include "ompl_st/STRRT.h"
#include "problems/SpaceTimeDemoProblems.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace
{
    constexpr std::uint32_t kFirstSeed = 1;
    constexpr std::uint32_t kLastSeed = 100;

    class STRRTStress : public ::testing::TestWithParam<std::string>
    {
    };
}  // namespace

TEST_P(STRRTStress, HundredSeedsAllValid)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    std::ostringstream failures;
    unsigned int failed = 0;
    double worstSeconds = 0.0, totalSeconds = 0.0;
    for (std::uint32_t seed = kFirstSeed; seed <= kLastSeed; ++seed)
    {
        auto p = ompl_st::demo::makeProblem(GetParam());
        auto planner = std::make_shared<ompl_st::STRRT>(p.si);
        planner->setSeed(seed);
        planner->setProblemDefinition(p.pdef);
        planner->setup();
        const auto t0 = std::chrono::steady_clock::now();
        const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(1.0));
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        worstSeconds = std::max(worstSeconds, seconds);
        totalSeconds += seconds;
        if (!(status == ob::PlannerStatus::EXACT_SOLUTION) || !p.pdef->hasExactSolution())
        {
            ++failed;
            failures << "  seed " << seed << ": no solution (" << status.asString() << ")\n";
            continue;
        }
        const auto &path = *p.pdef->getSolutionPath()->as<og::PathGeometric>();
        const auto check = ompl_st::demo::validatePath(p, path);
        const double arrival = ompl_st::SpaceTimeStateSpace::getStateTime(path.getState(path.getStateCount() - 1));
        if (!check.valid)
        {
            ++failed;
            failures << "  seed " << seed << ": invalid path: " << check.reason << "\n";
        }
        else if (arrival < p.lowerBoundArrival - 1e-9)
        {
            ++failed;
            failures << "  seed " << seed << ": arrival " << arrival << " below the lower bound "
                     << p.lowerBoundArrival << "\n";
        }
    }
    RecordProperty("worst_solve_seconds", std::to_string(worstSeconds));
    RecordProperty("total_solve_seconds", std::to_string(totalSeconds));
    EXPECT_EQ(failed, 0u) << failed << " of " << (kLastSeed - kFirstSeed + 1) << " seeds failed on "
                          << GetParam() << ":\n"
                          << failures.str();
    std::cout << "[ stress   ] " << GetParam() << ": " << (kLastSeed - kFirstSeed + 1) << " seeds, total solve "
              << totalSeconds << " s, worst " << worstSeconds << " s\n";
}

// 2d_door and 7d_ball are the required ones; the others are as cheap (milliseconds per seed) and
// cover time windows, lazy goals and a late start. 7d_door_window (0.1 - 1 s per seed, not all
// seeds within 1 s) is left to test_strrt.cpp: 100 seeds of it would not fit the time budget of
// the sanitizer build.
INSTANTIATE_TEST_SUITE_P(STRRTStressDemo, STRRTStress,
                         ::testing::Values("2d_door", "7d_ball", "goal_window", "start_100", "1d"),
                         [](const ::testing::TestParamInfo<std::string> &info) { return info.param; });

// Anytime mode (pruning, goal-tree rewiring): short runs, every reported solution validated. Mostly
// there for the sanitizer build, which sees the vertex bookkeeping of prune() and rewiring.
class STRRTStressAnytime : public ::testing::TestWithParam<std::string>
{
};

TEST_P(STRRTStressAnytime, TwentySeedsAllSolutionsValid)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    std::ostringstream failures;
    unsigned int failed = 0;
    for (std::uint32_t seed = 1; seed <= 20; ++seed)
    {
        auto p = ompl_st::demo::makeProblem(GetParam());
        auto planner = std::make_shared<ompl_st::STRRT>(p.si);
        planner->setSeed(seed);
        planner->setOptimize(true);
        planner->setProblemDefinition(p.pdef);
        planner->setup();
        const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(0.15));
        if (!(status == ob::PlannerStatus::EXACT_SOLUTION))
        {
            // Not finding one in 0.15 s is no error here; the first-solution stress covers that.
            continue;
        }
        double previous = std::numeric_limits<double>::infinity();
        for (const auto &improvement : planner->getSolutionHistory())
        {
            if (!(improvement.arrival < previous))
            {
                ++failed;
                failures << "  seed " << seed << ": arrival " << improvement.arrival << " after " << previous << "\n";
            }
            previous = improvement.arrival;
        }
        for (const auto &solution : p.pdef->getSolutions())
        {
            const auto check = ompl_st::demo::validatePath(p, *solution.path_->as<og::PathGeometric>());
            if (!check.valid)
            {
                ++failed;
                failures << "  seed " << seed << ": invalid solution: " << check.reason << "\n";
            }
        }
    }
    EXPECT_EQ(failed, 0u) << GetParam() << ":\n" << failures.str();
}

INSTANTIATE_TEST_SUITE_P(STRRTStressDemo, STRRTStressAnytime, ::testing::Values("2d_door", "7d_ball", "goal_window"),
                         [](const ::testing::TestParamInfo<std::string> &info) { return info.param; });
