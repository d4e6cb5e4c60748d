// SPDX-License-Identifier: BSD-3-Clause
// Scenes for the keyframe tests: a ground slab, robots as collision groups, one part, static boxes.
#pragma once

#include <stamp/keyframes/KeyframeSolver.h>
#include <stamp/scene/RobotCollisionGroup.h>

#include <memory>
#include <string>
#include <vector>

namespace kftest
{
    using namespace stamp;

    inline std::shared_ptr<const scene::RobotModel> robotModel(const std::string &name)
    {
        return scene::RobotModel::loadFile(std::string(STAMP_RESOURCE_DIR) + "/robots/" + name + ".urdf");
    }

    inline Eigen::Isometry3d at(double x, double y, double z, double yaw = 0.0)
    {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = Eigen::Vector3d(x, y, z);
        X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        return X;
    }

    inline std::vector<scene::PlacedShape> boxShape(const Eigen::Vector3d &size)
    {
        scene::PlacedShape s;
        s.shape = scene::Shape::box(size);
        return {s};
    }

    /** A world with a ground slab (top at z = 0), static bodies, robots and one part. */
    struct Scene
    {
        scene::CollisionWorld world;
        scene::GroupId staticGroup, partGroup, placedGroup;
        std::vector<std::unique_ptr<scene::RobotInstance>> robots;
        std::vector<std::unique_ptr<scene::RobotCollisionGroup>> groups;
        scene::BodyId part, ground;
        keyframes::Subproblem problem;

        explicit Scene(const Eigen::Vector3d &partSize = Eigen::Vector3d(0.5, 0.25, 0.15))
        {
            staticGroup = world.addGroup("static", scene::BodyKind::Static);
            placedGroup = world.addGroup("placed", scene::BodyKind::Part);
            partGroup = world.addGroup("part", scene::BodyKind::Part);
            ground = world.addBody(staticGroup, "ground", boxShape(Eigen::Vector3d(40, 40, 0.1)), at(0, 0, -0.05));
            part = world.addBody(partGroup, "part", boxShape(partSize));
            problem.part.name = "part";
            problem.part.size = partSize;
            problem.world.world = &world;
            problem.world.partBody = part;
            // The part rests on the ground and on placed parts: those contacts are not collisions.
            world.setAllowedContact(part, ground);
        }

        scene::BodyId addStatic(const std::string &name, const Eigen::Vector3d &size, const Eigen::Isometry3d &X)
        {
            return world.addBody(staticGroup, name, boxShape(size), X);
        }
        scene::BodyId addPlaced(const std::string &name, const Eigen::Vector3d &size, const Eigen::Isometry3d &X)
        {
            return world.addBody(placedGroup, name, boxShape(size), X);
        }

        std::size_t addRobot(const std::string &name, std::shared_ptr<const scene::RobotModel> model,
                             const std::string &ee, std::vector<keyframes::TaskKind> tasks,
                             const Eigen::Isometry3d &X_world_base = Eigen::Isometry3d::Identity())
        {
            robots.push_back(std::make_unique<scene::RobotInstance>(name, model, X_world_base));
            groups.push_back(std::make_unique<scene::RobotCollisionGroup>(world, *robots.back()));
            keyframes::RobotSpec rs;
            rs.robot = robots.back().get();
            rs.endEffector = ee;
            rs.tasks = std::move(tasks);
            problem.robots.push_back(rs);
            problem.world.robotGroups.push_back(groups.back().get());
            // Links standing on the floor (a mobile base, a crane's mast foot) touch the ground.
            for (scene::BodyId b : world.groupBodies(groups.back()->group()))
                if (world.distance(b, ground).distance < 5e-3)
                    world.setAllowedContact(b, ground);
            return robots.size() - 1;
        }
    };

    inline std::vector<keyframes::TaskKind> pickPlaceRetract()
    {
        using keyframes::TaskKind;
        return {TaskKind::Pick, TaskKind::Place, TaskKind::Retract};
    }
}  // namespace kftest
