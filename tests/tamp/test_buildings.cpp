// SPDX-License-Identifier: BSD-3-Clause
// The generated buildings: counts, no overlaps, support, supply area, determinism.
#include <stamp/tamp/AssemblyGraph.h>
#include <stamp/tamp/Building.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>

using namespace stamp::tamp;

namespace
{
    const std::map<std::string, std::size_t> kCounts{{"tower", 15},
                                                     {"wall", 36},
                                                     {"well", 52},
                                                     {"pavilion", 113},
                                                     {"two_arm_stack", 6}};

    double maxHeight(const Building &b)
    {
        double h = 0.0;
        for (const auto &p : b.parts)
            h = std::max(h, p.goalBox().maxZ());
        return h;
    }
}  // namespace

TEST(Buildings, PartCountsAndIds)
{
    for (const auto &name : buildingNames())
    {
        const Building b = makeBuilding(name);
        EXPECT_EQ(b.name, name);
        EXPECT_EQ(b.parts.size(), kCounts.at(name)) << name;
        for (std::size_t i = 0; i < b.parts.size(); ++i)
            EXPECT_EQ(b.parts[i].id, i);
    }
    EXPECT_THROW(makeBuilding("castle"), std::invalid_argument);
}

TEST(Buildings, GoalBoxesDoNotOverlap)
{
    for (const auto &name : buildingNames())
    {
        const Building b = makeBuilding(name);
        for (std::size_t i = 0; i < b.parts.size(); ++i)
        {
            EXPECT_GE(b.parts[i].goalBox().minZ(), -1e-9) << name << " " << b.parts[i].name << " below the ground";
            for (std::size_t j = i + 1; j < b.parts.size(); ++j)
                EXPECT_GT(signedDistance(b.parts[i].goalBox(), b.parts[j].goalBox()), -1e-3)
                    << name << ": " << b.parts[i].name << " / " << b.parts[j].name;
        }
    }
}

TEST(Buildings, StartsRestOnTheGroundAndAreClear)
{
    for (const auto &name : buildingNames())
    {
        const Building b = makeBuilding(name);
        for (std::size_t i = 0; i < b.parts.size(); ++i)
        {
            const OrientedBox s = b.parts[i].startBox();
            EXPECT_NEAR(s.minZ(), 0.0, 1e-9) << name << " " << b.parts[i].name;
            for (std::size_t j = 0; j < b.parts.size(); ++j)
            {
                EXPECT_GT(signedDistance(s, b.parts[j].goalBox()), 0.05)
                    << name << ": start of " << b.parts[i].name << " near goal of " << b.parts[j].name;
                if (j > i)
                {
                    EXPECT_GT(signedDistance(s, b.parts[j].startBox()), 0.05)
                        << name << ": starts " << b.parts[i].name << " / " << b.parts[j].name;
                }
            }
        }
    }
}

TEST(Buildings, EveryBuildingCanBeLaidWithThePartsUnderEachPartFirst)
{
    // The planner only lays a part whose supports wholly under it are all there
    // (AssemblyGraph::allSupportsPlaced): no building may be left with parts none of which
    // can ever come next. Laid greedily, lowest first, every part gets its turn; and a part
    // with parts wholly under it never comes before all of them.
    for (const auto &name : buildingNames())
    {
        const Building b = makeBuilding(name);
        const AssemblyGraph g(b);
        PlacedSet placed = g.nothingPlaced();
        std::size_t laid = 0;
        for (bool progress = true; progress;)
        {
            progress = false;
            for (std::size_t i = 0; i < b.parts.size(); ++i)
                if (!placed[i] && g.isPlaceable(i, placed) && g.allSupportsPlaced(i, placed))
                {
                    EXPECT_TRUE(g.isSupported(i, placed)) << name << " " << b.parts[i].name;
                    placed[i] = true;
                    ++laid;
                    progress = true;
                    break;
                }
        }
        EXPECT_EQ(laid, b.parts.size()) << name;
    }
}

TEST(Buildings, EveryPartSupportedOnceLowerPartsArePlaced)
{
    for (const auto &name : buildingNames())
    {
        const Building b = makeBuilding(name);
        const AssemblyGraph g(b);
        for (std::size_t i = 0; i < b.parts.size(); ++i)
        {
            PlacedSet lower = g.nothingPlaced();
            const double bottom = b.parts[i].goalBox().minZ();
            for (std::size_t j = 0; j < b.parts.size(); ++j)
                lower[j] = b.parts[j].goalBox().minZ() < bottom - 1e-6;
            EXPECT_TRUE(g.isSupported(i, lower)) << name << " " << b.parts[i].name;
            if (!g.touchesGround(i))
            {
                EXPECT_FALSE(g.isSupported(i, g.nothingPlaced())) << name << " " << b.parts[i].name << " floats";
            }
        }
    }
}

TEST(Buildings, TowerDimensionsNeedTheCrane)
{
    const Building b = makeTower();
    EXPECT_NEAR(maxHeight(b), 2.4, 1e-9);
    // Each block rests only on the one below it, turned by 90 deg.
    for (std::size_t i = 1; i < b.parts.size(); ++i)
        EXPECT_NEAR(b.parts[i].goalBox().minZ(), b.parts[i - 1].goalBox().maxZ(), 1e-9);
    // The top three levels are above the iiwa's ~1.6 m tool height.
    EXPECT_GT(b.parts[12].goalBox().maxZ(), 1.6);
}

TEST(Buildings, WallIsRunningBondOfStandardBricks)
{
    const Building b = makeWall();
    for (const auto &p : b.parts)
        EXPECT_TRUE(p.shape.size.isApprox(Eigen::Vector3d(0.5, 0.25, 0.15)));
    EXPECT_NEAR(maxHeight(b), 0.9, 1e-9);
    // Brick j of course 1 is shifted by half a brick against brick j of course 0.
    EXPECT_NEAR(b.parts[6].X_world_goal.translation().x() - b.parts[0].X_world_goal.translation().x(), 0.25, 1e-12);
}

TEST(Buildings, PavilionCassettesAreDistinct)
{
    const Building b = makePavilion();
    for (std::size_t i = 0; i < b.parts.size(); ++i)
        for (std::size_t j = i + 1; j < b.parts.size(); ++j)
        {
            std::array<double, 3> a{b.parts[i].shape.size.x(), b.parts[i].shape.size.y(), b.parts[i].shape.size.z()};
            std::array<double, 3> c{b.parts[j].shape.size.x(), b.parts[j].shape.size.y(), b.parts[j].shape.size.z()};
            const double diff = std::max({std::abs(a[0] - c[0]), std::abs(a[1] - c[1]), std::abs(a[2] - c[2])});
            EXPECT_GT(diff, 1e-3) << b.parts[i].name << " and " << b.parts[j].name << " have the same size";
        }
    std::size_t onGround = 0;
    const AssemblyGraph g(b);
    for (std::size_t i = 0; i < g.size(); ++i)
        onGround += g.touchesGround(i);
    EXPECT_EQ(onGround, 20u);  // the two springing rows of 10
}

TEST(Buildings, PavilionInnerFacesWithinMobileManipulatorReach)
{
    // Cassettes are held by their inner face (box +z) and placed from below; the mobile
    // manipulator's tool reaches 1.90 m at most (arm straight up). Keep the crown well below.
    const Building b = makePavilion();
    double highest = 0.0;
    for (const auto &p : b.parts)
    {
        const Eigen::Vector3d inner = p.X_world_goal * Eigen::Vector3d(0.0, 0.0, 0.5 * p.shape.size.z());
        highest = std::max(highest, inner.z());
    }
    EXPECT_GT(highest, 1.6);
    EXPECT_LT(highest, 1.76);
}

TEST(Buildings, TwoArmStackWithinPandaReach)
{
    const Building b = makeTwoArmStack();
    const auto bases = twoArmBasePositions();
    ASSERT_EQ(bases.size(), 2u);
    EXPECT_NEAR((bases[0] - bases[1]).norm(), 0.8, 1e-12);
    for (const auto &p : b.parts)
    {
        EXPECT_LE(p.shape.size.maxCoeff(), 0.08);  // fits the gripper's opening
        for (const auto &X : {p.X_world_goal, p.X_world_start})
        {
            double nearest = 1e9;
            for (const auto &base : bases)
                nearest = std::min(nearest, (X.translation() - base).norm());
            EXPECT_LT(nearest, 0.7) << p.name;
        }
    }
    for (const auto &base : bases)
        EXPECT_LT((b.parts[5].X_world_goal.translation() - base).norm(), 0.75);  // both reach the stack
}

TEST(Buildings, Deterministic)
{
    for (const auto &name : buildingNames())
    {
        const Building a = makeBuilding(name), c = makeBuilding(name);
        ASSERT_EQ(a.parts.size(), c.parts.size());
        for (std::size_t i = 0; i < a.parts.size(); ++i)
        {
            EXPECT_EQ(a.parts[i].name, c.parts[i].name);
            EXPECT_TRUE(a.parts[i].shape.size == c.parts[i].shape.size);
            EXPECT_TRUE(a.parts[i].X_world_goal.matrix() == c.parts[i].X_world_goal.matrix());
            EXPECT_TRUE(a.parts[i].X_world_start.matrix() == c.parts[i].X_world_start.matrix());
        }
    }
}

TEST(Buildings, SupplySpiralFollowsItsParameters)
{
    Building b = makeWall();
    SupplySpiral spiral;
    spiral.centre = Eigen::Vector2d(1.0, -2.0);
    spiral.baseRadius = 5.0;
    layOutSupplySpiral(b, spiral);
    const Eigen::Vector2d first = b.parts[0].X_world_start.translation().head<2>();
    EXPECT_NEAR((first - spiral.centre).norm(), 5.0, 1e-9);
    double previous = 0.0;
    for (const auto &p : b.parts)
    {
        const double r = (p.X_world_start.translation().head<2>() - spiral.centre).norm();
        EXPECT_GE(r, previous - 1e-9);  // the radius never shrinks along the spiral
        previous = r;
    }
    EXPECT_THROW(layOutSupplySpiral(b, SupplySpiral{Eigen::Vector2d::Zero(), -1.0}), std::invalid_argument);
}

TEST(Buildings, SupplySpiralInAssemblyOrder)
{
    // The pavilion's parts by id go row by row, but the heuristic wants both foot rows first:
    // in assembly order the spiral holds the parts in the order they are wanted.
    Building byId = makePavilion();
    Building byUse = makePavilion();
    SupplySpiral spiral;
    spiral.baseRadius = 4.2;
    spiral.radialStepPerPart = 0.02;
    layOutSupplySpiral(byId, spiral);
    spiral.assemblyOrder = true;
    layOutSupplySpiral(byUse, spiral);
    const std::vector<std::size_t> order = AssemblyGraph(byUse).greedyOrder();
    ASSERT_EQ(order.size(), byUse.parts.size());
    // The k-th part wanted lies where the k-th part by id lies in the id layout (the same
    // spiral rule, parts of other sizes aside): first exactly at the start of the spiral.
    EXPECT_LT((byUse.parts[order[0]].X_world_start.translation() - byId.parts[0].X_world_start.translation()).norm(),
              1e-9);
    double previous = 0.0;
    for (std::size_t i : order)
    {
        const double r = byUse.parts[i].X_world_start.translation().head<2>().norm();
        EXPECT_GE(r, previous - 1e-9) << byUse.parts[i].name;  // outwards in the order of use
        previous = r;
    }
    // The second foot row (ids 103-112) is wanted early: on the first turn now, not the last.
    const double rFirstTurn = byUse.parts[order[0]].X_world_start.translation().head<2>().norm() + 0.5;
    EXPECT_LT(byUse.parts[103].X_world_start.translation().head<2>().norm(), rFirstTurn);
    EXPECT_GT(byId.parts[103].X_world_start.translation().head<2>().norm(), rFirstTurn + 1.0);
    // Still clear of each other and of the building.
    for (std::size_t a = 0; a < byUse.parts.size(); ++a)
    {
        for (std::size_t c = a + 1; c < byUse.parts.size(); ++c)
            EXPECT_GT(signedDistance(byUse.parts[a].startBox(), byUse.parts[c].startBox()), 0.09)
                << byUse.parts[a].name << " " << byUse.parts[c].name;
        for (const Part &g : byUse.parts)
            EXPECT_GT(signedDistance(byUse.parts[a].startBox(), g.goalBox()), 0.09) << byUse.parts[a].name;
    }
}

TEST(Buildings, WellSegmentsStandInTheSupplyAsInTheWell)
{
    // A robot that grasps from the top keeps its grasp to the place: the face on top at the goal
    // must be on top in the supply too (laid flat, a segment would lie on its inner face).
    const Building b = makeWell();
    for (const Part &p : b.parts)
    {
        const Eigen::Matrix3d Rg = p.X_world_goal.linear(), Rs = p.X_world_start.linear();
        EXPECT_NEAR(Rs(2, 2), Rg(2, 2), 1e-12) << p.name;  // the segments' local z is their height
        EXPECT_NEAR(Rs(2, 2), 1.0, 1e-12) << p.name;
        EXPECT_NEAR(p.X_world_start.translation().z(), 0.5 * p.shape.size.z(), 1e-12) << p.name;
    }
    // The flat rule would have put the thinnest extent (0.15 m) vertical instead.
    Building flat = makeWell();
    layOutSupplySpiral(flat, SupplySpiral{});
    EXPECT_NEAR(std::abs(flat.parts[0].X_world_start.linear()(2, 1)), 1.0, 1e-12);
}
