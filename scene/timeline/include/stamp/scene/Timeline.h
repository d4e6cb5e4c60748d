// SPDX-License-Identifier: BSD-3-Clause
// The timeline of everything already planned (the paper's Eq. 2): per robot a time-parameterized
// joint trajectory up to its "planned until" time T_r, per part a sequence of resting / carried
// phases up to T_o, and cheap checkpoints to undo appended subproblems when the planner
// backtracks.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace stamp::scene
{
    /** \brief A time-parameterized joint-space path, interpolated linearly between points.
        Times in s (strictly increasing), positions in rad / m. */
    struct Trajectory
    {
        std::vector<double> times;
        std::vector<Eigen::VectorXd> positions;
    };

    /** \brief The trajectory's configuration at time t into q: linear interpolation between its
        points, its first point before it starts and its last point after it ends (the Timeline's
        convention). The trajectory must have at least one point. */
    void interpolate(const Trajectory &trajectory, double t, Eigen::VectorXd &q);

    /** \brief World pose of a robot's end effector (tool frame) at configuration q:
        X_world_ee(robot, q). The timeline only stores joint vectors; the caller (who owns the
        robot models) supplies forward kinematics through this function. */
    using EndEffectorPoseFn = std::function<Eigen::Isometry3d(std::size_t robot, const Eigen::VectorXd &q)>;

    /** \brief One phase of a part's life: from `start` (s) until the next phase begins it rests at
        X_world_part, or is carried by `robot` with the fixed offset X_ee_part. */
    struct PartPhase
    {
        enum class Mode
        {
            Resting,
            Carried
        };
        double start{0.0};
        Mode mode{Mode::Resting};
        Eigen::Isometry3d X_world_part{Eigen::Isometry3d::Identity()};  // Resting
        std::size_t robot{0};                                           // Carried
        Eigen::Isometry3d X_ee_part{Eigen::Isometry3d::Identity()};     // Carried
    };

    /** \brief Everything at one time: robot configurations and part poses (indices as in the
        timeline). carrier[p] is the carrying robot, or -1 while the part rests. */
    struct SceneState
    {
        double time{0.0};
        std::vector<Eigen::VectorXd> robotConfigurations;
        std::vector<Eigen::Isometry3d> partPoses;
        std::vector<int> carrier;
    };

    /** \brief Opaque token of Timeline::checkpoint(). */
    struct TimelineCheckpoint
    {
        std::size_t logSize{0};
        std::uint64_t lastSerial{0};
    };

    /** \brief Fixed past of all robots and parts (paper Eq. 2).

        Robot r: an initial configuration (held for all t before its first trajectory point) and
        appended trajectory points. Its "planned until" time T_r is the time of its last point
        (0 if nothing has been planned, as in the paper). For t <= T_r the configuration is the
        linear interpolation of the points around t (binary search); for t > T_r it is the last
        configuration (inactive robots wait where they stopped).

        Part p: a start pose, then phases appended in time order (attach = pick or handover,
        place); T_o is the start time of its last phase (0 if none). At a phase's start time the
        new phase already applies, i.e. phases are intervals [start, next start).

        Undo: every append is logged; checkpoint() returns a token and rollback(token) removes
        everything appended after it, restoring the earlier state exactly (truncation, no
        recomputation). Robots and parts themselves are not part of the undo log.

        Continuous joints are interpolated linearly like any other joint (no wrapping): planners
        must produce unwrapped values. */
    class Timeline
    {
    public:
        explicit Timeline(EndEffectorPoseFn X_world_ee = {});

        /** \brief The end-effector pose function used for carried parts. */
        void setEndEffectorPoseFunction(EndEffectorPoseFn X_world_ee);

        /** \brief Tolerance (rad or m, max norm) for the continuity check of appended
            trajectories against the configuration they start from. Default 1e-6. */
        void setContinuityTolerance(double tolerance);
        double continuityTolerance() const;

        // ---- setup ------------------------------------------------------------------------------

        /** \brief Add a robot (index = order of addition). Names must be unique and non-empty
            (std::invalid_argument otherwise). */
        std::size_t addRobot(const std::string &name, const Eigen::VectorXd &q_initial);
        /** \brief Add a part resting at its start pose. Names must be unique and non-empty. */
        std::size_t addPart(const std::string &name, const Eigen::Isometry3d &X_world_part_start);
        /** \brief Index of the robot / part with that name; -1 if none. */
        int findRobot(const std::string &name) const;
        int findPart(const std::string &name) const;

        std::size_t numRobots() const;
        std::size_t numParts() const;
        const std::string &robotName(std::size_t robot) const;
        const std::string &partName(std::size_t part) const;
        std::size_t robotDof(std::size_t robot) const;

        // ---- appending (Eq. 2: extends the fixed past) -------------------------------------------

        /** \brief T_r: time of the robot's last trajectory point (0 if none). */
        double plannedUntil(std::size_t robot) const;
        /** \brief T_o: start time of the part's last phase (0 if none). */
        double partPlannedUntil(std::size_t part) const;

        /** \brief Append a trajectory to robot r. Requirements (std::invalid_argument otherwise):
            at least one point, strictly increasing finite times, times[0] >= T_r, every position
            of the robot's dimension and finite, and positions[0] equal (within the continuity
            tolerance) to the configuration held at T_r: a trajectory continues where the robot
            is. A first point at exactly T_r is merged with the existing last point; a later first
            point means the robot waits from T_r until times[0]. */
        void appendTrajectory(std::size_t robot, const std::vector<double> &times,
                              const std::vector<Eigen::VectorXd> &positions);
        void appendTrajectory(std::size_t robot, const Trajectory &trajectory);
        /** \brief The robot holds its configuration until t (t >= T_r); T_r becomes t. */
        void appendWait(std::size_t robot, double t);

        /** \brief From time t the part is carried by robot `robot`, its pose being
            X_world_ee(robot, q_robot(t')) * X_ee_part for t' >= t. Used for a pick and, while
            carried by another robot, for a handover. t >= T_o. */
        void attachPart(std::size_t part, double t, std::size_t robot, const Eigen::Isometry3d &X_ee_part);
        /** \brief From time t the part rests at X_world_part (a place). t >= T_o. */
        void placePart(std::size_t part, double t, const Eigen::Isometry3d &X_world_part);
        /** \brief Place the part where its carrier holds it at time t (needs the end-effector
            function); returns that pose.
            \throws std::logic_error if the part is not carried at t. */
        Eigen::Isometry3d releasePart(std::size_t part, double t);

        // ---- queries ----------------------------------------------------------------------------

        /** \brief Configuration of the robot at time t into q (resized if needed; no allocation
            when q already has the robot's dimension). */
        void robotConfigurationAt(std::size_t robot, double t, Eigen::VectorXd &q) const;
        Eigen::VectorXd robotConfigurationAt(std::size_t robot, double t) const;
        /** \brief The phase of the part at time t. */
        const PartPhase &partPhaseAt(std::size_t part, double t) const;
        /** \brief Pose of the part at time t (evaluates the carrier's end effector if carried). */
        Eigen::Isometry3d partPoseAt(std::size_t part, double t) const;
        /** \brief All robot configurations and part poses at time t, computing each carrier's
            configuration once. Reuses the storage of `state`. */
        void stateAt(double t, SceneState &state) const;
        SceneState stateAt(double t) const;

        /** \brief The robot's stored points: its initial configuration at time 0 followed by all
            appended points (the first point of an appended trajectory at exactly T_r is merged
            with the point before it). */
        Trajectory robotTrajectory(std::size_t robot) const;
        /** \brief The times of the robot's stored points (those of robotTrajectory), without a copy. */
        const std::vector<double> &robotTimes(std::size_t robot) const;
        const std::vector<PartPhase> &partPhases(std::size_t part) const;

        /** \brief A counter that changes with every change of any robot's or part's timeline
            (appends, attach / place, rollback, new robots or parts): caches of what the timeline
            says (Scene's swept bounds) compare it to know they are stale. */
        std::uint64_t revision() const { return revision_; }
        /** \brief A counter that changes whenever what robot r sweeps may change: its own
            trajectory (appends, rollback) or a phase of a part it carries (attach, place,
            handover, rollback). Per-robot caches (Scene's swept bounds) compare it. */
        std::uint64_t robotRevision(std::size_t robot) const { return this->robot(robot).revision; }

        // ---- undo -------------------------------------------------------------------------------

        TimelineCheckpoint checkpoint() const;
        /** \brief Remove everything appended after the checkpoint. Rolling back to the same
            checkpoint twice is allowed.
            \throws std::logic_error if the checkpoint is not on the current history (taken after
            a rollback past it, or from another timeline). */
        void rollback(const TimelineCheckpoint &checkpoint);

        // ---- copies -----------------------------------------------------------------------------

        /** \brief Takes over \a other's robot trajectories, part phases, undo log and counters,
            keeping this timeline's end-effector function: the timeline of a copy of a scene
            for another thread (Scene::syncFrom). The robots and parts must be the same, by
            name, in the same order (std::invalid_argument otherwise). A robot whose revision
            equals \a other's is taken to hold the same trajectory already (revisions count up
            on one timeline and are copied with it), so repeated copies from one timeline
            only copy what changed. */
        void assignMotion(const Timeline &other);

    private:
        struct RobotTrack
        {
            std::string name;
            std::size_t dof{0};
            // Points, positions packed point after point (dof values each): appending is a
            // push_back and undo a resize, with no per-point allocation. The first point is the
            // initial configuration at t = 0 (held for earlier times too).
            std::vector<double> times;
            std::vector<double> positions;
            std::uint64_t revision{0};  // robotRevision()
        };
        struct PartTrack
        {
            std::string name;
            std::vector<PartPhase> phases;  // phases[0] rests at the start pose from -inf
        };
        struct LogEntry
        {
            enum class Kind
            {
                Robot,
                Part
            };
            Kind kind{Kind::Robot};
            std::size_t index{0};
            std::size_t previousSize{0};
            std::uint64_t serial{0};
        };

        const RobotTrack &robot(std::size_t r) const;
        const PartTrack &part(std::size_t p) const;
        void log(LogEntry::Kind kind, std::size_t index, std::size_t previousSize);
        void interpolate(const RobotTrack &track, double t, Eigen::VectorXd &q) const;
        Eigen::Isometry3d carriedPose(const PartPhase &phase, const Eigen::VectorXd &q) const;
        void appendPhase(std::size_t part, const PartPhase &phase);
        /** Marks the carriers of part p's phases from - 1 on as changed (robotRevision). */
        void touchCarriers(std::size_t part, std::size_t from);

        EndEffectorPoseFn X_world_ee_;
        double continuityTolerance_{1e-6};
        std::vector<RobotTrack> robots_;
        std::vector<PartTrack> parts_;
        std::vector<LogEntry> log_;
        std::uint64_t nextSerial_{1};
        std::uint64_t revision_{0};
    };
}  // namespace stamp::scene
