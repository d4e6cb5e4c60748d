// SPDX-License-Identifier: BSD-3-Clause
// The flags of `stamp plan` and the planner options they give (the planner's own flags come
// from PlannerFlags, shared with assembly_benchmark).
#pragma once

#include <stamp/tools/PlannerFlags.h>

#include <memory>
#include <string>
#include <vector>

namespace stamp::tools
{
    /** \brief `stamp plan`'s command line, as CLI11 parsed it. */
    struct PlanArgs
    {
        std::string scene;
        int robots{0};
        int parts{0};
        std::string method{"stamp"};
        std::string seed{"1"};
        std::vector<std::string> robotPath;
        std::string out;
        double csvStep{0.1};
        bool writeFailed{false};
        bool quiet{false};
        bool verbose{false};
        std::unique_ptr<PlannerFlags> planner;  ///< --time-limit, --period, --range-scale, ...
        CLI::App *command{nullptr};             ///< the `plan` subcommand

        bool robotsGiven() const;  ///< --robots was on the command line
        bool partsGiven() const;   ///< --parts was on the command line
    };

    /** \brief Adds the `plan` subcommand with its flags to \a app; parsing fills \a args. */
    CLI::App *addPlanCommand(CLI::App &app, PlanArgs &args);

    /** \brief The planner options of a parsed `stamp plan`: --method, --seed and the planner
        flags (progress and cancel left unset).
        \throws CommandLineError naming the flag and the value. */
    tamp::PlannerOptions plannerOptionsOf(const PlanArgs &args);

    /** \brief --seed: a whole number in [0, 2^64 - 1].
        \throws CommandLineError for anything else (strtoull alone would take "-1"). */
    std::uint64_t parseSeed(const std::string &text);
}  // namespace stamp::tools
