// SPDX-License-Identifier: BSD-3-Clause
// The scaling sweep's scenes (assembly_benchmark --scaling): the built-in scenes must place up to
// twice the paper's robot counts sensibly: every robot free of the others, of the supply and of
// the finished building (SceneCheck's start checks at the start and with the building at its goal).
#include <stamp/tamp/SceneCheck.h>

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

using namespace stamp;
using namespace stamp::tamp;

TEST(ScalingScenes, TwiceThePapersRobotsStartClearOfEachOtherTheSupplyAndTheBuilding)
{
    // The wall's ring holds 10 robots 1.25 m apart, the tower's 6 robots 1.5 m apart, the
    // pavilion's 12 robots 1.7 m apart (between the building and its supply); the others wait
    // on standby on a circle beyond the supply. No two robots stand closer than 1.25 m, so none
    // is fenced in.
    const std::vector<std::pair<std::string, int>> cases = {{"wall", 20}, {"pavilion", 16}, {"tower", 15}};
    for (const auto &[scene, robots] : cases)
    {
        SceneOverrides overrides;
        overrides.robots = robots;
        Problem problem;
        EXPECT_NO_THROW(problem = loadSceneFile(resolveScenePath(scene), overrides)) << scene << " m = " << robots;
        ASSERT_EQ(problem.robots.size(), static_cast<std::size_t>(robots)) << scene;
        // Beyond the ring the robots are on standby.
        const std::size_t ring = scene == "pavilion" ? 12 : scene == "tower" ? 6 : 10;
        for (std::size_t r = 0; r < problem.robots.size(); ++r)
            EXPECT_EQ(problem.robots[r].standby, r >= ring) << scene << ": robot " << r;
        for (std::size_t i = 0; i < problem.robots.size(); ++i)
            for (std::size_t j = i + 1; j < problem.robots.size(); ++j)
            {
                const Eigen::Vector2d a = problem.robots[i].initialConfiguration().head<2>();
                const Eigen::Vector2d b = problem.robots[j].initialConfiguration().head<2>();
                EXPECT_GE((a - b).norm(), 1.25 - 1e-9) << scene << ": robots " << i << " and " << j;
            }
    }
    // And the check that makes this test mean something: an outer circle too small for the
    // robots left over does not load.
    const std::string yaml =
        "format: 1\nname: crowded\nbuilding: wall\nsupply:\n  spiral: {base_radius: 3.0}\n"
        "robots:\n  - type: mobile_manipulator\n    count: 30\n"
        "    ring: {radius: 2.2, min_spacing: 1.25, max_radius: 2.2, outer_radius: 2.7}\n";
    try
    {
        loadSceneString(yaml, "crowded.yaml");
        ADD_FAILURE() << "30 robots loaded";
    }
    catch (const SceneError &e)
    {
        EXPECT_NE(std::string(e.what()).find("too small for the 20 robots left"), std::string::npos) << e.what();
    }
}
