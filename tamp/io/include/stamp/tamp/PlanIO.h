// SPDX-License-Identifier: BSD-3-Clause
// Plans on disk: plan.json (versioned schema, docs/plan_format.md) holding the problem and the plan
// so that `stamp validate` re-checks it with the independent validator, and trajectories.csv (joint
// positions at a fixed time step, one column per qualified joint).
#pragma once

#include <stamp/tamp/Plan.h>
#include <stamp/tamp/PlanValidator.h>
#include <stamp/tamp/Problem.h>

#include <cstdint>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace stamp::tamp
{
    /** \brief The version of plan.json this build writes (and the only one it reads). */
    constexpr int kPlanFormatVersion = 1;

    /** \brief stamp's version (the CMake project version), written into plan.json. */
    const char *stampVersion();

    /** \brief How a plan was made: stored in plan.json's "run" object. */
    struct RunInfo
    {
        std::string scene;   ///< scene name or file
        std::string method;  ///< "stamp" or "fixed-time"
        std::uint64_t seed{0};
        /** Options that shaped the plan (name, value), in this order. */
        std::vector<std::pair<std::string, std::variant<bool, std::int64_t, double, std::string>>> options;
        std::string version{stampVersion()};
    };

    /** \brief A planner run's verdict as plan.json records it: "run.status", "run.message" and
        the "validation" object. (PlanResultIO.h makes one from a PlanResult.) */
    struct PlanVerdict
    {
        std::string status;  ///< "solved", "infeasible", ...
        std::string message;
        ValidationReport validation;
    };

    /** \brief A plan file read back. */
    struct PlanFile
    {
        Problem problem;
        Plan plan;
        RunInfo run;
        /** The planner's status ("solved", "infeasible", ...) and message when the file was
            written from a PlanResult; empty otherwise. */
        std::string status;
        std::string message;
        /** The validation verdict recorded in the file, if any (informational: re-validate). */
        std::string validationSummary;
    };

    /** \brief plan.json that cannot be read. what() is "file[:line]: /json/pointer: reason". */
    class PlanFileError : public std::runtime_error
    {
    public:
        PlanFileError(std::string file, std::string pointer, std::string reason, int line = 0);
        const std::string &file() const { return file_; }
        const std::string &pointer() const { return pointer_; }  ///< JSON pointer, e.g. "/robots/0/points/3"
        const std::string &reason() const { return reason_; }

    private:
        std::string file_;
        std::string pointer_;
        std::string reason_;
    };

    /** \brief Writes plan.json. Doubles are written in their shortest exact form, so reading
        the file back gives bit-identical numbers (and writing that again identical text).
        Non-finite numbers (a phase starting at -inf) are written as 0 where the schema allows it.
        \throws std::runtime_error when the stream fails. */
    void writePlanJson(std::ostream &out, const Problem &problem, const Plan &plan, const RunInfo &run);
    /** \brief The same with a planner run's status, message and validation verdict.
        \throws std::runtime_error when the stream fails. */
    void writePlanJson(std::ostream &out, const Problem &problem, const Plan &plan, const RunInfo &run,
                       const PlanVerdict &verdict);
    /** \brief To a file (created or replaced). \throws std::runtime_error on I/O errors. */
    void writePlanJson(const std::string &path, const Problem &problem, const Plan &plan, const RunInfo &run,
                       const PlanVerdict &verdict);

    /** \brief Reads plan.json: the problem (robot models from resources/robots by model name, or
        from the recorded URDF path), the plan and the run information.
        \throws PlanFileError naming the file and the JSON path. */
    PlanFile readPlanJson(const std::string &path);
    /** \brief The same from text; \a sourceName stands for the file in messages.
        \throws PlanFileError naming \a sourceName and the JSON path. */
    PlanFile readPlanJsonString(const std::string &text, const std::string &sourceName);

    /** \brief Qualified joint names of every robot ("mm1/base_x", ...), in the problem's robot
        order and each robot's q order: the columns of trajectories.csv. */
    std::vector<std::string> qualifiedJointNames(const Problem &problem);

    /** \brief The most rows writeTrajectoriesCsv() writes (a step far below the plan's length
        would otherwise fill the disk). */
    constexpr long kMaxCsvRows = 10000000;

    /** \brief trajectories.csv: a header "t,<robot>/<joint>,..." and one row per multiple of
        \a step (s, > 0) from 0 to the plan's end time (plus a last row at the end time), every
        joint linearly interpolated between trajectory points and held after the last one.
        \throws std::invalid_argument for a step that is not > 0 and finite, or that would give
        more than kMaxCsvRows rows; std::runtime_error when the stream fails. */
    void writeTrajectoriesCsv(std::ostream &out, const Problem &problem, const Plan &plan, double step = 0.1);
}  // namespace stamp::tamp
