// SPDX-License-Identifier: BSD-3-Clause
#include <stamp/tamp/AssemblyGraph.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stamp::tamp
{
    AssemblyGraph::AssemblyGraph(const Building &building, const AssemblyGraphOptions &options,
                                 const std::vector<OrientedBox> &staticSupports)
      : options_(options)
    {
        if (options.neighbourDistance < 0.0 || options.groundTolerance < 0.0 || options.groundWeight < 0.0 ||
            options.supportTolerance < 0.0)
            throw std::invalid_argument("stamp::tamp::AssemblyGraph: options must be >= 0");
        const std::size_t n = building.parts.size();
        for (std::size_t i = 0; i < n; ++i)
        {
            if (building.parts[i].id != i)
                throw std::invalid_argument("stamp::tamp::AssemblyGraph: building '" + building.name + "' part " +
                                            std::to_string(i) + " ('" + building.parts[i].name + "') has id " +
                                            std::to_string(building.parts[i].id) + ", expected its index");
            goals_.push_back(building.parts[i].goalBox());
            const OrientedBox &goal = goals_.back();
            bool grounded = goal.minZ() <= options.groundTolerance;
            for (const OrientedBox &support : staticSupports)
                grounded = grounded || (support.minZ() < goal.minZ() - options.supportTolerance &&
                                        signedDistance(goal, support) <= options.supportTolerance);
            onGround_.push_back(grounded);
        }
        neighbours_.assign(n, {});
        if (building.edges)
        {
            for (const auto &[a, b] : *building.edges)
            {
                if (a >= n || b >= n || a == b)
                    throw std::invalid_argument("stamp::tamp::AssemblyGraph: building '" + building.name +
                                                "' has an invalid edge (" + std::to_string(a) + ", " +
                                                std::to_string(b) + ") for " + std::to_string(n) + " parts");
                neighbours_[a].push_back(b);
                neighbours_[b].push_back(a);
            }
        }
        else
        {
            for (std::size_t a = 0; a < n; ++a)
                for (std::size_t b = a + 1; b < n; ++b)
                {
                    // Bounding spheres reject far pairs before the exact box-box distance.
                    const double centres =
                        (goals_[a].X_world_box.translation() - goals_[b].X_world_box.translation()).norm();
                    if (centres > goals_[a].half.norm() + goals_[b].half.norm() + options.neighbourDistance)
                        continue;
                    if (signedDistance(goals_[a], goals_[b]) <= options.neighbourDistance)
                    {
                        neighbours_[a].push_back(b);
                        neighbours_[b].push_back(a);
                    }
                }
        }
        for (auto &list : neighbours_)
        {
            std::sort(list.begin(), list.end());
            list.erase(std::unique(list.begin(), list.end()), list.end());
        }
        // The supports depend on the goals only: found once here, not at every query.
        const double tol = options.supportTolerance;
        supports_.assign(n, {});
        under_.assign(n, {});
        for (std::size_t part = 0; part < n; ++part)
        {
            const double bottom = goals_[part].minZ();
            for (std::size_t o : neighbours_[part])
            {
                if (goals_[o].minZ() >= bottom - tol || signedDistance(goals_[part], goals_[o]) > tol)
                    continue;
                supports_[part].push_back(o);
                if (goals_[o].maxZ() <= bottom + tol)
                    under_[part].push_back(o);
            }
        }
    }

    std::vector<AssemblyEdge> AssemblyGraph::edges() const
    {
        std::vector<AssemblyEdge> out;
        for (std::size_t a = 0; a < size(); ++a)
            for (std::size_t b : neighbours_[a])
                if (a < b)
                    out.emplace_back(a, b);
        return out;
    }

    void AssemblyGraph::checkPlacedSet(const PlacedSet &placed) const
    {
        if (placed.size() != size())
            throw std::invalid_argument("stamp::tamp::AssemblyGraph: placed set has " + std::to_string(placed.size()) +
                                        " entries for " + std::to_string(size()) + " parts");
    }

    bool AssemblyGraph::isPlaceable(std::size_t part, const PlacedSet &placed) const
    {
        checkPlacedSet(placed);
        if (placed.at(part))
            return false;
        if (onGround_[part])
            return true;
        const auto &nb = neighbours_[part];
        return std::any_of(nb.begin(), nb.end(), [&](std::size_t o) { return placed[o]; });
    }

    double AssemblyGraph::heuristic(std::size_t part, const PlacedSet &placed) const
    {
        checkPlacedSet(placed);
        const auto &nb = neighbours_.at(part);
        const auto count = std::count_if(nb.begin(), nb.end(), [&](std::size_t o) { return placed[o]; });
        return static_cast<double>(count) + (onGround_[part] ? options_.groundWeight : 0.0);
    }

    std::vector<std::size_t> AssemblyGraph::nextParts(const PlacedSet &placed) const
    {
        checkPlacedSet(placed);
        std::vector<std::pair<double, std::size_t>> scored;
        for (std::size_t i = 0; i < size(); ++i)
            if (isPlaceable(i, placed))
                scored.emplace_back(heuristic(i, placed), i);
        // Eq. 6: best h first; equal h in id order so the planner's choice is reproducible.
        std::sort(scored.begin(), scored.end(), [](const auto &x, const auto &y) {
            return x.first != y.first ? x.first > y.first : x.second < y.second;
        });
        std::vector<std::size_t> out;
        out.reserve(scored.size());
        for (const auto &s : scored)
            out.push_back(s.second);
        return out;
    }

    std::vector<std::size_t> AssemblyGraph::greedyOrder() const
    {
        PlacedSet placed = nothingPlaced();
        std::vector<std::size_t> order;
        for (;;)
        {
            const auto next = nextParts(placed);
            if (next.empty())
                return order;
            placed[next.front()] = true;
            order.push_back(next.front());
        }
    }

    bool AssemblyGraph::isSupported(std::size_t part, const PlacedSet &placed) const
    {
        checkPlacedSet(placed);
        if (onGround_.at(part))
            return true;
        const std::vector<std::size_t> &below = supports_[part];
        return std::any_of(below.begin(), below.end(), [&](std::size_t o) { return placed[o]; });
    }

    bool AssemblyGraph::allSupportsPlaced(std::size_t part, const PlacedSet &placed) const
    {
        checkPlacedSet(placed);
        if (onGround_.at(part))
            return true;
        // The parts wholly under it (top at or below its bottom) that it rests on: all of them.
        // Pieces that lean on a lower one beside them (the pavilion's inclined cassettes) are
        // not laid over a slot, and one of them may only be placeable after this one: for them
        // one support is enough, as in isSupported (pavilion m = 12: 3 of 5 seeds stuck at 108
        // of 113 parts when every lower neighbour counted).
        const std::vector<std::size_t> &under = under_[part];
        if (under.empty())
            return isSupported(part, placed);
        return std::all_of(under.begin(), under.end(), [&](std::size_t o) { return placed[o]; });
    }

    bool AssemblyGraph::isBeside(std::size_t a, std::size_t b) const
    {
        const OrientedBox &ga = goals_.at(a), &gb = goals_.at(b);
        const double tol = options_.supportTolerance;
        return std::abs(ga.minZ() - gb.minZ()) <= tol && std::abs(ga.maxZ() - gb.maxZ()) <= tol;
    }

    std::vector<std::size_t> AssemblyGraph::sideContacts(std::size_t part) const
    {
        std::vector<std::size_t> out;
        for (std::size_t n : neighbours(part))
            if (isBeside(part, n) && goalDistance(part, n) <= options_.supportTolerance)
                out.push_back(n);
        return out;
    }

    bool AssemblyGraph::hasOpenSide(std::size_t part, const std::vector<std::size_t> &inPlace) const
    {
        const Eigen::Vector3d centre = goals_.at(part).X_world_box.translation();
        std::vector<double> angles;
        for (std::size_t n : inPlace)
        {
            const Eigen::Vector3d d = goals_.at(n).X_world_box.translation() - centre;
            if (d.head<2>().norm() > 1e-9)
                angles.push_back(std::atan2(d.y(), d.x()));
        }
        if (angles.size() < 2)
            return true;
        std::sort(angles.begin(), angles.end());
        double largestGap = angles.front() + 2.0 * M_PI - angles.back();
        for (std::size_t k = 1; k < angles.size(); ++k)
            largestGap = std::max(largestGap, angles[k] - angles[k - 1]);
        return largestGap > M_PI + kOpenSideMargin;
    }

    bool AssemblyGraph::courseStaysFillable(std::size_t part, const PlacedSet &placed) const
    {
        checkPlacedSet(placed);
        // The course: everything reached from the part through side contacts.
        std::vector<std::size_t> course{part};
        std::vector<bool> inCourse(size(), false);
        inCourse[part] = true;
        for (std::size_t k = 0; k < course.size(); ++k)
            for (std::size_t n : sideContacts(course[k]))
                if (!inCourse[n])
                {
                    inCourse[n] = true;
                    course.push_back(n);
                }
        PlacedSet filled = placed;
        const auto placedSides = [&](std::size_t p, int extra) {
            std::vector<std::size_t> sides;
            for (std::size_t n : sideContacts(p))
                if (filled[n] || static_cast<int>(n) == extra)
                    sides.push_back(n);
            return sides;
        };
        const auto canSetIn = [&](std::size_t p) {
            if (!hasOpenSide(p, placedSides(p, -1)))
                return false;
            for (std::size_t n : sideContacts(p))
                if (!filled[n] && !hasOpenSide(n, placedSides(n, static_cast<int>(p))))
                    return false;
            return true;
        };
        for (bool progress = true; progress;)
        {
            progress = false;
            for (std::size_t p : course)
                if (!filled[p] && canSetIn(p))
                {
                    filled[p] = true;
                    progress = true;
                }
        }
        return std::all_of(course.begin(), course.end(), [&](std::size_t p) { return filled[p]; });
    }

    double AssemblyGraph::goalDistance(std::size_t a, std::size_t b) const
    {
        return signedDistance(goals_.at(a), goals_.at(b));
    }
}  // namespace stamp::tamp
