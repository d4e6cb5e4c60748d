// SPDX-License-Identifier: BSD-3-Clause
// The collision world: static bodies, parts and robot links as FCL objects behind a broad phase,
// with boolean collision (optionally with a clearance margin), signed distance with witness points
// and normals (for the keyframe optimizer's gradients), and allowed contacts.
#pragma once

#include <stamp/scene/Geometry.h>

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace stamp::scene
{
    /** \brief Index of a body in a CollisionWorld. A distinct type from GroupId so that the
        allowed-contact overloads cannot be confused. */
    struct BodyId
    {
        static constexpr std::uint32_t invalidValue = std::numeric_limits<std::uint32_t>::max();
        std::uint32_t value{invalidValue};

        bool valid() const { return value != invalidValue; }
        friend bool operator==(BodyId a, BodyId b) { return a.value == b.value; }
        friend bool operator!=(BodyId a, BodyId b) { return a.value != b.value; }
        friend bool operator<(BodyId a, BodyId b) { return a.value < b.value; }
    };

    /** \brief Index of a group (an owner: one robot, one part, the static environment, ...). */
    struct GroupId
    {
        static constexpr std::uint32_t invalidValue = std::numeric_limits<std::uint32_t>::max();
        std::uint32_t value{invalidValue};

        bool valid() const { return value != invalidValue; }
        friend bool operator==(GroupId a, GroupId b) { return a.value == b.value; }
        friend bool operator!=(GroupId a, GroupId b) { return a.value != b.value; }
        friend bool operator<(GroupId a, GroupId b) { return a.value < b.value; }
    };

    /** \brief What a group's bodies are, which decides their broad phase. The shapes of static
        bodies and parts keep their world boxes side by side (a moved, i.e. carried, part rewrites
        its own), and a query scans them once for the whole queried group, in shape order. Robot
        links move with every configuration but stay together per robot, so they are found
        through one box per robot, then per link. Either way the candidates of a query come out
        in one order whatever moved before. */
    enum class BodyKind
    {
        Static,    // ground, fences, scaffolding
        Part,      // building parts (resting or carried)
        RobotLink  // links of a robot; one group per robot
    };

    /** \brief A pose where a contact tolerance applies (CollisionWorld::setContactTolerance):
        body a at X_world_a and, with withB, body b at X_world_b. */
    struct ContactPose
    {
        Eigen::Isometry3d X_world_a{Eigen::Isometry3d::Identity()};
        bool withB{false};
        Eigen::Isometry3d X_world_b{Eigen::Isometry3d::Identity()};
    };

    /** \brief A pair of bodies reported by a collision query; `a` belongs to the queried
        body/group. */
    struct CollisionPair
    {
        BodyId a;
        BodyId b;
    };

    /** \brief Signed distance between two bodies with witness points and normal.

        Sign and normal convention (all vectors in the world frame):
        - `distance` > 0: separation; `distance` < 0: penetration, `-distance` is the penetration
          depth (minimum translation that separates the bodies); 0: touching.
        - `pointA` lies on body A, `pointB` on body B. When separated they are the closest points;
          when penetrating, `pointA` is the point of A deepest inside B and `pointB` the point of B
          deepest inside A (translating B by `pointA - pointB` separates the bodies).
        - `normal` is a unit vector pointing from B towards A. It is the gradient of the signed
          distance with respect to a translation of body A:  distance(A + delta, B) ≈ distance +
          normal · delta, and  distance == normal · (pointA - pointB)  in both the separated and
          the penetrating case.

        Gradient for the keyframe optimizer: if the witness point of A moves with the joint vector
        q through the point Jacobian J_A(q) = d pointA / dq (3 x n, point fixed in A's link), and
        likewise J_B for body B (zero if B does not depend on q), then
            d distance / dq = normal^T (J_A(pointA) - J_B(pointB)).
        For "robot vs world" queries, A is always the robot's link, so d/dq = normal^T J_A.
        The normal is continuous through contact (it does not flip when penetration begins).

        Accuracy: sphere/capsule pairs with spheres, capsules and boxes are computed in closed
        form (exact). Other separated convex pairs use FCL's libccd GJK (converges from above,
        errors up to ~1e-4 m seen). Penetrating boxes use the separating-axis test; all other
        penetrating convex pairs (cylinders with anything, a capsule axis inside a box, crossing
        capsule axes) minimize the overlap of the two support functions over directions (exact
        up to ~1e-9 m, witness points on the touching features; FCL's EPA is never used).
        Meshes are triangle surfaces: a penetration
        depth involving a mesh is FCL's contact-based estimate, its witness points straddle the
        deepest contact along the normal, and a body wholly inside a closed mesh is not in
        collision at all. */
    struct DistanceResult
    {
        double distance{std::numeric_limits<double>::infinity()};
        BodyId bodyA;
        BodyId bodyB;
        Eigen::Vector3d pointA{Eigen::Vector3d::Zero()};
        Eigen::Vector3d pointB{Eigen::Vector3d::Zero()};
        Eigen::Vector3d normal{Eigen::Vector3d::UnitZ()};

        /** \brief False when no pair was within the query's maximum distance. */
        bool found() const { return bodyA.valid() && bodyB.valid(); }
    };

    /** \brief All bodies of a construction scene in FCL, with a broad phase (see BodyKind).

        Usage: add groups (one per robot, one per part, one for the static environment), add
        bodies to them (each body is one or more shapes rigidly attached to a body frame), then
        update body poses (cheap: the shape transforms and tight AABBs are recomputed, the broad
        phase is refreshed lazily before the next query) and ask queries.

        Allowed contacts (pairs ignored by collision and distance queries, but not by the explicit
        two-body `distance`): body-body (e.g. adjacent links of a robot), body-group (a gripper
        link and the part it holds), group-group (a placed part and its support). Disabled bodies,
        and the bodies of ignored groups, are left out entirely by group queries.

        Self-collision: a group with self-collision enabled (the default for RobotLink groups)
        checks all non-allowed pairs of its own bodies in group queries. Other groups' bodies are
        never checked against bodies of the same group.

        Thread safety: queries are `const` but refresh cached broad-phase state; do not run
        queries concurrently on one world (use one world per thread). */
    class CollisionWorld
    {
    public:
        CollisionWorld();
        ~CollisionWorld();
        CollisionWorld(CollisionWorld &&) noexcept;
        CollisionWorld &operator=(CollisionWorld &&) noexcept;
        CollisionWorld(const CollisionWorld &) = delete;
        CollisionWorld &operator=(const CollisionWorld &) = delete;

        // ---- building ---------------------------------------------------------------------------

        /** \brief Add a group; names must be unique.
            \throws std::invalid_argument when the name is taken. */
        GroupId addGroup(const std::string &name, BodyKind kind);

        /** \brief Add a body of one or more shapes (X_parent_shape is relative to the body frame)
            at pose X_world_body. Meshes are read by loadTriangleMesh (assimp), once per path and
            scale, into FCL BVH models (OBBRSS).
            Names must be unique within the group.
            \throws std::invalid_argument on bad shapes (non-positive sizes, empty shape list),
            std::runtime_error on unreadable meshes. */
        BodyId addBody(GroupId group, const std::string &name, const std::vector<PlacedShape> &shapes,
                       const Eigen::Isometry3d &X_world_body = Eigen::Isometry3d::Identity());

        std::size_t numBodies() const;
        std::size_t numGroups() const;
        const std::string &bodyName(BodyId body) const;
        const std::string &groupName(GroupId group) const;
        BodyKind groupKind(GroupId group) const;
        GroupId bodyGroup(BodyId body) const;
        const std::vector<BodyId> &groupBodies(GroupId group) const;
        /** \brief Shapes of a body as given to addBody. */
        const std::vector<PlacedShape> &bodyShapes(BodyId body) const;
        /** \brief Invalid id if there is no such group / body. */
        GroupId findGroup(const std::string &name) const;
        BodyId findBody(GroupId group, const std::string &name) const;

        // ---- state ------------------------------------------------------------------------------

        void setBodyPose(BodyId body, const Eigen::Isometry3d &X_world_body);
        const Eigen::Isometry3d &bodyPose(BodyId body) const;
        /** \brief Set the poses of all bodies of a group, in groupBodies() order (e.g. the link
            poses of a robot from forward kinematics). */
        void setGroupPoses(GroupId group, const std::vector<Eigen::Isometry3d> &X_world_bodies);

        void setBodyEnabled(BodyId body, bool enabled);
        bool bodyEnabled(BodyId body) const;
        void setGroupEnabled(GroupId group, bool enabled);
        /** \brief Leaves a whole group out of every query, as if all its bodies were disabled
            (true), or takes it back (false), in O(1) whatever the group's size and without
            touching the bodies' own enabled flags: for callers that leave groups out query by
            query (the scene's proximity culling). Not ignored by default. */
        void setGroupIgnored(GroupId group, bool ignored);
        bool groupIgnored(GroupId group) const;

        void setSelfCollision(GroupId group, bool enabled);
        bool selfCollision(GroupId group) const;

        // ---- allowed contacts -------------------------------------------------------------------

        void setAllowedContact(BodyId a, BodyId b, bool allowed = true);
        void setAllowedContact(BodyId body, GroupId group, bool allowed = true);
        void setAllowedContact(GroupId a, GroupId b, bool allowed = true);
        /** \brief Self-collision exclusions of a group given by body (link) names, e.g. the
            adjacent-link pairs of a robot.
            \throws std::invalid_argument on unknown names. */
        void setAllowedContacts(GroupId group, const std::vector<std::pair<std::string, std::string>> &bodyPairs,
                                bool allowed = true);
        bool isContactAllowed(BodyId a, BodyId b) const;
        void clearAllowedContacts();

        /** \brief Contact tolerance of a body pair (m, >= 0; 0 removes it): the pair may overlap
            by up to this much. Every query (collision with a margin, minDistance, distancesBelow,
            collidingPairs) sees the pair's signed distance plus the tolerance, i.e. it collides
            only when the true shapes overlap deeper than the tolerance (minus the margin); the
            explicit two-body distance() stays the true one. Meant for contacts a design asks for
            (a part on its support, neighbours of one course, a tool on the face it grasps), so
            that they can be checked in the true shapes without shrinking anything. Throws
            std::invalid_argument for unknown bodies, a body with itself or a bad value. */
        void setContactTolerance(BodyId a, BodyId b, double tolerance);
        /** \brief The same, but only while body a is within \a reach (m) and \a reachAngle
            (rad) of one of the poses \a where (and body b of that entry's X_world_b if it has
            one): a part near the pose where it touches its support by design, not anywhere.
            An empty \a where is the tolerance anywhere, as above. */
        void setContactTolerance(BodyId a, BodyId b, double tolerance, std::vector<ContactPose> where, double reach,
                                 double reachAngle);
        /** \brief The pair's tolerance as the bodies are posed now (0 outside its poses). */
        double contactTolerance(BodyId a, BodyId b) const;
        void clearContactTolerances();

        // ---- queries ----------------------------------------------------------------------------

        /** \brief True if the body is in collision with (or closer than `margin` to) any other
            enabled body that is not of its own group and not allowed. */
        bool inCollision(BodyId body, double margin = 0.0) const;
        /** \brief True if any body of the group is in collision with (or closer than `margin`
            to) any enabled body of other groups, or (with self-collision) any non-allowed pair of
            its own bodies is. */
        bool inCollision(GroupId group, double margin = 0.0) const;
        /** \brief All colliding pairs (for diagnostics and the plan validator), each body pair
            once, at most maxPairs. */
        std::vector<CollisionPair> collidingPairs(GroupId group, double margin = 0.0,
                                                  std::size_t maxPairs = std::numeric_limits<std::size_t>::max()) const;

        /** \brief Several groups as one query, e.g. the robots and the part of a handover
            subproblem: their bodies against everything outside the set, plus pairs among them
            (bodies of different groups unless allowed, bodies of one group if it has
            self-collision). Pass a std::vector (a braced single id picks the one-group overload). */
        bool inCollision(const std::vector<GroupId> &groups, double margin = 0.0) const;
        std::vector<CollisionPair> collidingPairs(const std::vector<GroupId> &groups, double margin = 0.0,
                                                  std::size_t maxPairs = std::numeric_limits<std::size_t>::max()) const;

        /** \brief Signed distance between two bodies (minimum over their shape pairs), regardless
            of groups, allowed contacts and enabled flags. */
        DistanceResult distance(BodyId a, BodyId b) const;
        /** \brief Minimum signed distance from the body (as A) to all enabled, non-allowed bodies
            of other groups; pairs farther than maxDistance may be skipped (found() false if
            none is closer). */
        DistanceResult minDistance(BodyId body, double maxDistance = std::numeric_limits<double>::infinity()) const;
        /** \brief Minimum over the group's bodies (as A) against other groups and, with
            self-collision, the group's own non-allowed pairs. */
        DistanceResult minDistance(GroupId group, double maxDistance = std::numeric_limits<double>::infinity()) const;
        /** \brief One result per body pair (group body as A) with signed distance < threshold:
            the set of active collision constraints for an optimizer. */
        std::vector<DistanceResult> distancesBelow(GroupId group, double threshold) const;
        /** \brief The \a count (>= 1) closest of distancesBelow(group, threshold) in the order
            (distance, bodyA, bodyB) by id, exactly those results; cheaper when more pairs are
            within the threshold (shape pairs that cannot be among them are not measured). */
        std::vector<DistanceResult> closestBelow(GroupId group, double threshold, std::size_t count) const;
        /** \brief Multi-group versions (see inCollision(const std::vector<GroupId> &, double)). */
        DistanceResult minDistance(const std::vector<GroupId> &groups,
                                   double maxDistance = std::numeric_limits<double>::infinity()) const;
        std::vector<DistanceResult> distancesBelow(const std::vector<GroupId> &groups, double threshold) const;

        // ---- tuning / testing -------------------------------------------------------------------

        /** \brief With false, queries test every pair exhaustively (no broad phase, no AABB
            pruning). Same answers, slower; used by tests to validate the broad phase. */
        void setUseBroadPhase(bool use);
        bool useBroadPhase() const;

        // ---- copies for other threads -------------------------------------------------------------

        /** \brief Counts the changes of the world's settings: bodies and groups added, bodies
            enabled or disabled, self-collision, allowed contacts, contact tolerances and the
            broad-phase switch. setGroupIgnored is not one (a per-query switch; see
            copySettingsFrom). */
        std::uint64_t settingsRevision() const;
        /** \brief Takes over \a other's settings (those settingsRevision() counts), for a world
            built with the same groups and bodies in the same order: a copy of a world that
            another thread queries (Scene::syncFrom). Poses and ignored groups stay this world's
            own. \throws std::invalid_argument if the groups or bodies differ in number or name. */
        void copySettingsFrom(const CollisionWorld &other);

    private:
        std::vector<BodyId> bodiesOf(const std::vector<GroupId> &groups) const;

        struct Impl;
        std::unique_ptr<Impl> impl_;
    };
}  // namespace stamp::scene
