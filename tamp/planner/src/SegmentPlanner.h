// SPDX-License-Identifier: BSD-3-Clause
// One segment of a subproblem (paper Alg. 2, lines "plan path"): one robot, from where it is at
// the time it becomes free (Eq. 2: T_r) to a timed goal (the next mode switch), among everything
// already planned, with ompl_st::STRRT (Alg. 3); then shortcut, retime, smooth, and a dense
// re-check before the caller commits it to the timeline. Private to tamp.
#pragma once

#include <stamp/tamp/Planner.h>

#include <stamp/scene/Scene.h>

#include "WorkerPool.h"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl_st/SpaceTimeStateSpace.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ompl_st
{
    class STRRT;
    class TimedGoal;
}  // namespace ompl_st

namespace stamp::tamp::detail
{
    /** \brief Where a segment must end: a time window and either a fixed configuration (a
        handover take, a leave move) or a lazy, time-conditioned sampler (the keyframes, Sec. IV-C). */
    /** A tool on its way to the part it will grasp (a pick, a take) or back from the part it
        let go of (after a place or a give). The search lets the two touch by the contact
        tolerance anywhere (ToolContacts in Planner.cpp); the segment's dense re-check only near
        the grasp, as the validator does ("a tool on the face it grasps"): within half the
        designed-contact reach and angle of where tool and part are at the grasp, so that the
        pair's relative pose stays within the validator's window. */
    struct FreeTool
    {
        std::size_t part{0};
        bool graspAtEnd{true};  ///< the grasp is the segment's last configuration (else its first)
        double tolerance{0.0};
        double reach{0.0};
        double reachAngle{0.0};
    };

    struct SegmentGoal
    {
        /** Set for segments whose tool does not hold the part it is near (FreeTool). */
        std::optional<FreeTool> freeTool;
        double tLo{0.0};
        double tHi{0.0};  ///< == tLo: arrival at exactly that time (a handover, the fixed-time baseline)
        std::optional<Eigen::VectorXd> configuration;
        std::function<std::optional<Eigen::VectorXd>(double t)> sampler;
        /** Region of interest for the base translation bounds: world points the robot works at. */
        std::vector<Eigen::Vector3d> workPoints;
        /** Whether the arrival may move earlier by retiming (not for a shared switch). */
        bool retimable{true};
        /** ST-RRT iterations; 0 = PlannerOptions::segmentIterations. */
        unsigned int iterationBudget{0};
        /** Whether the end configuration, held, must stay clear of everything committed for later
            times (the robot's last motion in a while). Off for switches the robot moves on from
            right away: its next segment is checked then. */
        bool checkHold{true};
        /** The anytime search's share after a first solution; unset:
            PlannerOptions::arrivalImprovement. */
        std::optional<double> arrivalImprovement;
        /** The longest a goal held after it (checkHold) may keep the robot waiting, beyond its
            shortest travel time, until committed motion no longer runs into it there; past that
            the segment fails at once (a robot waiting to arrive is taken for busy). */
        double maxHoldWait{std::numeric_limits<double>::infinity()};
    };

    struct SegmentStats
    {
        double pathSeconds{0.0};  ///< in the ST-RRT, goal sampling excluded
        double postSeconds{0.0};
        long iterations{0};  ///< ST-RRT iterations
        bool smoothed{false};
    };

    struct SegmentResult
    {
        bool ok{false};
        scene::Trajectory trajectory;  ///< from (q_start, t_start) to the goal, when ok
        std::string failure;
        SegmentStats stats;
    };

    /** \brief The space-time search space of one segment: joint bounds around where the robot
        works, velocity limits, time bounds, collision checks against the scene's timeline. */
    struct SearchSpace
    {
        std::shared_ptr<ompl_st::SpaceTimeStateSpace> space;
        ompl::base::SpaceInformationPtr si;
        double tMax{0.0};  ///< latest arrival searched
    };

    /** \brief Samples of a RealVectorStateSpace: every joint uniform within the space's bounds,
        one joint (a mobile base's yaw) uniform within [lo, hi] instead. Every draw comes from the
        sampler's own rng_, the one STRRT seeds (a window as wide as the bounds gives exactly
        the draws of OMPL's RealVectorStateSampler). Why: the base yaw of the mobile manipulator
        spans two turns (+-2 pi), half of the squared extent of its search space; uniform samples
        then lie some 4 rad of yaw away from the start on average, which dominates the nearest-
        neighbour choices of the ST-RRT, while any heading is within half a turn. */
    class WindowedJointSampler : public ompl::base::StateSampler
    {
    public:
        WindowedJointSampler(const ompl::base::StateSpace *space, unsigned int joint, double lo, double hi);
        void sampleUniform(ompl::base::State *state) override;
        void sampleUniformNear(ompl::base::State *state, const ompl::base::State *near, double distance) override;
        void sampleGaussian(ompl::base::State *state, const ompl::base::State *mean, double stdDev) override;

    private:
        unsigned int joint_;
        double lo_, hi_;
    };

    /** \brief When a part's goal pose is free for good (see SegmentPlanner::goalClearFrom). */
    struct GoalClearance
    {
        /** The earliest time from which the part at its goal stays clear of everything committed;
            +inf when robots resting for good (\a blockers) are in the way. */
        double from{0.0};
        std::vector<std::size_t> blockers;  ///< robots in the way at rest (when from is +inf)
    };

    /** \brief Plans segments of robot motions in a Scene. Holds references: the scene and the
        options must outlive it.

        With a pool of W > 1 workers and W - 1 copies of the scene (built like it; see
        Scene::syncFrom), the collision checks of one motion (the searches' and the
        simplifiers' motion checks) and of one trajectory (trajectoryValid) are shared out among
        the workers, worker w > 0 querying copy w - 1; every answer is the one a single thread
        gives, so the plans do not depend on W. The copies are brought up to date before each
        shared check. */
    class SegmentPlanner
    {
    public:
        SegmentPlanner(scene::Scene &scene, const PlannerOptions &options, std::vector<scene::Scene *> copies = {},
                       WorkerPool *pool = nullptr);

        /** \brief Plans robot r from (q_start, t_start) to the goal. \a seed fixes the planner's
            randomness; \a keyframeSeconds (time spent in goal sampling) is subtracted from the
            path planning time; \a stop ends the search early (time limit, cancel). A fixed goal
            held after it (checkHold) is arrived at no earlier than holdClearFrom(). */
        SegmentResult plan(std::size_t r, const Eigen::VectorXd &q_start, double t_start, const SegmentGoal &goal,
                           std::uint32_t seed, const double &keyframeSeconds, const std::function<bool()> &stop);

        /** \brief Dense check of a trajectory of robot r against the scene's timeline (every half
            collisionResolution in joint space and timeResolution / 2 in time, plus the
            validator's grid), and of its last configuration, held, up to committedHorizon(). */
        bool trajectoryValid(std::size_t r, const scene::Trajectory &trajectory, std::string *why = nullptr,
                             bool checkHold = true);

        /** \brief Every robot, with what it carries, clear of everything at each of \a times
            (margin 0: the independent validator's criterion). A segment's dense check covers the
            pairs of its own robot at its own times and at the waypoints committed before it; the
            validator also samples every other pair at every robot's waypoints and every phase
            start, so the times a subproblem adds are checked here for the pairs it does not
            involve. \a why names the first contact. */
        bool sceneClearAt(const std::vector<double> &times, std::string *why = nullptr);

        /** \brief Robot r holding its timeline's last configuration from its T_r on stays clear of
            everything committed for later times. */
        bool holdClear(std::size_t r, std::string *why = nullptr);

        /** \brief Robot r at rest at \a q after everything committed (all robots holding,
            parts resting) is clear: a place it may go to and stay. */
        bool restsClear(std::size_t r, const Eigen::VectorXd &q, std::string *why = nullptr);
        /** \brief The latest time anything is planned until (robots' T_r, parts' last phases). */
        double committedHorizon() const;

        /** \brief A part resting from \a tFrom on (just placed) stays clear of every motion
            already committed for later times (on the validator's grid and the committed knots
            up to committedHorizon(), certified between them by the others' motion bounds). */
        bool partRestsClear(std::size_t part, double tFrom);
        /** \brief The earliest time t >= \a tFrom from which the part, put at \a X_goal,
            stays clear of all committed motion (robots other than \a movers, held after their
            T_r, and carried parts) up to committedHorizon() and beyond. A lower bound for the
            place (the robot that placed the part below may still be retracting from where this
            one goes), sampled on a grid of \a step s; it is no collision check of a plan. */
        GoalClearance goalClearFrom(std::size_t part, const Eigen::Isometry3d &X_goal, double tFrom,
                                    const std::vector<std::size_t> &movers, double step = 0.05);

        /** \brief max_j |q_b - q_a|_j / vmax_j: the shortest time robot r needs from a to b. */
        double minTravelTime(std::size_t r, const Eigen::VectorXd &a, const Eigen::VectorXd &b) const;

        /** \brief The validator's time step (the planner's time resolution when it has none):
            the grid of the hold and rest checks. */
        double gridStep() const;

        /** \brief The first time (on the validator's grid) in [\a tFrom, \a tUntil] at which robot
            r holding still at \a q (with what it carries) would touch committed motion; +inf
            when none (only the wait that is planned matters, not all of the committed horizon). */
        double holdClearUntil(std::size_t r, const Eigen::VectorXd &q, double tFrom, double tUntil);

        /** \brief The earliest arrival at \a q, at or after \a tFrom, from which robot r holding
            still there stays clear of all committed motion: just after the last time, on the
            hold check's own times (the validator's grid and the committed knots, up to just
            past committedHorizon()), at which it would touch something; \a tFrom when it never
            would; +inf when it is blocked for good (\a why names the contact then). */
        double holdClearFrom(std::size_t r, const Eigen::VectorXd &q, double tFrom, std::string *why = nullptr);

    private:
        /** Robot r holding still at \a q may be run into during [t0, t1] (closer than the
            clearance at t0, or another robot moving more in [t0, t1] than it is away). */
        bool holdRunInto(std::size_t r, const Eigen::VectorXd &q, double t0, double t1);
        /** What the pairs found within reach at t0 of a body that holds still say about
            [t0, t1], given each robot's motion bound over it (\a motion): Touching when one is
            closer than the clearance, Unsure when a moving side may cover its distance less
            the clearance (conservative advancement), else Clear. \a self: the robot holding
            still (-1 for a resting part), whose own pairs do not count. */
        enum class PairsOver
        {
            Clear,
            Unsure,
            Touching
        };
        PairsOver pairsOver(const std::vector<scene::DistanceResult> &pairs, const std::vector<double> &motion,
                            int self) const
        {
            return pairsOver(scene_, pairs, motion, self);
        }
        /** The same with the bodies' movers looked up in \a scene (a worker's copy). */
        PairsOver pairsOver(const scene::Scene &scene, const std::vector<scene::DistanceResult> &pairs,
                            const std::vector<double> &motion, int self) const;
        /** The step of trajectoryValid()'s hold check: the validator's grid, else half the
            planner's time resolution. */
        double holdTimeStep() const;
        /** Appends the hold check's grid times from \a tFrom to just past committedHorizon()
            (trajectoryValid() and holdClearFrom() add the committed knots themselves). */
        void addHoldTimes(double tFrom, std::vector<double> &times) const;
        /** The times trajectoryValid() checks, sorted and unique: every piece sampled at half the
            search's resolutions, the validator's grid, the hold times (\a checkHold) and the
            committed knots. */
        std::vector<double> checkedTimes(std::size_t r, const scene::Trajectory &trajectory, bool checkHold) const;
        /** "'link' touches 'body'": the first pair of a collision query, for messages. */
        std::string describeContact(const scene::CollisionPair &pair) const;
        SearchSpace makeSearchSpace(std::size_t r, const Eigen::VectorXd &q_start, double t_start,
                                    const SegmentGoal &goal);
        /** Post-processing (Sec. IV-C) of a found path into result (ok, trajectory, failure). */
        void postProcess(std::size_t r, const ompl::base::SpaceInformationPtr &si,
                         const ompl::geometric::PathGeometric &found, const Eigen::VectorXd &q_start, double t_start,
                         const SegmentGoal &goal, const std::function<bool(const ompl::base::State *)> &inWindow,
                         std::uint32_t seed, SegmentResult &result);
        /** Why no search can start: the start state is invalid (then it is not added to \a pdef),
            or an exact arrival's goal configuration is; empty (and the start added) otherwise. */
        std::string endpointFailure(std::size_t r, const ompl::base::SpaceInformationPtr &si,
                                    const Eigen::VectorXd &q_start, double t_start, const SegmentGoal &goal,
                                    ompl::base::ProblemDefinition &pdef);
        /** The goal of the search: \a goal's time window, its fixed configuration and sampler. */
        std::shared_ptr<ompl_st::TimedGoal> makeTimedGoal(const ompl::base::SpaceInformationPtr &si,
                                                          const SegmentGoal &goal, double tMax, int dof) const;
        /** The STRRT's settings (seed, batches, certification, range from search.rangeScale),
            set up on \a pdef. */
        void configureSearch(ompl_st::STRRT &planner, const ompl::base::SpaceInformationPtr &si,
                             const ompl::base::ProblemDefinitionPtr &pdef, std::uint32_t seed) const;
        /** One space-time search from (q_start, t_start) and its post-processing. */
        SegmentResult planFrom(std::size_t r, const Eigen::VectorXd &q_start, double t_start, const SegmentGoal &goal,
                               std::uint32_t seed, const double &keyframeSeconds, const std::function<bool()> &stop);
        /** Appends the committed knots in [from, to]: other robots' waypoint times (all but
            robot \a except) and parts' phase starts, where the validator samples too. */
        void addCommittedKnots(double from, double to, std::size_t except, std::vector<double> &times) const;

        /** Whether checks are shared out among the pool's workers. */
        bool parallel() const { return pool_ != nullptr && pool_->size() > 1; }
        /** The scene worker w queries: the planner's for 0, a copy for the others. */
        scene::Scene &workerScene(unsigned int w) { return w == 0 ? scene_ : *copies_[w - 1]; }
        /** Brings the copies up to date with the scene (cheap when nothing changed). */
        void syncCopies();
        /** The smallest i < n with fails(i) for the check makeCheck(scene) gives (n when none):
            on the pool, each worker with its own check in its scene copy, takes the next index
            and stops past the smallest failure found so far, so every index before the one
            returned is checked, as by a pass in order (which runs instead without the pool or
            below kMinParallelIntervals indices). */
        template <typename MakeCheck>
        std::size_t firstFailingInterval(std::size_t n, const MakeCheck &makeCheck);

        scene::Scene &scene_;
        const PlannerOptions &options_;
        std::vector<scene::Scene *> copies_;
        WorkerPool *pool_{nullptr};
    };

}  // namespace stamp::tamp::detail
