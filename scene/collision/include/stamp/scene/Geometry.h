// SPDX-License-Identifier: BSD-3-Clause
// Geometry shared by the robot model (collision shapes of links) and the collision world.
#pragma once

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace stamp::scene
{
    /** \brief A collision primitive in its own frame (centred at the origin; cylinders and capsules
        along their local z axis, as in URDF). SI units. */
    struct Shape
    {
        enum class Type
        {
            Box,       // size = full edge lengths (x, y, z)
            Cylinder,  // radius, length
            Sphere,    // radius
            Capsule,   // radius, length of the cylindrical part (total length + 2 * radius)
            Mesh       // meshPath (STL / OBJ / DAE), scale
        };
        Type type{Type::Box};
        Eigen::Vector3d size{Eigen::Vector3d::Zero()};
        double radius{0.0};
        double length{0.0};
        std::string meshPath;
        Eigen::Vector3d scale{Eigen::Vector3d::Ones()};

        static Shape box(const Eigen::Vector3d &size);
        static Shape cylinder(double radius, double length);
        static Shape sphere(double radius);
        static Shape capsule(double radius, double length);
        static Shape mesh(const std::string &path, const Eigen::Vector3d &scale = Eigen::Vector3d::Ones());
    };

    /** \brief The pose URDF's <origin xyz="..." rpy="..."/> means: translation \a xyz, rotation
        fixed-axis roll about x, then pitch about y, then yaw about z, i.e.
        R = Rz(yaw) Ry(pitch) Rx(roll) with \a rpy = (roll, pitch, yaw). Used for robot sidecars
        and scene files alike. */
    Eigen::Isometry3d poseFromXyzRpy(const Eigen::Vector3d &xyz, const Eigen::Vector3d &rpy);

    /** \brief A shape placed in some parent frame (e.g. a link frame): X_parent_shape. */
    struct PlacedShape
    {
        Shape shape;
        Eigen::Isometry3d X_parent_shape{Eigen::Isometry3d::Identity()};
    };
}  // namespace stamp::scene
