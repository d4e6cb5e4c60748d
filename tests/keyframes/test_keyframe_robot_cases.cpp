// SPDX-License-Identifier: BSD-3-Clause
// Issue 4's cases per robot type where test_keyframe_solver.cpp / test_keyframe_robots.cpp do not
// cover them yet: a part on top of already placed parts, an out-of-reach part rejected before any
// evaluation of Eq. 4 (workspace pre-check), a goal occupied by a static body, a moving robot in the
// way at the switch time -- for the iiwa on its mobile base, the tower crane and the Panda.
#include "kf_test_util.h"

#include <gtest/gtest.h>

using namespace kftest;
using keyframes::KeyframeSolver;
using keyframes::SwitchTimes;
using keyframes::TaskKind;

namespace
{
    const Eigen::Vector3d kBrick(0.5, 0.25, 0.15);
    const SwitchTimes kTimes{{1.0, 2.0, 2.5}};

    void expectVerified(const KeyframeSolver &solver, const keyframes::Subproblem &p,
                        const std::optional<keyframes::Keyframes> &kf)
    {
        ASSERT_TRUE(kf.has_value()) << solver.lastStats().failure;
        const auto v = solver.verify(p, *kf);
        EXPECT_TRUE(v.ok) << v.message;
        EXPECT_LE(v.maxPositionError, 1e-3);
        EXPECT_LE(v.maxAngleError, 0.5 * M_PI / 180);
    }

    /** Rejected without a single restart or evaluation (the pre-checks run before any restart). */
    void expectRejectedUpFront(KeyframeSolver &solver, const keyframes::Subproblem &p, const std::string &why)
    {
        std::mt19937_64 rng(1);
        EXPECT_FALSE(solver.solve(p, kTimes, rng).has_value());
        EXPECT_EQ(solver.lastStats().restarts, 0) << solver.lastStats().failure;
        EXPECT_EQ(solver.lastStats().evaluations, 0);
        EXPECT_NE(solver.lastStats().failure.find(why), std::string::npos) << solver.lastStats().failure;
    }

    /** A mobile manipulator outside the subproblem that the timeline (prepareAt) moves: at
        configuration qBefore before t = tSwitch, at qAfter from then on. */
    struct MovingRobot
    {
        scene::RobotInstance robot{"mover", robotModel("mobile_manipulator")};
        std::unique_ptr<scene::RobotCollisionGroup> group;
        scene::Kinematics kin{robot.makeKinematics()};
        MovingRobot(Scene &s, const Eigen::VectorXd &qBefore, const Eigen::VectorXd &qAfter, double tSwitch)
        {
            group = std::make_unique<scene::RobotCollisionGroup>(s.world, robot);
            for (scene::BodyId b : s.world.groupBodies(group->group()))
                if (s.world.distance(b, s.ground).distance < 5e-3)
                    s.world.setAllowedContact(b, s.ground);
            s.problem.world.prepareAt = [this, &s, qBefore, qAfter, tSwitch](double t) {
                group->update(s.world, kin, t < tSwitch ? qBefore : qAfter);
            };
        }
    };

    keyframes::Options iiwaOptions()
    {
        return keyframes::Options{};  // the defaults suffice for the 10 DoF (polish phase)
    }
}  // namespace

// ---------------------------------------------------------------- iiwa on its mobile base ----

TEST(KeyframeIiwa, BrickOnTopOfPlacedBricks)
{
    Scene s;
    s.addRobot("iiwa1", robotModel("iiwa_mobile"), "vacuum", pickPlaceRetract());
    s.addPlaced("b0", kBrick, at(-1.25, 1.5, 0.075));
    s.addPlaced("b1", kBrick, at(-0.75, 1.5, 0.075));
    s.world.setAllowedContact(s.partGroup, s.placedGroup);
    s.problem.part.X_world_part_start = at(1.0, -1.0, 0.075);
    s.problem.part.X_world_part_goal = at(-1.0, 1.5, 0.225);
    KeyframeSolver solver(iiwaOptions());
    std::mt19937_64 rng(3);
    expectVerified(solver, s.problem, solver.solve(s.problem, kTimes, rng));
}

TEST(KeyframeIiwa, OutOfReachAndBlockedGoalRejectedUpFront)
{
    Scene s;
    auto model = std::make_shared<scene::RobotModel>(*robotModel("iiwa_mobile"));
    model->setPositionLimits("base_x", -2, 2);
    model->setPositionLimits("base_y", -2, 2);
    s.addRobot("iiwa1", model, "vacuum", pickPlaceRetract());
    s.problem.part.X_world_part_start = at(0.5, 0.0, 0.075);
    s.problem.part.X_world_part_goal = at(6.0, 0.0, 0.075);  // the base cannot get there
    KeyframeSolver solver(iiwaOptions());
    expectRejectedUpFront(solver, s.problem, "cannot reach");
    // Within reach, but a crate stands on the goal.
    s.problem.part.X_world_part_goal = at(1.5, 0.5, 0.075);
    s.addStatic("crate", Eigen::Vector3d(0.4, 0.4, 0.4), at(1.6, 0.5, 0.2));
    expectRejectedUpFront(solver, s.problem, "blocked");
}

TEST(KeyframeIiwa, MovingRobotInTheWayAtPlaceTimeIsAvoided)
{
    Scene s;
    s.addRobot("iiwa1", robotModel("iiwa_mobile"), "vacuum", pickPlaceRetract());
    s.problem.part.X_world_part_start = at(0.0, -1.2, 0.075);
    s.problem.part.X_world_part_goal = at(1.5, 0.0, 0.075);
    // From t = 1.5 the other robot stands 0.75 m beside the goal (Eq. 2: its fixed past).
    const Eigen::VectorXd away = (Eigen::VectorXd(6) << -5, 5, 0, 0.3, 1.2, 0).finished();
    const Eigen::VectorXd there = (Eigen::VectorXd(6) << 1.5, 0.75, 0, 0.3, 1.2, 0).finished();
    MovingRobot mover(s, away, there, 1.5);
    KeyframeSolver solver(iiwaOptions());
    std::mt19937_64 rng(4);
    const auto kf = solver.solve(s.problem, kTimes, rng);
    expectVerified(solver, s.problem, kf);
    // At the place time our robot (and the part it holds) clear the other robot where it is then.
    s.problem.world.prepareAt(2.0);
    scene::Kinematics kin = s.robots[0]->makeKinematics();
    s.groups[0]->update(s.world, kin, kf->configurations[0][1]);
    EXPECT_FALSE(s.world.inCollision(s.groups[0]->group()));
}

// ------------------------------------------------------------------------------ tower crane ----

namespace
{
    /** The crane at the origin; parts on stands 1.3 m high (its tool never gets below 1.2 m). */
    struct CraneScene : Scene
    {
        scene::BodyId stand, stand2;
        CraneScene()
        {
            addRobot("crane", robotModel("tower_crane"), "vacuum", pickPlaceRetract());
            stand = addStatic("stand", Eigen::Vector3d(0.6, 0.6, 1.3), at(2.5, 0.0, 0.65));
            stand2 = addStatic("stand2", Eigen::Vector3d(0.6, 0.6, 1.3), at(0.0, 3.0, 0.65));
            world.setAllowedContact(part, stand);
            world.setAllowedContact(part, stand2);
            problem.part.X_world_part_start = at(2.5, 0.0, 1.375);
        }
    };
}  // namespace

TEST(KeyframeCrane, BrickOnTopOfPlacedBricks)
{
    CraneScene s;
    s.addPlaced("b0", kBrick, at(-0.25, 3.0, 1.375));
    s.addPlaced("b1", kBrick, at(0.25, 3.0, 1.375));  // the running bond's two supports
    s.world.setAllowedContact(s.partGroup, s.placedGroup);
    s.problem.part.X_world_part_goal = at(0.0, 3.0, 1.525);
    KeyframeSolver solver;
    std::mt19937_64 rng(5);
    const auto kf = solver.solve(s.problem, kTimes, rng);
    expectVerified(solver, s.problem, kf);
    EXPECT_EQ(kf->grasps[0]->face, 4);  // the hook points down: top face
}

TEST(KeyframeCrane, BlockedGoalRejectedUpFront)
{
    CraneScene s;
    s.problem.part.X_world_part_goal = at(0.0, 3.0, 1.375);
    s.addStatic("crate", Eigen::Vector3d(0.4, 0.4, 0.4), at(0.1, 3.0, 1.5));
    KeyframeSolver solver;
    expectRejectedUpFront(solver, s.problem, "blocked");
}

TEST(KeyframeCrane, MovingRobotInTheWayOnlyAtSomeTimes)
{
    // The crane's place configuration is all but unique (slew, trolley, hoist follow from the
    // goal), so it cannot dodge: the other robot's raised arm under the hook makes the place
    // infeasible while it stands there, and feasible once it has left (Eq. 2: the world at t).
    CraneScene s;
    s.problem.part.X_world_part_goal = at(0.0, 3.0, 1.375, 0.3);
    // Before t = 1.5 it stands beside the stand, forearm horizontal through the goal's top at
    // 1.44 m (shoulder 0.6 rad from vertical, elbow 0.97: 0.7 + 0.9 cos 0.6 = 1.44 m).
    const Eigen::VectorXd inTheWay = (Eigen::VectorXd(6) << -0.75, 3.0, 0, 0.6, 0.97, 0).finished();
    const Eigen::VectorXd away = (Eigen::VectorXd(6) << -5, 5, 0, 0.3, 1.2, 0).finished();
    MovingRobot mover(s, inTheWay, away, 1.5);
    KeyframeSolver solver;
    std::mt19937_64 rng(6);
    // Place at t = 2: the other robot left at 1.5.
    expectVerified(solver, s.problem, solver.solve(s.problem, kTimes, rng));
    // Place at t = 1.2: its forearm is where the part would go (the blocked-goal pre-check at the
    // place time, before any restart).
    const SwitchTimes early{{1.0, 1.2, 1.4}};
    EXPECT_FALSE(solver.solve(s.problem, early, rng).has_value());
    EXPECT_EQ(solver.lastStats().restarts, 0) << solver.lastStats().failure;
    EXPECT_NE(solver.lastStats().failure.find("blocked"), std::string::npos) << solver.lastStats().failure;
}

// ---------------------------------------------------------------------- Panda, two fingers ----

namespace
{
    /** A Panda at the origin of a table (the ground slab), 5 cm boxes as in the two-arm stack. */
    struct PandaScene : Scene
    {
        PandaScene() : Scene(Eigen::Vector3d::Constant(0.05))
        {
            addRobot("panda", robotModel("panda"), "gripper", pickPlaceRetract());
            problem.part.X_world_part_start = at(0.45, -0.15, 0.025);
        }
    };
}  // namespace

TEST(KeyframePanda, BoxOnTopOfStack)
{
    PandaScene s;
    s.addPlaced("box0", Eigen::Vector3d::Constant(0.05), at(0.5, 0.2, 0.025));
    s.addPlaced("box1", Eigen::Vector3d::Constant(0.05), at(0.5, 0.2, 0.075));
    s.world.setAllowedContact(s.partGroup, s.placedGroup);
    s.problem.part.X_world_part_goal = at(0.5, 0.2, 0.125);
    KeyframeSolver solver;
    std::mt19937_64 rng(7);
    const auto kf = solver.solve(s.problem, kTimes, rng);
    expectVerified(solver, s.problem, kf);
    // The fingers close across the box: the approach from above or from a side, never from below.
    EXPECT_NE(kf->grasps[0]->face, 5);
}

TEST(KeyframePanda, OutOfReachAndBlockedGoalRejectedUpFront)
{
    PandaScene s;
    s.problem.part.X_world_part_goal = at(1.5, 0.0, 0.025);  // ~0.85 m reach
    KeyframeSolver solver;
    // (The per-face approach check, the first pre-check, already finds no face it could touch.)
    expectRejectedUpFront(solver, s.problem, "cannot");
    s.problem.part.X_world_part_goal = at(0.5, 0.2, 0.025);
    s.addStatic("block", Eigen::Vector3d(0.1, 0.1, 0.1), at(0.52, 0.2, 0.05));
    expectRejectedUpFront(solver, s.problem, "blocked");
}

TEST(KeyframePanda, OtherArmInTheWayAtPlaceTimeIsAvoided)
{
    // The two-arm stack's neighbour: a second Panda 0.8 m away whose arm, from t = 1.5, reaches
    // over towards the goal (its timeline configuration); the keyframes must clear it then.
    PandaScene s;
    s.problem.part.X_world_part_goal = at(0.5, 0.25, 0.025);
    scene::RobotInstance other("panda2", robotModel("panda"), at(0.0, 0.8, 0.0));
    scene::RobotCollisionGroup otherGroup(s.world, other);
    // Its base stands on the table. (Not decided per link by a distance query as in Scene::addRobot:
    // FCL's EPA aborts on one of this arm's penetrating link-table pairs -- the known scene issue.)
    s.world.setAllowedContact(s.ground, otherGroup.group());
    scene::Kinematics otherKin = other.makeKinematics();
    Eigen::VectorXd reaching = other.model().home();
    reaching[0] = -1.2;  // joint 1: turned towards the goal side
    s.problem.world.prepareAt = [&](double t) {
        otherGroup.update(s.world, otherKin, t < 1.5 ? other.model().home() : reaching);
    };
    s.problem.world.prepareAt(2.0);
    ASSERT_FALSE(s.world.inCollision(otherGroup.group()));
    KeyframeSolver solver;
    std::mt19937_64 rng(8);
    const auto kf = solver.solve(s.problem, kTimes, rng);
    expectVerified(solver, s.problem, kf);
    s.problem.world.prepareAt(2.0);
    scene::Kinematics kin = s.robots[0]->makeKinematics();
    s.groups[0]->update(s.world, kin, kf->configurations[0][1]);
    EXPECT_FALSE(s.world.inCollision(s.groups[0]->group()));
}
