// SPDX-License-Identifier: BSD-3-Clause
// A construction-assembly problem (paper Sec. III): robots (a model, a base pose, an end effector,
// an initial configuration), the building (parts with start and goal poses, the assembly graph's
// edges if given), and static bodies. Built from C++ as easily as from a file.
#pragma once

#include <stamp/tamp/AssemblyGraph.h>
#include <stamp/tamp/Building.h>

#include <stamp/scene/Geometry.h>
#include <stamp/scene/RobotModel.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace stamp::tamp
{
    /** \brief A problem that cannot be planned as given (unknown robot, wrong sizes, a part
        without geometry, ...). The message names the offending field and the reason. */
    class ProblemError : public std::invalid_argument
    {
    public:
        using std::invalid_argument::invalid_argument;
    };

    /** \brief One robot of the team. What it can do comes from its model's capabilities
        ("pick", "place", "handover" in the robot sidecar). */
    struct RobotSetup
    {
        std::string name;  ///< unique, non-empty; joints are called "<name>/<joint>"
        std::shared_ptr<const scene::RobotModel> model;
        Eigen::Isometry3d X_world_base{Eigen::Isometry3d::Identity()};
        std::string endEffector;    ///< name in the sidecar; empty = the model's first
        Eigen::VectorXd q_initial;  ///< empty = the model's home configuration
        /** A standby robot waits out of the work zone and is offered a part only after every
            robot of the working team (PlannerOptions::standbyInReserve): a robot whose work
            would not shorten the schedule is given none, since each one more in a crowded work
            zone delays the others (tracker issue 25). */
        bool standby{false};

        bool can(const std::string &capability) const { return model && model->hasCapability(capability); }
        /** The initial configuration (q_initial or the model's home). */
        Eigen::VectorXd initialConfiguration() const;
        /** The end effector's name (endEffector or the model's first). */
        std::string endEffectorName() const;
    };

    /** \brief A static body (fence, scaffolding, a stand) made of primitive shapes. */
    struct StaticBody
    {
        std::string name;
        std::vector<scene::PlacedShape> shapes;
        Eigen::Isometry3d X_world_body{Eigen::Isometry3d::Identity()};
    };

    /** \brief Everything the planner and the plan validator need to know about a scene. */
    struct Problem
    {
        std::string name;
        std::vector<RobotSetup> robots;
        Building building;
        std::vector<StaticBody> statics;
        /** Adds a ground slab (top face at z = 0) named "ground". Robot links touching it in the
            initial configuration (wheels, a mast foot) may touch it. */
        bool ground{true};
        /** m, [0, 0.01]: slack of the validator's grasp check (the tool origin may be this far,
            plus ValidationOptions::graspTolerance, off the part's true surface). Collision
            checks no longer shrink parts by it: planner and validator check the true shapes
            (tracker issue 29); only designed contacts get contactTolerance. */
        double contactSkin{0.003};
        /** m, [0, 0.001]: how deep a designed contact (see designedContacts: a part on its
            supports, neighbours of one course at their goals, a part on the ground where it is
            laid out, a tool on the part it grasps) may overlap in the true shapes. Every other
            pair must not overlap at all (the planner keeps PlannerOptions::clearance from it).
            Not read from or written to files: the default holds everywhere. */
        double contactTolerance{0.001};
        /** m [0, 0.1] and rad [0, 0.5]: designed contacts have contactTolerance only while the
            part is this close to the pose of the contact (and, for two parts, the other one to
            its goal): a part touches its supports and neighbours in the last centimetres of its
            place, the ground in the first of its pick, nowhere else. Planner and validator use
            these (not in files either). */
        double designedContactReach{0.02};
        double designedContactAngle{0.1};

        /** \brief Checks the problem as a whole.
            \throws ProblemError naming the first bad field: no robots, empty or duplicate names,
            a robot without model, an unknown end effector, a wrong-sized or out-of-limits initial
            configuration, no parts, a part with non-positive size, an edge naming an unknown
            part, a skin outside its range. */
        void validate() const;

        /** \brief Index of the robot / part of that name, or -1. */
        int findRobot(const std::string &robotName) const;
        int findPart(const std::string &partName) const;
    };

    /** \brief A pair of bodies that touch by design: part `part` at its start or goal pose
        and another part at its goal, a static body or the ground. */
    struct DesignedContact
    {
        enum class Where
        {
            Start,  ///< the part in the supply, on the ground or a static body
            Goal    ///< the part at its goal, on / beside `otherPart` at its goal or a static body
        };
        std::size_t part{0};
        Where where{Where::Goal};
        int otherPart{-1};   ///< index of the other part (Goal only), or -1
        int staticBody{-1};  ///< index into Problem::statics when otherPart < 0; -1: the ground
    };

    /** \brief The contacts the problem designs (tracker issue 29): for every part, the ground
        (when the problem has one) and the static bodies its true shape comes within
        Problem::contactTolerance of at its start pose and at its goal pose, and every pair of
        parts whose goal shapes come that close (each pair once, part < otherPart). Distances
        are measured between oriented bounding boxes (exact for boxes; a cylinder's box may add
        a pair that never touches, which only allows more). Only these pairs may overlap, by at
        most contactTolerance, and only near those poses. */
    std::vector<DesignedContact> designedContacts(const Problem &problem);

    /** \brief The assembly graph of the problem's building, with its static bodies as supports
        (a part resting on a stand counts as resting on the ground). Planner and validator both
        use this one. */
    AssemblyGraph assemblyGraph(const Problem &problem, const AssemblyGraphOptions &options = {});

    /** \brief The directory holding the robot models (robots/) and built-in scenes (scenes/):
        the environment variable STAMP_RESOURCE_DIR if set, else the copy `cmake --install`
        put beside the running program (<prefix>/share/stamp/resources for <prefix>/bin/...),
        else the source tree's resources/, else the configured install location. */
    std::string resourceDirectory();

    /** \brief A robot of resources/robots/<model>.urdf (mobile_manipulator, iiwa_mobile,
        tower_crane, panda) named \a name at \a X_world_base. Models are loaded once and shared. */
    RobotSetup makeRobot(const std::string &name, const std::string &model,
                         const Eigen::Isometry3d &X_world_base = Eigen::Isometry3d::Identity());

    /** \brief A robot loaded from the URDF file \a urdfPath (a user's own robot), its sidecar
        `<stem>.robot.json` beside it (required: it declares the end effectors). Cached per
        absolute path like makeRobot(). \throws scene::ModelError naming file and line. */
    RobotSetup makeRobotFromFile(const std::string &name, const std::string &urdfPath,
                                 const Eigen::Isometry3d &X_world_base = Eigen::Isometry3d::Identity());

    /** \brief The URDF of robot type \a type: `<dir>/<type>.urdf` of the first folder of
        \a searchPath that has it (the CLI's --robot-path, in the order given), else
        resources/robots/<type>.urdf; empty when none has it. */
    std::string findRobotType(const std::string &type, const std::vector<std::string> &searchPath = {});

    /** \brief The robot types (URDF file stems) of \a searchPath and resources/robots, sorted. */
    std::vector<std::string> knownRobotTypes(const std::vector<std::string> &searchPath = {});

    /** \brief The part's collision shape: its true shape shrunk by \a skin on every side. */
    scene::Shape shrunkShape(const scene::Shape &shape, double skin);
}  // namespace stamp::tamp
