// SPDX-License-Identifier: BSD-3-Clause
// assembly_benchmark's command line (benchmarks/AssemblyBenchmarkOptions.cpp): the planner flags
// give the same PlannerOptions as `stamp plan` with the same flags (both use PlannerFlags), a bad
// value is the same one-line error naming the flag, and the sweep's own flags and presets.
#include "AssemblyBenchmarkOptions.h"

#include <stamp/tamp/PlanResultIO.h>
#include <stamp/tools/PlanCommand.h>

#include "../tools/parse_stamp_plan.h"
#include <CLI/CLI.hpp>

#include <gtest/gtest.h>

#include <string>
#include <vector>

using namespace stamp;
using benchmarks::AssemblyBenchmarkOptions;
using tools::CommandLineError;

namespace
{
    AssemblyBenchmarkOptions parseBenchmark(const std::vector<std::string> &args)
    {
        std::vector<const char *> argv{"assembly_benchmark"};
        for (const std::string &arg : args)
            argv.push_back(arg.c_str());
        return benchmarks::parseAssemblyBenchmarkArguments(static_cast<int>(argv.size()), argv.data());
    }

    /** `stamp plan tower ARGS...` as the stamp command parses it. */
    tamp::PlannerOptions parseStampPlan(const std::vector<std::string> &args)
    {
        return test::parseStampPlan(args);
    }

    template <typename Parse>
    std::string errorOf(Parse parse)
    {
        try
        {
            parse();
        }
        catch (const CommandLineError &e)
        {
            return e.what();
        }
        return "";
    }
}  // namespace

TEST(AssemblyBenchmarkOptions, PlannerFlagsGiveTheSameOptionsAsStampPlan)
{
    const std::vector<std::vector<std::string>> commandLines = {
        {},
        {"--time-limit", "45", "--period", "1.5"},
        {"--range-scale", "1", "--collision-resolution", "0.01", "--arrival-improvement", "0"},
        {"--robot-order", "availability", "--place-from-above"},
    };
    for (const std::vector<std::string> &flags : commandLines)
    {
        tamp::PlannerOptions benchmark = parseBenchmark(flags).planner;
        const tamp::PlannerOptions stamp = parseStampPlan(flags);
        // Seed and switch timing are per run in the benchmark.
        benchmark.seed = stamp.seed;
        benchmark.timing = stamp.timing;
        EXPECT_EQ(tamp::makeRunInfo("s", benchmark).options, tamp::makeRunInfo("s", stamp).options)
            << ::testing::PrintToString(flags);
        EXPECT_EQ(benchmark.search.collisionResolution, stamp.search.collisionResolution);
        EXPECT_EQ(benchmark.robotOrder, stamp.robotOrder);
    }
    const tamp::PlannerOptions set = parseBenchmark({"--range-scale", "0.25", "--place-from-above"}).planner;
    EXPECT_EQ(set.search.rangeScale, 0.25);
    EXPECT_TRUE(set.search.placeFromAbove);
}

TEST(AssemblyBenchmarkOptions, ABadPlannerValueIsTheSameErrorAsInStamp)
{
    for (const std::vector<std::string> &flags :
         std::vector<std::vector<std::string>>{{"--range-scale", "1.5"},
                                               {"--collision-resolution", "0.5"},
                                               {"--arrival-improvement", "-1"},
                                               {"--period", "100"},
                                               {"--time-limit", "0"},
                                               {"--robot-order", "nearest"}})
    {
        const std::string benchmark = errorOf([&] { parseBenchmark(flags); });
        EXPECT_EQ(benchmark.rfind(flags[0] + ": ", 0), 0u) << benchmark;
        EXPECT_EQ(benchmark, errorOf([&] { parseStampPlan(flags); }));
    }
}

TEST(AssemblyBenchmarkOptions, SweepFlagsAndPresets)
{
    const AssemblyBenchmarkOptions quick = parseBenchmark({"--quick"});
    EXPECT_EQ(quick.scenarios, (std::vector<std::string>{"tower", "wall"}));
    EXPECT_EQ(quick.robots, (std::vector<int>{1, 2, 4}));
    EXPECT_EQ(quick.seeds, 1);
    EXPECT_EQ(quick.planner.budgets.timeLimit, 120.0);
    EXPECT_EQ(parseBenchmark({"--quick", "--time-limit", "30"}).planner.budgets.timeLimit, 30.0);
    const AssemblyBenchmarkOptions scaling = parseBenchmark({"--scaling", "--seeds", "2"});
    EXPECT_EQ(scaling.methods, (std::vector<std::string>{"stamp"}));
    EXPECT_EQ(scaling.seeds, 2);

    const AssemblyBenchmarkOptions sweep =
        parseBenchmark({"--scenarios", "tower,well", "--robots", "1,3", "--methods", "fixed-time", "--seed-base", "7",
                        "--parts", "2", "--shard", "1/3", "--no-plots", "--out", "dir"});
    EXPECT_EQ(sweep.scenarios, (std::vector<std::string>{"tower", "well"}));
    EXPECT_EQ(sweep.robots, (std::vector<int>{1, 3}));
    EXPECT_EQ(sweep.methods, (std::vector<std::string>{"fixed-time"}));
    EXPECT_EQ(sweep.seedBase, 7u);
    EXPECT_EQ(sweep.parts, 2);
    EXPECT_EQ(sweep.shardIndex, 1);
    EXPECT_EQ(sweep.shardCount, 3);
    EXPECT_FALSE(sweep.plots);
    EXPECT_EQ(sweep.out, "dir");
    EXPECT_FALSE(sweep.merge);

    const AssemblyBenchmarkOptions merge = parseBenchmark({"merge", "--recompute-bound", "a", "b"});
    EXPECT_TRUE(merge.merge);
    EXPECT_TRUE(merge.recomputeBound);
    EXPECT_EQ(merge.mergeDirs, (std::vector<std::string>{"a", "b"}));
    EXPECT_EQ(merge.out, "a");

    for (const std::vector<std::string> &bad : std::vector<std::vector<std::string>>{{"--robots", "0"},
                                                                                     {"--methods", "fast"},
                                                                                     {"--shard", "3/2"},
                                                                                     {"--shard", "x"},
                                                                                     {"--quick", "--scaling"},
                                                                                     {"--seeds", "two"},
                                                                                     {"--frob"},
                                                                                     {"merge"},
                                                                                     {"--robots", "2", "merge", "a"},
                                                                                     {"--recompute-bound"}})
        EXPECT_NE(errorOf([&] { parseBenchmark(bad); }), "") << ::testing::PrintToString(bad);
    EXPECT_THROW(parseBenchmark({"--help"}), benchmarks::HelpRequested);
}
