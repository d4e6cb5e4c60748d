// SPDX-License-Identifier: BSD-3-Clause
// Small helpers shared by the planner's sources (private to tamp).
#pragma once

#include <stamp/scene/RobotModel.h>
#include <stamp/tamp/Planner.h>

#include <algorithm>
#include <chrono>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

namespace stamp::tamp::detail
{
    using Clock = std::chrono::steady_clock;

    inline double secondsSince(Clock::time_point t0)
    {
        return std::chrono::duration<double>(Clock::now() - t0).count();
    }

    /** Indices of a mobile base's joints in the configuration, -1 where absent. By convention
        (resources/robots/README.md) a holonomic base's joints are named "*base_x", "*base_y",
        "*base_yaw" (URDF planar joints expand to <name>_x / _y / _yaw). */
    struct BaseJoints
    {
        int x{-1};
        int y{-1};
        int yaw{-1};
        bool mobile() const { return x >= 0 && y >= 0; }
    };

    inline BaseJoints baseJoints(const scene::RobotModel &model)
    {
        const auto endsWith = [](const std::string &s, const std::string &suffix) {
            return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
        };
        BaseJoints joints;
        const auto names = model.variableNames();
        for (std::size_t k = 0; k < names.size(); ++k)
        {
            if (endsWith(names[k], "base_x"))
                joints.x = static_cast<int>(k);
            else if (endsWith(names[k], "base_y"))
                joints.y = static_cast<int>(k);
            else if (endsWith(names[k], "base_yaw"))
                joints.yaw = static_cast<int>(k);
        }
        return joints;
    }

    /** When a robot could start on a part: free at (T_r of Eq. 7), and arriving at the part's
        start after the straight drive of its base from where it is then. */
    struct RobotReadiness
    {
        double freeAt{0.0};
        double arrival{0.0};
        bool standby{false};  ///< RobotSetup::standby
    };

    /** The order robots are offered a part in (PlannerOptions::robotOrder; ties by index).
        RobotOrder::Readiness: the part cannot be picked before \a pickNotBefore (its place
        waits for the parts below), so every robot arriving before then would wait: they rank
        equal at pickNotBefore, the shortest drive (arrival - freeAt) first. With \a
        standbyInReserve the robots on standby come after all the others, in the same order. */
    inline std::vector<std::size_t> offerOrder(const std::vector<RobotReadiness> &robots, double pickNotBefore,
                                               RobotOrder order, bool standbyInReserve = true)
    {
        std::vector<std::pair<double, double>> key(robots.size(), {0.0, 0.0});
        for (std::size_t r = 0; r < robots.size(); ++r)
            switch (order)
            {
                case RobotOrder::Availability:
                    key[r].first = robots[r].freeAt;
                    break;
                case RobotOrder::Arrival:
                    key[r].first = robots[r].arrival;
                    break;
                case RobotOrder::Readiness:
                    key[r] = {std::max(robots[r].arrival, pickNotBefore), robots[r].arrival - robots[r].freeAt};
                    break;
            }
        std::vector<std::size_t> ranked(robots.size());
        std::iota(ranked.begin(), ranked.end(), 0);
        std::stable_sort(ranked.begin(), ranked.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
        if (standbyInReserve)
            std::stable_partition(ranked.begin(), ranked.end(), [&](std::size_t r) { return !robots[r].standby; });
        return ranked;
    }
}  // namespace stamp::tamp::detail
