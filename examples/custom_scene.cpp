// SPDX-License-Identifier: BSD-3-Clause
// A scripted experiment from C++: build a problem in code (robots, parts and their goal poses),
// plan it, re-check the plan with the independent validator and write plan.json and
// trajectories.csv. Start from here for your own scenes.
//
//   custom_scene [OUTPUT_DIR]     (default: custom_scene_out)
//
// Exit code 0 when the plan is found and valid, 1 otherwise.
#include <stamp/tamp/PlanResultIO.h>
#include <stamp/tamp/PlanValidator.h>
#include <stamp/tamp/Planner.h>

#include <ompl/util/Console.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

using namespace stamp::tamp;

namespace
{
    Eigen::Isometry3d at(double x, double y, double z, double yaw = 0.0)
    {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = Eigen::Vector3d(x, y, z);
        X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        return X;
    }

    /** A mobile manipulator standing at (x, y) turned by yaw: its base pose is the initial value
        of its planar base joints (base_x, base_y, base_yaw). */
    RobotSetup mobileManipulator(const std::string &name, double x, double y, double yaw)
    {
        RobotSetup robot = makeRobot(name, "mobile_manipulator");
        robot.q_initial = robot.model->home();
        robot.q_initial.head<3>() << x, y, yaw;
        return robot;
    }

    void addBrick(Building &building, const std::string &name, const Eigen::Isometry3d &X_world_goal)
    {
        Part part;
        part.name = name;
        part.id = building.parts.size();
        part.shape = stamp::scene::Shape::box(Eigen::Vector3d(0.5, 0.25, 0.15));
        part.X_world_goal = X_world_goal;
        building.parts.push_back(part);
    }
}  // namespace

int main(int argc, char **argv)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    const std::filesystem::path out = argc > 1 ? argv[1] : "custom_scene_out";

    Problem problem;
    problem.name = "l_corner";
    // An L-shaped corner: two bricks along x, one along y against the second's side, and a
    // fourth on top bridging the first two (so it can only go after both).
    problem.building.name = "l_corner";
    addBrick(problem.building, "row_0", at(0.0, 0.0, 0.075));
    addBrick(problem.building, "row_1", at(0.5, 0.0, 0.075));
    addBrick(problem.building, "leg", at(0.625, 0.375, 0.075, 0.5 * M_PI));
    addBrick(problem.building, "cap", at(0.25, 0.0, 0.225));
    // Supply: the parts start flat on a spiral around the corner (SupplySpiral's rule).
    SupplySpiral supply;
    supply.centre = Eigen::Vector2d(0.3, 0.15);
    supply.baseRadius = 2.2;
    layOutSupplySpiral(problem.building, supply);

    problem.robots.push_back(mobileManipulator("left", -0.9, -1.0, 0.8));
    problem.robots.push_back(mobileManipulator("right", 1.5, -1.0, 2.3));
    problem.validate();

    PlannerOptions options;
    options.seed = 3;
    options.budgets.timeLimit = 300.0;
    options.progress = [](const PlannerProgress &p) {
        std::fprintf(stderr, "[%zu/%zu placed, %.1f s] %s\n", p.partsPlaced, p.partsTotal, p.elapsed,
                     p.current.c_str());
    };
    const PlanResult result = plan(problem, options);
    std::printf("%s: %s (%s)\n", problem.name.c_str(), toString(result.status), result.message.c_str());
    if (!result.solved())
        return 1;

    // The planner validated its plan already; an experiment checking it again costs little.
    const ValidationReport report = validatePlan(problem, result.plan);
    const PlanMetrics &m = result.plan.metrics;
    std::printf("makespan %.2f s, compute %.2f s (keyframes %.2f, paths %.2f, post-processing %.2f); %s\n", m.makespan,
                m.totalSeconds, m.keyframeSeconds, m.pathPlanningSeconds, m.postprocessSeconds,
                report.summary().c_str());
    if (!report.ok)
        return 1;

    std::filesystem::create_directories(out);
    writePlanJson((out / "plan.json").string(), problem, result, makeRunInfo("custom_scene example", options));
    std::ofstream csv(out / "trajectories.csv");
    writeTrajectoriesCsv(csv, problem, result.plan, 0.1);
    std::printf("wrote %s/plan.json and trajectories.csv (check it: stamp validate %s)\n", out.string().c_str(),
                out.string().c_str());
    return csv ? 0 : 1;
}
