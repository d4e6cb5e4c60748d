// SPDX-License-Identifier: BSD-3-Clause
#include <stamp/tools/PlannerFlags.h>

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <limits>

namespace stamp::tools
{
    namespace
    {
        using tamp::PlannerOptions;

        /** Shortest text that reads back to \a v (messages quote the value given). */
        std::string shortest(double v)
        {
            char text[64];
            const auto end = std::to_chars(text, text + sizeof text, v).ptr;
            return std::string(text, end);
        }

        /** A flag that sets one numeric option. */
        struct NumberFlag
        {
            const char *name;    ///< "--range-scale"
            const char *option;  ///< the option's path in PlannerOptions: its range (optionRange)
            const char *help;    ///< what it does (the range is appended)
            void (*set)(PlannerOptions &options, double value);
            /** The command line's own upper bound, below the option's (+inf: none). */
            double commandLineMax;
            bool whole;  ///< a count: whole numbers only
        };

        // One row per flag: name, the field it sets, help text, the command line's own bound.
// clang-format off
#define STAMP_NUMBER_FLAG(name, path, help, commandLineMax) \
    NumberFlag{name, #path, help, \
               [](PlannerOptions &options, double value) { options.path = value; }, commandLineMax, false}
#define STAMP_COUNT_FLAG(name, path, help) \
    NumberFlag{name, #path, help, \
               [](PlannerOptions &options, double value) { \
                   options.path = static_cast<decltype(options.path)>(value); }, \
               kNone, true}
        // clang-format on
        constexpr double kNone = std::numeric_limits<double>::infinity();
        const NumberFlag kNumberFlags[] = {
            STAMP_NUMBER_FLAG("--time-limit", budgets.timeLimit, "s, wall-clock limit of the solve", 1e7),
            STAMP_NUMBER_FLAG("--period", fixedPeriod, "s, the switch period of the fixed-time method (the baseline)",
                              kNone),
            STAMP_NUMBER_FLAG("--range-scale", search.rangeScale,
                              "the ST-RRT's range as a multiple of 0.2 x the extent crossed at full speed", kNone),
            STAMP_NUMBER_FLAG("--collision-resolution", search.collisionResolution,
                              "rad or m, the ST-RRT's motion check step in joint space (found paths are re-checked "
                              "at half of it and on the validator's grid)",
                              kNone),
            STAMP_NUMBER_FLAG("--arrival-improvement", search.arrivalImprovement,
                              "after the first solution of a task's search, search on for this share of the "
                              "iterations it took, for an earlier arrival (more: shorter plans, more compute)",
                              kNone),
            STAMP_COUNT_FLAG("--threads", threads,
                             "threads sharing each motion's collision checks, 0: one per core (at most 4); the plan "
                             "is the same for any number"),
        };
#undef STAMP_NUMBER_FLAG
#undef STAMP_COUNT_FLAG

        /** "in (0, 1]", "> 0 s (and at most 1e+07 s)": the option's range and the flag's own bound. */
        std::string ruleOf(const NumberFlag &flag)
        {
            const tamp::OptionRange &range = tamp::optionRange(flag.option);
            std::string rule = (flag.whole ? "a whole number " : "") + range.rule();
            if (std::isfinite(flag.commandLineMax))
                rule += " (and at most " + shortest(flag.commandLineMax) +
                        (*range.unit != '\0' ? std::string(" ") + range.unit : std::string()) + ")";
            return rule;
        }

        bool allowed(const NumberFlag &flag, double value)
        {
            return tamp::optionRange(flag.option).contains(value) && value <= flag.commandLineMax &&
                   (!flag.whole || value == std::floor(value));
        }

        constexpr const char *kRobotOrder = "--robot-order";
        constexpr const char *kPlaceFromAbove = "--place-from-above";
        constexpr const char *kEarlyGoalTimes = "--early-goal-times";
        constexpr const char *kUseStandby = "--use-standby";
    }  // namespace

    PlannerFlags::PlannerFlags(CLI::App &command, const PlannerOptions &defaults)
      : command_(command), defaults_(defaults), robotOrder_(tamp::toString(defaults.robotOrder))
    {
        numbers_.reserve(std::size(kNumberFlags));  // CLI11 keeps pointers to the elements
        for (const NumberFlag &flag : kNumberFlags)
            numbers_.push_back(tamp::optionRange(flag.option).value(defaults));
        for (std::size_t k = 0; k < std::size(kNumberFlags); ++k)
        {
            const NumberFlag &flag = kNumberFlags[k];
            command.add_option(flag.name, numbers_[k], std::string(flag.help) + "; " + ruleOf(flag))
                ->capture_default_str();
        }
        command
            .add_option(kRobotOrder, robotOrder_,
                        "which robots are offered a part first: arrival (free time + straight drive to the part), "
                        "readiness (arrival, but robots there before the part can be picked rank by their drive) "
                        "or availability (free time alone, the paper's Eq. 7)")
            ->capture_default_str();
        placeFromAbove_ = defaults.search.placeFromAbove;
        command.add_flag(kPlaceFromAbove, placeFromAbove_,
                         "approach every place from above: the search ends with the part its height + 2 cm over its "
                         "goal, the tool comes straight down (experimental; not for parts laid against a placed "
                         "neighbour, such as the wall's bricks)");
        earlyGoalTimes_ = defaults.search.earlyGoalTimes;
        command.add_flag(kEarlyGoalTimes, earlyGoalTimes_,
                         "the searches draw arrival times log-uniformly below their bound, early ones keeping their "
                         "weight (shorter plans on the wall and the pavilion, longer on the well; measured in "
                         "benchmarks/HISTORY.md)");
        useStandby_ = !defaults.standbyInReserve;
        command.add_flag(kUseStandby, useStandby_,
                         "offer parts to the robots on standby (a ring's outer circle, `standby: true`) like to the "
                         "others; by default they get one only when no robot of the working team can take it");
    }

    PlannerOptions PlannerFlags::options() const
    {
        PlannerOptions options = defaults_;
        for (std::size_t k = 0; k < std::size(kNumberFlags); ++k)
        {
            const NumberFlag &flag = kNumberFlags[k];
            if (!given(flag.name))
                continue;
            if (!allowed(flag, numbers_[k]))
                throw CommandLineError(std::string(flag.name) + ": must be " + ruleOf(flag) + ", got " +
                                       shortest(numbers_[k]));
            flag.set(options, numbers_[k]);
        }
        if (given(kRobotOrder))
        {
            try
            {
                options.robotOrder = tamp::parseRobotOrder(robotOrder_);
            }
            catch (const std::invalid_argument &e)
            {
                throw CommandLineError(std::string(kRobotOrder) + ": " + e.what());
            }
        }
        if (given(kPlaceFromAbove))
            options.search.placeFromAbove = placeFromAbove_;
        if (given(kEarlyGoalTimes))
            options.search.earlyGoalTimes = earlyGoalTimes_;
        if (given(kUseStandby))
            options.standbyInReserve = !useStandby_;
        return options;
    }

    bool PlannerFlags::given(const std::string &flag) const
    {
        return command_.count(flag) > 0;
    }

    std::vector<std::string> PlannerFlags::names()
    {
        std::vector<std::string> names;
        for (const NumberFlag &flag : kNumberFlags)
            names.push_back(flag.name);
        names.push_back(kRobotOrder);
        names.push_back(kPlaceFromAbove);
        names.push_back(kEarlyGoalTimes);
        names.push_back(kUseStandby);
        return names;
    }
}  // namespace stamp::tools
