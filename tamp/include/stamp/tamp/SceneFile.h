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
    /** \brief A scene file that cannot be loaded. what() is one line
        "file:line:column: field: reason", e.g.
        "wall.yaml:12:11: robots[1].type: unknown robot type 'ur5' (known: iiwa_mobile, ...)".
        The line and column are 1-based and 0 when unknown (then left out of the message). */
    class SceneError : public ProblemError
    {
    public:
        SceneError(std::string file, int line, int column, std::string field, std::string reason);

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
    };

    /** \brief Loads a scene file (YAML) into a problem, applying \a overrides. The problem is
        validated (Problem::validate); in addition every part's start must be within reach of some
        robot that can pick (KeyframeSolver::mayReach, a workspace bound), and the robots must start
        free of collisions with each other, the parts and the static bodies.
        \throws SceneError naming the file, line, column, field path and reason. */
    Problem loadSceneFile(const std::string &path, const SceneOverrides &overrides = {});

    /** \brief The same from YAML text; \a sourceName stands for the file in messages. */
    Problem loadSceneString(const std::string &yaml, const std::string &sourceName,
                            const SceneOverrides &overrides = {});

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
