// SPDX-License-Identifier: BSD-3-Clause
// plan_penetration: an independent check of a plan's geometry (tracker issue 29), written apart
// from the plan validator's sweep: its own FCL objects for the true shapes (robot links from the
// model's collision shapes, parts, the ground slab, static bodies), FCL's own broad phase and
// boolean collide, its own time sampling (a fixed step, halved wherever any body actually moved
// more than --motion between two samples, measured from the forward kinematics), and its own
// depth measure: the shortest translation, over 98 directions, that frees the pair (bisection on
// FCL's boolean test), an upper bound of the penetration depth. It shares only the plan file
// reader and the forward kinematics (scene::Kinematics) with the project.
//
// Usage: plan_penetration PLAN.json... [--step S] [--motion M] [--threshold D]
// For each plan: one line with the deepest overlap outside designed contacts, the deepest
// designed contact, the number of overlap episodes deeper than the threshold outside designed
// contacts, and the samples taken; exit 1 if any plan has such an episode.
#include <stamp/tamp/PlanIO.h>
#include <stamp/tamp/Problem.h>

#include <stamp/scene/Kinematics.h>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace
{
    using namespace stamp;
    using tamp::DesignedContact;

    std::shared_ptr<fcl::CollisionGeometryd> geometry(const scene::Shape &shape)
    {
        switch (shape.type)
        {
            case scene::Shape::Type::Box:
                return std::make_shared<fcl::Boxd>(shape.size.x(), shape.size.y(), shape.size.z());
            case scene::Shape::Type::Cylinder:
                return std::make_shared<fcl::Cylinderd>(shape.radius, shape.length);
            case scene::Shape::Type::Sphere:
                return std::make_shared<fcl::Sphered>(shape.radius);
            case scene::Shape::Type::Capsule:
                return std::make_shared<fcl::Capsuled>(shape.radius, shape.length);
            case scene::Shape::Type::Mesh:
                break;
        }
        throw std::runtime_error("plan_penetration: meshes are not supported");
    }

    /** One rigid body: shapes at offsets, a pose, who moves it. */
    struct Body
    {
        std::string name;
        enum class Kind
        {
            Static,
            Link,
            Part
        } kind{Kind::Static};
        int robot{-1}, link{-1}, part{-1}, staticIndex{-1};  // staticIndex -1 with Static: ground
        std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
        std::vector<Eigen::Isometry3d> offsets;
        double radius{0.0};  // about the body origin
        Eigen::Isometry3d pose{Eigen::Isometry3d::Identity()};

        void add(const scene::Shape &shape, const Eigen::Isometry3d &offset)
        {
            objects.push_back(std::make_unique<fcl::CollisionObjectd>(geometry(shape)));
            objects.back()->setUserData(this);
            offsets.push_back(offset);
            double r = 0.0;
            if (shape.type == scene::Shape::Type::Box)
                r = 0.5 * shape.size.norm();
            else if (shape.type == scene::Shape::Type::Cylinder)
                r = std::hypot(shape.radius, 0.5 * shape.length);
            else if (shape.type == scene::Shape::Type::Capsule)
                r = shape.radius + 0.5 * shape.length;
            else
                r = shape.radius;
            radius = std::max(radius, offset.translation().norm() + r);
        }
        void setPose(const Eigen::Isometry3d &X)
        {
            pose = X;
            for (std::size_t i = 0; i < objects.size(); ++i)
            {
                const Eigen::Isometry3d Xs = X * offsets[i];
                objects[i]->setTransform(Xs.linear(), Xs.translation());
                objects[i]->computeAABB();
            }
        }
    };

    bool collide(Body &a, Body &b)
    {
        for (auto &oa : a.objects)
            for (auto &ob : b.objects)
            {
                fcl::CollisionRequestd request;
                fcl::CollisionResultd result;
                if (fcl::collide(oa.get(), ob.get(), request, result) > 0)
                    return true;
            }
        return false;
    }

    /** Upper bound of the penetration depth: the shortest translation of b, over a fixed set of
        directions, after which the pair no longer collides (bisection to 1e-5 m). */
    double depthBound(Body &a, Body &b)
    {
        static const std::vector<Eigen::Vector3d> directions = [] {
            std::vector<Eigen::Vector3d> d;
            for (int x = -2; x <= 2; ++x)
                for (int y = -2; y <= 2; ++y)
                    for (int z = -2; z <= 2; ++z)
                        if ((std::abs(x) == 2 || std::abs(y) == 2 || std::abs(z) == 2))
                            d.push_back(Eigen::Vector3d(x, y, z).normalized());
            return d;  // 98 directions on the surface of a 5 x 5 x 5 lattice cube
        }();
        const Eigen::Isometry3d X = b.pose;
        // Also the body frames' own axes (faces of boxes): exact for face contacts.
        std::vector<Eigen::Vector3d> all = directions;
        for (int k = 0; k < 3; ++k)
            for (const double s : {-1.0, 1.0})
            {
                all.push_back(s * a.pose.linear().col(k));
                all.push_back(s * b.pose.linear().col(k));
            }
        double best = std::numeric_limits<double>::infinity();
        for (const Eigen::Vector3d &u : all)
        {
            const auto collidesAt = [&](double s) {
                Eigen::Isometry3d Y = X;
                Y.translation() += s * u;
                b.setPose(Y);
                return collide(a, b);
            };
            double lo = 0.0, hi = std::min(best, 0.002);
            while (collidesAt(hi) && hi < best)
            {
                lo = hi;
                hi *= 2.0;
            }
            if (hi >= best && collidesAt(hi))
                continue;
            while (hi - lo > 1e-5)
            {
                const double mid = 0.5 * (lo + hi);
                (collidesAt(mid) ? lo : hi) = mid;
            }
            best = std::min(best, hi);
        }
        b.setPose(X);
        return best;
    }

    double angle(const Eigen::Isometry3d &a, const Eigen::Isometry3d &b)
    {
        const Eigen::Matrix3d R = a.linear().transpose() * b.linear();
        return std::acos(std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0));
    }

    struct Options
    {
        double step{0.002};
        double motion{0.001};
        double threshold{0.0005};
        double reach{0.02};      // replaced by the problem's designedContactReach
        double reachAngle{0.1};  // and designedContactAngle
    };

    struct Summary
    {
        double worstOutside{0.0};
        std::string worstOutsideWhat;
        double worstDesigned{0.0};
        std::string worstDesignedWhat;
        std::size_t episodes{0};
        std::size_t samples{0};
    };

    using BodyPair = std::pair<const Body *, const Body *>;

    BodyPair orderedPair(const Body *a, const Body *b)
    {
        return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
    }

    /** How a colliding pair counts. */
    enum class PairKind
    {
        Ignored,   // never checked (statics, unchecked self pairs, feet on the ground, tool and held part)
        Designed,  // a designed contact near its design pose
        Outside    // must not overlap
    };

    /** The check of one plan: its own bodies and broad phase, sampled over the plan's time. */
    class PenetrationCheck
    {
    public:
        PenetrationCheck(const tamp::PlanFile &file, const Options &options)
          : problem_(file.problem), plan_(file.plan), options_(options)
        {
            options_.reach = problem_.designedContactReach;
            options_.reachAngle = problem_.designedContactAngle;
            addEnvironment();
            addRobots();
            addParts();
            addDesignedContacts();
            findGroundContacts();
            for (auto &body : bodies_)
                for (auto &object : body->objects)
                    manager_.registerObject(object.get());
            manager_.setup();
        }

        /** Fixed steps, halved where any body moved more than options.motion (its origin's travel
            plus its rotation times its radius) since the last sample. */
        Summary run()
        {
            const double end = endTime();
            poseAt(0.0);
            visit(0.0);
            std::vector<Eigen::Isometry3d> previous = snapshot();
            double t = 0.0;
            while (t < end)
            {
                double dt = std::min(options_.step, end - t);
                std::vector<Eigen::Isometry3d> poses;
                while (true)
                {
                    poseAt(t + dt);
                    poses = snapshot();
                    // A part that switches holder may jump a little: that is no motion to split.
                    if (moved(previous, poses) <= options_.motion || dt < 1e-6)
                        break;
                    dt *= 0.5;
                }
                t += dt;
                visit(t);
                previous = poses;
            }
            return summary_;
        }

    private:
        // ---- the bodies ----

        Body &make(std::string name, Body::Kind kind)
        {
            bodies_.push_back(std::make_unique<Body>());
            bodies_.back()->name = std::move(name);
            bodies_.back()->kind = kind;
            return *bodies_.back();
        }

        void addEnvironment()
        {
            if (problem_.ground)
            {
                Body &slab = make("ground", Body::Kind::Static);
                Eigen::Isometry3d X_body_slab = Eigen::Isometry3d::Identity();
                X_body_slab.translation().z() = -0.05;
                slab.add(scene::Shape::box(Eigen::Vector3d(200.0, 200.0, 0.1)), X_body_slab);
                slab.setPose(Eigen::Isometry3d::Identity());
                ground_ = &slab;
            }
            for (std::size_t s = 0; s < problem_.statics.size(); ++s)
            {
                Body &body = make(problem_.statics[s].name, Body::Kind::Static);
                body.staticIndex = static_cast<int>(s);
                for (const scene::PlacedShape &shape : problem_.statics[s].shapes)
                    body.add(shape.shape, shape.X_parent_shape);
                body.setPose(problem_.statics[s].X_world_body);
                statics_.push_back(&body);
            }
        }

        void addRobots()
        {
            const std::size_t robotCount = problem_.robots.size();
            linkBodies_.resize(robotCount);
            selfChecked_.resize(robotCount);
            for (std::size_t r = 0; r < robotCount; ++r)
            {
                const tamp::RobotSetup &setup = problem_.robots[r];
                kinematics_.push_back(std::make_unique<scene::Kinematics>(setup.model, setup.X_world_base));
                const auto &links = setup.model->links();
                linkBodies_[r].assign(links.size(), nullptr);
                for (std::size_t l = 0; l < links.size(); ++l)
                {
                    if (links[l].collision.empty())
                        continue;
                    Body &body = make(setup.name + "/" + links[l].name, Body::Kind::Link);
                    body.robot = static_cast<int>(r);
                    body.link = static_cast<int>(l);
                    for (const scene::PlacedShape &shape : links[l].collision)
                        body.add(shape.shape, shape.X_parent_shape);
                    linkBodies_[r][l] = &body;
                }
                for (const scene::LinkPair &pair : setup.model->selfCollisionPairs())
                    selfChecked_[r].insert({pair.a, pair.b});
            }
        }

        void addParts()
        {
            for (std::size_t p = 0; p < problem_.building.parts.size(); ++p)
            {
                Body &body = make(problem_.building.parts[p].name, Body::Kind::Part);
                body.part = static_cast<int>(p);
                body.add(problem_.building.parts[p].shape, Eigen::Isometry3d::Identity());
                partBodies_.push_back(&body);
            }
            carrier_.assign(partBodies_.size(), -1);
        }

        /** Designed contacts by pair of bodies (the pose(s) that make them designed), and the
            grasps per (robot, part). */
        void addDesignedContacts()
        {
            for (const DesignedContact &contact : tamp::designedContacts(problem_))
            {
                const Body *other = contact.otherPart >= 0    ? partBodies_[static_cast<std::size_t>(contact.otherPart)]
                                    : contact.staticBody >= 0 ? statics_[static_cast<std::size_t>(contact.staticBody)]
                                                              : ground_;
                const tamp::Part &part = problem_.building.parts[contact.part];
                designed_[orderedPair(partBodies_[contact.part], other)].push_back(
                    {static_cast<int>(contact.part),
                     contact.where == DesignedContact::Where::Start ? part.X_world_start : part.X_world_goal,
                     contact.otherPart});
            }
            for (std::size_t p = 0; p < partBodies_.size(); ++p)
                for (const scene::PartPhase &phase : plan_.partPhases[p])
                    if (phase.mode == scene::PartPhase::Mode::Carried)
                        grasps_[{phase.robot, p}].push_back(phase.X_ee_part);
        }

        /** Links standing on the ground at the start may touch it. */
        void findGroundContacts()
        {
            poseAt(0.0);
            if (ground_ == nullptr)
                return;
            for (auto &body : bodies_)
                if (body->kind == Body::Kind::Link)
                    for (auto &object : body->objects)
                    {
                        fcl::DistanceRequestd request;
                        fcl::DistanceResultd result;
                        fcl::distance(object.get(), ground_->objects.front().get(), request, result);
                        if (result.min_distance < 0.005)
                            onGround_.insert(body.get());
                    }
        }

        // ---- the plan at a time ----

        /** Poses everything at t. */
        void poseAt(double t)
        {
            for (std::size_t r = 0; r < kinematics_.size(); ++r)
            {
                scene::interpolate(plan_.robotTrajectories[r], t, q_);
                kinematics_[r]->update(q_);
                for (std::size_t l = 0; l < linkBodies_[r].size(); ++l)
                    if (linkBodies_[r][l] != nullptr)
                        linkBodies_[r][l]->setPose(kinematics_[r]->linkPose(static_cast<int>(l)));
            }
            for (std::size_t p = 0; p < partBodies_.size(); ++p)
            {
                const auto &phases = plan_.partPhases[p];
                std::size_t k = 0;
                while (k + 1 < phases.size() && phases[k + 1].start <= t)
                    ++k;
                const scene::PartPhase &phase = phases[k];
                if (phase.mode == scene::PartPhase::Mode::Resting)
                {
                    carrier_[p] = -1;
                    partBodies_[p]->setPose(phase.X_world_part);
                }
                else
                {
                    carrier_[p] = static_cast<int>(phase.robot);
                    const tamp::RobotSetup &setup = problem_.robots[phase.robot];
                    partBodies_[p]->setPose(
                        kinematics_[phase.robot]->toolPose(setup.model->endEffector(setup.endEffectorName())) *
                        phase.X_ee_part);
                }
            }
        }

        double endTime() const
        {
            double end = 0.0;
            for (const auto &trajectory : plan_.robotTrajectories)
                end = std::max(end, trajectory.times.back());
            for (const auto &phases : plan_.partPhases)
                end = std::max(end, phases.back().start);
            return end;
        }

        std::vector<Eigen::Isometry3d> snapshot() const
        {
            std::vector<Eigen::Isometry3d> poses;
            for (const auto &body : bodies_)
                poses.push_back(body->pose);
            return poses;
        }

        double moved(const std::vector<Eigen::Isometry3d> &a, const std::vector<Eigen::Isometry3d> &b) const
        {
            double m = 0.0;
            for (std::size_t i = 0; i < bodies_.size(); ++i)
                m = std::max(m,
                             (a[i].translation() - b[i].translation()).norm() + angle(a[i], b[i]) * bodies_[i]->radius);
            return m;
        }

        // ---- which pairs count ----

        bool near(const Eigen::Isometry3d &a, const Eigen::Isometry3d &b) const
        {
            return (a.translation() - b.translation()).norm() <= options_.reach && angle(a, b) <= options_.reachAngle;
        }

        /** A robot link and a part: only the tool may touch a part, the one it holds, or one it
            grasps near the grasped face (turned as in the grasp, within reach of its plane). */
        PairKind linkAndPart(const Body *link, const Body *part) const
        {
            const tamp::RobotSetup &setup = problem_.robots[static_cast<std::size_t>(link->robot)];
            const scene::EndEffector &ee = setup.model->endEffector(setup.endEffectorName());
            if (link->link != ee.link)
                return PairKind::Outside;
            if (carrier_[static_cast<std::size_t>(part->part)] == link->robot)
                return PairKind::Ignored;  // the tool and the part it holds
            const auto it = grasps_.find({static_cast<std::size_t>(link->robot), static_cast<std::size_t>(part->part)});
            if (it == grasps_.end())
                return PairKind::Outside;
            const Eigen::Isometry3d X_part_tool =
                part->pose.inverse() * kinematics_[static_cast<std::size_t>(link->robot)]->toolPose(ee);
            for (const Eigen::Isometry3d &X_ee_part : it->second)
            {
                const Eigen::Isometry3d grasp = X_ee_part.inverse();
                if (std::abs((X_part_tool.translation() - grasp.translation()).dot(grasp.linear().col(2))) <=
                        options_.reach &&
                    angle(X_part_tool, grasp) <= options_.reachAngle)
                    return PairKind::Designed;
            }
            return PairKind::Outside;
        }

        PairKind classify(const Body *a, const Body *b) const
        {
            if (a->kind == Body::Kind::Static && b->kind == Body::Kind::Static)
                return PairKind::Ignored;
            if (a->kind == Body::Kind::Link && b->kind == Body::Kind::Link && a->robot == b->robot)
                return selfChecked_[static_cast<std::size_t>(a->robot)].count(
                           {std::min(a->link, b->link), std::max(a->link, b->link)})
                           ? PairKind::Outside
                           : PairKind::Ignored;
            if ((a == ground_ && onGround_.count(b)) || (b == ground_ && onGround_.count(a)))
                return PairKind::Ignored;
            const Body *link = a->kind == Body::Kind::Link ? a : b->kind == Body::Kind::Link ? b : nullptr;
            const Body *part = a->kind == Body::Kind::Part ? a : b->kind == Body::Kind::Part ? b : nullptr;
            if (link != nullptr && part != nullptr)
                return linkAndPart(link, part);
            const auto it = designed_.find(orderedPair(a, b));
            if (it != designed_.end())
                for (const Design &design : it->second)
                    if (near(partBodies_[static_cast<std::size_t>(design.part)]->pose, design.X_world_part) &&
                        (design.otherPart < 0 ||
                         near(partBodies_[static_cast<std::size_t>(design.otherPart)]->pose,
                              problem_.building.parts[static_cast<std::size_t>(design.otherPart)].X_world_goal)))
                        return PairKind::Designed;
            return PairKind::Outside;
        }

        // ---- one sample ----

        /** The pairs FCL's broad and narrow phase find colliding now. */
        std::set<BodyPair> collidingPairs()
        {
            manager_.update();
            std::set<BodyPair> now;
            manager_.collide(&now, [](fcl::CollisionObjectd *o1, fcl::CollisionObjectd *o2, void *raw) {
                auto *pairs = static_cast<std::set<BodyPair> *>(raw);
                const auto *a = static_cast<const Body *>(o1->getUserData());
                const auto *b = static_cast<const Body *>(o2->getUserData());
                if (a == b)
                    return false;
                fcl::CollisionRequestd request;
                fcl::CollisionResultd result;
                if (fcl::collide(o1, o2, request, result) > 0)
                    pairs->insert(orderedPair(a, b));
                return false;
            });
            return now;
        }

        void visit(double t)
        {
            ++summary_.samples;
            const std::set<BodyPair> now = collidingPairs();
            for (const BodyPair &pair : now)
            {
                Body *a = const_cast<Body *>(pair.first);
                Body *b = const_cast<Body *>(pair.second);
                const PairKind kind = classify(a, b);
                if (kind == PairKind::Ignored)
                    continue;
                // Unmoved pairs keep their depth.
                const Eigen::Matrix4d relative = (a->pose.inverse() * b->pose).matrix();
                const auto last = lastPoses_.find(pair);
                double depth;
                if (last != lastPoses_.end() && last->second.isApprox(relative, 1e-12) && open_.count(pair))
                    depth = open_[pair];
                else
                    depth = depthBound(*a, *b);
                lastPoses_[pair] = relative;
                record(pair, kind, depth, a->name + " / " + b->name + " at t = " + std::to_string(t));
            }
            for (auto it = open_.begin(); it != open_.end();)
                it = now.count(it->first) ? std::next(it) : open_.erase(it);
        }

        /** Adds one overlap to the summary; an episode starts where a pair outside designed
            contacts first goes deeper than the threshold. */
        void record(const BodyPair &pair, PairKind kind, double depth, const std::string &what)
        {
            if (kind == PairKind::Designed)
            {
                if (depth > summary_.worstDesigned)
                {
                    summary_.worstDesigned = depth;
                    summary_.worstDesignedWhat = what;
                }
            }
            else
            {
                if (depth > summary_.worstOutside)
                {
                    summary_.worstOutside = depth;
                    summary_.worstOutsideWhat = what;
                }
                if (depth > options_.threshold && (!open_.count(pair) || open_[pair] <= options_.threshold))
                    ++summary_.episodes;
            }
            open_[pair] = std::max(open_.count(pair) ? open_[pair] : 0.0, depth);
        }

        struct Design
        {
            int part;
            Eigen::Isometry3d X_world_part;  // where the part touches the other body by design
            int otherPart;                   // a part that must be at its goal too, or -1
        };

        const tamp::Problem &problem_;
        const tamp::Plan &plan_;
        Options options_;
        std::vector<std::unique_ptr<Body>> bodies_;
        Body *ground_{nullptr};
        std::vector<Body *> statics_;
        std::vector<std::unique_ptr<scene::Kinematics>> kinematics_;
        std::vector<std::vector<Body *>> linkBodies_;             // per robot, per link (or null)
        std::vector<std::set<std::pair<int, int>>> selfChecked_;  // per robot: the link pairs checked
        std::vector<Body *> partBodies_;
        std::map<BodyPair, std::vector<Design>> designed_;
        std::map<std::pair<std::size_t, std::size_t>, std::vector<Eigen::Isometry3d>> grasps_;
        std::vector<int> carrier_;  // per part: its carrier at the posed time, or -1
        std::set<const Body *> onGround_;
        fcl::DynamicAABBTreeCollisionManagerd manager_;
        Eigen::VectorXd q_;

        Summary summary_;
        std::map<BodyPair, double> open_;  // pair -> deepest this episode
        std::map<BodyPair, Eigen::Matrix4d> lastPoses_;
    };

    Summary check(const tamp::PlanFile &file, const Options &options)
    {
        return PenetrationCheck(file, options).run();
    }
}  // namespace

int main(int argc, char **argv)
{
    Options options;
    std::vector<std::string> plans;
    for (int i = 1; i < argc; ++i)
    {
        const std::string arg = argv[i];
        const auto value = [&](double &v) {
            if (i + 1 >= argc)
                throw std::invalid_argument(arg + ": a value is needed");
            v = std::stod(argv[++i]);
        };
        if (arg == "--step")
            value(options.step);
        else if (arg == "--motion")
            value(options.motion);
        else if (arg == "--threshold")
            value(options.threshold);
        else
            plans.push_back(arg);
    }
    bool any = false;
    for (const std::string &path : plans)
    {
        const tamp::PlanFile file = tamp::readPlanJson(path);
        const Summary s = check(file, options);
        std::printf(
            "%s: outside designed contacts deepest %.5f m (%s), %zu episodes > %.4f m; designed "
            "deepest %.5f m (%s); %zu samples\n",
            path.c_str(), s.worstOutside, s.worstOutsideWhat.empty() ? "-" : s.worstOutsideWhat.c_str(), s.episodes,
            options.threshold, s.worstDesigned, s.worstDesignedWhat.empty() ? "-" : s.worstDesignedWhat.c_str(),
            s.samples);
        any = any || s.episodes > 0;
    }
    return any ? 1 : 0;
}
