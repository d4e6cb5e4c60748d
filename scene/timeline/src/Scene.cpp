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
                case Shape::Type::Box:
                    r = 0.5 * shape.size.norm();
                    break;
                case Shape::Type::Cylinder:
                    r = std::hypot(shape.radius, 0.5 * shape.length);
                    break;
                case Shape::Type::Sphere:
                    r = shape.radius;
                    break;
                case Shape::Type::Capsule:
                    r = shape.radius + 0.5 * shape.length;
                    break;
                case Shape::Type::Mesh:
                    break;
            }
            return placed.X_parent_shape.translation().norm() + r;
        }

    }  // namespace

    Scene::Scene()
    {
        staticGroup_ = world_.addGroup("static", BodyKind::Static);
        // The timeline asks for end-effector poses of carrying robots; answer with each robot's
        // own kinematics (one FK per query: the timeline caches per stateAt call).
        timeline_.setEndEffectorPoseFunction(
            [this](std::size_t r, const Eigen::VectorXd &q) { return toolPose(r, q); });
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
        entry->toolBelow.assign(robot.model().joints().size(), 0);
        for (int link = ee->link; link >= 0;)
        {
            const int joint = robot.model().links()[static_cast<std::size_t>(link)].parentJoint;
            if (joint < 0)
                break;
            entry->toolBelow[static_cast<std::size_t>(joint)] = 1;
            link = robot.model().joints()[static_cast<std::size_t>(joint)].parentLink;
        }
        entry->group.update(world_, entry->kinematics, q_initial);
        broadPhase_.addRobot(entry->instance, *ee);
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
        largestPartRadius_ = std::max(largestPartRadius_, part.radius);
        broadPhase_.addPart(part.radius);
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
        // Derived from the timeline at each query, so not a setting a copy must take over
        // (settingsRevision leaves these changes out).
        const auto allowCarrier = [this](BodyId tool, GroupId part, bool allowed) {
            world_.setAllowedContact(tool, part, allowed);
            ++carrierContactChanges_;
        };
        for (std::size_t p = 0; p < parts_.size(); ++p)
        {
            const int carrier = state_.carrier[p];
            if (carrier == allowedCarrier_[p])
            {
                // Whoever poses robots in the world directly (the keyframe solver) may have
                // toggled the pair since: the carrier's tool touches what it holds.
                if (carrier >= 0 && robots_[static_cast<std::size_t>(carrier)]->toolBody.valid() &&
                    !world_.isContactAllowed(robots_[static_cast<std::size_t>(carrier)]->toolBody, parts_[p].body))
                    allowCarrier(robots_[static_cast<std::size_t>(carrier)]->toolBody, parts_[p].group, true);
                continue;
            }
            if (allowedCarrier_[p] >= 0 && robots_[static_cast<std::size_t>(allowedCarrier_[p])]->toolBody.valid())
                allowCarrier(robots_[static_cast<std::size_t>(allowedCarrier_[p])]->toolBody, parts_[p].group, false);
            if (carrier >= 0 && robots_[static_cast<std::size_t>(carrier)]->toolBody.valid())
                allowCarrier(robots_[static_cast<std::size_t>(carrier)]->toolBody, parts_[p].group, true);
            allowedCarrier_[p] = carrier;
        }
    }

    std::uint64_t Scene::settingsRevision() const
    {
        return world_.settingsRevision() - carrierContactChanges_;
    }

    void Scene::syncFrom(const Scene &source)
    {
        if (&source == this)
            return;
        if (syncedFrom_ != nullptr && syncedFrom_ != &source)
            throw std::logic_error("Scene::syncFrom: this copy follows another scene");
        if (source.robots_.size() != robots_.size() || source.parts_.size() != parts_.size())
            throw std::invalid_argument("Scene::syncFrom: the scenes differ in their robots or parts");
        const bool first = syncedFrom_ == nullptr;
        if (first || syncedTimelineRevision_ != source.timeline_.revision())
        {
            timeline_.assignMotion(source.timeline_);
            phasesCurrent_ = false;  // queryPhases_ points into the parts' old phases
            syncedTimelineRevision_ = source.timeline_.revision();
        }
        const std::uint64_t settings = source.settingsRevision();
        if (first || syncedSettingsRevision_ != settings || settingsRevision() != ownSettingsRevision_)
        {
            world_.copySettingsFrom(source.world_);
            allowedCarrier_ = source.allowedCarrier_;
            syncedSettingsRevision_ = settings;
            ownSettingsRevision_ = settingsRevision();
        }
        culling_ = source.culling_;
        syncedFrom_ = &source;
    }

    void Scene::setTime(double t)
    {
        applyTime(t, robots_.size());
    }

    void Scene::setTimeExcept(double t, const std::vector<std::size_t> &posedElsewhere, std::size_t partPosedElsewhere)
    {
        std::vector<char> &skip = freshKinematics_;  // scratch of the queries, free here
        skip.assign(robots_.size(), 0);
        for (std::size_t r : posedElsewhere)
            skip.at(r) = 1;
        poseEverything(t, &skip);
        worldPartPoseKnown_.at(partPosedElsewhere) = false;
    }

    void Scene::poseEverything(double t, const std::vector<char> *skip)
    {
        phasesCurrent_ = false;  // parts may be posed anywhere now
        timeline_.stateAt(t, state_);
        for (std::size_t r = 0; r < robots_.size(); ++r)
            if (skip != nullptr && (*skip)[r])
                worldConfigurations_[r].resize(0);  // the caller's to pose: forgotten
            else
                poseRobot(r);
        for (std::size_t p = 0; p < parts_.size(); ++p)
            posePart(p, state_.partPoses[p]);
        updateCarriedContacts();
    }

    void Scene::invalidatePoses()
    {
        for (Eigen::VectorXd &q : worldConfigurations_)
            q.resize(0);
        std::fill(worldPartPoseKnown_.begin(), worldPartPoseKnown_.end(), false);
        phasesCurrent_ = false;
    }

    void Scene::invalidatePoses(const std::vector<std::size_t> &moved)
    {
        for (std::size_t r : moved)
            worldConfigurations_.at(r).resize(0);
        std::fill(worldPartPoseKnown_.begin(), worldPartPoseKnown_.end(), false);
        phasesCurrent_ = false;
    }

    Eigen::AlignedBox3d Scene::sweptBounds(std::size_t r, double t)
    {
        if (r >= robots_.size())
            throw std::out_of_range("Scene::sweptBounds: no robot " + std::to_string(r));
        return broadPhase_.bounds(timeline_, r, SweptBroadPhase::bucketOf(t));
    }

    void Scene::applyTime(double t, std::size_t skip, const Eigen::VectorXd *q_skip, double margin)
    {
        const bool query = q_skip != nullptr && skip < robots_.size();
        if (!query)
        {
            poseEverything(t, nullptr);
            return;
        }
        // A query for robot skip: who carries what comes from the phases alone; configurations
        // and forward kinematics only for the robots that are not culled, robot skip at q_skip
        // (its groups, with the part it carries, in queryGroups_).
        state_.time = t;
        state_.robotConfigurations.resize(robots_.size());
        applyPhases(t);
        // Proximity culling: the robots whose swept boxes over this time's bucket stay apart
        // from robot skip's own box (at q_skip, with its part) by more than the query margin
        // cannot touch it; they and the parts they carry are disabled for this query rather
        // than posed (a carried part lies inside its carrier's box).
        // Robot skip at q_skip first: its kinematics then give its box.
        placeRobot(skip, *q_skip, queryGroups_);
        culledRobot_.assign(robots_.size(), 0);
        if (culling_)
        {
            RobotEntry &queried = *robots_[skip];
            std::vector<std::pair<std::size_t, Eigen::Isometry3d>> &held = heldScratch_;
            held.clear();
            for (std::size_t p : carriedParts_)
                if (state_.carrier[p] == static_cast<int>(skip))
                    held.emplace_back(p, queryPhases_[p]->X_ee_part);
            queryBounds_.clear();
            broadPhase_.addSpheres(skip, queried.kinematics, held, margin + 1e-6, queryBounds_);
            std::vector<char> &keep = keepScratch_;
            broadPhase_.reaching(timeline_, t, skip, queryBounds_, keep);
            for (std::size_t r = 0; r < robots_.size(); ++r)
            {
                if (r == skip || keep[r])
                    continue;
                // Ignored, not disabled: O(1), and a group the caller disabled stays so.
                world_.setGroupIgnored(robots_[r]->group.group(), true);
                culled_.push_back(r);
                culledRobot_[r] = 1;
            }
        }
        std::vector<char> &fresh = freshKinematics_;
        fresh.assign(robots_.size(), 0);
        ++counters_.queries;
        for (std::size_t r = 0; r < robots_.size(); ++r)
        {
            if (r == skip || culledRobot_[r])
                continue;
            timeline_.robotConfigurationAt(r, t, state_.robotConfigurations[r]);
            fresh[r] = poseRobot(r) ? 1 : 0;
            ++counters_.keptRobots;
            counters_.posedRobots += fresh[r];
        }
        for (std::size_t p : carriedParts_)
        {
            const auto c = static_cast<std::size_t>(state_.carrier[p]);
            if (c == skip)
                continue;  // moves with robot skip: placed above
            if (culledRobot_[c])
            {
                world_.setGroupIgnored(parts_[p].group, true);
                culledParts_.push_back(p);
                continue;
            }
            // The carrier's kinematics holds its configuration if it was just posed; else (it
            // waits) compute its tool pose.
            const RobotEntry &robot = *robots_[c];
            counters_.toolPoses += fresh[c] ? 0 : 1;
            const Eigen::Isometry3d X_world_tool =
                fresh[c] ? robot.kinematics.toolPose(*robot.endEffector) : toolPose(c, state_.robotConfigurations[c]);
            state_.partPoses[p] = X_world_tool * queryPhases_[p]->X_ee_part;
            posePart(p, state_.partPoses[p]);
        }
        updateCarriedContacts();
    }

    void Scene::applyPhases(double t)
    {
        const std::uint64_t revision = timeline_.revision();
        if (phasesCurrent_ && revision == phasesRevision_ && t >= phasesFrom_ && t < phasesUntil_)
            return;
        if (revision != phasesRevision_)
        {
            // A part's first phase holds for all earlier times: only the later starts count.
            phaseStarts_.clear();
            for (std::size_t p = 0; p < parts_.size(); ++p)
            {
                const std::vector<PartPhase> &phases = timeline_.partPhases(p);
                for (std::size_t k = 1; k < phases.size(); ++k)
                    phaseStarts_.push_back(phases[k].start);
            }
            std::sort(phaseStarts_.begin(), phaseStarts_.end());
            phasesRevision_ = revision;
        }
        // Timeline::partPhaseAt takes the last phase starting at or before t.
        const auto next = std::upper_bound(phaseStarts_.begin(), phaseStarts_.end(), t);
        phasesFrom_ = next == phaseStarts_.begin() ? -std::numeric_limits<double>::infinity() : *(next - 1);
        phasesUntil_ = next == phaseStarts_.end() ? std::numeric_limits<double>::infinity() : *next;
        state_.partPoses.resize(parts_.size());
        state_.carrier.resize(parts_.size());
        queryPhases_.resize(parts_.size());
        carriedParts_.clear();
        for (std::size_t p = 0; p < parts_.size(); ++p)
        {
            const PartPhase &phase = timeline_.partPhaseAt(p, t);
            queryPhases_[p] = &phase;
            if (phase.mode == PartPhase::Mode::Resting)
            {
                state_.carrier[p] = -1;
                state_.partPoses[p] = phase.X_world_part;
                posePart(p, phase.X_world_part);
            }
            else
            {
                state_.carrier[p] = static_cast<int>(phase.robot);
                carriedParts_.push_back(p);
            }
        }
        phasesCurrent_ = true;
    }

    bool Scene::poseRobot(std::size_t r)
    {
        const Eigen::VectorXd &q = state_.robotConfigurations[r];
        if (worldConfigurations_[r].size() == q.size() && worldConfigurations_[r] == q)
            return false;  // a waiting robot: no FK, no broad-phase refresh
        robots_[r]->group.update(world_, robots_[r]->kinematics, q);
        worldConfigurations_[r] = q;
        return true;
    }

    void Scene::posePart(std::size_t p, const Eigen::Isometry3d &X_world_part)
    {
        if (worldPartPoseKnown_[p] && worldPartPoses_[p].matrix() == X_world_part.matrix())
            return;  // a resting part
        world_.setBodyPose(parts_[p].body, X_world_part);
        worldPartPoses_[p] = X_world_part;
        worldPartPoseKnown_[p] = true;
    }

    void Scene::restoreCulled()
    {
        lastCulled_ = culled_.size();
        for (std::size_t r : culled_)
            world_.setGroupIgnored(robots_[r]->group.group(), false);
        for (std::size_t p : culledParts_)
            world_.setGroupIgnored(parts_[p].group, false);
        culled_.clear();
        culledParts_.clear();
    }

    void Scene::placeRobot(std::size_t r, const Eigen::VectorXd &q, std::vector<GroupId> &groups)
    {
        RobotEntry &robot = *robots_.at(r);
        robot.group.update(world_, robot.kinematics, q);
        worldConfigurations_[r] = q;
        groups.clear();
        groups.push_back(robot.group.group());
        const Eigen::Isometry3d X_world_tool = robot.kinematics.toolPose(*robot.endEffector);
        for (std::size_t p : carriedParts_)
        {
            if (state_.carrier[p] != static_cast<int>(r))
                continue;
            // The carried part keeps its grasp: X_ee_part from the timeline's phase at this time.
            worldPartPoses_[p] = X_world_tool * queryPhases_[p]->X_ee_part;
            worldPartPoseKnown_[p] = true;
            world_.setBodyPose(parts_[p].body, worldPartPoses_[p]);
            groups.push_back(parts_[p].group);
        }
    }

    bool Scene::robotInCollisionAt(std::size_t r, const Eigen::VectorXd &q, double t, double margin)
    {
        applyTime(t, r, &q, margin);  // robot r at q, everything else at time t
        const std::vector<GroupId> &groups = queryGroups_;
        const bool hit =
            groups.size() == 1 ? world_.inCollision(groups.front(), margin) : world_.inCollision(groups, margin);
        restoreCulled();
        return hit;
    }

    std::vector<DistanceResult> Scene::robotDistancesAt(std::size_t r, const Eigen::VectorXd &q, double t,
                                                        double threshold, std::vector<std::size_t> *near)
    {
        applyTime(t, r, &q, std::max(threshold, 0.0));
        std::vector<DistanceResult> pairs = world_.distancesBelow(queryGroups_, threshold);
        if (near != nullptr)
        {
            near->clear();
            for (std::size_t k = 0; k < robots_.size(); ++k)
                if (k != r && !culledRobot_[k])
                    near->push_back(k);
        }
        restoreCulled();
        return pairs;
    }

    int Scene::bodyMover(BodyId body) const
    {
        const GroupId group = world_.bodyGroup(body);
        for (std::size_t k = 0; k < robots_.size(); ++k)
            if (robots_[k]->group.group() == group)
                return static_cast<int>(k);
        for (std::size_t p = 0; p < parts_.size(); ++p)
            if (parts_[p].group == group)
                return p < state_.carrier.size() ? state_.carrier[p] : -1;
        return -1;
    }

    double Scene::motionBound(std::size_t r, const Eigen::VectorXd &a, const Eigen::VectorXd &b) const
    {
        const RobotEntry &robot = *robots_.at(r);
        const std::vector<Joint> &joints = robot.instance.model().joints();
        const double heldRadius = largestPartRadius_;
        double motion = 0.0;
        for (std::size_t j = 0; j < joints.size(); ++j)
        {
            if (!joints[j].isActive())
                continue;
            const double dq = std::abs(b[joints[j].index] - a[joints[j].index]);
            if (dq == 0.0)
                continue;
            double rho = broadPhase_.linkReach(r)[j];
            // A part held at the tool: its points lie within twice its radius of the tool
            // point (the grasp is on or in the part).
            if (joints[j].type != JointType::Prismatic && robot.toolBelow[j])
                rho = std::max(rho, broadPhase_.toolReach(r)[j] + 2.0 * heldRadius);
            motion += rho * dq;
        }
        return motion;
    }

    double Scene::timelineMotion(std::size_t r, double t0, double t1) const
    {
        if (!(t1 > t0))
            return 0.0;
        const std::vector<double> &times = timeline_.robotTimes(r);
        if (times.empty() || t1 <= times.front() || t0 >= times.back())
            return 0.0;
        // Called for every other robot at each step of a dense re-check: no allocation.
        Eigen::VectorXd &a = motionScratchA_, &b = motionScratchB_;
        timeline_.robotConfigurationAt(r, t0, a);
        double motion = 0.0;
        for (auto it = std::upper_bound(times.begin(), times.end(), t0); it != times.end() && *it < t1; ++it)
        {
            timeline_.robotConfigurationAt(r, *it, b);
            motion += motionBound(r, a, b);
            a.swap(b);
        }
        timeline_.robotConfigurationAt(r, t1, b);
        return motion + motionBound(r, a, b);
    }

    std::vector<CollisionPair> Scene::robotCollisionsAt(std::size_t r, const Eigen::VectorXd &q, double t,
                                                        double margin)
    {
        applyTime(t, r, &q, margin);
        std::vector<CollisionPair> pairs = world_.collidingPairs(queryGroups_, margin);
        restoreCulled();
        return pairs;
    }
}  // namespace stamp::scene
