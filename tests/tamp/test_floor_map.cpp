// SPDX-License-Identifier: BSD-3-Clause
// Floor connectivity of a mobile base among the finished building (tamp/planner/src/FloorMap.h).
#include "FloorMap.h"

#include <stamp/scene/RobotModel.h>
#include <stamp/tamp/Building.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace stamp::tamp::detail
{
    namespace
    {
        constexpr double kPi = 3.14159265358979323846;

        std::shared_ptr<const scene::RobotModel> model(const std::string &name)
        {
            return scene::RobotModel::loadFile(std::string(STAMP_RESOURCE_DIR) + "/robots/" + name + ".urdf");
        }

        /** A ring of `segments` upright boxes (inner radius 1 m, 0.15 m thick, 0.25 m high) like
            the well's first course, without the segments in `missing`. */
        std::vector<OrientedBox> ring(int segments, const std::vector<int> &missing, double bottom = 0.0)
        {
            std::vector<OrientedBox> boxes;
            const double step = 2.0 * kPi / segments;
            for (int j = 0; j < segments; ++j)
            {
                if (std::find(missing.begin(), missing.end(), j) != missing.end())
                    continue;
                OrientedBox box;
                const double mid = (j + 0.5) * step;
                box.half = Eigen::Vector3d(std::sin(0.5 * step), 0.075, 0.125);
                box.X_world_box.linear() =
                    Eigen::AngleAxisd(mid - 0.5 * kPi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
                box.X_world_box.translation() =
                    Eigen::Vector3d((std::cos(0.5 * step) + 0.075) * std::cos(mid),
                                    (std::cos(0.5 * step) + 0.075) * std::sin(mid), bottom + 0.125);
                boxes.push_back(box);
            }
            return boxes;
        }

        /** The wall's first course: six 0.5 x 0.25 x 0.14 m bricks along x at y = 0, x in [-1.63, 1.37]. */
        std::vector<OrientedBox> wallCourse()
        {
            std::vector<OrientedBox> boxes;
            for (int j = 0; j < 6; ++j)
            {
                OrientedBox box;
                box.half = Eigen::Vector3d(0.25, 0.125, 0.07);
                box.X_world_box.translation() = Eigen::Vector3d(-1.38 + 0.5 * j, 0.0, 0.07);
                boxes.push_back(box);
            }
            return boxes;
        }

        /** Horizontal distance from p to the nearest of the (axis-aligned) boxes. */
        double distanceToBoxes(const Eigen::Vector2d &p, const std::vector<OrientedBox> &boxes)
        {
            double best = 1e9;
            for (const OrientedBox &box : boxes)
            {
                const Eigen::Vector2d d =
                    ((p - box.X_world_box.translation().head<2>()).cwiseAbs() - box.half.head<2>()).cwiseMax(0.0);
                best = std::min(best, d.norm());
            }
            return best;
        }

        /** The smallest distance to the boxes along the route, sampled every 5 mm. */
        double routeClearance(const std::vector<Eigen::Vector2d> &route, const std::vector<OrientedBox> &boxes)
        {
            double least = 1e9;
            for (std::size_t k = 1; k < route.size(); ++k)
            {
                const int n = static_cast<int>(std::ceil((route[k] - route[k - 1]).norm() / 0.005)) + 1;
                for (int i = 0; i <= n; ++i)
                    least = std::min(
                        least, distanceToBoxes(route[k - 1] + (route[k] - route[k - 1]) * (double(i) / n), boxes));
            }
            return least;
        }

        double routeLength(const std::vector<Eigen::Vector2d> &route)
        {
            double length = 0.0;
            for (std::size_t k = 1; k < route.size(); ++k)
                length += (route[k] - route[k - 1]).norm();
            return length;
        }

        const BaseColumn kColumn{0.25, 0.0, 0.3};  // the mobile manipulator's chassis
        const Eigen::Vector2d kInside(0.2, -0.3), kOutside(2.0, 1.0);
    }  // namespace

    TEST(ChassisColumn, IsTheInscribedDiscOfTheMobileBase)
    {
        const auto column = chassisColumn(*model("mobile_manipulator"), Eigen::Isometry3d::Identity());
        ASSERT_TRUE(column.has_value());
        EXPECT_NEAR(column->radius, 0.25, 1e-9);  // 0.5 x 0.5 m chassis box
        EXPECT_NEAR(column->bottom, 0.0, 1e-9);
        EXPECT_NEAR(column->top, 0.3, 1e-9);

        const auto iiwa = chassisColumn(*model("iiwa_mobile"), Eigen::Isometry3d::Identity());
        ASSERT_TRUE(iiwa.has_value());
        EXPECT_NEAR(iiwa->radius, 0.275, 1e-9);  // 0.7 x 0.55 m
        EXPECT_NEAR(iiwa->top, 0.45, 1e-9);

        Eigen::Isometry3d raised = Eigen::Isometry3d::Identity();
        raised.translation() = Eigen::Vector3d(1.0, 2.0, 0.5);
        EXPECT_NEAR(chassisColumn(*model("mobile_manipulator"), raised)->top, 0.8, 1e-9);
    }

    TEST(ChassisColumn, NoneForAFixedArm)
    {
        EXPECT_FALSE(chassisColumn(*model("panda"), Eigen::Isometry3d::Identity()).has_value());
    }

    TEST(FloorMap, AClosedRingShutsTheInsideOff)
    {
        const FloorMap closed(ring(13, {}), kColumn, {kOutside});
        EXPECT_TRUE(closed.free(kInside));
        EXPECT_TRUE(closed.free(kOutside));
        EXPECT_FALSE(closed.connected(kInside, kOutside));
        EXPECT_TRUE(closed.connected(kOutside, Eigen::Vector2d(-2.5, 0.3)));
        EXPECT_TRUE(closed.connected(kInside, Eigen::Vector2d(-0.4, 0.4)));
        EXPECT_FALSE(closed.free(Eigen::Vector2d(1.05, 0.3)));  // on the ring
        // Points beyond the grid are outside.
        EXPECT_TRUE(closed.connected(kOutside, Eigen::Vector2d(50.0, -40.0)));
        EXPECT_EQ(closed.numComponents(), 2u);
    }

    TEST(FloorMap, AGapWideEnoughForTheBaseConnects)
    {
        // Two adjacent segments missing: 0.96 m of chord, room for the 0.5 m column.
        EXPECT_TRUE(FloorMap(ring(13, {4, 5}), kColumn, {kOutside}).connected(kInside, kOutside));
        // A narrow column (0.1 m) passes where one segment (0.48 m) is missing.
        const BaseColumn thin{0.1, 0.0, 0.3};
        EXPECT_TRUE(FloorMap(ring(13, {7}), thin, {kOutside}).connected(kInside, kOutside));
        EXPECT_FALSE(FloorMap(ring(13, {}), thin, {kOutside}).connected(kInside, kOutside));
    }

    TEST(FloorMap, ObstaclesAboveOrBelowTheColumnDoNotBlock)
    {
        // A ring resting at 0.3 m or higher: the 0.3 m chassis drives under it.
        EXPECT_TRUE(FloorMap(ring(13, {}, 0.3), kColumn, {kOutside}).connected(kInside, kOutside));
        // A slab under the floor (the ground) blocks nothing.
        OrientedBox ground;
        ground.half = Eigen::Vector3d(100.0, 100.0, 0.05);
        ground.X_world_box.translation() = Eigen::Vector3d(0.0, 0.0, -0.05);
        std::vector<OrientedBox> withGround = ring(13, {4, 5});
        withGround.push_back(ground);
        const FloorMap map(withGround, kColumn, {kOutside});
        EXPECT_TRUE(map.free(kInside));
        EXPECT_TRUE(map.connected(kInside, kOutside));
    }

    TEST(FloorMap, APointOnABlockedCellTakesTheComponentsAroundIt)
    {
        const FloorMap closed(ring(13, {}), kColumn, {kOutside});
        // A base standing just inside the ring overlaps it on the map; it is still inside.
        const Eigen::Vector2d nearInner(0.85, 0.0), nearOuter(1.3, 0.0);
        EXPECT_FALSE(closed.free(nearInner));
        EXPECT_FALSE(closed.free(nearOuter));
        EXPECT_TRUE(closed.connected(nearInner, kInside));
        EXPECT_FALSE(closed.connected(nearInner, kOutside));
        EXPECT_TRUE(closed.connected(nearOuter, kOutside));
    }

    TEST(FloorMap, RoutesAroundTheEndOfAWallWithTheClearanceAsked)
    {
        const std::vector<OrientedBox> wall = wallCourse();
        const FloorMap map(wall, kColumn, {Eigen::Vector2d(0.0, 2.0), Eigen::Vector2d(0.0, -2.0)});
        const Eigen::Vector2d a(0.0, 0.9), b(0.3, -0.9);
        const auto route = map.route(a, b, 0.2);
        ASSERT_TRUE(route);
        EXPECT_EQ(route->front(), a);
        EXPECT_EQ(route->back(), b);
        // Around an end: longer than over the wall, with few corners; the column (0.25 m) plus
        // the clearance asked from every brick, up to the grid (2.5 cells: the map's cells, the
        // cuts' tolerance of a cell, the sweep's over-estimate).
        EXPECT_GT(routeLength(*route), 3.0);
        EXPECT_LE(route->size(), 8u);
        EXPECT_GE(routeClearance(*route, wall), 0.25 + 0.2 - 2.5 * 0.05);
    }

    TEST(FloorMap, ARouteAwayFromAWallMayStartCloseToIt)
    {
        // From a base right next to the bricks (as after a place) around the wall's end: the
        // route leaves the wall, never runs along it closer than asked.
        const std::vector<OrientedBox> wall = wallCourse();
        const FloorMap map(wall, kColumn, {Eigen::Vector2d(0.0, 2.0)});
        const Eigen::Vector2d a(-1.02, 0.45), b(-2.17, -0.34);
        ASSERT_TRUE(map.free(a));
        const auto route = map.route(a, b, 0.2);
        ASSERT_TRUE(route);
        // Beyond the first 10 cm off the start, at least the column and most of the clearance.
        std::vector<Eigen::Vector2d> rest = *route;
        rest.front() = a + (rest[1] - a).normalized() * 0.1;
        EXPECT_GE(routeClearance(rest, wall), 0.25 + 0.2 - 2.5 * 0.05);
    }

    TEST(FloorMap, NoRouteIntoAClosedRing)
    {
        const FloorMap closed(ring(13, {}), kColumn, {kOutside});
        EXPECT_FALSE(closed.route(kOutside, kInside, 0.2));
        EXPECT_TRUE(closed.route(kOutside, Eigen::Vector2d(-2.0, -1.0), 0.2));
        // A start on a blocked cell (the base over a brick) has no route.
        EXPECT_FALSE(closed.route(Eigen::Vector2d(1.07, 0.0), kOutside, 0.2));
    }

    TEST(FloorMap, ACylinderBlocksNoMoreThanItself)
    {
        // Two upright cylinders (radius 0.3 m) on a diagonal, centres 1.13 m apart: the column
        // (0.2 m here) fits between them, though not between their bounding boxes, whose corners
        // are 0.28 m apart.
        const scene::Shape post = scene::Shape::cylinder(0.3, 1.0);
        std::vector<OrientedBox> obstacles;
        for (const Eigen::Vector2d &c : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.8, 0.8)})
        {
            Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
            X.translation() = Eigen::Vector3d(c.x(), c.y(), 0.5);
            const std::vector<OrientedBox> inside = floorObstacles(post, X);
            ASSERT_EQ(inside.size(), 2u);
            obstacles.insert(obstacles.end(), inside.begin(), inside.end());
        }
        const BaseColumn column{0.2, 0.0, 0.3};
        const FloorMap map(obstacles, column, {});
        EXPECT_TRUE(map.free(Eigen::Vector2d(0.4, 0.4)));
        // Near the surface it is blocked all round (the prisms reach the circle at eight points).
        for (int k = 0; k < 16; ++k)
        {
            const double a = k * kPi / 8.0;
            EXPECT_FALSE(map.free(Eigen::Vector2d(0.35 * std::cos(a), 0.35 * std::sin(a)))) << "angle " << a;
        }
        // A box stays itself; other shapes are left out.
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        EXPECT_EQ(floorObstacles(scene::Shape::box(Eigen::Vector3d(1.0, 2.0, 3.0)), X).front().half,
                  Eigen::Vector3d(0.5, 1.0, 1.5));
        EXPECT_TRUE(floorObstacles(scene::Shape::sphere(0.5), X).empty());
    }

    TEST(FloorMap, RejectsBadSizes)
    {
        EXPECT_THROW(FloorMap(ring(13, {}), kColumn, {}, 0.0), std::invalid_argument);
        EXPECT_THROW(FloorMap(ring(13, {}), BaseColumn{0.0, 0.0, 0.3}, {}), std::invalid_argument);
    }
    TEST(ParkingSpots, KeepClearOfGoalsSupplyAndOtherRobotsNearestFirst)
    {
        ParkingRules rules;
        rules.goals = {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.5, 0.0)};
        rules.goalClearance = 1.5;
        rules.supply = {Eigen::Vector2d(0.0, 3.0)};
        rules.supplyClearance = 0.6;
        rules.robots = {Eigen::Vector2d(-1.0, 2.0)};
        rules.robotSpacing = 0.8;
        EXPECT_FALSE(parkingAllowed(Eigen::Vector2d(0.0, 1.3), rules));  // 1.3 m from a goal
        EXPECT_TRUE(parkingAllowed(Eigen::Vector2d(0.0, 1.6), rules));
        EXPECT_FALSE(parkingAllowed(Eigen::Vector2d(0.0, 2.5), rules));   // 0.5 m from the supply
        EXPECT_FALSE(parkingAllowed(Eigen::Vector2d(-1.5, 2.3), rules));  // beside another robot

        // A robot that placed beside the goals (0.5 m off them) is offered the nearest spots
        // 1.5 m out, none nearer the goals, the supply or the robot, nearest first.
        const Eigen::Vector2d from(0.25, -0.5);
        const std::vector<Eigen::Vector2d> spots = parkingSpots(from, rules, 3.0, 0.2);
        ASSERT_FALSE(spots.empty());
        for (std::size_t k = 0; k < spots.size(); ++k)
        {
            EXPECT_TRUE(parkingAllowed(spots[k], rules)) << k;
            EXPECT_LE((spots[k] - from).norm(), 3.0 + 1e-12) << k;
            if (k > 0)
            {
                EXPECT_LE((spots[k - 1] - from).norm(), (spots[k] - from).norm() + 1e-12) << k;
            }
        }
        // The nearest lies straight out from the goals, on the grid, just past 1.5 m.
        EXPECT_NEAR(spots.front().x(), 0.2, 1e-9);
        EXPECT_NEAR(spots.front().y(), -1.6, 1e-9);
        // The same inputs give the same list; more rules leave fewer spots.
        EXPECT_EQ(parkingSpots(from, rules, 3.0, 0.2), spots);
        rules.robots.push_back(spots.front());
        const std::vector<Eigen::Vector2d> fewer = parkingSpots(from, rules, 3.0, 0.2);
        EXPECT_LT(fewer.size(), spots.size());
        EXPECT_GE((fewer.front() - spots.front()).norm(), 0.8 - 1e-9);
        EXPECT_TRUE(parkingSpots(from, rules, 0.5, 0.2).empty());  // nothing allowed that near
        EXPECT_THROW(parkingSpots(from, rules, 3.0, 0.0), std::invalid_argument);
        EXPECT_THROW(parkingSpots(from, rules, -1.0, 0.2), std::invalid_argument);
    }

    TEST(ParkingSpots, AWaitKeepsOffTheCarryRoutesStillToCome)
    {
        // One part to come: from the supply at (4, 0) to its goal at the origin. A spot beside
        // that route is allowed until the routes are kept, then only 1 m off the line is, the
        // ends included (beyond the supply too); a degenerate route is a point.
        ParkingRules rules;
        rules.goals = {Eigen::Vector2d(0.0, 0.0)};
        rules.supply = {Eigen::Vector2d(4.0, 0.0)};
        rules.corridors = {{Eigen::Vector2d(4.0, 0.0), Eigen::Vector2d(0.0, 0.0)}};
        const Eigen::Vector2d beside(2.5, 0.8), off(2.5, 1.1), beyond(4.7, 0.5), further(5.2, 0.0);
        EXPECT_TRUE(parkingAllowed(beside, rules));  // corridorClearance 0: routes not kept
        rules.corridorClearance = 1.0;
        EXPECT_FALSE(parkingAllowed(beside, rules));
        EXPECT_TRUE(parkingAllowed(off, rules));
        EXPECT_FALSE(parkingAllowed(beyond, rules));  // 0.86 m from the route's supply end
        EXPECT_TRUE(parkingAllowed(further, rules));
        rules.corridors.push_back({Eigen::Vector2d(2.5, 2.0), Eigen::Vector2d(2.5, 2.0)});
        EXPECT_FALSE(parkingAllowed(off, rules));  // 0.9 m from that point
        // Every spot offered keeps the routes.
        for (const Eigen::Vector2d &spot : parkingSpots(Eigen::Vector2d(2.5, 0.0), rules, 3.0, 0.2))
        {
            EXPECT_TRUE(parkingAllowed(spot, rules));
            EXPECT_GE(std::abs(spot.y()) + 1e-9, spot.x() <= 4.0 ? 1.0 : 0.0);
        }
    }
}  // namespace stamp::tamp::detail
