// SPDX-License-Identifier: BSD-3-Clause
// Which robot tools may touch a subproblem's part, and where, while the subproblem is planned
// and after it is committed (private to tamp; tamp/planner/src/Planner.cpp uses it).
#pragma once

#include <stamp/scene/Scene.h>
#include <stamp/tamp/Plan.h>
#include <stamp/tamp/TaskSequences.h>

#include <cstddef>
#include <vector>

namespace stamp::tamp::detail
{
    /** \brief While a subproblem is planned, the tools of its robots may touch its part by the
        contact tolerance (a tool at the face it grasps: the approach to a pick or a take, the
        way back from a place or a give); no other robot part pair may. Unless kept, the
        tolerances are taken back when the object goes. */
    class ToolContacts
    {
    public:
        /** \a tolerance: the contact tolerance (m); \a reach and \a reachAngle: the designed
            contacts' reach (m, rad), of which half bounds a tool's pose near a switch. */
        ToolContacts(scene::Scene &scene, std::size_t part, const TaskSequence &sequence, double tolerance,
                     double reach, double reachAngle);
        ~ToolContacts();
        ToolContacts(const ToolContacts &) = delete;
        ToolContacts &operator=(const ToolContacts &) = delete;

        /** Before a segment of \a robot: its own tool may touch the part anywhere (its search;
            the segment's dense re-check narrows that to the grasp, SegmentPlanner's
            GraspWindow), each other tool only near where it grasped or released the part in
            \a tasks (this subproblem's switches so far), as after the commit (keep), and a tool
            that has not reached the part yet not at all. With anywhere for all of them a carrier
            could move the part into a tool that had let go of it: on handover_tower seed 2 with
            early goal times (2026-12-25) the crane's place ran the part within 0.1 mm of the
            giver's retracting tool, off the face it had held, and the validator refused the
            plan. A subproblem of one robot is unchanged by this; handover_tower's plans are
            longer by 7 % in the median of seeds 1-10 (HISTORY.md, "A released tool"). */
        void allowOnlyOwn(std::size_t robot, const std::vector<TaskRecord> &tasks);
        /** The subproblem is committed: from now on each tool may touch the part only near
            where the two were at its grasps and releases (\a tasks: this subproblem's switches;
            within half the designed-contact reach and angle, so that their relative pose stays
            within the validator's "tool on the face it grasps"), not anywhere: later searches
            of the same robot pass the placed part in its true shape. Contact stays allowed at
            the switch times themselves, which later checks sample. */
        void keep(const std::vector<TaskRecord> &tasks);

    private:
        /** Tool k's tolerance with the part only near its poses at the ends of its grasps and
            releases in \a tasks (none there: no tolerance anywhere). */
        void allowNearSwitches(std::size_t k, const std::vector<TaskRecord> &tasks);

        scene::Scene &scene_;
        double tolerance_, reach_, reachAngle_;
        scene::BodyId part_;
        std::size_t partIndex_;
        std::vector<scene::BodyId> tools_;
        std::vector<std::size_t> robots_;  // per tool
        bool keep_{false};
    };
}  // namespace stamp::tamp::detail
