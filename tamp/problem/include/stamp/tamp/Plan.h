// SPDX-License-Identifier: BSD-3-Clause
// A finished assembly plan: per robot a timed joint trajectory from t = 0, per part its pose
// timeline (resting / carried phases, as in the scene timeline of Eq. 2), the schedule of tasks,
// and the planner's metrics (Table I of the paper).
#pragma once

#include <stamp/scene/TaskKind.h>
#include <stamp/scene/Timeline.h>

#include <cstddef>
#include <string>
#include <vector>

namespace stamp::tamp
{
    /** \brief One task of the schedule: robot `robot` moves from `start` and reaches the mode
        switch of `kind` for part `part` at `end` (a pick attaches the part at `end`, a place
        releases it at `end`, a handover take moves it from the giver to the taker at `end`). */
    struct TaskRecord
    {
        std::size_t part{0};
        std::size_t robot{0};
        scene::TaskKind kind{scene::TaskKind::Pick};
        double start{0.0};
        double end{0.0};
    };

    /** \brief Computation time split as in the paper's Table I, and the search's counts. */
    struct PlanMetrics
    {
        double keyframeSeconds{0.0};       ///< keyframe optimization (Eq. 4), incl. lower bounds
        double pathPlanningSeconds{0.0};   ///< space-time RRT (Alg. 3)
        double postprocessSeconds{0.0};    ///< shortcutting, retiming, smoothing
        double validationSeconds{0.0};     ///< the independent plan validator
        double totalSeconds{0.0};          ///< wall clock of the whole solve
        double cpuSeconds{0.0};            ///< CPU time of the whole solve, all its threads
        unsigned int threads{1};           ///< threads that shared the collision checks
        double makespan{0.0};              ///< s, the paper's "execution time": last switch of any robot
        std::vector<double> busyFraction;  ///< per robot: time spent on tasks / makespan
        int subproblemsTried{0};
        int subproblemsInfeasible{0};
        int subproblemsRevisited{0};  ///< choices marked infeasible and tried again later
        int backtracks{0};            ///< placements rewound
        long keyframeSolves{0};
        long plannerIterations{0};
    };

    /** \brief The plan: robots and parts indexed as in the Problem. */
    struct Plan
    {
        /** Per robot, its whole motion: first point at t = 0 (the initial configuration), times
            strictly increasing, linear interpolation between points; it holds its last point
            afterwards. */
        std::vector<scene::Trajectory> robotTrajectories;
        /** Per part, its phases (scene::PartPhase): phases[0] rests at the start pose from t = 0;
            a Carried phase is held by `robot` at X_ee_part relative to that robot's tool frame. */
        std::vector<std::vector<scene::PartPhase>> partPhases;
        /** Tasks in order of their end time (ties: robot index). */
        std::vector<TaskRecord> tasks;
        /** Parts in the order they were placed. */
        std::vector<std::size_t> placementOrder;
        PlanMetrics metrics;

        /** Time of the last trajectory point or phase start of anything. */
        double endTime() const;
    };
}  // namespace stamp::tamp
