// SPDX-License-Identifier: BSD-3-Clause
// Alg. 1 (the decomposition with backtracking) and Alg. 2 (one subproblem) of the paper.
#include <stamp/tamp/Planner.h>

#include "FixedTimeBaseline.h"
#include "FloorMap.h"
#include "GoalRecorder.h"
#include "PlannerSupport.h"
#include "SegmentPlanner.h"
#include "ToolContacts.h"

#include <stamp/tamp/AssemblyGraph.h>
#include <stamp/tamp/BoxGeometry.h>

#include <stamp/keyframes/KeyframeSampler.h>
#include <stamp/scene/Kinematics.h>
#include <stamp/scene/Scene.h>
#include <stamp/scene/ToolLine.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iomanip>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <thread>

namespace stamp::tamp
{
    using keyframes::TaskKind;

    const char *toString(SwitchTiming timing)
    {
        switch (timing)
        {
            case SwitchTiming::Free:
                return "free";
            case SwitchTiming::FixedPeriod:
                return "fixed_period";
        }
        return "?";
    }

    const char *toString(RobotOrder order)
    {
        switch (order)
        {
            case RobotOrder::Availability:
                return "availability";
            case RobotOrder::Arrival:
                return "arrival";
            case RobotOrder::Readiness:
                return "readiness";
        }
        return "?";
    }

    RobotOrder parseRobotOrder(const std::string &name)
    {
        for (const RobotOrder order : {RobotOrder::Availability, RobotOrder::Arrival, RobotOrder::Readiness})
            if (name == toString(order))
                return order;
        throw std::invalid_argument("unknown robot order '" + name + "' (known: availability, arrival, readiness)");
    }

    const char *toString(PlanStatus status)
    {
        switch (status)
        {
            case PlanStatus::Solved:
                return "solved";
            case PlanStatus::Infeasible:
                return "infeasible";
            case PlanStatus::TimeLimit:
                return "time_limit";
            case PlanStatus::Cancelled:
                return "cancelled";
            case PlanStatus::InvalidPlan:
                return "invalid_plan";
        }
        return "?";
    }

    namespace
    {
        using detail::Clock;
        using detail::secondsSince;
        constexpr double kInf = std::numeric_limits<double>::infinity();

        /** s a move may wait, beyond its shortest travel time, for committed motion to pass its
            goal (SegmentGoal::maxHoldWait): a robot waiting to arrive takes no new task. */
        constexpr double kMoveHoldWait = 0.5;
        /** Parking out of the work zone (tracker issue 25; Planner::Impl::parkingConfigurations):
            m a parked base keeps from the starts of parts still on the supply and from the other
            robots' start and rest spots (bases 0.5 m wide), how far from where it is a robot
            looks for a spot and on which grid, how far apart two spots tried are, and how many
            spots a robot is offered when it leaves or is in the way of a goal. */
        constexpr double kSupplyClearance = 0.6;
        constexpr double kRobotSpacing = 0.8;
        constexpr double kParkingReach = 3.0;
        constexpr double kParkingStep = 0.2;
        constexpr double kParkingApart = 0.6;
        constexpr unsigned int kParkingChecks = 12;
        constexpr std::size_t kLeaveSpots = 2;
        constexpr std::size_t kBlockerSpots = 2;
        /** s, the shortest wait worth a drive to a parking spot (Planner::Impl::parkForTheWait),
            and the margin of a wait's hold check past its end (as SegmentPlanner's wait). */
        constexpr double kParkForWaitAtLeast = 4.0;
        constexpr double kWaitMargin = 0.5;
        /** A spot for a long wait (parkForTheWait) also keeps kCorridorClearance m from the
            carry routes still to come, and is looked for within kWaitReach m (beyond the
            supply); kWaitSpots are tried. */
        constexpr double kCorridorClearance = 1.0;
        constexpr double kWaitReach = 5.0;
        constexpr std::size_t kWaitSpots = 4;

        /** Order of planning within one switch time: the give before the take, the take before
            anything that needs the part in the taker's hand. */
        int kindPriority(TaskKind kind)
        {
            switch (kind)
            {
                case TaskKind::Pick:
                    return 0;
                case TaskKind::HandoverGive:
                    return 1;
                case TaskKind::HandoverTake:
                    return 2;
                case TaskKind::Place:
                    return 3;
                case TaskKind::Retract:
                    return 4;
            }
            return 5;
        }

        /** The keyframe solver treats parts as boxes: a cylinder is given as its bounding box. */
        Eigen::Vector3d partBoxSize(const scene::Shape &shape)
        {
            if (shape.type == scene::Shape::Type::Box)
                return shape.size;
            return Eigen::Vector3d(2.0 * shape.radius, 2.0 * shape.radius, shape.length);
        }

    }  // namespace

    struct Planner::Impl
    {
        Problem problem;
        PlannerOptions options;
        std::unique_ptr<AssemblyGraph> graph;

        // ---- per solve ----
        std::unique_ptr<scene::Scene> scene;
        scene::BodyId ground;
        std::unique_ptr<keyframes::OptimizingKeyframeSampler> sampler;
        // Copies of the scene and the threads that query them (PlannerOptions::threads), for the
        // collision checks SegmentPlanner shares out.
        std::vector<std::unique_ptr<scene::Scene>> sceneCopies;
        std::unique_ptr<detail::WorkerPool> workers;
        std::unique_ptr<detail::SegmentPlanner> segments;
        std::vector<scene::Kinematics> lineKinematics;  // per robot, toolLine's workspace
        Clock::time_point started;
        std::clock_t cpuStarted{0};  // the process's CPU time when the solve started (all threads)
        PlanMetrics metrics;
        std::vector<TaskRecord> tasks;
        std::vector<double> placeTime;  // per part, when it was placed (inf: not yet)
        std::uint32_t segmentCounter{0};
        std::vector<InfeasibleChoice> infeasibleLog;
        std::map<std::pair<std::size_t, std::size_t>, bool> placeableAlone;  // canPlaceAlone memo
        // (part, robot): the robot's single choice for the part failed at its keyframes (at some
        // search node); handoversUnlocked: one was added since the main loop last looked.
        std::set<std::pair<std::size_t, std::size_t>> failedAlone;
        bool handoversUnlocked{false};
        // The search node (placement history) whose choices are being tried, and the robots that
        // could not be sent home from where they rest there: every choice at a node starts from
        // the same committed motion, so the move would fail again (measured: wall m = 10 tried
        // one such move for each of 10 choices, 75k iterations, a third of the run).
        std::string currentNode;
        std::set<std::pair<std::string, std::size_t>> unmovableAt;
        // The last goalFreeFrom that found its goal blocked for good: by whom (empty: a placed
        // part or a static body). Cleared at each choice.
        std::optional<std::vector<std::size_t>> goalBlockedBy;
        PlanStatus abortStatus{PlanStatus::Solved};  // TimeLimit / Cancelled once stop() fired
        // Per robot, where its base can drive once the whole building stands (nullopt: not a
        // mobile base); depends on the problem only.
        std::vector<std::optional<detail::FloorMap>> floorMaps;
        std::vector<std::optional<detail::BaseColumn>> columns;  // per robot, see chassisColumn
        std::vector<OrientedBox> staticObstacles;                // boxes inside the statics (floorObstacles)

        Impl(Problem p, PlannerOptions o) : problem(std::move(p)), options(std::move(o))
        {
            problem.validate();
            graph = std::make_unique<AssemblyGraph>(assemblyGraph(problem));
            buildFloorMaps();
        }

        /** Floor-map obstacles of part p at its goal (detail::floorObstacles). */
        void addPartAtGoal(std::size_t p, std::vector<OrientedBox> &obstacles) const
        {
            const Part &part = problem.building.parts[p];
            const std::vector<OrientedBox> inside = detail::floorObstacles(part.shape, part.X_world_goal);
            obstacles.insert(obstacles.end(), inside.begin(), inside.end());
        }

        /** The floor maps of the finished building: every part at its goal, the static bodies
            (boxes and cylinders, seen no larger than they are; other shapes are left out, which
            only makes the map optimistic). */
        void buildFloorMaps()
        {
            staticObstacles.clear();
            for (const StaticBody &body : problem.statics)
                for (const scene::PlacedShape &shape : body.shapes)
                {
                    const std::vector<OrientedBox> inside =
                        detail::floorObstacles(shape.shape, body.X_world_body * shape.X_parent_shape);
                    staticObstacles.insert(staticObstacles.end(), inside.begin(), inside.end());
                }
            std::vector<OrientedBox> obstacles = staticObstacles;
            for (std::size_t p = 0; p < problem.building.parts.size(); ++p)
                addPartAtGoal(p, obstacles);
            columns.clear();
            floorMaps.clear();
            for (const RobotSetup &robot : problem.robots)
            {
                columns.push_back(detail::chassisColumn(*robot.model, robot.X_world_base));
                if (columns.back())
                    floorMaps.emplace_back(detail::FloorMap(obstacles, *columns.back(), homeBases()));
                else
                    floorMaps.emplace_back(std::nullopt);
            }
        }

        std::vector<Eigen::Vector2d> homeBases() const
        {
            std::vector<Eigen::Vector2d> homes;
            for (std::size_t r = 0; r < problem.robots.size(); ++r)
                homes.push_back(basePosition(r, problem.robots[r].initialConfiguration()).head<2>());
            return homes;
        }

        /** Per robot of \a robots with a mobile base, the floor map of the building as it will
            stand once \a part is placed (the parts placed so far, the part, the statics). */
        std::map<std::size_t, detail::FloorMap> floorMapsWith(std::size_t part,
                                                              const std::vector<std::size_t> &robots) const
        {
            std::vector<OrientedBox> obstacles = staticObstacles;
            for (std::size_t p = 0; p < problem.building.parts.size(); ++p)
                if (p == part || std::isfinite(placeTime[p]))
                    addPartAtGoal(p, obstacles);
            std::map<std::size_t, detail::FloorMap> maps;
            for (std::size_t r : robots)
                if (columns[r])
                    maps.emplace(r, detail::FloorMap(obstacles, *columns[r], homeBases()));
            return maps;
        }

        /** Whether robot r's base at q can still drive back to where it started once the whole
            building stands. A robot left resting where it cannot (inside the well's ring) is
            shut in for good when the last gap closes: nothing can send it home then. */
        bool canDriveHomeFrom(std::size_t r, const Eigen::VectorXd &q) const
        {
            return !floorMaps[r] || drivesHome(*floorMaps[r], r, q);
        }

        /** Whether, on \a map, robot r's base at q is connected to where it started. */
        bool drivesHome(const detail::FloorMap &map, std::size_t r, const Eigen::VectorXd &q) const
        {
            return map.connected(basePosition(r, q).head<2>(),
                                 basePosition(r, problem.robots[r].initialConfiguration()).head<2>());
        }

        std::string robotName(std::size_t r) const { return problem.robots[r].name; }
        std::string partName(std::size_t p) const { return problem.building.parts[p].name; }

        bool stop()
        {
            if (abortStatus != PlanStatus::Solved)
                return true;
            if (options.cancel != nullptr && options.cancel->load())
                abortStatus = PlanStatus::Cancelled;
            else if (secondsSince(started) > options.budgets.timeLimit)
                abortStatus = PlanStatus::TimeLimit;
            return abortStatus != PlanStatus::Solved;
        }

        // ---- the world ---------------------------------------------------------------------

        /** The robots, the ground, the static bodies and the parts, each at its start. The
            world's settings (designed contacts, ...) are buildScene's. */
        std::unique_ptr<scene::Scene> makeScene(scene::BodyId &groundBody,
                                                std::vector<scene::BodyId> &staticBodies) const
        {
            auto made = std::make_unique<scene::Scene>();
            for (const RobotSetup &robot : problem.robots)
            {
                scene::RobotInstance instance(robot.name, robot.model, robot.X_world_base);
                made->addRobot(instance, robot.initialConfiguration(), robot.endEffectorName());
            }
            if (problem.ground)
            {
                scene::PlacedShape slab;
                slab.shape = scene::Shape::box(Eigen::Vector3d(200.0, 200.0, 0.1));
                slab.X_parent_shape.translation() = Eigen::Vector3d(0.0, 0.0, -0.05);
                groundBody = made->addStatic("ground", {slab});
            }
            for (const StaticBody &body : problem.statics)
                staticBodies.push_back(made->addStatic(body.name, body.shapes, body.X_world_body));
            // Parts in their true shapes (tracker issue 29): only designed contacts may overlap,
            // by the problem's contact tolerance; every other pair keeps options.search.clearance.
            for (const Part &part : problem.building.parts)
            {
                scene::PlacedShape shape;
                shape.shape = part.shape;
                made->addPart(part.name, {shape}, part.X_world_start);
            }
            return made;
        }

        void buildScene()
        {
            ground = scene::BodyId{};
            std::vector<scene::BodyId> staticBodies;
            scene = makeScene(ground, staticBodies);
            // Designed contacts, each only near its pose (a part may not slide along the ground
            // or brush a neighbour away from where it rests by design).
            std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<scene::ContactPose>> where;
            for (const DesignedContact &d : designedContacts(problem))
            {
                const scene::BodyId other = d.otherPart >= 0    ? scene->partBody(static_cast<std::size_t>(d.otherPart))
                                            : d.staticBody >= 0 ? staticBodies[static_cast<std::size_t>(d.staticBody)]
                                                                : ground;
                if (!other.valid())
                    continue;
                const Part &part = problem.building.parts[d.part];
                scene::ContactPose pose;
                pose.X_world_a = d.where == DesignedContact::Where::Start ? part.X_world_start : part.X_world_goal;
                if (d.otherPart >= 0)
                {
                    pose.withB = true;
                    pose.X_world_b = problem.building.parts[static_cast<std::size_t>(d.otherPart)].X_world_goal;
                }
                where[{scene->partBody(d.part).value, other.value}].push_back(pose);
            }
            for (auto &[pair, poses] : where)
                scene->world().setContactTolerance(scene::BodyId{pair.first}, scene::BodyId{pair.second},
                                                   problem.contactTolerance, std::move(poses),
                                                   problem.designedContactReach, problem.designedContactAngle);
            // Links standing on the floor in the initial configuration (a mobile base, a mast
            // foot) touch the ground by design.
            if (ground.valid())
                for (std::size_t r = 0; r < scene->numRobots(); ++r)
                    for (scene::BodyId b : scene->world().groupBodies(scene->robotGroup(r).group()))
                        if (scene->world().distance(b, ground).distance < 5e-3)
                            scene->world().setAllowedContact(b, ground);
            sampler = std::make_unique<keyframes::OptimizingKeyframeSampler>(options.seed, options.keyframes);
            // One copy of the scene per extra thread; SegmentPlanner brings them up to date.
            const unsigned int threads = resolvedThreads(options.threads);
            sceneCopies.clear();
            std::vector<scene::Scene *> copies;
            for (unsigned int w = 1; w < threads; ++w)
            {
                scene::BodyId copyGround;
                std::vector<scene::BodyId> copyStatics;
                sceneCopies.push_back(makeScene(copyGround, copyStatics));
                copies.push_back(sceneCopies.back().get());
            }
            segments.reset();
            workers = std::make_unique<detail::WorkerPool>(threads);
            segments = std::make_unique<detail::SegmentPlanner>(*scene, options, copies, workers.get());
            lineKinematics.clear();
            for (std::size_t r = 0; r < scene->numRobots(); ++r)
                lineKinematics.push_back(scene->robot(r).makeKinematics());
            placeTime.assign(problem.building.parts.size(), kInf);
        }

        keyframes::RobotSpec robotSpec(std::size_t r, std::vector<TaskKind> taskKinds) const
        {
            keyframes::RobotSpec spec;
            spec.robot = &scene->robot(r);
            spec.endEffector = problem.robots[r].endEffectorName();
            spec.tasks = std::move(taskKinds);
            const scene::Timeline &timeline = scene->timeline();
            spec.q_start = timeline.robotConfigurationAt(r, timeline.plannedUntil(r));
            return spec;
        }

        keyframes::Subproblem makeSubproblem(std::size_t part, const TaskSequence &sequence)
        {
            keyframes::Subproblem sp;
            const Part &p = problem.building.parts[part];
            sp.part.name = p.name;
            sp.part.size = partBoxSize(p.shape);
            sp.part.X_world_part_start = scene->timeline().partPoseAt(part, 0.0);
            sp.part.X_world_part_goal = p.X_world_goal;
            for (const RobotTasks &rt : sequence.robots)
            {
                sp.robots.push_back(robotSpec(rt.robot, rt.tasks));
                sp.world.robotGroups.push_back(&scene->robotGroup(rt.robot));
            }
            sp.world.world = &scene->world();
            sp.world.partBody = scene->partBody(part);
            // The solver poses its own robots and the part in the world after this: the scene must not
            // trust what it last put there for them (the other robots it leaves alone).
            std::vector<std::size_t> moved;
            for (const RobotTasks &rt : sequence.robots)
                moved.push_back(rt.robot);
            const auto prepareAt = [&moved, part](scene::Scene *s) {
                return [s, moved, part](double t) { s->setTimeExcept(t, moved, part); };
            };
            sp.world.prepareAt = prepareAt(scene.get());
            // The copies of the scene evaluate keyframes at once with it (the same answers).
            for (const std::unique_ptr<scene::Scene> &copy : sceneCopies)
            {
                keyframes::WorldView view;
                view.world = &copy->world();
                for (const RobotTasks &rt : sequence.robots)
                    view.robotGroups.push_back(&copy->robotGroup(rt.robot));
                view.partBody = copy->partBody(part);
                view.prepareAt = prepareAt(copy.get());
                sp.parallel.views.push_back(std::move(view));
            }
            if (!sp.parallel.views.empty())
            {
                sp.parallel.sync = [this] {
                    for (const std::unique_ptr<scene::Scene> &copy : sceneCopies)
                        copy->syncFrom(*scene);
                };
                detail::WorkerPool *pool = workers.get();
                sp.parallel.run = [pool](const std::function<void(std::size_t)> &job) {
                    pool->run([&job](unsigned int w) { job(w); });
                };
            }
            return sp;
        }

        // ---- lower bounds (Sec. IV-D.3) -------------------------------------------------------

        std::string reachFailure(std::size_t part, const TaskSequence &sequence)
        {
            const Part &p = problem.building.parts[part];
            const double radius = 0.5 * partBoxSize(p.shape).norm();
            keyframes::KeyframeSolver &solver = sampler->solver();
            const RobotTasks &picker = sequence.robots.front();
            const RobotTasks &placer = sequence.robots.back();
            const bool pickReachable =
                solver.mayReach(robotSpec(picker.robot, picker.tasks), p.X_world_start.translation(), radius);
            const bool placeReachable = pickReachable && solver.mayReach(robotSpec(placer.robot, placer.tasks),
                                                                         p.X_world_goal.translation(), radius);
            scene->invalidatePoses();  // whatever the solver touched, the scene sets again
            if (!pickReachable)
                return robotName(picker.robot) + " cannot reach the part's start";
            if (!placeReachable)
                return robotName(placer.robot) + " cannot reach the part's goal";
            return {};
        }

        /** The lower bound of Sec. IV-D.3 for one robot: is there any placement configuration of
            the part at its goal by robot r (at the time r becomes free)? Memoized per part and
            robot: it decides whether handovers are worth trying for the part at all (with
            failedAlone: the cheap test only shows that the place alone may be possible). */
        bool canPlaceAlone(std::size_t part, std::size_t r)
        {
            const auto key = std::make_pair(part, r);
            auto it = placeableAlone.find(key);
            if (it != placeableAlone.end())
                return it->second;
            TaskSequence single;
            single.robots.push_back({r, {TaskKind::Pick, TaskKind::Place, TaskKind::Retract}});
            keyframes::Subproblem sp = makeSubproblem(part, single);
            const auto t0 = Clock::now();
            const bool ok =
                sampler->solver().placementFeasible(sp, scene->timeline().plannedUntil(r), sampler->rng(), 4);
            scene->invalidatePoses();  // the solver posed robots and the part itself
            metrics.keyframeSeconds += secondsSince(t0);
            placeableAlone.emplace(key, ok);
            return ok;
        }

        // ---- Alg. 2: one subproblem ----------------------------------------------------------

        struct Attempt
        {
            bool ok{false};
            std::string stage;
            std::string reason;
        };

        /** The goal window's lower end for a place: after every placed neighbour that is not
            beside it in the same course (what supports it, and what it would slide under). Bricks
            of one course do not wait for each other: robots lay them side by side at once, and
            goalClearFrom / partRestsClear keep the one placed first clear of the other's motion. */
        double placeNotBefore(std::size_t part) const
        {
            double t = 0.0;
            for (std::size_t n : graph->neighbours(part))
                if (std::isfinite(placeTime[n]) && !graph->isBeside(part, n))
                    t = std::max(t, placeTime[n]);
            return t;
        }

        /** When the slot of \a part closes for good: the first time its placed side neighbours,
            each resting at its goal from its place on, leave it no side to come in from
            (AssemblyGraph::hasOpenSide); infinity when they do not. Its place must come before. */
        double slotClosesAt(std::size_t part) const
        {
            std::vector<std::pair<double, std::size_t>> placedSides;
            for (std::size_t n : graph->sideContacts(part))
                if (std::isfinite(placeTime[n]))
                    placedSides.emplace_back(placeTime[n], n);
            std::sort(placedSides.begin(), placedSides.end());
            std::vector<std::size_t> inPlace;
            for (const auto &[t, n] : placedSides)
            {
                inPlace.push_back(n);
                if (!graph->hasOpenSide(part, inPlace))
                    return t;
            }
            return kInf;
        }

        std::vector<Eigen::Vector3d> workPoints(std::size_t part) const
        {
            const Part &p = problem.building.parts[part];
            return {scene->timeline().partPoseAt(part, 0.0).translation(), p.X_world_goal.translation()};
        }

        /** How high a place from above starts: the part's bottom just over the top of its goal
            slot (its height at the goal + 2 cm), so that the search's approach, which ends there,
            cannot sweep the part through the empty goal slots beside its own (neighbours of one
            course wait for a part that passes through theirs: goalClearFrom). */
        double liftHeight(std::size_t part) const
        {
            const Part &p = problem.building.parts[part];
            return 2.0 * boundingBox(p.shape, p.X_world_goal).worldHalfExtents().z() + 0.02;
        }

        /** The way down of a place from above, from its first configuration to \a place: the tool
            lifted straight up by \a lift (toolLine, orientation kept, 2 cm steps) when the robot
            can; else from the solution's retract configuration (5 cm back along the tool), one
            straight joint move. */
        std::vector<Eigen::VectorXd> descentTo(std::size_t r, const Eigen::VectorXd &place,
                                               const Eigen::VectorXd &retract, double lift)
        {
            const auto up =
                scene::toolLine(lineKinematics[r], scene->endEffector(r), place, Eigen::Vector3d(0.0, 0.0, lift));
            if (!up)
                return {retract, place};
            return {up->rbegin(), up->rend()};
        }

        /** What one subproblem's solve (Alg. 2) carries from switch to switch. */
        struct SubproblemSolve
        {
            keyframes::Subproblem subproblem;
            /** The robots whose floor maps have the part standing (shutIn). */
            std::map<std::size_t, detail::FloorMap> mapsWithPart;
            double placeFrom{0.0};         ///< s, the goal is free for good from then on
            double placeBefore{kInf};      ///< s, the slot closes then (slotClosesAt)
            keyframes::SwitchTimes times;  ///< nominal switch times, moved as switches are reached
            keyframes::FixedKeyframes fixed;
            std::optional<keyframes::Keyframes> handoverKeyframes;  // the solution the give was reached with
            double tHandover{0.0};
            /** Per robot, the keyframes its last reached switch came from: their later switches
                start the next segment's first keyframe solve (a warm start; see KeyframeSolver). */
            std::vector<std::optional<keyframes::Keyframes>> reachedSolution;
        };

        /** Nominal switch times (Sec. IV-B: sampled, then moved by the goal sampler to the times
            the space-time planner asks for) and the planning order of the switches. */
        static constexpr double kMove = 3.0, kRetract = 1.0;
        /** A place is approached from above with a straight move down of this duration (s). */
        static constexpr double kDownMove = 0.5;

        /** The place cannot come before its goal pose is free for good: the robot that placed
            the part below may still be retracting through it, or a robot may rest there. Asks
            robots resting in the way to go home (paper end of VI-A: "re-planned out of the way");
            what moves out later only delays the place. The time from which the goal is free, or
            nothing (with \a attempt's reason) when it is blocked for good. */
        std::optional<double> goalFreeFrom(std::size_t part, const std::vector<std::size_t> &movers, Attempt &attempt)
        {
            const Eigen::Isometry3d &X_goal = problem.building.parts[part].X_world_goal;
            detail::GoalClearance clear = segments->goalClearFrom(part, X_goal, placeNotBefore(part), movers);
            if (!std::isfinite(clear.from))
            {
                for (std::size_t blocker : clear.blockers)
                {
                    const auto key = std::make_pair(currentNode, blocker);
                    if (unmovableAt.count(key) == 0 && !moveOutOfTheWay(blocker, workPoints(part), nullptr))
                        unmovableAt.insert(key);
                }
                clear = segments->goalClearFrom(part, X_goal, placeNotBefore(part), movers);
            }
            if (std::isfinite(clear.from))
                return clear.from;
            goalBlockedBy = clear.blockers;
            std::string names;
            for (std::size_t blocker : clear.blockers)
                names += (names.empty() ? "" : ", ") + robotName(blocker);
            attempt.stage = "placement";
            attempt.reason = "the goal of " + partName(part) + " is blocked for good by " +
                             (names.empty() ? std::string("a placed part or a static body") : names);
            return std::nullopt;
        }

        /** A robot whose subproblem ends where it could not drive home from once the part stands
            (it placed the part that closes a ring from inside) is shut in for good: such keyframes
            are no solution. The reason, or empty. */
        std::string shutInBy(const SubproblemSolve &solve, const TaskSequence &sequence, const keyframes::Keyframes &kf)
        {
            for (std::size_t k = 0; k < sequence.robots.size(); ++k)
            {
                const std::size_t robot = sequence.robots[k].robot;
                const auto map = solve.mapsWithPart.find(robot);
                if (map == solve.mapsWithPart.end() || kf.configurations[k].empty())
                    continue;
                if (!drivesHome(map->second, robot, kf.configurations[k].back()))
                    return robotName(robot) + " would end its tasks shut in by the building";
            }
            return std::string();
        }

        /** Nominal switch times: each task kMove (a retract kRetract) after the previous one, a
            place not before the goal is free, a give not before the taker can be there; a
            handover's give and take share a time. */
        keyframes::SwitchTimes nominalSwitchTimes(const TaskSequence &sequence, double placeFrom) const
        {
            const scene::Timeline &timeline = scene->timeline();
            const std::size_t n = sequence.robots.size();
            keyframes::SwitchTimes times(n);
            double handoverTime = 0.0;
            for (std::size_t i = 0; i < n; ++i)
            {
                double t = timeline.plannedUntil(sequence.robots[i].robot);
                for (TaskKind kind : sequence.robots[i].tasks)
                {
                    if (kind == TaskKind::HandoverTake)
                        t = std::max(t + kMove, handoverTime);
                    else
                        t += kind == TaskKind::Retract ? kRetract : kMove;
                    if (kind == TaskKind::Place)
                        t = std::max(t, placeFrom + kMove);
                    if (kind == TaskKind::HandoverGive && i + 1 < n)
                        t = std::max(t, timeline.plannedUntil(sequence.robots[i + 1].robot) + kMove);
                    if (kind == TaskKind::HandoverGive)
                        handoverTime = t;
                    times[i].push_back(t);
                }
            }
            // A taker's take must equal its giver's give: propagate after the loop.
            for (std::size_t i = 0; i + 1 < n; ++i)
            {
                const double tGive = times[i][1];
                const double shift = tGive - times[i + 1][0];
                for (double &t : times[i + 1])
                    t += shift;
            }
            return times;
        }

        /** Planning order of the switches (robot in the sequence, task): by nominal time, a give
            before its take. */
        static std::vector<std::pair<std::size_t, std::size_t>> switchOrder(const TaskSequence &sequence,
                                                                            const keyframes::SwitchTimes &times)
        {
            std::vector<std::pair<std::size_t, std::size_t>> order;
            for (std::size_t i = 0; i < sequence.robots.size(); ++i)
                for (std::size_t j = 0; j < sequence.robots[i].tasks.size(); ++j)
                    order.emplace_back(i, j);
            std::stable_sort(order.begin(), order.end(), [&](const auto &a, const auto &b) {
                const double ta = times[a.first][a.second], tb = times[b.first][b.second];
                if (std::abs(ta - tb) > 1e-9)
                    return ta < tb;
                return kindPriority(sequence.robots[a.first].tasks[a.second]) <
                       kindPriority(sequence.robots[b.first].tasks[b.second]);
            });
            return order;
        }

        Attempt solveSubproblem(std::size_t part, const TaskSequence &sequence)
        {
            Attempt attempt;
            const std::size_t tasksBefore = tasks.size();
            detail::ToolContacts toolContacts(*scene, part, sequence, problem.contactTolerance,
                                              problem.designedContactReach, problem.designedContactAngle);
            // This subproblem's switches planned so far.
            const auto tasksSoFar = [this, tasksBefore] {
                return std::vector<TaskRecord>(tasks.begin() + static_cast<std::ptrdiff_t>(tasksBefore), tasks.end());
            };
            SubproblemSolve solve;
            solve.subproblem = makeSubproblem(part, sequence);
            const std::size_t n = sequence.robots.size();

            std::vector<std::size_t> movers;
            for (const RobotTasks &rt : sequence.robots)
                movers.push_back(rt.robot);
            const std::optional<double> placeFrom = goalFreeFrom(part, movers, attempt);
            if (!placeFrom)
                return attempt;
            solve.placeFrom = *placeFrom;
            solve.placeBefore = slotClosesAt(part);
            if (solve.placeFrom >= solve.placeBefore)
            {
                // No search can help: the part would have to pass through a laid neighbour.
                attempt.stage = "placement";
                attempt.reason = "the slot of " + partName(part) +
                                 " is closed by its neighbours from t = " + std::to_string(solve.placeBefore) +
                                 ", before its goal is free (t = " + std::to_string(solve.placeFrom) + ")";
                return attempt;
            }
            solve.mapsWithPart = floorMapsWith(part, movers);
            solve.times = nominalSwitchTimes(sequence, solve.placeFrom);
            const std::vector<std::pair<std::size_t, std::size_t>> order = switchOrder(sequence, solve.times);
            solve.fixed.configurations.assign(n, {});
            solve.fixed.grasps.assign(n, std::nullopt);
            solve.reachedSolution.assign(n, std::nullopt);
            for (const auto &[i, j] : order)
            {
                if (stop())
                {
                    attempt.stage = "stopped";
                    return attempt;
                }
                toolContacts.allowOnlyOwn(sequence.robots[i].robot, tasksSoFar());
                if (!planSwitch(part, sequence, i, j, solve, attempt))
                    return attempt;
            }
            attempt.ok = true;
            toolContacts.keep(tasksSoFar());
            return attempt;
        }

        /** A take's goal: the give fixed the handover, so arrive at the taker's keyframe of the
            same solution (Eq. 4 solved both jointly), at the give or any time later until the
            giver's hold is run into. False (with \a attempt's reason) when that is before the
            window opens. */
        bool takeGoal(std::size_t part, const TaskSequence &sequence, std::size_t i, std::size_t j,
                      const SubproblemSolve &solve, detail::SegmentGoal &goal, Attempt &attempt)
        {
            const scene::Timeline &timeline = scene->timeline();
            if (!solve.handoverKeyframes)
                throw std::logic_error("take planned before its give");
            // The giver holds the part still from the give on (its timeline keeps its last
            // configuration), so the take may come at the give or any time later.
            goal.configuration = solve.handoverKeyframes->configurations[i][j];
            goal.tLo = std::max(solve.tHandover, goal.tLo);
            // Until then the giver holds still with the part, where motion committed earlier for
            // later times may pass (its give was planned with checkHold off): the first time that
            // hold is run into bounds the take.
            const std::size_t giver = sequence.robots[i - 1].robot;
            const double tGiven = timeline.plannedUntil(giver);
            const double tRunInto =
                segments->holdClearUntil(giver, timeline.robotConfigurationAt(giver, tGiven), tGiven, kInf);
            goal.tHi = tRunInto - segments->gridStep();
            if (goal.tHi >= goal.tLo)
                return true;
            attempt.stage = "path";
            attempt.reason = robotName(giver) + " holding " + partName(part) +
                             " for the take would be run into at t = " + std::to_string(tRunInto);
            return false;
        }

        /** Any other switch's goal: keyframes from the goal sampler (Alg. 3's time-conditioned
            goal, Eq. 4 solved at the times the search asks for), recorded so that the reached
            configuration's solution is known. */
        void sampledGoal(const TaskSequence &sequence, std::size_t i, std::size_t j, double tStart,
                         SubproblemSolve &solve, detail::SegmentGoal &goal, detail::GoalRecorder &recorder)
        {
            const scene::Timeline &timeline = scene->timeline();
            const TaskKind kind = sequence.robots[i].tasks[j];
            if (kind == TaskKind::Place)
            {
                goal.tLo = std::max(goal.tLo, solve.placeFrom + 1e-3);
                goal.tHi = std::min(goal.tHi, solve.placeBefore - 1e-3);
            }
            // A part whose place must wait is not picked long before: a robot carrying it about
            // is a bigger obstacle, and waiting (SegmentPlanner) is easier where the robot stands
            // idle than at the supply among other picks.
            const auto &robotTasks = sequence.robots[i].tasks;
            if (kind == TaskKind::Pick && j + 1 < robotTasks.size() && robotTasks[j + 1] == TaskKind::Place)
                goal.tLo = std::max(goal.tLo, solve.placeFrom - 2.0 * kMove);
            recorder.state = std::make_shared<keyframes::GoalSamplerState>();
            recorder.state->warmStart = solve.reachedSolution[i];
            recorder.inner =
                keyframes::makeGoalSampler(*sampler, solve.subproblem, solve.fixed, solve.times, i, recorder.state);
            recorder.maxSolves = options.budgets.goalSolvesPerSegment;
            recorder.maxFailures = options.budgets.goalFailuresPerSegment;
            recorder.keyframeSeconds = &metrics.keyframeSeconds;
            recorder.keyframeSolves = &metrics.keyframeSolves;
            recorder.solverFailure = [this] { return sampler->solver().lastStats().failure; };
            recorder.afterSolve = [this] { scene->invalidatePoses(); };
            recorder.veto = [this, &solve, &sequence](const keyframes::Keyframes &kf) {
                return shutInBy(solve, sequence, kf);
            };
            if (kind == TaskKind::HandoverGive)
            {
                // The taker must be able to reach its take configuration by then.
                const std::size_t taker = sequence.robots[i + 1].robot;
                const double tTaker = timeline.plannedUntil(taker);
                const Eigen::VectorXd qTaker = timeline.robotConfigurationAt(taker, tTaker);
                recorder.readyFrom = [this, taker, tTaker, qTaker, i](const keyframes::Keyframes &kf) {
                    return tTaker + 1.2 * segments->minTravelTime(taker, qTaker, kf.configurations[i + 1][0]) + 0.5;
                };
                recorder.latest = tStart + options.search.segmentHorizon;
                goal.retimable = false;
            }
            goal.sampler = [&recorder](double t) { return recorder(t); };
        }

        /** The straight move down of a place from above appended to \a segment (kDownMove long,
            or longer where the joints need it; exactly that long for the fixed-time baseline,
            whose place is on its grid). False (with \a attempt's reason) when it is blocked. */
        bool appendDescent(std::size_t r, const std::vector<std::vector<Eigen::VectorXd>> &descents,
                           detail::SegmentResult &segment, Attempt &attempt)
        {
            const bool exactDuration = options.timing == SwitchTiming::FixedPeriod;
            const Eigen::VectorXd above = segment.trajectory.positions.back();
            const std::vector<Eigen::VectorXd> *descent = nullptr;
            for (const auto &candidate : descents)
                if ((candidate.front() - above).cwiseAbs().maxCoeff() < 1e-9)
                    descent = &candidate;
            if (descent == nullptr)
                throw std::logic_error("the approach ended at a configuration no keyframe solve produced");
            // kDownMove split evenly over the waypoints (they are evenly spaced along the line);
            // a piece the joints cannot do in its share gets 1.5x its minimum.
            const double tAbove = segment.trajectory.times.back();
            const double share = kDownMove / static_cast<double>(descent->size() - 1);
            scene::Trajectory down;
            down.times = {tAbove};
            down.positions = {above};
            bool tooFast = false;
            for (std::size_t k = 1; k < descent->size(); ++k)
            {
                const double needed = 1.5 * segments->minTravelTime(r, (*descent)[k - 1], (*descent)[k]);
                tooFast = tooFast || needed > share;
                down.times.push_back(down.times.back() + (exactDuration ? share : std::max(share, needed)));
                down.positions.push_back((*descent)[k]);
            }
            std::string why;
            if ((exactDuration && tooFast) || !segments->trajectoryValid(r, down, &why, false))
            {
                attempt.stage = "path";
                attempt.reason = robotName(r) + " to place: the straight move down from above is blocked" +
                                 (why.empty() ? std::string() : " (" + why + ")");
                return false;
            }
            segment.trajectory.times.insert(segment.trajectory.times.end(), down.times.begin() + 1, down.times.end());
            segment.trajectory.positions.insert(segment.trajectory.positions.end(), down.positions.begin() + 1,
                                                down.positions.end());
            return true;
        }

        /** The segment search of one switch: Alg. 3 with an unknown arrival time, or the
            fixed-time baseline's grid times (FixedTimeBaseline.h). */
        detail::SegmentResult searchSegment(std::size_t r, const Eigen::VectorXd &qStart, double tStart,
                                            const detail::SegmentGoal &goal, bool take, bool fromAbove,
                                            const SubproblemSolve &solve, std::size_t i, detail::GoalRecorder &recorder)
        {
            const auto search = [&](const detail::SegmentGoal &segmentGoal) {
                detail::SegmentResult planned =
                    segments->plan(r, qStart, tStart, segmentGoal, nextSeed(), metrics.keyframeSeconds,
                                   [this, &recorder] { return stop() || recorder.exhausted(); });
                metrics.pathPlanningSeconds += planned.stats.pathSeconds;
                metrics.postprocessSeconds += planned.stats.postSeconds;
                metrics.plannerIterations += planned.stats.iterations;
                return planned;
            };
            if (options.timing != SwitchTiming::FixedPeriod)
                return search(goal);
            detail::GridSwitch when;
            const double down = fromAbove ? kDownMove : 0.0;
            when.earliest = std::max(goal.tLo, tStart) + down;
            when.latest = goal.tHi;
            when.sharedSwitch = take ? solve.tHandover : -kInf;
            when.segmentStart = tStart;
            when.arrivalLead = down;
            // A third of the segment budget per grid time, as the free method's searches get a
            // quarter, a quarter and a half: the baseline's budget per grid time is what it was
            // when segments had 20000 split six ways.
            when.iterationBudget = std::max(100u, options.budgets.segmentIterations / 3);
            const auto renewKeyframes = [&recorder, &solve, i] {
                if (!recorder.state)
                    return;
                recorder.newBudget();
                recorder.state->warmStart = solve.reachedSolution[i];
            };
            return detail::planOnPeriodGrid(detail::PeriodGrid{options.fixedPeriod}, goal, when, renewKeyframes,
                                            search);
        }

        /** Commits a reached switch to the timeline (Eq. 2) with the part's phase change: a pick
            or take attaches it (a take ends the giver's hold), a place releases it. False (with
            \a attempt's reason) when the result is in the way of motion committed earlier. */
        bool commitSwitch(std::size_t part, const TaskSequence &sequence, std::size_t i, TaskKind kind,
                          const detail::SegmentResult &segment, Attempt &attempt)
        {
            const std::size_t r = sequence.robots[i].robot;
            const double tEnd = segment.trajectory.times.back();
            const Eigen::VectorXd qEnd = segment.trajectory.positions.back();
            scene::Timeline &tl = scene->timeline();
            tl.appendTrajectory(r, segment.trajectory);
            switch (kind)
            {
                case TaskKind::Pick:
                case TaskKind::HandoverTake:
                {
                    // The grasp as it is: X_tool_part from the actual tool pose and the part's
                    // pose at that moment, so the part does not jump when it is attached.
                    const Eigen::Isometry3d X_world_part = tl.partPoseAt(part, tEnd);
                    const Eigen::Isometry3d X_ee_part = scene->toolPose(r, qEnd).inverse() * X_world_part;
                    if (kind == TaskKind::HandoverTake &&
                        !endGiversHold(part, sequence.robots[i - 1].robot, tEnd, attempt))
                        return false;
                    tl.attachPart(part, tEnd, r, X_ee_part);
                    return true;
                }
                case TaskKind::Place:
                    tl.releasePart(part, tEnd);
                    placeTime[part] = tEnd;
                    if (!segments->partRestsClear(part, tEnd))
                    {
                        attempt.stage = "path";
                        attempt.reason = partName(part) + " placed at t = " + std::to_string(tEnd) +
                                         " would be in the way of motion planned earlier for a later time";
                        return false;
                    }
                    return true;
                case TaskKind::HandoverGive:
                case TaskKind::Retract:
                    return true;
            }
            return true;
        }

        /** The giver held still until the take at \a tEnd: it lets go then. */
        bool endGiversHold(std::size_t part, std::size_t giver, double tEnd, Attempt &attempt)
        {
            scene::Timeline &tl = scene->timeline();
            const double tGiven = tl.plannedUntil(giver);
            if (tGiven < tEnd)
            {
                // The take's window kept the hold clear on the validator's grid; the dense check
                // makes sure between its points too.
                const Eigen::VectorXd qGiven = tl.robotConfigurationAt(giver, tGiven);
                scene::Trajectory hold;
                hold.times = {tGiven, tEnd};
                hold.positions = {qGiven, qGiven};
                std::string why;
                if (!segments->trajectoryValid(giver, hold, &why, false))
                {
                    attempt.stage = "path";
                    attempt.reason = robotName(giver) + " holding " + partName(part) + " until the take: " + why;
                    return false;
                }
                tl.appendWait(giver, tEnd);
            }
            for (TaskRecord &t : tasks)
                if (t.part == part && t.robot == giver && t.kind == TaskKind::HandoverGive)
                    t.end = tEnd;
            return true;
        }

        /** Fixes the reached keyframe (Sec. IV-C: later switches are solved given it) and moves
            the robot's later nominal switches with the actual time \a tEnd. */
        void fixReachedSwitch(std::size_t part, std::size_t i, std::size_t j, TaskKind kind, double tEnd,
                              const Eigen::VectorXd &qEnd, const keyframes::Keyframes &reached, SubproblemSolve &solve)
        {
            const scene::Timeline &tl = scene->timeline();
            keyframes::FixedKeyframes &fixed = solve.fixed;
            keyframes::SwitchTimes &times = solve.times;
            const std::size_t n = fixed.configurations.size();
            fixed.configurations[i].push_back(qEnd);
            if (kind == TaskKind::Pick || kind == TaskKind::HandoverTake)
            {
                // The grasp as reached, not as optimized: the place is then solved for the grasp
                // the part really has, so the pick's residual does not add to the place's (the
                // part ends within one keyframe tolerance of its goal).
                fixed.grasps[i] = reached.grasps[i];
                fixed.grasps[i]->X_part_tool = tl.partPhaseAt(part, tEnd).X_ee_part.inverse();
            }
            if (kind == TaskKind::HandoverGive)
            {
                solve.handoverKeyframes = reached;
                solve.tHandover = tEnd;
                fixed.X_world_part_handover = reached.X_world_part_handover;
                // The taker's grasp comes from the same solution.
                fixed.grasps[i + 1] = reached.grasps[i + 1];
            }
            if (kind == TaskKind::HandoverTake)
                fixed.X_world_part_handover = solve.handoverKeyframes->X_world_part_handover;
            const double shift = tEnd - times[i][j];
            for (std::size_t k = j; k < times[i].size(); ++k)
                times[i][k] += shift;
            if (kind == TaskKind::HandoverTake)
            {
                // The give happened when the taker took the part: same time for both (Eq. 4).
                const double giverShift = tEnd - times[i - 1][1];
                for (std::size_t k = 1; k < times[i - 1].size(); ++k)
                    times[i - 1][k] += giverShift;
            }
            // A give and its take stay at one time: move an unreached take (and the taker's
            // later switches) with its give.
            for (std::size_t g = 0; g + 1 < n; ++g)
            {
                if (!fixed.configurations[g + 1].empty())
                    continue;
                const double takerShift = times[g][1] - times[g + 1][0];
                for (double &t : times[g + 1])
                    t += takerShift;
            }
        }

        /** One switch of the subproblem (task j of the i-th robot of the sequence): its goal,
            the segment search to it, the way down of a place from above, the commit and the
            reached keyframe fixed. False (with \a attempt's reason) when it fails. */
        bool planSwitch(std::size_t part, const TaskSequence &sequence, std::size_t i, std::size_t j,
                        SubproblemSolve &solve, Attempt &attempt)
        {
            const scene::Timeline &timeline = scene->timeline();
            const std::size_t r = sequence.robots[i].robot;
            const TaskKind kind = sequence.robots[i].tasks[j];
            const double tStart = timeline.plannedUntil(r);

            detail::SegmentGoal goal;
            goal.workPoints = workPoints(part);
            goal.tLo = tStart;
            goal.tHi = kInf;
            // The robot moves on from every switch but its last one right away; where it ends up
            // after the subproblem is checked by tryChoice (after the leave move).
            goal.checkHold = false;
            detail::GoalRecorder recorder;
            if (kind == TaskKind::HandoverTake)
            {
                if (!takeGoal(part, sequence, i, j, solve, goal, attempt))
                    return false;
            }
            else
                sampledGoal(sequence, i, j, tStart, solve, goal, recorder);
            if (kind == TaskKind::Pick || kind == TaskKind::HandoverTake || kind == TaskKind::Retract)
                goal.freeTool = detail::FreeTool{part, kind != TaskKind::Retract, problem.contactTolerance,
                                                 problem.designedContactReach, problem.designedContactAngle};
            if (goal.tHi < goal.tLo)
            {
                attempt.stage = "placement";
                attempt.reason = robotName(r) + " to " + keyframes::toString(kind) + ": the slot of " + partName(part) +
                                 " closes at t = " + std::to_string(solve.placeBefore) +
                                 ", before the robot can be there";
                return false;
            }
            // A place is approached from above, as bricks are laid: the search goes to the
            // solution's retract configuration (the tool kDownMove s of travel above the place,
            // the same grasp), then a straight move down ends at the place. Carried parts then
            // stay out of the empty goal slots beside their own, where they would block
            // neighbours' places until they have passed.
            const auto &tasksOfRobot = sequence.robots[i].tasks;
            const bool fromAbove = options.search.placeFromAbove && kind == TaskKind::Place &&
                                   j + 1 < tasksOfRobot.size() && tasksOfRobot[j + 1] == TaskKind::Retract;
            // Per approach configuration the search may end at: the way down to the place (from
            // it to the place keyframe).
            std::vector<std::vector<Eigen::VectorXd>> descents;
            if (fromAbove)
            {
                goal.tLo = std::max(tStart, goal.tLo - kDownMove);
                const double lift = liftHeight(part);
                goal.sampler = [this, &recorder, &descents, i, j, r, lift](double t) -> std::optional<Eigen::VectorXd> {
                    const std::optional<Eigen::VectorXd> place = recorder(t + kDownMove);
                    if (!place)
                        return std::nullopt;
                    const keyframes::Keyframes *kf = recorder.keyframesFor(*place);
                    if (kf == nullptr || kf->configurations[i].size() <= j + 1)
                        return std::nullopt;
                    descents.push_back(descentTo(r, *place, kf->configurations[i][j + 1], lift));
                    return descents.back().front();
                };
            }

            if (kind == TaskKind::Pick)
                parkForTheWait(r, part, goal);
            const double tSearch = timeline.plannedUntil(r);
            const Eigen::VectorXd qSearch = timeline.robotConfigurationAt(r, tSearch);
            detail::SegmentResult segment =
                searchSegment(r, qSearch, tSearch, goal, kind == TaskKind::HandoverTake, fromAbove, solve, i, recorder);
            if (!segment.ok)
            {
                attempt.stage = recorder.exhausted() ? "keyframes" : "path";
                attempt.reason = robotName(r) + " to " + keyframes::toString(kind) + ": " +
                                 (recorder.exhausted() ? recorder.lastFailure : segment.failure);
                return false;
            }
            if (fromAbove && !appendDescent(r, descents, segment, attempt))
                return false;

            const double tEnd = segment.trajectory.times.back();
            const Eigen::VectorXd qEnd = segment.trajectory.positions.back();
            const keyframes::Keyframes *reached = nullptr;
            if (kind == TaskKind::HandoverTake)
                reached = &*solve.handoverKeyframes;
            else
            {
                reached = recorder.keyframesFor(qEnd);
                if (reached == nullptr)
                    throw std::logic_error("the segment ended at a configuration no keyframe solve produced");
            }
            solve.reachedSolution[i] = *reached;

            if (!commitSwitch(part, sequence, i, kind, segment, attempt))
                return false;
            TaskRecord record;
            record.part = part;
            record.robot = r;
            record.kind = kind;
            record.start = tStart;
            record.end = tEnd;
            tasks.push_back(record);
            fixReachedSwitch(part, i, j, kind, tEnd, qEnd, *reached, solve);
            return true;
        }

        /** A pick whose window opens long after the robot is free (its place waits for the parts
            below) means waiting, and SegmentPlanner waits where the robot rests, then searches
            the last waitLead seconds. When other motion passes where it rests before then (a
            spot on the ring between building and supply, with many robots), the search would
            have to cover the whole wait among moving robots: its path dawdles through the work
            zone for tens of seconds, in everyone's way (wall m = 20 seed 1, de3b425: the picks
            of the top courses spent 50 s each on the move). The robot drives to a parking spot
            where it can wait first (tracker issue 25). Whether it moved. */
        bool parkForTheWait(std::size_t r, std::size_t part, const detail::SegmentGoal &goal)
        {
            const double lead = options.search.waitLead;
            const scene::Timeline &timeline = scene->timeline();
            const double tStart = timeline.plannedUntil(r);
            const double tLead = goal.tLo - lead;
            if (lead <= 0.0 || options.parking.leaveDistance <= 0.0 || tLead - tStart < kParkForWaitAtLeast)
                return false;
            const Eigen::VectorXd qStart = timeline.robotConfigurationAt(r, tStart);
            const auto canWaitAt = [&](const Eigen::VectorXd &q, double tFrom) {
                return segments->holdClearUntil(r, q, tFrom, tLead + kWaitMargin) - kWaitMargin >= tLead;
            };
            if (canWaitAt(qStart, tStart))
                return false;
            for (const Eigen::VectorXd &q : parkingConfigurations(r, qStart, kWaitSpots, kWaitReach, part))
            {
                const double tThere = tStart + segments->minTravelTime(r, qStart, q);
                if (tLead - tThere < kParkForWaitAtLeast || !canWaitAt(q, tThere))
                    continue;
                const scene::TimelineCheckpoint checkpoint = scene->timeline().checkpoint();
                if (!moveRobot(r, q, workPoints(part)))
                    continue;
                if (tLead - timeline.plannedUntil(r) >= 1.0)
                    return true;
                scene->timeline().rollback(checkpoint);
            }
            return false;
        }

        /** Where the timeline stands: per robot its number of waypoints, per part its number of
            phases (see newSampleTimesClear). */
        struct TimelineExtent
        {
            std::vector<std::size_t> knots;
            std::vector<std::size_t> phases;
        };

        TimelineExtent timelineExtent() const
        {
            const scene::Timeline &timeline = scene->timeline();
            TimelineExtent extent;
            for (std::size_t k = 0; k < timeline.numRobots(); ++k)
                extent.knots.push_back(timeline.robotTimes(k).size());
            for (std::size_t p = 0; p < timeline.numParts(); ++p)
                extent.phases.push_back(timeline.partPhases(p).size());
            return extent;
        }

        /** The validator samples every pair of bodies at every waypoint and phase start: the
            ones committed since \a before must not catch two other robots (or a robot and a
            part) touching between the samples their own checks took (SegmentPlanner::
            sceneClearAt). Measured: wall m = 10 plans failed validation by a 0.8 mm graze of two
            bases at a third robot's waypoint. */
        bool newSampleTimesClear(const TimelineExtent &before, std::string *why)
        {
            const scene::Timeline &timeline = scene->timeline();
            std::vector<double> times;
            for (std::size_t k = 0; k < timeline.numRobots(); ++k)
            {
                const std::vector<double> &knots = timeline.robotTimes(k);
                const std::size_t from = k < before.knots.size() ? std::min(before.knots[k], knots.size()) : 0;
                times.insert(times.end(), knots.begin() + static_cast<std::ptrdiff_t>(from), knots.end());
            }
            for (std::size_t p = 0; p < timeline.numParts(); ++p)
            {
                const std::vector<scene::PartPhase> &phases = timeline.partPhases(p);
                for (std::size_t i = p < before.phases.size() ? before.phases[p] : 0; i < phases.size(); ++i)
                    times.push_back(phases[i].start);
            }
            std::sort(times.begin(), times.end());
            times.erase(std::unique(times.begin(), times.end()), times.end());
            return segments->sceneClearAt(times, why);
        }

        /** What a parking spot of robot r keeps clear of now: the goals of the parts not placed
            yet (by parking.clearRadius, the radius clearGoals sends robots away from), their
            starts on the supply, and the other robots' start and rest spots; with \a
            offCorridorsBut also the carry routes of those parts but that one (a long wait). */
        detail::ParkingRules parkingRules(std::size_t r,
                                          std::optional<std::size_t> offCorridorsBut = std::nullopt) const
        {
            const scene::Timeline &timeline = scene->timeline();
            detail::ParkingRules rules;
            rules.goalClearance = options.parking.clearRadius;
            rules.supplyClearance = kSupplyClearance;
            rules.robotSpacing = kRobotSpacing;
            for (std::size_t p = 0; p < problem.building.parts.size(); ++p)
            {
                if (std::isfinite(placeTime[p]))
                    continue;
                rules.goals.push_back(problem.building.parts[p].X_world_goal.translation().head<2>());
                rules.supply.push_back(timeline.partPoseAt(p, 0.0).translation().head<2>());
                if (offCorridorsBut && p != *offCorridorsBut)
                    rules.corridors.emplace_back(rules.supply.back(), rules.goals.back());
            }
            if (offCorridorsBut)
                rules.corridorClearance = kCorridorClearance;
            for (std::size_t k = 0; k < problem.robots.size(); ++k)
            {
                if (k == r)
                    continue;
                rules.robots.push_back(basePosition(k, problem.robots[k].initialConfiguration()).head<2>());
                rules.robots.push_back(
                    basePosition(k, timeline.robotConfigurationAt(k, timeline.plannedUntil(k))).head<2>());
            }
            return rules;
        }

        /** Up to \a count configurations where robot r (a mobile base) may wait out of the work
            zone (tracker issue 25): the base on a parkingSpots spot, nearest to where it is
            first, the arm folded to home, the yaw kept; each one a place it can still drive
            home from once the building stands, clear of everything committed (restsClear), and
            kParkingApart from the ones before it (when a move to one fails, one right beside it
            would too). Empty for a fixed base. */
        std::vector<Eigen::VectorXd> parkingConfigurations(std::size_t r, const Eigen::VectorXd &qFrom,
                                                           std::size_t count, double reach = kParkingReach,
                                                           std::optional<std::size_t> offCorridorsBut = std::nullopt)
        {
            const scene::RobotModel &model = scene->robot(r).model();
            const detail::BaseJoints base = detail::baseJoints(model);
            std::vector<Eigen::VectorXd> found;
            if (!base.mobile() || count == 0)
                return found;
            const Eigen::Isometry3d &X_world_base = problem.robots[r].X_world_base;
            const Eigen::Vector2d from = basePosition(r, qFrom).head<2>();
            std::vector<Eigen::Vector2d> taken;
            unsigned int checked = 0;
            for (const Eigen::Vector2d &spot :
                 detail::parkingSpots(from, parkingRules(r, offCorridorsBut), reach, kParkingStep))
            {
                if (found.size() >= count || checked >= kParkingChecks)
                    break;
                if (std::any_of(taken.begin(), taken.end(),
                                [&](const Eigen::Vector2d &t) { return (t - spot).norm() < kParkingApart; }))
                    continue;
                const Eigen::Vector3d local =
                    X_world_base.inverse() * Eigen::Vector3d(spot.x(), spot.y(), X_world_base.translation().z());
                Eigen::VectorXd q = model.home();
                q[base.x] = local.x();
                q[base.y] = local.y();
                if (base.yaw >= 0)
                    q[base.yaw] = qFrom[base.yaw];
                const Eigen::VectorXd clamped = model.clampToLimits(q);
                if ((clamped - q).cwiseAbs().maxCoeff() > 1e-9 || !canDriveHomeFrom(r, q))
                    continue;
                ++checked;
                if (!segments->restsClear(r, q))
                    continue;
                taken.push_back(spot);
                found.push_back(q);
            }
            return found;
        }

        /** After its tasks a robot gets out of the way (paper end of VI-A), so it does not stand
            where later picks and places happen (tracker issue 25): a mobile base backs off from
            the part by leaveDistance with the arm folded when that spot keeps the parking rules
            (parkingRules), else goes back to where it started when that spot keeps them, else
            drives to the nearest parking spots out of the work zone (parkingConfigurations),
            else goes back to where it started all the same. Best effort: false when no move
            was planned. */
        bool leave(std::size_t r, std::size_t part)
        {
            if (options.parking.leaveDistance <= 0.0)
                return false;
            const scene::RobotModel &model = scene->robot(r).model();
            const scene::Timeline &timeline = scene->timeline();
            const double tStart = timeline.plannedUntil(r);
            const Eigen::VectorXd qStart = timeline.robotConfigurationAt(r, tStart);
            std::vector<Eigen::VectorXd> candidates;
            const detail::BaseJoints base = detail::baseJoints(model);
            if (base.mobile())
            {
                // Back off horizontally, away from the part's goal, in the base frame.
                Eigen::VectorXd qBack = model.home();
                const Eigen::Vector3d goalInBase =
                    scene->robot(r).basePose().inverse() * problem.building.parts[part].X_world_goal.translation();
                Eigen::Vector2d away(qStart[base.x] - goalInBase.x(), qStart[base.y] - goalInBase.y());
                away = away.norm() > 1e-6 ? away.normalized() : Eigen::Vector2d::UnitX();
                qBack[base.x] = qStart[base.x] + options.parking.leaveDistance * away.x();
                qBack[base.y] = qStart[base.y] + options.parking.leaveDistance * away.y();
                if (base.yaw >= 0)
                    qBack[base.yaw] = qStart[base.yaw];
                qBack = model.clampToLimits(qBack);
                // Backing off away from a part placed from inside an enclosure (the well's ring)
                // leads further in; that spot is no place to stay.
                // A lone robot is in nobody's way: the parking rules (kept for the others' goals
                // and paths) would only send it on a detour before its next pick (wall m = 1 seed 1:
                // 227.1 -> 295.1 s makespan with them).
                const detail::ParkingRules rules = parkingRules(r);
                const bool alone = problem.robots.size() == 1;
                if ((alone || detail::parkingAllowed(basePosition(r, qBack).head<2>(), rules)) &&
                    canDriveHomeFrom(r, qBack) && !scene->robotInCollisionAt(r, qBack, 0.0, options.search.clearance) &&
                    segments->restsClear(r, qBack))
                    candidates.push_back(qBack);
                const Eigen::VectorXd &home = problem.robots[r].initialConfiguration();
                if (detail::parkingAllowed(basePosition(r, home).head<2>(), rules))
                    candidates.push_back(home);
                for (Eigen::VectorXd &q : parkingConfigurations(r, qStart, kLeaveSpots))
                    candidates.push_back(std::move(q));
            }
            else
                candidates.push_back(model.home());
            candidates.push_back(problem.robots[r].initialConfiguration());
            for (const Eigen::VectorXd &q : candidates)
                if (segments->restsClear(r, q) && moveRobot(r, q, workPoints(part)))
                    return true;
            return false;
        }

        /** Plans robot r from where it ends to configuration q (any arrival time) and commits the
            motion; false when no path was found (nothing is committed then). */
        bool moveRobot(std::size_t r, const Eigen::VectorXd &q, const std::vector<Eigen::Vector3d> &points)
        {
            const scene::Timeline &timeline = scene->timeline();
            const double tStart = timeline.plannedUntil(r);
            const Eigen::VectorXd qStart = timeline.robotConfigurationAt(r, tStart);
            if ((q - qStart).cwiseAbs().maxCoeff() < 1e-6)
                return true;
            detail::SegmentGoal goal;
            goal.configuration = q;
            goal.tLo = tStart;
            goal.tHi = kInf;
            goal.workPoints = points;
            goal.iterationBudget = options.budgets.moveIterations;
            goal.arrivalImprovement = options.search.moveArrivalImprovement;
            goal.maxHoldWait = kMoveHoldWait;
            const double noKeyframes = 0.0;
            detail::SegmentResult segment =
                segments->plan(r, qStart, tStart, goal, nextSeed(), noKeyframes, [this] { return stop(); });
            metrics.pathPlanningSeconds += segment.stats.pathSeconds;
            metrics.postprocessSeconds += segment.stats.postSeconds;
            metrics.plannerIterations += segment.stats.iterations;
            if (!segment.ok)
                return false;
            scene->timeline().appendTrajectory(r, segment.trajectory);
            return true;
        }

        /** Robot r resting in the way of later work moves away (paper end of VI-A: "re-planned
            out of the way when that area is needed"): to the nearest parking spots out of the work
            zone (parkingConfigurations), else back to its initial configuration. With \a
            before, a move whose new waypoints catch other motion touching between checks
            (newSampleTimesClear) is taken back and the next one tried. Whether one was committed. */
        bool moveOutOfTheWay(std::size_t r, const std::vector<Eigen::Vector3d> &points, const TimelineExtent *before)
        {
            const scene::Timeline &timeline = scene->timeline();
            const Eigen::VectorXd q = timeline.robotConfigurationAt(r, timeline.plannedUntil(r));
            std::vector<Eigen::VectorXd> targets = parkingConfigurations(r, q, kBlockerSpots);
            targets.push_back(problem.robots[r].initialConfiguration());
            for (const Eigen::VectorXd &target : targets)
            {
                if ((target - q).cwiseAbs().maxCoeff() < 1e-6)
                    continue;
                const scene::TimelineCheckpoint checkpoint = scene->timeline().checkpoint();
                if (!moveRobot(r, target, points))
                    continue;
                if (before == nullptr || newSampleTimesClear(*before, nullptr))
                    return true;
                scene->timeline().rollback(checkpoint);
            }
            return false;
        }

        /** Robots that finished stay where they stopped (Eq. 2), which may be exactly where a
            later part must go: every robot whose tool or base rests within \a radius of one of
            the parts' goals moves out of the way (moveOutOfTheWay). Returns whether any robot
            moved. */
        bool clearGoals(const std::vector<std::size_t> &parts, double radius)
        {
            bool moved = false;
            for (std::size_t r = 0; r < problem.robots.size(); ++r)
            {
                const scene::Timeline &timeline = scene->timeline();
                const Eigen::VectorXd q = timeline.robotConfigurationAt(r, timeline.plannedUntil(r));
                const Eigen::VectorXd home = problem.robots[r].initialConfiguration();
                if ((q - home).cwiseAbs().maxCoeff() < 1e-6)
                    continue;
                std::vector<Eigen::Vector3d> points;
                for (std::size_t p : parts)
                    points.push_back(problem.building.parts[p].X_world_goal.translation());
                if (restsNear(r, q, parts, radius).empty())
                    continue;
                const TimelineExtent before = timelineExtent();
                moved = moveOutOfTheWay(r, points, &before) || moved;
            }
            return moved;
        }

        /** The neighbours of \a part not placed yet whose goal is blocked for good by the parts
            and static bodies at rest (robots left out): goalClearFrom at the committed horizon. */
        std::set<std::size_t> neighbourGoalsShut(std::size_t part)
        {
            std::vector<std::size_t> allRobots(problem.robots.size());
            std::iota(allRobots.begin(), allRobots.end(), 0);
            std::set<std::size_t> shut;
            for (std::size_t n : graph->neighbours(part))
                if (n != part && !std::isfinite(placeTime[n]) &&
                    !std::isfinite(segments
                                       ->goalClearFrom(n, problem.building.parts[n].X_world_goal,
                                                       segments->committedHorizon(), allRobots)
                                       .from))
                    shut.insert(n);
            return shut;
        }

        /** The parts not placed yet (at the current search node). */
        std::vector<std::size_t> unplacedParts() const
        {
            std::vector<std::size_t> parts;
            for (std::size_t p = 0; p < problem.building.parts.size(); ++p)
                if (!std::isfinite(placeTime[p]))
                    parts.push_back(p);
            return parts;
        }

        /** The parts of \a parts whose goal robot r at q has its tool or base within \a radius
            of (horizontally). */
        std::vector<std::size_t> restsNear(std::size_t r, const Eigen::VectorXd &q,
                                           const std::vector<std::size_t> &parts, double radius)
        {
            const Eigen::Vector3d tool = scene->toolPose(r, q).translation();
            const Eigen::Vector3d base = basePosition(r, q);
            std::vector<std::size_t> near;
            for (std::size_t p : parts)
            {
                const Eigen::Vector3d goal = problem.building.parts[p].X_world_goal.translation();
                const auto horizontal = [&](const Eigen::Vector3d &x) { return (x - goal).head<2>().norm(); };
                if (horizontal(tool) < radius || horizontal(base) < radius)
                    near.push_back(p);
            }
            return near;
        }

        /** World position of a robot's base: its mobile base joints ("*base_x", "*base_y") if it
            has them, else the fixed base pose. */
        Eigen::Vector3d basePosition(std::size_t r, const Eigen::VectorXd &q) const
        {
            const detail::BaseJoints base = detail::baseJoints(*problem.robots[r].model);
            Eigen::Vector3d local = Eigen::Vector3d::Zero();
            if (base.mobile())
                local << q[base.x], q[base.y], 0.0;
            return problem.robots[r].X_world_base * local;
        }

        std::uint32_t nextSeed()
        {
            // Deterministic per segment: the run's seed mixed with a counter.
            std::uint64_t x = options.seed * 0x9e3779b97f4a7c15ull + (++segmentCounter) * 0xbf58476d1ce4e5b9ull;
            x ^= x >> 31;
            return static_cast<std::uint32_t>(x ^ (x >> 32));
        }

        // ---- Alg. 1 ----------------------------------------------------------------------------

        struct Choice
        {
            std::size_t part{0};
            TaskSequence sequence;
            std::string key;
        };

        /** When robot r could be at the part's start (RobotOrder::Arrival): free at T_r, then its
            base driving straight there at its top speed; a fixed base adds nothing. Ranking by T_r
            alone (Eq. 7) sends the robot that is free first across the site even when one beside
            the part is free a moment later. */
        double estimatedArrival(std::size_t r, std::size_t part) const
        {
            const double tFree = scene->timeline().plannedUntil(r);
            const detail::BaseJoints base = detail::baseJoints(*problem.robots[r].model);
            if (!base.mobile())
                return tFree;
            const Eigen::VectorXd &vmax = problem.robots[r].model->velocityLimits();
            const double speed = std::min(vmax[base.x], vmax[base.y]);
            const Eigen::Vector3d from = basePosition(r, scene->timeline().robotConfigurationAt(r, tFree));
            const Eigen::Vector3d to = problem.building.parts[part].X_world_start.translation();
            return tFree + (to - from).head<2>().norm() / speed;
        }

        /** The robots in the order they are offered \a part (detail::offerOrder). With
            RobotOrder::Readiness the pick comes no earlier than its place's lower bound
            (placeNotBefore) less the carry (sampledGoal's pick window). Robots on standby come
            last (PlannerOptions::standbyInReserve): they get a part only when no robot of the
            working team could take it, so their choices stay (the search stays complete). */
        std::vector<std::size_t> robotsInOrderFor(std::size_t part) const
        {
            std::vector<detail::RobotReadiness> robots(problem.robots.size());
            for (std::size_t r = 0; r < robots.size(); ++r)
                robots[r] = {scene->timeline().plannedUntil(r), estimatedArrival(r, part), problem.robots[r].standby};
            return detail::offerOrder(robots, placeNotBefore(part) - 2.0 * kMove, options.robotOrder,
                                      options.standbyInReserve);
        }

        std::vector<Choice> choicesFor(std::size_t part)
        {
            const auto abilities = [this](std::size_t r) {
                RobotAbilities a;
                a.pick = problem.robots[r].can("pick");
                a.place = problem.robots[r].can("place");
                a.handover = options.allowHandovers && problem.robots[r].can("handover");
                return a;
            };
            std::vector<Choice> choices;
            std::vector<TaskSequence> sequences =
                enumerateTaskSequences(robotsInOrderFor(part), abilities, options.allowHandovers ? 1 : 0);
            // Handovers are for parts no single robot reaches at both ends (the paper's crane
            // scenario): when one does, the pairs are not worth their joint keyframe searches.
            const auto failed = [this, part](std::size_t r) { return failedAlone.count(std::make_pair(part, r)) > 0; };
            const bool singleReaches = std::any_of(sequences.begin(), sequences.end(), [&](const TaskSequence &q) {
                const std::size_t r = q.robots.front().robot;
                return q.numHandovers() == 0 && !failed(r) && reachFailure(part, q).empty() && canPlaceAlone(part, r);
            });
            if (singleReaches)
                sequences.erase(std::remove_if(sequences.begin(), sequences.end(),
                                               [](const TaskSequence &q) { return q.numHandovers() > 0; }),
                                sequences.end());
            else
            {
                // Handovers are needed: to a robot of another kind (model and tool) first, then
                // the singles that failed already (at some node) once more, then between two of
                // one kind that both failed alone, which only adds grasp freedom (the crane scene:
                // an arm that cannot place a level with the grasp it picks with can with the one
                // it takes from another arm; measured, seed 1).
                const auto sameKind = [this](std::size_t a, std::size_t b) {
                    return problem.robots[a].model == problem.robots[b].model &&
                           problem.robots[a].endEffectorName() == problem.robots[b].endEffectorName();
                };
                const auto rank = [&](const TaskSequence &q) {
                    const std::size_t first = q.robots.front().robot, last = q.robots.back().robot;
                    if (q.numHandovers() == 0)
                        return failed(first) ? 2 : 0;
                    return sameKind(first, last) && failed(first) && failed(last) ? 3 : 1;
                };
                std::stable_sort(sequences.begin(), sequences.end(),
                                 [&](const TaskSequence &a, const TaskSequence &b) { return rank(a) < rank(b); });
            }
            for (TaskSequence &sequence : sequences)
            {
                Choice choice;
                choice.part = part;
                choice.key =
                    partName(part) + " by " + sequence.describe([this](std::size_t r) { return robotName(r); });
                choice.sequence = std::move(sequence);
                choices.push_back(std::move(choice));
            }
            return choices;
        }

        struct Placement
        {
            scene::TimelineCheckpoint checkpoint;
            std::size_t part{0};
            std::string choiceKey;
            std::size_t tasksBefore{0};
            std::vector<double> placeTimeBefore;
        };

        /** Alg. 1's search state: what is placed, in which order, and what failed where. */
        struct AssemblySearch
        {
            PlacedSet placed;
            std::vector<Placement> stack;
            std::string node;  // the placement history: identifies a search node
            std::map<std::string, std::set<std::string>> infeasibleAt;  // node -> choice keys
            std::map<std::string, unsigned int> revisitsAt;
            std::set<std::string> clearedAt;  // nodes where blocking robots were sent away
            std::size_t placedCount{0};
        };

        void resetRun()
        {
            started = Clock::now();
            cpuStarted = std::clock();
            metrics = PlanMetrics{};
            tasks.clear();
            infeasibleLog.clear();
            placeableAlone.clear();
            failedAlone.clear();
            handoversUnlocked = false;
            unmovableAt.clear();
            segmentCounter = 0;
            abortStatus = PlanStatus::Solved;
            buildScene();
        }

        /** A part that no robot can reach at all makes the problem infeasible whatever the order:
            says so at once (the cheap workspace check of Sec. IV-D.3). True when \a result was
            filled in that way. */
        bool someUnreachablePart(PlanResult &result)
        {
            for (std::size_t p = 0; p < problem.building.parts.size(); ++p)
            {
                bool anyone = false;
                std::string why;
                for (const Choice &choice : choicesFor(p))
                {
                    why = reachFailure(p, choice.sequence);
                    if (why.empty())
                    {
                        anyone = true;
                        break;
                    }
                }
                if (anyone)
                    continue;
                InfeasibleChoice record{p, "any", "reach", why.empty() ? "no robot can pick and place" : why};
                infeasibleLog.push_back(record);
                result.status = PlanStatus::Infeasible;
                result.message =
                    "part '" + partName(p) + "' cannot be placed by any robot or pair (" + record.reason + ")";
                result.infeasible = infeasibleLog;
                return true;
            }
            return false;
        }

        /** Eq. 6's order (AssemblyGraph::nextParts) without the parts whose place would leave a
            part of their course shut in between laid neighbours (AssemblyGraph::
            courseStaysFillable): the laid part's own approach passes through that slot, so the
            shut-in part could only come after, and cannot (measured at wall m = 10 seeds 1 and
            9: 12 and 20 backtracks, seed 9 infeasible when such parts were only tried last). */
        std::vector<std::size_t> partsInOrder(const PlacedSet &placed) const
        {
            std::vector<std::size_t> parts = graph->nextParts(placed);
            PlacedSet after = placed;
            parts.erase(std::remove_if(parts.begin(), parts.end(),
                                       [&](std::size_t part) {
                                           after[part] = true;
                                           const bool fillable = graph->courseStaysFillable(part, after);
                                           after[part] = false;
                                           return !fillable;
                                       }),
                        parts.end());
            return parts;
        }

        /** Alg. 1's choose_subproblem + solve_subproblem at the current node: the admissible parts
            in the heuristic's order (Eq. 6), each with its choices (Eq. 7), until one is solved.
            Two passes: fresh choices first, then (deprioritized) the ones marked infeasible at
            this node, a limited number of times (the paper's completeness argument). */
        bool placeNextPart(AssemblySearch &search)
        {
            bool progress = false;
            std::set<std::string> &marked = search.infeasibleAt[search.node];
            for (int pass = 0; pass < 2 && !progress; ++pass)
            {
                if (pass == 1 && handoversUnlocked)
                {
                    // Single choices that failed at their keyframes made handover choices appear
                    // (choicesFor): they are fresh, so another first pass.
                    handoversUnlocked = false;
                    pass = 0;
                }
                if (pass == 1)
                {
                    if (marked.empty() || search.revisitsAt[search.node] >= options.budgets.maxRevisits)
                        break;
                    ++search.revisitsAt[search.node];
                }
                for (std::size_t part : partsInOrder(search.placed))
                {
                    // phi of Eq. 6 admits a part held only by a neighbour beside it; the plan
                    // would fail the validator's support check, so wait until the parts below it
                    // are there: all of them, as one laid on a single support overhangs the slot
                    // of the other (AssemblyGraph::allSupportsPlaced).
                    if (!graph->allSupportsPlaced(part, search.placed))
                        continue;
                    // Once the part's goal is known blocked for good here by robots that could
                    // not be moved away (goalFreeFrom), only choices with one of them among
                    // their robots can do better: the others would fail the same way (measured
                    // at wall m = 10 seed 1, 7fe2156: 81 of 108 failed subproblems).
                    std::optional<std::set<std::size_t>> blockedBy;
                    for (const Choice &choice : choicesFor(part))
                    {
                        const bool isMarked = marked.count(choice.key) > 0;
                        if ((pass == 0) == isMarked)
                            continue;
                        if (blockedBy && std::none_of(choice.sequence.robots.begin(), choice.sequence.robots.end(),
                                                      [&](const RobotTasks &rt) { return blockedBy->count(rt.robot); }))
                            continue;
                        if (pass == 1)
                            ++metrics.subproblemsRevisited;
                        if (tryChoice(choice, search.placed, search.stack, search.node))
                        {
                            progress = true;
                            marked.erase(choice.key);
                            break;
                        }
                        if (abortStatus != PlanStatus::Solved)
                            break;
                        marked.insert(choice.key);
                        if (goalBlockedBy)
                            blockedBy.emplace(goalBlockedBy->begin(), goalBlockedBy->end());
                    }
                    if (progress || abortStatus != PlanStatus::Solved)
                        break;
                }
                if (abortStatus != PlanStatus::Solved)
                    break;
            }
            return progress;
        }

        /** No choice places any part at this node: rewinds the last placement (backtracking) and
            marks it infeasible at the node before it. False when there is nothing to rewind or
            the backtracking budget is spent. */
        bool backtrack(AssemblySearch &search)
        {
            if (search.stack.empty() || metrics.backtracks >= static_cast<int>(options.budgets.maxBacktracks))
                return false;
            Placement last = search.stack.back();
            search.stack.pop_back();
            scene->timeline().rollback(last.checkpoint);
            tasks.resize(last.tasksBefore);
            placeTime = last.placeTimeBefore;
            search.placed[last.part] = false;
            search.node = search.node.substr(0, search.node.rfind('|'));
            search.infeasibleAt[search.node].insert(last.choiceKey);
            infeasibleLog.push_back({last.part, last.choiceKey, "backtrack", "rewound: no part could follow it"});
            ++metrics.backtracks;
            search.placedCount = search.stack.size();
            return true;
        }

        /** The result of a finished search: solved, stopped, or infeasible with what blocked the
            parts that were candidates last. */
        void concludeRun(const AssemblySearch &search, PlanResult &result)
        {
            const std::size_t numParts = problem.building.parts.size();
            for (const Placement &p : search.stack)
                result.plan.placementOrder.push_back(p.part);
            result.infeasible = infeasibleLog;
            if (search.placedCount == numParts)
            {
                result.status = PlanStatus::Solved;
                result.message = "all " + std::to_string(numParts) + " parts placed";
            }
            else if (abortStatus != PlanStatus::Solved)
            {
                result.status = abortStatus;
                result.message =
                    std::string(abortStatus == PlanStatus::Cancelled ? "cancelled" : "time limit reached") + " with " +
                    std::to_string(search.placedCount) + " of " + std::to_string(numParts) + " parts placed";
            }
            else
            {
                result.status = PlanStatus::Infeasible;
                std::ostringstream why;
                why << "no feasible choice after " << search.placedCount << " of " << numParts << " parts placed";
                std::size_t shown = 0;
                for (auto it = infeasibleLog.rbegin(); it != infeasibleLog.rend() && shown < 3; ++it, ++shown)
                    why << (shown == 0 ? ": " : "; ") << it->sequence << " (" << it->stage << ": " << it->reason << ")";
                result.message = why.str();
            }
        }

        /** Alg. 1 plan(): choose a subproblem, solve it, mark it infeasible on failure, clear
            robots parked on the next goals, backtrack. */
        PlanResult run()
        {
            resetRun();
            PlanResult result;
            if (someUnreachablePart(result))
            {
                finish(result);
                return result;
            }
            const std::size_t numParts = problem.building.parts.size();
            AssemblySearch search;
            search.placed = graph->nothingPlaced();
            while (search.placedCount < numParts)
            {
                if (stop())
                    break;
                const bool progress = placeNextPart(search);
                if (abortStatus != PlanStatus::Solved)
                    break;
                if (progress)
                {
                    search.placedCount = search.stack.size();
                    report(search.placedCount, "placed " + partName(search.stack.back().part));
                    continue;
                }
                // Robots parked where the next parts go block them for good: move them away once
                // per node and try again.
                if (search.clearedAt.insert(search.node).second &&
                    clearGoals(graph->nextParts(search.placed), options.parking.clearRadius))
                {
                    search.infeasibleAt[search.node].clear();
                    search.revisitsAt[search.node] = 0;
                    continue;
                }
                if (!backtrack(search))
                    break;
            }
            concludeRun(search, result);
            finish(result);
            return result;
        }

        bool tryChoice(const Choice &choice, PlacedSet &placed, std::vector<Placement> &stack, std::string &node)
        {
            ++metrics.subproblemsTried;
            report(stack.size(), choice.key);
            currentNode = node;
            goalBlockedBy.reset();
            const std::string reach = reachFailure(choice.part, choice.sequence);
            if (!reach.empty())
            {
                ++metrics.subproblemsInfeasible;
                infeasibleLog.push_back({choice.part, choice.key, "reach", reach});
                return false;
            }
            Placement placement;
            placement.checkpoint = scene->timeline().checkpoint();
            const TimelineExtent before = timelineExtent();
            placement.part = choice.part;
            placement.choiceKey = choice.key;
            placement.tasksBefore = tasks.size();
            placement.placeTimeBefore = placeTime;
            // Back to the state before this choice (timeline, task records, place times).
            const auto undo = [&] {
                scene->timeline().rollback(placement.checkpoint);
                tasks.resize(placement.tasksBefore);
                placeTime = placement.placeTimeBefore;
            };
            // Undo and record the choice as infeasible at a later check.
            const auto reject = [&](const std::string &stage, const std::string &reason) {
                undo();
                ++metrics.subproblemsInfeasible;
                infeasibleLog.push_back({choice.part, choice.key, stage, reason});
                return false;
            };
            const std::set<std::size_t> shutBefore = neighbourGoalsShut(choice.part);
            Attempt attempt;
            for (unsigned int k = 0; k < options.budgets.attemptsPerChoice; ++k)
            {
                attempt = solveSubproblem(choice.part, choice.sequence);
                if (attempt.ok)
                    break;
                undo();
                if (abortStatus != PlanStatus::Solved || attempt.stage == "keyframes")
                    break;  // more restarts of the same keyframe search rarely help; move on
            }
            if (!attempt.ok)
            {
                if (abortStatus == PlanStatus::Solved)
                {
                    ++metrics.subproblemsInfeasible;
                    infeasibleLog.push_back({choice.part, choice.key, attempt.stage, attempt.reason});
                    // No joint pick / place / retract keyframes for this robot alone: once every
                    // single robot has failed so, choicesFor offers the handover sequences (the
                    // paper's crane scene: the arms reach the start but, barely or not at all, the
                    // goal).
                    if (attempt.stage == "keyframes" && choice.sequence.numHandovers() == 0 &&
                        failedAlone.insert(std::make_pair(choice.part, choice.sequence.robots.front().robot)).second)
                        handoversUnlocked = true;
                }
                return false;
            }
            // Every robot of the subproblem ends somewhere it may stay: after its leave move
            // (checked when planned), or where it retracted if that stays clear of what others
            // do later.
            for (const RobotTasks &rt : choice.sequence.robots)
            {
                std::string why;
                const bool left = leave(rt.robot, choice.part);
                if (!left && !segments->holdClear(rt.robot, &why))
                    return reject("path", robotName(rt.robot) + " would end in the way of later motion (" + why + ")");
                const scene::Timeline &timeline = scene->timeline();
                const Eigen::VectorXd rest = timeline.robotConfigurationAt(rt.robot, timeline.plannedUntil(rt.robot));
                // A robot left where a later part goes, with no move out planned, is planned
                // around by everything after it until it cannot get away (wall m = 10 seed 1,
                // 7fe2156: mm10 resting beside the wall from t = 40.8 s blocked brick_3_4 for
                // 63 subproblems and was hemmed in at every node). Another choice may do better.
                if (!left && options.parking.leaveDistance > 0.0)
                {
                    const std::vector<std::size_t> near =
                        restsNear(rt.robot, rest, unplacedParts(), options.parking.clearRadius);
                    if (!near.empty())
                        return reject("path", robotName(rt.robot) + " would rest at the goal of " +
                                                  partName(near.front()) + " with no move out of the way found");
                }
                if (!canDriveHomeFrom(rt.robot, rest))
                {
                    const Eigen::Vector3d at = basePosition(rt.robot, rest);
                    std::ostringstream where;
                    where << robotName(rt.robot) << " would rest at (" << std::fixed << std::setprecision(2) << at.x()
                          << ", " << at.y() << "), where the finished building shuts it in (no way out found)";
                    return reject("path", where.str());
                }
            }
            // A part laid within the keyframe tolerance of its goal may still reach into the
            // goal of a neighbour not laid yet by more than the contact tolerance: that goal is
            // then shut for good, whoever comes (wall m = 10 seed 8, brick_2_4 into brick_2_5's,
            // found only 18 placements and 20 backtracks later).
            for (std::size_t n : neighbourGoalsShut(choice.part))
                if (shutBefore.count(n) == 0)
                    return reject("placement",
                                  partName(choice.part) + " as placed would reach into the goal of " + partName(n));
            std::string touching;
            if (!newSampleTimesClear(before, &touching))
                return reject("path", "its waypoints catch other motion touching between checks (" + touching + ")");
            placed[choice.part] = true;
            stack.push_back(std::move(placement));
            node += "|" + choice.key;
            return true;
        }

        void report(std::size_t placedCount, const std::string &current)
        {
            if (!options.progress)
                return;
            PlannerProgress progress;
            progress.partsPlaced = placedCount;
            progress.partsTotal = problem.building.parts.size();
            progress.current = current;
            progress.elapsed = secondsSince(started);
            options.progress(progress);
        }

        void finish(PlanResult &result)
        {
            Plan &plan = result.plan;
            const scene::Timeline &timeline = scene->timeline();
            plan.robotTrajectories.clear();
            for (std::size_t r = 0; r < timeline.numRobots(); ++r)
                plan.robotTrajectories.push_back(timeline.robotTrajectory(r));
            plan.partPhases.clear();
            for (std::size_t p = 0; p < timeline.numParts(); ++p)
            {
                std::vector<scene::PartPhase> phases = timeline.partPhases(p);
                phases.front().start = 0.0;
                plan.partPhases.push_back(std::move(phases));
            }
            plan.tasks = tasks;
            std::stable_sort(plan.tasks.begin(), plan.tasks.end(), [](const TaskRecord &a, const TaskRecord &b) {
                return a.end != b.end ? a.end < b.end : a.robot < b.robot;
            });
            metrics.makespan = 0.0;
            for (const TaskRecord &t : plan.tasks)
                metrics.makespan = std::max(metrics.makespan, t.end);
            metrics.busyFraction.assign(problem.robots.size(), 0.0);
            if (metrics.makespan > 0.0)
                for (const TaskRecord &t : plan.tasks)
                    metrics.busyFraction[t.robot] += (t.end - t.start) / metrics.makespan;

            if (result.status == PlanStatus::Solved)
            {
                // Every plan is re-checked by the independent validator before it is a success.
                const auto t0 = Clock::now();
                // On the planner's threads too (the report is the one of one thread).
                ValidationOptions validation = options.validation;
                validation.threads = std::max<std::size_t>(validation.threads, workers ? workers->size() : 1u);
                result.validation = validatePlan(problem, plan, validation);
                metrics.validationSeconds = secondsSince(t0);
                if (!result.validation.ok)
                {
                    result.status = PlanStatus::InvalidPlan;
                    result.message = "the plan failed validation: " + result.validation.summary();
                }
            }
            metrics.totalSeconds = secondsSince(started);
            metrics.cpuSeconds = static_cast<double>(std::clock() - cpuStarted) / CLOCKS_PER_SEC;
            metrics.threads = workers ? workers->size() : 1u;
            plan.metrics = metrics;
        }
    };

    Planner::Planner(Problem problem, PlannerOptions options)
    {
        checkOptions(options);
        impl_ = std::make_unique<Impl>(std::move(problem), std::move(options));
    }

    Planner::~Planner() = default;

    const Problem &Planner::problem() const
    {
        return impl_->problem;
    }
    const PlannerOptions &Planner::options() const
    {
        return impl_->options;
    }

    PlanResult Planner::solve()
    {
        return impl_->run();
    }

    unsigned int resolvedThreads(unsigned int threads)
    {
        if (threads > 0)
            return threads;
        return std::clamp(std::thread::hardware_concurrency(), 1u, 4u);
    }

    PlanResult plan(const Problem &problem, const PlannerOptions &options)
    {
        return Planner(problem, options).solve();
    }
}  // namespace stamp::tamp
