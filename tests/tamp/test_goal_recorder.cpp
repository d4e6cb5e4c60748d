// SPDX-License-Identifier: BSD-3-Clause
// GoalRecorder: the goal sampler of a segment search (solve budget, spacing of solves, and the
// earliest time a solution is a goal at, which a handover give's taker sets).
#include "GoalRecorder.h"

#include <gtest/gtest.h>

#include <memory>

using stamp::tamp::detail::GoalRecorder;

namespace
{
    /** A recorder whose k-th solve returns the configuration (k) and keyframes of cost k; the
        solution is ready from readyAt (a handover partner's arrival), when given. */
    GoalRecorder counting(int &solves, double readyAt = -1.0)
    {
        GoalRecorder recorder;
        recorder.state = std::make_shared<stamp::keyframes::GoalSamplerState>();
        auto state = recorder.state;
        recorder.inner = [&solves, state](double) -> std::optional<Eigen::VectorXd> {
            ++solves;
            stamp::keyframes::Keyframes kf;
            kf.cost = solves;
            state->lastKeyframes = kf;
            return Eigen::VectorXd::Constant(1, solves);
        };
        if (readyAt >= 0.0)
            recorder.readyFrom = [readyAt](const stamp::keyframes::Keyframes &) { return readyAt; };
        recorder.maxSolves = 3;
        recorder.maxFailures = 3;
        return recorder;
    }
}  // namespace

TEST(GoalRecorder, SolvesAreSpacedOnceAGoalIsKnown)
{
    int solves = 0;
    GoalRecorder recorder = counting(solves);
    // Calls 1, 2 and 4 solve; call 3 re-offers a configuration found before.
    for (int call = 1; call <= 4; ++call)
        ASSERT_TRUE(recorder(1.0).has_value()) << "call " << call;
    EXPECT_EQ(solves, 3);
    EXPECT_EQ(recorder.found.size(), 3u);
    const auto q = recorder(2.0);  // the budget is spent: one of the three, with its keyframes
    ASSERT_TRUE(q.has_value());
    const stamp::keyframes::Keyframes *kf = recorder.keyframesFor(*q);
    ASSERT_NE(kf, nullptr);
    EXPECT_EQ(kf->cost, (*q)[0]);
    EXPECT_EQ(solves, 3);
}

TEST(GoalRecorder, ASolutionTooEarlyForThePartnerWaitsForALaterTime)
{
    // A give solved for t = 1, 2, 3 whose taker can be there only from t = 5: nothing is a goal
    // before 5, the solutions are kept (the search is not told to give up), and from 5 on they
    // are offered. (Before, each was thrown away as a failure and the segment stopped after three.)
    int solves = 0;
    GoalRecorder recorder = counting(solves, 5.0);
    for (const double t : {1.0, 2.0, 3.0})
        EXPECT_FALSE(recorder(t).has_value()) << "t = " << t;
    EXPECT_EQ(solves, 3);
    EXPECT_FALSE(recorder.exhausted());
    EXPECT_EQ(recorder.found.size(), 3u);
    EXPECT_FALSE(recorder(4.9).has_value());
    const auto q = recorder(5.0);
    ASSERT_TRUE(q.has_value());
    ASSERT_NE(recorder.keyframesFor(*q), nullptr);
    EXPECT_EQ(solves, 3);  // offered, not solved again
}

TEST(GoalRecorder, ASolutionReadyOnlyBeyondTheHorizonIsAFailure)
{
    int solves = 0;
    GoalRecorder recorder = counting(solves, 50.0);
    recorder.latest = 40.0;
    for (const double t : {1.0, 2.0, 3.0})
        EXPECT_FALSE(recorder(t).has_value());
    EXPECT_TRUE(recorder.exhausted());
    EXPECT_TRUE(recorder.found.empty());
    EXPECT_NE(recorder.lastFailure.find("cannot arrive in time"), std::string::npos) << recorder.lastFailure;
    EXPECT_FALSE(recorder(60.0).has_value());  // no more solves after maxFailures
    EXPECT_EQ(solves, 3);
}

TEST(GoalRecorder, AVetoedSolutionIsAFailureWithItsReason)
{
    int solves = 0;
    GoalRecorder recorder = counting(solves);
    recorder.veto = [](const stamp::keyframes::Keyframes &kf) {
        return kf.cost < 2.5 ? std::string("shut in") : std::string();
    };
    EXPECT_FALSE(recorder(1.0).has_value());
    EXPECT_FALSE(recorder(1.0).has_value());
    EXPECT_EQ(recorder.lastFailure, "shut in");
    EXPECT_EQ(recorder.consecutiveFailures, 2u);
    const auto q = recorder(1.0);
    ASSERT_TRUE(q.has_value());
    EXPECT_EQ((*q)[0], 3.0);
    EXPECT_EQ(recorder.consecutiveFailures, 0u);
}
