// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/geometric/PathGeometric.h>

#include <vector>

#include "ompl_st/SpaceTimeStateSpace.h"

namespace ompl_st
{
    /** \brief The timing half of a path-velocity decomposition (Kant & Zucker, IJRR 1986): given
        a fixed route in the spatial component, the earliest arrival along it among moving
        obstacles.

        The route is cut into points one lattice time step apart at full speed (and no further
        apart than that, so no joint exceeds its limit); a state of the search is (point, time
        step). From each state the robot waits, moves one point on at full speed or, when
        reversing is allowed, one point back (to make way for something coming towards it). Every
        move is checked with the SpaceInformation's motion validator (an
        ompl_st::SpaceTimeMotionValidator: its own spatial and time resolution), so a path found
        is as valid as one of STRRT. The search is A* on arrival time with the remaining
        full-speed time as heuristic: optimal on the lattice, deterministic, and complete on it
        up to the expansion budget (no sampling: it either finds the earliest lattice timing or
        proves there is none within the time bound).

        A route blocked for good (a wall across it) exhausts the budget; callers that can tell
        should check the route first. Use it as a fast first try before a complete search in
        space-time such as ompl_st::STRRT, which can also leave the route. */
    class PathTimingSearch
    {
    public:
        /** \throws ompl::Exception unless \a si has an ompl_st::SpaceTimeStateSpace. */
        explicit PathTimingSearch(ompl::base::SpaceInformationPtr si);

        /** \brief Duration of one lattice step (s, > 0; default 0.1).
            \throws ompl::Exception when \a seconds is not positive and finite. */
        void setTimeStep(double seconds);
        double getTimeStep() const { return timeStep_; }
        /** \brief States expanded before the search gives up (default 20000). */
        void setMaxExpansions(unsigned long expansions);
        unsigned long getMaxExpansions() const { return maxExpansions_; }
        /** \brief Whether the robot may move back along the route (default true). */
        void setAllowReversing(bool allow);
        bool getAllowReversing() const { return allowReversing_; }

        /** \brief Times the robot along \a route (states of the spatial component, at least one)
            from (route.front(), \a tStart) to route.back(), arriving at or after \a tArriveNotBefore
            and no later than the state space's time bound (or tStart + 1e4 s when unbounded).
            Writes the timed path (space-time states, only the corners of the timing kept) into
            \a path and returns true when found; false when no lattice timing exists, the start
            state is invalid, the budget ran out or \a ptc fired.
            \throws ompl::Exception when \a route is empty. */
        bool solve(const std::vector<const ompl::base::State *> &route, double tStart, double tArriveNotBefore,
                   const ompl::base::PlannerTerminationCondition &ptc, ompl::geometric::PathGeometric &path);

        /** \brief Of the last solve(): states expanded and motions checked. */
        unsigned long getExpansions() const { return expansions_; }
        unsigned long getMotionChecks() const { return motionChecks_; }

    private:
        ompl::base::SpaceInformationPtr si_;
        const SpaceTimeStateSpace *space_{nullptr};
        double timeStep_{0.1};
        unsigned long maxExpansions_{20000};
        bool allowReversing_{true};
        unsigned long expansions_{0};
        unsigned long motionChecks_{0};
    };
}  // namespace ompl_st
