// SPDX-License-Identifier: BSD-3-Clause
// Small fixtures shared by the tests that plan whole problems (tests/tamp, tests/benchmarks):
// poses, a mobile manipulator at a base pose, the first parts of a generated building.
#pragma once

#include <stamp/tamp/Building.h>
#include <stamp/tamp/Problem.h>
#include <stamp/tamp/SceneFile.h>

#include <ompl/util/Console.h>

#include <Eigen/Geometry>

#include <cstddef>
#include <string>

namespace stamp::tests
{
    /** The space-time planner logs every solution at debug level; keep the test output readable. */
    inline const bool kQuietOmpl = [] {
        ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
        return true;
    }();

    /** Translation (x, y, z) and a turn about z. */
    inline Eigen::Isometry3d at(double x, double y, double z, double yaw = 0.0)
    {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = Eigen::Vector3d(x, y, z);
        X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        return X;
    }

    /** The first n parts of a generated building, their supply re-laid on a spiral of \a radius. */
    inline tamp::Building firstParts(tamp::Building building, std::size_t n, double radius = 2.0)
    {
        building.parts.resize(n);
        building.edges.reset();
        tamp::SupplySpiral spiral;
        spiral.baseRadius = radius;
        tamp::layOutSupplySpiral(building, spiral);
        return building;
    }

    /** \brief A box part of the given size (full edge lengths) with its goal and start poses. */
    inline tamp::Part boxPart(const std::string &name, std::size_t id, const Eigen::Vector3d &size,
                              const Eigen::Isometry3d &X_world_goal, const Eigen::Isometry3d &X_world_start)
    {
        tamp::Part part;
        part.name = name;
        part.id = id;
        part.shape = scene::Shape::box(size);
        part.X_world_goal = X_world_goal;
        part.X_world_start = X_world_start;
        return part;
    }

    /** A mobile manipulator (resources/robots) at home with its base at (x, y, yaw). */
    inline tamp::RobotSetup mobileManipulator(const std::string &name, double x, double y, double yaw = 0.0)
    {
        tamp::RobotSetup robot = tamp::makeRobot(name, "mobile_manipulator");
        robot.q_initial = robot.model->home();
        robot.q_initial[0] = x;
        robot.q_initial[1] = y;
        robot.q_initial[2] = yaw;
        return robot;
    }
}  // namespace stamp::tests
