// SPDX-License-Identifier: BSD-3-Clause
// The planner's command-line flags, defined once for `stamp plan` and assembly_benchmark: each
// flag's name, help text, the PlannerOptions field it sets and its range (the field's row of
// optionRanges(), the table checkOptions() applies).
#pragma once

#include <stamp/tamp/Planner.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace CLI
{
    class App;
}  // namespace CLI

namespace stamp::tools
{
    /** \brief A bad command line: one line naming the flag, the rule and the value given. */
    struct CommandLineError : std::runtime_error
    {
        using std::runtime_error::runtime_error;
    };

    /** \brief The planner flags on a CLI11 command: --time-limit S, --period S, --robot-order O,
        --range-scale F, --collision-resolution F, --arrival-improvement F, --threads N,
        --place-from-above, --early-goal-times, --use-standby.
        CLI11 writes into this object while it parses: keep it alive and in place until
        options() has been called. */
    class PlannerFlags
    {
    public:
        /** Adds the flags to \a command, with the values of \a defaults as their defaults (and
            in --help). */
        explicit PlannerFlags(CLI::App &command, const tamp::PlannerOptions &defaults = {});
        PlannerFlags(const PlannerFlags &) = delete;
        PlannerFlags &operator=(const PlannerFlags &) = delete;

        /** \brief After parsing: the defaults with every flag given applied.
            \throws CommandLineError for a value outside its range, naming the flag, the range
            and the value ("--range-scale: must be in (0, 1], got 1.5"), or an unknown robot
            order. */
        tamp::PlannerOptions options() const;

        /** \brief Whether \a flag (e.g. "--time-limit") was on the command line. */
        bool given(const std::string &flag) const;

        /** \brief The names of the flags, in the order of --help. */
        static std::vector<std::string> names();

    private:
        CLI::App &command_;
        tamp::PlannerOptions defaults_;
        std::vector<double> numbers_;  ///< one per number flag, in the table's order
        std::string robotOrder_;
        bool placeFromAbove_{false};
        bool earlyGoalTimes_{false};
        bool useStandby_{false};
    };
}  // namespace stamp::tools
