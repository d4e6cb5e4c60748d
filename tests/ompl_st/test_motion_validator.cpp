// SPDX-License-Identifier: BSD-3-Clause
// Unit tests of ompl_st::SpaceTimeMotionValidator: time direction, velocity limits, moving obstacles
// met while waiting (time resolution), the lastValid overload and the segment count.
#include <gtest/gtest.h>

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>

#include <cmath>
#include <limits>
#include <memory>
#include <atomic>
#include <chrono>
#include <functional>
#include <random>
#include <thread>

#include "ompl_st/SpaceTimeMotionValidator.h"
#include "ompl_st/SpaceTimeStateSpace.h"
#include "st_test_util.h"

namespace ob = ompl::base;
using ompl_st::SpaceTimeMotionValidator;
using ompl_st::SpaceTimeStateSpace;

namespace
{
    // q in [0, 10], |dq/dt| <= 1. An obstacle of half-width 0.5 moves along q with centre c(t) = t:
    // (q, t) is in collision iff |q - t| < 0.5. Spatial resolution 0.01 * 10 = 0.1, so the default
    // time resolution is 0.1 / 1 = 0.1 s.
    class SpaceTimeMotionValidatorTest : public ::testing::Test
    {
    protected:
        void SetUp() override
        {
            space_ = std::make_shared<SpaceTimeStateSpace>(st_test::realSpace(1, 0.0, 10.0), 1.0);
            si_ = std::make_shared<ob::SpaceInformation>(space_);
            si_->setStateValidityChecker([](const ob::State *s) {
                const double q =
                    SpaceTimeStateSpace::getSpaceComponent(s)->as<ob::RealVectorStateSpace::StateType>()->values[0];
                return std::abs(q - SpaceTimeStateSpace::getStateTime(s)) >= 0.5;
            });
            mv_ = std::make_shared<SpaceTimeMotionValidator>(si_);
            si_->setMotionValidator(mv_);
            si_->setup();
        }

        ob::ScopedState<> st(double q, double t) const
        {
            ob::ScopedState<> s(space_);
            s[0] = q;
            s[1] = t;
            return s;
        }

        // Both overloads, which must agree.
        bool both(const ob::ScopedState<> &a, const ob::ScopedState<> &b)
        {
            const bool plain = mv_->checkMotion(a.get(), b.get());
            ob::ScopedState<> last(space_);
            std::pair<ob::State *, double> lastValid{last.get(), -1.0};
            const bool withLast = mv_->checkMotion(a.get(), b.get(), lastValid);
            EXPECT_EQ(plain, withLast) << "the two checkMotion overloads disagree";
            if (withLast)
            {
                EXPECT_EQ(lastValid.second, -1.0) << "lastValid must not be touched on success";
            }
            return plain && withLast;
        }

        std::shared_ptr<SpaceTimeStateSpace> space_;
        ob::SpaceInformationPtr si_;
        std::shared_ptr<SpaceTimeMotionValidator> mv_;
    };
}  // namespace

TEST_F(SpaceTimeMotionValidatorTest, ValidMotionsPassBothOverloads)
{
    // Ahead of the obstacle: from 9 to 7 in 2 s at exactly the speed limit.
    EXPECT_TRUE(both(st(9, 0), st(7, 2)));
    // Waiting where the obstacle never comes during the wait.
    EXPECT_TRUE(both(st(9, 0), st(9, 8)));
    // Zero-duration, zero-length motion.
    EXPECT_TRUE(both(st(9, 1), st(9, 1)));
    // Behind the obstacle.
    EXPECT_TRUE(both(st(0, 2), st(1, 3)));
}

TEST_F(SpaceTimeMotionValidatorTest, BackwardsInTimeIsInvalid)
{
    EXPECT_FALSE(both(st(9, 5), st(9, 4)));
    EXPECT_FALSE(both(st(9, 5), st(8.5, 4)));
    EXPECT_FALSE(both(st(9, 5), st(8, 5)));  // instantaneous jump

    ob::ScopedState<> last(space_);
    std::pair<ob::State *, double> lastValid{last.get(), -1.0};
    EXPECT_FALSE(mv_->checkMotion(st(9, 5).get(), st(9, 4).get(), lastValid));
    EXPECT_EQ(lastValid.second, 0.0);
    EXPECT_TRUE(space_->equalStates(last.get(), st(9, 5).get()));
}

TEST_F(SpaceTimeMotionValidatorTest, VelocityViolationIsInvalid)
{
    EXPECT_FALSE(both(st(9, 0), st(6, 2)));  // 1.5 per second
    EXPECT_FALSE(both(st(9, 0), st(7, 1.9)));
    ob::ScopedState<> last(space_);
    std::pair<ob::State *, double> lastValid{last.get(), -1.0};
    EXPECT_FALSE(mv_->checkMotion(st(9, 0).get(), st(6, 2).get(), lastValid));
    EXPECT_EQ(lastValid.second, 0.0);
}

TEST_F(SpaceTimeMotionValidatorTest, InvalidEndStateIsInvalid)
{
    // At t = 5 the obstacle is centred on q = 5.
    EXPECT_FALSE(both(st(8, 2), st(5, 5)));
}

TEST_F(SpaceTimeMotionValidatorTest, ObstacleCrossingAWaitingRobotIsDetected)
{
    // Same configuration, different times: no spatial resolution would ever catch this; the
    // obstacle sweeps over q = 5 during t in (4.5, 5.5).
    EXPECT_FALSE(both(st(5, 0), st(5, 10)));
    // Almost waiting: 0.05 of motion is below one spatial segment.
    EXPECT_FALSE(both(st(5, 0), st(5.05, 10)));
    // The same waits before the obstacle arrives are fine.
    EXPECT_TRUE(both(st(5, 0), st(5, 4.4)));
    EXPECT_TRUE(both(st(5, 5.6), st(5, 10)));
}

TEST_F(SpaceTimeMotionValidatorTest, LastValidOfAWaitingRobot)
{
    const double contact = 4.5;  // |5 - t| < 0.5 from t = 4.5 on
    const double res = mv_->getTimeResolution();
    ASSERT_NEAR(res, 0.1, 1e-12);
    ob::ScopedState<> last(space_);
    std::pair<ob::State *, double> lastValid{last.get(), -1.0};
    ASSERT_FALSE(mv_->checkMotion(st(5, 0).get(), st(5, 10).get(), lastValid));
    const double tLast = 10.0 * lastValid.second;
    EXPECT_LE(tLast, contact + 1e-9);
    EXPECT_GE(tLast, contact - res - 1e-9);
    // The reported state is the state at that fraction, and is valid.
    EXPECT_NEAR(SpaceTimeStateSpace::getStateTime(last.get()), tLast, 1e-9);
    EXPECT_DOUBLE_EQ(last[0], 5.0);
    EXPECT_TRUE(si_->isValid(last.get()));

    // lastValid.first may be null (OMPL allows it): only the fraction is reported.
    std::pair<ob::State *, double> fractionOnly{nullptr, -1.0};
    ASSERT_FALSE(mv_->checkMotion(st(5, 0).get(), st(5, 10).get(), fractionOnly));
    EXPECT_DOUBLE_EQ(fractionOnly.second, lastValid.second);
}

TEST_F(SpaceTimeMotionValidatorTest, LastValidOfAMovingRobot)
{
    // Robot q(t) = 8 - 0.6 t meets the obstacle edge t + 0.5 at t = 7.5 / 1.6.
    const double contact = 7.5 / 1.6;
    const double res = mv_->getTimeResolution();
    ob::ScopedState<> last(space_);
    std::pair<ob::State *, double> lastValid{last.get(), -1.0};
    ASSERT_FALSE(mv_->checkMotion(st(8, 0).get(), st(2, 10).get(), lastValid));
    ASSERT_GE(lastValid.second, 0.0);
    ASSERT_LT(lastValid.second, 1.0);
    const double tLast = SpaceTimeStateSpace::getStateTime(last.get());
    EXPECT_NEAR(tLast, 10.0 * lastValid.second, 1e-9);
    EXPECT_LE(tLast, contact + 1e-9);
    EXPECT_GE(tLast, contact - res - 1e-9);
    EXPECT_NEAR(last[0], 8.0 - 0.6 * tLast, 1e-9);
    EXPECT_TRUE(si_->isValid(last.get()));
    // The prefix up to the last valid state is itself a valid motion.
    EXPECT_TRUE(mv_->checkMotion(st(8, 0).get(), last.get()));
}

TEST_F(SpaceTimeMotionValidatorTest, OverloadsAgreeOnRandomMotions)
{
    std::mt19937 gen(7);
    std::uniform_real_distribution<double> q(0.0, 10.0), t(0.0, 12.0);
    int valid = 0, invalid = 0;
    for (int i = 0; i < 500; ++i)
    {
        auto a = st(q(gen), t(gen)), b = st(q(gen), t(gen));
        if (!si_->isValid(a.get()))
            continue;
        (both(a, b) ? valid : invalid)++;
    }
    EXPECT_GT(valid, 10);
    EXPECT_GT(invalid, 10);
}

TEST_F(SpaceTimeMotionValidatorTest, ParallelChecksGiveTheAnswersOfOneThread)
{
    // A second validator on the same space whose motions are shared out between two callers of
    // each check (the calling thread and a std::thread): the same verdicts and the same last
    // valid states as the sequential one, on random motions; and the second thread does check
    // states (the work is shared, not only handed over).
    const auto invalidAt = [](const ob::State *s) {
        const double q =
            SpaceTimeStateSpace::getSpaceComponent(s)->as<ob::RealVectorStateSpace::StateType>()->values[0];
        return std::abs(q - SpaceTimeStateSpace::getStateTime(s)) >= 0.5;
    };
    std::atomic<int> secondChecks{0};
    SpaceTimeMotionValidator::ParallelChecks checks;
    // Slow checks (as true collision checks are), so that the helper thread gets to take part.
    checks.checkers = {[&](const ob::State *s) {
                           std::this_thread::sleep_for(std::chrono::microseconds(20));
                           return invalidAt(s);
                       },
                       [&](const ob::State *s) {
                           ++secondChecks;
                           std::this_thread::sleep_for(std::chrono::microseconds(20));
                           return invalidAt(s);
                       }};
    checks.run = [](const std::function<void(unsigned int)> &job) {
        std::thread helper([&job] { job(1); });
        job(0);
        helper.join();
    };
    checks.minStates = 4;
    SpaceTimeMotionValidator parallel(si_);
    parallel.setParallelChecks(checks);
    ASSERT_TRUE(parallel.hasParallelChecks());
    std::mt19937 gen(17);
    std::uniform_real_distribution<double> q(0.0, 10.0), t(0.0, 12.0);
    int valid = 0, invalid = 0;
    for (int i = 0; i < 400; ++i)
    {
        auto a = st(q(gen), t(gen)), b = st(q(gen), t(gen));
        if (!si_->isValid(a.get()))
            continue;
        const bool plain = mv_->checkMotion(a.get(), b.get());
        ASSERT_EQ(parallel.checkMotion(a.get(), b.get()), plain) << "motion " << i;
        ob::ScopedState<> lastOne(space_), lastShared(space_);
        std::pair<ob::State *, double> one{lastOne.get(), -1.0}, shared{lastShared.get(), -1.0};
        ASSERT_EQ(mv_->checkMotion(a.get(), b.get(), one), parallel.checkMotion(a.get(), b.get(), shared));
        if (!plain)
        {
            ASSERT_EQ(one.second, shared.second) << "motion " << i;
            ASSERT_EQ(lastOne[0], lastShared[0]);
            ASSERT_EQ(lastOne[1], lastShared[1]);
        }
        (plain ? valid : invalid)++;
    }
    EXPECT_GT(valid, 10);
    EXPECT_GT(invalid, 10);
    EXPECT_GT(secondChecks.load(), 0);
    // Removing it: a single checker is no parallel checking.
    parallel.setParallelChecks({});
    EXPECT_FALSE(parallel.hasParallelChecks());
}

TEST_F(SpaceTimeMotionValidatorTest, ParallelChecksTestTheEndStateItself)
{
    // Interpolating a motion to fraction 1 can round its end off by an ulp (0.4 -> 0.1 gives
    // 0.09999999999999998): a shared check that tested that instead of the end state would judge
    // another state than the sequential check does (at pavilion m = 8 such an ulp decided a
    // grazing contact, and the plan changed with the number of threads). A checker that rejects
    // exactly the rounded state tells them apart.
    const auto a = st(0.4, 0.0), b = st(0.1, 0.5);
    ob::ScopedState<> end(space_);
    space_->interpolate(a.get(), b.get(), 1.0, end.get());
    const double rounded = end[0];
    ASSERT_NE(rounded, 0.1) << "this space's interpolation does not round here; pick another motion";
    const auto rejectsRounded = [rounded](const ob::State *s) {
        return SpaceTimeStateSpace::getSpaceComponent(s)->as<ob::RealVectorStateSpace::StateType>()->values[0] !=
               rounded;
    };
    si_->setStateValidityChecker(rejectsRounded);
    si_->setup();
    SpaceTimeMotionValidator::ParallelChecks checks;
    checks.checkers = {rejectsRounded, rejectsRounded};
    checks.run = [](const std::function<void(unsigned int)> &job) { job(0); };  // worker 1 may stay out
    checks.minStates = 2;
    SpaceTimeMotionValidator parallel(si_);
    parallel.setParallelChecks(checks);
    ASSERT_GE(mv_->segmentCount(a.get(), b.get()), 2u);
    EXPECT_TRUE(mv_->checkMotion(a.get(), b.get()));
    EXPECT_TRUE(parallel.checkMotion(a.get(), b.get()));
}

TEST_F(SpaceTimeMotionValidatorTest, TimeResolutionControlsSegmentCount)
{
    auto a = st(5, 0), b = st(5, 10);
    const unsigned int defaultCount = mv_->segmentCount(a.get(), b.get());
    EXPECT_GE(defaultCount, 100u);  // 10 s at 0.1 s
    EXPECT_LE(defaultCount, 101u);

    mv_->setTimeResolution(0.5);
    EXPECT_DOUBLE_EQ(mv_->getTimeResolution(), 0.5);
    EXPECT_EQ(mv_->segmentCount(a.get(), b.get()), 20u);
    mv_->setTimeResolution(0.0625);
    EXPECT_EQ(mv_->segmentCount(a.get(), b.get()), 160u);
    // The spatial resolution still applies to fast motions: 9 of distance at 0.1 in 9 s at 2 s.
    mv_->setTimeResolution(2.0);
    EXPECT_EQ(
        mv_->segmentCount(st(0, 0).get(), st(9, 9).get()),
        space_->getSpaceComponentSpace()->validSegmentCount(SpaceTimeStateSpace::getSpaceComponent(st(0, 0).get()),
                                                            SpaceTimeStateSpace::getSpaceComponent(st(9, 9).get())));
    // <= 0 restores the default.
    mv_->setTimeResolution(0.0);
    EXPECT_NEAR(mv_->getTimeResolution(), 0.1, 1e-12);
    EXPECT_EQ(mv_->segmentCount(a.get(), b.get()), defaultCount);
    mv_->setTimeResolution(-3.0);
    EXPECT_NEAR(mv_->getTimeResolution(), 0.1, 1e-12);
}

TEST_F(SpaceTimeMotionValidatorTest, TimeResolutionIsUsedByCheckMotion)
{
    // With samples only every 2 s (t = 2, 4, 6, 8, 10) the 1 s long pass of the obstacle over a
    // waiting robot falls between two samples; the default resolution catches it.
    mv_->setTimeResolution(2.0);
    EXPECT_TRUE(mv_->checkMotion(st(5, 0).get(), st(5, 10).get()));
    mv_->setTimeResolution(0.0);
    EXPECT_FALSE(mv_->checkMotion(st(5, 0).get(), st(5, 10).get()));
}

TEST_F(SpaceTimeMotionValidatorTest, ObstacleSpeedSetsTheTimeResolution)
{
    // Segment 0.1: an obstacle at u crosses one segment in 0.1 / u.
    mv_->setMaxObstacleSpeed(4.0);
    EXPECT_DOUBLE_EQ(mv_->getMaxObstacleSpeed(), 4.0);
    EXPECT_NEAR(mv_->getTimeResolution(), 0.025, 1e-12);
    EXPECT_EQ(mv_->segmentCount(st(5, 0).get(), st(5, 10).get()), 400u);
    // An explicit time step takes precedence; removing it brings the obstacle speed back.
    mv_->setTimeResolution(0.5);
    EXPECT_DOUBLE_EQ(mv_->getTimeResolution(), 0.5);
    mv_->setTimeResolution(0.0);
    EXPECT_NEAR(mv_->getTimeResolution(), 0.025, 1e-12);
    // <= 0 or not finite: the default (the robot's own speed limit, 1).
    mv_->setMaxObstacleSpeed(0.0);
    EXPECT_NEAR(mv_->getTimeResolution(), 0.1, 1e-12);
    mv_->setMaxObstacleSpeed(-2.0);
    EXPECT_NEAR(mv_->getTimeResolution(), 0.1, 1e-12);
    mv_->setMaxObstacleSpeed(std::numeric_limits<double>::infinity());
    EXPECT_NEAR(mv_->getTimeResolution(), 0.1, 1e-12);
}

namespace
{
    // q in [0, 10], |dq/dt| <= 1; an obstacle of half-width 0.5 moving at 40 m/s, centre
    // c(t) = 40 t - 200: it covers q = 5 only for t in (5.1125, 5.1375), 25 ms, between two states
    // of the default 0.1 s check of a robot waiting at q = 5.
    struct FastObstacle
    {
        FastObstacle()
        {
            space = std::make_shared<SpaceTimeStateSpace>(st_test::realSpace(1, 0.0, 10.0), 1.0);
            si = std::make_shared<ob::SpaceInformation>(space);
            si->setStateValidityChecker([](const ob::State *s) {
                const double q =
                    SpaceTimeStateSpace::getSpaceComponent(s)->as<ob::RealVectorStateSpace::StateType>()->values[0];
                return std::abs(q - (40.0 * SpaceTimeStateSpace::getStateTime(s) - 200.0)) >= 0.5;
            });
            mv = std::make_shared<SpaceTimeMotionValidator>(si);
            si->setMotionValidator(mv);
            si->setup();
            wait0 = std::make_unique<ob::ScopedState<>>(space);
            wait1 = std::make_unique<ob::ScopedState<>>(space);
            (*wait0)[0] = 5.0;
            (*wait0)[1] = 0.0;
            (*wait1)[0] = 5.0;
            (*wait1)[1] = 10.0;
        }
        std::shared_ptr<SpaceTimeStateSpace> space;
        ob::SpaceInformationPtr si;
        std::shared_ptr<SpaceTimeMotionValidator> mv;
        std::unique_ptr<ob::ScopedState<>> wait0, wait1;
    };
}  // namespace

TEST(SpaceTimeMotionValidatorFastObstacle, MissedByDefaultCaughtWithItsSpeed)
{
    FastObstacle f;
    EXPECT_TRUE(f.mv->checkMotion(f.wait0->get(), f.wait1->get())) << "the default step was expected to miss it";
    f.mv->setMaxObstacleSpeed(40.0);  // one segment (0.1) per 2.5 ms
    EXPECT_FALSE(f.mv->checkMotion(f.wait0->get(), f.wait1->get()));
}

TEST(SpaceTimeMotionValidatorFastObstacle, RefinedCheckCatchesWhatTheCoarseOneMisses)
{
    FastObstacle f;
    EXPECT_TRUE(f.mv->checkMotion(f.wait0->get(), f.wait1->get()));
    EXPECT_TRUE(f.mv->checkMotionRefined(f.wait0->get(), f.wait1->get(), 1));    // factor 1: checkMotion
    EXPECT_TRUE(f.mv->checkMotionRefined(f.wait0->get(), f.wait1->get(), 2));    // 50 ms: still between
    EXPECT_FALSE(f.mv->checkMotionRefined(f.wait0->get(), f.wait1->get(), 10));  // 10 ms: caught
    EXPECT_FALSE(f.mv->checkMotionRefined(f.wait0->get(), f.wait1->get(), 100));
    // The refined check keeps the velocity limit and the direction of time.
    ob::ScopedState<> fast(f.space);
    fast[0] = 9.0;
    fast[1] = 1.0;
    EXPECT_FALSE(f.mv->checkMotionRefined(f.wait0->get(), fast.get(), 100));
    EXPECT_FALSE(f.mv->checkMotionRefined(f.wait1->get(), f.wait0->get(), 100));
}

TEST(SpaceTimeMotionValidatorConstruction, NeedsASpaceTimeStateSpace)
{
    auto si = std::make_shared<ob::SpaceInformation>(st_test::realSpace(2, 0.0, 1.0));
    EXPECT_ANY_THROW(SpaceTimeMotionValidator mv(si));
    EXPECT_ANY_THROW(SpaceTimeMotionValidator mv(si.get()));
}

namespace
{
    // The moving obstacle of SpaceTimeMotionValidatorTest (|q - t| < 0.5 is in collision, robot
    // and obstacle at speed 1), with a validity checker that counts its calls, and its exact
    // space-time clearance: |q - t| - 0.5 >= d + 1 |dt| keeps a state free (u = 1).
    struct CountedObstacle
    {
        CountedObstacle()
        {
            space = std::make_shared<SpaceTimeStateSpace>(st_test::realSpace(1, 0.0, 10.0), 1.0);
            si = std::make_shared<ob::SpaceInformation>(space);
            si->setStateValidityChecker([this](const ob::State *s) {
                ++calls;
                return std::abs(q(s) - SpaceTimeStateSpace::getStateTime(s)) >= 0.5;
            });
            mv = std::make_shared<SpaceTimeMotionValidator>(si);
            si->setMotionValidator(mv);
            si->setup();
        }
        static double q(const ob::State *s)
        {
            return SpaceTimeStateSpace::getSpaceComponent(s)->as<ob::RealVectorStateSpace::StateType>()->values[0];
        }
        /** A lower bound on the clearance: half the exact one (the speeds add up to at most 2). */
        double clearance(const ob::State *s) const
        {
            return 0.5 * (std::abs(q(s) - SpaceTimeStateSpace::getStateTime(s)) - 0.5);
        }
        ob::ScopedState<> st(double qv, double t) const
        {
            ob::ScopedState<> s(space);
            s[0] = qv;
            s[1] = t;
            return s;
        }
        std::shared_ptr<SpaceTimeStateSpace> space;
        ob::SpaceInformationPtr si;
        std::shared_ptr<SpaceTimeMotionValidator> mv;
        unsigned long calls{0};
    };
}  // namespace

TEST(SpaceTimeMotionValidatorClearance, SameAnswersWithFarFewerChecks)
{
    // Random motions: with a correct clearance bound every check (plain, 100x refined, shifted)
    // gives the same answer as without it; the bound only skips states that are known to be free.
    CountedObstacle plain, bounded;
    bounded.mv->setClearance([&bounded](const ob::State *s) { return bounded.clearance(s); });
    EXPECT_TRUE(bounded.mv->hasClearance());
    EXPECT_FALSE(plain.mv->hasClearance());
    EXPECT_DOUBLE_EQ(bounded.mv->getClearanceSpeed(), 1.0);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> q(0.0, 10.0), dt(0.0, 3.0);
    unsigned int accepted = 0, rejected = 0;
    for (int i = 0; i < 300; ++i)
    {
        const double q0 = q(rng), t0 = q(rng), span = dt(rng);
        std::uniform_real_distribution<double> q1(std::max(0.0, q0 - span), std::min(10.0, q0 + span));
        const auto a0 = plain.st(q0, t0), b0 = plain.st(q1(rng), t0 + span);
        const auto a1 = bounded.st(a0[0], t0), b1 = bounded.st(b0[0], t0 + span);
        const bool motion = plain.mv->checkMotion(a0.get(), b0.get());
        EXPECT_EQ(motion, bounded.mv->checkMotion(a1.get(), b1.get())) << "motion " << i;
        EXPECT_EQ(plain.mv->checkMotionRefined(a0.get(), b0.get(), 100, 0.1),
                  bounded.mv->checkMotionRefined(a1.get(), b1.get(), 100, 0.1))
            << "motion " << i;
        EXPECT_EQ(plain.mv->checkMotionShifted(a0.get(), b0.get(), 0.1),
                  bounded.mv->checkMotionShifted(a1.get(), b1.get(), 0.1))
            << "motion " << i;
        (motion ? accepted : rejected) += 1;
    }
    EXPECT_GT(accepted, 30u);
    EXPECT_GT(rejected, 30u);
    EXPECT_LT(bounded.calls * 5, plain.calls) << bounded.calls << " vs " << plain.calls << " validity checks";
}

TEST(SpaceTimeMotionValidatorClearance, BallsCoverBothWaysAlongAMotion)
{
    // Waiting at q = 9 for 0 <= t <= 4, far from the obstacle (|q - t| >= 5), with a clearance
    // bound of 0.1 everywhere: the motion is 4 long in d + u |dt|. Covering forwards only takes
    // a probe every 0.1 (about 40); covering both ways, each probe's ball also reaches back to
    // the part covered before, one probe every 0.2 or so. (On the validator's own grid, 0.1 s
    // apart here, a ball covers only its own state and every state is probed either way.)
    CountedObstacle f;
    unsigned long probes = 0;
    f.mv->setClearance([&probes](const ob::State *) {
        ++probes;
        return 0.1;
    });
    const auto a = f.st(9.0, 0.0), b = f.st(9.0, 4.0);
    for (const unsigned int factor : {10u, 100u})
    {
        probes = 0;
        EXPECT_TRUE(f.mv->checkMotionRefined(a.get(), b.get(), factor));
        EXPECT_GE(probes, 15u) << factor;
        EXPECT_LE(probes, 24u) << factor;
    }
    EXPECT_EQ(f.calls, 2u);  // the end state, once per check; every grid state lies in a ball
    probes = 0;
    EXPECT_TRUE(f.mv->checkMotion(a.get(), b.get()));
    EXPECT_EQ(probes, 39u);
}

TEST(SpaceTimeMotionValidatorClearance, AnOverestimateIsTrusted)
{
    // The bound is trusted: one that claims the obstacle's states are free lets a crossing pass.
    // (What the contract means: a wrong bound is the user's error, not a check the validator
    // repeats; the demo problems' bounds are tested in test_strrt.cpp.)
    CountedObstacle f;
    const auto a = f.st(5.0, 0.0), b = f.st(5.0, 10.0);  // waits while the obstacle passes
    EXPECT_FALSE(f.mv->checkMotion(a.get(), b.get()));
    f.mv->setClearance([](const ob::State *) { return std::numeric_limits<double>::infinity(); });
    EXPECT_TRUE(f.mv->checkMotion(a.get(), b.get()));
    f.mv->setClearance({});  // removed again
    EXPECT_FALSE(f.mv->hasClearance());
    EXPECT_FALSE(f.mv->checkMotion(a.get(), b.get()));
}

TEST(SpaceTimeMotionValidatorClearance, ShiftedCheckSeesWhatTheMotionPassesCloseBy)
{
    // A robot at q = 2 from t = 2.6 to 2.9: the obstacle's trailing edge left q = 2 at t = 2.5, so
    // the motion is valid; shifted 0.2 s earlier (t = 2.4) it is not, shifted 0.05 s it still is.
    CountedObstacle f;
    const auto a = f.st(2.0, 2.6), b = f.st(2.0, 2.9);
    EXPECT_TRUE(f.mv->checkMotion(a.get(), b.get()));
    EXPECT_FALSE(f.mv->checkMotionShifted(a.get(), b.get(), 0.2));
    EXPECT_TRUE(f.mv->checkMotionShifted(a.get(), b.get(), 0.05));
    EXPECT_TRUE(f.mv->checkMotionShifted(a.get(), b.get(), 0.0));  // no clearance: nothing to check
    EXPECT_EQ(f.mv->checkMotionRefined(a.get(), b.get(), 10, 0.2), false);
    EXPECT_EQ(f.mv->checkMotionRefined(a.get(), b.get(), 10, 0.05), true);
}
