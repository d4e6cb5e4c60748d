// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <ompl/base/goals/GoalSampleableRegion.h>

#include <functional>
#include <limits>
#include <mutex>
#include <optional>
#include <vector>

#include "ompl_st/SpaceTimeStateSpace.h"

namespace ompl_st
{
    /** \brief A configuration of the spatial subspace, as its real values (copyToReals order). */
    using Configuration = std::vector<double>;

    /** \brief Lazy, time-conditioned goal configurations: given an arrival time t, return a goal
        configuration that is a goal at t, or nothing (yet). This is the paper's goal_sampler(t) of
        Alg. 3, where the keyframe optimizer (Eq. 4) plugs in. */
    using TimedGoalSampler = std::function<std::optional<Configuration>(double t)>;

    /** \brief A goal in space-time: a time window [t_lo, t_hi] (either end may be open, i.e.
        -/+infinity) and goal configurations that may depend on the arrival time.

        Goal configurations come from a fixed list (goals at any time in the window) and/or a lazy
        sampler. The planner (STRRT) asks for goals at times it chooses, via sampleAtTime(); the plain
        GoalSampleableRegion interface samples a time in the window itself (bounded by
        setSamplingHorizon() when the window is open).

        isSatisfied(y): t in the window and q within the threshold of a configuration known to be a
        goal (a fixed one, or one the sampler returned) - the planner's own goal roots are exactly
        such states. canSample() (maxSampleCount() > 0) is true as soon as a fixed goal exists or a sampler is set; a lazy
        sampler that has nothing yet makes sampleAtTime() return false, never throw.
    */
    class TimedGoal : public ompl::base::GoalSampleableRegion
    {
    public:
        /** \throws ompl::Exception unless \a si has an ompl_st::SpaceTimeStateSpace. */
        explicit TimedGoal(const ompl::base::SpaceInformationPtr &si);

        /** \brief Goals are valid for t in [tLo, tHi] (either bound may be infinite).
            \throws ompl::Exception when a bound is NaN or tLo > tHi. */
        void setTimeWindow(double tLo, double tHi);
        double getTimeLo() const { return tLo_; }
        double getTimeHi() const { return tHi_; }
        bool isTimeInWindow(double t) const { return t >= tLo_ && t <= tHi_; }

        /** \brief A goal configuration valid at any time in the window.
            \throws ompl::Exception when \a q's size is not the space's dimension. */
        void addConfiguration(const Configuration &q);
        /** \brief Lazy time-conditioned sampler (may return nothing). */
        void setSampler(TimedGoalSampler sampler);
        bool hasSampler() const { return static_cast<bool>(sampler_); }

        /** \brief Bound for time sampling when the window is open above (default t_lo + 10 or 10). */
        void setSamplingHorizon(double tMax) { horizon_ = tMax; }

        /** \brief Write into \a state (a space-time state) a goal at time \a t; false if none. */
        bool sampleAtTime(double t, ompl::base::State *state) const;
        /** \brief The same, drawing the choice among goal sources from \a rng (a planner's seeded
            RNG, so that a planner seed also fixes which goal configuration is used).
            \throws ompl::Exception when the lazy sampler returns a configuration of the wrong size
            (both overloads). */
        bool sampleAtTime(double t, ompl::base::State *state, ompl::RNG &rng) const;

        /** \brief The known goal configurations (fixed + returned by the sampler so far). */
        std::vector<Configuration> knownConfigurations() const;

        // ompl::base::GoalSampleableRegion
        /** \throws ompl::Exception when no goal configuration is available (no fixed goal and the
            lazy sampler has none yet): planners should check canSample() or use sampleAtTime(). */
        void sampleGoal(ompl::base::State *st) const override;
        unsigned int maxSampleCount() const override;
        bool couldSample() const override;
        double distanceGoal(const ompl::base::State *st) const override;
        bool isSatisfied(const ompl::base::State *st) const override;
        void print(std::ostream &out) const override;

    private:
        double spatialDistanceToKnown(const ompl::base::State *st) const;

        const SpaceTimeStateSpace *stSpace_;
        double tLo_{-std::numeric_limits<double>::infinity()};
        double tHi_{std::numeric_limits<double>::infinity()};
        double horizon_{std::numeric_limits<double>::quiet_NaN()};
        std::vector<Configuration> fixed_;
        TimedGoalSampler sampler_;
        mutable std::vector<Configuration> sampled_;
        mutable std::mutex mutex_;
        mutable ompl::RNG rng_;  // used only without a caller's RNG
        mutable std::mutex rngMutex_;
    };

    using TimedGoalPtr = std::shared_ptr<TimedGoal>;
}  // namespace ompl_st
