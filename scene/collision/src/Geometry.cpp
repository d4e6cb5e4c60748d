// SPDX-License-Identifier: BSD-3-Clause
// The named constructors and the URDF pose declared in Geometry.h.
#include <stamp/scene/Geometry.h>

namespace stamp::scene
{
    Shape Shape::box(const Eigen::Vector3d &size)
    {
        Shape s;
        s.type = Type::Box;
        s.size = size;
        return s;
    }

    Shape Shape::cylinder(double radius, double length)
    {
        Shape s;
        s.type = Type::Cylinder;
        s.radius = radius;
        s.length = length;
        return s;
    }

    Shape Shape::sphere(double radius)
    {
        Shape s;
        s.type = Type::Sphere;
        s.radius = radius;
        return s;
    }

    Shape Shape::capsule(double radius, double length)
    {
        Shape s;
        s.type = Type::Capsule;
        s.radius = radius;
        s.length = length;
        return s;
    }

    Eigen::Isometry3d poseFromXyzRpy(const Eigen::Vector3d &xyz, const Eigen::Vector3d &rpy)
    {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                      Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                         .toRotationMatrix();
        X.translation() = xyz;
        return X;
    }

    Shape Shape::mesh(const std::string &path, const Eigen::Vector3d &scale)
    {
        Shape s;
        s.type = Type::Mesh;
        s.meshPath = path;
        s.scale = scale;
        return s;
    }
}  // namespace stamp::scene
