// SPDX-License-Identifier: BSD-3-Clause
// SweptBroadPhase: the space-time broad phase over committed trajectories (tracker issue 25).
// A robot whose geometry (or carried part) is anywhere in a query's spheres at some time of the
// bucket is never culled; queries answered with the culling equal those without it, also after
// timeline edits of single robots; a robot's boxes follow its own changes.
#include <gtest/gtest.h>

#include <stamp/scene/Scene.h>
#include <stamp/scene/SweptBroadPhase.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

using namespace stamp::scene;

namespace
{
    std::shared_ptr<const RobotModel> robotModel(const std::string &name)
    {
        return RobotModel::loadFile(std::string(STAMP_RESOURCE_DIR) + "/robots/" + name + ".urdf");
    }

    Eigen::Isometry3d at(double x, double y, double z)
    {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = Eigen::Vector3d(x, y, z);
        return X;
    }

    /** A configuration drawn uniformly within the joint limits; planar base joints within
        \a spread of \a around. */
    Eigen::VectorXd randomConfiguration(const RobotModel &model, std::mt19937 &rng, const Eigen::VectorXd &around,
                                        double spread)
    {
        Eigen::VectorXd q(model.dof());
        for (int i = 0; i < model.dof(); ++i)
        {
            double lo = model.lowerLimits()[i], hi = model.upperLimits()[i];
            const std::string name = model.variableNames()[static_cast<std::size_t>(i)];
            if (name.find("base_x") != std::string::npos || name.find("base_y") != std::string::npos)
            {
                lo = std::max(lo, around[i] - spread);
                hi = std::min(hi, around[i] + spread);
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

    /** Appends a random motion of \a points points \a step s apart to robot r from its T_r. */
    void appendRandomMotion(Timeline &timeline, std::size_t r, const RobotModel &model, std::mt19937 &rng, int points,
                            double step, double spread)
    {
        const double from = timeline.plannedUntil(r);
        const Eigen::VectorXd home = model.home();
        std::vector<double> times{from};
        std::vector<Eigen::VectorXd> q{timeline.robotConfigurationAt(r, from)};
        for (int k = 1; k <= points; ++k)
        {
            times.push_back(from + step * k);
            q.push_back(randomConfiguration(model, rng, home, spread));
        }
        timeline.appendTrajectory(r, times, q);
    }

    PlacedShape boxShape(double x, double y, double z)
    {
        return PlacedShape{Shape::box({x, y, z}), Eigen::Isometry3d::Identity()};
    }
}  // namespace

TEST(SweptBroadPhase, NeverCullsARobotSweptIntoTheQuery)
{
    // Five robots of three models 1.4 m apart, each moving at random (points 0.23 s apart, so
    // that they fall inside buckets); robot 1 carries a bar for a while. A query made of one
    // tiny box anywhere inside a link's (or the bar's) bounding sphere at any time of a bucket
    // must keep that robot, whoever asks.
    std::mt19937 rng(5);
    const std::vector<std::string> names{"mobile_manipulator", "iiwa_mobile", "mobile_manipulator", "panda",
                                         "iiwa_mobile"};
    Timeline timeline;
    SweptBroadPhase broadPhase;
    std::vector<RobotInstance> instances;
    instances.reserve(names.size());
    for (std::size_t r = 0; r < names.size(); ++r)
    {
        instances.emplace_back("r" + std::to_string(r), robotModel(names[r]), at(1.4 * static_cast<double>(r), 0, 0));
        timeline.addRobot(instances[r].name(), instances[r].model().home());
        broadPhase.addRobot(instances[r], instances[r].model().endEffectors().front());
    }
    for (std::size_t r = 0; r < names.size(); ++r)
        appendRandomMotion(timeline, r, instances[r].model(), rng, 20, 0.23, 0.8);
    const double barRadius = Eigen::Vector3d(0.4, 0.05, 0.05).norm();
    const std::size_t bar = timeline.addPart("bar", at(3, 3, 0.05));
    broadPhase.addPart(barRadius);
    const Eigen::Isometry3d X_ee_bar = at(0.1, 0.0, 0.3);
    timeline.attachPart(bar, 1.07, 1, X_ee_bar);
    timeline.placePart(bar, 3.9, at(1, 1, 0.05));

    std::vector<Kinematics> kinematics;
    for (const RobotInstance &instance : instances)
        kinematics.push_back(instance.makeKinematics());
    std::vector<char> keep;
    QueryBounds query;
    int culled = 0;
    const auto insideSphere = [&](const Eigen::Vector3d &centre, double radius) {
        Eigen::Vector3d d = Eigen::Vector3d::Random();
        d *= std::uniform_real_distribution<double>(0.0, radius)(rng) / std::max(d.norm(), 1e-12);
        return Eigen::Vector3d(centre + d);
    };
    for (int i = 0; i < 4000; ++i)
    {
        const std::size_t k = std::uniform_int_distribution<std::size_t>(0, names.size() - 1)(rng);
        const double t = std::uniform_real_distribution<double>(0.0, 5.0)(rng);
        kinematics[k].update(timeline.robotConfigurationAt(k, t));
        const RobotModel &model = instances[k].model();
        std::vector<std::pair<Eigen::Vector3d, double>> spheres;
        for (std::size_t l = 0; l < model.links().size(); ++l)
            if (model.links()[l].hasGeometry())
                spheres.emplace_back(kinematics[k].linkPose(static_cast<int>(l)) * model.links()[l].boundCenter,
                                     model.links()[l].boundRadius);
        const PartPhase &phase = timeline.partPhaseAt(bar, t);
        if (phase.mode == PartPhase::Mode::Carried && phase.robot == k)
            spheres.emplace_back((kinematics[k].toolPose(model.endEffectors().front()) * X_ee_bar).translation(),
                                 barRadius);
        const auto &[centre, radius] = spheres[std::uniform_int_distribution<std::size_t>(0, spheres.size() - 1)(rng)];
        const Eigen::Vector3d point = insideSphere(centre, radius);
        query.clear();
        query.spheres.emplace_back(point - Eigen::Vector3d::Constant(1e-4), point + Eigen::Vector3d::Constant(1e-4));
        query.all = query.spheres.front();
        // Asked by another robot, or by none of them (index numRobots()).
        const std::size_t asker = (k + 1 + static_cast<std::size_t>(i % 5)) % (names.size() + 1);
        if (asker == k)
            continue;
        broadPhase.reaching(timeline, t, asker, query, keep);
        ASSERT_EQ(keep[k], 1) << "robot " << k << " culled at t = " << t << " (query " << i << ")";
        for (std::size_t r = 0; r < names.size(); ++r)
            culled += keep[r] ? 0 : 1;
        // Its box over t's bucket holds that point too.
        ASSERT_TRUE(broadPhase.bounds(timeline, k, SweptBroadPhase::bucketOf(t)).contains(point));
    }
    // The test would notice a broad phase that keeps everything.
    EXPECT_GT(culled, 4000);
    // No bound outside the buckets: every robot is kept.
    query.clear();
    query.spheres.emplace_back(Eigen::Vector3d::Constant(99.0), Eigen::Vector3d::Constant(99.1));
    query.all = query.spheres.front();
    broadPhase.reaching(timeline, -1.0, 0, query, keep);
    EXPECT_EQ(std::count(keep.begin(), keep.end(), 1), static_cast<long>(names.size() - 1));
}

TEST(SweptBroadPhase, CulledQueriesAnswerAsUnculledOnesThroughTimelineEdits)
{
    // Seven robots on a ring-less row, random motions; between rounds of queries one robot's
    // trajectory is rolled back and replaced, a part is picked and placed, so that the boxes of
    // single robots are recomputed while the others are kept. Every query is answered with and
    // without culling: the same collision answer, the same colliding pairs, the same distances.
    std::mt19937 rng(23);
    Scene scene;
    std::vector<std::shared_ptr<const RobotModel>> models;
    for (int r = 0; r < 7; ++r)
    {
        models.push_back(robotModel(r % 3 == 1 ? "iiwa_mobile" : "mobile_manipulator"));
        scene.addRobot(RobotInstance("r" + std::to_string(r), models.back(), at(1.3 * r, 0.3 * (r % 2), 0)),
                       models.back()->home());
    }
    scene.addStatic("post", {boxShape(0.2, 0.2, 1.0)}, at(2.0, 1.0, 0.5));
    const std::size_t brick = scene.addPart("brick", {boxShape(0.3, 0.15, 0.1)}, at(4.0, 1.2, 0.05));
    for (std::size_t r = 0; r < scene.numRobots(); ++r)
        appendRandomMotion(scene.timeline(), r, *models[r], rng, 6, 0.9, 0.7);

    int differentCulls = 0, hits = 0, queries = 0;
    for (int round = 0; round < 6; ++round)
    {
        const std::size_t edited = static_cast<std::size_t>(round) % scene.numRobots();
        Timeline &timeline = scene.timeline();
        if (round % 2 == 1)
        {
            // Replace the edited robot's last motion (rollback, then a new one).
            const TimelineCheckpoint before = timeline.checkpoint();
            appendRandomMotion(timeline, edited, *models[edited], rng, 3, 0.7, 0.7);
            for (int i = 0; i < 200; ++i)
                scene.sweptBounds(edited, std::uniform_real_distribution<double>(0.0, 8.0)(rng));
            timeline.rollback(before);
            appendRandomMotion(timeline, edited, *models[edited], rng, 3, 0.8, 0.7);
        }
        else
        {
            const double t = std::max(timeline.partPlannedUntil(brick), 0.5 + round);
            timeline.attachPart(brick, t, edited, at(0.0, 0.0, 0.12));
            timeline.releasePart(brick, t + 1.5);
        }
        for (int k = 0; k < 600; ++k, ++queries)
        {
            const std::size_t r = std::uniform_int_distribution<std::size_t>(0, scene.numRobots() - 1)(rng);
            const Eigen::VectorXd q = randomConfiguration(*models[r], rng, models[r]->home(), 0.8);
            const double t = std::uniform_real_distribution<double>(0.0, 9.0)(rng);
            const double margin = k % 3 == 0 ? 0.0 : 0.04 * (k % 3);
            scene.setProximityCulling(true);
            const bool culled = scene.robotInCollisionAt(r, q, t, margin);
            differentCulls += scene.lastCulledCount() > 0 ? 1 : 0;
            const auto culledPairs = scene.robotCollisionsAt(r, q, t, margin);
            std::vector<std::size_t> near;
            auto culledDistances = scene.robotDistancesAt(r, q, t, 0.1, &near);
            scene.setProximityCulling(false);
            const bool full = scene.robotInCollisionAt(r, q, t, margin);
            const auto fullPairs = scene.robotCollisionsAt(r, q, t, margin);
            auto fullDistances = scene.robotDistancesAt(r, q, t, 0.1);
            ASSERT_EQ(culled, full) << "round " << round << " query " << k;
            ASSERT_EQ(culledPairs.size(), fullPairs.size()) << "round " << round << " query " << k;
            ASSERT_EQ(culledDistances.size(), fullDistances.size()) << "round " << round << " query " << k;
            const auto order = [](const DistanceResult &a, const DistanceResult &b) {
                return a.bodyB.value != b.bodyB.value ? a.bodyB.value < b.bodyB.value : a.bodyA.value < b.bodyA.value;
            };
            std::sort(culledDistances.begin(), culledDistances.end(), order);
            std::sort(fullDistances.begin(), fullDistances.end(), order);
            for (std::size_t i = 0; i < fullDistances.size(); ++i)
            {
                ASSERT_EQ(culledDistances[i].bodyB, fullDistances[i].bodyB);
                ASSERT_EQ(culledDistances[i].distance, fullDistances[i].distance);
                // Whatever comes within the threshold moves with a kept robot or not at all.
                const int mover = scene.bodyMover(fullDistances[i].bodyB);
                if (mover >= 0 && mover != static_cast<int>(r))
                {
                    ASSERT_NE(std::find(near.begin(), near.end(), static_cast<std::size_t>(mover)), near.end());
                }
            }
            hits += full ? 1 : 0;
        }
    }
    // Both answers occur and the culling left robots out in most queries.
    EXPECT_GT(hits, queries / 20);
    EXPECT_LT(hits, queries - queries / 20);
    EXPECT_GT(differentCulls, queries / 2);
}

TEST(SweptBroadPhase, ABoxFollowsItsRobotsChangesOnly)
{
    // After edits of single robots (appends, a rollback, a pick and a place), the cached boxes
    // are those of a broad phase built afresh on the same timeline, for every robot and bucket.
    std::mt19937 rng(3);
    auto model = robotModel("mobile_manipulator");
    Timeline timeline;
    SweptBroadPhase cached;
    std::vector<RobotInstance> instances;
    instances.reserve(4);
    for (int r = 0; r < 4; ++r)
    {
        instances.emplace_back("r" + std::to_string(r), model, at(1.5 * r, 0, 0));
        timeline.addRobot(instances.back().name(), model->home());
        cached.addRobot(instances.back(), model->endEffectors().front());
    }
    const std::size_t part = timeline.addPart("brick", at(1, 1, 0.05));
    cached.addPart(0.2);
    const auto compareWithFresh = [&](const char *when) {
        SweptBroadPhase fresh;
        for (const RobotInstance &instance : instances)
            fresh.addRobot(instance, model->endEffectors().front());
        fresh.addPart(0.2);
        for (std::size_t r = 0; r < instances.size(); ++r)
            for (long k = 0; k < 80; ++k)
            {
                const Eigen::AlignedBox3d &a = cached.bounds(timeline, r, k);
                const Eigen::AlignedBox3d &b = fresh.bounds(timeline, r, k);
                ASSERT_TRUE(a.min() == b.min() && a.max() == b.max()) << when << ": robot " << r << " bucket " << k;
            }
    };
    for (std::size_t r = 0; r < instances.size(); ++r)
        appendRandomMotion(timeline, r, *model, rng, 4, 0.6, 0.5);
    compareWithFresh("after the first motions");
    const TimelineCheckpoint checkpoint = timeline.checkpoint();
    appendRandomMotion(timeline, 2, *model, rng, 3, 0.5, 0.5);
    compareWithFresh("after an append");
    timeline.rollback(checkpoint);
    compareWithFresh("after a rollback");
    timeline.attachPart(part, 2.0, 1, at(0, 0, 0.1));
    compareWithFresh("after a pick");
    timeline.placePart(part, 3.0, at(2, 1, 0.05));
    compareWithFresh("after a place");
    timeline.rollback(checkpoint);
    compareWithFresh("after rolling back the pick");
}
