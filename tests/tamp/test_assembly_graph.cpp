// SPDX-License-Identifier: BSD-3-Clause
// Assembly graph, placeability phi and heuristic h (Eq. 6), greedy order, support.
#include <stamp/tamp/AssemblyGraph.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

using namespace stamp::tamp;

namespace
{
    std::size_t wallBrick(int course, int j)
    {
        return static_cast<std::size_t>(course * 6 + j);
    }
}  // namespace

TEST(AssemblyGraph, WallNeighbourCounts)
{
    const AssemblyGraph g(makeWall());
    // Corner brick (course 0, first): its right neighbour and the brick above it (shifted by half).
    EXPECT_EQ(g.neighbours(wallBrick(0, 0)), (std::vector<std::size_t>{wallBrick(0, 1), wallBrick(1, 0)}));
    EXPECT_TRUE(g.touchesGround(wallBrick(0, 0)));
    // Middle brick (course 2, third): 2 beside it, 2 below, 2 above.
    EXPECT_EQ(g.neighbours(wallBrick(2, 2)),
              (std::vector<std::size_t>{wallBrick(1, 1), wallBrick(1, 2), wallBrick(2, 1), wallBrick(2, 3),
                                        wallBrick(3, 1), wallBrick(3, 2)}));
    EXPECT_FALSE(g.touchesGround(wallBrick(2, 2)));
    // Top-right corner (course 5 is shifted right): left neighbour and one brick below.
    EXPECT_EQ(g.neighbours(wallBrick(5, 5)), (std::vector<std::size_t>{wallBrick(4, 5), wallBrick(5, 4)}));
}

TEST(AssemblyGraph, HeuristicCountsPlacedNeighboursAndTheGround)
{
    const AssemblyGraph g(makeWall());
    PlacedSet placed = g.nothingPlaced();
    EXPECT_DOUBLE_EQ(g.heuristic(wallBrick(0, 0), placed), 3.0);  // the ground is worth 3
    EXPECT_TRUE(g.isPlaceable(wallBrick(0, 3), placed));
    EXPECT_FALSE(g.isPlaceable(wallBrick(1, 0), placed));
    // Nothing placed: all 6 ground bricks tie at h = 3, in id order.
    EXPECT_EQ(g.nextParts(placed), (std::vector<std::size_t>{0, 1, 2, 3, 4, 5}));
    placed[wallBrick(0, 0)] = true;
    placed[wallBrick(0, 1)] = true;
    EXPECT_DOUBLE_EQ(g.heuristic(wallBrick(1, 0), placed), 2.0);
    EXPECT_DOUBLE_EQ(g.heuristic(wallBrick(0, 2), placed), 4.0);
    EXPECT_FALSE(g.isPlaceable(wallBrick(0, 0), placed));  // already placed
    const auto next = g.nextParts(placed);
    EXPECT_EQ(next.front(), wallBrick(0, 2));  // h = 4 beats the other ground bricks (3)
    EXPECT_EQ(next.back(), wallBrick(1, 1));   // h = 1
    EXPECT_THROW(g.nextParts(PlacedSet(3, false)), std::invalid_argument);
}

TEST(AssemblyGraph, TowerOrderIsStrictlySequential)
{
    const AssemblyGraph g(makeTower());
    std::vector<std::size_t> expected(15);
    std::iota(expected.begin(), expected.end(), 0);
    EXPECT_EQ(g.greedyOrder(), expected);
    PlacedSet placed = g.nothingPlaced();
    for (std::size_t i = 0; i < 15; ++i)
    {
        EXPECT_EQ(g.nextParts(placed), std::vector<std::size_t>{i});  // exactly one choice each time
        placed[i] = true;
    }
    EXPECT_EQ(g.neighbours(7), (std::vector<std::size_t>{6, 8}));
}

TEST(AssemblyGraph, GreedyOrderIsCompleteAndSupported)
{
    for (const auto &name : buildingNames())
    {
        const Building b = makeBuilding(name);
        const AssemblyGraph g(b);
        const auto order = g.greedyOrder();
        ASSERT_EQ(order.size(), b.parts.size()) << name;
        std::vector<std::size_t> sorted = order;
        std::sort(sorted.begin(), sorted.end());
        EXPECT_TRUE(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end()) << name;
        // Along the greedy order every part is placeable (phi) when it is chosen.
        PlacedSet placed = g.nothingPlaced();
        for (std::size_t part : order)
        {
            EXPECT_TRUE(g.isPlaceable(part, placed)) << name << " " << b.parts[part].name;
            placed[part] = true;
        }
    }
}

TEST(AssemblyGraph, GreedyOrderIsDeterministic)
{
    for (const auto &name : buildingNames())
        EXPECT_EQ(AssemblyGraph(makeBuilding(name)).greedyOrder(), AssemblyGraph(makeBuilding(name)).greedyOrder());
}

TEST(AssemblyGraph, GivenEdgesReplaceTheGeometry)
{
    Building b = makeWall();
    b.edges = std::vector<AssemblyEdge>{{0, 6}, {6, 12}};
    const AssemblyGraph g(b);
    EXPECT_EQ(g.neighbours(6), (std::vector<std::size_t>{0, 12}));
    EXPECT_TRUE(g.neighbours(1).empty());
    EXPECT_EQ(g.edges(), (std::vector<AssemblyEdge>{{0, 6}, {6, 12}}));
    b.edges = std::vector<AssemblyEdge>{{0, 99}};
    EXPECT_THROW(AssemblyGraph{b}, std::invalid_argument);
}

TEST(AssemblyGraph, SupportNeedsAPlacedPartBelow)
{
    const AssemblyGraph g(makeWall());
    PlacedSet placed = g.nothingPlaced();
    EXPECT_TRUE(g.isSupported(wallBrick(0, 4), placed));  // on the ground
    EXPECT_FALSE(g.isSupported(wallBrick(1, 1), placed));
    placed[wallBrick(1, 0)] = true;  // a brick beside it does not hold it up
    EXPECT_FALSE(g.isSupported(wallBrick(1, 1), placed));
    placed[wallBrick(2, 1)] = true;  // nor one above it
    EXPECT_FALSE(g.isSupported(wallBrick(1, 1), placed));
    placed[wallBrick(0, 2)] = true;  // the brick below its right half does
    EXPECT_TRUE(g.isSupported(wallBrick(1, 1), placed));
    // ... but the brick below its left half is still to come, and would slide in under it.
    EXPECT_FALSE(g.allSupportsPlaced(wallBrick(1, 1), placed));
    placed[wallBrick(0, 1)] = true;
    EXPECT_TRUE(g.allSupportsPlaced(wallBrick(1, 1), placed));
    EXPECT_TRUE(g.allSupportsPlaced(wallBrick(0, 4), g.nothingPlaced()));  // on the ground
    EXPECT_FALSE(g.allSupportsPlaced(wallBrick(2, 1), g.nothingPlaced()));
}

TEST(AssemblyGraph, BricksOfOneCourseAreBesideEachOtherNotAboveOrBelow)
{
    const AssemblyGraph g(makeWall());
    EXPECT_TRUE(g.isBeside(wallBrick(2, 2), wallBrick(2, 3)));
    EXPECT_TRUE(g.isBeside(wallBrick(2, 3), wallBrick(2, 2)));
    EXPECT_FALSE(g.isBeside(wallBrick(2, 2), wallBrick(1, 2)));  // below
    EXPECT_FALSE(g.isBeside(wallBrick(2, 2), wallBrick(3, 2)));  // above
    const AssemblyGraph tower(makeTower());
    EXPECT_FALSE(tower.isBeside(0, 1));
}

TEST(AssemblyGraph, SideContactsAreTheAbuttingBricksOfTheCourse)
{
    const AssemblyGraph g(makeWall());
    EXPECT_EQ(g.sideContacts(wallBrick(2, 2)), (std::vector<std::size_t>{wallBrick(2, 1), wallBrick(2, 3)}));
    EXPECT_EQ(g.sideContacts(wallBrick(0, 0)), (std::vector<std::size_t>{wallBrick(0, 1)}));
}

TEST(AssemblyGraph, ABrickBetweenTwoLaidNeighboursHasNoOpenSide)
{
    const AssemblyGraph g(makeWall());
    const std::size_t middle = wallBrick(3, 2);
    EXPECT_TRUE(g.hasOpenSide(middle, {}));
    EXPECT_TRUE(g.hasOpenSide(middle, {wallBrick(3, 1)}));
    EXPECT_TRUE(g.hasOpenSide(middle, {wallBrick(3, 3)}));
    EXPECT_FALSE(g.hasOpenSide(middle, {wallBrick(3, 1), wallBrick(3, 3)}));
    // An end brick has only one neighbour in its course: it can always come in from the end.
    EXPECT_TRUE(g.hasOpenSide(wallBrick(3, 5), g.sideContacts(wallBrick(3, 5))));
}

TEST(AssemblyGraph, TheLastBlockOfARingCanComeInFromOutside)
{
    // The well's rings: a block's two ring neighbours lie well within a half-turn of each other
    // as seen from its centre (the ring bends), so the last block of a ring is not shut in.
    const Building well = makeBuilding("well");
    const AssemblyGraph g(well);
    std::size_t withTwo = 0;
    for (std::size_t p = 0; p < g.size(); ++p)
    {
        const std::vector<std::size_t> sides = g.sideContacts(p);
        if (sides.size() < 2)
            continue;
        ++withTwo;
        EXPECT_TRUE(g.hasOpenSide(p, sides)) << well.parts[p].name;
    }
    EXPECT_GT(withTwo, 0u);
}

TEST(AssemblyGraph, EveryBuiltInBuildingCanBeLaidWithoutShuttingAPartIn)
{
    // Alg. 1 offers only parts whose place leaves their course fillable (Planner.cpp,
    // partsInOrder): following that rule greedily must still lay every part of every built-in
    // building, or the planner would be stuck on it whatever the robots do.
    for (const std::string &name : buildingNames())
    {
        const AssemblyGraph g(makeBuilding(name));
        PlacedSet placed = g.nothingPlaced();
        std::size_t laid = 0;
        for (bool progress = true; progress;)
        {
            progress = false;
            for (std::size_t part : g.nextParts(placed))
            {
                if (!g.isSupported(part, placed))
                    continue;
                placed[part] = true;
                if (g.courseStaysFillable(part, placed))
                {
                    ++laid;
                    progress = true;
                    break;
                }
                placed[part] = false;
            }
        }
        EXPECT_EQ(laid, g.size()) << name;
    }
}
