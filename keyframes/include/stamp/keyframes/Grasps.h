// SPDX-License-Identifier: BSD-3-Clause
// Grasp families on a box part: the discrete choice (face, and for two fingers the closing side)
// and its continuous parameters, as the keyframe optimizer sees them (paper Sec. III: gripping by
// touch is the default manipulation constraint).
#pragma once

#include <stamp/scene/EndEffector.h>

#include <Eigen/Geometry>

#include <vector>

namespace stamp::keyframes
{
    /** \brief A face of a box centred at the part origin: outward normal n, in-plane axes u, v
        (u x v = n), half extents along them, and the face centre (all in the part frame). Faces
        are numbered +x, -x, +y, -y, +z, -z. */
    struct BoxFace
    {
        Eigen::Vector3d normal, u, v, centre;
        double halfU{0.0}, halfV{0.0};
    };
    std::vector<BoxFace> boxFaces(const Eigen::Vector3d &size);

    /** \brief A grasp family: X_part_tool(s, w, theta) = Trans(origin + s u + w v) * R0 * Rz(theta).
        Tool z (approach) = R0 z = -face normal. Parameters with a zero range are not variables. */
    struct GraspFamily
    {
        int face{-1};
        Eigen::Vector3d origin{Eigen::Vector3d::Zero()};  // grasp point at s = w = 0 (part frame)
        Eigen::Matrix3d R0{Eigen::Matrix3d::Identity()};   // tool orientation at theta = 0
        Eigen::Vector3d u{Eigen::Vector3d::UnitX()}, v{Eigen::Vector3d::UnitY()};
        double rangeU{0.0}, rangeV{0.0};  // |s| <= rangeU, |w| <= rangeV
        bool freeRotation{false};         // theta a variable (vacuum); else fixed at theta0
        double theta0{0.0};

        Eigen::Isometry3d pose(double s, double w, double theta) const;
    };

    /** \brief Families for a tool on a box of \a size. Vacuum: every face, the tool point inset by
        \a inset from the edges, rotation about the normal free. Two-finger: the fingers close across
        the part's shortest side (it must fit, min..max opening), centred; approach on either face
        perpendicular to the closing direction's neighbours, at \a fingerDepth below the face, free
        along the face's long direction, theta0 in {0, pi} (two families per face). */
    std::vector<GraspFamily> graspFamilies(const scene::EndEffector &tool, const Eigen::Vector3d &size, double inset,
                                           double fingerDepth);
}  // namespace stamp::keyframes
