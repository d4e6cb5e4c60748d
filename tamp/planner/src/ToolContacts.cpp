// SPDX-License-Identifier: BSD-3-Clause
#include "ToolContacts.h"

#include <utility>

namespace stamp::tamp::detail
{
    ToolContacts::ToolContacts(scene::Scene &scene, std::size_t part, const TaskSequence &sequence, double tolerance)
      : scene_(scene), part_(scene.partBody(part)), partIndex_(part)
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

    void ToolContacts::allowOnlyOwn(std::size_t robot, const std::vector<TaskRecord> &tasks, double tolerance,
                                    double reach, double reachAngle)
    {
        for (std::size_t k = 0; k < tools_.size(); ++k)
        {
            if (robots_[k] == robot)
                scene_.world().setContactTolerance(tools_[k], part_, tolerance);
            else
                allowNearSwitches(k, tasks, tolerance, reach, reachAngle);
        }
    }

    void ToolContacts::keep(const std::vector<TaskRecord> &tasks, double tolerance, double reach, double reachAngle)
    {
        keep_ = true;
        for (std::size_t k = 0; k < tools_.size(); ++k)
            allowNearSwitches(k, tasks, tolerance, reach, reachAngle);
    }

    void ToolContacts::allowNearSwitches(std::size_t k, const std::vector<TaskRecord> &tasks, double tolerance,
                                         double reach, double reachAngle)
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
        const double value = where.empty() ? 0.0 : tolerance;
        scene_.world().setContactTolerance(tools_[k], part_, value, std::move(where), 0.5 * reach, 0.5 * reachAngle);
    }
}  // namespace stamp::tamp::detail
