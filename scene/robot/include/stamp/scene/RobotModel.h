// SPDX-License-Identifier: BSD-3-Clause
// A robot's kinematic tree, limits, collision shapes and tools, loaded from URDF (urdfdom) plus a
// small sidecar file.
//
// ---- URDF support -------------------------------------------------------------------------------
// Joints: revolute, continuous, prismatic, fixed; `planar` is expanded into three joints
// <name>_x (prismatic), <name>_y (prismatic), <name>_yaw (continuous) with two geometry-less links
// <name>_x_link, <name>_y_link between them (a mobile base is then an ordinary part of the chain).
// The plane's x direction is the joint frame's x axis projected onto the plane (its y axis if x is
// the normal); <limit lower upper> of a planar joint bound x and y when lower < upper.
// `floating` joints and `mimic` joints are rejected. Every movable joint needs <limit velocity>
// (> 0: the space-time planner needs v_max); revolute and prismatic joints also need lower < upper.
// Collision geometry: box, cylinder, sphere, mesh (read with assimp; `package://pkg/...` is
// resolved by looking for a folder `pkg` upwards from the URDF's folder, `file://` and relative
// paths against the URDF's folder). Visual and inertial elements are ignored.
//
// Joint vector order (the order of q everywhere in stamp): active joints in depth-first order of the
// kinematic tree from the root link, siblings in the order their <joint> elements appear in the file.
// For a serial chain that is simply base to tip. variableNames() lists it.
//
// ---- Sidecar file ---------------------------------------------------------------------------------
// `<dir>/<stem>.robot.json` beside `<dir>/<stem>.urdf` (found automatically; optional). JSON, with
// // and /* */ comments allowed. All keys optional; unknown keys are an error (typos should not be
// silently ignored).
//
//   {
//     "format": 1,                                   // sidecar format version
//     "home": { "base_x": 0.0, "shoulder": 0.4 },    // joint name -> position (rad / m); every active
//                                                    //   joint must be given, within its limits
//     "end_effectors": [
//       { "name": "vacuum",                          // unique per robot
//         "type": "vacuum",                          // "vacuum" | "two_finger"
//         "link": "tool_link",                       // link carrying the tool frame
//         "xyz": [0, 0, 0.05], "rpy": [0, 0, 0],     // X_link_tool, URDF convention (m, rad)
//         "max_opening": 0.08,                       // two_finger only (m), required there
//         "min_opening": 0.0 }                       // two_finger only (m), default 0
//     ],
//     "capabilities": ["pick", "place", "handover"], // what the task planner may assign; known:
//                                                    //   pick, place, handover
//     "allowed_collisions": [["link_a", "link_b"]]   // link pairs never checked for self-collision
//   }
//
// Without a sidecar: no end effectors, no capabilities, home = zero clamped into the limits.
// Errors in either file throw ModelError naming file, element and reason.
#pragma once

#include <stamp/scene/EndEffector.h>
#include <stamp/scene/Geometry.h>
#include <stamp/scene/ModelError.h>
#include <stamp/scene/SelfCollision.h>
#include <stamp/scene/TriangleMesh.h>

#include <Eigen/Geometry>

#include <memory>
#include <string>
#include <vector>

namespace stamp::scene
{
    enum class JointType
    {
        Revolute,    // rotation about axis, bounded
        Continuous,  // rotation about axis, unbounded (limits are +-infinity)
        Prismatic,   // translation along axis, bounded
        Fixed
    };
    const char *toString(JointType type);

    /** \brief One joint of the (expanded) kinematic tree. The child link's frame is the joint frame
        moved by the joint: X_parent_child = X_parent_joint * motion(axis, q). */
    struct Joint
    {
        std::string name;      // unique in the model (expanded planar joints: <urdf name>_x/_y/_yaw)
        std::string urdfName;  // the URDF <joint> it comes from
        JointType type{JointType::Fixed};
        int parentLink{-1};
        int childLink{-1};
        Eigen::Isometry3d X_parent_joint{Eigen::Isometry3d::Identity()};  // URDF <origin>
        Eigen::Vector3d axis{Eigen::Vector3d::UnitZ()};                   // unit, in the joint frame
        double lower{0.0};  // position limits (rad or m); -inf / +inf for continuous joints
        double upper{0.0};
        double maxVelocity{0.0};  // rad/s or m/s; 0 for fixed joints
        int index{-1};            // position in the joint vector q; -1 for fixed joints
        int line{0};              // line of the URDF <joint> element, 0 when unknown (loadString of no file)

        bool isActive() const { return index >= 0; }
    };

    /** \brief A rigid body with its collision shapes in its own frame. */
    struct Link
    {
        std::string name;
        int parentJoint{-1};  // -1 for the root link
        int parentLink{-1};
        std::vector<int> childJoints;
        std::vector<PlacedShape> collision;  // X_link_shape
        /** Parallel to collision: the triangles of Mesh shapes (scaled), nullptr for primitives. */
        std::vector<std::shared_ptr<const TriangleMesh>> meshes;
        /** A sphere (in the link frame) containing all collision shapes; radius 0 without geometry. */
        Eigen::Vector3d boundCenter{Eigen::Vector3d::Zero()};
        double boundRadius{0.0};
        int line{0};  // line of the URDF <link> element (planar helper links: the joint's), 0 when unknown

        bool hasGeometry() const { return !collision.empty(); }
    };

    /** \brief How to load a robot. */
    struct LoadOptions
    {
        /** Sidecar path; empty = `<stem>.robot.json` beside the URDF if that file exists. */
        std::string sidecarPath;
        /** Fail when no sidecar is found (the robots in resources/robots/ all have one). */
        bool requireSidecar{false};
        /** Used to compute selfCollisionPairs() at load time. */
        SelfCollisionOptions selfCollision;
    };

    /** \brief Kinematic tree + limits + collision shapes + tools of one robot type. Immutable once
        shared (robots of the same type share one model); placing a robot in a world is RobotInstance. */
    class RobotModel
    {
    public:
        /** Load a URDF file (and its sidecar, see the top of this header).
            \throws ModelError: missing/unreadable file, malformed XML, unknown or floating joint,
            missing limits, bad sidecar, unreadable mesh. */
        static std::shared_ptr<const RobotModel> loadFile(const std::string &urdfPath, const LoadOptions &options = {});

        /** Load URDF text. \a sourceName stands for the file in messages; relative mesh paths and
            the sidecar (only options.sidecarPath, no search) are resolved against \a baseDir. */
        static std::shared_ptr<const RobotModel> loadString(const std::string &urdfXml, const std::string &sourceName,
                                                            const LoadOptions &options = {},
                                                            const std::string &baseDir = ".");

        const std::string &name() const { return name_; }                // URDF <robot name>
        const std::string &sourcePath() const { return sourcePath_; }    // URDF file
        const std::string &sidecarPath() const { return sidecarPath_; }  // empty without sidecar

        // ---- structure ----
        const std::vector<Link> &links() const { return links_; }
        /** Joints in topological order (a joint's parent link is reached by earlier joints), which is
            also the order forward kinematics evaluates them in. */
        const std::vector<Joint> &joints() const { return joints_; }
        const Link &link(int i) const { return links_.at(static_cast<std::size_t>(i)); }
        const Joint &joint(int i) const { return joints_.at(static_cast<std::size_t>(i)); }
        int rootLink() const { return 0; }
        int findLink(const std::string &name) const;   // -1 when absent
        int findJoint(const std::string &name) const;  // -1 when absent
        /** \throws std::out_of_range when no link is named \a name. */
        int linkIndex(const std::string &name) const;
        /** \throws std::out_of_range when no joint is named \a name. */
        int jointIndex(const std::string &name) const;
        /** True when \a ancestor lies on the path from the root to \a link (a link is its own ancestor). */
        bool isAncestor(int ancestor, int link) const;

        // ---- joint vector ----
        int dof() const { return static_cast<int>(activeJoints_.size()); }
        /** activeJoints()[k] = index into joints() of the joint driving q[k]. */
        const std::vector<int> &activeJoints() const { return activeJoints_; }
        /** Names of the active joints in q order. */
        std::vector<std::string> variableNames() const;
        /** Position of joint \a jointName in q, -1 when absent or fixed. */
        int variableIndex(const std::string &jointName) const;
        const Eigen::VectorXd &lowerLimits() const { return lower_; }
        const Eigen::VectorXd &upperLimits() const { return upper_; }
        const Eigen::VectorXd &velocityLimits() const { return velocity_; }
        /** True when every q[k] is within [lower - tol, upper + tol]; false on a size mismatch. */
        bool withinLimits(const Eigen::Ref<const Eigen::VectorXd> &q, double tolerance = 0.0) const;
        Eigen::VectorXd clampToLimits(const Eigen::Ref<const Eigen::VectorXd> &q) const;
        /** Home configuration from the sidecar (zero clamped into the limits without one). */
        const Eigen::VectorXd &home() const { return home_; }

        // ---- tools and task-level facts (sidecar) ----
        const std::vector<EndEffector> &endEffectors() const { return endEffectors_; }
        const EndEffector *findEndEffector(const std::string &name) const;  // nullptr when absent
        /** \throws std::out_of_range when the model has no end effector named \a name. */
        const EndEffector &endEffector(const std::string &name) const;
        const std::vector<std::string> &capabilities() const { return capabilities_; }
        bool hasCapability(const std::string &capability) const;

        // ---- self-collision ----
        /** Pairs declared in the sidecar as never to be checked. */
        const std::vector<LinkPair> &allowedCollisions() const { return allowedCollisions_; }
        /** Link pairs a self-collision check must test (computed at load, see SelfCollision.h). */
        const std::vector<LinkPair> &selfCollisionPairs() const { return selfCollision_.checked; }
        /** Checked and excluded pairs with reasons. */
        const SelfCollisionPairs &selfCollisionReport() const { return selfCollision_; }

        // ---- adjustments for a scene (on a private copy: `auto m = std::make_shared<RobotModel>(*shared)`) ----
        /** Change the position limits of an active joint (e.g. a mobile base's x/y to the site size).
            \throws std::invalid_argument for a fixed/unknown joint or lower > upper. */
        void setPositionLimits(const std::string &jointName, double lower, double upper);
        /** Replace the home configuration. \throws std::invalid_argument when outside the limits. */
        void setHome(const Eigen::Ref<const Eigen::VectorXd> &q);
        /** Recompute selfCollisionPairs() (e.g. with more samples). */
        void recomputeSelfCollisionPairs(const SelfCollisionOptions &options);

    private:
        friend class RobotModelBuilder;  // the URDF/sidecar loader (RobotModel.cpp)

        std::string name_;
        std::string sourcePath_;
        std::string sidecarPath_;
        std::vector<Link> links_;
        std::vector<Joint> joints_;
        std::vector<int> activeJoints_;
        Eigen::VectorXd lower_, upper_, velocity_, home_;
        std::vector<EndEffector> endEffectors_;
        std::vector<std::string> capabilities_;
        std::vector<LinkPair> allowedCollisions_;
        SelfCollisionPairs selfCollision_;
    };
}  // namespace stamp::scene
