// SPDX-License-Identifier: BSD-3-Clause
// A space-time broad phase over the committed trajectories of a Timeline (the fixed past of the
// paper's Eq. 2): per robot and short time bucket, a world box of everything the robot (with the
// parts it carries) sweeps in that bucket, so that a query at time t poses and checks only the
// robots whose box can reach the queried robot (tracker issue 25: the cost of one query should
// not grow with the number of robots already planned).
#pragma once

#include <stamp/scene/EndEffector.h>
#include <stamp/scene/Kinematics.h>
#include <stamp/scene/RobotInstance.h>
#include <stamp/scene/Timeline.h>

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace stamp::scene
{
    /** \brief The bounding boxes of one query: the queried robot's link spheres (and those of the
        parts it carries), each as a box, and their union. */
    struct QueryBounds
    {
        Eigen::AlignedBox3d all;
        std::vector<Eigen::AlignedBox3d> spheres;
        void clear()
        {
            all.setEmpty();
            spheres.clear();
        }
    };

    /** \brief Swept boxes of the timeline's robots per time bucket [k h, (k + 1) h] (h = kBucket).

        Robot r's box over bucket k holds every point of its links' collision geometry, and of
        every part it carries at some time of the bucket, at every time of the bucket: robot
        motion is linear in q between the timeline's points, so a point of the robot moves by at
        most D = sum_j rho_j |dq_j| between two consecutive sample times (rho_j: a bound on its
        distance from joint j's axis, from the kinematic chain whatever the joint values; 1 for
        prismatic joints) and stays within D / 2 of where it is at one of them; the box is the
        union of the link (and part) bounding spheres at the samples (the bucket's ends and the
        timeline's points inside it) grown by that. A part or link without a finite bound (a
        mesh of unknown size) makes the box unbounded (it reaches everything).

        Boxes are computed when first asked for and kept, bucket after bucket with all robots of
        a bucket side by side (a query reads one bucket's boxes in one sweep), each stamped with
        the robot's Timeline::robotRevision(): a change of one robot's trajectory or of the
        parts it carries recomputes that robot's boxes only. Not thread-safe. */
    class SweptBroadPhase
    {
    public:
        /** \brief Length of the time buckets (s). */
        static constexpr double kBucket = 0.1;

        /** \brief Registers robot r (in timeline order) with the end effector a carried part
            follows. The instance must outlive this object's use of it. */
        void addRobot(const RobotInstance &robot, const EndEffector &endEffector);
        /** \brief Registers part p (in timeline order): \a radius about the part frame's origin
            holds all its shapes (+inf: unknown). */
        void addPart(double radius);

        std::size_t numRobots() const { return robots_.size(); }
        /** \brief Per joint of robot r's model: a bound on the distance from its axis of any
            point of the links downstream of it (1 for prismatic joints, 0 for fixed ones). */
        const std::vector<double> &linkReach(std::size_t r) const { return robots_.at(r).linkReach; }
        /** \brief The same for robot r's tool point (0 where the tool is not downstream). */
        const std::vector<double> &toolReach(std::size_t r) const { return robots_.at(r).toolReach; }
        double partRadius(std::size_t p) const { return partRadius_.at(p); }

        /** \brief The bucket holding t, or -1 (no bound) for t < 0, NaN or far beyond any plan. */
        static long bucketOf(double t);
        /** \brief Robot r's swept box over bucket k (unbounded for k < 0). */
        const Eigen::AlignedBox3d &bounds(const Timeline &timeline, std::size_t r, long k);

        /** \brief Adds robot r's link spheres at the pose \a kinematics holds, and the spheres of
            the parts it holds at the given grasps (part, X_ee_part), each grown by \a grow, to
            \a query (one box per sphere, and their union). */
        void addSpheres(std::size_t r, const Kinematics &kinematics,
                        const std::vector<std::pair<std::size_t, Eigen::Isometry3d>> &held, double grow,
                        QueryBounds &query) const;

        /** \brief How many boxes were computed (not found in the cache) so far. */
        std::uint64_t computedBoxes() const { return computed_; }

        /** \brief The robots that can reach \a query at time t: keep[k] = 1 for every robot k other
            than \a skip whose swept box over t's bucket meets one of the query's sphere boxes
            (every robot when t has no bucket), 0 for the others (keep[skip] = 0). */
        void reaching(const Timeline &timeline, double t, std::size_t skip, const QueryBounds &query,
                      std::vector<char> &keep);

    private:
        struct RobotBounds
        {
            RobotBounds(const RobotInstance &robot, const EndEffector &ee);
            const RobotInstance *instance;
            const EndEffector *endEffector;
            std::vector<double> linkReach;
            std::vector<double> toolReach;
            Kinematics kinematics;  // its own: the scene's kinematics hold the world's poses
        };
        struct Slot
        {
            Eigen::AlignedBox3d box;
            std::uint64_t revision{0};  // Timeline::robotRevision() it is of; 0: not computed
        };
        Slot &slot(std::size_t r, long k);
        Eigen::AlignedBox3d compute(const Timeline &timeline, std::size_t r, long k);

        std::vector<RobotBounds> robots_;
        std::vector<double> partRadius_;
        std::vector<Slot> slots_;  // bucket k, robot r at k * numRobots() + r
        std::size_t slotRobots_{0};
        std::uint64_t computed_{0};
        // Scratch of compute().
        std::vector<double> samples_;
        std::vector<Eigen::VectorXd> q_;
        std::vector<double> displacement_;
        std::vector<double> rho_;
        std::vector<std::pair<std::size_t, Eigen::Isometry3d>> held_;
        QueryBounds spheres_;
    };
}  // namespace stamp::scene
