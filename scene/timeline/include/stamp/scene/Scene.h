// SPDX-License-Identifier: BSD-3-Clause
// Robots, parts and static bodies in one collision world whose state follows a timeline: the
// world "as it is at time t" of the paper's Eq. 2, which the planners query.
#pragma once

#include <stamp/scene/CollisionWorld.h>
#include <stamp/scene/Kinematics.h>
#include <stamp/scene/RobotCollisionGroup.h>
#include <stamp/scene/RobotInstance.h>
#include <stamp/scene/SweptBroadPhase.h>
#include <stamp/scene/Timeline.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace stamp::scene
{
    /** \brief A CollisionWorld driven by a Timeline.

        Robot r (index in the timeline and here alike) is a RobotInstance whose links form one group;
        its end effector (the model's first one unless named) gives the timeline the pose that a
        carried part follows. Part p is one body in a group of its own; static bodies share one
        group. setTime(t) puts every robot and part where the timeline says it is at t (Eq. 2:
        planned motion up to T_r, the last configuration after it). While a robot carries a part,
        contact between the tool's link and that part is allowed (a vacuum cup touches what it
        holds); every other pair is checked.

        robotInCollisionAt(r, q, t) is the query of a planner working on robot r: robot r at q,
        everything else as at time t, and a part that r carries at t moving rigidly with r's tool.
        Such a query poses only the robots that can come near robot r (proximity culling, on by
        default): the timeline is cut into short time buckets, and for each other robot and
        bucket a box holds everything the robot (with what it carries) sweeps in that bucket
        (its link spheres at the bucket's ends and waypoints, grown by half the largest point
        displacement between them: see sweptBounds and SweptBroadPhase). A robot whose box
        meets none of robot r's link (and part) spheres at q, grown by the margin, is neither
        moved nor checked: its group, and those of the parts it carries, are ignored by the
        world for that query (CollisionWorld::setGroupIgnored, O(1)). A robot's boxes are
        computed when first needed and kept until its own timeline changes
        (Timeline::robotRevision). The answer is the same as without culling (tested); only
        the forward kinematics and broad-phase updates of far robots are saved, so that a
        query's cost follows the robots near it, not all planned ones (queryCounters()).
        Not thread-safe: one Scene per planning thread. */
    class Scene
    {
    public:
        Scene();
        Scene(const Scene &) = delete;
        Scene &operator=(const Scene &) = delete;

        /** \brief Adds a robot at its initial configuration; returns its index.
            \throws std::invalid_argument for a duplicate name, an unknown end effector or a
            configuration of the wrong size. */
        std::size_t addRobot(const RobotInstance &robot, const Eigen::VectorXd &q_initial,
                             const std::string &endEffector = "");
        /** \brief Adds a part resting at its start pose; returns its index. */
        std::size_t addPart(const std::string &name, const std::vector<PlacedShape> &shapes,
                            const Eigen::Isometry3d &X_world_part_start);
        /** \brief Adds a static body (ground, fences, scaffolding). */
        BodyId addStatic(const std::string &name, const std::vector<PlacedShape> &shapes,
                         const Eigen::Isometry3d &X_world_body = Eigen::Isometry3d::Identity());

        CollisionWorld &world() { return world_; }
        const CollisionWorld &world() const { return world_; }
        Timeline &timeline() { return timeline_; }
        const Timeline &timeline() const { return timeline_; }

        std::size_t numRobots() const { return robots_.size(); }
        std::size_t numParts() const { return parts_.size(); }
        const RobotInstance &robot(std::size_t r) const { return robots_.at(r)->instance; }
        const EndEffector &endEffector(std::size_t r) const { return *robots_.at(r)->endEffector; }
        const RobotCollisionGroup &robotGroup(std::size_t r) const { return robots_.at(r)->group; }
        /** Mutable access for optimizers that pose the robot themselves (the keyframe solver). */
        RobotCollisionGroup &robotGroup(std::size_t r) { return robots_.at(r)->group; }
        BodyId toolBody(std::size_t r) const { return robots_.at(r)->toolBody; }
        BodyId partBody(std::size_t p) const { return parts_.at(p).body; }
        GroupId partGroup(std::size_t p) const { return parts_.at(p).group; }

        /** \brief X_world_tool of robot r at configuration q. */
        Eigen::Isometry3d toolPose(std::size_t r, const Eigen::VectorXd &q) const;

        /** \brief Every robot and part as the timeline says at time t. */
        void setTime(double t);
        /** \brief setTime(t) for a caller that poses the robots \a posedElsewhere and the part
            \a partPosedElsewhere in world() itself right after (a keyframe solver staging its
            subproblem): those robots are not posed, and their poses and the part's are forgotten
            as by invalidatePoses(), so the next setTime() or query sets them again. Everything
            else is as setTime(t) leaves it. */
        void setTimeExcept(double t, const std::vector<std::size_t> &posedElsewhere, std::size_t partPosedElsewhere);
        /** \brief The timeline state of the last setTime() (a query since fills it only for
            the robots and parts it posed). */
        const SceneState &state() const { return state_; }

        /** \brief Turn the proximity culling of robotInCollisionAt / robotCollisionsAt on or off. */
        void setProximityCulling(bool enabled) { culling_ = enabled; }
        bool proximityCulling() const { return culling_; }
        /** \brief Length of the time buckets of the swept bounds. */
        static constexpr double kSweptBucket = SweptBroadPhase::kBucket;  // s
        /** \brief A box (world frame) holding robot r and the parts it carries at every time of
            the bucket [k h, (k + 1) h] (h = kSweptBucket) that holds t, as the timeline says.
            Robot motion is linear in q between the timeline's points, so a point of the robot
            moves by at most D = sum_j rho_j |dq_j| between two consecutive sample times (rho_j:
            a bound on its distance from joint j's axis, from the kinematic chain; 1 for
            prismatic joints) and stays within D / 2 of where it is at one of them; the box is
            the union of the link (and part) spheres at the samples grown by that. Empty (no
            bound) for t < 0 or far beyond any plan. */
        Eigen::AlignedBox3d sweptBounds(std::size_t r, double t);
        /** \brief How many robots the last robotInCollisionAt / robotCollisionsAt left out. */
        std::size_t lastCulledCount() const { return lastCulled_; }
        /** \brief What the queries (robotInCollisionAt, robotDistancesAt, robotCollisionsAt) cost
            in forward kinematics, summed since construction or resetQueryCounters(): per query
            the queried robot is posed once, plus `posedRobots` (other robots kept by the culling
            whose configuration changed since the world last held them) and `toolPoses` (the tool
            pose of a kept, unmoved robot that carries a part); `keptRobots` counts the other
            robots the culling kept, `boxesComputed` the swept boxes computed (see
            SweptBroadPhase). */
        struct QueryCounters
        {
            std::uint64_t queries{0};
            std::uint64_t keptRobots{0};
            std::uint64_t posedRobots{0};
            std::uint64_t toolPoses{0};
            std::uint64_t boxesComputed{0};
        };
        QueryCounters queryCounters() const
        {
            QueryCounters counters = counters_;
            counters.boxesComputed = broadPhase_.computedBoxes() - boxesBefore_;
            return counters;
        }
        void resetQueryCounters()
        {
            counters_ = QueryCounters{};
            boxesBefore_ = broadPhase_.computedBoxes();
        }

        /** \brief Forget which poses the world holds: the next query sets every robot and part.
            Call it after moving robots or parts in world() directly (an optimizer posing its own
            robots); queries only update what changed since the last one otherwise. */
        void invalidatePoses();
        /** \brief The same for a caller that moved only the robots \a moved (and any parts)
            directly, e.g. a keyframe solver posing its subproblem's robots and part: forgets their
            poses and those of every part, and keeps what the world holds for the other robots, so
            that the next setTime() or query poses only those of them whose configuration
            changed (with many robots, most wait); every part is set again. */
        void invalidatePoses(const std::vector<std::size_t> &moved);

        /** \brief Robot r at configuration q at time t (with the part it carries then) in
            collision with, or closer than `margin` to, anything else as it is at t, or in
            self-collision. Leaves the world at time t with robot r at q. */
        bool robotInCollisionAt(std::size_t r, const Eigen::VectorXd &q, double t, double margin = 0.0);

        /** \brief The body pairs of the same query (robot r at q with what it carries, against
            everything else as at t and itself) whose signed distance (contact tolerances added,
            see CollisionWorld::setContactTolerance) is below \a threshold, one per pair, robot
            r's body as A. \a near (if given) receives the other robots the proximity culling
            kept: only they can come within \a threshold of robot r (at q) during the time bucket
            [k h, (k + 1) h) holding t. */
        std::vector<DistanceResult> robotDistancesAt(std::size_t r, const Eigen::VectorXd &q, double t,
                                                     double threshold, std::vector<std::size_t> *near = nullptr);
        /** \brief Which robot's motion moves a body at time t of the last query: the robot whose
            link it is or who carries it then; -1 for static bodies and resting parts. */
        int bodyMover(BodyId body) const;

        /** \brief m: how far any point of robot r's links, or of any part it might hold (the
            largest part, grasped anywhere on it), can move when its joints go from a to b on a
            straight line in joint space: sum_j rho_j |b_j - a_j| (rho_j as in sweptBounds). */
        double motionBound(std::size_t r, const Eigen::VectorXd &a, const Eigen::VectorXd &b) const;
        /** \brief The same along robot r's timeline motion during [t0, t1] (its waypoints in
            between included; 0 while it holds still). */
        double timelineMotion(std::size_t r, double t0, double t1) const;

        /** \brief The colliding pairs of the same query, for diagnostics and validators. */
        std::vector<CollisionPair> robotCollisionsAt(std::size_t r, const Eigen::VectorXd &q, double t,
                                                     double margin = 0.0);

        /** \brief Makes this scene answer every query as \a source does: a copy of the scene for
            another planning thread. This scene must have been built like \a source (the same
            robots, parts and static bodies added in the same order) and must follow only that
            one source (std::logic_error otherwise). It takes over the source's timeline
            (Timeline::assignMotion) and its world's settings (CollisionWorld::copySettingsFrom),
            each only if it changed since the last call (revisions compared), so calling it
            before every batch of queries costs two comparisons when nothing changed. What the
            queries themselves set (the poses, the proximity culling's ignored groups, the
            contact allowed between a carrier's tool and what it carries) each scene keeps for
            itself. Settings changed in this scene's own world since the last call (a keyframe
            solver staging its robots in it directly) are overwritten with the source's. */
        void syncFrom(const Scene &source);
        /** \brief Counts the changes of the world's settings (CollisionWorld::settingsRevision)
            other than the carrier contacts the queries set themselves. */
        std::uint64_t settingsRevision() const;

    private:
        struct RobotEntry
        {
            RobotEntry(CollisionWorld &world, const RobotInstance &robot)
              : instance(robot), kinematics(robot.makeKinematics()), group(world, robot)
            {}
            RobotInstance instance;
            mutable Kinematics kinematics;
            RobotCollisionGroup group;
            const EndEffector *endEffector{nullptr};
            BodyId toolBody;
            std::vector<char> toolBelow;  // per joint of the model: the tool's link is in its subtree
        };
        struct PartEntry
        {
            GroupId group;
            BodyId body;
            double radius{0.0};  // about the part frame's origin, holding all its shapes (+inf: unknown)
        };

        /** Place robot r at q; move the part it carries (if any) with it (phases from
            queryPhases_ and carriedParts_, filled by applyPhases); queried groups out. */
        void placeRobot(std::size_t r, const Eigen::VectorXd &q, std::vector<GroupId> &groups);
        void updateCarriedContacts();
        /** setTime(t) (skip = numRobots()), or the world of a query: robot \a skip at \a q_skip
            (its groups in queryGroups_), everything else at time t; with culling on, the robots
            that cannot reach it there, and what they carry, are ignored instead of posed (see
            culled_; restoreCulled() undoes that). */
        void applyTime(double t, std::size_t skip, const Eigen::VectorXd *q_skip = nullptr, double margin = 0.0);
        /** Every robot and part at time t as the timeline says, except the robots marked in
            \a skip (if given), whose poses are forgotten instead (the caller poses them). */
        void poseEverything(double t, const std::vector<char> *skip);
        /** Takes back the robots and parts the last culled query ignored. */
        void restoreCulled();
        /** Puts robot r at state_'s configuration unless the world has it there; true if it
            moved it (its kinematics then hold that configuration). */
        bool poseRobot(std::size_t r);
        /** Puts part p at X_world_part unless the world has it there. */
        void posePart(std::size_t p, const Eigen::Isometry3d &X_world_part);

        CollisionWorld world_;
        Timeline timeline_;
        std::vector<std::unique_ptr<RobotEntry>> robots_;
        std::vector<PartEntry> parts_;
        double largestPartRadius_{0.0};                            // of parts_: a held part's reach in motionBound
        mutable Eigen::VectorXd motionScratchA_, motionScratchB_;  // timelineMotion's configurations
        GroupId staticGroup_;
        SceneState state_;
        std::vector<int> allowedCarrier_;  // per part: robot whose tool contact is allowed, or -1
        // What the world holds (the last configuration / pose set), so a query only moves what
        // changed: resting parts and waiting robots stay put from one query to the next, and
        // the broad phase is not refreshed for them. Empty / invalid after invalidatePoses().
        std::vector<Eigen::VectorXd> worldConfigurations_;
        std::vector<Eigen::Isometry3d> worldPartPoses_;
        std::vector<bool> worldPartPoseKnown_;
        bool culling_{true};
        std::vector<std::size_t> culled_;             // robots ignored for the current query
        std::vector<std::size_t> culledParts_;        // parts (carried by culled robots) ignored for it
        std::vector<char> culledRobot_;               // per robot: culled in the current query
        std::vector<char> freshKinematics_;           // per robot: its kinematics hold this query's pose
        std::vector<GroupId> queryGroups_;            // the queried robot's group and its carried parts'
        std::vector<const PartPhase *> queryPhases_;  // per part, its phase at the query time
        std::vector<std::pair<std::size_t, Eigen::Isometry3d>> heldScratch_;  // the queried robot's parts
        // Queries between two consecutive phase changes of any part see the same phases: who
        // carries what, and where the resting parts rest. The last query's interval
        // [phasesFrom_, phasesUntil_) of the timeline's phase start times (phaseStarts_, of
        // revision phasesRevision_) keeps queryPhases_, state_.carrier, the resting parts where
        // the world has them and the carried ones in carriedParts_; a query inside it skips the
        // per-part work. Off (phasesCurrent_ false) after setTime or invalidatePoses.
        std::vector<double> phaseStarts_;
        std::uint64_t phasesRevision_{~std::uint64_t{0}};
        double phasesFrom_{0.0};
        double phasesUntil_{0.0};
        bool phasesCurrent_{false};
        std::vector<std::size_t> carriedParts_;
        /** Fills queryPhases_, state_.carrier and carriedParts_ for time t, and puts the resting
            parts where they rest, unless the last query's phases still hold at t. */
        void applyPhases(double t);
        // The space-time broad phase (swept boxes per robot and time bucket) and a query's
        // bounds and kept robots.
        SweptBroadPhase broadPhase_;
        QueryBounds queryBounds_;
        std::vector<char> keepScratch_;
        std::size_t lastCulled_{0};
        QueryCounters counters_;
        std::uint64_t boxesBefore_{0};
        // syncFrom: the scene this one copies and the revisions it last took over.
        const Scene *syncedFrom_{nullptr};
        std::uint64_t syncedTimelineRevision_{0};
        std::uint64_t syncedSettingsRevision_{0};
        std::uint64_t ownSettingsRevision_{0};    // settingsRevision() right after the last sync
        std::uint64_t carrierContactChanges_{0};  // world setting changes by updateCarriedContacts
    };
}  // namespace stamp::scene
