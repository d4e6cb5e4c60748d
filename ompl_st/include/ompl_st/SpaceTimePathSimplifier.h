// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <ompl/base/SpaceInformation.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/RandomNumbers.h>

#include <cstdint>
#include <functional>

#include "ompl_st/SpaceTimeStateSpace.h"

namespace ompl_st
{
    /** \brief Post-processing of space-time paths (the paper's Sec. IV-C, "shortcutting [63]").

        All operations keep time monotonic, the velocity limits and validity (through the
        SpaceInformation's motion validator, which should be an ompl_st::SpaceTimeMotionValidator),
        and never touch a fixed prefix: states [0, fixedPrefix) stay exactly as they are (Eq. 2:
        parts of a path that were fixed earlier cannot be altered).
    */
    class SpaceTimePathSimplifier
    {
    public:
        /** \brief Predicate on the final state of a path (e.g. "is a goal at this time"). */
        using GoalCheck = std::function<bool(const ompl::base::State *)>;

        explicit SpaceTimePathSimplifier(ompl::base::SpaceInformationPtr si, std::uint32_t seed = 0);

        /** \brief Random shortcuts between points on two segments (Geraerts & Overmars): when the
            straight space-time motion between them is valid, it replaces the part in between.
            Returns the number of shortcuts applied. attempts = 0: 10 * number of states. */
        unsigned int shortcut(ompl::geometric::PathGeometric &path, std::size_t fixedPrefix = 0,
                              unsigned int attempts = 0) const;

        /** \brief Move every free state to the earliest time at which it can be reached from its
            (already re-timed) predecessor with the next motion still valid; the last state also has
            to pass \a isGoal at its new time. Configurations are unchanged, so the geometric path
            stays the same; only waiting is removed where the moving obstacles allow it.
            Returns true if the arrival time decreased. */
        bool retimeToEarliestArrival(ompl::geometric::PathGeometric &path, std::size_t fixedPrefix = 0,
                                     const GoalCheck &isGoal = {}, unsigned int candidatesPerState = 16) const;

        /** \brief Removes consecutive duplicates (same configuration and time) and waypoints that lie
            on the straight space-time line between their neighbours (when that motion validates):
            the geometric path and its timing stay the same. */
        unsigned int removeRedundantStates(ompl::geometric::PathGeometric &path, std::size_t fixedPrefix = 0) const;

        /** \brief Every motion valid (time monotonic, velocities, validity) and every state valid. */
        bool isValid(const ompl::geometric::PathGeometric &path) const;

        /** \brief Arrival time (time of the last state). */
        static double arrivalTime(const ompl::geometric::PathGeometric &path);

    private:
        ompl::base::SpaceInformationPtr si_;
        const SpaceTimeStateSpace *space_;
        mutable ompl::RNG rng_;
    };
}  // namespace ompl_st
