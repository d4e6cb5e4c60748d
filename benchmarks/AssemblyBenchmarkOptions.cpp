// SPDX-License-Identifier: BSD-3-Clause
#include "AssemblyBenchmarkOptions.h"

#include <stamp/tools/PlannerFlags.h>

#include <CLI/CLI.hpp>

namespace stamp::benchmarks
{
    namespace
    {
        using tools::CommandLineError;

        constexpr const char *kDescription =
            "assembly_benchmark: the paper's Sec. V sweep, scenario x robots m x method x seed, with OMPL logs, "
            "runs.csv, summary.md and plots in --out (benchmarks/README.md)";

        /** The sweep's own flags (the planner's come from PlannerFlags). */
        void addSweepFlags(CLI::App &app, AssemblyBenchmarkOptions &options)
        {
            app.add_option("--scenarios", options.scenarios, "built-in scenes, comma-separated")
                ->delimiter(',')
                ->capture_default_str();
            app.add_option("--robots", options.robots,
                           "robot counts m, comma-separated (default: tower/wall 1..10, well 1,5,6, pavilion 1,5,8)")
                ->delimiter(',')
                ->check(CLI::Range(1, 100));
            app.add_option("--methods", options.methods, "stamp, fixed-time (comma-separated; default both)")
                ->delimiter(',')
                ->check(CLI::IsMember({"stamp", "fixed-time"}));
            app.add_option("--seeds", options.seeds, "seeds per configuration (default 10 tower/wall, 5 well/pavilion)")
                ->check(CLI::Range(1, 100000));
            app.add_option("--seed-base", options.seedBase, "run k uses seed N + k")
                ->check(CLI::Range(std::uint64_t{0}, std::uint64_t{1} << 40))
                ->capture_default_str();
            app.add_option("--parts", options.parts, "plan only the first N parts of each building")
                ->check(CLI::Range(1, 100000));
            app.add_option("--out", options.out, "output directory")->capture_default_str();
            app.add_flag("--quick", options.quick, "tower and wall, m = 1, 2, 4, one seed, time limit 120 s");
            app.add_flag("--scaling", options.scaling,
                         "many robots: wall m = 1, 5, 10, 15, 20, pavilion 5, 8, 12, 16, tower 5, 10, 15; 5 seeds, "
                         "stamp only (benchmarks/README.md)");
            app.add_option("--shard", "run configurations I, I+N, I+2N, ... (0 <= I < N)")->type_name("I/N");
            app.add_flag_callback(
                "--no-plots", [&options] { options.plots = false; }, "do not run plot_assembly.py");
        }

        /** --shard I/N. */
        void readShard(const std::string &value, AssemblyBenchmarkOptions &options)
        {
            const std::size_t slash = value.find('/');
            const auto whole = [&](const std::string &text, int low) {
                const bool digits =
                    !text.empty() && text.size() <= 6 && text.find_first_not_of("0123456789") == std::string::npos;
                const int number = digits ? std::stoi(text) : -1;
                if (number < low || number > 100000)
                    throw CommandLineError("--shard: expected I/N with 0 <= I < N <= 100000, got '" + value + "'");
                return number;
            };
            if (slash == std::string::npos)
                throw CommandLineError("--shard: expected I/N, got '" + value + "'");
            options.shardIndex = whole(value.substr(0, slash), 0);
            options.shardCount = whole(value.substr(slash + 1), 1);
            if (options.shardIndex >= options.shardCount)
                throw CommandLineError("--shard: I must be smaller than N, got '" + value + "'");
        }

        /** The presets fill in what was not given. */
        void applyPresets(const CLI::App &app, const tools::PlannerFlags &plannerFlags,
                          AssemblyBenchmarkOptions &options)
        {
            const auto given = [&](const char *flag) { return app.count(flag) > 0; };
            if (options.scaling)
            {
                // The robot counts come per scenario from scalingRobots() unless --robots is given.
                if (!given("--scenarios"))
                    options.scenarios = {"wall", "pavilion", "tower"};
                if (!given("--seeds"))
                    options.seeds = 5;
                if (!given("--methods"))
                    options.methods = {"stamp"};
            }
            if (options.quick)
            {
                // Measured to finish in a few minutes on 2 loaded cores (benchmarks/README.md).
                if (!given("--scenarios"))
                    options.scenarios = {"tower", "wall"};
                if (!given("--robots"))
                    options.robots = {1, 2, 4};
                if (!given("--seeds"))
                    options.seeds = 1;
                if (!plannerFlags.given("--time-limit"))
                    options.planner.budgets.timeLimit = 120.0;
            }
        }

        /** CLI11's parse, its errors as CommandLineError and its help as HelpRequested. */
        void parseWith(CLI::App &app, int argc, const char *const *argv)
        {
            try
            {
                app.parse(argc, argv);
            }
            catch (const CLI::CallForHelp &)
            {
                throw HelpRequested{app.help()};
            }
            catch (const CLI::CallForAllHelp &)
            {
                throw HelpRequested{app.help("", CLI::AppFormatMode::All)};
            }
            catch (const CLI::ParseError &e)
            {
                throw CommandLineError(e.what());
            }
        }
    }  // namespace

    AssemblyBenchmarkOptions parseAssemblyBenchmarkArguments(int argc, const char *const *argv)
    {
        AssemblyBenchmarkOptions options;
        CLI::App app{kDescription, "assembly_benchmark"};
        addSweepFlags(app, options);
        const tools::PlannerFlags plannerFlags(app, options.planner);

        CLI::App *merge = app.add_subcommand("merge", "combine the runs*.csv of the given directories into --out");
        std::string mergeOut;
        merge->add_option("--out", mergeOut, "output directory (default the first directory)");
        merge->add_flag_callback(
            "--no-plots", [&options] { options.plots = false; }, "do not run plot_assembly.py");
        merge->add_flag("--recompute-bound", options.recomputeBound,
                        "recompute each run's lower bound and ratio from its scene");
        merge->add_option("dirs", options.mergeDirs, "directories with runs*.csv")->required();

        parseWith(app, argc, argv);
        options.planner = plannerFlags.options();
        if (app.count("--shard") > 0)
            readShard(app["--shard"]->as<std::string>(), options);
        options.merge = merge->parsed();
        if (options.merge)
        {
            for (const CLI::Option *flag : app.get_options())
                if (flag->count() > 0)  // a sweep flag before `merge`
                    throw CommandLineError(flag->get_name() +
                                           ": not an option of merge (it takes only --out, "
                                           "--no-plots, --recompute-bound and directories)");
            options.out = mergeOut.empty() ? options.mergeDirs.front() : mergeOut;
            return options;
        }
        if (options.quick && options.scaling)
            throw CommandLineError("--quick and --scaling are two different sweeps; give one");
        applyPresets(app, plannerFlags, options);
        if (options.scenarios.empty() || options.methods.empty())
            throw CommandLineError("nothing to run");
        return options;
    }
}  // namespace stamp::benchmarks
