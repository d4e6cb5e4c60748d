// SPDX-License-Identifier: BSD-3-Clause
// Tests of the ompl_st::STRRT planner on the space-time demo problems. Every path is re-validated
// by ompl_st::demo::validatePath (ground-truth free space, independent of the planner's own checks).
#include <gtest/gtest.h>

#include <ompl/base/PlannerData.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalLazySamples.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <future>
#include <random>
#include <iostream>
#include <cmath>
#include <string>
#include <vector>

#include "ompl_st/STRRT.h"
#include "ompl_st/SpaceTimeMotionValidator.h"
#include "ompl_st/TimedGoal.h"
#include "problems/SpaceTimeDemoProblems.h"
#include "st_test_util.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;
using ompl_st::STRRT;
using ompl_st::demo::DemoProblem;
using ompl_st::demo::makeProblem;
using ompl_st::demo::validatePath;
using st_test::kInf;

namespace
{
    const std::vector<std::string> kProblems = {
        "1d",     "2d_door", "7d_ball",      "7d_door_window", "goal_window",      "start_100",
        "door2d", "door7d",  "moving_discs", "narrow_passage", "late_goal_region", "per_joint_limits"};

    struct QuietOmpl
    {
        QuietOmpl() { ompl::msg::setLogLevel(ompl::msg::LOG_WARN); }
    };
    const QuietOmpl quiet;

    std::shared_ptr<STRRT> makePlanner(const DemoProblem &p, std::uint32_t seed, bool optimize = false)
    {
        auto planner = std::make_shared<STRRT>(p.si);
        planner->setSeed(seed);
        planner->setOptimize(optimize);
        planner->setProblemDefinition(p.pdef);
        planner->setup();
        return planner;
    }

    std::vector<double> spatialReals(const DemoProblem &p, const ob::State *s)
    {
        std::vector<double> q;
        p.space->getSpaceComponentSpace()->copyToReals(q, ompl_st::SpaceTimeStateSpace::getSpaceComponent(s));
        return q;
    }

    double maxAbsDiff(const std::vector<double> &a, const std::vector<double> &b)
    {
        if (a.size() != b.size())
            return kInf;
        double m = 0.0;
        for (std::size_t i = 0; i < a.size(); ++i)
            m = std::max(m, std::abs(a[i] - b[i]));
        return m;
    }

    const og::PathGeometric &solutionPath(const DemoProblem &p)
    {
        return *p.pdef->getSolutionPath()->as<og::PathGeometric>();
    }

    double arrival(const og::PathGeometric &path)
    {
        return st_test::timeOf(path.getState(path.getStateCount() - 1));
    }

    /** Everything a reported solution must satisfy. */
    void expectGoodSolution(const DemoProblem &p, const og::PathGeometric &path)
    {
        ASSERT_GE(path.getStateCount(), 2u);
        const auto check = validatePath(p, path);
        EXPECT_TRUE(check.valid) << check.reason << "\n" << st_test::describe(*p.space, path);
        const double t = arrival(path);
        EXPECT_GE(t, p.lowerBoundArrival - 1e-9);
        EXPECT_GE(t, p.goalTimeLo - 1e-9);
        EXPECT_LE(t, p.goalTimeHi + 1e-9);
        EXPECT_NEAR(st_test::timeOf(path.getState(0)), p.startTime, 1e-12);
        if (p.goalRadius > 0.0)  // a goal region: validatePath checked that the path ends in it
            EXPECT_LE(maxAbsDiff(spatialReals(p, path.getState(path.getStateCount() - 1)), p.goal), p.goalRadius);
        else
            EXPECT_LE(maxAbsDiff(spatialReals(p, path.getState(path.getStateCount() - 1)), p.goal), 1e-6);
        // No path leaves the planner that a finer check with the problem's own checker rejects.
        for (double factor : {10.0, 100.0})
        {
            const auto finer = ompl_st::demo::checkFiner(p, path, factor);
            EXPECT_TRUE(finer.valid) << factor << "x finer: " << finer.reason << "\n"
                                     << st_test::describe(*p.space, path);
        }
    }

    bool samePath(const ob::StateSpace &space, const og::PathGeometric &a, const og::PathGeometric &b)
    {
        if (a.getStateCount() != b.getStateCount())
            return false;
        for (std::size_t i = 0; i < a.getStateCount(); ++i)
            if (!st_test::bitIdentical(space, a.getState(i), b.getState(i)))
                return false;
        return true;
    }

    class STRRTOnProblem : public ::testing::TestWithParam<std::string>
    {};
}  // namespace

TEST(STRRTProblems, AllDemoProblemsExist)
{
    const auto names = ompl_st::demo::problemNames();
    for (const auto &n : kProblems)
    {
        EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
        EXPECT_NO_THROW(makeProblem(n)) << n;
    }
    EXPECT_THROW(makeProblem("no_such_problem"), std::invalid_argument);
}

TEST(STRRTProblems, DemoClearanceBoundsHold)
{
    // The inflated-model demo problems give their motion validator a space-time clearance bound
    // (SpaceTimeMotionValidator::setClearance); the held-out ones, written as another project
    // would, do not. A bound must never claim a state free that the checker rejects: random states,
    // and for each with a positive bound r random states at up to 0.999 r (in d + u |dt|), all of
    // them valid where they are inside the space's bounds.
    const std::vector<std::string> bounded = {"1d", "2d_door", "7d_ball", "goal_window", "start_100"};
    std::mt19937 rng(5);
    for (const std::string &name : ompl_st::demo::problemNames())
    {
        DemoProblem p = makeProblem(name);
        const auto *mv = dynamic_cast<const ompl_st::SpaceTimeMotionValidator *>(p.si->getMotionValidator().get());
        ASSERT_NE(mv, nullptr) << name;
        const bool expected = std::find(bounded.begin(), bounded.end(), name) != bounded.end();
        EXPECT_EQ(mv->hasClearance(), expected) << name;
        if (!mv->hasClearance())
            continue;
        const double u = mv->getClearanceSpeed();
        const unsigned int dim = p.space->getSpaceComponentSpace()->getDimension();
        const double tLo = p.startTime, tHi = p.startTime + 2.0 * (p.bestKnownArrival - p.startTime);
        auto sampler = p.space->getSpaceComponentSpace()->allocStateSampler();
        ob::ScopedState<> s(p.space), near(p.space);
        std::uniform_real_distribution<double> unit(0.0, 1.0), time(tLo, tHi);
        std::normal_distribution<double> gauss(0.0, 1.0);
        unsigned int positive = 0, small = 0, checked = 0;
        // Half the states uniform, half near the witness path of the best known arrival, which
        // passes the obstacles closely (the door as it opens, behind the ball).
        const og::PathGeometric witness = ompl_st::demo::makeWitnessPath(p);
        const double extent = p.space->getSpaceComponentSpace()->getMaximumExtent();
        for (int i = 0; i < 6000; ++i)
        {
            if (i % 2 == 0 || witness.getStateCount() < 2)
            {
                sampler->sampleUniform(ompl_st::SpaceTimeStateSpace::getSpaceComponent(s.get()));
                ompl_st::SpaceTimeStateSpace::setStateTime(s.get(), time(rng));
            }
            else
            {
                std::uniform_int_distribution<std::size_t> seg(0, witness.getStateCount() - 2);
                const std::size_t k = seg(rng);
                p.space->interpolate(witness.getState(k), witness.getState(k + 1), unit(rng), s.get());
                for (unsigned int j = 0; j < dim; ++j)
                    s[j] = s[j] + 0.01 * extent * gauss(rng);
                s[dim] = s[dim] + 0.05 * gauss(rng);
                if (!p.si->satisfiesBounds(s.get()))
                    continue;
            }
            const double r = mv->getClearance()(s.get());
            if (!(r > 0.0))
                continue;
            ++positive;
            small += r < 0.05 * p.space->getSpaceComponentSpace()->getMaximumExtent() ? 1u : 0u;
            ASSERT_TRUE(p.si->isValid(s.get())) << name << ": a state with clearance " << r << " is invalid";
            for (int k = 0; k < 10; ++k)
            {
                // A random direction in q, a random split of 0.999 r between space and time.
                std::vector<double> dir(dim);
                double len = 0.0;
                for (double &x : dir)
                {
                    x = gauss(rng);
                    len += x * x;
                }
                len = std::sqrt(len);
                const double reach =
                    std::isfinite(r) ? 0.999 * r : 0.5 * p.space->getSpaceComponentSpace()->getMaximumExtent();
                const double split = unit(rng);
                const double dq = reach * split, dt = (unit(rng) < 0.5 ? -1.0 : 1.0) * reach * (1.0 - split) / u;
                for (unsigned int j = 0; j < dim; ++j)
                    near[j] = s[j] + dq * dir[j] / len;
                near[dim] = s[dim] + dt;
                if (!p.si->satisfiesBounds(near.get()))
                    continue;
                ++checked;
                ASSERT_TRUE(p.si->isValid(near.get())) << name << ": a state " << dq << " + u * " << std::abs(dt)
                                                       << " from one with clearance " << r << " is invalid";
            }
        }
        EXPECT_GT(positive, 300u) << name;
        EXPECT_GT(checked, 1000u) << name;
        if (name != "1d")
        {
            EXPECT_GT(small, 10u) << name << ": too few states near an obstacle to test the bound";
        }
    }
}

TEST_P(STRRTOnProblem, FirstSolutionWithinOneSecond)
{
    for (std::uint32_t seed : {1u, 2u, 3u})
    {
        SCOPED_TRACE("seed " + std::to_string(seed));
        DemoProblem p = makeProblem(GetParam());
        auto planner = makePlanner(p, seed);
        const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(1.0));
        ASSERT_TRUE(status == ob::PlannerStatus::EXACT_SOLUTION) << status.asString();
        ASSERT_TRUE(p.pdef->hasExactSolution());
        const og::PathGeometric &path = solutionPath(p);
        expectGoodSolution(p, path);
        EXPECT_DOUBLE_EQ(planner->getBestArrivalTime(), arrival(path));
        EXPECT_EQ(planner->getSolutionHistory().size(), 1u);
        EXPECT_EQ(p.pdef->getSolutionCount(), 1u);
        EXPECT_GT(planner->getIterations(), 0u);
    }
}

TEST_P(STRRTOnProblem, AnytimeImprovesAndStaysValid)
{
    const std::uint32_t seed = 11;
    double firstArrival = kInf;
    double firstSeconds = 0.0;
    {
        DemoProblem p = makeProblem(GetParam());
        auto planner = makePlanner(p, seed);
        const auto t0 = std::chrono::steady_clock::now();
        ASSERT_TRUE(planner->solve(ob::timedPlannerTerminationCondition(10.0)) == ob::PlannerStatus::EXACT_SOLUTION);
        firstSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        firstArrival = arrival(solutionPath(p));
    }
    // ~0.5 s of anytime planning after what the first solution took (which is most of a second for
    // 7d_door_window, and more under the sanitizers).
    const double budget = std::min(10.0, 0.5 + 4.0 * firstSeconds);
    DemoProblem p = makeProblem(GetParam());
    auto planner = makePlanner(p, seed, true);
    const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(budget));
    ASSERT_TRUE(status == ob::PlannerStatus::EXACT_SOLUTION)
        << status.asString() << " after " << budget << " s (first-solution mode: " << firstSeconds << " s)";
    const og::PathGeometric &best = solutionPath(p);
    expectGoodSolution(p, best);
    const double t = arrival(best);
    EXPECT_LE(t, firstArrival + 1e-9) << "anytime mode ended later than first-solution mode";
    EXPECT_DOUBLE_EQ(planner->getBestArrivalTime(), t);

    // Improvements are strictly decreasing, each one is in the problem definition.
    const auto &history = planner->getSolutionHistory();
    ASSERT_FALSE(history.empty());
    for (std::size_t i = 1; i < history.size(); ++i)
    {
        EXPECT_LT(history[i].arrival, history[i - 1].arrival);
        EXPECT_GE(history[i].elapsed, history[i - 1].elapsed);
    }
    EXPECT_DOUBLE_EQ(history.back().arrival, t);
    EXPECT_EQ(p.pdef->getSolutionCount(), history.size());
    // Every intermediate solution is a valid path too.
    for (const auto &sol : p.pdef->getSolutions())
    {
        SCOPED_TRACE("intermediate solution");
        expectGoodSolution(p, *sol.path_->as<og::PathGeometric>());
    }
}

TEST_P(STRRTOnProblem, SolutionCostIsArrivalTime)
{
    // STRRT.h: "Every solution is added to the ProblemDefinition as soon as it is found
    // (cost = arrival time)". The "best cost REAL" progress property reports the same quantity.
    DemoProblem p = makeProblem(GetParam());
    auto planner = makePlanner(p, 5);
    // Generous limit: this test is about the reported cost, not speed (first-solution mode returns
    // as soon as it has one).
    ASSERT_TRUE(planner->solve(ob::timedPlannerTerminationCondition(10.0)) == ob::PlannerStatus::EXACT_SOLUTION);
    const auto solutions = p.pdef->getSolutions();
    ASSERT_EQ(solutions.size(), 1u);
    const double t = arrival(*solutions[0].path_->as<og::PathGeometric>());
    EXPECT_NEAR(solutions[0].cost_.value(), t, 1e-9);
    const auto &props = planner->getPlannerProgressProperties();
    ASSERT_EQ(props.count("best cost REAL"), 1u);
    EXPECT_NEAR(std::stod(props.at("best cost REAL")()), solutions[0].cost_.value(), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(STRRTDemo, STRRTOnProblem, ::testing::ValuesIn(kProblems),
                         [](const ::testing::TestParamInfo<std::string> &info) { return info.param; });

TEST(STRRT, AnytimeOn1dApproachesTheOptimum)
{
    DemoProblem p = makeProblem("1d");
    auto planner = makePlanner(p, 3, true);
    ASSERT_TRUE(planner->solve(ob::timedPlannerTerminationCondition(0.5)) == ob::PlannerStatus::EXACT_SOLUTION);
    const og::PathGeometric &path = solutionPath(p);
    expectGoodSolution(p, path);
    // Optimum: 1 / 0.2 = 5 s.
    EXPECT_GE(arrival(path), 5.0 - 1e-9);
    EXPECT_LE(arrival(path), 5.0 * 1.02);
}

TEST(STRRT, SolutionIsInTheProblemDefinitionAsSoonAsFound)
{
    // Anytime mode would run until the deadline; the exact-solution condition must stop it right
    // after the first solution, which therefore has to be in the pdef already.
    DemoProblem p = makeProblem("2d_door");
    auto planner = makePlanner(p, 4, true);
    const ob::PlannerTerminationCondition deadline = ob::timedPlannerTerminationCondition(30.0);
    const ob::PlannerStatus status =
        planner->solve(ob::plannerOrTerminationCondition(deadline, ob::exactSolnPlannerTerminationCondition(p.pdef)));
    ASSERT_TRUE(status == ob::PlannerStatus::EXACT_SOLUTION) << status.asString();
    EXPECT_FALSE(deadline()) << "solve() only returned at the deadline";
    EXPECT_EQ(planner->getSolutionHistory().size(), 1u);
    EXPECT_EQ(p.pdef->getSolutionCount(), 1u);
    expectGoodSolution(p, solutionPath(p));
}

TEST(STRRT, ParametersAreDeclared)
{
    DemoProblem p = makeProblem("2d_door");
    STRRT planner(p.si);
    for (const char *name :
         {"range", "goal_bias", "lambda", "time_bound_factor", "time_bound_growth", "batch_size", "optimize", "seed"})
        EXPECT_TRUE(planner.params().hasParam(name)) << name;

    EXPECT_TRUE(planner.params().setParam("range", "2.5"));
    EXPECT_DOUBLE_EQ(planner.getRange(), 2.5);
    EXPECT_TRUE(planner.params().setParam("goal_bias", "0.25"));
    EXPECT_DOUBLE_EQ(planner.getGoalBias(), 0.25);
    EXPECT_TRUE(planner.params().setParam("lambda", "0.75"));
    EXPECT_DOUBLE_EQ(planner.getLambda(), 0.75);
    EXPECT_DOUBLE_EQ(p.space->getLambda(), 0.75);  // lambda lives on the state space
    EXPECT_TRUE(planner.params().setParam("time_bound_factor", "3"));
    EXPECT_DOUBLE_EQ(planner.getInitialTimeBoundFactor(), 3.0);
    EXPECT_TRUE(planner.params().setParam("time_bound_growth", "2"));
    EXPECT_DOUBLE_EQ(planner.getTimeBoundGrowth(), 2.0);
    EXPECT_TRUE(planner.params().setParam("batch_size", "64"));
    EXPECT_EQ(planner.getBatchSize(), 64u);
    EXPECT_TRUE(planner.params().setParam("optimize", "1"));
    EXPECT_TRUE(planner.getOptimize());
    EXPECT_TRUE(planner.params().setParam("seed", "42"));
    EXPECT_EQ(planner.getSeed(), 42u);
}

TEST(STRRT, ProgressPropertiesExist)
{
    DemoProblem p = makeProblem("1d");
    auto planner = makePlanner(p, 6);
    const auto &props = planner->getPlannerProgressProperties();
    ASSERT_EQ(props.count("best cost REAL"), 1u);
    ASSERT_EQ(props.count("iterations INTEGER"), 1u);
    EXPECT_EQ(std::stod(props.at("best cost REAL")()), kInf);  // nothing found yet
    ASSERT_TRUE(planner->solve(ob::timedPlannerTerminationCondition(1.0)) == ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(std::stoull(props.at("iterations INTEGER")()), planner->getIterations());
    EXPECT_TRUE(std::isfinite(std::stod(props.at("best cost REAL")())));
}

TEST(STRRT, PlannerDataMarksStartAndGoal)
{
    DemoProblem p = makeProblem("2d_door");
    auto planner = makePlanner(p, 8);
    ASSERT_TRUE(planner->solve(ob::timedPlannerTerminationCondition(1.0)) == ob::PlannerStatus::EXACT_SOLUTION);
    ob::PlannerData data(p.si);
    planner->getPlannerData(data);
    EXPECT_GE(data.numVertices(), 3u);
    EXPECT_GE(data.numEdges(), 2u);
    ASSERT_GE(data.numStartVertices(), 1u);
    ASSERT_GE(data.numGoalVertices(), 1u);
    const ob::State *start = data.getStartVertex(0).getState();
    EXPECT_NEAR(st_test::timeOf(start), p.startTime, 1e-12);
    EXPECT_LE(maxAbsDiff(spatialReals(p, start), p.start), 1e-12);
    const auto *timed = dynamic_cast<const ompl_st::TimedGoal *>(p.pdef->getGoal().get());
    for (unsigned int i = 0; i < data.numGoalVertices(); ++i)
    {
        const ob::State *g = data.getGoalVertex(i).getState();
        EXPECT_LE(maxAbsDiff(spatialReals(p, g), p.goal), 1e-6);
        EXPECT_GE(st_test::timeOf(g), p.goalTimeLo - 1e-9);
        EXPECT_LE(st_test::timeOf(g), p.goalTimeHi + 1e-9);
        if (timed != nullptr)
        {
            EXPECT_TRUE(timed->isSatisfied(g));
        }
    }
    // Every edge goes forward in time within the velocity limits.
    for (unsigned int i = 0; i < data.numVertices(); ++i)
    {
        std::vector<unsigned int> out;
        data.getEdges(i, out);
        for (unsigned int j : out)
            EXPECT_TRUE(p.space->isReachable(data.getVertex(i).getState(), data.getVertex(j).getState()))
                << "edge " << i << " -> " << j;
    }
    EXPECT_EQ(data.properties.count("iterations INTEGER"), 1u);
}

TEST(STRRT, SameSeedSamePath)
{
    for (const char *name : {"2d_door", "7d_ball"})
    {
        SCOPED_TRACE(name);
        DemoProblem p1 = makeProblem(name), p2 = makeProblem(name);
        auto a = makePlanner(p1, 77), b = makePlanner(p2, 77);
        ASSERT_TRUE(a->solve(ob::timedPlannerTerminationCondition(1.0)) == ob::PlannerStatus::EXACT_SOLUTION);
        ASSERT_TRUE(b->solve(ob::timedPlannerTerminationCondition(1.0)) == ob::PlannerStatus::EXACT_SOLUTION);
        EXPECT_EQ(a->getIterations(), b->getIterations());
        EXPECT_TRUE(samePath(*p1.space, solutionPath(p1), solutionPath(p2)))
            << "first:\n"
            << st_test::describe(*p1.space, solutionPath(p1)) << "second:\n"
            << st_test::describe(*p2.space, solutionPath(p2));
    }
}

TEST(STRRT, SameSeedSamePathWithSeveralGoalConfigurations)
{
    // A TimedGoal with two fixed goal configurations (keyframe alternatives): which one a goal root
    // uses is a random choice, and setSeed() must make it reproducible too.
    std::vector<og::PathGeometric> paths;
    std::vector<DemoProblem> problems;
    for (int run = 0; run < 3; ++run)
    {
        DemoProblem p = makeProblem("2d_door");
        auto goal = std::make_shared<ompl_st::TimedGoal>(p.si);
        goal->addConfiguration({9.5, 5.0});
        goal->addConfiguration({9.5, 2.0});
        goal->setTimeWindow(p.startTime, p.startTime + 100.0);
        p.pdef->setGoal(goal);
        auto planner = makePlanner(p, 5);
        ASSERT_TRUE(planner->solve(ob::timedPlannerTerminationCondition(5.0)) == ob::PlannerStatus::EXACT_SOLUTION);
        paths.push_back(solutionPath(p));
        problems.push_back(p);
    }
    for (std::size_t i = 1; i < paths.size(); ++i)
        EXPECT_TRUE(samePath(*problems[0].space, paths[0], paths[i]))
            << "run 0:\n"
            << st_test::describe(*problems[0].space, paths[0]) << "run " << i << ":\n"
            << st_test::describe(*problems[i].space, paths[i]);
}

TEST(STRRT, ClearThenSolveAgain)
{
    DemoProblem p = makeProblem("2d_door");
    auto planner = makePlanner(p, 9);
    ASSERT_TRUE(planner->solve(ob::timedPlannerTerminationCondition(1.0)) == ob::PlannerStatus::EXACT_SOLUTION);
    const og::PathGeometric first = solutionPath(p);

    planner->clear();
    p.pdef->clearSolutionPaths();
    EXPECT_EQ(planner->getBestArrivalTime(), kInf);
    EXPECT_TRUE(planner->getSolutionHistory().empty());
    ob::PlannerData empty(p.si);
    planner->getPlannerData(empty);
    EXPECT_EQ(empty.numVertices(), 0u);

    ASSERT_TRUE(planner->solve(ob::timedPlannerTerminationCondition(1.0)) == ob::PlannerStatus::EXACT_SOLUTION);
    expectGoodSolution(p, solutionPath(p));
    // clear() restarts the seeded random sequence: the same search again.
    EXPECT_TRUE(samePath(*p.space, first, solutionPath(p)));

    // Solving again without clear() keeps the solution (and does not duplicate start vertices).
    ASSERT_TRUE(planner->solve(ob::timedPlannerTerminationCondition(0.1)) == ob::PlannerStatus::EXACT_SOLUTION);
    ob::PlannerData data(p.si);
    planner->getPlannerData(data);
    EXPECT_EQ(data.numStartVertices(), 1u);
}

namespace
{
    /** Solve a problem that has no solution: no exact solution, and solve() returns about when told. */
    void expectNoSolution(DemoProblem &p, double limit)
    {
        auto planner = makePlanner(p, 13);
        const auto t0 = std::chrono::steady_clock::now();
        ob::PlannerStatus status;
        ASSERT_NO_THROW(status = planner->solve(ob::timedPlannerTerminationCondition(limit)));
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        EXPECT_FALSE(status == ob::PlannerStatus::EXACT_SOLUTION) << status.asString();
        EXPECT_FALSE(p.pdef->hasExactSolution());
        EXPECT_EQ(planner->getBestArrivalTime(), kInf);
        EXPECT_LT(elapsed, limit + 5.0) << "solve() did not honour its time limit";
        ob::PlannerData data(p.si);
        EXPECT_NO_THROW(planner->getPlannerData(data));
    }
}  // namespace

TEST(STRRT, GoalInsidePermanentObstacleGivesNoSolution)
{
    // 2d_door: the wall x in [2.9, 3.1] is closed everywhere except the door y in [4.5, 5.5].
    DemoProblem p = makeProblem("2d_door");
    ob::ScopedState<> g(p.space);
    g[0] = 3.0;
    g[1] = 1.0;
    g[2] = p.startTime + 20.0;
    ASSERT_FALSE(p.isFree({3.0, 1.0}, 20.0));
    p.pdef->setGoalState(g);
    expectNoSolution(p, 0.3);

    DemoProblem q = makeProblem("2d_door");
    auto timed = std::make_shared<ompl_st::TimedGoal>(q.si);
    timed->addConfiguration({3.0, 1.0});
    timed->setTimeWindow(q.startTime, q.startTime + 50.0);
    q.pdef->setGoal(timed);
    expectNoSolution(q, 0.3);
}

TEST(STRRT, GoalWindowInThePastGivesNoSolution)
{
    // start_100 starts at t = 100; a window that closed long before cannot be reached.
    DemoProblem p = makeProblem("start_100");
    auto timed = std::make_shared<ompl_st::TimedGoal>(p.si);
    timed->addConfiguration(p.goal);
    timed->setTimeWindow(10.0, 20.0);
    p.pdef->setGoal(timed);
    expectNoSolution(p, 0.3);

    // A window that closes before the earliest possible arrival (9 s of travel) likewise.
    DemoProblem q = makeProblem("2d_door");
    auto early = std::make_shared<ompl_st::TimedGoal>(q.si);
    early->addConfiguration(q.goal);
    early->setTimeWindow(q.startTime, q.startTime + 5.0);
    q.pdef->setGoal(early);
    expectNoSolution(q, 0.3);
}

namespace
{
    /** A wall x in [4.9, 5.1] that never opens between start (1, 5) and goal (9, 5) (GoalState):
        both trees grow on their own side, no solution exists, so the planner keeps starting new
        batches of goal times. */
    ob::ProblemDefinitionPtr closedWallProblem()
    {
        auto space = std::make_shared<ompl_st::SpaceTimeStateSpace>(st_test::realSpace(2, 0.0, 10.0), 1.0);
        auto si = std::make_shared<ob::SpaceInformation>(space);
        si->setStateValidityChecker([](const ob::State *s) {
            const double x = ompl_st::SpaceTimeStateSpace::getSpaceComponent(s)
                                 ->as<ob::RealVectorStateSpace::StateType>()
                                 ->values[0];
            return x < 4.9 || x > 5.1;
        });
        si->setStateValidityCheckingResolution(0.005);
        si->setup();
        si->setMotionValidator(std::make_shared<ompl_st::SpaceTimeMotionValidator>(si));
        si->setup();
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        ob::ScopedState<> start(space), goal(space);
        start[0] = 1.0;
        start[1] = 5.0;
        start[2] = 0.0;
        goal[0] = 9.0;
        goal[1] = 5.0;
        goal[2] = 20.0;
        pdef->setStartAndGoalStates(start, goal);
        return pdef;
    }

    /** Runs planner->solve(ptc) in a thread; aborts the process (failing this CTest test) if it has
        not returned after \a watchdog seconds, since a running solve() cannot be stopped. Returns
        the status and the seconds solve() took. */
    std::pair<ob::PlannerStatus, double> solveUnderWatchdog(const std::shared_ptr<STRRT> &planner,
                                                            const ob::PlannerTerminationCondition &ptc, double watchdog,
                                                            const std::string &what)
    {
        const auto t0 = std::chrono::steady_clock::now();
        auto result = std::async(std::launch::async, [&] { return planner->solve(ptc); });
        if (result.wait_for(std::chrono::duration<double>(watchdog)) != std::future_status::ready)
        {
            std::cerr << what << ": solve() still running " << watchdog << " s after its start, at iteration "
                      << planner->getIterations() << ", goal-time bound " << planner->getCurrentTimeBound()
                      << "; aborting" << std::endl;
            std::abort();
        }
        const ob::PlannerStatus status = result.get();
        return {status, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
    }
}  // namespace

TEST(STRRT, UnsolvableProblemHonoursItsTimeLimit)
{
    const auto pdef = closedWallProblem();
    auto planner = std::make_shared<STRRT>(pdef->getSpaceInformation());
    planner->setSeed(1);
    planner->setBatchSize(8);  // a legal value: a new batch of goal times every 8 iterations
    planner->setProblemDefinition(pdef);
    planner->setup();
    const double limit = 3.0;
    const auto [status, seconds] = solveUnderWatchdog(planner, ob::timedPlannerTerminationCondition(limit), 60.0,
                                                      "STRRT.UnsolvableProblemHonoursItsTimeLimit");
    RecordProperty("solve_seconds", std::to_string(seconds));
    EXPECT_FALSE(status == ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_FALSE(pdef->hasExactSolution());
    EXPECT_LT(seconds, limit + 3.0) << "solve(" << limit << " s) returned after " << seconds << " s, at iteration "
                                    << planner->getIterations() << ", goal-time bound "
                                    << planner->getCurrentTimeBound();
}

TEST(STRRT, UnsolvableProblemIterationsStayBounded)
{
    // The termination condition fires after a fixed number of iterations (deterministic, unlike a
    // time limit on a loaded machine). 3000 iterations of a 2-D problem take well under a second
    // unless single iterations degenerate (e.g. as the goal-time bound grows without limit).
    const auto pdef = closedWallProblem();
    auto planner = std::make_shared<STRRT>(pdef->getSpaceInformation());
    planner->setSeed(1);
    planner->setBatchSize(8);
    planner->setProblemDefinition(pdef);
    planner->setup();
    const std::uint64_t maxIterations = 3000;
    const ob::PlannerTerminationCondition ptc(
        [&planner, maxIterations] { return planner->getIterations() >= maxIterations; });
    const auto [status, seconds] =
        solveUnderWatchdog(planner, ptc, 60.0, "STRRT.UnsolvableProblemIterationsStayBounded");
    RecordProperty("solve_seconds", std::to_string(seconds));
    EXPECT_FALSE(status == ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(planner->getIterations(), maxIterations);
}

TEST(STRRT, TreeSizesShowAStartThatCannotMove)
{
    // The closed wall: both trees grow, the start tree well beyond its root.
    const auto open = closedWallProblem();
    auto planner = std::make_shared<STRRT>(open->getSpaceInformation());
    planner->setSeed(1);
    planner->setProblemDefinition(open);
    planner->setup();
    EXPECT_EQ(planner->getStartTreeSize(), 0u);
    const std::uint64_t iterations = 500;
    planner->solve(ob::PlannerTerminationCondition([&] { return planner->getIterations() >= iterations; }));
    EXPECT_GT(planner->getStartTreeSize(), 10u);
    EXPECT_GT(planner->getGoalTreeSize(), 10u);

    // A start hemmed in by a box that closes around it right after t = 0 (x, y within 0.3 of the
    // start, for t > 0.05): no motion from it is valid, the start tree stays its root.
    const auto hemmed = closedWallProblem();
    const auto si = hemmed->getSpaceInformation();
    si->setStateValidityChecker([](const ob::State *s) {
        const auto *q = ompl_st::SpaceTimeStateSpace::getSpaceComponent(s)->as<ob::RealVectorStateSpace::StateType>();
        const double t = ompl_st::SpaceTimeStateSpace::getStateTime(s);
        const bool inBox = std::abs(q->values[0] - 1.0) < 0.3 && std::abs(q->values[1] - 5.0) < 0.3;
        return t <= 0.05 ? inBox : (inBox ? false : q->values[0] < 4.9 || q->values[0] > 5.1);
    });
    si->setup();
    auto trapped = std::make_shared<STRRT>(si);
    trapped->setSeed(1);
    trapped->setProblemDefinition(hemmed);
    trapped->setup();
    const auto status =
        trapped->solve(ob::PlannerTerminationCondition([&] { return trapped->getIterations() >= iterations; }));
    EXPECT_FALSE(status == ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(trapped->getStartTreeSize(), 1u);
    EXPECT_GT(trapped->getGoalTreeSize(), 10u);
}

TEST(STRRT, StartAtTime100)
{
    DemoProblem p = makeProblem("start_100");
    EXPECT_DOUBLE_EQ(p.startTime, 100.0);
    auto planner = makePlanner(p, 21);
    ASSERT_TRUE(planner->solve(ob::timedPlannerTerminationCondition(1.0)) == ob::PlannerStatus::EXACT_SOLUTION);
    const og::PathGeometric &path = solutionPath(p);
    expectGoodSolution(p, path);
    EXPECT_DOUBLE_EQ(st_test::timeOf(path.getState(0)), 100.0);
    EXPECT_GE(arrival(path), 109.0 - 1e-9);  // 9 of distance at speed 1
}

TEST(STRRT, PlainGoalStateLetsThePlannerChooseTheArrival)
{
    DemoProblem p = makeProblem("2d_door");
    ob::ScopedState<> g(p.space);
    for (std::size_t i = 0; i < p.goal.size(); ++i)
        g[i] = p.goal[i];
    g[p.goal.size()] = p.startTime - 5.0;  // a meaningless time: the planner must pick its own
    p.pdef->setGoalState(g);
    // validatePath checks the arrival against the problem's window: any time after the start.
    p.goalTimeLo = p.startTime;
    p.goalTimeHi = kInf;
    auto planner = makePlanner(p, 17);
    ASSERT_TRUE(planner->solve(ob::timedPlannerTerminationCondition(1.0)) == ob::PlannerStatus::EXACT_SOLUTION);
    const og::PathGeometric &path = solutionPath(p);
    expectGoodSolution(p, path);
    EXPECT_GE(arrival(path), p.startTime + 9.0 - 1e-9);
    EXPECT_TRUE(std::isfinite(arrival(path)));
}

TEST(STRRT, WorksWithOmplBenchmark)
{
    DemoProblem p = makeProblem("1d");
    og::SimpleSetup ss(p.si);
    ss.setStartState(ob::ScopedState<>(p.space, p.pdef->getStartState(0)));
    ss.setGoal(p.pdef->getGoal());
    auto planner = std::make_shared<STRRT>(ss.getSpaceInformation());
    planner->setSeed(5);
    ss.setPlanner(planner);

    ompl::tools::Benchmark benchmark(ss, "ompl_st_strrt_test");
    benchmark.addPlanner(planner);
    ompl::tools::Benchmark::Request request(1.0, 1e6, 3, 0.05, false, false, true);
    benchmark.benchmark(request);
    const auto &exp = benchmark.getRecordedExperimentData();
    ASSERT_EQ(exp.planners.size(), 1u);
    const auto &runs = exp.planners[0].runs;
    ASSERT_EQ(runs.size(), 3u) << "a run threw (Benchmark drops runs whose result extraction fails)";
    for (const auto &run : runs)
    {
        ASSERT_EQ(run.count("solved BOOLEAN"), 1u);
        EXPECT_EQ(run.at("solved BOOLEAN"), "1");
        ASSERT_EQ(run.count("correct solution BOOLEAN"), 1u);
        EXPECT_EQ(run.at("correct solution BOOLEAN"), "1");
        if (run.count("simplified correct solution BOOLEAN") != 0u)
        {
            EXPECT_EQ(run.at("simplified correct solution BOOLEAN"), "1");
        }
        ASSERT_EQ(run.count("graph states INTEGER"), 1u);
        EXPECT_GT(std::stoul(run.at("graph states INTEGER")), 0u);
        EXPECT_EQ(run.count("iterations INTEGER"), 1u);  // planner data properties are recorded
    }
    // Progress properties are sampled during the runs.
    EXPECT_EQ(exp.planners[0].runsProgressData.size(), 3u);
}

TEST(STRRT, SetupInstallsTheSpaceTimeMotionValidator)
{
    // A SpaceInformation left with OMPL's default DiscreteMotionValidator (time-unaware).
    auto space = std::make_shared<ompl_st::SpaceTimeStateSpace>(st_test::realSpace(2, 0.0, 10.0), 1.0);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([](const ob::State *) { return true; });
    si->setup();
    ASSERT_EQ(dynamic_cast<const ompl_st::SpaceTimeMotionValidator *>(si->getMotionValidator().get()), nullptr);
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<> start(space), goal(space);
    start[0] = 1.0;
    start[1] = 1.0;
    start[2] = 0.0;
    goal[0] = 4.0;
    goal[1] = 5.0;
    goal[2] = 0.0;
    pdef->setStartAndGoalStates(start, goal);
    auto planner = std::make_shared<STRRT>(si);
    planner->setSeed(2);
    planner->setProblemDefinition(pdef);
    planner->setup();
    EXPECT_NE(dynamic_cast<const ompl_st::SpaceTimeMotionValidator *>(si->getMotionValidator().get()), nullptr);

    ob::PlannerData before(si);
    EXPECT_NO_THROW(planner->getPlannerData(before));  // before any solve()
    EXPECT_EQ(before.numVertices(), 0u);

    ASSERT_TRUE(planner->solve(ob::timedPlannerTerminationCondition(1.0)) == ob::PlannerStatus::EXACT_SOLUTION);
    const auto &path = *pdef->getSolutionPath()->as<og::PathGeometric>();
    EXPECT_GE(arrival(path), 5.0 - 1e-9);  // distance 5 at speed 1
    for (std::size_t i = 1; i < path.getStateCount(); ++i)
        EXPECT_TRUE(space->isReachable(path.getState(i - 1), path.getState(i)));
}

TEST(STRRT, SetupRejectsOrdinaryStateSpaces)
{
    auto si = std::make_shared<ob::SpaceInformation>(st_test::realSpace(2, 0.0, 1.0));
    si->setStateValidityChecker([](const ob::State *) { return true; });
    si->setup();
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    STRRT planner(si);
    planner.setProblemDefinition(pdef);
    EXPECT_ANY_THROW(planner.setup());
}

TEST(STRRT, CertificationParametersAreDeclaredWithTheirDefaults)
{
    DemoProblem p = makeProblem("door2d");
    STRRT planner(p.si);
    EXPECT_DOUBLE_EQ(planner.getInitialTimeBoundFactor(), 2.0);
    EXPECT_DOUBLE_EQ(planner.getTimeBoundGrowth(), 2.0);
    EXPECT_EQ(planner.getBatchSize(), 64u);
    EXPECT_DOUBLE_EQ(planner.getBatchTreeFactor(), 1.0);
    EXPECT_TRUE(planner.getSampleEarlyTimes());
    EXPECT_EQ(planner.getCertificationFactor(), 100u);
    EXPECT_DOUBLE_EQ(planner.getTimeClearance(), 1.0);
    EXPECT_TRUE(planner.getRefinedRetiming());
    EXPECT_TRUE(planner.getShortcutSolutions());
    EXPECT_EQ(planner.getShortcutCandidates(), 4u);
    EXPECT_DOUBLE_EQ(planner.getTimeBoundProbe(), 1.0);
    EXPECT_DOUBLE_EQ(planner.getStopSlack(), 0.01);
    EXPECT_TRUE(planner.params().setParam("stop_slack", "0.05"));
    EXPECT_DOUBLE_EQ(planner.getStopSlack(), 0.05);
    EXPECT_ANY_THROW(planner.setStopSlack(-0.1));
    EXPECT_ANY_THROW(planner.setStopSlack(std::nan("")));
    EXPECT_DOUBLE_EQ(planner.getStopSlack(), 0.05);
    EXPECT_TRUE(planner.params().setParam("shortcut_candidates", "2"));
    EXPECT_EQ(planner.getShortcutCandidates(), 2u);
    EXPECT_TRUE(planner.params().setParam("time_bound_probe", "1.2"));
    EXPECT_DOUBLE_EQ(planner.getTimeBoundProbe(), 1.2);
    EXPECT_ANY_THROW(planner.setTimeBoundProbe(0.5));
    EXPECT_DOUBLE_EQ(planner.getTimeBoundProbe(), 1.2);
    EXPECT_TRUE(planner.params().setParam("certification_factor", "10"));
    EXPECT_EQ(planner.getCertificationFactor(), 10u);
    EXPECT_TRUE(planner.params().setParam("certification_factor", "0"));
    EXPECT_EQ(planner.getCertificationFactor(), 1u);  // 1: off
    EXPECT_TRUE(planner.params().setParam("time_clearance", "2.5"));
    EXPECT_DOUBLE_EQ(planner.getTimeClearance(), 2.5);
    EXPECT_TRUE(planner.params().setParam("sample_early_times", "0"));
    EXPECT_FALSE(planner.getSampleEarlyTimes());
    EXPECT_TRUE(planner.params().setParam("batch_tree_factor", "0"));
    EXPECT_DOUBLE_EQ(planner.getBatchTreeFactor(), 0.0);
    EXPECT_TRUE(planner.params().setParam("refined_retiming", "0"));
    EXPECT_FALSE(planner.getRefinedRetiming());
    EXPECT_TRUE(planner.params().setParam("shortcut_solutions", "0"));
    EXPECT_FALSE(planner.getShortcutSolutions());
    planner.setup();
    // Range: 6 % of the extent at full speed (lambda 0.5, v_max 1: 0.06 x 2 sqrt(8)).
    EXPECT_NEAR(planner.getRange(), 0.06 * p.space->getMaximumExtent(), 1e-12);
}

TEST(STRRT, CertificationIsWhatKeepsPathsValidWhenCheckedFiner)
{
    // narrow_passage checks its exact obstacles at the default resolution: tree motions that pass
    // that check can still clip the wall next to the moving gap. With the certification switched
    // off some of 20 seeds return such a path; with it, none does, and some connections were
    // rejected on the way.
    unsigned int rejectedWithout = 0, rejectedWith = 0;
    std::uint64_t rejections = 0;
    for (std::uint32_t seed = 1; seed <= 20; ++seed)
        for (bool certify : {false, true})
        {
            DemoProblem p = makeProblem("narrow_passage");
            auto planner = std::make_shared<STRRT>(p.si);
            planner->setSeed(seed);
            if (!certify)
            {
                planner->setCertificationFactor(1);
                planner->setTimeClearance(0.0);
            }
            planner->setProblemDefinition(p.pdef);
            planner->setup();
            ASSERT_TRUE(planner->solve(ob::timedPlannerTerminationCondition(5.0)) == ob::PlannerStatus::EXACT_SOLUTION);
            const bool valid = ompl_st::demo::checkFiner(p, solutionPath(p), 100.0).valid;
            (certify ? rejectedWith : rejectedWithout) += valid ? 0u : 1u;
            if (certify)
                rejections += planner->getCertificationRejections();
        }
    EXPECT_GT(rejectedWithout, 0u);
    EXPECT_EQ(rejectedWith, 0u);
    EXPECT_GT(rejections, 0u);
}

TEST(STRRT, DirectCandidateArrivesWhenTheGoalBecomesFree)
{
    // 7d_ball's goal configuration is inside the ball (of the planner's inflated model) until
    // t = 2.029; the optimum waits and then sweeps straight behind the ball. The direct candidate
    // (wait, then the straight motion at full speed, arriving at the first scanned time at which
    // the goal is free plus the temporal clearance) is exactly that. With shortcuts and the
    // pieces stage of retiming off, retiming alone arrives at 2.1 - 2.4 s; with the direct
    // candidate every seed arrives within three time steps of 2.029, certified, and the
    // post-processing stops there.
    for (std::uint32_t seed = 1; seed <= 5; ++seed)
    {
        SCOPED_TRACE("seed " + std::to_string(seed));
        DemoProblem p = makeProblem("7d_ball");
        auto planner = std::make_shared<STRRT>(p.si);
        planner->setSeed(seed);
        planner->setShortcutSolutions(false);
        planner->setRefinedRetiming(false);
        planner->setProblemDefinition(p.pdef);
        planner->setup();
        ASSERT_TRUE(planner->solve(ob::timedPlannerTerminationCondition(2.0)) == ob::PlannerStatus::EXACT_SOLUTION);
        expectGoodSolution(p, solutionPath(p));
        EXPECT_LE(arrival(solutionPath(p)), 2.029 + 0.03);
        EXPECT_EQ(planner->getEarlyStops(), 1u);
    }
}

TEST(STRRT, ArrivalBoundScansEveryFixedGoalKind)
{
    // q in [0, 10] at 1 m/s from q = 0 at t = 0; q >= 5, the goal configuration q = 5 among
    // them, is covered while t < 7. For a GoalState, a GoalStates and a TimedGoal with a
    // fixed configuration the scan finds it free at 7 s (within 0.1 / 64 s) and the direct
    // candidate (wait about 2.1 s, then 5 s at full speed) arrives one temporal clearance (a time
    // step, 0.1 s) later; the post-processing stops there. A GoalLazySamples, whose set of configurations may still grow, gets no scan:
    // its bound is the earliest reachable arrival (5 s), so nothing stops early.
    for (const std::string kind : {"GoalState", "GoalStates", "TimedGoal", "GoalLazySamples"})
    {
        SCOPED_TRACE(kind);
        auto space = std::make_shared<ompl_st::SpaceTimeStateSpace>(st_test::realSpace(1, 0.0, 10.0), 1.0);
        auto si = std::make_shared<ob::SpaceInformation>(space);
        si->setStateValidityChecker([](const ob::State *s) {
            const double q = ompl_st::SpaceTimeStateSpace::getSpaceComponent(s)
                                 ->as<ob::RealVectorStateSpace::StateType>()
                                 ->values[0];
            return q < 5.0 || st_test::timeOf(s) >= 7.0;
        });
        si->setMotionValidator(std::make_shared<ompl_st::SpaceTimeMotionValidator>(si));
        si->setup();
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        ob::ScopedState<> start(space), goal(space);
        start[0] = 0.0;
        start[1] = 0.0;
        goal[0] = 5.0;
        goal[1] = 8.0;  // a valid time (GoalLazySamples keeps only valid samples); the planner chooses its own
        pdef->addStartState(start);
        if (kind == "GoalState")
            pdef->setGoalState(goal);
        else if (kind == "GoalStates")
        {
            auto goals = std::make_shared<ob::GoalStates>(si);
            goals->addState(goal);
            pdef->setGoal(goals);
        }
        else if (kind == "TimedGoal")
        {
            auto timed = std::make_shared<ompl_st::TimedGoal>(si);
            timed->addConfiguration({5.0});
            pdef->setGoal(timed);
        }
        else
        {
            // The sampling thread owns copies of all it uses (it may outlive this scope's states);
            // it adds the one goal state and stops.
            pdef->setGoal(
                std::make_shared<ob::GoalLazySamples>(si, [space](const ob::GoalLazySamples *lazy, ob::State *out) {
                    space->copyFromReals(out, {5.0, 8.0});
                    return lazy->getStateCount() == 0;
                }));
        }
        auto planner = std::make_shared<STRRT>(si);
        planner->setSeed(3);
        planner->setProblemDefinition(pdef);
        planner->setup();
        ASSERT_TRUE(planner->solve(ob::timedPlannerTerminationCondition(2.0)) == ob::PlannerStatus::EXACT_SOLUTION);
        const auto &path = *pdef->getSolutionPath()->as<og::PathGeometric>();
        EXPECT_GE(arrival(path), 7.0);
        const std::string dense = st_test::checkPathDense(
            path, {1.0}, [](const std::vector<double> &q, double t) { return q[0] < 5.0 || t >= 7.0; });
        EXPECT_TRUE(dense.empty()) << dense;
        if (kind == "GoalLazySamples")
            EXPECT_EQ(planner->getEarlyStops(), 0u);
        else
        {
            EXPECT_LE(arrival(path), 7.1 + 1e-9);
            EXPECT_EQ(planner->getEarlyStops(), 1u);
        }
    }
}

TEST(STRRT, EarlyStopStillReturnsCertifiedPaths)
{
    // stop_slack 1: the post-processing stops as soon as a candidate's duration is within twice
    // the bound's, often at the tree's own path. What is returned is still certified on the fine
    // grid: on problems checked at OMPL's default resolution with their exact obstacles, every
    // path passes 10x and 100x finer checks of its own.
    std::uint64_t stops = 0;
    for (const std::string name : {"door2d", "per_joint_limits", "moving_discs", "narrow_passage"})
        for (std::uint32_t seed = 1; seed <= 5; ++seed)
        {
            SCOPED_TRACE(name + " seed " + std::to_string(seed));
            DemoProblem p = makeProblem(name);
            auto planner = std::make_shared<STRRT>(p.si);
            planner->setSeed(seed);
            planner->setStopSlack(1.0);
            planner->setProblemDefinition(p.pdef);
            planner->setup();
            ASSERT_TRUE(planner->solve(ob::timedPlannerTerminationCondition(2.0)) == ob::PlannerStatus::EXACT_SOLUTION);
            expectGoodSolution(p, solutionPath(p));
            stops += planner->getEarlyStops();
        }
    EXPECT_GE(stops, 10u);
}

TEST(STRRT, AnytimeNeverClaimsAnArrivalBelowTheOptimum)
{
    // Problems whose optimum is known exactly: every reported arrival is at least the optimum, and
    // every reported path passes the problem's own checker 100x finer (before the certification,
    // door2d's anytime paths came out at 0.997 x the optimum, through the wall).
    for (const std::string name : {"door2d", "late_goal_region", "per_joint_limits", "1d", "goal_window"})
        for (std::uint32_t seed : {1u, 2u})
        {
            SCOPED_TRACE(name + " seed " + std::to_string(seed));
            DemoProblem p = makeProblem(name);
            ASSERT_TRUE(p.optimumKnown || name == "1d" || name == "goal_window");
            auto planner = makePlanner(p, seed, true);
            ASSERT_TRUE(planner->solve(ob::timedPlannerTerminationCondition(0.3)) == ob::PlannerStatus::EXACT_SOLUTION);
            for (const auto &h : planner->getSolutionHistory())
                EXPECT_GE(h.arrival, p.bestKnownArrival - 1e-9);
            for (const auto &sol : p.pdef->getSolutions())
            {
                const auto &path = *sol.path_->as<og::PathGeometric>();
                EXPECT_GE(arrival(path), p.bestKnownArrival - 1e-9);
                const auto finer = ompl_st::demo::checkFiner(p, path, 100.0);
                EXPECT_TRUE(finer.valid) << finer.reason;
            }
            // And it gets close: within 5 % of the optimum's duration in 0.3 s.
            EXPECT_LE(planner->getBestArrivalTime() - p.startTime, 1.05 * (p.bestKnownArrival - p.startTime));
        }
}

TEST(STRRT, Door7dWithItsShortLateWindowIsSolved)
{
    // A 7-D wall with a hole open only for 8 <= t <= 14 (earliest arrival 7.94, optimum 11.04):
    // with the earlier time schedule (first batch to 1.2 x, the newest batch's range only) and a
    // range of 20 % of the extent, 16 of 50 seeds went unsolved in 1 s and the horizon ran to
    // thousands of seconds.
    for (std::uint32_t seed = 1; seed <= 10; ++seed)
    {
        SCOPED_TRACE("seed " + std::to_string(seed));
        DemoProblem p = makeProblem("door7d");
        auto planner = makePlanner(p, seed);
        ASSERT_TRUE(planner->solve(ob::timedPlannerTerminationCondition(2.0)) == ob::PlannerStatus::EXACT_SOLUTION);
        expectGoodSolution(p, solutionPath(p));
        EXPECT_LT(planner->getCurrentTimeBound(), 200.0);
    }
}

TEST(STRRT, EarlyTimesKeepTheirWeightWhileTheHorizonGrows)
{
    // Unsolvable in time (the door never opens in the time the robot has; a wall across the space)
    // so the horizon keeps growing: the goal roots' arrival times must still land in the first
    // batch's range [t_lo, 2 t_lo] often (the log-uniform draw), not only with the share that range
    // has of the whole horizon.
    auto space = std::make_shared<ompl_st::SpaceTimeStateSpace>(st_test::realSpace(1, 0.0, 10.0), 1.0);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([](const ob::State *s) {
        const double q =
            ompl_st::SpaceTimeStateSpace::getSpaceComponent(s)->as<ob::RealVectorStateSpace::StateType>()->values[0];
        return q < 4.9 || q > 5.1;
    });
    si->setup();
    for (bool early : {false, true})
    {
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        ob::ScopedState<> start(space), goal(space);
        start[0] = 1.0;
        start[1] = 0.0;
        goal[0] = 9.0;
        goal[1] = 0.0;
        pdef->addStartState(start);
        pdef->setGoalState(goal);
        auto planner = std::make_shared<STRRT>(si);
        planner->setSeed(3);
        planner->setSampleEarlyTimes(early);
        planner->setProblemDefinition(pdef);
        planner->setup();
        // A fixed number of iterations (not seconds): the same horizon in every build.
        const STRRT *raw = planner.get();
        EXPECT_FALSE(planner->solve(ob::PlannerTerminationCondition([raw] { return raw->getIterations() >= 20000; })) ==
                     ob::PlannerStatus::EXACT_SOLUTION);
        ob::PlannerData data(si);
        planner->getPlannerData(data);
        unsigned int roots = 0, early8to16 = 0;
        for (unsigned int i = 0; i < data.numVertices(); ++i)
            if (data.isGoalVertex(i))
            {
                ++roots;
                const double t = ompl_st::SpaceTimeStateSpace::getStateTime(data.getVertex(i).getState());
                early8to16 += t <= 16.0 + 1e-9 ? 1u : 0u;
            }
        ASSERT_GT(roots, 50u);
        EXPECT_GT(planner->getCurrentTimeBound(), 100.0) << "the horizon did not grow";
        const double share = static_cast<double>(early8to16) / roots;
        std::cout << "[ horizon  ] early sampling " << early << ": " << roots << " goal roots, " << 100.0 * share
                  << " % of them in [t_lo, 2 t_lo], bound " << planner->getCurrentTimeBound() << " s\n";
        if (early)
            EXPECT_GT(share, 0.2) << roots << " roots";
        else
            EXPECT_LT(share, 0.1) << roots << " roots";
    }
}

TEST(STRRT, ProbeBatchComesBeforeTheFirstBatch)
{
    // 2d_door: earliest arrival t_lo = 9 (9 m at 1 m/s), duration scale D = 9. The first batch
    // reaches t_lo + (2 - 1) D = 18; a probe batch of factor 1.2 comes first with t_lo + 0.2 D.
    for (const double probe : {1.0, 1.2})
    {
        DemoProblem p = makeProblem("2d_door");
        STRRT planner(p.si);
        planner.setProblemDefinition(p.pdef);
        planner.setTimeBoundProbe(probe);
        planner.setup();
        // One iteration: the first goal root makes the earliest arrival known and sets batch 0.
        int calls = 0;
        planner.solve(ob::PlannerTerminationCondition([&calls] { return calls++ >= 1; }));
        EXPECT_NEAR(planner.getCurrentTimeBound(), probe > 1.0 ? 10.8 : 18.0, 1e-9) << probe;
    }
}
