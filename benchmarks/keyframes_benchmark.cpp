// SPDX-License-Identifier: BSD-3-Clause
// Keyframe optimizer benchmark (issue 4): one pick + place + retract solve of Eq. 4 (restarts
// included) per part of a building, parts placed in the generator's order (placed parts are
// obstacles for the next, parts still in the supply too), per robot type:
//   mobile_manipulator, iiwa_mobile   tamp::makeWall() as generated (goals on the floor up to 0.9 m,
//                                     starts on the supply spiral 3 .. 4.8 m from the centre);
//   tower_crane                       the same wall on a 1.3 m plinth (the crane's tool never gets
//                                     below 1.2 m), starts on a 1.3 m supply deck within its radius
//                                     (18 spots, restocked);
//   panda                             tamp::makeTwoArmStack(): box i by arm i % 2, the other arm at
//                                     its home configuration as an obstacle.
// Robot bases: mobile robots start at (0, -2) and chain (each solve starts from the previous
// retract); the crane's mast stands at (0, -2).
// Reports the success rate, median / p90 wall time of the successful solves and median restarts /
// evaluations (the deterministic work measure). Each solve runs in a forked child so that an abort
// inside FCL (libccd EPA assertion, see keyframes/README.md) is counted as a crash instead of ending
// the run; the child's time is measured inside the child (fork cost excluded).
//
// Usage: keyframes_benchmark [seeds=3] [robot|all=all]
//   STAMP_KF_BENCH_VERBOSE=1 prints every solve to stderr; STAMP_KF_BENCH_NOFORK=1 solves in-process
//   (for a debugger: a crash then ends the run).
#include <stamp/keyframes/KeyframeSolver.h>
#include <stamp/scene/RobotCollisionGroup.h>
#include <stamp/tamp/Building.h>

#include "BenchmarkStats.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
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
    std::shared_ptr<const scene::RobotModel> loadRobot(const std::string &name)
    {
        return scene::RobotModel::loadFile(std::string(STAMP_RESOURCE_DIR) + "/robots/" + name + ".urdf");
    }

    /** What one solve reports back from its child process. */
    struct Outcome
    {
        bool ran{false};  // false: the child died (crash)
        bool ok{false};
        double seconds{0.0};     // wall clock
        double cpuSeconds{0.0};  // CPU time of the solving process (less sensitive to machine load)
        int restarts{0};
        long evaluations{0};
        int dof{0};
        std::array<double, 16> qRetract{};
        std::array<char, 160> failure{};
    };

    template <class F>
    Outcome isolated(F &&solveOnce)
    {
        if (std::getenv("STAMP_KF_BENCH_NOFORK"))  // in-process, for a debugger
        {
            Outcome o = solveOnce();
            o.ran = true;
            return o;
        }
        int fd[2];
        if (pipe(fd) != 0)
        {
            std::perror("pipe");
            std::exit(2);
        }
        std::fflush(stdout);
        std::fflush(stderr);
        const pid_t pid = fork();
        if (pid == 0)
        {
            close(fd[0]);
            Outcome o = solveOnce();
            o.ran = true;
            const ssize_t w = write(fd[1], &o, sizeof o);
            close(fd[1]);
            _exit(w == static_cast<ssize_t>(sizeof o) ? 0 : 3);
        }
        close(fd[1]);
        Outcome o;
        Outcome in;
        std::size_t got = 0;
        while (got < sizeof in)
        {
            const ssize_t r = read(fd[0], reinterpret_cast<char *>(&in) + got, sizeof in - got);
            if (r <= 0)
                break;
            got += static_cast<std::size_t>(r);
        }
        close(fd[0]);
        int status = 0;
        waitpid(pid, &status, 0);
        if (got == sizeof in && WIFEXITED(status) && WEXITSTATUS(status) == 0)
            o = in;
        return o;
    }

    struct Result
    {
        int attempts{0}, successes{0}, crashes{0};
        std::vector<double> times, cpuTimes, restarts, evaluations;
    };

    using stamp::benchmarks::processCpuSeconds;
    using stamp::benchmarks::quantile;

    /** One robot (with optional bystander robots as obstacles) building one building. */
    struct Scenario
    {
        std::string label;
        std::string robot;
        tamp::Building building;
        std::vector<Eigen::Isometry3d> robotBases;  // one per robot of the same model; part i -> robot i % n
        std::vector<std::pair<Eigen::Vector3d, Eigen::Isometry3d>> stands;  // static boxes parts rest on
    };

    Result run(const Scenario &sc, keyframes::Options options, int seeds)
    {
        Result res;
        const auto model = loadRobot(sc.robot);
        const std::size_t nParts = sc.building.parts.size();
        for (int seed = 0; seed < seeds; ++seed)
        {
            scene::CollisionWorld world;
            const auto statics = world.addGroup("static", scene::BodyKind::Static);
            const auto placed = world.addGroup("placed", scene::BodyKind::Part);
            const auto supply = world.addGroup("supply", scene::BodyKind::Part);
            const auto partGroup = world.addGroup("part", scene::BodyKind::Part);
            const auto ground = world.addBody(statics, "ground", box({40, 40, 0.1}), at(0, 0, -0.05));
            // Parts of a building touch their neighbours and supports; they rest on the ground and
            // on the stands.
            world.setAllowedContact(partGroup, placed);
            world.setAllowedContact(supply, placed);
            world.setAllowedContact(partGroup, statics);
            world.setAllowedContact(supply, statics);
            std::vector<scene::BodyId> supplyBodies;
            for (std::size_t i = 0; i < sc.stands.size(); ++i)
                world.addBody(statics, "stand" + std::to_string(i), box(sc.stands[i].first), sc.stands[i].second);
            for (const tamp::Part &p : sc.building.parts)
                supplyBodies.push_back(world.addBody(supply, "supply_" + p.name, box(p.shape.size), p.X_world_start));
            std::vector<std::unique_ptr<scene::RobotInstance>> robots;
            std::vector<std::unique_ptr<scene::RobotCollisionGroup>> groups;
            std::vector<scene::Kinematics> kins;
            for (std::size_t k = 0; k < sc.robotBases.size(); ++k)
            {
                robots.push_back(
                    std::make_unique<scene::RobotInstance>("r" + std::to_string(k), model, sc.robotBases[k]));
                groups.push_back(std::make_unique<scene::RobotCollisionGroup>(world, *robots.back()));
                kins.push_back(robots.back()->makeKinematics());
                groups.back()->update(world, kins.back(), model->home());
                for (scene::BodyId b : world.groupBodies(groups.back()->group()))
                    if (world.distance(b, ground).distance < 5e-3)
                        world.setAllowedContact(b, ground);
            }
            std::vector<Eigen::VectorXd> qPrev(robots.size(), model->home());
            keyframes::KeyframeSolver solver(options);
            for (std::size_t i = 0; i < nParts; ++i)
            {
                const tamp::Part &part = sc.building.parts[i];
                const std::size_t k = i % robots.size();
                world.setBodyEnabled(supplyBodies[i], false);
                const auto partBody = world.addBody(partGroup, part.name, box(part.shape.size), part.X_world_start);
                keyframes::Subproblem p;
                p.part.name = part.name;
                p.part.size = part.shape.size;
                p.part.X_world_part_start = part.X_world_start;
                p.part.X_world_part_goal = part.X_world_goal;
                keyframes::RobotSpec rs;
                rs.robot = robots[k].get();
                rs.endEffector = model->endEffectors().front().name;
                rs.tasks = {keyframes::TaskKind::Pick, keyframes::TaskKind::Place, keyframes::TaskKind::Retract};
                rs.q_start = qPrev[k];
                p.robots = {rs};
                p.world.world = &world;
                p.world.robotGroups = {groups[k].get()};
                p.world.partBody = partBody;
                // Bystanders (the other Panda) wait at home, out of the way (the scene is static in
                // time here; where they retracted last would hover over the stack).
                for (std::size_t b = 0; b < robots.size(); ++b)
                    if (b != k)
                        groups[b]->update(world, kins[b], model->home());
                // A supply spot holds one part at a time: later parts for the same spot appear once
                // the earlier ones are gone (as if restocked).
                for (std::size_t j = i + 1; j < nParts; ++j)
                {
                    bool free = true;
                    for (std::size_t e = i; e < j && free; ++e)
                        free = (sc.building.parts[e].X_world_start.translation() -
                                sc.building.parts[j].X_world_start.translation())
                                   .norm() > 0.3;
                    world.setBodyEnabled(supplyBodies[j], free);
                }
                const auto rngSeed = static_cast<std::uint64_t>(seed) * 1000003u + i + 1;
                const Outcome out = isolated([&] {
                    Outcome o;
                    std::mt19937_64 rng(rngSeed);
                    const double c0 = processCpuSeconds();
                    const auto t0 = std::chrono::steady_clock::now();
                    const auto kf = solver.solve(p, keyframes::SwitchTimes{{1.0, 2.0, 2.5}}, rng);
                    o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                    o.cpuSeconds = processCpuSeconds() - c0;
                    o.ok = kf.has_value();
                    o.restarts = solver.lastStats().restarts;
                    o.evaluations = solver.lastStats().evaluations;
                    std::snprintf(o.failure.data(), o.failure.size(), "%s", solver.lastStats().failure.c_str());
                    if (kf)
                    {
                        o.dof = static_cast<int>(kf->configurations[0][2].size());
                        for (int d = 0; d < o.dof && d < 16; ++d)
                            o.qRetract[static_cast<std::size_t>(d)] = kf->configurations[0][2][d];
                    }
                    return o;
                });
                ++res.attempts;
                if (!out.ran)
                    ++res.crashes;
                if (std::getenv("STAMP_KF_BENCH_VERBOSE"))
                    std::fprintf(stderr, "%s %s seed %d: %s %.1f ms (cpu %.1f ms), %d restarts, %ld evaluations %s\n",
                                 sc.label.c_str(), part.name.c_str(), seed,
                                 !out.ran ? "CRASH"
                                 : out.ok ? "ok"
                                          : "fail",
                                 1e3 * out.seconds, 1e3 * out.cpuSeconds, out.restarts, out.evaluations,
                                 out.ok ? "" : out.failure.data());
                if (out.ok)
                {
                    ++res.successes;
                    res.times.push_back(out.seconds);
                    res.cpuTimes.push_back(out.cpuSeconds);
                    res.restarts.push_back(out.restarts);
                    res.evaluations.push_back(static_cast<double>(out.evaluations));
                    for (int d = 0; d < out.dof && d < 16; ++d)
                        qPrev[k][d] = out.qRetract[static_cast<std::size_t>(d)];
                }
                // The part ends in the building either way (the building is the scenario, not a plan).
                world.setBodyEnabled(partBody, false);
                world.addBody(placed, "placed_" + part.name, box(part.shape.size), part.X_world_goal);
            }
        }
        return res;
    }

    std::vector<Scenario> scenarios()
    {
        std::vector<Scenario> out;
        const tamp::Building wall = tamp::makeWall();
        out.push_back({"mobile_manipulator / wall", "mobile_manipulator", wall, {at(0, -2.0, 0)}, {}});
        out.push_back({"iiwa_mobile / wall", "iiwa_mobile", wall, {at(0, -2.0, 0)}, {}});
        {
            // The crane never reaches below 1.2 m: the wall on a 1.3 m plinth, the supply on a deck
            // of the same height in front of it, all within the crane's 0.8 .. 4 m radius.
            Scenario c{"tower_crane / raised wall", "tower_crane", wall, {at(0.0, -2.0, 0.0)}, {}};
            const double h = 1.3;
            c.stands.push_back({Eigen::Vector3d(3.4, 0.4, h), at(0, 0, 0.5 * h)});
            c.stands.push_back({Eigen::Vector3d(4.6, 1.6, h), at(0, -3.85, 0.5 * h)});
            for (std::size_t i = 0; i < c.building.parts.size(); ++i)
            {
                // 18 spots on the deck (3 rows of 6), each restocked when emptied; far enough apart
                // that the hook's 0.4 m suction plate clears the neighbours.
                tamp::Part &p = c.building.parts[i];
                p.X_world_goal.translation().z() += h;
                const int spot = static_cast<int>(i % 18);
                p.X_world_start = at(-1.875 + 0.75 * (spot % 6), -3.3 - 0.55 * (spot / 6), h + 0.5 * p.shape.size.z());
            }
            out.push_back(c);
        }
        {
            Scenario pa{"panda / two_arm_stack", "panda", tamp::makeTwoArmStack(), {}, {}};
            for (const Eigen::Vector3d &b : tamp::twoArmBasePositions())
                pa.robotBases.push_back(at(b.x(), b.y(), b.z()));
            out.push_back(pa);
        }
        return out;
    }
}  // namespace

int main(int argc, char **argv)
{
    const int seeds = argc > 1 ? std::atoi(argv[1]) : 3;
    const std::string only = argc > 2 ? argv[2] : "all";
    std::printf(
        "| robot / scenario | solves | success | crashes | median [ms] | p90 [ms] | median CPU [ms] | "
        "p90 CPU [ms] | median restarts | median evaluations |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for (const Scenario &sc : scenarios())
    {
        if (only != "all" && only != sc.robot)
            continue;
        const Result r = run(sc, keyframes::Options{}, seeds);
        std::printf("| %s | %d | %.0f %% | %d | %.1f | %.1f | %.1f | %.1f | %.0f | %.0f |\n", sc.label.c_str(),
                    r.attempts, 100.0 * r.successes / std::max(1, r.attempts), r.crashes, 1e3 * quantile(r.times, 0.5),
                    1e3 * quantile(r.times, 0.9), 1e3 * quantile(r.cpuTimes, 0.5), 1e3 * quantile(r.cpuTimes, 0.9),
                    quantile(r.restarts, 0.5), quantile(r.evaluations, 0.5));
        std::fflush(stdout);
    }
    return 0;
}
