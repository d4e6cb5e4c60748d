// SPDX-License-Identifier: BSD-3-Clause
#include <stamp/scene/Scene.h>

#include <stdexcept>

namespace stamp::scene
{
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

    void Scene::applyTime(double t, std::size_t skip)
    {
        timeline_.stateAt(t, state_);
        for (std::size_t r = 0; r < robots_.size(); ++r)
        {
            if (r == skip)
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
        applyTime(t, r);  // robot r is placed at q right after: no FK at its timeline configuration
        std::vector<GroupId> groups;
        placeRobot(r, q, groups);
        return groups.size() == 1 ? world_.inCollision(groups.front(), margin) : world_.inCollision(groups, margin);
    }

    std::vector<CollisionPair> Scene::robotCollisionsAt(std::size_t r, const Eigen::VectorXd &q, double t,
                                                        double margin)
    {
        applyTime(t, r);
        std::vector<GroupId> groups;
        placeRobot(r, q, groups);
        return world_.collidingPairs(groups, margin);
    }
}  // namespace stamp::scene
