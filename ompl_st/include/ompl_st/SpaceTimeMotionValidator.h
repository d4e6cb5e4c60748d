// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <functional>
#include <vector>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>

#include "ompl_st/SpaceTimeStateSpace.h"

namespace ompl_st
{
    /** \brief Motion validation in space-time.

        A motion (q_a, t_a) -> (q_b, t_b) is valid only if
          1. time does not go backwards (t_b > t_a, or t_b == t_a with q_a == q_b),
          2. every velocity limit of the SpaceTimeStateSpace holds (isReachable()),
          3. interpolated states are valid, checked at a spatial resolution (the space's longest valid
             segment, as for ordinary OMPL motions) *and* a time resolution, because obstacles move
             while a robot waits in place.

        Time resolution, in order of precedence:
          - setTimeResolution(dt): at most dt seconds between two checked states;
          - setMaxObstacleSpeed(u): dt = s / u, with s the longest valid segment and u the fastest
            speed at which an obstacle's boundary moves through the configuration space (in the
            units of the space's distance per second);
          - default: dt = s / v, v the (smallest) velocity limit of the robot.

        What a check guarantees (and what not). Between two consecutive checked states of a motion
        the robot moves at most s (in the space's distance) and time advances at most dt, so an
        obstacle moving no faster than u (default: no faster than the robot's own speed limit)
        advances at most one segment s between two checks, and a waiting robot is checked as
        densely in time as a moving one is in space. An obstacle that overlaps the motion for less
        than one check interval can still be missed: a thin obstacle, a fast obstacle whose speed
        was not declared, or an event in time (a door that opens, a goal region that appears) a
        few milliseconds away from a checked state. No discrete check rules those out; this is why
        STRRT keeps a margin when it retimes a path and certifies every path it returns with
        checkMotionRefined() at a finer resolution (STRRT::setCertificationFactor).

        Both checkMotion() overloads are implemented; the lastValid one reports the last valid state
        and its fraction along the motion (ompl::tools::Benchmark and path simplifiers need it).
    */
    class SpaceTimeMotionValidator : public ompl::base::MotionValidator
    {
    public:
        /** \throws ompl::Exception unless \a si has an ompl_st::SpaceTimeStateSpace (both overloads). */
        explicit SpaceTimeMotionValidator(const ompl::base::SpaceInformationPtr &si);
        explicit SpaceTimeMotionValidator(ompl::base::SpaceInformation *si);
        ~SpaceTimeMotionValidator() override;

        bool checkMotion(const ompl::base::State *s1, const ompl::base::State *s2) const override;
        bool checkMotion(const ompl::base::State *s1, const ompl::base::State *s2,
                         std::pair<ompl::base::State *, double> &lastValid) const override;

        /** \brief Largest time step between two checked states; <= 0 restores the default. */
        void setTimeResolution(double dt);
        /** \brief The time step in use (explicit, from the obstacle speed, or the default). */
        double getTimeResolution() const;

        /** \brief Fastest speed of an obstacle's boundary through the configuration space (distance
            units of the space per second); the time step becomes s / u (unless setTimeResolution()
            gave one). <= 0 restores the default (the robot's smallest velocity limit). */
        void setMaxObstacleSpeed(double u);
        double getMaxObstacleSpeed() const;

        /** \brief checkMotion() with \a factor times as many checked states (the same endpoints and
            velocity checks): the certification of a returned path at a finer resolution.
            factor <= 1 is checkMotion(). With \a timeClearance > 0 the same motion shifted that many
            seconds earlier and later must pass checkMotion() too (a direction whose shifted states
            leave the space's time bounds is skipped): a temporal clearance, so that a motion does
            not pass an event in time (a door opening, a moving obstacle's edge) closer than that,
            which no finite grid of checks could otherwise rule out. */
        bool checkMotionRefined(const ompl::base::State *s1, const ompl::base::State *s2, unsigned int factor,
                                double timeClearance = 0.0) const;

        /** \brief Only the temporal-clearance part of checkMotionRefined(): the motion shifted
            \a timeClearance seconds earlier and later, each at the validator's resolution (a
            direction whose shifted states leave the space's time bounds is skipped). The motion
            itself is not checked: for a motion that already passed checkMotion(). */
        bool checkMotionShifted(const ompl::base::State *s1, const ompl::base::State *s2, double timeClearance) const;

        /** \brief A lower bound on a state's space-time clearance: r such that every state (q', t')
            within the space's bounds with d(q, q') + u |t' - t| < r is valid, d the configuration
            space's distance and u = getClearanceSpeed(); r <= 0: unknown (the state is then checked
            with the validity checker). A correct bound makes the motion checks cheaper, never
            different: a checked state that lies inside the ball of an earlier checked state on
            the same motion is known to be valid and skipped, every other one goes to the validity
            checker, so every check (checkMotion, the refined and the shifted ones) accepts exactly
            the motions whose checked states are all valid. An overestimate breaks that. */
        using ClearanceFunction = std::function<double(const ompl::base::State *)>;
        /** \brief Installs the clearance bound (an empty function removes it). It assumes that the
            space's interpolation moves at a uniform rate in its distance (straight lines in
            real vector spaces). */
        void setClearance(ClearanceFunction clearance);
        bool hasClearance() const { return static_cast<bool>(clearance_); }
        const ClearanceFunction &getClearance() const { return clearance_; }
        /** \brief The u of the clearance bound: the declared obstacle speed
            (setMaxObstacleSpeed), else the robot's smallest velocity limit. */
        double getClearanceSpeed() const;

        /** \brief Number of interpolation segments used to check the motion a -> b. */
        unsigned int segmentCount(const ompl::base::State *a, const ompl::base::State *b) const;

        /** \brief Checking the states of one motion on several threads.
            `checkers[w]` judges states for worker w and must answer as the SpaceInformation's
            validity checker does (typically the same check on a copy of the world, one per
            thread); `checkers[0]` runs on the calling thread. `run(job)` must call job(0) on the
            calling thread and may call job(w) for other w in [1, checkers.size()), each at most
            once and concurrently, and returns when all calls have returned. A motion with at
            least `minStates` interpolated states is shared out among the calls (each takes the
            next state of the sequential order until none is left); the answer is the same as
            on one thread: the same valid / invalid verdict, and for the lastValid overload the
            same first invalid state (a call skips states past the earliest invalid one found).
            The clearance-bound walk (setClearance) stays on the calling thread. With parallel
            checks installed the validator keeps scratch states per worker, so one thread at a
            time may call it (without them it is as thread-safe as its validity checker). */
        struct ParallelChecks
        {
            std::vector<ompl::base::StateValidityCheckerFn> checkers;
            std::function<void(const std::function<void(unsigned int)> &)> run;
            unsigned int minStates{8};
        };
        /** \brief Installs parallel checking (fewer than two checkers, or no `run`, removes it). */
        void setParallelChecks(ParallelChecks checks);
        bool hasParallelChecks() const { return parallel_.checkers.size() > 1 && static_cast<bool>(parallel_.run); }

    private:
        void init();
        bool checkInterpolated(const ompl::base::State *s1, const ompl::base::State *s2, unsigned int n) const;
        bool checkWithClearance(const ompl::base::State *s1, const ompl::base::State *s2, unsigned int n) const;
        bool shiftedPass(const ompl::base::State *s1, const ompl::base::State *s2, double timeClearance) const;
        const SpaceTimeStateSpace *stSpace_{nullptr};
        double timeResolution_{0.0};  // 0: default
        double obstacleSpeed_{0.0};   // 0: default
        ClearanceFunction clearance_;
        ParallelChecks parallel_;
        /** Checks states order[k] / n (k in [0, order.size())) of s1 -> s2 on the workers; the
            smallest k whose state is invalid, or order.size() if all are valid. With
            \a firstOnly false, any invalid k may be returned (the verdict is all that counts).
            With \a exactEnd, index n is s2 itself rather than the interpolation to it. */
        std::size_t parallelFirstInvalid(const ompl::base::State *s1, const ompl::base::State *s2, unsigned int n,
                                         const std::vector<unsigned int> &order, bool firstOnly, bool exactEnd) const;
        /** The states checkInterpolated visits, in its order (indices of n; n itself first when
            \a withEnd), in orderScratch_. */
        const std::vector<unsigned int> &bisectionOrder(unsigned int n, bool withEnd) const;
        mutable std::vector<ompl::base::State *> workerStates_;  // one scratch state per worker
        mutable std::vector<unsigned int> orderScratch_;
    };
}  // namespace ompl_st
