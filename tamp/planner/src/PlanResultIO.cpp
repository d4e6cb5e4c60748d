// SPDX-License-Identifier: BSD-3-Clause
#include <stamp/tamp/PlanResultIO.h>

#include <cstdint>

namespace stamp::tamp
{
    RunInfo makeRunInfo(const std::string &scene, const PlannerOptions &options)
    {
        RunInfo run;
        run.scene = scene;
        run.method = options.timing == SwitchTiming::Free ? "stamp" : "fixed-time";
        run.seed = options.seed;
        run.options = {{"time_limit", options.budgets.timeLimit},
                       {"switch_timing", std::string(toString(options.timing))},
                       {"fixed_period", options.fixedPeriod},
                       {"robot_order", std::string(toString(options.robotOrder))},
                       {"standby_in_reserve", options.standbyInReserve},
                       {"segment_iterations", static_cast<std::int64_t>(options.budgets.segmentIterations)},
                       {"move_iterations", static_cast<std::int64_t>(options.budgets.moveIterations)},
                       {"range_scale", options.search.rangeScale},
                       {"collision_resolution", options.search.collisionResolution},
                       {"yaw_sample_margin", options.search.yawSampleMargin},
                       {"goal_solves_per_segment", static_cast<std::int64_t>(options.budgets.goalSolvesPerSegment)},
                       {"segment_horizon", options.search.segmentHorizon},
                       {"wait_lead", options.search.waitLead},
                       {"arrival_improvement", options.search.arrivalImprovement},
                       {"move_arrival_improvement", options.search.moveArrivalImprovement},
                       {"place_from_above", options.search.placeFromAbove},
                       {"early_goal_times", options.search.earlyGoalTimes},
                       {"attempts_per_choice", static_cast<std::int64_t>(options.budgets.attemptsPerChoice)},
                       {"max_backtracks", static_cast<std::int64_t>(options.budgets.maxBacktracks)},
                       {"allow_handovers", options.allowHandovers},
                       {"shortcut", options.postProcessing.shortcut},
                       {"retime", options.postProcessing.retime},
                       {"smooth", options.postProcessing.smooth},
                       {"leave_distance", options.parking.leaveDistance},
                       {"keyframe_max_restarts", static_cast<std::int64_t>(options.keyframes.maxRestarts)},
                       {"validation_time_step", options.validation.timeStep}};
        return run;
    }

    PlanVerdict verdictOf(const PlanResult &result)
    {
        PlanVerdict verdict;
        verdict.status = toString(result.status);
        verdict.message = result.message;
        verdict.validation = result.validation;
        return verdict;
    }

    void writePlanJson(std::ostream &out, const Problem &problem, const PlanResult &result, const RunInfo &run)
    {
        writePlanJson(out, problem, result.plan, run, verdictOf(result));
    }

    void writePlanJson(const std::string &path, const Problem &problem, const PlanResult &result, const RunInfo &run)
    {
        writePlanJson(path, problem, result.plan, run, verdictOf(result));
    }
}  // namespace stamp::tamp
