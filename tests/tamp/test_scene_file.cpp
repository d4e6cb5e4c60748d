// SPDX-License-Identifier: BSD-3-Clause
// Scene files: the built-in scenes load as documented; every kind of bad input gives one
// SceneError naming file, line, column, field and reason.
#include <stamp/tamp/SceneCheck.h>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>

using namespace stamp::tamp;

namespace
{
    /** The SceneError of loading \a yaml (fails the test when it loads). */
    SceneError errorOf(const std::string &yaml, const SceneOverrides &overrides = {})
    {
        try
        {
            loadSceneString(yaml, "test.yaml", overrides);
        }
        catch (const SceneError &e)
        {
            return e;
        }
        ADD_FAILURE() << "the scene loaded:\n" << yaml;
        return SceneError("", 0, 0, "", "");
    }

    const char *kSmall = R"(format: 1
name: small
building:
  parts:
    - {name: a, box: [0.4, 0.2, 0.07], goal: {xyz: [0, 0, 0.035]}}
    - {name: b, box: [0.4, 0.2, 0.07], goal: {xyz: [0, 0, 0.105], rpy: [0, 0, 1.5707963267948966]}}
  edges: [[a, b]]
supply:
  spiral: {base_radius: 2.4}
robots:
  - type: mobile_manipulator
    count: 2
    ring: {radius: 1.4}
)";

    std::string replaced(std::string text, const std::string &from, const std::string &to)
    {
        const std::size_t at = text.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        if (at != std::string::npos)
            text.replace(at, from.size(), to);
        return text;
    }
}  // namespace

TEST(SceneFile, BuiltinScenesLoadAsDocumented)
{
    const std::map<std::string, std::pair<std::size_t, std::size_t>> expected{
        {"tower", {15, 2}},     {"wall", {36, 4}},           {"well", {52, 4}},
        {"pavilion", {113, 4}}, {"handover_tower", {15, 4}}, {"two_arm_stack", {6, 2}}};
    const std::vector<BuiltinScene> scenes = builtinScenes();
    ASSERT_EQ(scenes.size(), expected.size());
    for (const BuiltinScene &s : scenes)
    {
        SCOPED_TRACE(s.name);
        EXPECT_FALSE(s.description.empty());
        EXPECT_EQ(resolveScenePath(s.name), s.path);
        const Problem p = loadSceneFile(s.path);
        ASSERT_TRUE(expected.count(s.name));
        EXPECT_EQ(p.name, s.name);
        EXPECT_EQ(p.building.parts.size(), expected.at(s.name).first);
        EXPECT_EQ(p.robots.size(), expected.at(s.name).second);
        EXPECT_NO_THROW(p.validate());
    }
    EXPECT_EQ(resolveScenePath("some/file.yaml"), "some/file.yaml");
}

TEST(SceneFile, RingLayoutAndOverrides)
{
    SceneOverrides overrides;
    overrides.robots = 6;
    const Problem wall = loadSceneFile(resolveScenePath("wall"), overrides);
    ASSERT_EQ(wall.robots.size(), 6u);
    for (std::size_t r = 0; r < wall.robots.size(); ++r)
    {
        const RobotSetup &robot = wall.robots[r];
        EXPECT_EQ(robot.name, "mm" + std::to_string(r + 1));
        // Planar base: the pose is in the base joints, on the ring, facing the centre.
        const Eigen::VectorXd q = robot.initialConfiguration();
        EXPECT_NEAR(std::hypot(q[0], q[1]), 2.2, 1e-12);
        const double towardsCentre = std::atan2(-q[1], -q[0]);
        EXPECT_NEAR(std::remainder(q[2] - towardsCentre, 2.0 * 3.14159265358979323846), 0.0, 1e-9);
        EXPECT_TRUE(robot.X_world_base.isApprox(Eigen::Isometry3d::Identity()));
    }
    SceneOverrides parts;
    parts.parts = 5;
    const Problem tower = loadSceneFile(resolveScenePath("tower"), parts);
    EXPECT_EQ(tower.building.parts.size(), 5u);

    // Fixed-base robots take the pose as X_world_base.
    const Problem stack = loadSceneFile(resolveScenePath("two_arm_stack"));
    EXPECT_EQ(stack.robots[0].name, "panda_right");
    EXPECT_NEAR(stack.robots[0].X_world_base.translation().y(), -0.4, 1e-12);
    const Problem handover = loadSceneFile(resolveScenePath("handover_tower"));
    EXPECT_EQ(handover.robots[3].name, "crane");
    EXPECT_FALSE(handover.robots[3].X_world_base.isApprox(Eigen::Isometry3d::Identity()));
}

TEST(SceneFile, ARingStopsGrowingAtMaxRadiusAndTheRestWaitOnTheOuterCircle)
{
    // radius 1.4, 1.25 m apart, growing up to 1.7 m: six fit at 1.4 m; of eleven, eight stand
    // on the ring grown to what eight need and three on the outer circle.
    const auto bases = [](const Problem &p) {
        std::vector<Eigen::Vector2d> xy;
        for (const RobotSetup &robot : p.robots)
            xy.push_back(robot.initialConfiguration().head<2>());
        return xy;
    };
    const std::string yaml =
        replaced(kSmall, "ring: {radius: 1.4}",
                 "ring: {radius: 1.4, min_spacing: 1.25, max_radius: 1.7, outer_radius: 4.0, start_angle: 0.3}");
    SceneOverrides six;
    six.robots = 6;  // fit 1.4 m: the ring as without the new keys
    const std::vector<Eigen::Vector2d> a = bases(loadSceneString(yaml, "test.yaml", six));
    ASSERT_EQ(a.size(), 6u);
    for (std::size_t r = 0; r < a.size(); ++r)
    {
        EXPECT_NEAR(a[r].norm(), 1.4, 1e-12) << r;
        EXPECT_NEAR(std::remainder(std::atan2(a[r].y(), a[r].x()) - 0.3 - 2.0 * 3.14159265358979323846 * r / 6.0,
                                   2.0 * 3.14159265358979323846),
                    0.0, 1e-9)
            << r;
    }
    SceneOverrides eleven;
    eleven.robots = 11;
    const Problem p = loadSceneString(yaml, "test.yaml", eleven);
    const std::vector<Eigen::Vector2d> b = bases(p);
    ASSERT_EQ(b.size(), 11u);
    // 1.25 / (2 sin(pi / 8)) = 1.633 m <= 1.7 m: 8 on the grown ring; 9 would need 1.83 m.
    for (std::size_t r = 0; r < 8; ++r)
        EXPECT_NEAR(b[r].norm(), 1.25 / (2.0 * std::sin(3.14159265358979323846 / 8.0)), 1e-9) << r;
    for (std::size_t r = 8; r < 11; ++r)
        EXPECT_NEAR(b[r].norm(), 4.0, 1e-12) << r;
    EXPECT_EQ(p.robots.back().name, "mm11");
    // The ring's robots work; the ones beyond it are the team's reserve.
    for (std::size_t r = 0; r < 11; ++r)
        EXPECT_EQ(p.robots[r].standby, r >= 8) << r;
    for (const RobotSetup &robot : loadSceneString(yaml, "test.yaml", six).robots)
        EXPECT_FALSE(robot.standby) << robot.name;
    // `standby` on the group overrides the ring's rule, both ways, and must be a boolean.
    const std::string allWork = replaced(yaml, "ring: {", "standby: false\n    ring: {");
    for (const RobotSetup &robot : loadSceneString(allWork, "test.yaml", eleven).robots)
        EXPECT_FALSE(robot.standby) << robot.name;
    const std::string allStandby = replaced(yaml, "ring: {", "standby: true\n    ring: {");
    for (const RobotSetup &robot : loadSceneString(allStandby, "test.yaml", six).robots)
        EXPECT_TRUE(robot.standby) << robot.name;
    EXPECT_EQ(errorOf(replaced(yaml, "ring: {", "standby: maybe\n    ring: {")).field(), "robots[0].standby");
    for (std::size_t i = 0; i < b.size(); ++i)
        for (std::size_t j = i + 1; j < b.size(); ++j)
            EXPECT_GE((b[i] - b[j]).norm(), 1.25 - 1e-9) << i << " " << j;

    // Without outer_radius the robots that do not fit are an error naming the ring.
    SceneError e = errorOf(
        replaced(kSmall, "ring: {radius: 1.4}", "ring: {radius: 1.4, min_spacing: 1.25, max_radius: 1.7}"), eleven);
    EXPECT_EQ(e.field(), "robots[0].ring");
    EXPECT_NE(e.reason().find("at most 8"), std::string::npos) << e.what();
    e = errorOf(replaced(kSmall, "ring: {radius: 1.4}", "ring: {radius: 1.4, max_radius: 1.7}"));
    EXPECT_NE(e.reason().find("need min_spacing"), std::string::npos) << e.what();
    e = errorOf(replaced(kSmall, "ring: {radius: 1.4}",
                         "ring: {radius: 1.4, min_spacing: 1, max_radius: 1.7, outer_radius: 1.5}"));
    EXPECT_EQ(e.field(), "robots[0].ring.outer_radius");
    e = errorOf(replaced(kSmall, "ring: {radius: 1.4}", "ring: {radius: 1.4, min_spacing: 1, max_radius: 1.2}"));
    EXPECT_EQ(e.field(), "robots[0].ring.max_radius");
    SceneOverrides twenty;
    twenty.robots = 20;
    e = errorOf(replaced(kSmall, "ring: {radius: 1.4}",
                         "ring: {radius: 1.4, min_spacing: 1.25, max_radius: 1.7, outer_radius: 1.8}"),
                twenty);
    EXPECT_EQ(e.field(), "robots[0].ring.outer_radius");
    EXPECT_NE(e.reason().find("too small for the 12 robots left"), std::string::npos) << e.what();
}

TEST(SceneFile, InlinePartsEdgesSupplyAndStatics)
{
    const std::string yaml = std::string(kSmall) + R"(statics:
  - name: post
    pose: {xyz: [0, -3.5, 0]}
    shapes:
      - {box: [0.2, 0.2, 1.0], xyz: [0, 0, 0.5]}
options:
  contact_skin: 0.002
)";
    const Problem p = loadSceneString(yaml, "small.yaml");
    ASSERT_EQ(p.building.parts.size(), 2u);
    EXPECT_EQ(p.building.parts[1].name, "b");
    ASSERT_TRUE(p.building.edges.has_value());
    EXPECT_EQ(p.building.edges->size(), 1u);
    // Laid out on the spiral: flat on the ground at the base radius.
    EXPECT_NEAR(p.building.parts[0].X_world_start.translation().head<2>().norm(), 2.4, 1e-9);
    EXPECT_NEAR(p.building.parts[0].X_world_start.translation().z(), 0.035, 1e-12);
    EXPECT_NEAR(p.building.parts[1].X_world_goal.translation().z(), 0.105, 1e-12);
    ASSERT_EQ(p.statics.size(), 1u);
    EXPECT_NEAR(p.statics[0].X_world_body.translation().y(), -3.5, 1e-12);
    EXPECT_DOUBLE_EQ(p.contactSkin, 0.002);
    EXPECT_EQ(p.robots.size(), 2u);
}

TEST(SceneFile, ErrorsNameFileLineColumnAndField)
{
    // Unknown robot type: lists the known ones.
    SceneError e = errorOf(replaced(kSmall, "type: mobile_manipulator", "type: ur5"));
    EXPECT_EQ(e.field(), "robots[0].type");
    EXPECT_EQ(e.line(), 11);
    EXPECT_EQ(e.column(), 11);
    EXPECT_NE(e.reason().find("unknown robot type 'ur5'"), std::string::npos) << e.what();
    EXPECT_NE(e.reason().find("mobile_manipulator"), std::string::npos) << e.what();
    EXPECT_NE(e.reason().find("tower_crane"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("test.yaml:11:11: robots[0].type: unknown robot type", 0), 0u) << e.what();

    // Negative count.
    e = errorOf(replaced(kSmall, "count: 2", "count: -2"));
    EXPECT_EQ(e.field(), "robots[0].count");
    EXPECT_EQ(e.line(), 12);
    EXPECT_NE(e.reason().find(">= 1"), std::string::npos) << e.what();
    e = errorOf(replaced(kSmall, "count: 2", "count: two"));
    EXPECT_EQ(e.field(), "robots[0].count");

    // Unknown key (a typo) is not ignored.
    e = errorOf(replaced(kSmall, "ring: {radius: 1.4}", "ring: {radius: 1.4, radios: 2}"));
    EXPECT_EQ(e.field(), "robots[0].ring.radios");
    EXPECT_NE(e.reason().find("unknown key"), std::string::npos) << e.what();
    e = errorOf(std::string(kSmall) + "colour: red\n");
    EXPECT_EQ(e.field(), "colour");
    EXPECT_EQ(e.line(), 14);

    // Malformed YAML: the parser's line.
    e = errorOf("format: 1\nrobots:\n  - type: [mobile_manipulator\n    count: 2\n");
    EXPECT_NE(e.reason().find("malformed YAML"), std::string::npos) << e.what();
    EXPECT_GE(e.line(), 3);

    // Out of range, wrong type, missing pieces.
    e = errorOf(replaced(kSmall, "base_radius: 2.4", "base_radius: -1"));
    EXPECT_EQ(e.field(), "supply.spiral.base_radius");
    e = errorOf(replaced(kSmall, "base_radius: 2.4", "base_radius: 2.4, order: height"));
    EXPECT_EQ(e.field(), "supply.spiral.order");
    EXPECT_NE(e.reason().find("expected parts or assembly"), std::string::npos) << e.what();
    e = errorOf(replaced(kSmall, "base_radius: 2.4", "base_radius: 2.4, orientation: sideways"));
    EXPECT_EQ(e.field(), "supply.spiral.orientation");
    EXPECT_EQ(e.reason(), "'sideways': expected flat or upright");
    e = errorOf(replaced(kSmall, "ring: {radius: 1.4}", "ring: {radius: 1.4, facing: up}"));
    EXPECT_EQ(e.field(), "robots[0].ring.facing");
    EXPECT_EQ(e.reason(), "'up': expected centre, outward or tangent");
    e = errorOf(replaced(kSmall, "box: [0.4, 0.2, 0.07], goal: {xyz: [0, 0, 0.035]}",
                         "box: [0.4, 0.2], goal: {xyz: [0, 0, 0.035]}"));
    EXPECT_EQ(e.field(), "building.parts[0].box");
    e = errorOf(replaced(kSmall, "building:\n  parts:", "building:\n  generator: castle\n  parts:"));
    EXPECT_EQ(e.field(), "building");
    e = errorOf(replaced(kSmall, "supply:\n  spiral: {base_radius: 2.4}\n", ""));
    EXPECT_EQ(e.field(), "building.parts[0].start");
    e = errorOf("building: castle\nrobots: []\n");
    EXPECT_EQ(e.field(), "building");
    EXPECT_NE(e.reason().find("wall"), std::string::npos) << e.what();
    e = errorOf("building: wall\n");
    EXPECT_EQ(e.field(), "robots");
    e = errorOf(replaced(kSmall, "edges: [[a, b]]", "edges: [[a, c]]"));
    EXPECT_EQ(e.field(), "building.edges[0][1]");
    e = errorOf(replaced(kSmall, "ring: {radius: 1.4}", "ring: {radius: 1.4, facing: north}"));
    EXPECT_EQ(e.field(), "robots[0].ring.facing");
    e = errorOf(std::string(kSmall) + "  - type: mobile_manipulator\n    poses: [{name: mm1, x: 0, y: 3.5}]\n");
    EXPECT_EQ(e.field(), "robots[1].poses[0]");
    EXPECT_NE(e.reason().find("already used"), std::string::npos) << e.what();
    e = errorOf(replaced(kSmall, "    ring: {radius: 1.4}\n", "    ring: {radius: 1.4}\n    initial: {knee: 1}\n"));
    EXPECT_EQ(e.field(), "robots[0].initial.knee");
}

TEST(SceneFile, OverridesAreChecked)
{
    SceneOverrides overrides;
    overrides.robots = -1;
    SceneError e = errorOf(kSmall, overrides);
    EXPECT_EQ(e.file(), "--robots");
    overrides.robots = 3;
    const Problem p = loadSceneString(kSmall, "small.yaml", overrides);
    EXPECT_EQ(p.robots.size(), 3u);
    // A group with explicit poses cannot be resized.
    e = errorOf(replaced(kSmall, "count: 2\n    ring: {radius: 1.4}", "poses: [{x: 1.4, y: 0, yaw: 3.14}]"), overrides);
    EXPECT_EQ(e.field(), "robots[0].poses");
    overrides = {};
    overrides.parts = 0;
    e = errorOf(kSmall, overrides);
    EXPECT_EQ(e.file(), "--parts");
}

TEST(SceneFile, UnreachableSupplyIsRejected)
{
    // A crane alone cannot pick anything off the floor.
    SceneError e = errorOf(replaced(kSmall, "  - type: mobile_manipulator\n    count: 2\n    ring: {radius: 1.4}",
                                    "  - type: tower_crane\n    poses: [{x: 1.5, y: 0}]"));
    EXPECT_NE(e.reason().find("unreachable supply"), std::string::npos) << e.what();
    EXPECT_NE(e.reason().find("'a'"), std::string::npos) << e.what();
    EXPECT_EQ(e.field(), "supply");
    // A fixed arm far from an inline start.
    e = errorOf(R"(building:
  parts:
    - {name: a, box: [0.05, 0.05, 0.05], goal: {xyz: [0.5, 0, 0.025]}, start: {xyz: [3, 0, 0.025]}}
supply: keep
robots:
  - type: panda
    poses: [{x: 0, y: 0}]
)");
    EXPECT_NE(e.reason().find("unreachable supply"), std::string::npos) << e.what();
    EXPECT_EQ(e.field(), "building.parts[0].start");
    EXPECT_EQ(e.line(), 3);
}

TEST(SceneFile, RobotsMustStartFreeOfCollisions)
{
    // Two robots on a ring of radius 0 stand on each other.
    SceneError e = errorOf(replaced(kSmall, "ring: {radius: 1.4}", "ring: {radius: 0.0}"));
    EXPECT_EQ(e.field(), "robots[0].ring");
    EXPECT_NE(e.reason().find("starts in collision"), std::string::npos) << e.what();
    // One robot standing where the building goes.
    e = errorOf(replaced(kSmall, "count: 2\n    ring: {radius: 1.4}", "poses: [{x: 0.1, y: 0}]"));
    EXPECT_NE(e.reason().find("with the building at its goal"), std::string::npos) << e.what();
}

TEST(SceneFile, MissingFileAndDirectory)
{
    try
    {
        loadSceneFile("/nonexistent/scene.yaml");
        FAIL() << "loaded";
    }
    catch (const SceneError &e)
    {
        EXPECT_EQ(e.file(), "/nonexistent/scene.yaml");
        EXPECT_NE(e.reason().find("no such file"), std::string::npos);
    }
    EXPECT_THROW(loadSceneFile(STAMP_RESOURCE_DIR "/scenes"), SceneError);
}
