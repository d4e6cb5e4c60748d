// SPDX-License-Identifier: BSD-3-Clause
// The planner flags shared by `stamp plan` and assembly_benchmark (stamp::tools::PlannerFlags) and
// `stamp plan`'s own flags (PlanCommand): each flag sets its field, keeps the default when not
// given, and a value outside the option's range (checkOptions' table) is rejected naming the flag.
#include <stamp/tools/PlanCommand.h>
#include <stamp/tools/PlannerFlags.h>

#include <stamp/tamp/PlanResultIO.h>

#include "parse_stamp_plan.h"
#include <CLI/CLI.hpp>

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

using namespace stamp;
using tools::CommandLineError;
using tools::PlannerFlags;

namespace
{
    /** Parses \a args (without the program name) with the planner flags on a bare command. */
    tamp::PlannerOptions parseFlags(const std::vector<std::string> &args, const tamp::PlannerOptions &defaults = {})
    {
        CLI::App app{"test"};
        const PlannerFlags flags(app, defaults);
        std::vector<const char *> argv{"test"};
        for (const std::string &arg : args)
            argv.push_back(arg.c_str());
        app.parse(static_cast<int>(argv.size()), argv.data());
        return flags.options();
    }

    /** The CommandLineError message of parsing \a args; "" when they are accepted. */
    std::string rejection(const std::vector<std::string> &args)
    {
        try
        {
            parseFlags(args);
        }
        catch (const CommandLineError &e)
        {
            return e.what();
        }
        return "";
    }

    /** `stamp plan tower ARGS...` as the stamp command parses it. */
    tamp::PlannerOptions parsePlan(const std::vector<std::string> &args)
    {
        return test::parseStampPlan(args);
    }
}  // namespace

TEST(PlannerFlags, EachFlagSetsItsField)
{
    const tamp::PlannerOptions options =
        parseFlags({"--time-limit", "30", "--period", "3.5", "--range-scale", "0.25", "--collision-resolution", "0.01",
                    "--arrival-improvement", "1.5", "--threads", "3", "--robot-order", "availability",
                    "--place-from-above", "--early-goal-times", "--use-standby"});
    EXPECT_EQ(options.budgets.timeLimit, 30.0);
    EXPECT_EQ(options.fixedPeriod, 3.5);
    EXPECT_EQ(options.search.rangeScale, 0.25);
    EXPECT_EQ(options.search.collisionResolution, 0.01);
    EXPECT_EQ(options.search.arrivalImprovement, 1.5);
    EXPECT_EQ(options.threads, 3u);
    EXPECT_EQ(options.robotOrder, tamp::RobotOrder::Availability);
    EXPECT_TRUE(options.search.placeFromAbove);
    EXPECT_TRUE(options.search.earlyGoalTimes);
    EXPECT_FALSE(parseFlags({}).search.earlyGoalTimes);
    EXPECT_FALSE(options.standbyInReserve);
    EXPECT_TRUE(parseFlags({}).standbyInReserve);
    EXPECT_EQ(PlannerFlags::names().size(), 10u);
}

TEST(PlannerFlags, FlagsNotGivenKeepTheDefaults)
{
    // The defaults of the caller, not PlannerOptions{}'s: the benchmark's --quick lowers the time
    // limit only when --time-limit is not given.
    tamp::PlannerOptions defaults;
    defaults.budgets.timeLimit = 120.0;
    defaults.search.rangeScale = 0.75;
    defaults.robotOrder = tamp::RobotOrder::Availability;
    const tamp::PlannerOptions options = parseFlags({"--period", "4"}, defaults);
    EXPECT_EQ(options.budgets.timeLimit, 120.0);
    EXPECT_EQ(options.search.rangeScale, 0.75);
    EXPECT_EQ(options.robotOrder, tamp::RobotOrder::Availability);
    EXPECT_EQ(options.fixedPeriod, 4.0);
    // Nothing given: every option as it was (plan.json's summary of the options is identical).
    EXPECT_EQ(tamp::makeRunInfo("s", parseFlags({})).options, tamp::makeRunInfo("s", tamp::PlannerOptions{}).options);

    CLI::App app{"test"};
    const PlannerFlags flags(app);
    const char *argv[] = {"test", "--range-scale", "1"};
    app.parse(3, argv);
    EXPECT_TRUE(flags.given("--range-scale"));
    EXPECT_FALSE(flags.given("--time-limit"));
}

TEST(PlannerFlags, OutOfRangeValuesNameTheFlagTheRangeAndTheValue)
{
    EXPECT_EQ(rejection({"--range-scale", "1.5"}), "--range-scale: must be in (0, 1], got 1.5");
    EXPECT_EQ(rejection({"--range-scale", "0"}), "--range-scale: must be in (0, 1], got 0");
    EXPECT_EQ(rejection({"--collision-resolution", "0.5"}), "--collision-resolution: must be in [0.001, 0.1], got 0.5");
    EXPECT_EQ(rejection({"--arrival-improvement", "-1"}), "--arrival-improvement: must be in [0, 10], got -1");
    EXPECT_EQ(rejection({"--threads", "2.5"}), "--threads: must be a whole number in [0, 64], got 2.5");
    EXPECT_EQ(rejection({"--threads", "65"}), "--threads: must be a whole number in [0, 64], got 65");
    EXPECT_EQ(rejection({"--period", "0.05"}), "--period: must be in [0.1, 60] s, got 0.05");
    EXPECT_EQ(rejection({"--time-limit", "nan"}), "--time-limit: must be > 0 s (and at most 1e+07 s), got nan");
    EXPECT_EQ(rejection({"--time-limit", "2e7"}), "--time-limit: must be > 0 s (and at most 1e+07 s), got 2e+07");
    EXPECT_EQ(rejection({"--robot-order", "nearest"}),
              "--robot-order: unknown robot order 'nearest' (known: availability, arrival, readiness)");
    // The bounds are checkOptions' own: the ends of a closed range are accepted.
    EXPECT_EQ(rejection({"--range-scale", "1", "--collision-resolution", "0.001", "--arrival-improvement", "10",
                         "--period", "60", "--time-limit", "1e7"}),
              "");
    // Every flag's range is the field's row of the table checkOptions applies.
    for (const double value : {0.0, 0.5, 1.0, 1.5})
    {
        tamp::PlannerOptions options;
        options.search.rangeScale = value;
        const bool accepted = rejection({"--range-scale", std::to_string(value)}).empty();
        bool checked = true;
        try
        {
            tamp::checkOptions(options);
        }
        catch (const tamp::OptionError &)
        {
            checked = false;
        }
        EXPECT_EQ(accepted, checked) << value;
    }
}

TEST(PlanCommand, MethodAndSeedAndThePlannerFlags)
{
    const tamp::PlannerOptions options =
        parsePlan({"--method", "fixed-time", "--seed", "18446744073709551615", "--range-scale", "0.3"});
    EXPECT_EQ(options.timing, tamp::SwitchTiming::FixedPeriod);
    EXPECT_EQ(options.seed, std::numeric_limits<std::uint64_t>::max());
    EXPECT_EQ(options.search.rangeScale, 0.3);
    EXPECT_EQ(parsePlan({}).timing, tamp::SwitchTiming::Free);
    EXPECT_EQ(parsePlan({}).seed, 1u);
    EXPECT_THROW(parsePlan({"--method", "fast"}), CommandLineError);
    EXPECT_THROW(parsePlan({"--seed", "-1"}), CommandLineError);
    EXPECT_THROW(parsePlan({"--seed", "18446744073709551616"}), CommandLineError);
    EXPECT_THROW(parsePlan({"--arrival-improvement", "11"}), CommandLineError);
}
