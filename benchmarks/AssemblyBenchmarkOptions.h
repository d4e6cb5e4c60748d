// SPDX-License-Identifier: BSD-3-Clause
// assembly_benchmark's command line (CLI11): the sweep's flags, `merge`, and the planner flags
// shared with `stamp plan` (stamp::tools::PlannerFlags).
#pragma once

#include <stamp/tamp/Planner.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace stamp::benchmarks
{
    /** \brief What to run: the sweep (or a merge of earlier sweeps) and the planner options of
        every run (each run sets its own seed and switch timing). */
    struct AssemblyBenchmarkOptions
    {
        std::vector<std::string> scenarios{"tower", "wall", "well", "pavilion"};
        std::vector<int> robots;  ///< empty: the paper's set per scenario
        std::vector<std::string> methods{"stamp", "fixed-time"};
        int seeds{0};  ///< 0: the paper's count per scenario
        std::uint64_t seedBase{1};
        int parts{0};  ///< 0: the whole building
        std::string out{"assembly_out"};
        bool quick{false};
        bool scaling{false};  ///< the robot-count sweep (scalingRobots), stamp only
        int shardIndex{0};
        int shardCount{1};
        bool plots{true};
        /** The planner flags (--time-limit, --period, --robot-order, --range-scale, ...) for every run. */
        tamp::PlannerOptions planner;
        // merge mode
        bool merge{false};
        bool recomputeBound{false};
        std::vector<std::string> mergeDirs;
    };

    /** \brief --help or --help-all: the text to print (exit 0). */
    struct HelpRequested
    {
        std::string text;
    };

    /** \brief The options of `assembly_benchmark ARGS...` (argv[0] is the program).
        \throws HelpRequested for --help; stamp::tools::CommandLineError naming the flag and the
        value for bad input (one line; the program exits 2). */
    AssemblyBenchmarkOptions parseAssemblyBenchmarkArguments(int argc, const char *const *argv);
}  // namespace stamp::benchmarks
