// SPDX-License-Identifier: BSD-3-Clause
// The broad phase must not change any answer: a random world (seeded) queried with and without it.
#include <stamp/scene/CollisionWorld.h>

#include <gtest/gtest.h>

#include <tuple>

#include <algorithm>
#include <random>
#include <set>
#include <utility>

using namespace stamp::scene;

namespace
{
    Eigen::Isometry3d randomPose(std::mt19937 &rng, double extent)
    {
        std::uniform_real_distribution<double> pos(-extent, extent);
        std::normal_distribution<double> n(0.0, 1.0);
        Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
        q.normalize();
        Eigen::Isometry3d X(q);
        X.translation() = Eigen::Vector3d(pos(rng), pos(rng), 0.5 * pos(rng));
        return X;
    }

    PlacedShape randomShape(std::mt19937 &rng)
    {
        std::uniform_real_distribution<double> size(0.05, 0.6);
        PlacedShape s;
        switch (std::uniform_int_distribution<int>(0, 3)(rng))
        {
            case 0:
                s.shape.type = Shape::Type::Box;
                s.shape.size = Eigen::Vector3d(size(rng), size(rng), size(rng));
                break;
            case 1:
                s.shape.type = Shape::Type::Sphere;
                s.shape.radius = 0.5 * size(rng);
                break;
            case 2:
                s.shape.type = Shape::Type::Capsule;
                s.shape.radius = 0.3 * size(rng);
                s.shape.length = size(rng);
                break;
            default:
                s.shape.type = Shape::Type::Cylinder;
                s.shape.radius = 0.4 * size(rng);
                s.shape.length = size(rng);
                break;
        }
        return s;
    }

    std::set<std::pair<std::uint32_t, std::uint32_t>> asSet(const std::vector<CollisionPair> &pairs)
    {
        std::set<std::pair<std::uint32_t, std::uint32_t>> s;
        for (const CollisionPair &p : pairs)
            s.emplace(p.a.value, p.b.value);
        return s;
    }
}  // namespace

TEST(CollisionBroadPhase, SameAnswersAsBruteForceOnRandomWorld)
{
    std::mt19937 rng(20240611);
    CollisionWorld world;
    const double extent = 2.5;  // dense enough for many contacts and near misses

    const GroupId env = world.addGroup("env", BodyKind::Static);
    for (int i = 0; i < 10; ++i)
        world.addBody(env, "s" + std::to_string(i), {randomShape(rng)}, randomPose(rng, extent));
    std::vector<BodyId> parts;
    for (int i = 0; i < 60; ++i)
    {
        const GroupId g = world.addGroup("part" + std::to_string(i), BodyKind::Part);
        parts.push_back(world.addBody(g, "p", {randomShape(rng)}, randomPose(rng, extent)));
    }
    std::vector<GroupId> robots;
    for (int r = 0; r < 4; ++r)
    {
        const GroupId g = world.addGroup("robot" + std::to_string(r), BodyKind::RobotLink);
        robots.push_back(g);
        for (int l = 0; l < 6; ++l)
        {
            // Some links carry two shapes, as a link with a motor housing would.
            std::vector<PlacedShape> shapes{randomShape(rng)};
            if (l % 3 == 0)
            {
                PlacedShape extra = randomShape(rng);
                extra.X_parent_shape = randomPose(rng, 0.2);
                shapes.push_back(extra);
            }
            world.addBody(g, "l" + std::to_string(l), shapes, randomPose(rng, extent));
        }
        // Adjacent links excluded from self-collision.
        for (int l = 0; l + 1 < 6; ++l)
            world.setAllowedContacts(g, {{"l" + std::to_string(l), "l" + std::to_string(l + 1)}});
    }
    // A few allowances of each kind.
    world.setAllowedContact(world.groupBodies(robots[0])[5], world.bodyGroup(parts[0]));
    world.setAllowedContact(world.bodyGroup(parts[1]), env);
    world.setAllowedContact(world.groupBodies(robots[1])[2], parts[2]);
    world.setBodyEnabled(parts[3], false);

    int collisions = 0;
    int closestChecked = 0;  // closestBelow calls that left pairs out
    for (int round = 0; round < 40; ++round)
    {
        // Robots move every round; a few parts move too (carried parts).
        for (GroupId g : robots)
            for (BodyId b : world.groupBodies(g))
                world.setBodyPose(b, randomPose(rng, extent));
        for (int k = 0; k < 3; ++k)
            world.setBodyPose(parts[std::uniform_int_distribution<std::size_t>(0, parts.size() - 1)(rng)],
                              randomPose(rng, extent));

        std::vector<GroupId> queried = robots;
        queried.push_back(world.bodyGroup(parts[round % parts.size()]));
        // A robot with a part and another robot, as one query.
        const std::vector<GroupId> joint{robots[round % robots.size()],
                                         world.bodyGroup(parts[(round + 7) % parts.size()]),
                                         robots[(round + 1) % robots.size()]};
        for (double margin : {0.0, 0.05})
        {
            world.setUseBroadPhase(true);
            const auto fastPairs = asSet(world.collidingPairs(joint, margin));
            const bool fastAny = world.inCollision(joint, margin);
            const DistanceResult fastMin = world.minDistance(joint);
            world.setUseBroadPhase(false);
            ASSERT_EQ(fastPairs, asSet(world.collidingPairs(joint, margin))) << "round " << round;
            ASSERT_EQ(fastAny, world.inCollision(joint, margin));
            EXPECT_DOUBLE_EQ(fastMin.distance, world.minDistance(joint).distance);
        }
        for (GroupId g : queried)
        {
            for (double margin : {0.0, 0.05})
            {
                world.setUseBroadPhase(true);
                const bool fast = world.inCollision(g, margin);
                const auto fastPairs = asSet(world.collidingPairs(g, margin));
                world.setUseBroadPhase(false);
                const bool slow = world.inCollision(g, margin);
                const auto slowPairs = asSet(world.collidingPairs(g, margin));
                ASSERT_EQ(fast, slow) << "round " << round << " group " << world.groupName(g);
                ASSERT_EQ(fastPairs, slowPairs) << "round " << round << " group " << world.groupName(g);
                collisions += fast ? 1 : 0;
            }

            world.setUseBroadPhase(true);
            const DistanceResult fast = world.minDistance(g);
            const DistanceResult fastCapped = world.minDistance(g, 0.1);
            auto fastBelow = world.distancesBelow(g, 0.2);
            world.setUseBroadPhase(false);
            const DistanceResult slow = world.minDistance(g);
            const DistanceResult slowCapped = world.minDistance(g, 0.1);
            auto slowBelow = world.distancesBelow(g, 0.2);

            ASSERT_EQ(fast.found(), slow.found());  // not found only for the disabled part
            EXPECT_DOUBLE_EQ(fast.distance, slow.distance) << "round " << round;
            EXPECT_EQ(fast.bodyA, slow.bodyA);
            EXPECT_EQ(fast.bodyB, slow.bodyB);
            EXPECT_EQ(fastCapped.found(), slowCapped.found());
            if (slowCapped.found())
            {
                EXPECT_DOUBLE_EQ(fastCapped.distance, slowCapped.distance);
            }

            auto key = [](const DistanceResult &d) { return std::make_pair(d.bodyA.value, d.bodyB.value); };
            auto byKey = [&](const DistanceResult &x, const DistanceResult &y) { return key(x) < key(y); };
            std::sort(fastBelow.begin(), fastBelow.end(), byKey);
            std::sort(slowBelow.begin(), slowBelow.end(), byKey);
            ASSERT_EQ(fastBelow.size(), slowBelow.size()) << "round " << round;
            for (std::size_t i = 0; i < fastBelow.size(); ++i)
            {
                EXPECT_EQ(key(fastBelow[i]), key(slowBelow[i]));
                EXPECT_DOUBLE_EQ(fastBelow[i].distance, slowBelow[i].distance);
            }

            // closestBelow: exactly the first count of distancesBelow in (distance, ids) order,
            // witness points included (it skips only shape pairs that cannot be among them).
            world.setUseBroadPhase(true);
            auto all = world.distancesBelow(g, 0.2);
            std::sort(all.begin(), all.end(), [](const DistanceResult &x, const DistanceResult &y) {
                return std::make_tuple(x.distance, x.bodyA.value, x.bodyB.value) <
                       std::make_tuple(y.distance, y.bodyA.value, y.bodyB.value);
            });
            for (const std::size_t count : {std::size_t{1}, std::size_t{2}, std::size_t{4}, std::size_t{100}})
            {
                const auto closest = world.closestBelow(g, 0.2, count);
                ASSERT_EQ(closest.size(), std::min(count, all.size())) << "round " << round;
                for (std::size_t i = 0; i < closest.size(); ++i)
                {
                    EXPECT_EQ(key(closest[i]), key(all[i])) << "round " << round << " count " << count;
                    EXPECT_EQ(closest[i].distance, all[i].distance);
                    EXPECT_TRUE(closest[i].pointA == all[i].pointA && closest[i].normal == all[i].normal);
                }
                closestChecked += closest.size() < all.size() ? 1 : 0;
            }
        }
    }
    // The world must actually exercise both outcomes.
    EXPECT_GT(collisions, 10);
    EXPECT_GT(closestChecked, 20);
    EXPECT_LT(collisions, 40 * 5 * 2);
}
