// SPDX-License-Identifier: BSD-3-Clause
#include <stamp/scene/SweptBroadPhase.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace stamp::scene
{
    namespace
    {
        constexpr double kInf = std::numeric_limits<double>::infinity();

        /** Per joint j of the model: a bound on the distance from j's axis of any point of the
            links downstream of it (linkReach) and of the tool point (toolReach), from the
            kinematic chain whatever the joint values (triangle inequality); 1 for prismatic
            joints, whose motion moves every point downstream by |dq|; 0 for fixed joints. */
        void jointReaches(const RobotModel &model, const EndEffector &ee, std::vector<double> &linkReach,
                          std::vector<double> &toolReach)
        {
            const std::vector<Joint> &joints = model.joints();
            const std::vector<Link> &links = model.links();
            linkReach.assign(joints.size(), 0.0);
            toolReach.assign(joints.size(), 0.0);
            std::vector<double> distance(links.size());
            for (std::size_t j = 0; j < joints.size(); ++j)
            {
                const Joint &joint = joints[j];
                if (!joint.isActive())
                    continue;
                if (joint.type == JointType::Prismatic)
                {
                    linkReach[j] = toolReach[j] = 1.0;
                    continue;
                }
                // The child frame's origin lies on the axis; joints are in topological order,
                // so the subtree's joints all come after j.
                std::fill(distance.begin(), distance.end(), -1.0);
                distance[static_cast<std::size_t>(joint.childLink)] = 0.0;
                for (std::size_t k = j + 1; k < joints.size(); ++k)
                {
                    const Joint &next = joints[k];
                    const double parent = distance[static_cast<std::size_t>(next.parentLink)];
                    if (parent < 0.0)
                        continue;
                    const double travel =
                        next.type == JointType::Prismatic ? std::max(std::abs(next.lower), std::abs(next.upper)) : 0.0;
                    distance[static_cast<std::size_t>(next.childLink)] =
                        parent + next.X_parent_joint.translation().norm() + travel;
                }
                double reach = 0.0;
                for (std::size_t l = 0; l < links.size(); ++l)
                    if (links[l].hasGeometry() && distance[l] >= 0.0)
                        reach = std::max(reach, distance[l] + links[l].boundCenter.norm() + links[l].boundRadius);
                linkReach[j] = reach;
                const double toTool = distance[static_cast<std::size_t>(ee.link)];
                toolReach[j] = toTool >= 0.0 ? toTool + ee.X_link_tool.translation().norm() : 0.0;
            }
        }

        const Eigen::AlignedBox3d &unbounded()
        {
            static const Eigen::AlignedBox3d box(Eigen::Vector3d::Constant(-kInf), Eigen::Vector3d::Constant(kInf));
            return box;
        }

        Eigen::AlignedBox3d sphereBox(const Eigen::Vector3d &centre, double radius)
        {
            return Eigen::AlignedBox3d(centre - Eigen::Vector3d::Constant(radius),
                                       centre + Eigen::Vector3d::Constant(radius));
        }

        /** Calls add(centre, radius) for the robot's link spheres at the kinematics' pose and
            for the spheres of the parts it holds. */
        template <typename Add>
        void forEachSphere(const RobotModel &model, const EndEffector &ee, const Kinematics &kinematics,
                           const std::vector<std::pair<std::size_t, Eigen::Isometry3d>> &held,
                           const std::vector<double> &partRadius, Add &&add)
        {
            const std::vector<Link> &links = model.links();
            for (std::size_t l = 0; l < links.size(); ++l)
                if (links[l].hasGeometry())
                    add(kinematics.linkPose(static_cast<int>(l)) * links[l].boundCenter, links[l].boundRadius);
            if (held.empty())
                return;
            const Eigen::Isometry3d X_world_tool = kinematics.toolPose(ee);
            for (const auto &[part, X_ee_part] : held)
                add((X_world_tool * X_ee_part).translation(), partRadius[part]);
        }
    }  // namespace

    SweptBroadPhase::RobotBounds::RobotBounds(const RobotInstance &robot, const EndEffector &ee)
      : instance(&robot), endEffector(&ee), kinematics(robot.makeKinematics())
    {
        jointReaches(robot.model(), ee, linkReach, toolReach);
    }

    void SweptBroadPhase::addRobot(const RobotInstance &robot, const EndEffector &endEffector)
    {
        robots_.emplace_back(robot, endEffector);
    }

    void SweptBroadPhase::addPart(double radius)
    {
        partRadius_.push_back(radius);
    }

    long SweptBroadPhase::bucketOf(double t)
    {
        constexpr double kMaxBuckets = 1e7;  // beyond any plan: no cache that large
        if (!(t >= 0.0) || t / kBucket >= kMaxBuckets)
            return -1;
        return static_cast<long>(std::floor(t / kBucket));
    }

    SweptBroadPhase::Slot &SweptBroadPhase::slot(std::size_t r, long k)
    {
        const std::size_t m = robots_.size();
        if (slotRobots_ != m)
        {
            slots_.clear();  // robots were added: the layout changes
            slotRobots_ = m;
        }
        const std::size_t index = static_cast<std::size_t>(k) * m + r;
        if (index >= slots_.size())
            slots_.resize((static_cast<std::size_t>(k) + 1) * m);  // the whole bucket k
        return slots_[index];
    }

    const Eigen::AlignedBox3d &SweptBroadPhase::bounds(const Timeline &timeline, std::size_t r, long k)
    {
        if (r >= robots_.size())
            throw std::out_of_range("SweptBroadPhase::bounds: no robot " + std::to_string(r));
        if (k < 0)
            return unbounded();
        Slot &s = slot(r, k);
        const std::uint64_t revision = timeline.robotRevision(r);
        if (s.revision != revision)
        {
            s.box = compute(timeline, r, k);
            s.revision = revision;
            ++computed_;
        }
        return s.box;
    }

    void SweptBroadPhase::addSpheres(std::size_t r, const Kinematics &kinematics,
                                     const std::vector<std::pair<std::size_t, Eigen::Isometry3d>> &held, double grow,
                                     QueryBounds &query) const
    {
        const RobotBounds &robot = robots_.at(r);
        forEachSphere(robot.instance->model(), *robot.endEffector, kinematics, held, partRadius_,
                      [&](const Eigen::Vector3d &centre, double radius) {
                          const Eigen::AlignedBox3d box = sphereBox(centre, radius + grow);
                          query.all.extend(box);
                          query.spheres.push_back(box);
                      });
    }

    void SweptBroadPhase::reaching(const Timeline &timeline, double t, std::size_t skip, const QueryBounds &query,
                                   std::vector<char> &keep)
    {
        const std::size_t m = robots_.size();
        keep.assign(m, 1);
        if (skip < m)
            keep[skip] = 0;
        const long k = bucketOf(t);
        if (k < 0)
            return;
        // The bucket's boxes lie side by side: one sweep over them. A box that is not finite
        // (no bound) keeps its robot: intersects() is true for it.
        if (m == 0)
            return;
        Slot *const bucket = &slot(0, k);
        for (std::size_t r = 0; r < m; ++r)
        {
            if (r == skip)
                continue;
            Slot &s = bucket[r];
            const std::uint64_t revision = timeline.robotRevision(r);
            if (s.revision != revision)
            {
                s.box = compute(timeline, r, k);
                s.revision = revision;
                ++computed_;
            }
            const Eigen::AlignedBox3d &box = s.box;
            if (!box.intersects(query.all))
            {
                keep[r] = 0;
                continue;
            }
            // The union of the query's spheres is loose for a stretched arm: the swept box must
            // meet one of the spheres' boxes.
            bool meets = query.spheres.empty();
            for (const Eigen::AlignedBox3d &sphere : query.spheres)
                if (box.intersects(sphere))
                {
                    meets = true;
                    break;
                }
            keep[r] = meets ? 1 : 0;
        }
    }

    Eigen::AlignedBox3d SweptBroadPhase::compute(const Timeline &timeline, std::size_t r, long k)
    {
        RobotBounds &robot = robots_[r];
        const RobotModel &model = robot.instance->model();
        const double a = static_cast<double>(k) * kBucket;
        const double b = static_cast<double>(k + 1) * kBucket;
        // Sample times: the bucket's ends and the timeline's points inside it (the motion is
        // linear in q between them).
        std::vector<double> &samples = samples_;
        samples.assign(1, a);
        const std::vector<double> &times = timeline.robotTimes(r);
        for (auto it = std::upper_bound(times.begin(), times.end(), a); it != times.end() && *it < b; ++it)
            samples.push_back(*it);
        samples.push_back(b);
        // The parts the robot holds at some time of the bucket, each at its grasp (held at every
        // sample: a larger box, never a smaller one).
        std::vector<std::pair<std::size_t, Eigen::Isometry3d>> &held = held_;
        held.clear();
        for (std::size_t p = 0; p < timeline.numParts() && p < partRadius_.size(); ++p)
        {
            const std::vector<PartPhase> &phases = timeline.partPhases(p);
            for (std::size_t i = 0; i < phases.size(); ++i)
            {
                const double end = i + 1 < phases.size() ? phases[i + 1].start : kInf;
                if (phases[i].mode == PartPhase::Mode::Carried && phases[i].robot == r && phases[i].start <= b &&
                    end >= a)
                    held.emplace_back(p, phases[i].X_ee_part);
            }
        }
        // rho_j: the reach from joint j's axis of the links and of every held part.
        const std::vector<Joint> &joints = model.joints();
        std::vector<double> &rho = rho_;
        rho.assign(joints.size(), 0.0);
        for (std::size_t j = 0; j < joints.size(); ++j)
        {
            rho[j] = robot.linkReach[j];
            for (const auto &[part, X_ee_part] : held)
                rho[j] =
                    std::max(rho[j], joints[j].type == JointType::Prismatic
                                         ? 1.0
                                         : robot.toolReach[j] + X_ee_part.translation().norm() + partRadius_[part]);
        }
        std::vector<Eigen::VectorXd> &q = q_;
        if (q.size() < samples.size())
            q.resize(samples.size());
        for (std::size_t s = 0; s < samples.size(); ++s)
            timeline.robotConfigurationAt(r, samples[s], q[s]);
        // D_s: how far any point moves between samples s and s + 1.
        std::vector<double> &displacement = displacement_;
        displacement.assign(samples.size(), 0.0);
        for (std::size_t s = 0; s + 1 < samples.size(); ++s)
            for (std::size_t j = 0; j < joints.size(); ++j)
                if (joints[j].isActive())
                {
                    const double dq = std::abs(q[s + 1][joints[j].index] - q[s][joints[j].index]);
                    if (dq > 0.0)
                        displacement[s] += rho[j] * dq;
                }
        Eigen::AlignedBox3d box;
        for (std::size_t s = 0; s < samples.size(); ++s)
        {
            const double before = s > 0 ? displacement[s - 1] : 0.0;
            const double grow = 0.5 * std::max(before, displacement[s]);
            if (!std::isfinite(grow))
                return unbounded();
            robot.kinematics.update(q[s]);
            forEachSphere(
                model, *robot.endEffector, robot.kinematics, held, partRadius_,
                [&](const Eigen::Vector3d &centre, double radius) { box.extend(sphereBox(centre, radius + grow)); });
        }
        for (int axis = 0; axis < 3; ++axis)
            if (!std::isfinite(box.min()[axis]) || !std::isfinite(box.max()[axis]))
                return unbounded();  // a sphere without a bound (a part of unknown size)
        return box;
    }
}  // namespace stamp::scene
