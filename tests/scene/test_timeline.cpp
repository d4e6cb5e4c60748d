// SPDX-License-Identifier: BSD-3-Clause
// Timeline (paper Eq. 2): robot configurations before / inside / after planned trajectories,
// carried parts following the end effector, handovers, and exact undo.
#include <stamp/scene/Timeline.h>

#include <gtest/gtest.h>

using namespace stamp::scene;

namespace
{
    Eigen::VectorXd vec(std::initializer_list<double> values)
    {
        Eigen::VectorXd v(static_cast<Eigen::Index>(values.size()));
        Eigen::Index i = 0;
        for (double x : values)
            v[i++] = x;
        return v;
    }

    Eigen::Isometry3d at(double x, double y, double z)
    {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = Eigen::Vector3d(x, y, z);
        return X;
    }

    /** A planar "robot": q = (x, y, yaw), end effector 1 m up, offset per robot in y. */
    Eigen::Isometry3d planarEe(std::size_t robot, const Eigen::VectorXd &q)
    {
        Eigen::Isometry3d X = at(q[0], q[1] + 10.0 * static_cast<double>(robot), 1.0);
        X.rotate(Eigen::AngleAxisd(q[2], Eigen::Vector3d::UnitZ()));
        return X;
    }

    void expectPoseNear(const Eigen::Isometry3d &a, const Eigen::Isometry3d &b, double tol = 1e-12)
    {
        EXPECT_TRUE(a.matrix().isApprox(b.matrix(), tol)) << "\n" << a.matrix() << "\nvs\n" << b.matrix();
    }
}  // namespace

TEST(Timeline, RobotBeforeInsideAfterTrajectory)
{
    Timeline timeline;
    const std::size_t r = timeline.addRobot("mm", vec({0, 0}));
    EXPECT_EQ(timeline.robotDof(r), 2u);
    EXPECT_EQ(timeline.plannedUntil(r), 0.0);  // nothing planned yet: T_r = 0 (paper)
    EXPECT_EQ(timeline.robotConfigurationAt(r, 5.0), vec({0, 0}));

    timeline.appendTrajectory(r, {1.0, 2.0, 3.0}, {vec({0, 0}), vec({1, 2}), vec({2, 2})});
    EXPECT_EQ(timeline.plannedUntil(r), 3.0);
    EXPECT_EQ(timeline.robotConfigurationAt(r, -1.0), vec({0, 0}));  // before: initial
    EXPECT_EQ(timeline.robotConfigurationAt(r, 0.5), vec({0, 0}));   // waits until 1 s
    EXPECT_TRUE(timeline.robotConfigurationAt(r, 1.5).isApprox(vec({0.5, 1.0})));
    EXPECT_TRUE(timeline.robotConfigurationAt(r, 2.5).isApprox(vec({1.5, 2.0})));
    EXPECT_EQ(timeline.robotConfigurationAt(r, 2.0), vec({1, 2}));  // exactly at a point
    EXPECT_EQ(timeline.robotConfigurationAt(r, 3.0), vec({2, 2}));
    EXPECT_EQ(timeline.robotConfigurationAt(r, 100.0), vec({2, 2}));  // after T_r: holds the last

    // No allocation when the output has the right size already: the data pointer is kept.
    Eigen::VectorXd q(2);
    const double *data = q.data();
    timeline.robotConfigurationAt(r, 1.25, q);
    EXPECT_EQ(q.data(), data);
    EXPECT_TRUE(q.isApprox(vec({0.25, 0.5})));

    // Continuing at exactly T_r merges the shared point.
    timeline.appendTrajectory(r, {3.0, 4.0}, {vec({2, 2}), vec({2, 3})});
    EXPECT_EQ(timeline.robotTrajectory(r).times, (std::vector<double>{0.0, 1.0, 2.0, 3.0, 4.0}));
    timeline.appendWait(r, 6.0);
    EXPECT_EQ(timeline.plannedUntil(r), 6.0);
    EXPECT_EQ(timeline.robotConfigurationAt(r, 5.0), vec({2, 3}));
}

TEST(Timeline, RejectsInvalidTrajectories)
{
    Timeline timeline;
    const std::size_t r = timeline.addRobot("mm", vec({0, 0}));
    timeline.appendTrajectory(r, {0.0, 1.0}, {vec({0, 0}), vec({1, 0})});
    // Into the fixed past.
    EXPECT_THROW(timeline.appendTrajectory(r, {0.5, 2.0}, {vec({1, 0}), vec({2, 0})}), std::invalid_argument);
    // Does not start where the robot is.
    EXPECT_THROW(timeline.appendTrajectory(r, {1.0, 2.0}, {vec({1, 0.1}), vec({2, 0})}), std::invalid_argument);
    // Not strictly increasing, wrong dimension, mismatched sizes, empty, not finite.
    EXPECT_THROW(timeline.appendTrajectory(r, {1.0, 1.0}, {vec({1, 0}), vec({2, 0})}), std::invalid_argument);
    EXPECT_THROW(timeline.appendTrajectory(r, {1.0, 2.0}, {vec({1, 0}), vec({2, 0, 0})}), std::invalid_argument);
    EXPECT_THROW(timeline.appendTrajectory(r, {1.0, 2.0}, {vec({1, 0})}), std::invalid_argument);
    EXPECT_THROW(timeline.appendTrajectory(r, std::vector<double>{}, {}), std::invalid_argument);
    EXPECT_THROW(timeline.appendTrajectory(r, {1.0, 2.0}, {vec({1, 0}), vec({std::nan(""), 0})}),
                 std::invalid_argument);
    EXPECT_THROW(timeline.appendWait(r, 0.5), std::invalid_argument);
    EXPECT_THROW(timeline.robotConfigurationAt(7, 0.0), std::out_of_range);
    EXPECT_THROW(timeline.addRobot("mm", vec({0, 0})), std::invalid_argument);  // duplicate name
    EXPECT_THROW(timeline.addPart("", Eigen::Isometry3d::Identity()), std::invalid_argument);
    EXPECT_EQ(timeline.findRobot("mm"), 0);
    EXPECT_EQ(timeline.findRobot("crane"), -1);
    // Nothing of the failed appends is left behind.
    EXPECT_EQ(timeline.robotTrajectory(r).times.size(), 2u);
    EXPECT_EQ(timeline.plannedUntil(r), 1.0);
    // Within tolerance is accepted.
    timeline.appendTrajectory(r, {1.0, 2.0}, {vec({1, 1e-7}), vec({2, 0})});
    EXPECT_EQ(timeline.plannedUntil(r), 2.0);
}

TEST(Timeline, PartAttachedFollowsEndEffectorThenRests)
{
    Timeline timeline(planarEe);
    const std::size_t r = timeline.addRobot("mm", vec({0, 0, 0}));
    const Eigen::Isometry3d start = at(1, 0, 0.075);
    const Eigen::Isometry3d goal = at(3, 1, 0.5);
    const std::size_t p = timeline.addPart("beam", start);
    EXPECT_EQ(timeline.partPlannedUntil(p), 0.0);

    timeline.appendTrajectory(r, {0.0, 2.0, 4.0}, {vec({0, 0, 0}), vec({1, 0, 0}), vec({3, 1, M_PI / 2})});
    // Pick at t = 2: the tool is above the part; fixed offset from the tool to the part.
    const Eigen::Isometry3d X_ee_part = planarEe(r, vec({1, 0, 0})).inverse() * start;
    timeline.attachPart(p, 2.0, r, X_ee_part);
    timeline.placePart(p, 4.0, planarEe(r, vec({3, 1, M_PI / 2})) * X_ee_part);
    EXPECT_EQ(timeline.partPlannedUntil(p), 4.0);

    expectPoseNear(timeline.partPoseAt(p, 0.0), start);  // resting at its start pose
    expectPoseNear(timeline.partPoseAt(p, 1.99), start);
    expectPoseNear(timeline.partPoseAt(p, 2.0), start);  // pick: attached, and consistent
    EXPECT_EQ(timeline.partPhaseAt(p, 2.0).mode, PartPhase::Mode::Carried);
    const Eigen::VectorXd q3 = timeline.robotConfigurationAt(r, 3.0);
    expectPoseNear(timeline.partPoseAt(p, 3.0), planarEe(r, q3) * X_ee_part);  // follows the tool
    EXPECT_EQ(timeline.partPhaseAt(p, 4.0).mode, PartPhase::Mode::Resting);
    expectPoseNear(timeline.partPoseAt(p, 4.0), planarEe(r, vec({3, 1, M_PI / 2})) * X_ee_part);
    expectPoseNear(timeline.partPoseAt(p, 50.0), timeline.partPoseAt(p, 4.0));  // rests at its goal
    (void)goal;

    // The whole state agrees with the single queries.
    SceneState state;
    timeline.stateAt(3.0, state);
    EXPECT_EQ(state.time, 3.0);
    ASSERT_EQ(state.robotConfigurations.size(), 1u);
    EXPECT_EQ(state.robotConfigurations[0], q3);
    expectPoseNear(state.partPoses[0], timeline.partPoseAt(p, 3.0));
    EXPECT_EQ(state.carrier[0], 0);
    timeline.stateAt(5.0, state);
    EXPECT_EQ(state.carrier[0], -1);

    // Phases cannot go back in time.
    EXPECT_THROW(timeline.placePart(p, 3.0, goal), std::invalid_argument);
}

TEST(Timeline, ReleaseAtCurrentToolPose)
{
    Timeline timeline(planarEe);
    const std::size_t r = timeline.addRobot("mm", vec({0, 0, 0}));
    const std::size_t p = timeline.addPart("brick", at(0, 0, 1));
    EXPECT_THROW(timeline.releasePart(p, 0.0), std::logic_error);
    timeline.attachPart(p, 0.0, r, Eigen::Isometry3d::Identity());
    timeline.appendTrajectory(r, {0.0, 1.0}, {vec({0, 0, 0}), vec({2, 0, 0})});
    const Eigen::Isometry3d placed = timeline.releasePart(p, 1.0);
    expectPoseNear(placed, at(2, 0, 1));
    // The robot moves on, the part stays.
    timeline.appendTrajectory(r, {1.0, 2.0}, {vec({2, 0, 0}), vec({0, 0, 0})});
    expectPoseNear(timeline.partPoseAt(p, 2.0), at(2, 0, 1));
}

TEST(Timeline, HandoverBetweenTwoRobots)
{
    Timeline timeline(planarEe);
    const std::size_t crane = timeline.addRobot("crane", vec({0, 0, 0}));
    const std::size_t mm = timeline.addRobot("mm", vec({0, -10, 0}));  // ee at (0, 0, 1) too
    const std::size_t p = timeline.addPart("beam", at(0, 0, 1));
    timeline.appendTrajectory(crane, {0.0, 1.0}, {vec({0, 0, 0}), vec({1, 0, 0})});
    timeline.appendTrajectory(mm, {0.0, 1.0, 2.0}, {vec({0, -10, 0}), vec({1, -10, 0}), vec({1, -8, 0})});
    timeline.attachPart(p, 0.0, crane, Eigen::Isometry3d::Identity());
    timeline.attachPart(p, 1.0, mm, Eigen::Isometry3d::Identity());  // handover at t = 1
    timeline.placePart(p, 2.0, at(1, 2, 1));

    SceneState state = timeline.stateAt(0.5);
    EXPECT_EQ(state.carrier[p], static_cast<int>(crane));
    expectPoseNear(state.partPoses[p], at(0.5, 0, 1));
    state = timeline.stateAt(1.5);
    EXPECT_EQ(state.carrier[p], static_cast<int>(mm));
    expectPoseNear(state.partPoses[p], at(1, 1, 1));  // mm's tool: y = -9 + 10
    state = timeline.stateAt(2.5);
    EXPECT_EQ(state.carrier[p], -1);
    expectPoseNear(state.partPoses[p], at(1, 2, 1));
    ASSERT_EQ(timeline.partPhases(p).size(), 4u);
}

TEST(Timeline, CarriedPartNeedsEndEffectorFunction)
{
    Timeline timeline;
    const std::size_t r = timeline.addRobot("mm", vec({0, 0, 0}));
    const std::size_t p = timeline.addPart("beam", at(0, 0, 1));
    timeline.attachPart(p, 1.0, r, Eigen::Isometry3d::Identity());
    EXPECT_NO_THROW(timeline.partPoseAt(p, 0.5));
    EXPECT_THROW(timeline.partPoseAt(p, 1.5), std::logic_error);
    timeline.setEndEffectorPoseFunction(planarEe);
    EXPECT_NO_THROW(timeline.partPoseAt(p, 1.5));
    EXPECT_THROW(timeline.attachPart(p, 2.0, 5, Eigen::Isometry3d::Identity()), std::out_of_range);
}

TEST(Timeline, UndoRestoresExactlyThePreviousState)
{
    Timeline timeline(planarEe);
    const std::size_t r0 = timeline.addRobot("a", vec({0, 0, 0}));
    const std::size_t r1 = timeline.addRobot("b", vec({5, 0, 0}));
    const std::size_t p0 = timeline.addPart("p0", at(1, 0, 0));
    const std::size_t p1 = timeline.addPart("p1", at(2, 0, 0));

    // Subproblem 1: r0 moves p0.
    timeline.appendTrajectory(r0, {0.0, 1.0, 2.0}, {vec({0, 0, 0}), vec({1, 0, 0}), vec({1, 1, 0.5})});
    timeline.attachPart(p0, 1.0, r0, at(0, 0, -1));
    timeline.placePart(p0, 2.0, planarEe(r0, vec({1, 1, 0.5})) * at(0, 0, -1));

    auto snapshot = [&]() {
        std::vector<SceneState> states;
        for (double t : {-1.0, 0.0, 0.7, 1.0, 1.5, 2.0, 2.5, 3.3, 10.0})
            states.push_back(timeline.stateAt(t));
        return states;
    };
    auto expectSame = [](const std::vector<SceneState> &x, const std::vector<SceneState> &y) {
        ASSERT_EQ(x.size(), y.size());
        for (std::size_t i = 0; i < x.size(); ++i)
        {
            ASSERT_EQ(x[i].robotConfigurations.size(), y[i].robotConfigurations.size());
            for (std::size_t r = 0; r < x[i].robotConfigurations.size(); ++r)
                EXPECT_EQ(x[i].robotConfigurations[r], y[i].robotConfigurations[r]);  // exact
            for (std::size_t p = 0; p < x[i].partPoses.size(); ++p)
                EXPECT_EQ(x[i].partPoses[p].matrix(), y[i].partPoses[p].matrix());
            EXPECT_EQ(x[i].carrier, y[i].carrier);
        }
    };

    const std::vector<SceneState> before = snapshot();
    const double T0 = timeline.plannedUntil(r0), T1 = timeline.plannedUntil(r1);
    const TimelineCheckpoint c1 = timeline.checkpoint();

    // Subproblem 2: r1 and r0 hand p1 over.
    timeline.appendTrajectory(r1, {0.5, 1.5, 3.0}, {vec({5, 0, 0}), vec({2, 0, 0}), vec({2, 0, 0.2})});
    timeline.appendTrajectory(r0, {2.0, 3.0}, {vec({1, 1, 0.5}), vec({2, -10, 0})});
    timeline.attachPart(p1, 1.5, r1, at(0, 0, -1));
    const TimelineCheckpoint c2 = timeline.checkpoint();
    timeline.attachPart(p1, 3.0, r0, at(0, 0, -1));
    timeline.appendWait(r0, 3.3);
    timeline.placePart(p1, 3.3, at(7, 7, 0));
    const std::vector<SceneState> after = snapshot();

    // Roll back the tail only, then everything of subproblem 2.
    timeline.rollback(c2);
    EXPECT_EQ(timeline.partPhases(p1).size(), 2u);
    EXPECT_EQ(timeline.plannedUntil(r0), 3.0);
    timeline.rollback(c1);
    expectSame(before, snapshot());
    EXPECT_EQ(timeline.plannedUntil(r0), T0);
    EXPECT_EQ(timeline.plannedUntil(r1), T1);
    EXPECT_EQ(timeline.partPlannedUntil(p1), 0.0);
    EXPECT_EQ(timeline.partPhases(p0).size(), 3u);

    // Rolling back to the same checkpoint again is fine; a checkpoint beyond the rollback is not.
    EXPECT_NO_THROW(timeline.rollback(c1));
    EXPECT_THROW(timeline.rollback(c2), std::logic_error);

    // Re-doing the same work gives the same state again; a new branch invalidates c2 for good.
    timeline.appendTrajectory(r1, {0.5, 1.5, 3.0}, {vec({5, 0, 0}), vec({2, 0, 0}), vec({2, 0, 0.2})});
    timeline.appendTrajectory(r0, {2.0, 3.0}, {vec({1, 1, 0.5}), vec({2, -10, 0})});
    timeline.attachPart(p1, 1.5, r1, at(0, 0, -1));
    EXPECT_THROW(timeline.rollback(c2), std::logic_error);
    timeline.attachPart(p1, 3.0, r0, at(0, 0, -1));
    timeline.appendWait(r0, 3.3);
    timeline.placePart(p1, 3.3, at(7, 7, 0));
    expectSame(after, snapshot());

    // Back to the very beginning.
    timeline.rollback(TimelineCheckpoint{});
    EXPECT_EQ(timeline.plannedUntil(r0), 0.0);
    EXPECT_EQ(timeline.partPhases(p0).size(), 1u);
}

TEST(Timeline, RobotRevisionChangesWithWhatTheRobotSweeps)
{
    // Per-robot caches (the swept bounds) rely on it: a robot's revision changes with its own
    // trajectory and with the phases of the parts it carries, and with nothing else.
    Timeline timeline(planarEe);
    const std::size_t a = timeline.addRobot("a", vec({0, 0, 0}));
    const std::size_t b = timeline.addRobot("b", vec({0, 0, 0}));
    const std::size_t c = timeline.addRobot("c", vec({0, 0, 0}));
    const std::size_t part = timeline.addPart("p", at(1, 0, 0));
    const auto revisions = [&] {
        return std::vector<std::uint64_t>{timeline.robotRevision(a), timeline.robotRevision(b),
                                          timeline.robotRevision(c)};
    };
    const auto changed = [&](const std::vector<std::uint64_t> &before) {
        const std::vector<std::uint64_t> now = revisions();
        return std::vector<bool>{now[0] != before[0], now[1] != before[1], now[2] != before[2]};
    };
    using Changes = std::vector<bool>;
    auto before = revisions();
    timeline.appendTrajectory(a, {0.0, 1.0}, {vec({0, 0, 0}), vec({1, 0, 0})});
    EXPECT_EQ(changed(before), (Changes{true, false, false}));
    const TimelineCheckpoint checkpoint = timeline.checkpoint();
    before = revisions();
    timeline.appendWait(b, 2.0);
    EXPECT_EQ(changed(before), (Changes{false, true, false}));
    before = revisions();
    timeline.attachPart(part, 1.0, a, Eigen::Isometry3d::Identity());  // a picks
    EXPECT_EQ(changed(before), (Changes{true, false, false}));
    before = revisions();
    timeline.attachPart(part, 1.5, c, Eigen::Isometry3d::Identity());  // handover a -> c
    EXPECT_EQ(changed(before), (Changes{true, false, true}));
    before = revisions();
    timeline.placePart(part, 2.5, at(3, 0, 0));  // c places
    EXPECT_EQ(changed(before), (Changes{false, false, true}));
    before = revisions();
    timeline.rollback(checkpoint);  // undoes b's wait and every phase
    EXPECT_EQ(changed(before), (Changes{true, true, true}));
    before = revisions();
    timeline.rollback(checkpoint);  // nothing left to undo
    EXPECT_EQ(changed(before), (Changes{false, false, false}));
}
