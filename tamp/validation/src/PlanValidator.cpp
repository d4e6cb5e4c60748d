// SPDX-License-Identifier: BSD-3-Clause
#include <stamp/tamp/PlanValidator.h>

#include <stamp/tamp/AssemblyGraph.h>

#include <stamp/scene/CollisionWorld.h>
#include <stamp/scene/Kinematics.h>
#include <stamp/scene/RobotCollisionGroup.h>
#include <stamp/scene/RobotInstance.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iterator>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>

namespace stamp::tamp
{
    const char *toString(Violation::Kind kind)
    {
        switch (kind)
        {
            case Violation::Kind::Structure:
                return "structure";
            case Violation::Kind::JointLimit:
                return "joint limit";
            case Violation::Kind::Velocity:
                return "velocity";
            case Violation::Kind::Discontinuity:
                return "discontinuity";
            case Violation::Kind::Collision:
                return "collision";
            case Violation::Kind::Teleport:
                return "teleport";
            case Violation::Kind::GraspDetached:
                return "grasp detached";
            case Violation::Kind::NotAtGoal:
                return "not at goal";
            case Violation::Kind::Unsupported:
                return "unsupported";
        }
        return "unknown";
    }

    std::string ValidationReport::summary() const
    {
        char counts[160];
        std::snprintf(counts, sizeof counts, "%zu times checked, %zu collision queries, %.3f s", timesChecked,
                      collisionQueries, seconds);
        if (ok)
            return std::string("plan valid (") + counts + ")";
        std::string s = "plan invalid: " + (violations.empty() ? std::string("?") : violations.front().message);
        if (violations.size() > 1)
            s += " (+" + std::to_string(violations.size() - 1) + " more)";
        return s + " (" + counts + ")";
    }

    namespace
    {
        using Kind = Violation::Kind;
        using scene::PartPhase;

        constexpr double kInf = std::numeric_limits<double>::infinity();
        /** Base times of the collision sweep per thread below which threads do not pay (each
            stretch builds on a full query; a thread builds its own world). */
        constexpr std::size_t kBaseTimesPerThread = 2000;
        constexpr double kPi = 3.14159265358979323846;

        std::string fmt(double v, int digits = 3)
        {
            char buffer[64];
            std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
            return buffer;
        }

        std::string at(double t)
        {
            return "t = " + fmt(t) + " s: ";
        }

        std::string quoted(const std::string &s)
        {
            return "'" + s + "'";
        }

        /** The violations found so far, per check, with the caps of the options. */
        class Collector
        {
        public:
            explicit Collector(const ValidationOptions &options) : cap_(options.collectAll ? options.maxViolations : 1)
            {}

            void add(Kind kind, double time, std::string a, std::string b, double value, double limit,
                     std::string message)
            {
                Violation v;
                v.kind = kind;
                v.time = time;
                v.subjectA = std::move(a);
                v.subjectB = std::move(b);
                v.value = value;
                v.limit = limit;
                v.message = at(time) + message;
                list_.push_back(std::move(v));
            }

            /** Caps the violations of one stream that is in time order (one robot's points, one
                part's phases): keeping more than the cap of it can never be reported. */
            std::size_t cap() const { return cap_; }
            const std::vector<Violation> &list() const { return list_; }
            std::vector<Violation> &list() { return list_; }
            bool empty() const { return list_.empty(); }
            double earliest() const
            {
                double t = kInf;
                for (const Violation &v : list_)
                    t = std::min(t, v.time);
                return t;
            }

        private:
            std::size_t cap_;
            std::vector<Violation> list_;
        };

        /** Index of the phase in effect at t: the last one starting at or before t (phases are
            intervals [start, next start); the first one also covers everything before). */
        std::size_t phaseIndexAt(const std::vector<PartPhase> &phases, double t)
        {
            const auto upper = std::upper_bound(phases.begin(), phases.end(), t,
                                                [](double time, const PartPhase &phase) { return time < phase.start; });
            return upper == phases.begin() ? 0 : static_cast<std::size_t>(upper - phases.begin()) - 1;
        }

        double angleBetween(const Eigen::Isometry3d &a, const Eigen::Isometry3d &b)
        {
            const Eigen::Matrix3d R = a.linear().transpose() * b.linear();
            const double c = std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0);
            return std::acos(c);
        }

        /** Signed distance from a point (in the shape's frame) to the true surface of a part
            shape: negative inside. Parts are boxes or cylinders (Problem::validate); spheres and
            capsules are handled for completeness. */
        double pointShapeSignedDistance(const Eigen::Vector3d &p, const scene::Shape &shape)
        {
            using Type = scene::Shape::Type;
            const auto roundedBox = [](const Eigen::Vector2d &d) {
                return std::min(std::max(d.x(), d.y()), 0.0) + d.cwiseMax(0.0).norm();
            };
            switch (shape.type)
            {
                case Type::Box:
                {
                    const Eigen::Vector3d d = p.cwiseAbs() - 0.5 * shape.size;
                    return std::min(d.maxCoeff(), 0.0) + d.cwiseMax(0.0).norm();
                }
                case Type::Cylinder:
                    return roundedBox(
                        Eigen::Vector2d(p.head<2>().norm() - shape.radius, std::abs(p.z()) - 0.5 * shape.length));
                case Type::Sphere:
                    return p.norm() - shape.radius;
                case Type::Capsule:
                {
                    const double z = std::clamp(p.z(), -0.5 * shape.length, 0.5 * shape.length);
                    return (p - Eigen::Vector3d(0.0, 0.0, z)).norm() - shape.radius;
                }
                case Type::Mesh:
                    break;
            }
            return kInf;  // no grasp on meshes can be confirmed
        }

        /** Width of a part shape along the unit direction u (in the shape's frame): the length of
            its projection onto u, i.e. the opening a parallel gripper closing along u needs. */
        double shapeWidth(const Eigen::Vector3d &u, const scene::Shape &shape)
        {
            using Type = scene::Shape::Type;
            switch (shape.type)
            {
                case Type::Box:
                    return u.cwiseAbs().dot(shape.size);
                case Type::Cylinder:
                    return shape.length * std::abs(u.z()) +
                           2.0 * shape.radius * std::sqrt(std::max(0.0, 1.0 - u.z() * u.z()));
                case Type::Sphere:
                    return 2.0 * shape.radius;
                case Type::Capsule:
                    return shape.length * std::abs(u.z()) + 2.0 * shape.radius;
                case Type::Mesh:
                    break;
            }
            return kInf;
        }

        /** Two bodies of a world copied into a world of their own, where the second can be
            moved and the pair tested alone. Boolean tests (with a margin: a distance of separated
            bodies) never need FCL's EPA, which aborts on some nearly touching primitive pairs
            (cylinder / box), so this is what the validator uses for contact decisions. */
        class PairProbe
        {
        public:
            PairProbe(const scene::CollisionWorld &world, scene::BodyId a, scene::BodyId b) : poseB_(world.bodyPose(b))
            {
                const scene::GroupId ga = probe_.addGroup("a", scene::BodyKind::Static);
                const scene::GroupId gb = probe_.addGroup("b", scene::BodyKind::Part);
                probe_.addBody(ga, "a", world.bodyShapes(a), world.bodyPose(a));
                b_ = probe_.addBody(gb, "b", world.bodyShapes(b), poseB_);
            }

            /** B translated by `shift` (world) is in collision with A or closer than `margin`. */
            bool collides(const Eigen::Vector3d &shift, double margin = 0.0)
            {
                Eigen::Isometry3d X = poseB_;
                X.translation() += shift;
                probe_.setBodyPose(b_, X);
                return probe_.inCollision(b_, margin);
            }

        private:
            scene::CollisionWorld probe_;
            Eigen::Isometry3d poseB_;
            scene::BodyId b_;
        };

        /** Per robot: its setup, trajectory, end effector and a kinematics workspace. */
        struct RobotEval
        {
            const RobotSetup *setup{nullptr};
            const scene::Trajectory *trajectory{nullptr};
            const scene::EndEffector *endEffector{nullptr};
            std::unique_ptr<scene::Kinematics> kinematics;
            std::vector<std::string> jointNames;   // qualified
            std::vector<const char *> jointUnits;  // "m" (prismatic) or "rad"

            /** The same robot with kinematics of its own (the sweep poses through them). */
            RobotEval forAnotherThread() const
            {
                RobotEval copy;
                copy.setup = setup;
                copy.trajectory = trajectory;
                copy.endEffector = endEffector;
                copy.kinematics = std::make_unique<scene::Kinematics>(setup->model, setup->X_world_base);
                return copy;
            }

            Eigen::Isometry3d toolPoseAt(double t, Eigen::VectorXd &q)
            {
                scene::interpolate(*trajectory, t, q);
                kinematics->update(q);
                return kinematics->toolPose(*endEffector);
            }
        };

        // ---- 4. collisions ----------------------------------------------------------------------

        /** Radius about the origin of its frame of a shape placed at X (a sphere holding it). */
        double placedRadius(const scene::Shape &shape, const Eigen::Isometry3d &X)
        {
            using Type = scene::Shape::Type;
            double r = 0.0;
            switch (shape.type)
            {
                case Type::Box:
                    r = 0.5 * shape.size.norm();
                    break;
                case Type::Cylinder:
                    r = std::hypot(shape.radius, 0.5 * shape.length);
                    break;
                case Type::Sphere:
                    r = shape.radius;
                    break;
                case Type::Capsule:
                    r = shape.radius + 0.5 * shape.length;
                    break;
                case Type::Mesh:
                    r = kInf;  // robot models are primitives; a mesh gets no bound
                    break;
            }
            return X.translation().norm() + r;
        }

        /** How far any point of a robot's bodies (and of what it holds) can move while its
            joints move: |dp| <= sum_j rho_j |dq_j| (rho_j: the farthest any geometry below
            joint j can be from its axis, 1 for a prismatic joint), summed over the joints
            above the body, with the joints' travel accumulated along the trajectory. */
        struct MotionBound
        {
            Eigen::VectorXd rho;                       // per q index
            std::vector<Eigen::VectorXd> travel;       // per trajectory point: cumulative |dq|
            std::vector<std::vector<int>> linkJoints;  // per link: q indices of the joints above it (sorted)
            std::vector<int> allJoints;                // every q index

            /** Cumulative travel of every joint at time t (trajectories are linear between
                points, so the travel is too). */
            void travelAt(const scene::Trajectory &trajectory, double t, Eigen::VectorXd &out) const
            {
                const std::vector<double> &times = trajectory.times;
                if (t <= times.front())
                {
                    out = travel.front();
                    return;
                }
                if (t >= times.back())
                {
                    out = travel.back();
                    return;
                }
                const std::size_t k =
                    static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
                const double s = (t - times[k]) / (times[k + 1] - times[k]);
                out = travel[k] + s * (travel[k + 1] - travel[k]);
            }
        };

        /** Per body of the sweep's world: short name for Violation, phrase for the message, and
            what moves it (robot, link; a carried part is bound through its carrier's tool link). */
        struct BodyInfo
        {
            std::string subject, text;
            int robot{-1};
            int link{-1};
            int part{-1};
        };

        /** Designed contacts (see designedContacts) and the tools at the faces they grasp: the
            only pairs that may overlap, by at most the problem's contact tolerance, and only
            while near the poses where they touch by design. */
        struct Contact
        {
            scene::BodyId a, b;
            std::size_t part;
            Eigen::Isometry3d X_world_part;  // where `part` touches b by design
            int otherPart{-1};               // b is a part that must be at its goal too
            int robot{-1};                   // a tool contact: robot and its grasps
            std::vector<Eigen::Isometry3d> X_ee_part;
            bool active{false};
            std::size_t pair{0};  // index of (a, b) in CollisionSweep::contactPairs_
        };

        /** A pair closer than the query margin at a checked time, with its effective distance
            (signed distance + designed-contact tolerance - clearance, >= 0). */
        using ClosePair = std::pair<scene::CollisionPair, double>;

        /** Check 4: no two bodies (robot links, parts, ground, statics) overlap beyond their
            tolerance at any time of the plan. One world of the true shapes; the sweep samples the
            plan so that no point moves more than maxPointMotion between samples and certifies
            every close pair clear between two checked times (conservative advancement). */
        class CollisionSweep
        {
        public:
            CollisionSweep(const Problem &problem, const Plan &plan, const ValidationOptions &options,
                           std::vector<RobotEval> &robots, double endTime)
              : problem_(problem)
              , plan_(plan)
              , options_(options)
              , robots_(robots)
              , parts_(problem.building.parts)
              , endTime_(endTime)
            {
                addEnvironment();
                addRobots();
                addParts();
                addContacts();
            }

            /** The sweep. At each checked time t (with the next one t'), the bodies that moved
                since the last checked time or move before t' are queried with a margin of twice
                the farthest any of them moves in [t, t']. A pair closer than that is measured:
                overlapping beyond its tolerance it is a collision at t; otherwise the signed
                distance can drop in [t, t'] by at most how far the two bodies move (D_a + D_b,
                only the joints below their common link for links of one robot), and where that
                could reach an overlap t' moves halfway closer, until each pair is certified clear
                up to t' (conservative advancement) or moves less than kMinMotion. Nothing
                between two checked times is stepped over. */
            void run(Collector &out, const std::vector<double> &base, ValidationReport &report)
            {
                reportedPairs_.clear();
                Stretch whole;
                sweep(base, 0, std::numeric_limits<std::size_t>::max(), out, whole);
                report.timesChecked += whole.timesChecked;
                report.collisionQueries += whole.queries + (whole.firstQueried ? 1 : 0);
            }

            /** What one stretch of the sweep found and where it began and ended (for the
                one-thread counts; see sweep()). */
            struct Stretch
            {
                std::size_t timesChecked{0};
                std::size_t queries{0};                      // after its first checked time
                bool firstQueried{false};                    // its first time queries everything
                bool movesAhead{false};                      // at its first time, something moves in the interval ahead
                std::vector<Eigen::VectorXd> firstQ, lastQ;  // per robot, at its first / last checked time
                std::vector<Eigen::Isometry3d> firstPose, lastPose;  // per part, the same
                bool collided{false};
            };

            /** The sweep from base[from] on, up to base[stop] exclusive (stop >= base.size(): to
                the end). Its first checked time queries everything; the one-thread sweep would
                query only what moved since the checked time before or moves ahead (the extra
                pairs neither move nor, in a valid plan, overlap, so the checked times stay the
                same), and \a stretch keeps what is needed to count the one-thread queries. */
            void sweep(const std::vector<double> &base, std::size_t from, std::size_t stop, Collector &out,
                       Stretch &stretch)
            {
                const std::size_t robotCount = robots_.size();
                lastQ_.resize(robotCount);
                lastPose_.resize(parts_.size());
                phaseCursor_.assign(parts_.size(), 0);
                motion_.assign(robotCount, 0.0);

                bool first = true;
                std::size_t next = from + 1;  // index of the next base time
                double t = base[from];
                while (true)
                {
                    ++stretch.timesChecked;
                    poseAt(t, first);
                    updateContacts();

                    // The interval ahead and what moves in it.
                    const bool last = next >= base.size();
                    double tNext = last ? t : base[next];
                    double maxMotion = 0.0;
                    for (std::size_t r = 0; r < robotCount; ++r)
                    {
                        motion_[r] = last ? 0.0 : robotMotion(r, t, tNext);
                        maxMotion = std::max(maxMotion, motion_[r]);
                    }
                    const std::vector<scene::GroupId> query = first ? allGroups_ : movingGroups();
                    if (first)
                    {
                        stretch.firstQueried = !query.empty();
                        stretch.movesAhead = !movingGroups(false).empty();
                        stretch.firstQ = lastQ_;
                        stretch.firstPose = lastPose_;
                    }
                    std::vector<scene::CollisionPair> pairs;
                    if (!query.empty())
                    {
                        stretch.queries += first ? 0 : 1;
                        pairs = world_.collidingPairs(
                            query, options_.clearance + (maxMotion > 0.0 ? 2.0 * maxMotion + kSlack : 0.0));
                    }
                    first = false;
                    std::vector<ClosePair> close;
                    const std::size_t found = out.list().size();
                    const bool room = measurePairs(pairs, t, out, close);
                    stretch.collided = stretch.collided || out.list().size() > found;
                    if (!room || last)
                        break;
                    tNext = certifiedEnd(t, tNext, close);
                    if (tNext >= base[next])
                        ++next;
                    t = tNext;
                    if (stop < base.size() && t >= base[stop])
                        break;  // the next stretch's first time
                }
                stretch.lastQ = lastQ_;
                stretch.lastPose = lastPose_;
            }

            /** Whether the one-thread sweep queries at the first time of \a later, which follows
                \a earlier: something moved since earlier's last checked time, or moves ahead. */
            static bool queriedAfter(const Stretch &earlier, const Stretch &later)
            {
                if (later.movesAhead)
                    return true;
                for (std::size_t r = 0; r < later.firstQ.size(); ++r)
                    if (!(later.firstQ[r] == earlier.lastQ[r]))
                        return true;
                for (std::size_t p = 0; p < later.firstPose.size(); ++p)
                    if (later.firstPose[p].matrix() != earlier.lastPose[p].matrix())
                        return true;
                return false;
            }

        public:
            /** The sweep of \a base split into stretches among \a threads threads (this sweep is
                thread 0; the others build their own worlds and kinematics), with the one-thread
                counts added to \a report. False, and \a report untouched, when some stretch found
                a collision: the caller then sweeps on one thread for the one-thread report. */
            bool runInStretches(const std::vector<double> &base, std::size_t threads, ValidationReport &report)
            {
                // Several stretches per thread: the work per base time varies along the plan.
                const std::size_t count = std::min(base.size() / 2, 4 * threads);
                std::vector<std::size_t> starts;
                for (std::size_t k = 0; k < count; ++k)
                    starts.push_back(base.size() * k / count);
                std::vector<Stretch> stretches(count);
                std::atomic<std::size_t> nextStretch{0};
                std::atomic<bool> collided{false};
                std::exception_ptr failure;
                std::mutex failureMutex;
                const auto work = [&](CollisionSweep &sweeper) {
                    Collector out(options_);
                    for (std::size_t k = nextStretch.fetch_add(1); k < count && !collided.load();
                         k = nextStretch.fetch_add(1))
                    {
                        sweeper.sweep(base, starts[k], k + 1 < count ? starts[k + 1] : base.size(), out, stretches[k]);
                        if (stretches[k].collided)
                            collided = true;
                    }
                };
                const auto guarded = [&](const std::function<void()> &job) {
                    try
                    {
                        job();
                    }
                    catch (...)
                    {
                        const std::lock_guard<std::mutex> lock(failureMutex);
                        if (!failure)
                            failure = std::current_exception();
                        collided = true;
                    }
                };
                std::vector<std::thread> helpers;
                for (std::size_t w = 1; w < threads; ++w)
                    helpers.emplace_back([&] {
                        guarded([&] {
                            std::vector<RobotEval> own;
                            for (const RobotEval &robot : robots_)
                                own.push_back(robot.forAnotherThread());
                            CollisionSweep sweeper(problem_, plan_, options_, own, endTime_);
                            work(sweeper);
                        });
                    });
                guarded([&] { work(*this); });
                for (std::thread &helper : helpers)
                    helper.join();
                if (failure)
                    std::rethrow_exception(failure);
                if (collided)
                    return false;
                for (std::size_t k = 0; k < count; ++k)
                {
                    report.timesChecked += stretches[k].timesChecked;
                    const bool firstCounts =
                        stretches[k].firstQueried && (k == 0 || queriedAfter(stretches[k - 1], stretches[k]));
                    report.collisionQueries += stretches[k].queries + (firstCounts ? 1 : 0);
                }
                return true;
            }

        private:
            static constexpr double kSlack = 1e-4;      // m, the narrow phase's distance accuracy
            static constexpr double kMinMotion = 2e-5;  // m, motion below which a pair is not split further

            // ---- the world ----

            BodyInfo &named(scene::BodyId body, std::string subject, std::string text)
            {
                if (info_.size() <= body.value)
                    info_.resize(body.value + 1);
                info_[body.value].subject = std::move(subject);
                info_[body.value].text = std::move(text);
                return info_[body.value];
            }

            /** The environment: one group, so its bodies are never checked against each other. */
            void addEnvironment()
            {
                staticGroup_ = world_.addGroup("static", scene::BodyKind::Static);
                if (problem_.ground)
                {
                    scene::PlacedShape slab;
                    slab.shape = scene::Shape::box(Eigen::Vector3d(100.0, 100.0, 0.1));
                    Eigen::Isometry3d X_world_slab = Eigen::Isometry3d::Identity();
                    X_world_slab.translation().z() = -0.05;
                    ground_ = world_.addBody(staticGroup_, "ground", {slab}, X_world_slab);
                    named(ground_, "ground", "the ground");
                }
                for (const StaticBody &body : problem_.statics)
                {
                    const scene::BodyId id = world_.addBody(staticGroup_, body.name, body.shapes, body.X_world_body);
                    named(id, body.name, "static body " + quoted(body.name));
                    staticBodies_.push_back(id);
                }
                allGroups_.push_back(staticGroup_);
            }

            /** Robots: one group each, self-collision pairs from the model. */
            void addRobots()
            {
                toolBodies_.resize(robots_.size());
                travelA_.resize(robots_.size());
                travelB_.resize(robots_.size());
                for (std::size_t r = 0; r < robots_.size(); ++r)
                {
                    RobotEval &eval = robots_[r];
                    const RobotSetup &setup = *eval.setup;
                    instances_.push_back(
                        std::make_unique<scene::RobotInstance>(setup.name, setup.model, setup.X_world_base));
                    scene::RobotCollisionOptions groupOptions;
                    groupOptions.groupName = "robot:" + setup.name;
                    robotGroups_.push_back(
                        std::make_unique<scene::RobotCollisionGroup>(world_, *instances_.back(), groupOptions));
                    const scene::RobotCollisionGroup &group = *robotGroups_.back();
                    allGroups_.push_back(group.group());
                    const auto &links = setup.model->links();
                    for (std::size_t l = 0; l < links.size(); ++l)
                        if (group.linkBody(static_cast<int>(l)).valid())
                        {
                            BodyInfo &body = named(group.linkBody(static_cast<int>(l)),
                                                   scene::qualifiedName(setup.name, links[l].name),
                                                   "robot " + quoted(setup.name) + " link " + quoted(links[l].name));
                            body.robot = static_cast<int>(r);
                            body.link = static_cast<int>(l);
                        }
                    toolBodies_[r] = group.linkBody(eval.endEffector->link);
                    bounds_.push_back(makeMotionBound(r));
                    // Wheels, a base or a mast foot stand on the ground: decided once, at the start.
                    if (ground_.valid())
                    {
                        group.update(world_, *eval.kinematics, setup.initialConfiguration());
                        for (scene::BodyId body : world_.groupBodies(group.group()))
                            if (PairProbe(world_, body, ground_)
                                    .collides(Eigen::Vector3d::Zero(), options_.groundContactDistance))
                                world_.setAllowedContact(body, ground_);
                    }
                }
            }

            /** Per link of a robot: the radius about the link frame of its collision shapes (and,
                for the tool link, of every part the robot holds in the plan); -1 without any. */
            std::vector<double> linkRadii(std::size_t robot) const
            {
                const RobotEval &eval = robots_[robot];
                const std::vector<scene::Link> &links = eval.setup->model->links();
                const scene::EndEffector &ee = *eval.endEffector;
                // What the robot ever holds, seen from its tool: the grasp offset plus the part.
                double held = 0.0;
                for (std::size_t p = 0; p < plan_.partPhases.size(); ++p)
                    for (const PartPhase &phase : plan_.partPhases[p])
                        if (phase.mode == PartPhase::Mode::Carried && phase.robot == robot)
                            held = std::max(held, placedRadius(parts_[p].shape, phase.X_ee_part));
                std::vector<double> linkRadius(links.size(), -1.0);
                for (std::size_t l = 0; l < links.size(); ++l)
                    for (const scene::PlacedShape &shape : links[l].collision)
                        linkRadius[l] = std::max(linkRadius[l], placedRadius(shape.shape, shape.X_parent_shape));
                if (ee.link >= 0 && held > 0.0)
                    linkRadius[static_cast<std::size_t>(ee.link)] = std::max(
                        linkRadius[static_cast<std::size_t>(ee.link)], ee.X_link_tool.translation().norm() + held);
                return linkRadius;
            }

            MotionBound makeMotionBound(std::size_t robot) const
            {
                const RobotEval &eval = robots_[robot];
                const scene::RobotModel &model = *eval.setup->model;
                const std::vector<scene::Joint> &joints = model.joints();
                const std::vector<scene::Link> &links = model.links();
                const std::vector<double> linkRadius = linkRadii(robot);

                MotionBound bound;
                bound.rho = Eigen::VectorXd::Zero(model.dof());
                bound.linkJoints.assign(links.size(), {});
                std::vector<double> distance(links.size());
                for (std::size_t j = 0; j < joints.size(); ++j)
                {
                    const scene::Joint &joint = joints[j];
                    if (!joint.isActive())
                        continue;
                    bound.allJoints.push_back(joint.index);
                    // Joints are in topological order: the subtree of j comes after it. Link
                    // origins below it are at most this far from its origin (which is on its axis).
                    std::fill(distance.begin(), distance.end(), -1.0);
                    distance[static_cast<std::size_t>(joint.childLink)] = 0.0;
                    for (std::size_t k = j + 1; k < joints.size(); ++k)
                    {
                        const scene::Joint &below = joints[k];
                        const double parent = distance[static_cast<std::size_t>(below.parentLink)];
                        if (parent < 0.0)
                            continue;
                        const double travel = below.type == scene::JointType::Prismatic
                                                  ? std::max(std::abs(below.lower), std::abs(below.upper))
                                                  : 0.0;
                        distance[static_cast<std::size_t>(below.childLink)] =
                            parent + below.X_parent_joint.translation().norm() + travel;
                    }
                    double reach = 0.0;
                    for (std::size_t l = 0; l < links.size(); ++l)
                        if (distance[l] >= 0.0)
                        {
                            bound.linkJoints[l].push_back(joint.index);
                            if (linkRadius[l] >= 0.0)
                                reach = std::max(reach, distance[l] + linkRadius[l]);
                        }
                    bound.rho[joint.index] = joint.type == scene::JointType::Prismatic ? 1.0 : reach;
                }
                for (std::vector<int> &above : bound.linkJoints)
                    std::sort(above.begin(), above.end());  // for set_symmetric_difference (pairMotion)
                const scene::Trajectory &trajectory = *eval.trajectory;
                bound.travel.resize(trajectory.positions.size());
                bound.travel[0] = Eigen::VectorXd::Zero(model.dof());
                for (std::size_t k = 1; k < trajectory.positions.size(); ++k)
                    bound.travel[k] =
                        bound.travel[k - 1] + (trajectory.positions[k] - trajectory.positions[k - 1]).cwiseAbs();
                return bound;
            }

            /** Parts: one group each (parts are checked against each other), in their true
                shapes (tracker issue 29: shrinking hides overlaps, deepest at edges and corners). */
            void addParts()
            {
                for (std::size_t p = 0; p < parts_.size(); ++p)
                {
                    const Part &part = parts_[p];
                    const scene::GroupId group = world_.addGroup("part:" + part.name, scene::BodyKind::Part);
                    scene::PlacedShape shape;
                    shape.shape = part.shape;
                    const scene::BodyId body = world_.addBody(group, part.name, {shape}, part.X_world_start);
                    named(body, part.name, "part " + quoted(part.name)).part = static_cast<int>(p);
                    partBodies_.push_back(body);
                    partGroups_.push_back(group);
                    allGroups_.push_back(group);
                }
                partPose_.resize(parts_.size());
                carrierAt_.assign(parts_.size(), -1);
            }

            /** The designed contacts of the problem, then one contact per robot and part it
                carries, with every grasp it holds the part by. */
            void addContacts()
            {
                for (const DesignedContact &designed : designedContacts(problem_))
                {
                    Contact c;
                    c.part = designed.part;
                    c.a = partBodies_[designed.part];
                    c.X_world_part = designed.where == DesignedContact::Where::Start
                                         ? parts_[designed.part].X_world_start
                                         : parts_[designed.part].X_world_goal;
                    if (designed.otherPart >= 0)
                    {
                        c.b = partBodies_[static_cast<std::size_t>(designed.otherPart)];
                        c.otherPart = designed.otherPart;
                    }
                    else
                        c.b = designed.staticBody >= 0 ? staticBodies_[static_cast<std::size_t>(designed.staticBody)]
                                                       : ground_;
                    if (c.b.valid())
                        contacts_.push_back(c);
                }
                for (std::size_t p = 0; p < parts_.size(); ++p)
                    for (const PartPhase &phase : plan_.partPhases[p])
                    {
                        if (phase.mode != PartPhase::Mode::Carried || !toolBodies_[phase.robot].valid())
                            continue;
                        auto it = std::find_if(contacts_.begin(), contacts_.end(), [&](const Contact &c) {
                            return c.robot == static_cast<int>(phase.robot) && c.part == p;
                        });
                        if (it == contacts_.end())
                        {
                            Contact c;
                            c.a = partBodies_[p];
                            c.b = toolBodies_[phase.robot];
                            c.part = p;
                            c.robot = static_cast<int>(phase.robot);
                            it = contacts_.insert(contacts_.end(), c);
                        }
                        it->X_ee_part.push_back(phase.X_ee_part);
                    }
                // The body pairs, once: updateContacts runs at every checked time.
                for (const Contact &c : contacts_)
                    contactPairs_.emplace_back(c.a.value, c.b.value);
                std::sort(contactPairs_.begin(), contactPairs_.end());
                contactPairs_.erase(std::unique(contactPairs_.begin(), contactPairs_.end()), contactPairs_.end());
                for (Contact &c : contacts_)
                    c.pair = static_cast<std::size_t>(std::lower_bound(contactPairs_.begin(), contactPairs_.end(),
                                                                       std::make_pair(c.a.value, c.b.value)) -
                                                      contactPairs_.begin());
                pairTolerant_.assign(contactPairs_.size(), 0);
                for (std::size_t i = 0; i < contactPairs_.size(); ++i)
                    pairTolerant_[i] = world_.contactTolerance(scene::BodyId{contactPairs_[i].first},
                                                               scene::BodyId{contactPairs_[i].second}) > 0.0;
                pairActive_.assign(contactPairs_.size(), 0);
            }

            // ---- the sweep's times ----

            /** The base times of the sweep: every multiple of timeStep, every trajectory point and
                every phase start up to the end (or \a until). */
            std::vector<double> sampleTimes(double until) const
            {
                const double end = std::min(endTime_, until);
                std::vector<double> times;
                const double step = options_.timeStep;
                const auto steps = static_cast<std::size_t>(std::floor(end / step + 1e-9));
                times.reserve(steps + 2);
                for (std::size_t k = 0; k <= steps; ++k)
                    times.push_back(std::min(end, static_cast<double>(k) * step));
                times.push_back(end);
                const auto add = [&](double t) {
                    if (t >= 0.0 && t <= end)
                        times.push_back(t);
                };
                for (const scene::Trajectory &trajectory : plan_.robotTrajectories)
                    for (double t : trajectory.times)
                        add(t);
                for (const std::vector<PartPhase> &phases : plan_.partPhases)
                    for (const PartPhase &phase : phases)
                        add(phase.start);
                std::sort(times.begin(), times.end());
                times.erase(std::unique(times.begin(), times.end(), [](double a, double b) { return b - a <= 1e-12; }),
                            times.end());
                return times;
            }

        public:
            /** The sample times, split so that no point of any robot moves more than
                maxPointMotion between two of them. */
            std::vector<double> baseTimes(double until)
            {
                const std::vector<double> samples = sampleTimes(until);
                std::vector<double> split;
                split.reserve(samples.size());
                for (std::size_t k = 0; k + 1 < samples.size(); ++k)
                {
                    double motion = 0.0;
                    for (std::size_t r = 0; r < robots_.size(); ++r)
                        motion = std::max(motion, robotMotion(r, samples[k], samples[k + 1]));
                    const double pieces = std::min(1e6, std::ceil(motion / options_.maxPointMotion));
                    split.push_back(samples[k]);
                    for (double i = 1; i < pieces; ++i)
                        split.push_back(samples[k] + (samples[k + 1] - samples[k]) * i / pieces);
                }
                split.push_back(samples.back());
                return split;
            }

        private:
            /** The farthest any point of robot r moves over [t0, t1]; leaves its travel at t0 and
                t1 in travelA_ / travelB_. */
            double robotMotion(std::size_t r, double t0, double t1)
            {
                bounds_[r].travelAt(*robots_[r].trajectory, t0, travelA_[r]);
                bounds_[r].travelAt(*robots_[r].trajectory, t1, travelB_[r]);
                return bounds_[r].rho.dot(travelB_[r] - travelA_[r]);
            }

            // ---- the state at a checked time ----

            /** Poses every robot and part at t (all of them when \a force) and notes in changed_
                what moved since the last checked time. */
            void poseAt(double t, bool force)
            {
                const std::size_t robotCount = robots_.size();
                changed_.assign(robotCount + parts_.size(), 0);
                for (std::size_t r = 0; r < robotCount; ++r)
                {
                    scene::interpolate(*robots_[r].trajectory, t, q_);
                    if (!force && q_ == lastQ_[r])
                        continue;
                    lastQ_[r] = q_;
                    robotGroups_[r]->update(world_, *robots_[r].kinematics, q_);
                    changed_[r] = 1;
                }
                for (std::size_t p = 0; p < parts_.size(); ++p)
                {
                    const std::vector<PartPhase> &phases = plan_.partPhases[p];
                    std::size_t &k = phaseCursor_[p];
                    while (k + 1 < phases.size() && phases[k + 1].start <= t)
                        ++k;
                    const PartPhase &phase = phases[k];
                    setCarrier(p, phase.mode == PartPhase::Mode::Carried ? static_cast<int>(phase.robot) : -1);
                    // Carried parts follow the tool of their carrier's last update (at t).
                    const Eigen::Isometry3d pose =
                        phase.mode == PartPhase::Mode::Resting
                            ? phase.X_world_part
                            : robots_[phase.robot].kinematics->toolPose(*robots_[phase.robot].endEffector) *
                                  phase.X_ee_part;
                    partPose_[p] = pose;
                    if (!force && pose.matrix() == lastPose_[p].matrix())
                        continue;
                    lastPose_[p] = pose;
                    world_.setBodyPose(partBodies_[p], pose);
                    changed_[robotCount + p] = 1;
                }
            }

            /** A robot's tool and the part it holds: allowed while it holds it. */
            void setCarrier(std::size_t p, int carrier)
            {
                if (carrierAt_[p] == carrier)
                    return;
                if (carrierAt_[p] >= 0 && toolBodies_[static_cast<std::size_t>(carrierAt_[p])].valid())
                    world_.setAllowedContact(toolBodies_[static_cast<std::size_t>(carrierAt_[p])], partBodies_[p],
                                             false);
                if (carrier >= 0 && toolBodies_[static_cast<std::size_t>(carrier)].valid())
                    world_.setAllowedContact(toolBodies_[static_cast<std::size_t>(carrier)], partBodies_[p], true);
                carrierAt_[p] = carrier;
            }

            bool near(const Eigen::Isometry3d &a, const Eigen::Isometry3d &b) const
            {
                return (a.translation() - b.translation()).norm() <= problem_.designedContactReach &&
                       angleBetween(a, b) <= problem_.designedContactAngle;
            }

            /** A tool on the face it grasps: turned as in the grasp and within reach of the
                grasp's plane along its approach axis (anywhere across the face: a tool comes
                down onto a face, or slides off it, not only at the grasp point). */
            bool onGraspedFace(const Eigen::Isometry3d &X_part_tool, const Eigen::Isometry3d &grasp) const
            {
                const Eigen::Vector3d approach = grasp.linear().col(2);
                return std::abs((X_part_tool.translation() - grasp.translation()).dot(approach)) <=
                           problem_.designedContactReach &&
                       angleBetween(X_part_tool, grasp) <= problem_.designedContactAngle;
            }

            /** A contact is active (has the tolerance) while near a pose where it touches by design. */
            bool isActive(const Contact &c) const
            {
                if (c.robot < 0)
                    return near(partPose_[c.part], c.X_world_part) &&
                           (c.otherPart < 0 || near(partPose_[static_cast<std::size_t>(c.otherPart)],
                                                    parts_[static_cast<std::size_t>(c.otherPart)].X_world_goal));
                // A tool at the part it grasps: while it holds it the contact is allowed outright
                // (the grasp check judges it); before a pick and after a release only with the
                // tolerance, near one of its grasps.
                bool active = false;
                if (carrierAt_[c.part] != c.robot)
                {
                    const RobotEval &robot = robots_[static_cast<std::size_t>(c.robot)];
                    const Eigen::Isometry3d X_world_tool = robot.kinematics->toolPose(*robot.endEffector);
                    const Eigen::Isometry3d X_part_tool = partPose_[c.part].inverse() * X_world_tool;
                    for (const Eigen::Isometry3d &grasp : c.X_ee_part)
                        active = active || onGraspedFace(X_part_tool, grasp.inverse());
                }
                return active;
            }

            void updateContacts()
            {
                for (Contact &c : contacts_)
                    c.active = isActive(c);
                // One body pair may have several designed contacts (a part on the ground at its
                // start and at its goal): it has the tolerance while any of them is near.
                std::fill(pairActive_.begin(), pairActive_.end(), 0);
                for (const Contact &c : contacts_)
                    pairActive_[c.pair] |= c.active ? 1 : 0;
                // Only this sweep sets these pairs' tolerances: pairTolerant_ is what the world has.
                for (std::size_t i = 0; i < contactPairs_.size(); ++i)
                {
                    if (pairTolerant_[i] == pairActive_[i])
                        continue;
                    world_.setContactTolerance(scene::BodyId{contactPairs_[i].first},
                                               scene::BodyId{contactPairs_[i].second},
                                               pairActive_[i] != 0 ? problem_.contactTolerance : 0.0);
                    pairTolerant_[i] = pairActive_[i];
                }
            }

            /** The groups to query after the first checked time: what moved since the last one
                or moves in the interval ahead (motion_). */
            std::vector<scene::GroupId> movingGroups(bool withChanged = true) const
            {
                const std::size_t robotCount = robots_.size();
                std::vector<scene::GroupId> query;
                for (std::size_t r = 0; r < robotCount; ++r)
                    if ((withChanged && changed_[r]) || motion_[r] > 0.0)
                        query.push_back(robotGroups_[r]->group());
                for (std::size_t p = 0; p < parts_.size(); ++p)
                    if ((withChanged && changed_[robotCount + p]) ||
                        (carrierAt_[p] >= 0 && motion_[static_cast<std::size_t>(carrierAt_[p])] > 0.0))
                        query.push_back(partGroups_[p]);
                return query;
            }

            // ---- collisions now, certification ahead ----

            /** Effective distances at t: each pair overlapping beyond its tolerance is a collision
                (reported once per pair), the rest go to \a close. False when the collector is
                full. */
            bool measurePairs(const std::vector<scene::CollisionPair> &pairs, double t, Collector &out,
                              std::vector<ClosePair> &close)
            {
                for (const scene::CollisionPair &pair : pairs)
                {
                    const scene::DistanceResult d = world_.distance(pair.a, pair.b);
                    const double tolerance = world_.contactTolerance(pair.a, pair.b);
                    const double effective = d.distance + tolerance - options_.clearance;
                    if (effective >= 0.0)
                    {
                        close.emplace_back(pair, effective);
                        continue;
                    }
                    const std::uint32_t a = std::min(pair.a.value, pair.b.value);
                    const std::uint32_t b = std::max(pair.a.value, pair.b.value);
                    if (!reportedPairs_.insert({a, b}).second)
                        continue;
                    const double depth = -d.distance;
                    out.add(Kind::Collision, t, info_[pair.a.value].subject, info_[pair.b.value].subject, depth,
                            tolerance,
                            "collision between " + info_[pair.a.value].text + " and " + info_[pair.b.value].text +
                                (depth >= 0.0 ? " (depth " + fmt(depth, 5) + " m"
                                              : " (apart by " + fmt(-depth, 5) + " m, less than the clearance " +
                                                    fmt(options_.clearance, 5) + " m") +
                                (tolerance > 0.0 ? ", designed contact tolerance " + fmt(tolerance, 4) + " m"
                                                 : std::string()) +
                                ")");
                    if (out.list().size() >= out.cap())
                        return false;
                }
                return true;
            }

            /** Motion of the given joints of robot r over the interval travelA_ / travelB_ hold. */
            double jointsMotion(std::size_t r, const std::vector<int> &indices) const
            {
                double m = 0.0;
                for (int j : indices)
                    m += bounds_[r].rho[j] * (travelB_[r][j] - travelA_[r][j]);
                return m;
            }

            /** The link that moves a body and (in \a robot) its robot; -1 for what no robot moves. */
            int linkOfBody(const BodyInfo &body, int &robot) const
            {
                robot = body.robot;
                if (body.part >= 0)
                {
                    robot = carrierAt_[static_cast<std::size_t>(body.part)];
                    return robot >= 0 ? robots_[static_cast<std::size_t>(robot)].endEffector->link : -1;
                }
                return body.link;
            }

            /** How far bodies a and b can move relative to each other over the interval. */
            double pairMotion(scene::BodyId a, scene::BodyId b) const
            {
                int robotA = -1, robotB = -1;
                const int linkA = linkOfBody(info_[a.value], robotA);
                const int linkB = linkOfBody(info_[b.value], robotB);
                if (robotA >= 0 && robotA == robotB)
                {
                    // Links of one robot: only the joints above one and not the other move them
                    // relative to each other.
                    const MotionBound &bound = bounds_[static_cast<std::size_t>(robotA)];
                    const std::vector<int> &aboveA = bound.linkJoints[static_cast<std::size_t>(linkA)];
                    const std::vector<int> &aboveB = bound.linkJoints[static_cast<std::size_t>(linkB)];
                    std::vector<int> only;
                    std::set_symmetric_difference(aboveA.begin(), aboveA.end(), aboveB.begin(), aboveB.end(),
                                                  std::back_inserter(only));
                    return jointsMotion(static_cast<std::size_t>(robotA), only);
                }
                double m = 0.0;
                if (robotA >= 0)
                    m += jointsMotion(
                        static_cast<std::size_t>(robotA),
                        bounds_[static_cast<std::size_t>(robotA)].linkJoints[static_cast<std::size_t>(linkA)]);
                if (robotB >= 0)
                    m += jointsMotion(
                        static_cast<std::size_t>(robotB),
                        bounds_[static_cast<std::size_t>(robotB)].linkJoints[static_cast<std::size_t>(linkB)]);
                return m;
            }

            /** The end of the interval from t: \a tNext halved until every close pair is
                certified clear over it. */
            double certifiedEnd(double t, double tNext, const std::vector<ClosePair> &close)
            {
                while (!close.empty())
                {
                    for (std::size_t r = 0; r < robots_.size(); ++r)
                    {
                        bounds_[r].travelAt(*robots_[r].trajectory, t, travelA_[r]);
                        bounds_[r].travelAt(*robots_[r].trajectory, tNext, travelB_[r]);
                    }
                    bool certified = true;
                    for (const auto &[pair, effective] : close)
                    {
                        const double m = pairMotion(pair.a, pair.b);
                        if (m > kMinMotion && effective - kSlack < m)
                        {
                            certified = false;
                            break;
                        }
                    }
                    if (certified || tNext - t < 1e-9)
                        break;
                    tNext = t + 0.5 * (tNext - t);
                }
                return tNext;
            }

            const Problem &problem_;
            const Plan &plan_;
            const ValidationOptions &options_;
            std::vector<RobotEval> &robots_;
            const std::vector<Part> &parts_;
            double endTime_;

            scene::CollisionWorld world_;
            std::vector<BodyInfo> info_;  // per body id
            scene::GroupId staticGroup_;
            scene::BodyId ground_;
            std::vector<scene::BodyId> staticBodies_;
            std::vector<std::unique_ptr<scene::RobotInstance>> instances_;
            std::vector<std::unique_ptr<scene::RobotCollisionGroup>> robotGroups_;
            std::vector<scene::GroupId> allGroups_;
            std::vector<scene::BodyId> toolBodies_;  // per robot
            std::vector<MotionBound> bounds_;        // per robot
            std::vector<scene::BodyId> partBodies_;
            std::vector<scene::GroupId> partGroups_;
            std::vector<Contact> contacts_;
            std::vector<std::pair<std::uint32_t, std::uint32_t>> contactPairs_;  // the contacts' body pairs, sorted
            std::vector<char> pairActive_;    // per contact pair: any of its contacts active now
            std::vector<char> pairTolerant_;  // per contact pair: the world gives it the tolerance

            // The state of the sweep.
            std::vector<Eigen::Isometry3d> partPose_;  // per part, at the checked time
            std::vector<int> carrierAt_;               // per part: its carrier or -1
            std::vector<Eigen::VectorXd> travelA_, travelB_;
            std::vector<Eigen::VectorXd> lastQ_;
            std::vector<Eigen::Isometry3d> lastPose_;
            std::vector<std::size_t> phaseCursor_;
            std::vector<char> changed_;   // robots, then parts: moved since the last checked time
            std::vector<double> motion_;  // per robot, over the interval ahead
            Eigen::VectorXd q_;
            std::set<std::pair<std::uint32_t, std::uint32_t>> reportedPairs_;
        };

        class Validator
        {
        public:
            Validator(const Problem &problem, const Plan &plan, const ValidationOptions &options)
              : problem_(problem), plan_(plan), options_(options)
            {}

            ValidationReport run()
            {
                ValidationReport report;
                Collector structure(options_);
                if (!checkStructure(structure))
                {
                    finish(report, {&structure});
                    return report;
                }
                endTime_ = plan_.endTime();
                Collector robots(options_), parts(options_), collisions(options_);
                checkRobots(robots);
                checkParts(parts);
                if (options_.checkCollisions)
                {
                    // Only the earliest violation is reported by default: the sweep need not go
                    // past the earliest one found by the cheap checks.
                    const double until = options_.collectAll
                                             ? kInf
                                             : std::min({structure.earliest(), robots.earliest(), parts.earliest()});
                    checkCollisions(collisions, until, report);
                }
                finish(report, {&structure, &robots, &parts, &collisions});
                return report;
            }

        private:
            void finish(ValidationReport &report, std::initializer_list<Collector *> collectors) const
            {
                for (Collector *c : collectors)
                    report.violations.insert(report.violations.end(), c->list().begin(), c->list().end());
                std::stable_sort(report.violations.begin(), report.violations.end(),
                                 [](const Violation &a, const Violation &b) { return a.time < b.time; });
                const std::size_t cap = options_.collectAll ? options_.maxViolations : 1;
                if (report.violations.size() > cap)
                    report.violations.resize(cap);
                report.ok = report.violations.empty();
            }

            // ---- 1. structure -------------------------------------------------------------------

            /** False when evaluating the plan is impossible (the rest of the checks need sizes,
                finite numbers and ordered times). Tasks and placement order only add
                violations. */
            bool checkStructure(Collector &out)
            {
                try
                {
                    problem_.validate();
                }
                catch (const std::exception &e)
                {
                    out.add(Kind::Structure, 0.0, problem_.name, "", 0, 0, std::string("invalid problem: ") + e.what());
                    return false;
                }
                const std::size_t nR = problem_.robots.size();
                const std::size_t nP = problem_.building.parts.size();
                bool evaluable = true;
                if (plan_.robotTrajectories.size() != nR)
                {
                    out.add(Kind::Structure, 0.0, "", "", static_cast<double>(plan_.robotTrajectories.size()),
                            static_cast<double>(nR),
                            std::to_string(plan_.robotTrajectories.size()) + " robot trajectories for " +
                                std::to_string(nR) + " robots");
                    return false;
                }
                if (plan_.partPhases.size() != nP)
                {
                    out.add(Kind::Structure, 0.0, "", "", static_cast<double>(plan_.partPhases.size()),
                            static_cast<double>(nP),
                            std::to_string(plan_.partPhases.size()) + " part phase lists for " + std::to_string(nP) +
                                " parts");
                    return false;
                }
                robots_.resize(nR);
                for (std::size_t r = 0; r < nR; ++r)
                    evaluable = checkRobotStructure(r, out) && evaluable;
                for (std::size_t p = 0; p < nP; ++p)
                    evaluable = checkPartStructure(p, out) && evaluable;
                if (!evaluable)
                    return false;

                // Schedule metadata: not needed to evaluate the plan, but the CLI prints it.
                for (std::size_t i = 0; i < plan_.tasks.size(); ++i)
                {
                    const TaskRecord &task = plan_.tasks[i];
                    if (task.robot >= nR || task.part >= nP || !std::isfinite(task.start) || !std::isfinite(task.end) ||
                        task.start > task.end)
                        out.add(Kind::Structure, std::isfinite(task.end) ? task.end : 0.0, "", "", 0, 0,
                                "task " + std::to_string(i) + " (" + scene::toString(task.kind) + ") names robot " +
                                    std::to_string(task.robot) + " and part " + std::to_string(task.part) + " from " +
                                    fmt(task.start) + " s to " + fmt(task.end) + " s: unknown index or bad times");
                }
                std::vector<bool> listed(nP, false);
                for (std::size_t part : plan_.placementOrder)
                {
                    if (part >= nP || listed[part])
                    {
                        out.add(Kind::Structure, 0.0, part < nP ? problem_.building.parts[part].name : "", "",
                                static_cast<double>(part), 0,
                                "placement order names part " + std::to_string(part) +
                                    (part < nP ? " twice" : ", which does not exist"));
                        break;
                    }
                    listed[part] = true;
                }
                return true;
            }

            bool checkRobotStructure(std::size_t r, Collector &out)
            {
                const RobotSetup &setup = problem_.robots[r];
                const scene::Trajectory &trajectory = plan_.robotTrajectories[r];
                const int dof = setup.model->dof();
                const std::string who = "robot " + quoted(setup.name);
                if (trajectory.times.empty() || trajectory.times.size() != trajectory.positions.size())
                {
                    out.add(Kind::Structure, 0.0, setup.name, "", static_cast<double>(trajectory.times.size()),
                            static_cast<double>(trajectory.positions.size()),
                            who + ": trajectory has " + std::to_string(trajectory.times.size()) + " times and " +
                                std::to_string(trajectory.positions.size()) + " positions (need >= 1, equal)");
                    return false;
                }
                if (trajectory.times.front() != 0.0)
                {
                    out.add(Kind::Structure, trajectory.times.front(), setup.name, "", trajectory.times.front(), 0.0,
                            who + ": trajectory starts at " + fmt(trajectory.times.front(), 6) + " s, not at 0");
                    return false;
                }
                for (std::size_t i = 0; i < trajectory.times.size(); ++i)
                {
                    const double t = trajectory.times[i];
                    const Eigen::VectorXd &q = trajectory.positions[i];
                    if (q.size() != dof)
                    {
                        out.add(Kind::Structure, std::isfinite(t) ? t : 0.0, setup.name, "",
                                static_cast<double>(q.size()), dof,
                                who + ": point " + std::to_string(i) + " has " + std::to_string(q.size()) +
                                    " values, the model has " + std::to_string(dof) + " joints");
                        return false;
                    }
                    if (!std::isfinite(t))
                    {
                        out.add(Kind::Structure, 0.0, setup.name, "", t, 0,
                                who + ": point " + std::to_string(i) + " has a non-finite time");
                        return false;
                    }
                    if (!q.allFinite())
                    {
                        out.add(Kind::Discontinuity, t, setup.name, "", 0, 0,
                                who + ": point " + std::to_string(i) + " has non-finite joint positions");
                        return false;
                    }
                    if (i == 0)
                        continue;
                    const double t0 = trajectory.times[i - 1];
                    if (t > t0)
                        continue;
                    const double jump = (q - trajectory.positions[i - 1]).cwiseAbs().maxCoeff();
                    if (t == t0 && jump > options_.velocitySlack)
                        out.add(Kind::Discontinuity, t, setup.name, "", jump, options_.velocitySlack,
                                who + ": jumps by " + fmt(jump, 6) + " (rad or m) in zero time (points " +
                                    std::to_string(i - 1) + " and " + std::to_string(i) + ")");
                    else
                        out.add(Kind::Structure, t, setup.name, "", t, t0,
                                who + ": trajectory times not strictly increasing (point " + std::to_string(i) +
                                    " at " + fmt(t, 6) + " s after " + fmt(t0, 6) + " s)");
                    return false;
                }

                RobotEval &eval = robots_[r];
                eval.setup = &setup;
                eval.trajectory = &trajectory;
                eval.endEffector = &setup.model->endEffector(setup.endEffectorName());
                eval.kinematics = std::make_unique<scene::Kinematics>(setup.model, setup.X_world_base);
                eval.jointNames.clear();
                eval.jointUnits.clear();
                for (const std::string &joint : setup.model->variableNames())
                    eval.jointNames.push_back(scene::qualifiedName(setup.name, joint));
                for (int index : setup.model->activeJoints())
                    eval.jointUnits.push_back(setup.model->joint(index).type == scene::JointType::Prismatic ? "m"
                                                                                                            : "rad");
                return true;
            }

            bool checkPartStructure(std::size_t p, Collector &out)
            {
                const Part &part = problem_.building.parts[p];
                const std::vector<PartPhase> &phases = plan_.partPhases[p];
                const std::string who = "part " + quoted(part.name);
                if (phases.empty())
                {
                    out.add(Kind::Structure, 0.0, part.name, "", 0, 0, who + ": no phases");
                    return false;
                }
                const PartPhase &first = phases.front();
                if (!(first.start <= 0.0) || first.mode != PartPhase::Mode::Resting)
                {
                    out.add(Kind::Structure, std::isfinite(first.start) ? first.start : 0.0, part.name, "", first.start,
                            0.0, who + ": the first phase must rest at the start pose from t <= 0");
                    return false;
                }
                const double dp = (first.X_world_part.translation() - part.X_world_start.translation()).norm();
                const double da = angleBetween(first.X_world_part, part.X_world_start);
                if (!(dp <= options_.positionTolerance && da <= options_.angleTolerance))
                {
                    out.add(Kind::Structure, 0.0, part.name, "", dp, options_.positionTolerance,
                            who + ": first phase rests " + jumpText(dp, da) + " away from the start pose" +
                                toleranceText());
                    return false;
                }
                for (std::size_t k = 0; k < phases.size(); ++k)
                {
                    const PartPhase &phase = phases[k];
                    const std::string which = who + ": phase " + std::to_string(k);
                    if (k > 0 && !(std::isfinite(phase.start) && phase.start > phases[k - 1].start))
                    {
                        out.add(Kind::Structure, std::isfinite(phase.start) ? phase.start : 0.0, part.name, "",
                                phase.start, phases[k - 1].start,
                                which + " starts at " + fmt(phase.start, 6) +
                                    " s, not after the previous phase (phase starts must increase strictly)");
                        return false;
                    }
                    if (phase.mode == PartPhase::Mode::Carried && phase.robot >= problem_.robots.size())
                    {
                        out.add(
                            Kind::Structure, phase.start, part.name, "", static_cast<double>(phase.robot),
                            static_cast<double>(problem_.robots.size()),
                            which + " is carried by robot " + std::to_string(phase.robot) + ", which does not exist");
                        return false;
                    }
                    const Eigen::Isometry3d &X =
                        phase.mode == PartPhase::Mode::Carried ? phase.X_ee_part : phase.X_world_part;
                    if (!X.matrix().allFinite())
                    {
                        out.add(Kind::Structure, phase.start, part.name, "", 0, 0, which + " has a non-finite pose");
                        return false;
                    }
                }
                return true;
            }

            // ---- 2. robots ----------------------------------------------------------------------

            void checkRobots(Collector &out)
            {
                for (RobotEval &eval : robots_)
                {
                    const scene::RobotModel &model = *eval.setup->model;
                    const scene::Trajectory &trajectory = *eval.trajectory;
                    const std::string who = "robot " + quoted(eval.setup->name);

                    const Eigen::VectorXd q0 = eval.setup->initialConfiguration();
                    Eigen::Index j0 = 0;
                    const double d0 = (trajectory.positions.front() - q0).cwiseAbs().maxCoeff(&j0);
                    if (d0 > options_.configurationTolerance)
                        out.add(Kind::Discontinuity, 0.0, eval.jointNames[static_cast<std::size_t>(j0)], "", d0,
                                options_.configurationTolerance,
                                who + ": the trajectory starts " + fmt(d0, 6) +
                                    " away from the initial configuration"
                                    " (joint " +
                                    quoted(eval.jointNames[static_cast<std::size_t>(j0)]) + ")");

                    std::size_t limitViolations = 0, speedViolations = 0;
                    const Eigen::VectorXd &lower = model.lowerLimits();
                    const Eigen::VectorXd &upper = model.upperLimits();
                    const Eigen::VectorXd &vmax = model.velocityLimits();
                    for (std::size_t i = 0; i < trajectory.times.size(); ++i)
                    {
                        const double t = trajectory.times[i];
                        const Eigen::VectorXd &q = trajectory.positions[i];
                        for (Eigen::Index j = 0; j < q.size() && limitViolations < out.cap(); ++j)
                        {
                            const double tol = options_.jointLimitTolerance;
                            if (q[j] >= lower[j] - tol && q[j] <= upper[j] + tol)
                                continue;
                            const bool below = q[j] < lower[j] - tol;
                            const std::string &joint = eval.jointNames[static_cast<std::size_t>(j)];
                            const double bound = below ? lower[j] : upper[j];
                            out.add(Kind::JointLimit, t, joint, "", q[j], bound,
                                    who + ": joint " + quoted(joint) + " at " + fmt(q[j], 5) + (below ? " < " : " > ") +
                                        (below ? "lower" : "upper") + " limit " + fmt(bound, 5) + " " +
                                        eval.jointUnits[static_cast<std::size_t>(j)]);
                            ++limitViolations;
                        }
                        if (i == 0 || speedViolations >= out.cap())
                            continue;
                        const double t0 = trajectory.times[i - 1];
                        const double dt = t - t0;
                        const Eigen::VectorXd dq = (q - trajectory.positions[i - 1]).cwiseAbs();
                        double worstExcess = 0.0;
                        Eigen::Index worst = -1;
                        for (Eigen::Index j = 0; j < dq.size(); ++j)
                        {
                            const double allowed =
                                vmax[j] * (1.0 + options_.velocityTolerance) * dt + options_.velocitySlack;
                            if (dq[j] > allowed && dq[j] - allowed > worstExcess)
                            {
                                worstExcess = dq[j] - allowed;
                                worst = j;
                            }
                        }
                        if (worst < 0)
                            continue;
                        const std::string &joint = eval.jointNames[static_cast<std::size_t>(worst)];
                        const double speed = dq[worst] / dt;
                        out.add(Kind::Velocity, t0, joint, "", speed, vmax[worst],
                                who + ": joint " + quoted(joint) + " moves at " + fmt(speed, 4) + " > " +
                                    fmt(vmax[worst], 4) + " " + eval.jointUnits[static_cast<std::size_t>(worst)] +
                                    "/s from " + fmt(t0) + " s to " + fmt(t) + " s");
                        ++speedViolations;
                    }
                }
            }

            // ---- 3. parts -----------------------------------------------------------------------

            /** The part's pose at t according to phase k (which must be in effect at t or end
                there). */
            Eigen::Isometry3d phasePose(const PartPhase &phase, double t)
            {
                if (phase.mode == PartPhase::Mode::Resting)
                    return phase.X_world_part;
                return robots_[phase.robot].toolPoseAt(t, scratchQ_) * phase.X_ee_part;
            }

            bool close(const Eigen::Isometry3d &a, const Eigen::Isometry3d &b, double &dp, double &da) const
            {
                dp = (a.translation() - b.translation()).norm();
                da = angleBetween(a, b);
                return dp <= options_.positionTolerance && da <= options_.angleTolerance;
            }

            static std::string jumpText(double dp, double da)
            {
                return fmt(dp, 4) + " m / " + fmt(da * 180.0 / kPi, 2) + " deg";
            }

            std::string toleranceText() const
            {
                return " (tolerance " + fmt(options_.positionTolerance, 4) + " m / " +
                       fmt(options_.angleTolerance * 180.0 / kPi, 2) + " deg)";
            }

            void checkParts(Collector &out)
            {
                const std::vector<Part> &parts = problem_.building.parts;
                const std::size_t nP = parts.size();
                // atGoal[p][k]: phase k of part p rests at the part's goal.
                std::vector<std::vector<bool>> atGoal(nP);
                std::vector<double> goalTime(nP, kInf);
                std::vector<std::size_t> goalPhase(nP, 0);
                for (std::size_t p = 0; p < nP; ++p)
                {
                    const std::vector<PartPhase> &phases = plan_.partPhases[p];
                    atGoal[p].resize(phases.size(), false);
                    for (std::size_t k = 0; k < phases.size(); ++k)
                    {
                        double dp = 0.0, da = 0.0;
                        atGoal[p][k] = phases[k].mode == PartPhase::Mode::Resting &&
                                       close(phases[k].X_world_part, parts[p].X_world_goal, dp, da);
                        if (atGoal[p][k] && goalTime[p] == kInf)
                        {
                            goalTime[p] = k == 0 ? 0.0 : phases[k].start;
                            goalPhase[p] = k;
                        }
                    }
                }

                for (std::size_t p = 0; p < nP; ++p)
                {
                    checkPartTransitions(p, out);

                    const Part &part = parts[p];
                    const std::vector<PartPhase> &phases = plan_.partPhases[p];
                    const std::string who = "part " + quoted(part.name);
                    if (goalTime[p] == kInf)
                    {
                        const PartPhase &last = phases.back();
                        std::string where;
                        double dp = kInf;
                        if (last.mode == PartPhase::Mode::Carried)
                            where = "is still carried by robot " + quoted(problem_.robots[last.robot].name);
                        else
                        {
                            double da = 0.0;
                            close(last.X_world_part, part.X_world_goal, dp, da);
                            where = "rests " + jumpText(dp, da) + " away from its goal" + toleranceText() + ",";
                        }
                        out.add(Kind::NotAtGoal, endTime_, part.name, "", dp, options_.positionTolerance,
                                who + " " + where + " at the end of the plan");
                        continue;
                    }
                    // Once at its goal a part stays: what rests on it would lose its support.
                    const std::size_t k = goalPhase[p];
                    if (k + 1 < phases.size())
                        out.add(Kind::NotAtGoal, phases[k + 1].start, part.name, "", 0, 0,
                                who + " leaves its goal (reached at " + fmt(goalTime[p]) + " s)");

                    const double t = goalTime[p];
                    PlacedSet placed(nP, false);
                    for (std::size_t o = 0; o < nP; ++o)
                        placed[o] = o != p && goalTime[o] <= t && atGoal[o][phaseIndexAt(plan_.partPhases[o], t)];
                    // The planner's support rule, static supports (stands) included.
                    if (!graph_)
                        graph_ = std::make_unique<AssemblyGraph>(assemblyGraph(problem_));
                    if (!graph_->isSupported(p, placed))
                    {
                        std::string placedNames;
                        for (std::size_t n : graph_->neighbours(p))
                            if (placed[n])
                                placedNames += (placedNames.empty() ? "" : ", ") + quoted(parts[n].name);
                        out.add(Kind::Unsupported, t, part.name, "", 0, 0,
                                who +
                                    " reaches its goal unsupported (neither on the ground nor on a placed part below"
                                    "; placed neighbours: " +
                                    (placedNames.empty() ? std::string("none") : placedNames) + ")");
                    }
                }
                checkCarriers(out);
            }

            void checkPartTransitions(std::size_t p, Collector &out)
            {
                const Part &part = problem_.building.parts[p];
                const std::vector<PartPhase> &phases = plan_.partPhases[p];
                const std::string who = "part " + quoted(part.name);
                const double skin = problem_.contactSkin;
                std::size_t reported = 0;
                for (std::size_t k = 1; k < phases.size() && reported < out.cap(); ++k)
                {
                    const PartPhase &previous = phases[k - 1];
                    const PartPhase &phase = phases[k];
                    const double t = phase.start;
                    const Eigen::Isometry3d before = phasePose(previous, t);
                    double dp = 0.0, da = 0.0;
                    if (phase.mode == PartPhase::Mode::Resting)
                    {
                        if (!close(before, phase.X_world_part, dp, da))
                        {
                            const std::string what =
                                previous.mode == PartPhase::Mode::Carried
                                    ? "when robot " + quoted(problem_.robots[previous.robot].name) + " places it"
                                    : "while resting";
                            out.add(Kind::Teleport, t, part.name, "", dp, options_.positionTolerance,
                                    who + " jumps by " + jumpText(dp, da) + " " + what + toleranceText());
                            ++reported;
                        }
                        continue;
                    }
                    RobotEval &taker = robots_[phase.robot];
                    const Eigen::Isometry3d X_world_tool = taker.toolPoseAt(t, scratchQ_);
                    const Eigen::Isometry3d after = X_world_tool * phase.X_ee_part;
                    const std::string how = previous.mode == PartPhase::Mode::Carried
                                                ? "takes it from robot " + quoted(problem_.robots[previous.robot].name)
                                                : "picks it";
                    const std::string robotName = quoted(taker.setup->name);
                    if (!close(before, after, dp, da))
                    {
                        out.add(Kind::Teleport, t, part.name, taker.setup->name, dp, options_.positionTolerance,
                                who + " jumps by " + jumpText(dp, da) + " when robot " + robotName + " " + how +
                                    toleranceText());
                        ++reported;
                        continue;
                    }
                    // The tool must touch the part it holds: its origin relative to the part.
                    const Eigen::Isometry3d X_part_ee = phase.X_ee_part.inverse();
                    const double sd = pointShapeSignedDistance(X_part_ee.translation(), part.shape);
                    const double tol = options_.graspTolerance + skin;
                    const scene::EndEffector &ee = *taker.endEffector;
                    if (ee.type == scene::EndEffectorType::Vacuum && !(std::abs(sd) <= tol))
                    {
                        out.add(Kind::GraspDetached, t, part.name, taker.setup->name, std::abs(sd), tol,
                                who + ": robot " + robotName + " " + how + " with its vacuum tool " +
                                    fmt(std::abs(sd), 4) + " m " + (sd < 0 ? "inside" : "away from") +
                                    " the part's surface (tolerance " + fmt(tol, 4) + " m)");
                        ++reported;
                    }
                    else if (ee.type == scene::EndEffectorType::TwoFinger)
                    {
                        const double width = shapeWidth(X_part_ee.linear().col(1), part.shape);
                        if (!(sd <= tol))
                        {
                            out.add(Kind::GraspDetached, t, part.name, taker.setup->name, sd, tol,
                                    who + ": robot " + robotName + " " + how + " with its gripper centre " +
                                        fmt(sd, 4) + " m outside the part (tolerance " + fmt(tol, 4) + " m)");
                            ++reported;
                        }
                        else if (!(width <= ee.maxOpening + options_.graspTolerance &&
                                   width >= ee.minOpening - options_.graspTolerance))
                        {
                            out.add(Kind::GraspDetached, t, part.name, taker.setup->name, width, ee.maxOpening,
                                    who + ": robot " + robotName + " " + how + " across a width of " + fmt(width, 4) +
                                        " m, its gripper opens " + fmt(ee.minOpening, 4) + " .. " +
                                        fmt(ee.maxOpening, 4) + " m");
                            ++reported;
                        }
                    }
                }
            }

            /** A robot holds at most one part at a time. */
            void checkCarriers(Collector &out)
            {
                struct Hold
                {
                    std::size_t robot, part;
                    double start, end;
                };
                std::vector<Hold> holds;
                for (std::size_t p = 0; p < plan_.partPhases.size(); ++p)
                {
                    const std::vector<PartPhase> &phases = plan_.partPhases[p];
                    for (std::size_t k = 0; k < phases.size(); ++k)
                        if (phases[k].mode == PartPhase::Mode::Carried)
                            holds.push_back({phases[k].robot, p, phases[k].start,
                                             k + 1 < phases.size() ? phases[k + 1].start : kInf});
                }
                std::sort(holds.begin(), holds.end(), [](const Hold &a, const Hold &b) {
                    return a.robot != b.robot ? a.robot < b.robot : a.start < b.start;
                });
                for (std::size_t i = 1; i < holds.size(); ++i)
                {
                    const Hold &a = holds[i - 1];
                    const Hold &b = holds[i];
                    if (a.robot != b.robot || b.start >= a.end)
                        continue;
                    const std::string &pa = problem_.building.parts[a.part].name;
                    const std::string &pb = problem_.building.parts[b.part].name;
                    out.add(Kind::Structure, b.start, pa, pb, 0, 0,
                            "robot " + quoted(problem_.robots[a.robot].name) + " holds parts " + quoted(pa) + " and " +
                                quoted(pb) + " at once");
                }
            }

            // ---- 4. collisions ------------------------------------------------------------------

            void checkCollisions(Collector &out, double until, ValidationReport &report)
            {
                CollisionSweep sweep(problem_, plan_, options_, robots_, endTime_);
                const std::vector<double> base = sweep.baseTimes(until);
                // Stretches only when nothing cheaper found a violation (the sweep then runs to
                // the end) and each thread gets some thousands of base times.
                const std::size_t threads =
                    until == kInf ? std::min<std::size_t>(options_.threads, base.size() / kBaseTimesPerThread) : 1;
                if (threads > 1 && sweep.runInStretches(base, threads, report))
                {
                    report.sweepThreads = threads;
                    return;
                }
                sweep.run(out, base, report);
            }

            const Problem &problem_;
            const Plan &plan_;
            const ValidationOptions &options_;
            std::vector<RobotEval> robots_;
            std::unique_ptr<AssemblyGraph> graph_;
            Eigen::VectorXd scratchQ_;
            double endTime_{0.0};
        };

        void checkOptions(const ValidationOptions &o)
        {
            const auto nonNegative = [](double v) { return std::isfinite(v) && v >= 0.0; };
            if (!(std::isfinite(o.timeStep) && o.timeStep > 0.0))
                throw std::invalid_argument("ValidationOptions::timeStep must be positive and finite");
            if (!(std::isfinite(o.maxPointMotion) && o.maxPointMotion > 0.0))
                throw std::invalid_argument("ValidationOptions::maxPointMotion must be positive and finite");
            if (!(nonNegative(o.clearance) && o.clearance <= 0.01))
                throw std::invalid_argument("ValidationOptions::clearance must lie in [0, 0.01]");
            if (!nonNegative(o.positionTolerance) || !nonNegative(o.angleTolerance) ||
                !nonNegative(o.velocityTolerance) || !nonNegative(o.velocitySlack) ||
                !nonNegative(o.jointLimitTolerance) || !nonNegative(o.configurationTolerance) ||
                !nonNegative(o.graspTolerance) || !nonNegative(o.groundContactDistance))
                throw std::invalid_argument("ValidationOptions: tolerances must be finite and >= 0");
            if (o.maxViolations < 1)
                throw std::invalid_argument("ValidationOptions::maxViolations must be >= 1");
            if (o.threads < 1 || o.threads > 64)
                throw std::invalid_argument("ValidationOptions::threads must lie in [1, 64]");
        }
    }  // namespace

    ValidationReport validatePlan(const Problem &problem, const Plan &plan, const ValidationOptions &options)
    {
        checkOptions(options);
        const auto start = std::chrono::steady_clock::now();
        Validator validator(problem, plan, options);
        ValidationReport report = validator.run();
        report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        return report;
    }
}  // namespace stamp::tamp
