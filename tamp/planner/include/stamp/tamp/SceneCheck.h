// SPDX-License-Identifier: BSD-3-Clause
// Scene files as the planner takes them: read (SceneFile.h), then checked for what needs robot
// kinematics and collisions before any planning: every part's start within reach of a robot that
// can pick it, and robots that start free of collisions. Planner-side, because the reach test is
// the keyframe optimizer's workspace bound and the collision test is the validator's world: the
// file reader itself depends on neither.
#pragma once

#include <stamp/tamp/Problem.h>
#include <stamp/tamp/SceneFile.h>

#include <string>

namespace stamp::tamp
{
    /** \brief Every part's start within the workspace bound of a robot that can pick it
        (KeyframeSolver::mayReach); the robots at their initial configurations, every part at its
        start and again at its goal: no robot collides with anything (a robot standing in the
        building's footprint would block it), and the supply does not overlap (the independent
        validator's collision world at t = 0).
        \throws SceneError naming the file position in \a where of the robot or part at fault. */
    void checkSceneStart(const Problem &problem, const SceneLocations &where);

    /** \brief readSceneFile() and then checkSceneStart(): a scene the planner can start on.
        \throws SceneError naming the file, line, column, field path and reason. */
    Problem loadSceneFile(const std::string &path, const SceneOverrides &overrides = {});

    /** \brief The same from YAML text; \a sourceName stands for the file in messages.
        \throws SceneError naming \a sourceName, line, column, field path and reason. */
    Problem loadSceneString(const std::string &yaml, const std::string &sourceName,
                            const SceneOverrides &overrides = {});
}  // namespace stamp::tamp
