// SPDX-License-Identifier: BSD-3-Clause
// Scene: the collision world as it is at time t (Eq. 2), carried parts, allowed tool contact.
#include <gtest/gtest.h>

#include <stamp/scene/Scene.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <random>

using namespace stamp::scene;

namespace
{
    std::shared_ptr<const RobotModel> mobileManipulator()
    {
        return RobotModel::loadFile(std::string(STAMP_RESOURCE_DIR) + "/robots/mobile_manipulator.urdf");
    }

    Eigen::Isometry3d at(double x, double y, double z)
    {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = Eigen::Vector3d(x, y, z);
        return X;
    }

    // Two mobile manipulators 2 m apart; robot 1 drives 1 m towards robot 0 during [1, 3] s.
    struct TwoRobots : ::testing::Test
    {
        void SetUp() override
        {
            model = mobileManipulator();
            home = model->home();
            baseX = model->variableIndex("base_x");
            ASSERT_GE(baseX, 0);
            r0 = scene.addRobot(RobotInstance("mm0", model, at(0, 0, 0)), home);
            r1 = scene.addRobot(RobotInstance("mm1", model, at(2, 0, 0)), home);
            Eigen::VectorXd q1 = home;
            q1[baseX] = -1.0;
            scene.timeline().appendTrajectory(r1, {1.0, 3.0}, {home, q1});
        }
        std::shared_ptr<const RobotModel> model;
        Eigen::VectorXd home;
        int baseX{-1};
        Scene scene;
        std::size_t r0{0}, r1{0};
    };
}  // namespace

TEST_F(TwoRobots, CollisionDependsOnTheTimeOfTheQuery)
{
    Eigen::VectorXd q0 = home;
    q0[baseX] = 0.6;  // robot 0's base then spans x in [0.35, 0.85]
    // t = 0: robot 1 still at x = 2; t = 3: at x = 1, its base spans [0.75, 1.25] -> overlap.
    EXPECT_FALSE(scene.robotInCollisionAt(r0, q0, 0.0));
    EXPECT_TRUE(scene.robotInCollisionAt(r0, q0, 3.0));
    // Halfway (t = 2, robot 1 at x = 1.5, base from 1.25): free again.
    EXPECT_FALSE(scene.robotInCollisionAt(r0, q0, 2.0));
    // After T_r robot 1 holds its last configuration (Eq. 2).
    EXPECT_TRUE(scene.robotInCollisionAt(r0, q0, 50.0));
    const auto pairs = scene.robotCollisionsAt(r0, q0, 3.0);
    ASSERT_FALSE(pairs.empty());
}

TEST_F(TwoRobots, SetTimeMovesEveryRobotAsTheTimelineSays)
{
    scene.setTime(2.0);
    EXPECT_NEAR(scene.state().robotConfigurations[r1][baseX], -0.5, 1e-12);
    // The tool link's body has moved by -0.5 m in x from where it is at home (robot 1 at t = 0).
    const BodyId tool1 = scene.robotGroup(r1).linkBody(scene.endEffector(r1).link);
    ASSERT_TRUE(tool1.valid());
    const Eigen::Vector3d atTwo = scene.world().bodyPose(tool1).translation();
    scene.setTime(0.0);
    const Eigen::Vector3d atZero = scene.world().bodyPose(tool1).translation();
    EXPECT_NEAR(atTwo.x() - atZero.x(), -0.5, 1e-9);
    EXPECT_NEAR(atTwo.y() - atZero.y(), 0.0, 1e-9);
}

TEST_F(TwoRobots, CarriedPartFollowsTheToolAndMayTouchIt)
{
    // A small box touching robot 0's tool at home, picked at t = 0.5.
    const Eigen::Isometry3d X_world_tool = scene.toolPose(r0, home);
    const double h = 0.1;
    Eigen::Isometry3d X_tool_part = Eigen::Isometry3d::Identity();
    X_tool_part.translation() = Eigen::Vector3d(0, 0, h / 2);  // tool z points into the part
    const std::size_t part = scene.addPart(
        "box", {PlacedShape{Shape::box({0.1, 0.1, h}), Eigen::Isometry3d::Identity()}}, X_world_tool * X_tool_part);
    scene.timeline().attachPart(part, 0.5, r0, X_tool_part);

    // Touching its own tool is allowed while carried.
    EXPECT_FALSE(scene.robotInCollisionAt(r0, home, 1.0));

    // Robot 0 drives 0.3 m: the part moves rigidly with the tool.
    Eigen::VectorXd q0 = home;
    q0[baseX] = 0.3;
    scene.robotInCollisionAt(r0, q0, 1.0);
    const Eigen::Isometry3d expected = scene.toolPose(r0, q0) * X_tool_part;
    EXPECT_TRUE(scene.world().bodyPose(scene.partBody(part)).isApprox(expected, 1e-12));

    // An obstacle where the part (not the robot) would be is a collision of robot 0's query.
    scene.addStatic("post", {PlacedShape{Shape::box({0.05, 0.05, 0.05}), Eigen::Isometry3d::Identity()}}, expected);
    EXPECT_TRUE(scene.robotInCollisionAt(r0, q0, 1.0));
    // Before the pick the part rests at its start pose and the post only blocks the part's later place.
    EXPECT_FALSE(scene.robotInCollisionAt(r0, home, 0.0));
}

TEST(Scene, RejectsBadRobots)
{
    Scene scene;
    auto model = mobileManipulator();
    EXPECT_THROW(scene.addRobot(RobotInstance("a", model), Eigen::VectorXd::Zero(2)), std::invalid_argument);
    scene.addRobot(RobotInstance("a", model), model->home());
    EXPECT_THROW(scene.addRobot(RobotInstance("a", model), model->home()), std::invalid_argument);
    EXPECT_THROW(scene.addRobot(RobotInstance("b", model), model->home(), "no_such_tool"), std::invalid_argument);
}

namespace
{
    std::shared_ptr<const RobotModel> robotModel(const std::string &name)
    {
        return RobotModel::loadFile(std::string(STAMP_RESOURCE_DIR) + "/robots/" + name + ".urdf");
    }

    Eigen::VectorXd randomConfiguration(const RobotModel &model, std::mt19937 &rng, const Eigen::VectorXd &around,
                                        double baseSpread)
    {
        Eigen::VectorXd q(model.dof());
        for (int i = 0; i < model.dof(); ++i)
        {
            double lo = model.lowerLimits()[i], hi = model.upperLimits()[i];
            const std::string name = model.variableNames()[static_cast<std::size_t>(i)];
            const bool planar = name.size() >= 6 && (name.compare(name.size() - 6, 6, "base_x") == 0 ||
                                                     name.compare(name.size() - 6, 6, "base_y") == 0);
            if (planar)
            {
                lo = std::max(lo, around[i] - baseSpread);
                hi = std::min(hi, around[i] + baseSpread);
            }
            if (!std::isfinite(lo) || !std::isfinite(hi))
            {
                lo = -M_PI;
                hi = M_PI;
            }
            q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
        }
        return q;
    }
}  // namespace

TEST(SceneCulling, SweptBoundsHoldTheRobotAndItsPartAtEveryTimeOfTheBucket)
{
    // Each robot model drives / swings through random configurations 0.37 s apart (points fall
    // inside buckets) and carries a bar for a while; at dense times every link sphere and the
    // bar's sphere must lie in the box of the bucket holding that time.
    std::mt19937 rng(7);
    for (const char *name : {"mobile_manipulator", "iiwa_mobile", "panda", "tower_crane"})
    {
        Scene scene;
        auto model = robotModel(name);
        const std::size_t r = scene.addRobot(RobotInstance("robot", model, at(1.0, -2.0, 0.0)), model->home());
        std::vector<double> times;
        std::vector<Eigen::VectorXd> points;
        for (int k = 0; k <= 12; ++k)
        {
            times.push_back(0.37 * k);
            points.push_back(k == 0 ? model->home() : randomConfiguration(*model, rng, model->home(), 1.0));
        }
        scene.timeline().appendTrajectory(r, times, points);
        Eigen::Isometry3d X_tool_bar = at(0.2, 0.0, 0.05);
        const std::size_t bar = scene.addPart(
            "bar", {PlacedShape{Shape::box({0.8, 0.1, 0.1}), Eigen::Isometry3d::Identity()}}, at(3.0, 3.0, 0.05));
        scene.timeline().attachPart(bar, 1.03, r, X_tool_bar);
        scene.timeline().releasePart(bar, 3.21);
        const Eigen::Vector3d barHalf(0.4, 0.05, 0.05);

        Kinematics kinematics = scene.robot(r).makeKinematics();
        double slack = std::numeric_limits<double>::infinity();  // smallest gap to a box face seen
        double volume = 0.0;
        for (int i = 0; i <= 5000; ++i)
        {
            const double t = 5.0 * i / 5000.0;
            const Eigen::AlignedBox3d box = scene.sweptBounds(r, t);
            ASSERT_FALSE(box.isEmpty()) << name;
            volume += box.volume() / 5001.0;
            kinematics.update(scene.timeline().robotConfigurationAt(r, t));
            const auto inside = [&](const Eigen::Vector3d &c, double radius) {
                const Eigen::Vector3d lo = c - Eigen::Vector3d::Constant(radius) - box.min();
                const Eigen::Vector3d hi = box.max() - c - Eigen::Vector3d::Constant(radius);
                slack = std::min(slack, std::min(lo.minCoeff(), hi.minCoeff()));
                return lo.minCoeff() >= -1e-9 && hi.minCoeff() >= -1e-9;
            };
            for (std::size_t l = 0; l < model->links().size(); ++l)
            {
                const Link &link = model->links()[l];
                if (!link.hasGeometry())
                    continue;
                ASSERT_TRUE(inside(kinematics.linkPose(static_cast<int>(l)) * link.boundCenter, link.boundRadius))
                    << name << ": link " << link.name << " at t = " << t;
            }
            if (t >= 1.03 && t < 3.21)
            {
                const Eigen::Isometry3d X_world_bar = scene.timeline().partPoseAt(bar, t);
                ASSERT_TRUE(inside(X_world_bar.translation(), barHalf.norm())) << name << ": the bar at t = " << t;
            }
        }
        // The bound is not trivial: some box face comes within 2 cm of the robot, and the boxes
        // stay finite.
        EXPECT_LT(slack, 0.02) << name;
        EXPECT_TRUE(std::isfinite(volume)) << name;
        // No bound before time 0; a new trajectory point changes the boxes (the cache follows
        // the timeline).
        EXPECT_FALSE(std::isfinite(scene.sweptBounds(r, -1.0).volume())) << name;
        const Eigen::AlignedBox3d before = scene.sweptBounds(r, 5.05);
        Eigen::VectorXd far = model->home();
        scene.timeline().appendTrajectory(r, {5.0, 5.1}, {points.back(), far});
        const Eigen::AlignedBox3d after = scene.sweptBounds(r, 5.05);
        EXPECT_FALSE(before.isApprox(after)) << name;
    }
}

TEST(SceneCulling, LeavesOutOnlyRobotsThatCannotTouchAndGivesTheSameAnswers)
{
    // Six mobile manipulators on a line 1.6 m apart, each driving about at random; robot 2
    // carries a long bar for a while. Every query is answered with and without culling.
    auto model = mobileManipulator();
    const int baseX = model->variableIndex("base_x");
    ASSERT_GE(baseX, 0);
    Scene scene;
    std::mt19937 rng(11);
    std::vector<Eigen::VectorXd> homes;
    for (int i = 0; i < 6; ++i)
    {
        scene.addRobot(RobotInstance("mm" + std::to_string(i), model, at(1.6 * i, 0.0, 0.0)), model->home());
        homes.push_back(model->home());
    }
    for (std::size_t r = 0; r < 6; ++r)
    {
        std::vector<double> times{0.0};
        std::vector<Eigen::VectorXd> points{homes[r]};
        for (int k = 1; k <= 8; ++k)
        {
            times.push_back(1.5 * k);
            points.push_back(randomConfiguration(*model, rng, homes[r], 0.9));
        }
        scene.timeline().appendTrajectory(r, times, points);
    }
    Eigen::Isometry3d X_tool_bar = Eigen::Isometry3d::Identity();
    X_tool_bar.translation() = Eigen::Vector3d(0, 0, 0.05);
    const std::size_t bar = scene.addPart(
        "bar", {PlacedShape{Shape::box({1.2, 0.1, 0.1}), Eigen::Isometry3d::Identity()}}, at(3.2, 3.0, 0.05));
    scene.timeline().attachPart(bar, 2.0, 2, X_tool_bar);
    scene.timeline().releasePart(bar, 9.0);

    int hits = 0, culledQueries = 0;
    for (int k = 0; k < 3000; ++k)
    {
        const std::size_t r = std::uniform_int_distribution<std::size_t>(0, 5)(rng);
        const Eigen::VectorXd q = randomConfiguration(*model, rng, homes[r], 1.2);
        const double t = std::uniform_real_distribution<double>(0.0, 14.0)(rng);
        const double margin = k % 2 == 0 ? 0.0 : 0.05;
        scene.setProximityCulling(true);
        const bool culled = scene.robotInCollisionAt(r, q, t, margin);
        const std::size_t left = scene.lastCulledCount();
        const auto culledPairs = scene.robotCollisionsAt(r, q, t, margin);
        scene.setProximityCulling(false);
        const bool full = scene.robotInCollisionAt(r, q, t, margin);
        const auto fullPairs = scene.robotCollisionsAt(r, q, t, margin);
        ASSERT_EQ(culled, full) << "query " << k;
        ASSERT_EQ(culledPairs.size(), fullPairs.size()) << "query " << k;
        hits += full ? 1 : 0;
        culledQueries += left > 0 ? 1 : 0;
    }
    // Both answers occur, and culling did leave robots out (the test would notice if it stopped).
    EXPECT_GT(hits, 100);
    EXPECT_LT(hits, 2900);
    EXPECT_GT(culledQueries, 1000);
}

TEST(SceneCulling, CountsTheRobotsAQueryKeepsAndPoses)
{
    // mm0 queries; mm1 drives near it, mm2 waits 20 m away. With the culling a query keeps and
    // poses mm1 only, and not again at the same time (the world holds it there); without it
    // both are kept.
    auto model = mobileManipulator();
    const int baseX = model->variableIndex("base_x");
    ASSERT_GE(baseX, 0);
    Scene scene;
    const std::size_t r0 = scene.addRobot(RobotInstance("mm0", model, at(0, 0, 0)), model->home());
    const std::size_t r1 = scene.addRobot(RobotInstance("mm1", model, at(1.5, 0, 0)), model->home());
    scene.addRobot(RobotInstance("mm2", model, at(20, 0, 0)), model->home());
    Eigen::VectorXd q1 = model->home();
    q1[baseX] = -1.4;
    scene.timeline().appendTrajectory(r1, {0.0, 2.0}, {model->home(), q1});
    scene.resetQueryCounters();
    scene.robotInCollisionAt(r0, model->home(), 1.0);
    scene.robotInCollisionAt(r0, model->home(), 1.0);
    Scene::QueryCounters c = scene.queryCounters();
    EXPECT_EQ(c.queries, 2u);
    EXPECT_EQ(c.keptRobots, 2u);
    EXPECT_EQ(c.posedRobots, 1u);
    EXPECT_GT(c.boxesComputed, 0u);
    scene.setProximityCulling(false);
    scene.resetQueryCounters();
    scene.robotInCollisionAt(r0, model->home(), 1.5);
    c = scene.queryCounters();
    EXPECT_EQ(c.keptRobots, 2u);
    EXPECT_EQ(c.posedRobots, 1u);  // mm2 waits where the world has it
    EXPECT_EQ(c.boxesComputed, 0u);
}

TEST(Scene, InvalidatingTheMovedRobotsOnlyPosesThemAgain)
{
    // A caller (a keyframe solver) moves mm0 in the world directly; after invalidatePoses({mm0})
    // the next query sees mm0 where the timeline has it again, as after invalidatePoses(), and
    // poses no other robot.
    auto model = mobileManipulator();
    const int baseX = model->variableIndex("base_x");
    ASSERT_GE(baseX, 0);
    Scene scene;
    const std::size_t r0 = scene.addRobot(RobotInstance("mm0", model, at(0, 0, 0)), model->home());
    const std::size_t r1 = scene.addRobot(RobotInstance("mm1", model, at(6, 0, 0)), model->home());
    const std::size_t r2 = scene.addRobot(RobotInstance("mm2", model, at(2, 0, 0)), model->home());
    Eigen::VectorXd q1 = model->home();
    q1[baseX] = 0.5;
    scene.timeline().appendTrajectory(r1, {0.0, 2.0}, {model->home(), q1});
    scene.setProximityCulling(false);
    ASSERT_FALSE(scene.robotInCollisionAt(r2, model->home(), 1.0));
    // mm0 driven into mm2 behind the scene's back.
    Eigen::VectorXd q0 = model->home();
    q0[baseX] = 1.9;
    Kinematics kinematics = scene.robot(r0).makeKinematics();
    scene.robotGroup(r0).update(scene.world(), kinematics, q0);
    EXPECT_TRUE(scene.robotInCollisionAt(r2, model->home(), 1.0));  // the scene trusts its cache
    scene.robotGroup(r0).update(scene.world(), kinematics, q0);
    scene.invalidatePoses({r0});
    scene.resetQueryCounters();
    EXPECT_FALSE(scene.robotInCollisionAt(r2, model->home(), 1.0));
    EXPECT_EQ(scene.queryCounters().posedRobots, 1u);  // mm0 only: mm1 is where the world has it
    scene.robotGroup(r0).update(scene.world(), kinematics, q0);
    scene.invalidatePoses();
    scene.resetQueryCounters();
    EXPECT_FALSE(scene.robotInCollisionAt(r2, model->home(), 1.0));
    EXPECT_EQ(scene.queryCounters().posedRobots, 2u);
}

TEST(Scene, SetTimeExceptLeavesTheStagedRobotAndPartToTheCaller)
{
    // A keyframe solver stages mm0 and the part in the world itself right after
    // setTimeExcept(t, {mm0}, part): mm0 is not posed by it, and the next query sets mm0 and the
    // part where the timeline has them again.
    auto model = mobileManipulator();
    const int baseX = model->variableIndex("base_x");
    ASSERT_GE(baseX, 0);
    Scene scene;
    const std::size_t r0 = scene.addRobot(RobotInstance("mm0", model, at(0, 0, 0)), model->home());
    const std::size_t r2 = scene.addRobot(RobotInstance("mm2", model, at(2, 0, 0)), model->home());
    const std::size_t part =
        scene.addPart("box", {PlacedShape{Shape::box({0.3, 0.3, 0.3}), Eigen::Isometry3d::Identity()}}, at(6, 6, 0.15));
    scene.setProximityCulling(false);
    ASSERT_FALSE(scene.robotInCollisionAt(r2, model->home(), 1.0));
    Eigen::VectorXd q0 = model->home();
    q0[baseX] = 1.9;  // into mm2
    Kinematics kinematics = scene.robot(r0).makeKinematics();
    scene.robotGroup(r0).update(scene.world(), kinematics, q0);
    const BodyId base = scene.world().groupBodies(scene.robotGroup(r0).group()).front();
    const Eigen::Isometry3d staged = scene.world().bodyPose(base);
    scene.setTimeExcept(1.0, {r0}, part);
    EXPECT_TRUE(scene.world().bodyPose(base).isApprox(staged, 0.0));  // left to the caller
    scene.world().setBodyPose(scene.partBody(part), at(2, 0, 0.5));   // the part into mm2 too
    EXPECT_FALSE(scene.robotInCollisionAt(r2, model->home(), 1.0));
    EXPECT_TRUE(scene.world().bodyPose(scene.partBody(part)).isApprox(at(6, 6, 0.15)));
}

namespace
{
    /** Four mobile manipulators on a line 1.6 m apart, a bar and a post, built the same way
        every time (a copy of a scene must be built like its source). */
    void buildCopyScene(Scene &scene, const std::shared_ptr<const RobotModel> &model)
    {
        for (int i = 0; i < 4; ++i)
            scene.addRobot(RobotInstance("mm" + std::to_string(i), model, at(1.6 * i, 0.0, 0.0)), model->home());
        scene.addPart("bar", {PlacedShape{Shape::box({1.2, 0.1, 0.1}), Eigen::Isometry3d::Identity()}},
                      at(1.6, 1.5, 0.05));
        scene.addStatic("post", {PlacedShape{Shape::box({0.3, 0.3, 1.0}), Eigen::Isometry3d::Identity()}},
                        at(2.4, -1.2, 0.5));
    }

    /** How many of \a queries random queries the two scenes answer alike (robotInCollisionAt
        with and without a margin, and the pairs within 0.1 m); also counts the collisions. */
    int sameAnswers(Scene &a, Scene &b, std::mt19937 &rng, const RobotModel &model, int queries, int &hits)
    {
        int same = 0;
        for (int k = 0; k < queries; ++k)
        {
            const std::size_t r = std::uniform_int_distribution<std::size_t>(0, 3)(rng);
            const Eigen::VectorXd q = randomConfiguration(model, rng, a.timeline().robotConfigurationAt(r, 0.0), 1.0);
            const double t = std::uniform_real_distribution<double>(0.0, 14.0)(rng);
            const double margin = k % 2 == 0 ? 0.0 : 0.05;
            const bool inA = a.robotInCollisionAt(r, q, t, margin);
            const bool inB = b.robotInCollisionAt(r, q, t, margin);
            const auto nearA = a.robotDistancesAt(r, q, t, 0.1);
            const auto nearB = b.robotDistancesAt(r, q, t, 0.1);
            hits += inA ? 1 : 0;
            same += inA == inB && nearA.size() == nearB.size() ? 1 : 0;
        }
        return same;
    }
}  // namespace

TEST(SceneCopy, AnswersAsItsSourceAfterEveryChange)
{
    // A copy for another thread (syncFrom) must give the source's answers whatever changed in
    // the source since: its timeline (appends, a carried part, a rollback) and its world's
    // settings (an allowed contact, a contact tolerance, a disabled body).
    auto model = mobileManipulator();
    Scene source, copy;
    buildCopyScene(source, model);
    buildCopyScene(copy, model);
    std::mt19937 rng(5);
    const auto move = [&](std::size_t r, double from) {
        std::vector<double> times{from};
        std::vector<Eigen::VectorXd> points{source.timeline().robotConfigurationAt(r, from)};
        for (int k = 1; k <= 5; ++k)
        {
            times.push_back(from + 1.5 * k);
            points.push_back(randomConfiguration(*model, rng, model->home(), 0.9));
        }
        source.timeline().appendTrajectory(r, times, points);
    };
    int hits = 0;
    const auto check = [&](const char *after) {
        copy.syncFrom(source);
        EXPECT_EQ(sameAnswers(source, copy, rng, *model, 400, hits), 400) << "after " << after;
    };
    check("nothing");
    const TimelineCheckpoint start = source.timeline().checkpoint();
    for (std::size_t r = 0; r < 4; ++r)
        move(r, 0.0);
    Eigen::Isometry3d X_tool_bar = Eigen::Isometry3d::Identity();
    X_tool_bar.translation() = Eigen::Vector3d(0, 0, 0.05);
    source.timeline().attachPart(0, 2.0, 1, X_tool_bar);
    source.timeline().releasePart(0, 6.0);
    check("appends and a carried part");
    const BodyId post = source.world().findBody(source.world().findGroup("static"), "post");
    ASSERT_TRUE(post.valid());
    source.world().setAllowedContact(source.toolBody(2), post);
    source.world().setContactTolerance(source.toolBody(3), post, 0.05);
    source.world().setBodyEnabled(source.toolBody(0), false);
    check("world settings");
    source.timeline().rollback(start);
    move(2, 0.0);
    check("a rollback and a new append");
    // Settings changed in the copy's own world (a keyframe solver staging robots there) give
    // way to the source's at the next sync, though the source's settings did not change.
    copy.world().setBodyEnabled(copy.toolBody(1), false);
    copy.world().setAllowedContact(copy.toolBody(2), post, false);
    check("changes in the copy's own world");
    EXPECT_GT(hits, 100);  // both answers occur

    // One copy follows one source; and a copy must be built like its source.
    Scene other;
    buildCopyScene(other, model);
    EXPECT_THROW(copy.syncFrom(other), std::logic_error);
    Scene smaller;
    smaller.addRobot(RobotInstance("mm0", model, at(0, 0, 0)), model->home());
    EXPECT_THROW(smaller.syncFrom(source), std::invalid_argument);
}
