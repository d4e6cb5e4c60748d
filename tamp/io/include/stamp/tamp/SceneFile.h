// SPDX-License-Identifier: BSD-3-Clause
// Scene files: a human-editable YAML description of an assembly problem (the building, the robots
// and their layout, the supply area, static bodies, options), loaded into a Problem. The format
// is documented in resources/scenes/README.md; the paper's scenarios are built-in scene files of
// resources/scenes/ (tower, wall, well, pavilion, handover_tower, two_arm_stack).
#pragma once

#include <stamp/tamp/Problem.h>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace stamp::tamp
{
    struct SceneLocations;
    struct SceneSourcePosition;

    /** \brief A scene file that cannot be loaded. what() is one line
        "file:line:column: field: reason", e.g.
        "wall.yaml:12:11: robots[1].type: unknown robot type 'ur5' (known: iiwa_mobile, ...)".
        The line and column are 1-based and 0 when unknown (then left out of the message). */
    class SceneError : public ProblemError
    {
    public:
        SceneError(std::string file, int line, int column, std::string field, std::string reason);
        /** At \a position of the file of \a where. */
        SceneError(const SceneLocations &where, const SceneSourcePosition &position, std::string reason);

        const std::string &file() const { return file_; }
        int line() const { return line_; }
        int column() const { return column_; }
        /** The field path, e.g. "robots[1].type"; empty for errors of the whole file. */
        const std::string &field() const { return field_; }
        const std::string &reason() const { return reason_; }

    private:
        std::string file_;
        int line_{0};
        int column_{0};
        std::string field_;
        std::string reason_;
    };

    /** \brief Changes applied to a scene while loading it (the CLI's --robots and --parts). */
    struct SceneOverrides
    {
        /** Number of robots of the scene's first robot group (which must be laid out by a rule,
            not by an explicit list of poses). >= 1. */
        std::optional<int> robots;
        /** Keep only the first n parts of the building (by part order; the assembly graph is
            recomputed from the remaining parts and the supply laid out again for them). >= 1. */
        std::optional<int> parts;
        /** Folders searched for robot types (`<dir>/<type>.urdf`) before resources/robots, in
            this order (the CLI's --robot-path). */
        std::vector<std::string> robotPath;
    };

    /** \brief A position in a scene file: 1-based line and column (0 when unknown) and the field
        path there, e.g. "robots[1]" or "building.parts[3].start". */
    struct SceneSourcePosition
    {
        int line{0};
        int column{0};
        std::string field;
    };

    /** \brief Where a loaded scene file said what it says, for checks made after reading it
        (SceneCheck.h: reach and start collisions) to name the file, line and field. */
    struct SceneLocations
    {
        std::string file;
        SceneSourcePosition supply;                     ///< the supply rule (or the building)
        std::vector<SceneSourcePosition> robotEntries;  ///< per robot of the problem
        std::vector<SceneSourcePosition> partStarts;    ///< per part: where its start pose comes from
    };

    /** \brief Reads a scene file (YAML) into a problem, applying \a overrides, and validates it.
        A robot type is a model name (overrides.robotPath, then resources/robots) or the path of
        a .urdf file relative to the scene file. NUL bytes are rejected, the building's geometry is
        checked (ProblemChecks.h: names, sizes, goals below the ground, overlapping, unsupported,
        unconnected or out of every robot's reach bound), then Problem::validate. Checks that need robot kinematics and collisions (every start within
        reach, robots starting free of collisions) are SceneCheck.h's loadSceneFile(), which the
        `stamp` command uses; \a locations (optional) receives what they need to name the file.
        \throws SceneError naming the file, line, column, field path and reason. */
    Problem readSceneFile(const std::string &path, const SceneOverrides &overrides = {},
                          SceneLocations *locations = nullptr);

    /** \brief The same from YAML text; \a sourceName stands for the file in messages.
        \throws SceneError naming \a sourceName, line, column, field path and reason. */
    Problem readSceneString(const std::string &yaml, const std::string &sourceName,
                            const SceneOverrides &overrides = {}, SceneLocations *locations = nullptr);

    /** \brief A scene shipped in resources/scenes/. */
    struct BuiltinScene
    {
        std::string name;         ///< e.g. "wall"
        std::string path;         ///< resources/scenes/<name>.yaml
        std::string description;  ///< its `description` key (one line)
    };

    /** \brief The built-in scenes, in the order of the paper's experiments. Reads the
        descriptions from the files (a file that cannot be read gets an empty description). */
    std::vector<BuiltinScene> builtinScenes();

    /** \brief The file of a built-in scene name, or \a nameOrPath itself when it is not one. */
    std::string resolveScenePath(const std::string &nameOrPath);
}  // namespace stamp::tamp
