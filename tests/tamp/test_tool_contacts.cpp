// SPDX-License-Identifier: BSD-3-Clause
// Unit tests of tamp::detail::ToolContacts: which tools of a subproblem may touch its part by the
// contact tolerance, and where, while the subproblem is planned and after it is committed.
#include "ToolContacts.h"

#include <stamp/scene/RobotModel.h>

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

using namespace stamp;

namespace
{
    constexpr double kTolerance = 0.001, kReach = 0.02, kReachAngle = 0.1;

    Eigen::Isometry3d at(double x, double y)
    {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = Eigen::Vector3d(x, y, 0.0);
        return X;
    }

    /** Two mobile manipulators 3 m apart and a box at the giver's tool: the giver picks it at
        t = 1 and holds it still until its give at t = 2 (the taker's take is not planned yet). */
    struct Handover
    {
        std::shared_ptr<const scene::RobotModel> model =
            scene::RobotModel::loadFile(std::string(STAMP_RESOURCE_DIR) + "/robots/mobile_manipulator.urdf");
        scene::Scene scene;
        std::size_t giver{0}, taker{0}, part{0};
        tamp::TaskSequence sequence;
        std::vector<tamp::TaskRecord> tasks;

        Handover()
        {
            giver = scene.addRobot(scene::RobotInstance("giver", model, at(0.0, 0.0)), model->home());
            taker = scene.addRobot(scene::RobotInstance("taker", model, at(3.0, 0.0)), model->home());
            Eigen::Isometry3d X_tool_part = Eigen::Isometry3d::Identity();
            X_tool_part.translation() = Eigen::Vector3d(0.0, 0.0, 0.05);  // the tool's z points into the box
            part = scene.addPart(
                "box", {scene::PlacedShape{scene::Shape::box({0.1, 0.1, 0.1}), Eigen::Isometry3d::Identity()}},
                scene.toolPose(giver, model->home()) * X_tool_part);
            scene.timeline().attachPart(part, 1.0, giver, X_tool_part);
            scene.timeline().appendWait(giver, 2.0);
            sequence.robots = {
                {giver, {scene::TaskKind::Pick, scene::TaskKind::HandoverGive, scene::TaskKind::Retract}},
                {taker, {scene::TaskKind::HandoverTake, scene::TaskKind::Place, scene::TaskKind::Retract}}};
            tasks = {{part, giver, scene::TaskKind::Pick, 0.0, 1.0},
                     {part, giver, scene::TaskKind::HandoverGive, 1.0, 2.0}};
        }

        scene::BodyId tool(std::size_t r) const { return scene.robotGroup(r).linkBody(scene.endEffector(r).link); }
        double tolerance(std::size_t r) const { return scene.world().contactTolerance(tool(r), scene.partBody(part)); }

        /** Everything as planned at the give, then the part moved by \a dx along x (a carrier
            taking it away while the giver's tool has not moved yet). */
        void poseAtGiveWithPartMovedBy(double dx)
        {
            scene.setTime(2.0);
            Eigen::Isometry3d X = scene.timeline().partPoseAt(part, 2.0);
            X.translation().x() += dx;
            scene.world().setBodyPose(scene.partBody(part), X);  // the scene's pose cache left behind
        }
    };
}  // namespace

TEST(ToolContacts, AToolThatLetGoTouchesThePartOnlyWhereItHeldIt)
{
    Handover h;
    tamp::detail::ToolContacts contacts(h.scene, h.part, h.sequence, kTolerance, kReach, kReachAngle);
    // The taker's segment: its own tool anywhere (its dense re-check narrows that itself) ...
    contacts.allowOnlyOwn(h.taker, h.tasks);
    h.poseAtGiveWithPartMovedBy(0.0);
    EXPECT_EQ(h.tolerance(h.taker), kTolerance);
    // ... the giver's only with the part where it gave it, within half the reach.
    EXPECT_EQ(h.tolerance(h.giver), kTolerance);
    h.poseAtGiveWithPartMovedBy(0.4 * kReach);
    EXPECT_EQ(h.tolerance(h.giver), kTolerance);
    // The part carried off beyond that: the giver's tool may no longer touch it.
    h.poseAtGiveWithPartMovedBy(0.6 * kReach);
    EXPECT_EQ(h.tolerance(h.giver), 0.0);
    EXPECT_EQ(h.tolerance(h.taker), kTolerance);
    // A tool with no grasp or release of the part yet may not touch it anywhere.
    contacts.allowOnlyOwn(h.giver, h.tasks);
    h.poseAtGiveWithPartMovedBy(0.0);
    EXPECT_EQ(h.tolerance(h.taker), 0.0);
    // The giver's own segment (its retract): its tool anywhere again.
    h.poseAtGiveWithPartMovedBy(0.6 * kReach);
    EXPECT_EQ(h.tolerance(h.giver), kTolerance);
}

TEST(ToolContacts, TakenBackUnlessKeptAndKeptOnlyNearTheSwitches)
{
    Handover h;
    {
        tamp::detail::ToolContacts contacts(h.scene, h.part, h.sequence, kTolerance, kReach, kReachAngle);
        h.poseAtGiveWithPartMovedBy(0.6 * kReach);
        EXPECT_EQ(h.tolerance(h.giver), kTolerance);  // while planned, before any segment: anywhere
        EXPECT_EQ(h.tolerance(h.taker), kTolerance);
    }
    EXPECT_EQ(h.tolerance(h.giver), 0.0);  // a subproblem given up
    EXPECT_EQ(h.tolerance(h.taker), 0.0);
    {
        tamp::detail::ToolContacts contacts(h.scene, h.part, h.sequence, kTolerance, kReach, kReachAngle);
        contacts.keep(h.tasks);
    }
    h.poseAtGiveWithPartMovedBy(0.0);
    EXPECT_EQ(h.tolerance(h.giver), kTolerance);  // committed: near where it grasped and gave
    EXPECT_EQ(h.tolerance(h.taker), 0.0);         // no switch of its own in the tasks
    h.poseAtGiveWithPartMovedBy(0.6 * kReach);
    EXPECT_EQ(h.tolerance(h.giver), 0.0);
}
