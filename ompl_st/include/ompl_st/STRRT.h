// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <ompl/base/Planner.h>
#include <ompl/geometric/PathGeometric.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "ompl_st/SpaceTimeStateSpace.h"

namespace ompl_st
{
    /** \brief Bidirectional space-time RRT (the paper's Alg. 3), with an optional anytime mode that
        keeps lowering the arrival time (ST-RRT*-style pruning and goal-tree rewiring, the paper's
        ref. [62]).

        Requirements: the SpaceInformation's state space is an ompl_st::SpaceTimeStateSpace and its
        motion validator should be an ompl_st::SpaceTimeMotionValidator (setup() installs one if the
        default DiscreteMotionValidator is still in place).

        Goals: any ompl::base::GoalSampleableRegion over the space-time space; the planner chooses
        the arrival time and overwrites the time of sampled goal states (so a plain GoalState works).
        With an ompl_st::TimedGoal, its window bounds the arrival time and goal configurations are
        requested lazily at the times the planner samples (goal_sampler(t) in Alg. 3).

        Algorithm (one iteration):
          1. update_bounds: goal times are sampled in [t_lo, t_ub]. t_lo is the earliest arrival
             (start time + minimal travel time to the nearest known goal configuration, clipped to
             the goal window), t_ub = t_lo + (factor * growth^k - 1) * (t_lo - t_start) for batch k
             (defaults 2 and 2: the first batch reaches twice the earliest arrival's duration, each
             further one doubles the range). Batch k lasts max(batch_size * growth^k,
             batch_tree_factor * tree vertices) iterations; t_ub grows only while no solution
             exists. With sample_early_times (default) the upper end of each sample's (and goal
             root's) time range is drawn so that its duration is log-uniform with offset
             D = t_lo - t_start, so the share of samples at early times falls with the logarithm
             of the horizon, not with its width: a short window late in time is still found.
          2. with probability goal_bias (always while the goal tree is empty) sample a goal time in
             the current batch's range and add a goal root (q_g, t).
          3. sample q uniformly, then t in the part of [t_start, t_ub] from which q is reachable
             from the start and from which some known goal is reachable (conditional sampling).
          4. extend tree A towards (q, t) by at most `range` (distance of Eq. 5; the goal tree
             extends backwards in time), then connect tree B to the new vertex; swap A and B.
        Every path is certified before it is reported: each motion re-checked certification_factor
        (100) times finer than the motion validator and, shifted by +-time_clearance (1) time steps
        of the validator, at its resolution (a temporal clearance from events such as a door
        opening, which no finite grid of checks rules out). A connection that fails is dropped and
        its failing motion cut from the tree; retiming and shortcuts certify what they change. So
        the best arrival, the anytime bound and pruning only ever come from certified paths.
        First-solution mode returns at the first certified connection. Anytime mode
        (optimize = true) then shrinks t_ub below the best arrival, prunes vertices that cannot improve it, rewires the goal
        tree to the earliest goal root, and returns when the termination condition fires.
        Every solution is added to the ProblemDefinition as soon as it is found (cost = arrival
        time), so exact-solution termination conditions work.

        Nearest neighbours: vertices are indexed by time; see SpaceTimeStateSpace for why the
        time-ordered scan is exact for the directed distance.
    */
    class STRRT : public ompl::base::Planner
    {
    public:
        explicit STRRT(const ompl::base::SpaceInformationPtr &si);
        ~STRRT() override;

        using ompl::base::Planner::solve;  // keep solve(double seconds) visible
        ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition &ptc) override;
        void clear() override;
        /** \throws ompl::Exception unless the problem's space is an ompl_st::SpaceTimeStateSpace. */
        void setup() override;
        void getPlannerData(ompl::base::PlannerData &data) const override;

        /** \brief Maximum Eq. 5 distance of one extension step (0: 0.06 * spatial extent at full speed). */
        void setRange(double range);
        double getRange() const;
        /** \brief Probability of adding a goal root in an iteration. */
        void setGoalBias(double p);
        double getGoalBias() const;
        /** \brief lambda of Eq. 5 (sets it on the state space).
            \throws ompl::Exception when the space is not an ompl_st::SpaceTimeStateSpace or
            \a lambda is outside (0, 1]. */
        void setLambda(double lambda);
        double getLambda() const;
        /** \brief First batch: goal times up to t_lo + factor * (t_lo - t_start).
            \throws ompl::Exception when \a factor < 1. */
        void setInitialTimeBoundFactor(double factor);
        double getInitialTimeBoundFactor() const;
        /** \brief Factor by which the batch's time range grows while no solution is found.
            \throws ompl::Exception unless \a growth > 1. */
        void setTimeBoundGrowth(double growth);
        double getTimeBoundGrowth() const;
        /** \brief Iterations of the first batch of goal times; batch k lasts batch_size * growth^k
            iterations (or batch_tree_factor x the trees' vertices if more), so samples per unit of
            time stay constant as the range grows. */
        void setBatchSize(unsigned int iterations);
        unsigned int getBatchSize() const;
        /** \brief Anytime mode (keep improving the arrival time until the termination condition). */
        void setOptimize(bool optimize);
        bool getOptimize() const;
        /** \brief Rewire radius factor for the goal tree in anytime mode (times range). */
        void setRewireFactor(double factor);
        double getRewireFactor() const;
        /** \brief Retime each solution greedily to its earliest feasible arrival before reporting it. */
        void setRetimeSolutions(bool retime);
        bool getRetimeSolutions() const;
        /** \brief Batches also last at least factor x (start tree + goal tree vertices) iterations
            (0: only batch_size x growth^k). */
        void setBatchTreeFactor(double factor);
        double getBatchTreeFactor() const;
        /** \brief Each sample and goal root draws the upper end of its time range log-uniformly
            (offset: the earliest arrival's duration) below the current bound instead of using the
            bound itself, so that early times keep their weight while the horizon grows (a short
            window late in time stays findable). */
        void setSampleEarlyTimes(bool early);
        bool getSampleEarlyTimes() const;
        /** \brief Every path is re-checked at this many times the motion validator's resolution
            before it is reported (SpaceTimeMotionValidator::checkMotionRefined): a connection that
            fails is dropped and its failing motion cut from the tree. 1 (and time_clearance 0): off. */
        void setCertificationFactor(unsigned int factor);
        unsigned int getCertificationFactor() const;
        /** \brief Temporal clearance of certified motions, in time steps of the motion validator:
            every motion of a returned path also passes shifted this much earlier and later
            (SpaceTimeMotionValidator::checkMotionRefined's timeClearance; retiming keeps the same
            margin, SpaceTimePathSimplifier::RetimeOptions::marginSteps). 0: none. */
        void setTimeClearance(double steps);
        double getTimeClearance() const;
        /** \brief Retiming cuts each motion into pieces of at most 0.5 % of the spatial extent first
            (SpaceTimePathSimplifier::RetimeOptions::maxPieceLength), so that the robot can wait
            right before an obstacle that opens late instead of crawling along the whole motion,
            and bisects for the earliest passing time (RetimeOptions::bisectionSteps). Only while
            the certification is on (certification_factor > 1 or time_clearance > 0): these find
            the boundaries of what the check sees, and only its clearance keeps paths off them. */
        void setRefinedRetiming(bool pieces);
        bool getRefinedRetiming() const;
        /** \brief Shortcut each solution (SpaceTimePathSimplifier::shortcut, every shortcut certified)
            before retiming it: a tree path's detours cost arrival time once it is retimed. */
        void setShortcutSolutions(bool shortcut);
        bool getShortcutSolutions() const;
        /** \brief With sample_early_times: a probe batch of batch_size iterations before the first
            one, with goal times up to t_lo + (probe - 1) * (t_lo - t_start); batch k >= 1 is then
            the batch k - 1 of the schedule above. 1: no probe batch.
            \throws ompl::Exception when \a factor < 1. */
        void setTimeBoundProbe(double factor);
        double getTimeBoundProbe() const;
        /** \brief With the certification: how many shortcut paths of each solution's tree path
            (as many attempts as it has states each) are retimed and compared (default 4). */
        void setShortcutCandidates(unsigned int candidates);
        unsigned int getShortcutCandidates() const;
        /** \brief With the certification: a solution's post-processing (retiming stages, shortcut
            candidates) stops as soon as its earliest candidate's duration is within this fraction
            of a lower bound on any certified arrival's (default 0.01): the earliest reachable
            arrival, for a goal with a fixed set of configurations (GoalState, GoalStates, a
            TimedGoal without a sampler) also the earliest time at which one of them passes the
            validity check, scanned on the validator's time grid and bisected, plus the temporal
            clearance (not for GoalLazySamples, whose set may still grow).
            Further candidates could gain at most that fraction. 0: only at the bound itself.
            \throws ompl::Exception when \a slack < 0 or NaN. */
        void setStopSlack(double slack);
        double getStopSlack() const;
        /** \brief Solutions of the last solve() whose post-processing stopped early (stop_slack). */
        std::uint64_t getEarlyStops() const;
        /** \brief Connections the certification rejected in the last solve(). */
        std::uint64_t getCertificationRejections() const;
        /** \brief Seed of this planner's random numbers; 0 draws from OMPL's global RNG. */
        void setSeed(std::uint32_t seed);
        std::uint32_t getSeed() const;

        /** \brief Arrival time of the best solution found so far (+inf if none). */
        double getBestArrivalTime() const;
        /** \brief One entry per improved solution: seconds since solve() started and arrival time. */
        struct Improvement
        {
            double elapsed;
            double arrival;
        };
        const std::vector<Improvement> &getSolutionHistory() const;
        /** \brief Iterations of the last solve() call. */
        std::uint64_t getIterations() const;
        /** \brief Vertices of the start tree (its roots included; 0 before the first solve()).
            A start tree that stays at its root for many iterations means that no motion from the
            start is valid: a termination condition may give up on it. */
        std::size_t getStartTreeSize() const;
        /** \brief Vertices of the goal tree (its roots included). */
        std::size_t getGoalTreeSize() const;
        /** \brief The time bound of the current batch (upper end of sampled goal times). */
        double getCurrentTimeBound() const;

    private:
        struct Impl;
        std::unique_ptr<Impl> impl_;
    };

    using STRRTPtr = std::shared_ptr<STRRT>;
}  // namespace ompl_st
