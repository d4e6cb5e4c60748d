// SPDX-License-Identifier: BSD-3-Clause
// Where a mobile base can still drive once the building stands: a grid over the floor, cells a
// base column cannot stand on blocked by the parts' goal boxes and the static bodies, free cells
// grouped into connected components. The planner (tamp/planner/src/Planner.cpp) uses it so that no robot
// is left resting where the finished building will shut it in (inside the well's ring: nothing
// can send it home then, and the planner would cycle through the remaining parts until its time
// limit). parkingSpots() lists where a base that has no work may wait out of the way. route()
// finds a drive with a clearance (unused by the planner since the route-timed moves were
// removed; kept as a tested utility).
#pragma once

#include <stamp/scene/RobotModel.h>
#include <stamp/tamp/BoxGeometry.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>
#include <utility>
#include <vector>

namespace stamp::tamp::detail
{
    /** \brief A vertical disc column (world frame) inside a mobile base's chassis, centred on the
        base's (x, y) joints: wherever the base stands and however it is turned, this column is
        part of it. A lower bound of the base's footprint, so a map built from it never calls a
        passage closed that the base could drive through. */
    struct BaseColumn
    {
        double radius{0.0};
        double bottom{0.0};  ///< world z
        double top{0.0};     ///< world z
    };

    /** \brief The largest such column of one chassis shape (a box or a vertical cylinder of a link
        that only the base joints move) of a robot with "*base_x" / "*base_y" joints whose base
        frame is X_world_base; nullopt for robots without a mobile base or with no such shape. */
    std::optional<BaseColumn> chassisColumn(const scene::RobotModel &model, const Eigen::Isometry3d &X_world_base);

    /** \brief Boxes inside a static shape (world frame) for a floor map: a box itself; a
        cylinder's two inscribed square prisms, turned 45 degrees to each other about its axis (an
        obstacle the map sees no larger than it is keeps the map optimistic, see FloorMap); none
        for other shapes (left out, which is optimistic too). */
    std::vector<OrientedBox> floorObstacles(const scene::Shape &shape, const Eigen::Isometry3d &X_world_shape);

    /** \brief Floor connectivity for one base column among fixed obstacles (oriented boxes).
        Cells are free when the column stood at the cell centre with its radius shrunk by half a
        cell diagonal clears every obstacle reaching into its height; 8-connected free cells form a
        component. The shrink makes the map optimistic: any continuous motion of the true column
        among the obstacles passes through free, neighbouring cells, so "not connected" here means
        no motion exists. */
    class FloorMap
    {
    public:
        /** The grid covers the obstacles' footprints and \a mustCover, grown by a margin so that
            its border ring is free and connected (points outside it belong to that ring).
            \throws std::invalid_argument for a cell size <= 0 or a column radius <= 0. */
        FloorMap(const std::vector<OrientedBox> &obstacles, const BaseColumn &column,
                 const std::vector<Eigen::Vector2d> &mustCover, double cellSize = 0.05);

        /** Whether the column can stand at p (grid resolution). */
        bool free(const Eigen::Vector2d &p) const;
        /** Whether a motion of the column from a to b may exist: a and b in one component. A point
            on a blocked cell (the base overlaps where a part will stand) takes the components of
            the free cells within the column radius + one cell of it; with none (deep inside a
            part's footprint) the map cannot tell and says true. */
        bool connected(const Eigen::Vector2d &a, const Eigen::Vector2d &b) const;
        std::size_t numComponents() const { return numComponents_; }

        /** A drive of the column from a to b: the cheapest 8-connected cell path (A*), where a
            step onto a cell closer than \a preferredClearance to a blocked cell costs more, then
            shortened by straight cuts that come no closer to blocked cells than the steps they
            replace (or than preferredClearance). World waypoints from exactly a to exactly b;
            nullopt when a or b stands on a blocked cell or they are not connected. */
        std::optional<std::vector<Eigen::Vector2d>> route(const Eigen::Vector2d &a, const Eigen::Vector2d &b,
                                                          double preferredClearance) const;

    private:
        long cellIndex(const Eigen::Vector2d &p) const;
        Eigen::Vector2d cellCentre(long k) const;
        /** Per cell, m from its centre to the nearest blocked cell centre (computed once). */
        const std::vector<float> &clearance() const;
        /** visit(n, length) for each of the up to 8 grid neighbours n of cell k; length is the
            distance between the cell centres. */
        template <class Visit>
        void forEachNeighbour(long k, Visit &&visit) const
        {
            const long i = k / ny_, j = k % ny_;
            for (long di = -1; di <= 1; ++di)
                for (long dj = -1; dj <= 1; ++dj)
                {
                    const long ii = i + di, jj = j + dj;
                    if ((di == 0 && dj == 0) || ii < 0 || jj < 0 || ii >= nx_ || jj >= ny_)
                        continue;
                    visit(ii * ny_ + jj, (di != 0 && dj != 0) ? cell_ * 1.4142135623730951 : cell_);
                }
        }
        std::vector<int> componentsNear(const Eigen::Vector2d &p) const;

        Eigen::Vector2d origin_;  // centre of cell (0, 0)
        double cell_{0.05};
        double radius_{0.0};
        long nx_{0}, ny_{0};
        std::vector<int> label_;                // -1 blocked, else the component
        mutable std::vector<float> clearance_;  // clearance(), empty until a route is asked for
        std::size_t numComponents_{0};
    };

    /** \brief What a parking spot for a mobile base that has no work keeps clear of (tracker
        issue 25: robots without work wait out of the work zone, where they neither block goals
        nor cost the searches anything). All points are world (x, y) of base centres. */
    struct ParkingRules
    {
        std::vector<Eigen::Vector2d> goals;   ///< goals of the parts not placed yet
        double goalClearance{1.5};            ///< m, from each of them
        std::vector<Eigen::Vector2d> supply;  ///< starts of the parts not picked yet
        double supplyClearance{0.6};          ///< m, from each of them
        std::vector<Eigen::Vector2d> robots;  ///< the other robots' start and rest spots
        double robotSpacing{0.8};             ///< m, from each of them
        /** Carry routes still to come: per part not placed yet the straight line from its
            start on the supply to its goal, where the robot that carries it will pass. */
        std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> corridors;
        double corridorClearance{0.0};  ///< m, from each of them (0: corridors not kept)
    };

    /** \brief Whether a base centred at \a p keeps every distance of \a rules. */
    bool parkingAllowed(const Eigen::Vector2d &p, const ParkingRules &rules);

    /** \brief The points of a square grid of \a step (aligned with the world origin) within
        \a reach of \a from where parkingAllowed holds, nearest to \a from first (ties in grid
        order, so the same inputs give the same list).
        \throws std::invalid_argument for a step <= 0 or a reach < 0. */
    std::vector<Eigen::Vector2d> parkingSpots(const Eigen::Vector2d &from, const ParkingRules &rules, double reach,
                                              double step);
}  // namespace stamp::tamp::detail
