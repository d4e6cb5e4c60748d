// SPDX-License-Identifier: BSD-3-Clause
// What the keyframe optimizer solves: one limited-horizon subproblem of the paper (Sec. IV-A,
// Eq. 3) reduced to its mode switches (Sec. IV-B, Eq. 4). One part o_l, one or two robots R_l, per
// robot its task sequence s_{r, K^{l-1}+1 .. K^l}, the switch times t_{r,j}, and the keyframes
// already fixed earlier in the sequence (Sec. IV-C: the path planner asks for the *remaining*
// switches given the ones it has already reached).
#pragma once

#include <stamp/scene/CollisionWorld.h>
#include <stamp/scene/RobotCollisionGroup.h>
#include <stamp/scene/RobotInstance.h>
#include <stamp/scene/TaskKind.h>

#include <Eigen/Geometry>

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace stamp::keyframes
{
    /** \brief The mode switches (scene::TaskKind, shared with the plan's schedule and the
        validator); named here too because every keyframe interface speaks of them. */
    using TaskKind = scene::TaskKind;
    using scene::toString;

    /** \brief The part of the subproblem: a box (full edge lengths, m) with start and goal poses. */
    struct PartSpec
    {
        std::string name;
        Eigen::Vector3d size{0.5, 0.25, 0.15};
        Eigen::Isometry3d X_world_part_start{Eigen::Isometry3d::Identity()};
        Eigen::Isometry3d X_world_part_goal{Eigen::Isometry3d::Identity()};
    };

    /** \brief One robot of R_l. */
    struct RobotSpec
    {
        const scene::RobotInstance *robot{nullptr};  // not owned; must outlive the solve
        std::string endEffector;                     // name in the robot's sidecar
        std::vector<TaskKind> tasks;                 // its full sequence in this subproblem
        /** Configuration at T_r^{l-1} (where the robot is when the subproblem begins): the cost
            c_d measures the first keyframe's distance from it. Empty = the model's home. */
        Eigen::VectorXd q_start;
    };

    /** \brief The collision world the caller keeps in the scene's state, and how to move it in time.

        The world must contain: the subproblem robots as RobotCollisionGroups (robotGroups[r] for
        subproblem robot r, bound to the same RobotInstance), the part as one body in a Part group
        (partBody), and everything else (static bodies, placed parts, robots outside R_l).
        prepareAt(t) sets everything *except* the subproblem robots and the part to its state at
        time t (the scene timeline, Eq. 2); the solver calls it before evaluating a keyframe at
        switch time t and then poses its own robots and the part itself (subproblem robots that have
        no keyframe at exactly t are disabled: their motion is the path planner's business). Empty
        prepareAt = a world that does not change with time. tamp plugs in its Timeline here. */
    struct WorldView
    {
        scene::CollisionWorld *world{nullptr};
        std::vector<scene::RobotCollisionGroup *> robotGroups;
        scene::BodyId partBody;
        std::function<void(double t)> prepareAt;
    };

    /** \brief Copies of the world in which the solver may evaluate the collision constraints
        of several keyframes at once (optional; without it every keyframe is evaluated in `world`).

        views[w - 1] is worker w's view of its copy: the same bodies and groups, by id, as
        `world` (copies built alike), its own robot groups, and a prepareAt that puts the copy
        into the state that `world.prepareAt` puts the world into. A solve that uses the copies
        calls sync() once, before its first evaluation; sync() must bring each copy to the
        world's state (committed motion, settings). run(job) calls job(0) on the calling thread and job(w) for some of the workers
        w = 1 .. views.size() at the same time, and returns when all these calls have returned; a
        worker that does not come leaves its share to the others (the job takes its keyframes from
        a shared counter). Every copy answers as the world does, so a solve gives the same
        keyframes with or without copies, on any number of them. */
    struct ParallelWorlds
    {
        std::vector<WorldView> views;
        std::function<void()> sync;
        std::function<void(const std::function<void(std::size_t worker)> &job)> run;
    };

    /** \brief One subproblem (o_l, R_l, seq) at the level of its mode switches. */
    struct Subproblem
    {
        PartSpec part;
        std::vector<RobotSpec> robots;
        WorldView world;
        ParallelWorlds parallel;
    };

    /** \brief How a tool holds the part: X_part_tool (tool frame in the part frame; its inverse is
        the X_ee_part of the timeline) and which face it touches (index into boxFaces()). */
    struct Grasp
    {
        int face{-1};
        Eigen::Isometry3d X_part_tool{Eigen::Isometry3d::Identity()};
    };

    /** \brief Switch times t_{r,j}: times[r][j] for task j of robot r (fixed tasks included). A
        handover's give and take must carry the same time. */
    using SwitchTimes = std::vector<std::vector<double>>;

    /** \brief Keyframes of a subproblem: configurations at every switch, the grasps, the part's
        handover pose. The solver's output, and (partly filled) the fixed input. */
    struct Keyframes
    {
        /** configurations[r][j]: robot r at the switch into task j. */
        std::vector<std::vector<Eigen::VectorXd>> configurations;
        /** grasps[r]: set for robots that pick or take the part. */
        std::vector<std::optional<Grasp>> grasps;
        std::optional<Eigen::Isometry3d> X_world_part_handover;
        SwitchTimes times;
        double cost{0.0};  // c_d of Eq. 4a at the solution
    };

    /** \brief Keyframes fixed earlier (the path planner reached them): per robot the first
        configurations[r].size() tasks are fixed; a fixed pick/take must come with its grasp, a fixed
        give/take with the handover pose. Empty = nothing fixed. */
    using FixedKeyframes = Keyframes;
}  // namespace stamp::keyframes
