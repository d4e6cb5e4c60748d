// SPDX-License-Identifier: BSD-3-Clause
// Plans the first three blocks of the tower with one mobile manipulator (about a second) and
// writes report.html and schedule.svg into the directory given, for the browser test
// (browser_test.sh). Exit 77 when the library was built without three.js, 1 when planning fails.
#include <stamp/tamp/Planner.h>
#include <stamp/tamp/Report.h>

#include <ompl/util/Console.h>

#include <cstdio>
#include <exception>
#include <fstream>
#include <string>

using namespace stamp;
using namespace stamp::tamp;

namespace
{
    bool write(const std::string &path, const std::string &text)
    {
        std::ofstream out(path, std::ios::binary);
        out << text;
        return static_cast<bool>(out);
    }
}  // namespace

int main(int argc, char **argv)
{
    if (argc != 2)
    {
        std::fprintf(stderr, "usage: report_fixture OUT_DIR\n");
        return 2;
    }
    if (!reportAvailable())
    {
        std::printf("report_fixture: built without three.js (%s)\n", reportThreeVersion().c_str());
        return 77;
    }
    try
    {
        ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
        Problem problem;
        problem.name = "tower3";
        problem.building = makeTower();
        problem.building.parts.resize(3);
        problem.building.edges.reset();
        SupplySpiral spiral;
        spiral.baseRadius = 2.0;
        layOutSupplySpiral(problem.building, spiral);
        RobotSetup robot = makeRobot("mm1", "mobile_manipulator");
        robot.q_initial = robot.model->home();
        robot.q_initial[0] = -1.2;
        problem.robots.push_back(robot);

        PlannerOptions options;
        options.seed = 7;
        options.budgets.timeLimit = 120.0;
        const PlanResult result = plan(problem, options);
        if (!result.solved())
        {
            std::fprintf(stderr, "report_fixture: planning failed: %s\n", result.message.c_str());
            return 1;
        }
        const std::string dir = argv[1];
        const std::string html = reportHtml(problem, result.plan);
        if (!write(dir + "/report.html", html) || !write(dir + "/schedule.svg", scheduleSvg(problem, result.plan)))
        {
            std::fprintf(stderr, "report_fixture: cannot write into %s\n", dir.c_str());
            return 1;
        }
        std::printf("report_fixture: tower3 makespan %.2f s, %zu tasks, report.html %zu bytes\n",
                    result.plan.metrics.makespan, result.plan.tasks.size(), html.size());
        return 0;
    }
    catch (const std::exception &e)
    {
        std::fprintf(stderr, "report_fixture: %s\n", e.what());
        return 1;
    }
}
