// SPDX-License-Identifier: BSD-3-Clause
// The order robots are offered a part in (tamp/planner/src/PlannerSupport.h, RobotOrder).
#include "PlannerSupport.h"

#include <gtest/gtest.h>

#include <cstddef>
#include <limits>
#include <vector>

namespace stamp::tamp::detail
{
    namespace
    {
        // Robot 0: free first, far from the part (arrives at 9 s). Robot 1: free later, beside it
        // (arrives at 5 s). Robot 2: free at 1 s, 3 s of drive (arrives at 4 s).
        const std::vector<RobotReadiness> kRobots = {{0.0, 9.0}, {4.5, 5.0}, {1.0, 4.0}};
    }  // namespace

    TEST(OfferOrder, AvailabilityByFreeTimeArrivalByArrival)
    {
        EXPECT_EQ(offerOrder(kRobots, 0.0, RobotOrder::Availability), (std::vector<std::size_t>{0, 2, 1}));
        EXPECT_EQ(offerOrder(kRobots, 0.0, RobotOrder::Arrival), (std::vector<std::size_t>{2, 1, 0}));
        // Neither looks at when the part can be picked.
        EXPECT_EQ(offerOrder(kRobots, 20.0, RobotOrder::Arrival), (std::vector<std::size_t>{2, 1, 0}));
    }

    TEST(OfferOrder, ReadinessRanksTheRobotsThatWouldWaitByTheirDrive)
    {
        // A part that can be picked at once: as by arrival.
        EXPECT_EQ(offerOrder(kRobots, 0.0, RobotOrder::Readiness), (std::vector<std::size_t>{2, 1, 0}));
        // Not before 6 s: robots 1 and 2 would both wait, robot 1 drives 0.5 s, robot 2 3 s.
        EXPECT_EQ(offerOrder(kRobots, 6.0, RobotOrder::Readiness), (std::vector<std::size_t>{1, 2, 0}));
        // Not before 10 s: all three would wait; by drive 0.5, 3, 9 s.
        EXPECT_EQ(offerOrder(kRobots, 10.0, RobotOrder::Readiness), (std::vector<std::size_t>{1, 2, 0}));
        // Equal drives keep the index order; an empty team gives an empty order.
        const std::vector<RobotReadiness> twins = {{2.0, 3.0}, {0.0, 1.0}};
        EXPECT_EQ(offerOrder(twins, 5.0, RobotOrder::Readiness), (std::vector<std::size_t>{0, 1}));
        EXPECT_EQ(offerOrder(twins, -std::numeric_limits<double>::infinity(), RobotOrder::Readiness),
                  (std::vector<std::size_t>{1, 0}));
        EXPECT_TRUE(offerOrder({}, 5.0, RobotOrder::Readiness).empty());
    }

    TEST(OfferOrder, RobotsOnStandbyComeAfterTheWorkingTeam)
    {
        // Robot 2 ranks first by every order, but it is on standby.
        std::vector<RobotReadiness> robots = kRobots;
        robots[2].standby = true;
        EXPECT_EQ(offerOrder(robots, 0.0, RobotOrder::Arrival), (std::vector<std::size_t>{1, 0, 2}));
        EXPECT_EQ(offerOrder(robots, 6.0, RobotOrder::Readiness), (std::vector<std::size_t>{1, 0, 2}));
        EXPECT_EQ(offerOrder(robots, 0.0, RobotOrder::Availability), (std::vector<std::size_t>{0, 1, 2}));
        // Offered like the others when they are not kept in reserve.
        EXPECT_EQ(offerOrder(robots, 0.0, RobotOrder::Arrival, false), (std::vector<std::size_t>{2, 1, 0}));
        // Among themselves, standby robots keep the order's ranking.
        robots[0].standby = true;
        EXPECT_EQ(offerOrder(robots, 0.0, RobotOrder::Arrival), (std::vector<std::size_t>{1, 2, 0}));
    }
}  // namespace stamp::tamp::detail
