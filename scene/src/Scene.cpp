// SPDX-License-Identifier: BSD-3-Clause
#include <stamp/scene/Scene.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace stamp::scene
{
    namespace
    {
        constexpr double kInf = std::numeric_limits<double>::infinity();

        /** Radius about the parent frame's origin of a sphere holding the placed shape. */
        double placedShapeRadius(const PlacedShape &placed)
        {
            const Shape &shape = placed.shape;
            double r = kInf;  // meshes: unknown here
            switch (shape.type)
            {
                case Shape::Type::Box: r = 0.5 * shape.size.norm(); break;
                case Shape::Type::Cylinder: r = std::hypot(shape.radius, 0.5 * shape.length); break;
                case Shape::Type::Sphere: r = shape.radius; break;
                case Shape::Type::Capsule: r = shape.radius + 0.5 * shape.length; break;
                case Shape::Type::Mesh: break;
            }
            return placed.X_parent_shape.translation().norm() + r;
        }

        /** The proximity bound of a robot model (triangle inequality along the kinematic chain,
            whatever the joint angles): the anchor is the first link reached from the root over
            geometry-free links through prismatic or fixed joints only (the planar base's x / y),
            so its position depends on those joints alone; every link downstream lies within
            reach of it, and the tool point within toolReach. */
        void proximityBound(const RobotModel &model, const EndEffector &ee, std::vector<int> &anchorJoints,
                            int &anchorLink, double &reach, double &toolReach)
        {
            anchorJoints.clear();
            int anchor = model.rootLink();
            for (;;)
            {
                const Link &link = model.link(anchor);
                if (link.hasGeometry() || link.childJoints.size() != 1)
                    break;
                const Joint &joint = model.joint(link.childJoints.front());
                if (joint.type != JointType::Prismatic && joint.type != JointType::Fixed)
                    break;
                anchorJoints.push_back(link.childJoints.front());
                anchor = joint.childLink;
            }
            anchorLink = anchor;
            std::vector<double> distance(model.links().size(), -1.0);
            distance[static_cast<std::size_t>(anchor)] = 0.0;
            for (const Joint &joint : model.joints())  // topological order: parents first
            {
                const double parent = distance[static_cast<std::size_t>(joint.parentLink)];
                if (parent < 0.0)
                    continue;
                double travel = 0.0;
                if (joint.type == JointType::Prismatic)
                    travel = std::max(std::abs(joint.lower), std::abs(joint.upper));
                distance[static_cast<std::size_t>(joint.childLink)] =
                    parent + joint.X_parent_joint.translation().norm() + travel;
            }
            reach = 0.0;
            for (std::size_t l = 0; l < model.links().size(); ++l)
            {
                const Link &link = model.links()[l];
                if (!link.hasGeometry())
                    continue;
                if (distance[l] < 0.0)
                {
                    reach = kInf;  // geometry outside the anchor's subtree: no bound
                    break;
                }
                reach = std::max(reach, distance[l] + link.boundCenter.norm() + link.boundRadius);
            }
            const double eeDistance = distance[static_cast<std::size_t>(ee.link)];
            toolReach = eeDistance < 0.0 ? kInf : eeDistance + ee.X_link_tool.translation().norm();
            if (!std::isfinite(reach) || !std::isfinite(toolReach))
                reach = toolReach = kInf;
        }
    }  // namespace

    Scene::Scene()
    {
        staticGroup_ = world_.addGroup("static", BodyKind::Static);
        // The timeline asks for end-effector poses of carrying robots; answer with each robot's
        // own kinematics (one FK per query: the timeline caches per stateAt call).
        timeline_.setEndEffectorPoseFunction([this](std::size_t r, const Eigen::VectorXd &q) { return toolPose(r, q); });
    }

    std::size_t Scene::addRobot(const RobotInstance &robot, const Eigen::VectorXd &q_initial,
                                const std::string &endEffector)
    {
        if (q_initial.size() != robot.dof())
            throw std::invalid_argument("Scene::addRobot: robot '" + robot.name() + "' has " +
                                        std::to_string(robot.dof()) + " joints, the initial configuration " +
                                        std::to_string(q_initial.size()) + " values");
        if (timeline_.findRobot(robot.name()) >= 0)
            throw std::invalid_argument("Scene::addRobot: duplicate robot name '" + robot.name() + "'");
        const EndEffector *ee = nullptr;
        if (endEffector.empty())
        {
            if (robot.model().endEffectors().empty())
                throw std::invalid_argument("Scene::addRobot: robot '" + robot.name() + "' has no end effector");
            ee = &robot.model().endEffectors().front();
        }
        else
        {
            ee = robot.model().findEndEffector(endEffector);
            if (ee == nullptr)
                throw std::invalid_argument("Scene::addRobot: robot '" + robot.name() + "' has no end effector '" +
                                            endEffector + "'");
        }
        auto entry = std::make_unique<RobotEntry>(world_, robot);
        entry->endEffector = ee;
        entry->toolBody = entry->group.linkBody(ee->link);
        proximityBound(robot.model(), *ee, entry->anchorJoints, entry->anchorLink, entry->reach, entry->toolReach);
        entry->group.update(world_, entry->kinematics, q_initial);
        robots_.push_back(std::move(entry));
        worldConfigurations_.push_back(q_initial);
        const std::size_t index = timeline_.addRobot(robot.name(), q_initial);
        return index;
    }

    std::size_t Scene::addPart(const std::string &name, const std::vector<PlacedShape> &shapes,
                               const Eigen::Isometry3d &X_world_part_start)
    {
        PartEntry part;
        part.group = world_.addGroup("part/" + name, BodyKind::Part);
        part.body = world_.addBody(part.group, name, shapes, X_world_part_start);
        for (const PlacedShape &shape : shapes)
            part.radius = std::max(part.radius, placedShapeRadius(shape));
        parts_.push_back(part);
        allowedCarrier_.push_back(-1);
        worldPartPoses_.push_back(X_world_part_start);
        worldPartPoseKnown_.push_back(true);
        return timeline_.addPart(name, X_world_part_start);
    }

    BodyId Scene::addStatic(const std::string &name, const std::vector<PlacedShape> &shapes,
                            const Eigen::Isometry3d &X_world_body)
    {
        return world_.addBody(staticGroup_, name, shapes, X_world_body);
    }

    Eigen::Isometry3d Scene::toolPose(std::size_t r, const Eigen::VectorXd &q) const
    {
        const RobotEntry &robot = *robots_.at(r);
        robot.kinematics.update(q);
        return robot.kinematics.toolPose(*robot.endEffector);
    }

    void Scene::updateCarriedContacts()
    {
        for (std::size_t p = 0; p < parts_.size(); ++p)
        {
            const int carrier = state_.carrier[p];
            if (carrier == allowedCarrier_[p])
                continue;
            if (allowedCarrier_[p] >= 0 && robots_[static_cast<std::size_t>(allowedCarrier_[p])]->toolBody.valid())
                world_.setAllowedContact(robots_[static_cast<std::size_t>(allowedCarrier_[p])]->toolBody, parts_[p].group,
                                         false);
            if (carrier >= 0 && robots_[static_cast<std::size_t>(carrier)]->toolBody.valid())
                world_.setAllowedContact(robots_[static_cast<std::size_t>(carrier)]->toolBody, parts_[p].group, true);
            allowedCarrier_[p] = carrier;
        }
    }

    void Scene::setTime(double t)
    {
        applyTime(t, robots_.size());
    }

    void Scene::invalidatePoses()
    {
        for (Eigen::VectorXd &q : worldConfigurations_)
            q.resize(0);
        std::fill(worldPartPoseKnown_.begin(), worldPartPoseKnown_.end(), false);
    }

    Eigen::Vector3d Scene::anchorPosition(std::size_t r, const Eigen::VectorXd &q) const
    {
        const RobotEntry &robot = *robots_[r];
        const RobotModel &model = robot.instance.model();
        Eigen::Isometry3d X = robot.instance.basePose();
        for (int j : robot.anchorJoints)
        {
            const Joint &joint = model.joint(j);
            X = X * joint.X_parent_joint;
            if (joint.type == JointType::Prismatic)
                X.translate(joint.axis * q[joint.index]);
        }
        return X.translation();
    }

    double Scene::extent(std::size_t r, int part, const Eigen::Isometry3d &X_ee_part) const
    {
        const RobotEntry &robot = *robots_[r];
        if (part < 0)
            return robot.reach;
        return std::max(robot.reach, robot.toolReach + X_ee_part.translation().norm() +
                                         parts_[static_cast<std::size_t>(part)].radius);
    }

    void Scene::applyTime(double t, std::size_t skip, const Eigen::VectorXd *q_skip, double margin)
    {
        timeline_.stateAt(t, state_);
        // Proximity culling: the robots (with what they carry) whose bounding spheres stay apart
        // from robot skip's by more than the query margin cannot touch it; they are disabled
        // for this query rather than posed.
        bool cull = culling_ && q_skip != nullptr && skip < robots_.size();
        Eigen::Vector3d skipAnchor = Eigen::Vector3d::Zero();
        double skipExtent = kInf;
        if (cull)
        {
            carriedPart_.assign(robots_.size(), -1);
            for (std::size_t p = 0; p < parts_.size(); ++p)
                if (state_.carrier[p] >= 0)
                    carriedPart_[static_cast<std::size_t>(state_.carrier[p])] = static_cast<int>(p);
            const auto extentAt = [&](std::size_t r) {
                const int p = carriedPart_[r];
                return extent(r, p, p < 0 ? Eigen::Isometry3d::Identity()
                                          : timeline_.partPhaseAt(static_cast<std::size_t>(p), t).X_ee_part);
            };
            skipAnchor = anchorPosition(skip, *q_skip);
            skipExtent = extentAt(skip);
            cull = std::isfinite(skipExtent);
            for (std::size_t r = 0; cull && r < robots_.size(); ++r)
            {
                if (r == skip)
                    continue;
                const double reach = extentAt(r);
                if (!std::isfinite(reach))
                    continue;
                const Eigen::Vector3d anchor = anchorPosition(r, state_.robotConfigurations[r]);
                if ((anchor - skipAnchor).norm() <= reach + skipExtent + margin + 1e-6)
                    continue;
                const std::vector<BodyId> &bodies = world_.groupBodies(robots_[r]->group.group());
                if (bodies.empty() || !world_.bodyEnabled(bodies.front()))
                    continue;  // disabled by the caller: leave it so
                world_.setGroupEnabled(robots_[r]->group.group(), false);
                culled_.push_back(r);
            }
        }
        for (std::size_t r = 0; r < robots_.size(); ++r)
        {
            if (r == skip || std::find(culled_.begin(), culled_.end(), r) != culled_.end())
                continue;
            const Eigen::VectorXd &q = state_.robotConfigurations[r];
            if (worldConfigurations_[r].size() == q.size() && worldConfigurations_[r] == q)
                continue;  // a waiting robot: no FK, no broad-phase refresh
            robots_[r]->group.update(world_, robots_[r]->kinematics, q);
            worldConfigurations_[r] = q;
        }
        for (std::size_t p = 0; p < parts_.size(); ++p)
        {
            if (worldPartPoseKnown_[p] && worldPartPoses_[p].matrix() == state_.partPoses[p].matrix())
                continue;  // a resting part
            world_.setBodyPose(parts_[p].body, state_.partPoses[p]);
            worldPartPoses_[p] = state_.partPoses[p];
            worldPartPoseKnown_[p] = true;
        }
        updateCarriedContacts();
    }

    void Scene::restoreCulled()
    {
        lastCulled_ = culled_.size();
        for (std::size_t r : culled_)
            world_.setGroupEnabled(robots_[r]->group.group(), true);
        culled_.clear();
    }

    void Scene::placeRobot(std::size_t r, const Eigen::VectorXd &q, std::vector<GroupId> &groups)
    {
        RobotEntry &robot = *robots_.at(r);
        robot.group.update(world_, robot.kinematics, q);
        worldConfigurations_[r] = q;
        groups.clear();
        groups.push_back(robot.group.group());
        const Eigen::Isometry3d X_world_tool = robot.kinematics.toolPose(*robot.endEffector);
        for (std::size_t p = 0; p < parts_.size(); ++p)
        {
            if (state_.carrier[p] != static_cast<int>(r))
                continue;
            // The carried part keeps its grasp: X_ee_part from the timeline's phase at this time.
            const PartPhase &phase = timeline_.partPhaseAt(p, state_.time);
            worldPartPoses_[p] = X_world_tool * phase.X_ee_part;
            worldPartPoseKnown_[p] = true;
            world_.setBodyPose(parts_[p].body, worldPartPoses_[p]);
            groups.push_back(parts_[p].group);
        }
    }

    bool Scene::robotInCollisionAt(std::size_t r, const Eigen::VectorXd &q, double t, double margin)
    {
        applyTime(t, r, &q, margin);  // robot r is placed at q right after: no FK at its timeline configuration
        std::vector<GroupId> groups;
        placeRobot(r, q, groups);
        const bool hit =
            groups.size() == 1 ? world_.inCollision(groups.front(), margin) : world_.inCollision(groups, margin);
        restoreCulled();
        return hit;
    }

    std::vector<CollisionPair> Scene::robotCollisionsAt(std::size_t r, const Eigen::VectorXd &q, double t,
                                                        double margin)
    {
        applyTime(t, r, &q, margin);
        std::vector<GroupId> groups;
        placeRobot(r, q, groups);
        std::vector<CollisionPair> pairs = world_.collidingPairs(groups, margin);
        restoreCulled();
        return pairs;
    }
}  // namespace stamp::scene
