// SPDX-License-Identifier: BSD-3-Clause
#include "ToolContacts.h"

#include <utility>

namespace stamp::tamp::detail
{
    ToolContacts::ToolContacts(scene::Scene &scene, std::size_t part, const TaskSequence &sequence, double tolerance,
                               double reach, double reachAngle)
      : scene_(scene)
      , tolerance_(tolerance)
      , reach_(reach)
      , reachAngle_(reachAngle)
      , part_(scene.partBody(part))
      , partIndex_(part)
    {
        for (const RobotTasks &rt : sequence.robots)
        {
            const scene::BodyId tool = scene.robotGroup(rt.robot).linkBody(scene.endEffector(rt.robot).link);
            if (tool.valid())
            {
                scene.world().setContactTolerance(tool, part_, tolerance);
                tools_.push_back(tool);
                robots_.push_back(rt.robot);
            }
        }
    }

    ToolContacts::~ToolContacts()
    {
        if (!keep_)
            for (scene::BodyId tool : tools_)
                scene_.world().setContactTolerance(tool, part_, 0.0);
    }

    void ToolContacts::allowOnlyOwn(std::size_t robot, const std::vector<TaskRecord> &tasks)
    {
        // One tool: it is the searching robot's, which has kept its tolerance anywhere since the
        // constructor (setting it again would only make the scene copies sync for nothing).
        if (tools_.size() <= 1)
            return;
        for (std::size_t k = 0; k < tools_.size(); ++k)
        {
            if (robots_[k] == robot)
                scene_.world().setContactTolerance(tools_[k], part_, tolerance_);
            else
                allowNearSwitches(k, tasks);
        }
    }

    void ToolContacts::keep(const std::vector<TaskRecord> &tasks)
    {
        keep_ = true;
        for (std::size_t k = 0; k < tools_.size(); ++k)
            allowNearSwitches(k, tasks);
    }

    void ToolContacts::allowNearSwitches(std::size_t k, const std::vector<TaskRecord> &tasks)
    {
        std::vector<scene::ContactPose> where;
        for (const TaskRecord &task : tasks)
        {
            if (task.robot != robots_[k] || task.kind == scene::TaskKind::Retract)
                continue;
            scene::ContactPose at;
            const Eigen::VectorXd q = scene_.timeline().robotConfigurationAt(task.robot, task.end);
            at.X_world_a = scene_.toolPose(task.robot, q) * scene_.endEffector(task.robot).X_link_tool.inverse();
            at.withB = true;
            at.X_world_b = scene_.timeline().partPoseAt(partIndex_, task.end);
            where.push_back(at);
        }
        // No poses at all would be a tolerance anywhere (CollisionWorld::setContactTolerance).
        const double value = where.empty() ? 0.0 : tolerance_;
        scene_.world().setContactTolerance(tools_[k], part_, value, std::move(where), 0.5 * reach_, 0.5 * reachAngle_);
    }
}  // namespace stamp::tamp::detail
