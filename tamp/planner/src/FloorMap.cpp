// SPDX-License-Identifier: BSD-3-Clause
#include "FloorMap.h"

#include "PlannerSupport.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <queue>
#include <stdexcept>

namespace stamp::tamp::detail
{
    namespace
    {
        /** Whether only the base joints (or fixed joints) lie between the root and \a link. */
        bool movedByBaseOnly(const scene::RobotModel &model, int link, const BaseJoints &base)
        {
            for (int j = model.link(link).parentJoint; j >= 0; j = model.link(model.joint(j).parentLink).parentJoint)
            {
                const scene::Joint &joint = model.joint(j);
                if (joint.isActive() && joint.index != base.x && joint.index != base.y && joint.index != base.yaw)
                    return false;
            }
            return true;
        }

        /** Pose of \a link in the root frame with every joint at 0 (the base joints are the only
            moving ones on the chain, and 0 is their identity motion). */
        Eigen::Isometry3d poseAtZero(const scene::RobotModel &model, int link)
        {
            Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
            for (int j = model.link(link).parentJoint; j >= 0; j = model.link(model.joint(j).parentLink).parentJoint)
                X = model.joint(j).X_parent_joint * X;
            return X;
        }
    }  // namespace

    std::optional<BaseColumn> chassisColumn(const scene::RobotModel &model, const Eigen::Isometry3d &X_world_base)
    {
        const BaseJoints base = baseJoints(model);
        if (!base.mobile())
            return std::nullopt;
        // The column is centred where the planner puts the base (X_world_base * (x, y, 0)); with a
        // yaw joint its axis must pass there too, or a turned base would not contain the column.
        const Eigen::Vector3d centre = X_world_base.translation();
        if (base.yaw >= 0)
        {
            const std::vector<int> &active = model.activeJoints();
            const scene::Joint &yaw = model.joint(active.at(static_cast<std::size_t>(base.yaw)));
            const Eigen::Isometry3d X_world_yaw = X_world_base * poseAtZero(model, yaw.childLink);
            const Eigen::Vector3d axis = X_world_yaw.linear() * yaw.axis;
            if ((X_world_yaw.translation() - centre).head<2>().norm() > 1e-3 || std::abs(axis.z()) < 1.0 - 1e-9)
                return std::nullopt;
        }
        std::optional<BaseColumn> best;
        for (int l = 0; l < static_cast<int>(model.links().size()); ++l)
        {
            if (!model.link(l).hasGeometry() || !movedByBaseOnly(model, l, base))
                continue;
            const Eigen::Isometry3d X_world_link = X_world_base * poseAtZero(model, l);
            for (const scene::PlacedShape &placed : model.link(l).collision)
            {
                const Eigen::Isometry3d X_world_shape = X_world_link * placed.X_parent_shape;
                // Only shapes standing upright keep their cross-section under the yaw rotation.
                if (std::abs(X_world_shape.linear()(2, 2)) < 1.0 - 1e-9)
                    continue;
                const Eigen::Vector3d local = X_world_shape.inverse() * centre;
                double radius = 0.0, halfHeight = 0.0;
                switch (placed.shape.type)
                {
                    case scene::Shape::Type::Box:
                        radius = std::min(0.5 * placed.shape.size.x() - std::abs(local.x()),
                                          0.5 * placed.shape.size.y() - std::abs(local.y()));
                        halfHeight = 0.5 * placed.shape.size.z();
                        break;
                    case scene::Shape::Type::Cylinder:
                    case scene::Shape::Type::Capsule:
                        radius = placed.shape.radius - local.head<2>().norm();
                        halfHeight = 0.5 * placed.shape.length;
                        break;
                    default:
                        continue;
                }
                if (radius <= 0.0 || (best && radius <= best->radius))
                    continue;
                const double z = X_world_shape.translation().z();
                best = BaseColumn{radius, z - halfHeight, z + halfHeight};
            }
        }
        return best;
    }

    std::vector<OrientedBox> floorObstacles(const scene::Shape &shape, const Eigen::Isometry3d &X_world_shape)
    {
        if (shape.type == scene::Shape::Type::Box)
            return {boundingBox(shape, X_world_shape)};
        if (shape.type != scene::Shape::Type::Cylinder)
            return {};
        std::vector<OrientedBox> boxes;
        for (const double turn : {0.0, 0.25 * M_PI})
        {
            OrientedBox box;
            box.X_world_box = X_world_shape * Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ());
            box.half =
                Eigen::Vector3d(shape.radius / std::sqrt(2.0), shape.radius / std::sqrt(2.0), 0.5 * shape.length);
            boxes.push_back(box);
        }
        return boxes;
    }

    FloorMap::FloorMap(const std::vector<OrientedBox> &obstacles, const BaseColumn &column,
                       const std::vector<Eigen::Vector2d> &mustCover, double cellSize)
      : cell_(cellSize)
    {
        if (!(cellSize > 0.0))
            throw std::invalid_argument("FloorMap: cell size must be > 0");
        if (!(column.radius > 0.0))
            throw std::invalid_argument("FloorMap: base column radius must be > 0");
        // Shrinking by half a cell diagonal: the true column's centre is at most that far from the
        // nearest cell centre, which then clears every obstacle by the shrunk radius.
        radius_ = std::max(column.radius - 0.5 * std::sqrt(2.0) * cellSize, 1e-6);

        std::vector<const OrientedBox *> blocking;
        Eigen::AlignedBox2d area;
        for (const Eigen::Vector2d &p : mustCover)
            area.extend(p);
        for (const OrientedBox &box : obstacles)
        {
            if (box.maxZ() <= column.bottom + 1e-6 || box.minZ() >= column.top - 1e-6)
                continue;  // under the floor (the ground slab) or high enough to drive under
            blocking.push_back(&box);
            const Eigen::Vector2d c = box.X_world_box.translation().head<2>();
            const Eigen::Vector2d h = box.worldHalfExtents().head<2>();
            area.extend(c - h);
            area.extend(c + h);
        }
        if (area.isEmpty())
            area.extend(Eigen::Vector2d::Zero());
        const double pad = column.radius + 2.0 * cellSize + 0.5;
        origin_ = area.min() - Eigen::Vector2d::Constant(pad);
        nx_ = static_cast<long>(std::ceil((area.max().x() - area.min().x() + 2.0 * pad) / cellSize)) + 1;
        ny_ = static_cast<long>(std::ceil((area.max().y() - area.min().y() + 2.0 * pad) / cellSize)) + 1;
        label_.assign(static_cast<std::size_t>(nx_ * ny_), 0);

        // Block the cells within the shrunk radius of an obstacle anywhere over the column's
        // height. The vertical distance is sampled (exact for upright boxes, an over-estimate for
        // tilted ones, which keeps the map optimistic).
        for (const OrientedBox *box : blocking)
        {
            const double z0 = std::max(box->minZ(), column.bottom), z1 = std::min(box->maxZ(), column.top);
            const Eigen::Vector2d c = box->X_world_box.translation().head<2>();
            const Eigen::Vector2d h = box->worldHalfExtents().head<2>() + Eigen::Vector2d::Constant(radius_ + cellSize);
            const long i0 = std::max(0L, static_cast<long>(std::floor((c.x() - h.x() - origin_.x()) / cellSize)));
            const long i1 = std::min(nx_ - 1, static_cast<long>(std::ceil((c.x() + h.x() - origin_.x()) / cellSize)));
            const long j0 = std::max(0L, static_cast<long>(std::floor((c.y() - h.y() - origin_.y()) / cellSize)));
            const long j1 = std::min(ny_ - 1, static_cast<long>(std::ceil((c.y() + h.y() - origin_.y()) / cellSize)));
            constexpr int kHeights = 5;
            for (long i = i0; i <= i1; ++i)
                for (long j = j0; j <= j1; ++j)
                {
                    int &label = label_[static_cast<std::size_t>(i * ny_ + j)];
                    if (label < 0)
                        continue;
                    const Eigen::Vector2d p = origin_ + cellSize * Eigen::Vector2d(double(i), double(j));
                    for (int k = 0; k < kHeights && label >= 0; ++k)
                    {
                        const double z = z0 + (z1 - z0) * k / (kHeights - 1);
                        if (pointBoxDistance(Eigen::Vector3d(p.x(), p.y(), z), *box) < radius_)
                            label = -1;
                    }
                }
        }

        // Components of the free cells, 8-connected (a diagonal step between two blocked cells
        // is a step of the shrunk column, which the optimistic map allows).
        std::vector<int> seen(label_.size(), 0);
        std::deque<long> queue;
        int next = 0;
        for (long start = 0; start < nx_ * ny_; ++start)
        {
            if (label_[static_cast<std::size_t>(start)] < 0 || seen[static_cast<std::size_t>(start)])
                continue;
            seen[static_cast<std::size_t>(start)] = 1;
            label_[static_cast<std::size_t>(start)] = next;
            queue.push_back(start);
            while (!queue.empty())
            {
                const long k = queue.front();
                queue.pop_front();
                forEachNeighbour(k, [&](long cell, double) {
                    const auto n = static_cast<std::size_t>(cell);
                    if (label_[n] < 0 || seen[n])
                        return;
                    seen[n] = 1;
                    label_[n] = next;
                    queue.push_back(cell);
                });
            }
            ++next;
        }
        numComponents_ = static_cast<std::size_t>(next);
    }

    const std::vector<float> &FloorMap::clearance() const
    {
        if (!clearance_.empty())
            return clearance_;
        // Only routes need it (the connectivity checks do not): computed at the first route().
        // A Dijkstra sweep (brushfire) out of the blocked cells over 8-neighbour steps,
        // an over-estimate of the Euclidean distance by at most 8 %, fine for a cost term.
        clearance_.assign(label_.size(), std::numeric_limits<float>::infinity());
        using Item = std::pair<float, long>;
        std::priority_queue<Item, std::vector<Item>, std::greater<Item>> sweep;
        for (long k = 0; k < nx_ * ny_; ++k)
            if (label_[static_cast<std::size_t>(k)] < 0)
            {
                clearance_[static_cast<std::size_t>(k)] = 0.0F;
                sweep.emplace(0.0F, k);
            }
        while (!sweep.empty())
        {
            const auto [d, k] = sweep.top();
            sweep.pop();
            if (d > clearance_[static_cast<std::size_t>(k)])
                continue;
            forEachNeighbour(k, [&](long n, double length) {
                const float nd = d + static_cast<float>(length);
                if (nd < clearance_[static_cast<std::size_t>(n)])
                {
                    clearance_[static_cast<std::size_t>(n)] = nd;
                    sweep.emplace(nd, n);
                }
            });
        }
        return clearance_;
    }

    Eigen::Vector2d FloorMap::cellCentre(long k) const
    {
        return origin_ + cell_ * Eigen::Vector2d(double(k / ny_), double(k % ny_));
    }

    std::optional<std::vector<Eigen::Vector2d>> FloorMap::route(const Eigen::Vector2d &a, const Eigen::Vector2d &b,
                                                                double preferredClearance) const
    {
        const long start = cellIndex(a), goal = cellIndex(b);
        const int component = label_[static_cast<std::size_t>(start)];
        if (component < 0 || label_[static_cast<std::size_t>(goal)] != component)
            return std::nullopt;
        const std::vector<float> &clearance = this->clearance();
        const auto centre = [this](long k) { return cellCentre(k); };
        // Cost of a step of length l onto cell n: l, times up to 5 when n is right at a blocked cell.
        const auto stepCost = [&](long n, double l) {
            const double c = clearance[static_cast<std::size_t>(n)];
            const double shortfall =
                preferredClearance > 0.0 ? std::max(0.0, preferredClearance - c) / preferredClearance : 0.0;
            return l * (1.0 + 4.0 * shortfall);
        };
        std::vector<double> cost(label_.size(), std::numeric_limits<double>::infinity());
        std::vector<long> parent(label_.size(), -1);
        using Item = std::pair<double, long>;  // f, cell
        std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
        cost[static_cast<std::size_t>(start)] = 0.0;
        open.emplace((centre(goal) - centre(start)).norm(), start);
        while (!open.empty())
        {
            const auto [f, k] = open.top();
            open.pop();
            if (k == goal)
                break;
            const double g = cost[static_cast<std::size_t>(k)];
            if (f > g + (centre(goal) - centre(k)).norm() + 1e-9)
                continue;  // a stale entry
            forEachNeighbour(k, [&](long n, double length) {
                if (label_[static_cast<std::size_t>(n)] < 0)
                    return;
                const double ng = g + stepCost(n, length);
                if (ng < cost[static_cast<std::size_t>(n)])
                {
                    cost[static_cast<std::size_t>(n)] = ng;
                    parent[static_cast<std::size_t>(n)] = k;
                    open.emplace(ng + (centre(goal) - centre(n)).norm(), n);
                }
            });
        }
        if (start != goal && parent[static_cast<std::size_t>(goal)] < 0)
            return std::nullopt;
        std::vector<long> cells{goal};
        while (cells.back() != start)
            cells.push_back(parent[static_cast<std::size_t>(cells.back())]);
        std::reverse(cells.begin(), cells.end());

        // Straight cuts: from each kept cell, the furthest later cell reachable in a straight line
        // over free cells whose clearance is at least preferredClearance or, where an end of the
        // cut is closer to a blocked cell (a base next to a part it placed), what the ends have,
        // interpolated along the cut: a cut may leave or approach an obstacle but not run along it
        // closer than preferred.
        const auto straight = [&](std::size_t from, std::size_t to) {
            const double c0 = clearance[static_cast<std::size_t>(cells[from])];
            const double c1 = clearance[static_cast<std::size_t>(cells[to])];
            const Eigen::Vector2d p = centre(cells[from]), q = centre(cells[to]);
            const int samples = static_cast<int>(std::ceil((q - p).norm() / (0.5 * cell_))) + 1;
            for (int s = 0; s <= samples; ++s)
            {
                const double f = double(s) / samples;
                const auto k = static_cast<std::size_t>(cellIndex(p + (q - p) * f));
                const double needed = std::min(preferredClearance, (1.0 - f) * c0 + f * c1) - cell_;
                if (label_[k] < 0 || clearance[k] < needed)
                    return false;
            }
            return true;
        };
        std::vector<Eigen::Vector2d> waypoints{a};
        for (std::size_t from = 0; from + 1 < cells.size();)
        {
            std::size_t to = cells.size() - 1;
            while (to > from + 1 && !straight(from, to))
                --to;
            if (to + 1 < cells.size())
                waypoints.push_back(centre(cells[to]));
            from = to;
        }
        waypoints.push_back(b);
        return waypoints;
    }

    long FloorMap::cellIndex(const Eigen::Vector2d &p) const
    {
        // Points beyond the grid belong to its (free) border ring.
        const long i = std::clamp(static_cast<long>(std::lround((p.x() - origin_.x()) / cell_)), 0L, nx_ - 1);
        const long j = std::clamp(static_cast<long>(std::lround((p.y() - origin_.y()) / cell_)), 0L, ny_ - 1);
        return i * ny_ + j;
    }

    bool FloorMap::free(const Eigen::Vector2d &p) const
    {
        return label_[static_cast<std::size_t>(cellIndex(p))] >= 0;
    }

    std::vector<int> FloorMap::componentsNear(const Eigen::Vector2d &p) const
    {
        const int own = label_[static_cast<std::size_t>(cellIndex(p))];
        if (own >= 0)
            return {own};
        std::vector<int> labels;
        const double reach = radius_ + cell_;
        const long steps = static_cast<long>(std::ceil(reach / cell_));
        const long k = cellIndex(p);
        const long i = k / ny_, j = k % ny_;
        for (long ii = std::max(0L, i - steps); ii <= std::min(nx_ - 1, i + steps); ++ii)
            for (long jj = std::max(0L, j - steps); jj <= std::min(ny_ - 1, j + steps); ++jj)
            {
                const int label = label_[static_cast<std::size_t>(ii * ny_ + jj)];
                const Eigen::Vector2d c = cellCentre(ii * ny_ + jj);
                if (label >= 0 && (c - p).norm() <= reach &&
                    std::find(labels.begin(), labels.end(), label) == labels.end())
                    labels.push_back(label);
            }
        return labels;
    }

    bool FloorMap::connected(const Eigen::Vector2d &a, const Eigen::Vector2d &b) const
    {
        const std::vector<int> la = componentsNear(a), lb = componentsNear(b);
        if (la.empty() || lb.empty())
            return true;  // deep inside a blocked area: the map cannot tell
        for (int l : la)
            if (std::find(lb.begin(), lb.end(), l) != lb.end())
                return true;
        return false;
    }
    bool parkingAllowed(const Eigen::Vector2d &p, const ParkingRules &rules)
    {
        const auto keeps = [&p](const std::vector<Eigen::Vector2d> &points, double distance) {
            return std::all_of(points.begin(), points.end(),
                               [&](const Eigen::Vector2d &x) { return (x - p).squaredNorm() >= distance * distance; });
        };
        const auto offCorridor = [&](const std::pair<Eigen::Vector2d, Eigen::Vector2d> &line) {
            const Eigen::Vector2d d = line.second - line.first;
            const double length2 = d.squaredNorm();
            const double s = length2 > 0.0 ? std::clamp((p - line.first).dot(d) / length2, 0.0, 1.0) : 0.0;
            const Eigen::Vector2d nearest = line.first + s * d;
            return (p - nearest).squaredNorm() >= rules.corridorClearance * rules.corridorClearance;
        };
        return keeps(rules.goals, rules.goalClearance) && keeps(rules.supply, rules.supplyClearance) &&
               keeps(rules.robots, rules.robotSpacing) &&
               (rules.corridorClearance <= 0.0 ||
                std::all_of(rules.corridors.begin(), rules.corridors.end(), offCorridor));
    }

    std::vector<Eigen::Vector2d> parkingSpots(const Eigen::Vector2d &from, const ParkingRules &rules, double reach,
                                              double step)
    {
        if (!(step > 0.0))
            throw std::invalid_argument("parkingSpots: grid step must be > 0");
        if (!(reach >= 0.0))
            throw std::invalid_argument("parkingSpots: reach must be >= 0");
        std::vector<std::pair<double, Eigen::Vector2d>> spots;
        const long i0 = static_cast<long>(std::floor((from.x() - reach) / step));
        const long i1 = static_cast<long>(std::ceil((from.x() + reach) / step));
        const long j0 = static_cast<long>(std::floor((from.y() - reach) / step));
        const long j1 = static_cast<long>(std::ceil((from.y() + reach) / step));
        for (long i = i0; i <= i1; ++i)
            for (long j = j0; j <= j1; ++j)
            {
                const Eigen::Vector2d p(static_cast<double>(i) * step, static_cast<double>(j) * step);
                const double d = (p - from).norm();
                if (d <= reach && parkingAllowed(p, rules))
                    spots.emplace_back(d, p);
            }
        // Stable: equal distances keep the grid order.
        std::stable_sort(spots.begin(), spots.end(), [](const auto &a, const auto &b) { return a.first < b.first; });
        std::vector<Eigen::Vector2d> points;
        points.reserve(spots.size());
        for (const auto &spot : spots)
            points.push_back(spot.second);
        return points;
    }
}  // namespace stamp::tamp::detail
