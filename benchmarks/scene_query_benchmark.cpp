// SPDX-License-Identifier: BSD-3-Clause
// scene_query_benchmark: the cost of one space-time collision query against a scene whose robots
// are all planned (tracker issue 25, item 2: "cost per search independent of how many robots are
// already planned").
//
// For each plan.json given (e.g. `stamp plan wall --robots M --seed 1` for several M), the plan's
// robot trajectories and part phases are committed to a scene::Scene (robots, ground, statics and
// parts as the planner builds them; designed contact tolerances are left out, which changes no
// cost), and a fixed seeded set of queries is timed: a robot r drawn uniformly, a time t uniform
// over the plan, and r's own planned configuration at t plus Gaussian noise (sigma 0.05 rad or m
// per joint), i.e. a state a search near that robot's path would check, everything else as
// committed at t; the queries come in batches of 100 for one robot at times within a 2 s window, as
// one search asks them. Each query is Scene::robotInCollisionAt(r, q, t, clearance) as the ST-RRT's
// state validity check asks it.
//
// Printed per plan: robots, queries, CPU time per query (thread CPU clock, best of --repeat runs
// of the whole query set), the other robots kept by the proximity culling per query, and the
// forward kinematics per query: the queried robot, plus each kept robot whose configuration at t
// differs from the one the world last held (a waiting robot is not re-posed), plus the tool pose
// of each part a kept robot carries when that robot was not posed in this query. The last two
// are counted by replaying the scene's rule on the robots robotDistancesAt() reports as kept (the
// same culling), so the counts need nothing but the public Scene API. The same with the culling
// off gives the cost of posing every robot.
//
// Usage: scene_query_benchmark PLAN.json... [--queries N] [--repeat K] [--seed S] [--no-off]
#include <stamp/tamp/PlanIO.h>
#include <stamp/tamp/Problem.h>

#include <stamp/scene/Scene.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <exception>
#include <random>
#include <string>
#include <vector>

namespace
{
    using namespace stamp;

    double threadSeconds()
    {
        timespec ts{};
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
        return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
    }

    /** The planner's world (Planner.cpp buildScene) with the plan committed. */
    std::unique_ptr<scene::Scene> committedScene(const tamp::Problem &problem, const tamp::Plan &plan)
    {
        auto s = std::make_unique<scene::Scene>();
        scene::BodyId ground;
        for (const tamp::RobotSetup &robot : problem.robots)
            s->addRobot(scene::RobotInstance(robot.name, robot.model, robot.X_world_base), robot.initialConfiguration(),
                        robot.endEffectorName());
        if (problem.ground)
        {
            scene::PlacedShape slab;
            slab.shape = scene::Shape::box(Eigen::Vector3d(200.0, 200.0, 0.1));
            slab.X_parent_shape.translation() = Eigen::Vector3d(0.0, 0.0, -0.05);
            ground = s->addStatic("ground", {slab});
        }
        for (const tamp::StaticBody &body : problem.statics)
            s->addStatic(body.name, body.shapes, body.X_world_body);
        for (const tamp::Part &part : problem.building.parts)
        {
            scene::PlacedShape shape;
            shape.shape = part.shape;
            s->addPart(part.name, {shape}, part.X_world_start);
        }
        // Links standing on the floor in the initial configuration touch it by design (as in the
        // planner).
        if (ground.valid())
            for (std::size_t r = 0; r < s->numRobots(); ++r)
                for (scene::BodyId b : s->world().groupBodies(s->robotGroup(r).group()))
                    if (s->world().distance(b, ground).distance < 5e-3)
                        s->world().setAllowedContact(b, ground);
        scene::Timeline &timeline = s->timeline();
        for (std::size_t r = 0; r < plan.robotTrajectories.size(); ++r)
            if (!plan.robotTrajectories[r].times.empty())
                timeline.appendTrajectory(r, plan.robotTrajectories[r]);
        for (std::size_t p = 0; p < plan.partPhases.size(); ++p)
            for (std::size_t k = 1; k < plan.partPhases[p].size(); ++k)
            {
                const scene::PartPhase &phase = plan.partPhases[p][k];
                if (phase.mode == scene::PartPhase::Mode::Carried)
                    timeline.attachPart(p, phase.start, phase.robot, phase.X_ee_part);
                else
                    timeline.placePart(p, phase.start, phase.X_world_part);
            }
        return s;
    }

    struct Query
    {
        std::size_t robot;
        double t;
        Eigen::VectorXd q;
    };

    struct Figures
    {
        double microseconds{0.0};
        double kept{0.0};
        double fk{0.0};
        double hits{0.0};
    };

    Figures measure(scene::Scene &s, const std::vector<Query> &queries, double clearance, bool culling, int repeat)
    {
        s.setProximityCulling(culling);
        s.setTime(0.0);
        Figures f;
        long hits = 0;
        double best = 1e300;
        for (int k = 0; k < repeat; ++k)
        {
            hits = 0;
            const double t0 = threadSeconds();
            for (const Query &query : queries)
                hits += s.robotInCollisionAt(query.robot, query.q, query.t, clearance) ? 1 : 0;
            best = std::min(best, threadSeconds() - t0);
        }
        f.microseconds = 1e6 * best / static_cast<double>(queries.size());
        f.hits = static_cast<double>(hits) / static_cast<double>(queries.size());
        // Counting pass: the kept robots of each query, and the forward kinematics the scene's
        // rule needs for them (see the header).
        s.setTime(0.0);
        const scene::Timeline &timeline = s.timeline();
        std::vector<Eigen::VectorXd> held(s.numRobots());
        for (std::size_t r = 0; r < s.numRobots(); ++r)
            held[r] = timeline.robotConfigurationAt(r, 0.0);
        std::vector<std::size_t> near;
        std::vector<char> posed(s.numRobots());
        Eigen::VectorXd q;
        long kept = 0, fk = 0;
        for (const Query &query : queries)
        {
            s.robotDistancesAt(query.robot, query.q, query.t, clearance, &near);
            kept += static_cast<long>(near.size());
            ++fk;  // the queried robot
            held[query.robot] = query.q;
            std::fill(posed.begin(), posed.end(), 0);
            for (std::size_t k : near)
            {
                timeline.robotConfigurationAt(k, query.t, q);
                if (held[k].size() == q.size() && held[k] == q)
                    continue;
                held[k] = q;
                posed[k] = 1;
                ++fk;
            }
            for (std::size_t p = 0; p < timeline.numParts(); ++p)
            {
                const scene::PartPhase &phase = timeline.partPhaseAt(p, query.t);
                if (phase.mode == scene::PartPhase::Mode::Carried && phase.robot != query.robot &&
                    std::find(near.begin(), near.end(), phase.robot) != near.end() && !posed[phase.robot])
                    ++fk;
            }
        }
        f.kept = static_cast<double>(kept) / static_cast<double>(queries.size());
        f.fk = static_cast<double>(fk) / static_cast<double>(queries.size());
        return f;
    }
}  // namespace

int main(int argc, char **argv)
{
    std::vector<std::string> plans;
    int queriesPerPlan = 20000;
    int repeat = 3;
    unsigned seed = 1;
    bool withOff = true;
    for (int i = 1; i < argc; ++i)
    {
        const std::string arg = argv[i];
        if (arg == "--queries" && i + 1 < argc)
            queriesPerPlan = std::stoi(argv[++i]);
        else if (arg == "--repeat" && i + 1 < argc)
            repeat = std::stoi(argv[++i]);
        else if (arg == "--seed" && i + 1 < argc)
            seed = static_cast<unsigned>(std::stoul(argv[++i]));
        else if (arg == "--no-off")
            withOff = false;
        else if (!arg.empty() && arg[0] == '-')
        {
            std::fprintf(stderr, "scene_query_benchmark: unknown option '%s'\n", arg.c_str());
            return 2;
        }
        else
            plans.push_back(arg);
    }
    if (plans.empty() || queriesPerPlan < 1 || repeat < 1)
    {
        std::fprintf(stderr,
                     "usage: scene_query_benchmark PLAN.json... [--queries N] [--repeat K] [--seed S] [--no-off]\n");
        return 2;
    }
    constexpr double kClearance = 0.0005;  // PlannerOptions::clearance's default
    // Queries come as a search asks them: kBatch for one robot at times within kWindow s.
    constexpr int kBatch = 100;
    constexpr double kWindow = 2.0;
    std::printf("| plan | robots | us / query | kept robots / query | FK / query | in collision |%s\n",
                withOff ? " culling off: us / query, FK / query |" : "");
    std::printf("|---|---:|---:|---:|---:|---:|%s\n", withOff ? "---|" : "");
    try
    {
        for (const std::string &path : plans)
        {
            const tamp::PlanFile file = tamp::readPlanJson(path);
            std::unique_ptr<scene::Scene> s = committedScene(file.problem, file.plan);
            const double end = file.plan.endTime();
            std::mt19937_64 rng(seed);
            std::uniform_int_distribution<std::size_t> pickRobot(0, s->numRobots() - 1);
            std::uniform_real_distribution<double> pickTime(0.0, end);
            std::normal_distribution<double> noise(0.0, 0.05);
            std::vector<Query> queries;
            std::uniform_real_distribution<double> inWindow(0.0, kWindow);
            std::size_t robot = 0;
            double from = 0.0;
            for (int i = 0; i < queriesPerPlan; ++i)
            {
                if (i % kBatch == 0)
                {
                    robot = pickRobot(rng);
                    from = pickTime(rng);
                }
                Query query;
                query.robot = robot;
                query.t = std::min(from + inWindow(rng), end);
                query.q = s->timeline().robotConfigurationAt(query.robot, query.t);
                const scene::RobotModel &model = s->robot(query.robot).model();
                for (Eigen::Index j = 0; j < query.q.size(); ++j)
                    query.q[j] = std::clamp(query.q[j] + noise(rng), model.lowerLimits()[j], model.upperLimits()[j]);
                queries.push_back(std::move(query));
            }
            const Figures on = measure(*s, queries, kClearance, true, repeat);
            std::printf("| %s | %zu | %.2f | %.2f | %.2f | %.3f |", path.c_str(), s->numRobots(), on.microseconds,
                        on.kept, on.fk, on.hits);
            if (withOff)
            {
                const Figures off = measure(*s, queries, kClearance, false, repeat);
                std::printf(" %.2f, %.2f |", off.microseconds, off.fk);
            }
            std::printf("\n");
            std::fflush(stdout);
        }
    }
    catch (const std::exception &e)
    {
        std::fprintf(stderr, "scene_query_benchmark: %s\n", e.what());
        return 2;
    }
    return 0;
}
