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

        /** \throws ompl::Exception unless \a si has an ompl_st::SpaceTimeStateSpace. */
        explicit SpaceTimePathSimplifier(ompl::base::SpaceInformationPtr si, std::uint32_t seed = 0);

        /** \brief Random shortcuts between points on two segments (Geraerts & Overmars): when the
            straight space-time motion between them is valid, it replaces the part in between.
            Returns the number of shortcuts applied. attempts = 0: 10 * number of states.
            certifyFactor > 1: a shortcut is also re-checked that many times finer than the motion
            validator (SpaceTimeMotionValidator::checkMotionRefined) before it is applied. */
        unsigned int shortcut(ompl::geometric::PathGeometric &path, std::size_t fixedPrefix = 0,
                              unsigned int attempts = 0, unsigned int certifyFactor = 1) const;

        /** \brief How retimeToEarliestArrival() chooses and certifies new times. */
        struct RetimeOptions
        {
            /** Candidate times per state, evenly spaced from the earliest reachable time to the
                current one. */
            unsigned int candidatesPerState{16};
            /** When earlier candidates failed, the first one that passes is, by construction, just
                past where the discrete check stops seeing an obstacle (a door opening, an
                obstacle's trailing edge). With waits (the default) the margin, in time steps of the
                motion validator, is a temporal clearance: both motions of a moved state must also
                pass shifted this much earlier and later (checkMotionRefined's timeClearance), so a
                retimed motion passes no event in time closer than that. With waits = false the
                state is instead moved this much later than the first passing candidate (never later
                than its current time). The earliest reachable time (limited by speed, not by an
                obstacle) is taken as it is. 0: no margin. */
            double marginSteps{1.0};
            /** Both motions of a moved state are re-checked with this many times the motion
                validator's resolution (SpaceTimeMotionValidator::checkMotionRefined); a time that
                fails stays unused. <= 1: no re-check. */
            unsigned int certifyFactor{100};
            /** > 0: every free motion is first cut into equal pieces no longer than this (the
                space's distance); the new states lie on the motion, so the path is the same. Then
                a robot can also wait part-way along a motion, right before an obstacle that opens
                late (a door), and go on at full speed after it instead of crawling all the way.
                Redundant states are removed again at the end. */
            double maxPieceLength{0.0};
            /** With maxPieceLength: cut only motions slower than full speed (a motion at full speed
                cannot gain from a wait inside it; its states move earlier with its predecessor's).
                On a path that was retimed without pieces first, that leaves the pieces where the
                robot still crawls (towards an obstacle that opens late). */
            bool piecesOnlyWhereSlow{false};
            /** Bisection steps between the last failing and the first passing candidate (only when
                earlier candidates failed), to find the earliest passing time more closely than the
                candidate spacing. 0: the first passing candidate. */
            unsigned int bisectionSteps{6};
            /** A state may also be reached by waiting at its predecessor's configuration and then
                going at full speed (a wait state is inserted), instead of only by one slower motion:
                the robot waits right before an obstacle that opens late rather than crawling
                towards it. The motion to a state that keeps its time is re-checked finer when its
                predecessor moved; if that fails, the path is left as it was. */
            bool waits{true};
        };

        /** \brief Move every free state to the earliest time at which it can be reached from its
            (already re-timed) predecessor with the next motion still valid; the last state also has
            to pass \a isGoal at its new time. Configurations are unchanged, so the geometric path
            stays the same; only waiting is removed where the moving obstacles allow it.
            Returns true if the arrival time decreased. */
        bool retimeToEarliestArrival(ompl::geometric::PathGeometric &path, std::size_t fixedPrefix,
                                     const GoalCheck &isGoal, const RetimeOptions &options) const;
        /** \brief The same with RetimeOptions{candidatesPerState} (a margin of one time step, moved
            motions re-checked 100x finer, waits, bisection; no pieces). */
        bool retimeToEarliestArrival(ompl::geometric::PathGeometric &path, std::size_t fixedPrefix = 0,
                                     const GoalCheck &isGoal = {}, unsigned int candidatesPerState = 16) const;

        /** \brief Removes consecutive duplicates (same configuration and time) and waypoints that lie
            on the straight space-time line between their neighbours (when that motion validates):
            the geometric path and its timing stay the same. */
        unsigned int removeRedundantStates(ompl::geometric::PathGeometric &path, std::size_t fixedPrefix = 0) const;

        /** \brief Every motion valid (time monotonic, velocities, validity) and every state valid. */
        bool isValid(const ompl::geometric::PathGeometric &path) const;
        /** \brief isValid() with every motion checked at \a factor times the motion validator's
            resolution and, with \a clearance > 0 (seconds), also shifted by +-clearance in time
            (SpaceTimeMotionValidator::checkMotionRefined; other validators: checkMotion). */
        bool isValidRefined(const ompl::geometric::PathGeometric &path, unsigned int factor,
                            double clearance = 0.0) const;

        /** \brief Arrival time (time of the last state). */
        static double arrivalTime(const ompl::geometric::PathGeometric &path);

    private:
        bool checkRefined(const ompl::base::State *a, const ompl::base::State *b, unsigned int factor,
                          double clearance = 0.0) const;
        /** The part of checkRefined() beyond checkMotion(), for a motion that already passed it:
            the fine grid (factor > 1, with the shifts) or only the shifts (factor <= 1). */
        bool checkBeyondCoarse(const ompl::base::State *a, const ompl::base::State *b, unsigned int factor,
                               double clearance) const;
        double timeStep() const;
        bool retimeWithWaits(ompl::geometric::PathGeometric &path, std::size_t fixedPrefix, const GoalCheck &isGoal,
                             const RetimeOptions &options) const;
        /** Splits every motion into the state at index k >= \a firstFree into pieces at most
            \a maxPieceLength long in space (at most 1e4 per motion), so that retiming can move
            each piece on its own. */
        void subdivide(std::vector<ompl::base::State *> &states, std::size_t firstFree, double maxPieceLength,
                       bool onlyWhereSlow = false) const;
        ompl::base::SpaceInformationPtr si_;
        const SpaceTimeStateSpace *space_;
        mutable ompl::RNG rng_;
    };
}  // namespace ompl_st
