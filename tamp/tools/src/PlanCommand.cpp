// SPDX-License-Identifier: BSD-3-Clause
#include <stamp/tools/PlanCommand.h>

#include <CLI/CLI.hpp>

#include <cerrno>
#include <cstdlib>

namespace stamp::tools
{
    bool PlanArgs::robotsGiven() const
    {
        return command != nullptr && command->count("--robots") > 0;
    }

    bool PlanArgs::partsGiven() const
    {
        return command != nullptr && command->count("--parts") > 0;
    }

    CLI::App *addPlanCommand(CLI::App &app, PlanArgs &args)
    {
        CLI::App *plan = app.add_subcommand(
            "plan", "plan a scene and write plan.json, trajectories.csv, schedule.svg and report.html");
        args.command = plan;
        plan->add_option("scene", args.scene, "a built-in scene name (see `stamp scenes`) or a scene file")->required();
        plan->add_option("--robots", args.robots, "number of robots of the scene's first robot group");
        plan->add_option("--parts", args.parts, "plan only the first N parts of the building");
        plan->add_option("--method", args.method, "stamp (free switch times) or fixed-time (the baseline)")
            ->capture_default_str();
        plan->add_option("--seed", args.seed, "random seed, a whole number >= 0 (same seed, same plan)")
            ->capture_default_str();
        plan->add_option("--robot-path", args.robotPath,
                         "a folder searched for robot types (<DIR>/<type>.urdf and its sidecar) before the "
                         "installed ones; repeatable, searched in the order given")
            ->type_name("DIR")
            ->expected(1)
            ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
        plan->add_option("--out", args.out, "output directory (default stamp_out/<scene>)");
        plan->add_option("--csv-step", args.csvStep, "s, time step of trajectories.csv")->capture_default_str();
        plan->add_flag("--write-failed", args.writeFailed, "write the outputs of an unsolved run too (exit 1)");
        args.planner = std::make_unique<PlannerFlags>(*plan);
        plan->add_flag("-q,--quiet", args.quiet, "no progress on stderr");
        plan->add_flag("-v,--verbose", args.verbose,
                       "list every subproblem that failed on the way (stage and reason), also when solved");
        return plan;
    }

    tamp::PlannerOptions plannerOptionsOf(const PlanArgs &args)
    {
        if (args.method != "stamp" && args.method != "fixed-time")
            throw CommandLineError("--method " + args.method + ": expected stamp or fixed-time");
        tamp::PlannerOptions options = args.planner->options();
        options.seed = parseSeed(args.seed);
        options.timing = args.method == "stamp" ? tamp::SwitchTiming::Free : tamp::SwitchTiming::FixedPeriod;
        return options;
    }

    std::uint64_t parseSeed(const std::string &text)
    {
        const std::string flag = "--seed " + text;
        if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos)
            throw CommandLineError(flag + ": expected a whole number >= 0");
        errno = 0;
        const unsigned long long value = std::strtoull(text.c_str(), nullptr, 10);
        if (errno == ERANGE)
            throw CommandLineError(flag + ": larger than 18446744073709551615");
        return static_cast<std::uint64_t>(value);
    }
}  // namespace stamp::tools
