// SPDX-License-Identifier: BSD-3-Clause
// Test helper: the PlannerOptions `stamp plan tower ARGS...` gives, parsed as the stamp command
// parses it (shared by the flag tests of stamp and of assembly_benchmark).
#pragma once
#include <stamp/tools/PlanCommand.h>
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace stamp::test
{
    /** \throws CLI::ParseError when CLI11 rejects the arguments. */
    inline tamp::PlannerOptions parseStampPlan(const std::vector<std::string> &args)
    {
        CLI::App app{"stamp"};
        tools::PlanArgs planArgs;
        tools::addPlanCommand(app, planArgs);
        std::vector<const char *> argv{"stamp", "plan", "tower"};
        for (const std::string &arg : args)
            argv.push_back(arg.c_str());
        app.parse(static_cast<int>(argv.size()), argv.data());
        return tools::plannerOptionsOf(planArgs);
    }
}  // namespace stamp::test
