// SPDX-License-Identifier: BSD-3-Clause
// A user's own robot (tests/cli/own_robot/planar_arm.urdf, outside resources/, with every joint
// type the loader accepts) plans in a scene, by path and by name through the robot search path,
// and its plan round-trips: write -> read -> validate, infinite limits included.
#include <stamp/tamp/PlanResultIO.h>
#include <stamp/tamp/Planner.h>
#include <stamp/tamp/PlanValidator.h>
#include <stamp/tamp/SceneCheck.h>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <ompl/util/Console.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

using namespace stamp::tamp;

namespace
{
    const std::string kCli = std::string(STAMP_RESOURCE_DIR) + "/../tests/cli/";
}

TEST(OwnRobot, HasEveryJointType)
{
    const RobotSetup robot = makeRobotFromFile("r", kCli + "own_robot/planar_arm.urdf");
    std::set<stamp::scene::JointType> types;
    std::set<std::string> urdfNames;
    for (const stamp::scene::Joint &j : robot.model->joints())
        types.insert(j.type);
    EXPECT_EQ(types.size(), 4u);  // revolute, continuous, prismatic, fixed
    // The URDF planar joint became base_x / base_y (prismatic) and base_yaw (continuous).
    EXPECT_EQ(robot.model->variableNames(),
              (std::vector<std::string>{"base_x", "base_y", "base_yaw", "lift", "shoulder", "elbow", "wrist"}));
    EXPECT_TRUE(std::isinf(robot.model->upperLimits()[2]));
    EXPECT_TRUE(std::isinf(robot.model->lowerLimits()[6]));
}

TEST(OwnRobot, ByPathAndByNameInTheSearchPath)
{
    const Problem byPath = loadSceneFile(kCli + "own_robot.yaml");
    ASSERT_EQ(byPath.robots.size(), 1u);
    EXPECT_EQ(byPath.robots[0].name, "planar_arm1");
    EXPECT_NE(byPath.robots[0].model->sourcePath().find("tests/cli/own_robot/planar_arm.urdf"), std::string::npos);

    SceneOverrides overrides;
    overrides.robotPath = {kCli + "no_robots_here", kCli + "own_robot"};
    const Problem byName = loadSceneFile(kCli + "own_robot_by_name.yaml", overrides);
    EXPECT_EQ(byName.robots[0].model->name(), "planar_arm");
    try
    {
        loadSceneFile(kCli + "own_robot_by_name.yaml");
        FAIL() << "found planar_arm without the search path";
    }
    catch (const SceneError &e)
    {
        EXPECT_EQ(e.field(), "robots[0].type");
        EXPECT_NE(e.reason().find("unknown robot type 'planar_arm'"), std::string::npos);
    }
}

TEST(OwnRobot, MissingSidecarNamesTheSceneLine)
{
    const std::string yaml =
        "building:\n  parts:\n    - {name: a, box: [0.4, 0.2, 0.07], goal: {xyz: [0, 0, 0.035]}}\n"
        "supply: {spiral: {base_radius: 2.2}}\nrobots:\n  - type: ../../resources/robots/README.md.urdf\n"
        "    ring: {radius: 1.4}\n";
    try
    {
        loadSceneString(yaml, kCli + "own_robot/scene.yaml");
        FAIL();
    }
    catch (const SceneError &e)
    {
        EXPECT_EQ(e.line(), 6);
        EXPECT_NE(e.reason().find("no URDF file"), std::string::npos) << e.what();
    }
    // A URDF without its sidecar: the scene's line and the file the loader looked for.
    const std::string copy = testing::TempDir() + "/lonely_arm.urdf";
    {
        std::ifstream in(kCli + "own_robot/planar_arm.urdf");
        std::ofstream out(copy);
        out << in.rdbuf();
    }
    const std::string lonely =
        "building:\n  parts:\n    - {name: a, box: [0.4, 0.2, 0.07], goal: {xyz: [0, 0, 0.035]}}\n"
        "supply: {spiral: {base_radius: 2.2}}\nrobots:\n  - type: " +
        copy + "\n    ring: {radius: 1.4}\n";
    try
    {
        loadSceneString(lonely, "lonely.yaml");
        FAIL();
    }
    catch (const SceneError &e)
    {
        EXPECT_EQ(e.line(), 6);
        EXPECT_EQ(e.field(), "robots[0].type");
        EXPECT_NE(e.reason().find("no sidecar file"), std::string::npos) << e.what();
        EXPECT_NE(e.reason().find("lonely_arm.robot.json"), std::string::npos) << e.what();
    }
}

// The bug of issue 27: plans of robots with continuous or planar joints held null for the
// infinite limits, and the reader rejected the file it had written.
TEST(OwnRobot, PlansAndRoundTripsWithEveryJointType)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    SceneOverrides overrides;
    overrides.parts = 1;
    const Problem problem = loadSceneFile(kCli + "own_robot.yaml", overrides);
    PlannerOptions options;
    options.seed = 1;
    options.budgets.timeLimit = 120.0;
    const PlanResult result = plan(problem, options);
    ASSERT_TRUE(result.solved()) << result.message;
    ASSERT_TRUE(result.validation.ok) << result.validation.summary();

    std::ostringstream first;
    writePlanJson(first, problem, result, makeRunInfo("own_robot", options));
    const nlohmann::json j = nlohmann::json::parse(first.str());
    const nlohmann::json &robot = j["problem"]["robots"][0];
    EXPECT_TRUE(robot["lower"][2].is_null());  // base_yaw (continuous, from the planar joint)
    EXPECT_TRUE(robot["upper"][6].is_null());  // wrist (continuous)
    EXPECT_EQ(robot["lower"][3], 0.0);         // lift (prismatic)

    const PlanFile file = readPlanJsonString(first.str(), "plan.json");
    EXPECT_TRUE(std::isinf(file.problem.robots[0].model->lowerLimits()[2]));
    const ValidationReport report = validatePlan(file.problem, file.plan);
    EXPECT_TRUE(report.ok) << report.summary();
    // Written again: the same text.
    PlanResult again = result;
    again.plan = file.plan;
    std::ostringstream second;
    writePlanJson(second, file.problem, again, makeRunInfo("own_robot", options));
    EXPECT_EQ(first.str(), second.str());
}
