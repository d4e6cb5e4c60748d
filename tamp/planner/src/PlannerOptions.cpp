// SPDX-License-Identifier: BSD-3-Clause
// The documented ranges of PlannerOptions (the brackets in Planner.h) as one table, and the check
// that applies it.
#include <stamp/tamp/Planner.h>

#include <charconv>
#include <cmath>

namespace stamp::tamp
{
    namespace
    {
        /** Shortest text that reads back to \a v ("0.001", "1e+07", "nan"). */
        std::string shortest(double v)
        {
            char text[64];
            const auto end = std::to_chars(text, text + sizeof text, v).ptr;
            return std::string(text, end);
        }

        // One row per option: path, low, high, low open, unit, reader.
// clang-format off
#define STAMP_OPTION_RANGE(path, low, high, lowOpen, unit) \
    OptionRange{#path, low, high, lowOpen, unit, \
                [](const PlannerOptions &options) { return static_cast<double>(options.path); }}
        // clang-format on

        const std::vector<OptionRange> kRanges = {
            STAMP_OPTION_RANGE(threads, 0, 64, false, ""),
            STAMP_OPTION_RANGE(fixedPeriod, 0.1, 60.0, false, "s"),
            STAMP_OPTION_RANGE(budgets.timeLimit, 0.0, std::numeric_limits<double>::infinity(), true, "s"),
            STAMP_OPTION_RANGE(budgets.segmentIterations, 100, 1e7, false, ""),
            STAMP_OPTION_RANGE(budgets.moveIterations, 100, 1e7, false, ""),
            STAMP_OPTION_RANGE(budgets.goalSolvesPerSegment, 1, 100, false, ""),
            STAMP_OPTION_RANGE(budgets.goalFailuresPerSegment, 1, 100, false, ""),
            STAMP_OPTION_RANGE(budgets.attemptsPerChoice, 1, 20, false, ""),
            STAMP_OPTION_RANGE(budgets.maxRevisits, 0, 10, false, ""),
            STAMP_OPTION_RANGE(budgets.maxBacktracks, 0, 1000, false, ""),
            STAMP_OPTION_RANGE(search.rangeScale, 0.0, 1.0, true, ""),
            STAMP_OPTION_RANGE(search.yawSampleMargin, 0.0, M_PI, false, "rad"),
            STAMP_OPTION_RANGE(search.segmentHorizon, 1.0, 1e4, false, "s"),
            STAMP_OPTION_RANGE(search.waitLead, 0.0, 60.0, false, "s"),
            STAMP_OPTION_RANGE(search.arrivalImprovement, 0.0, 10.0, false, ""),
            STAMP_OPTION_RANGE(search.moveArrivalImprovement, 0.0, 10.0, false, ""),
            STAMP_OPTION_RANGE(search.collisionResolution, 1e-3, 0.1, false, ""),
            STAMP_OPTION_RANGE(search.timeResolution, 1e-3, 0.5, false, "s"),
            STAMP_OPTION_RANGE(search.baseRegionMargin, 0.5, 20.0, false, "m"),
            STAMP_OPTION_RANGE(parking.leaveDistance, 0.0, 5.0, false, "m"),
            STAMP_OPTION_RANGE(parking.clearRadius, 0.0, 10.0, false, "m"),
        };
#undef STAMP_OPTION_RANGE
    }  // namespace

    bool OptionRange::contains(double v) const
    {
        return (lowOpen ? v > low : v >= low) && v <= high;
    }

    std::string OptionRange::rule() const
    {
        const std::string withUnit = *unit != '\0' ? std::string(" ") + unit : std::string();
        if (std::isinf(high))
            return (lowOpen ? "> " : ">= ") + shortest(low) + withUnit;
        return std::string("in ") + (lowOpen ? "(" : "[") + shortest(low) + ", " + shortest(high) + "]" + withUnit;
    }

    const std::vector<OptionRange> &optionRanges()
    {
        return kRanges;
    }

    const OptionRange &optionRange(const std::string &option)
    {
        for (const OptionRange &range : kRanges)
            if (option == range.option)
                return range;
        throw std::out_of_range("PlannerOptions::" + option + ": no documented range");
    }

    OptionError::OptionError(const OptionRange &range, double value)
      : std::invalid_argument("PlannerOptions::" + std::string(range.option) + " must be " + range.rule() + ", got " +
                              shortest(value))
      , range_(range)
      , value_(value)
    {}

    void checkOptions(const PlannerOptions &options)
    {
        for (const OptionRange &range : kRanges)
        {
            const double value = range.value(options);
            if (!range.contains(value))
                throw OptionError(range, value);
        }
    }
}  // namespace stamp::tamp
