// SPDX-License-Identifier: BSD-3-Clause
// Keyframe optimizer benchmark (issue 4): one pick + place + retract solve (Eq. 4, restarts
// included) per brick of a 6 x 6 running-bond wall of 0.5 x 0.25 x 0.15 m bricks, bricks placed
// bottom-up (placed bricks are static bodies for the next), each starting at a supply spot within
// reach. Reports success rate, median and p90 time of the successful solves, per robot type and
// NLopt algorithm. Usage: keyframes_benchmark [seeds=3]
#include <stamp/keyframes/KeyframeSolver.h>
#include <stamp/scene/RobotCollisionGroup.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

using namespace stamp;

namespace
{
    Eigen::Isometry3d at(double x, double y, double z, double yaw = 0.0)
    {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = Eigen::Vector3d(x, y, z);
        X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        return X;
    }
    std::vector<scene::PlacedShape> box(const Eigen::Vector3d &size)
    {
        scene::PlacedShape s;
        s.shape = scene::Shape::box(size);
        return {s};
    }

    struct Result
    {
        int attempts{0}, successes{0};
        std::vector<double> times;
    };

    double percentile(std::vector<double> v, double p)
    {
        if (v.empty())
            return 0.0;
        std::sort(v.begin(), v.end());
        const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5));
        return v[i];
    }

    /** The wall scenario for one robot type. base_z: height of the wall's foot (a plinth for the
        crane, which cannot reach the floor). */
    Result runWall(const std::string &robotName, const Eigen::Isometry3d &X_world_base, double wallY, double baseZ,
                   keyframes::Options options, int seeds)
    {
        Result res;
        const Eigen::Vector3d brick(0.5, 0.25, 0.15);
        const auto model = scene::RobotModel::loadFile(std::string(STAMP_RESOURCE_DIR) + "/robots/" + robotName + ".urdf");
        for (int seed = 0; seed < seeds; ++seed)
        {
            scene::CollisionWorld world;
            const auto statics = world.addGroup("static", scene::BodyKind::Static);
            const auto placed = world.addGroup("placed", scene::BodyKind::Part);
            const auto partGroup = world.addGroup("part", scene::BodyKind::Part);
            const auto ground = world.addBody(statics, "ground", box({40, 40, 0.1}), at(0, 0, -0.05));
            const auto part = world.addBody(partGroup, "part", box(brick));
            world.setAllowedContact(partGroup, placed);  // bricks of a wall touch their neighbours
            world.setAllowedContact(part, ground);
            scene::BodyId plinth, supply;
            if (baseZ > 0)
            {
                plinth = world.addBody(statics, "plinth", box({3.4, 0.5, baseZ}), at(1.5, wallY, 0.5 * baseZ));
                supply = world.addBody(statics, "supply", box({2.0, 0.6, baseZ}), at(1.5, wallY - 1.5, 0.5 * baseZ));
                world.setAllowedContact(part, plinth);
                world.setAllowedContact(part, supply);
            }
            scene::RobotInstance robot("r", model, X_world_base);
            scene::RobotCollisionGroup group(world, robot);
            for (scene::BodyId b : world.groupBodies(group.group()))
                if (world.distance(b, ground).distance < 5e-3)
                    world.setAllowedContact(b, ground);
            keyframes::Subproblem p;
            p.part.size = brick;
            keyframes::RobotSpec rs;
            rs.robot = &robot;
            rs.endEffector = model->endEffectors().front().name;
            rs.tasks = {keyframes::TaskKind::Pick, keyframes::TaskKind::Place, keyframes::TaskKind::Retract};
            p.robots = {rs};
            p.world.world = &world;
            p.world.robotGroups = {&group};
            p.world.partBody = part;
            keyframes::KeyframeSolver solver(options);
            std::mt19937_64 rng(static_cast<std::uint64_t>(seed) + 1);
            Eigen::VectorXd qPrev = model->home();
            for (int row = 0; row < 6; ++row)
            {
                for (int i = 0; i < 6; ++i)
                {
                    const double x = i * 0.5 + (row % 2 ? 0.0 : 0.25);
                    const Eigen::Isometry3d goal = at(x, wallY, baseZ + 0.075 + 0.15 * row);
                    // Supply spots in a row in front of the wall (within reach of the goal).
                    const Eigen::Isometry3d start = at(0.75 + 0.5 * (i % 4), wallY - 1.5, baseZ + 0.075);
                    p.part.X_world_part_start = start;
                    p.part.X_world_part_goal = goal;
                    p.robots[0].q_start = qPrev;
                    const auto t0 = std::chrono::steady_clock::now();
                    const auto kf = solver.solve(p, keyframes::SwitchTimes{{1.0, 2.0, 2.5}}, rng);
                    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                    ++res.attempts;
                    if (std::getenv("STAMP_KF_BENCH_VERBOSE"))
                    {
                        std::fprintf(stderr, "%s brick %d/%d: %s %.1f ms\n", robotName.c_str(), row, i, kf ? "ok" : "fail", 1e3 * dt);
                        std::fflush(stderr);
                    }
                    if (kf)
                    {
                        ++res.successes;
                        res.times.push_back(dt);
                        qPrev = kf->configurations[0][2];
                    }
                    // The brick stays in the wall either way (the wall is the scenario, not a plan).
                    world.addBody(placed, "b" + std::to_string(row) + "_" + std::to_string(i), box(brick), goal);
                }
            }
        }
        return res;
    }
}  // namespace

int main(int argc, char **argv)
{
    const int seeds = argc > 1 ? std::atoi(argv[1]) : 3;
    std::printf("| robot | algorithm | solves | success | median [ms] | p90 [ms] |\n|---|---|---|---|---|---|\n");
    struct Case
    {
        std::string robot;
        Eigen::Isometry3d base;
        double wallY, baseZ;
    };
    const std::vector<Case> cases = {
        {"mobile_manipulator", Eigen::Isometry3d::Identity(), 1.0, 0.0},
        {"iiwa_mobile", Eigen::Isometry3d::Identity(), 1.0, 0.0},
        {"tower_crane", at(1.5, -3.0, 0.0), 0.0, 1.3},
    };
    for (const Case &c : cases)
    {
        for (keyframes::Algorithm a :
             {keyframes::Algorithm::Slsqp, keyframes::Algorithm::AuglagSlsqp, keyframes::Algorithm::AuglagLbfgs})
        {
            if (c.robot != "mobile_manipulator" && a != keyframes::Algorithm::Slsqp)
                continue;  // the algorithm comparison runs on the paper's default robot
            keyframes::Options o;
            o.algorithm = a;
            const Result r = runWall(c.robot, c.base, c.wallY, c.baseZ, o, seeds);
            std::printf("| %s | %s | %d | %.0f %% | %.1f | %.1f |\n", c.robot.c_str(), keyframes::toString(a), r.attempts,
                        100.0 * r.successes / std::max(1, r.attempts), 1e3 * percentile(r.times, 0.5),
                        1e3 * percentile(r.times, 0.9));
            std::fflush(stdout);
        }
    }
    return 0;
}
