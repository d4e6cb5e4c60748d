// SPDX-License-Identifier: BSD-3-Clause
// Space-time demo problems shared by the ompl_st demo, its tests and its benchmark.
#pragma once

#include <ompl/base/Goal.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/geometric/PathGeometric.h>

#include <functional>
#include <string>
#include <vector>

#include "ompl_st/SpaceTimeStateSpace.h"

namespace ompl_st::demo
{
    /** \brief Ground truth of a problem: is configuration q free at time t. */
    using FreeSpacePredicate = std::function<bool(const std::vector<double> &q, double t)>;

    struct DemoProblem
    {
        std::string name;
        std::string description;
        SpaceTimeStateSpacePtr space;
        ompl::base::SpaceInformationPtr si;     // validity checker + SpaceTimeMotionValidator set up
        ompl::base::ProblemDefinitionPtr pdef;  // start state + goal (GoalState or TimedGoal)
        std::vector<double> start;              // start configuration
        double startTime{0.0};
        std::vector<double> goal;  // goal configuration
        double goalTimeLo{0.0};    // arrival window (goalTimeHi may be +inf)
        double goalTimeHi{0.0};
        double lowerBoundArrival{0.0};  // start time + minimal travel time (or window start)
        double bestKnownArrival{0.0};   // best arrival known (analytic or measured, documented)
        double baselineArrival{0.0};    // the fixed arrival time a fixed-time planner is given
        bool optimumKnown{false};       // bestKnownArrival is the exact optimum (infimum)
        double goalRadius{0.0};         // > 0: the goal is the disc of this radius around goal
        FreeSpacePredicate isFree;
    };

    /** \brief Names accepted by makeProblem(), in benchmark order. */
    std::vector<std::string> problemNames();

    /** \brief Builds a fresh problem (new SpaceInformation and ProblemDefinition each call).
        \throws std::invalid_argument for an unknown name. */
    DemoProblem makeProblem(const std::string &name);

    struct PathCheck
    {
        bool valid{false};
        std::string reason;  // empty when valid
    };

    /** \brief Independent validation of a planner's path, not using the planner's motion validator:
        starts at the start state, time strictly increasing, per-joint velocity limits on every
        segment (relative tolerance 1e-6), ground-truth isFree() on states interpolated every
        \a timeStep seconds and at least every \a spaceStep of spatial distance, ends at the goal
        configuration (1e-6) inside the goal's time window. */
    PathCheck validatePath(const DemoProblem &problem, const ompl::geometric::PathGeometric &path,
                           double timeStep = 1e-3, double spaceStep = 1e-3);

    /** \brief The problem's own validity checker (problem.si->isValid) on every motion of the path,
        interpolated \a factor times finer than its SpaceTimeMotionValidator checks: steps of the
        longest valid segment / factor in space and of the validator's time resolution / factor in
        time (a grid of its own, not the refined grid the planner certifies on). Also checks that
        time increases and the velocity limits (SpaceTimeStateSpace::isReachable). */
    PathCheck checkFiner(const DemoProblem &problem, const ompl::geometric::PathGeometric &path, double factor);

    /** \brief A new goal equal to the one makeProblem() put into problem.pdef (a GoalState at
        (goal, baselineArrival), whose time STRRT overwrites, or for "goal_window" a TimedGoal whose
        lazy sampler starts empty again). Repeated runs on one ProblemDefinition (benchmarks) install
        a fresh goal per run so that no run inherits the previous run's lazy-sampler state. */
    ompl::base::GoalPtr makeGoal(const DemoProblem &problem);

    /** \brief A plain GoalState at (goal, arrival): what a fixed-arrival-time planner is given. */
    ompl::base::GoalPtr makeFixedTimeGoal(const DemoProblem &problem, double arrival);

    /** \brief A hand-constructed path that validatePath() accepts (ground truth witness), arriving
        at bestKnownArrival up to 1e-4 s: analytic optima for "1d", "7d_ball" (wait, then sweep
        behind the ball), "7d_door_window", "goal_window", "door2d", "door7d", "late_goal_region" and "per_joint_limits"; the waypoint search documented in the
        source for "2d_door" and "start_100". Witnesses touch the true obstacles closer than the
        planner's (slightly inflated) validity checker allows, so si->checkMotion may reject them.
        \throws std::invalid_argument for a problem without a witness. */
    ompl::geometric::PathGeometric makeWitnessPath(const DemoProblem &problem);
}  // namespace ompl_st::demo
