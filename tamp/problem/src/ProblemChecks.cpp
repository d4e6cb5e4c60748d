// SPDX-License-Identifier: BSD-3-Clause
#include <stamp/tamp/ProblemChecks.h>

#include <stamp/tamp/AssemblyGraph.h>
#include <stamp/tamp/BoxGeometry.h>

#include <stamp/scene/ReachEnvelope.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

namespace stamp::tamp
{
    namespace
    {
        std::string partField(std::size_t p, const std::string &key = {})
        {
            return "building.parts[" + std::to_string(p) + "]" + (key.empty() ? std::string() : "." + key);
        }

        /** A length for messages: cm above 1 cm, else mm. */
        std::string length(double m)
        {
            char buf[64];
            if (std::abs(m) >= 0.01)
                std::snprintf(buf, sizeof buf, "%.0f cm", 100.0 * m);
            else
                std::snprintf(buf, sizeof buf, "%.1f mm", 1000.0 * m);
            return buf;
        }

        std::string metres(double m)
        {
            char buf[64];
            std::snprintf(buf, sizeof buf, "%.3g m", m);
            return buf;
        }

        bool hasNul(const std::string &s)
        {
            return s.find('\0') != std::string::npos;
        }

        /** The edge lengths of a part's shape (box: its sizes; cylinder: diameter, diameter, length). */
        Eigen::Vector3d extents(const scene::Shape &s)
        {
            if (s.type == scene::Shape::Type::Box)
                return s.size;
            return Eigen::Vector3d(2.0 * s.radius, 2.0 * s.radius, s.length);
        }

        /** A box inside the part (a cylinder's inscribed square prism): overlaps measured on it
            are never larger than the true ones, so the check never rejects parts that only touch. */
        OrientedBox innerBox(const Part &part, const Eigen::Isometry3d &X_world_part)
        {
            OrientedBox box;
            box.X_world_box = X_world_part;
            if (part.shape.type == scene::Shape::Type::Box)
                box.half = 0.5 * part.shape.size;
            else
                box.half = Eigen::Vector3d(part.shape.radius / std::sqrt(2.0), part.shape.radius / std::sqrt(2.0),
                                           0.5 * part.shape.length);
            return box;
        }

        bool finitePose(const Eigen::Isometry3d &X)
        {
            return X.matrix().allFinite();
        }
        /** The issues found so far, with the helpers that phrase them. */
        class IssueList
        {
        public:
            explicit IssueList(const std::vector<Part> &parts) : parts_(parts) {}

            void part(std::size_t p, const std::string &key, const std::string &reason)
            {
                ProblemIssue issue;
                issue.field = partField(p, key);
                issue.part = static_cast<int>(p);
                issue.key = key;
                issue.reason = reason;
                issues_.push_back(issue);
            }
            void add(const ProblemIssue &issue) { issues_.push_back(issue); }

            /** A part's name in quotes, for messages. */
            std::string name(std::size_t p) const { return "'" + parts_[p].name + "'"; }

            bool empty() const { return issues_.empty(); }
            std::vector<ProblemIssue> take() { return std::move(issues_); }

        private:
            const std::vector<Part> &parts_;
            std::vector<ProblemIssue> issues_;
        };

        /** Part names: non-empty, without NUL bytes, unique. */
        void checkPartNames(const std::vector<Part> &parts, IssueList &issues)
        {
            std::map<std::string, std::size_t> partNames;
            for (std::size_t p = 0; p < parts.size(); ++p)
            {
                if (parts[p].name.empty())
                    issues.part(p, "name", "a part name must not be empty");
                else if (hasNul(parts[p].name))
                    issues.part(p, "name", "a part name must not hold a NUL byte");
                else if (auto [it, fresh] = partNames.emplace(parts[p].name, p); !fresh)
                    issues.part(p, "name", "part name " + issues.name(p) + " already used by " + partField(it->second));
            }
        }

        /** Robot names (non-empty, no '/' or NUL, unique) and where the robots stand. */
        void checkRobots(const Problem &problem, const ProblemCheckOptions &options, IssueList &issues)
        {
            std::set<std::string> robotNames;
            for (std::size_t r = 0; r < problem.robots.size(); ++r)
            {
                const RobotSetup &robot = problem.robots[r];
                const std::string &name = robot.name;
                ProblemIssue issue;
                issue.field = "robots[" + std::to_string(r) + "]";
                issue.robot = static_cast<int>(r);
                if (name.empty() || hasNul(name) || name.find('/') != std::string::npos)
                    issue.reason = "robot name '" + name + "' must be non-empty, without '/' or NUL bytes";
                else if (!robotNames.insert(name).second)
                    issue.reason = "robot name '" + name + "' used twice";
                else if (!finitePose(robot.X_world_base) ||
                         robot.X_world_base.translation().norm() > options.maxCoordinate)
                    issue.reason =
                        "robot '" + name + "' stands more than " + metres(options.maxCoordinate) + " from the origin";
                else if (robot.model && robot.q_initial.size() > 0 && scene::hasPlanarBase(*robot.model) &&
                         Eigen::Vector2d(robot.q_initial[0], robot.q_initial[1]).norm() > options.maxCoordinate)
                    issue.reason =
                        "robot '" + name + "' stands more than " + metres(options.maxCoordinate) + " from the origin";
                if (!issue.reason.empty())
                    issues.add(issue);
            }
        }

        /** Static bodies: names without NUL bytes, poses and shapes within maxCoordinate. */
        void checkStatics(const Problem &problem, const ProblemCheckOptions &options, IssueList &issues)
        {
            for (std::size_t s = 0; s < problem.statics.size(); ++s)
            {
                const StaticBody &body = problem.statics[s];
                ProblemIssue issue;
                issue.field = "statics[" + std::to_string(s) + "]";
                issue.statik = static_cast<int>(s);
                if (hasNul(body.name))
                    issue.reason = "a static body's name must not hold a NUL byte";
                else if (!finitePose(body.X_world_body) ||
                         body.X_world_body.translation().norm() > options.maxCoordinate)
                    issue.reason = "static body '" + body.name + "' lies more than " + metres(options.maxCoordinate) +
                                   " from the origin";
                else
                    for (std::size_t k = 0; k < body.shapes.size() && issue.reason.empty(); ++k)
                    {
                        const scene::Shape &shape = body.shapes[k].shape;
                        const double size = shape.type == scene::Shape::Type::Box
                                                ? shape.size.maxCoeff()
                                                : std::max(2.0 * shape.radius, shape.length);
                        if (!(size <= options.maxCoordinate) ||
                            !(body.shapes[k].X_parent_shape.translation().norm() <= options.maxCoordinate))
                        {
                            issue.field += ".shapes[" + std::to_string(k) + "]";
                            issue.reason = "static shape larger or farther than " + metres(options.maxCoordinate);
                        }
                    }
                if (!issue.reason.empty())
                    issues.add(issue);
            }
        }

        /** Part shapes (boxes or cylinders, sizes in range) and poses within maxCoordinate. */
        void checkPartSizes(const std::vector<Part> &parts, const ProblemCheckOptions &options, IssueList &issues)
        {
            for (std::size_t p = 0; p < parts.size(); ++p)
            {
                const Part &part = parts[p];
                if (part.shape.type != scene::Shape::Type::Box && part.shape.type != scene::Shape::Type::Cylinder)
                {
                    issues.part(p, "shape", "parts are boxes or cylinders");
                    continue;
                }
                const Eigen::Vector3d size = extents(part.shape);
                if (!size.allFinite() || size.maxCoeff() > options.maxPartSize)
                    issues.part(p, "shape",
                                "part " + issues.name(p) + " is " + metres(size.maxCoeff()) + " long, more than " +
                                    metres(options.maxPartSize) + " (sizes are in metres)");
                else if (!(size.minCoeff() >= options.minPartSize))
                    issues.part(p, "shape",
                                "part " + issues.name(p) + " is " + metres(size.minCoeff()) + " thin, less than " +
                                    metres(options.minPartSize));
                for (const char *key : {"goal", "start"})
                {
                    const Eigen::Isometry3d &X_world_part = key[0] == 'g' ? part.X_world_goal : part.X_world_start;
                    if (!finitePose(X_world_part) || X_world_part.translation().norm() > options.maxCoordinate)
                        issues.part(p, key,
                                    std::string("the ") + key + " of part " + issues.name(p) + " lies more than " +
                                        metres(options.maxCoordinate) + " from the origin");
                }
            }
        }

        /** Goals (and starts) below the ground, when there is one. */
        void checkAboveGround(const Problem &problem, const ProblemCheckOptions &options, IssueList &issues)
        {
            if (!problem.ground)
                return;
            const std::vector<Part> &parts = problem.building.parts;
            for (std::size_t p = 0; p < parts.size(); ++p)
                for (const char *key : {"goal", "start"})
                {
                    const OrientedBox box = key[0] == 'g' ? parts[p].goalBox() : parts[p].startBox();
                    const double below = -box.minZ();
                    if (below > options.groundTolerance)
                        issues.part(p, key,
                                    std::string("part ") + issues.name(p) + " reaches " + length(below) +
                                        " below the ground at its " + key + " (lowest point z = " + metres(box.minZ()) +
                                        ")");
                }
        }

        /** Goals that overlap (measured on the parts' inner boxes). */
        void checkGoalOverlaps(const Problem &problem, const ProblemCheckOptions &options, IssueList &issues)
        {
            const std::vector<Part> &parts = problem.building.parts;
            const double allowed = 2.0 * problem.contactSkin + options.overlapTolerance;
            std::vector<OrientedBox> inner;
            std::vector<double> reach;
            for (const Part &part : parts)
            {
                inner.push_back(innerBox(part, part.X_world_goal));
                reach.push_back(inner.back().half.norm());
            }
            for (std::size_t a = 0; a < parts.size(); ++a)
                for (std::size_t b = 0; b < a; ++b)
                {
                    const Eigen::Vector3d d = parts[a].X_world_goal.translation() - parts[b].X_world_goal.translation();
                    if (d.norm() > reach[a] + reach[b])
                        continue;
                    const double depth = penetrationDepth(inner[a], inner[b]);
                    if (depth > allowed)
                        issues.part(a, "goal",
                                    "overlaps part " + issues.name(b) + " by " + length(depth) +
                                        " (two parts cannot be in one place)");
                }
        }

        /** Support and connectivity (the planner's and the validator's rules): every part is
            supported at its goal with all others placed, and a chain of edges joins it to the
            ground. False when a later check cannot run. */
        bool checkSupport(const Problem &problem, IssueList &issues)
        {
            const std::vector<Part> &parts = problem.building.parts;
            const AssemblyGraph graph = assemblyGraph(problem);
            PlacedSet all(parts.size(), true);
            for (std::size_t p = 0; p < parts.size(); ++p)
                if (!graph.isSupported(p, all))
                    issues.part(
                        p, "goal",
                        "nothing supports part " + issues.name(p) + " at its goal (its lowest point, z = " +
                            metres(parts[p].goalBox().minZ()) + ", is neither on the ground nor on a part below it" +
                            (problem.building.edges ? std::string(" joined to it by building.edges") : std::string()) +
                            ")");
            if (!issues.empty())
                return false;
            const std::vector<std::size_t> order = graph.greedyOrder();
            if (order.size() >= parts.size())
                return true;
            std::vector<bool> reached(parts.size(), false);
            for (std::size_t p : order)
                reached[p] = true;
            for (std::size_t p = 0; p < parts.size(); ++p)
                if (!reached[p])
                    issues.part(
                        p, "",
                        "part " + issues.name(p) + " is not connected to the ground: no chain of " +
                            (problem.building.edges ? std::string("building.edges") : std::string("touching parts")) +
                            " leads from it to a part on the ground");
            return false;
        }

        /** Reach: some robot that can place gets its tool near every goal. */
        void checkReach(const Problem &problem, IssueList &issues)
        {
            struct Placer
            {
                scene::ReachEnvelope envelope;
                Eigen::Isometry3d X_world_base;
            };
            std::vector<Placer> placers;
            for (const RobotSetup &robot : problem.robots)
            {
                if (!robot.model || !robot.can("place"))
                    continue;
                const scene::EndEffector *ee = robot.model->findEndEffector(robot.endEffectorName());
                if (ee == nullptr)
                    continue;
                placers.push_back({scene::reachEnvelope(*robot.model, *ee, 0), robot.X_world_base});
            }
            if (placers.empty())
                return;
            const std::vector<Part> &parts = problem.building.parts;
            for (std::size_t p = 0; p < parts.size(); ++p)
            {
                const double radius = parts[p].goalBox().half.norm();
                const Eigen::Vector3d centre = parts[p].X_world_goal.translation();
                const bool reachable = std::any_of(placers.begin(), placers.end(), [&](const Placer &placer) {
                    return scene::mayReach(placer.envelope, placer.X_world_base, centre, radius);
                });
                if (!reachable)
                {
                    char where[128];
                    std::snprintf(where, sizeof where, "(%.3g, %.3g, %.3g)", centre.x(), centre.y(), centre.z());
                    issues.part(p, "goal",
                                "no robot that can place reaches the goal of part " + issues.name(p) + " at " + where +
                                    " (see `stamp robot check` for each robot's reach)");
                }
            }
        }
    }  // namespace

    std::vector<ProblemIssue> checkProblemGeometry(const Problem &problem, const ProblemCheckOptions &options)
    {
        // The checks in order; each later one assumes the earlier ones passed (names and sizes
        // before geometry, support before reach).
        const std::vector<Part> &parts = problem.building.parts;
        IssueList issues(parts);
        checkPartNames(parts, issues);
        checkRobots(problem, options, issues);
        checkStatics(problem, options, issues);
        if (!issues.empty())
            return issues.take();
        checkPartSizes(parts, options, issues);
        if (!issues.empty())
            return issues.take();
        checkAboveGround(problem, options, issues);
        if (!issues.empty())
            return issues.take();
        checkGoalOverlaps(problem, options, issues);
        if (!issues.empty())
            return issues.take();
        if (!checkSupport(problem, issues))
            return issues.take();
        if (options.checkReach)
            checkReach(problem, issues);
        return issues.take();
    }
}  // namespace stamp::tamp
