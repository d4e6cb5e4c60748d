// SPDX-License-Identifier: BSD-3-Clause
#include <stamp/scene/CollisionWorld.h>

#include "FclGeometry.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

namespace stamp::scene
{
    namespace
    {
        constexpr double kInf = std::numeric_limits<double>::infinity();
        // Below this separation of the witness points the direction between them is noise and
        // the normal is taken from another source (contact normal or the shapes' centres).
        constexpr double kDegenerate = 1e-9;

        /** FCL's CollisionObject recomputes its world AABB from the bounding sphere for rotated
            geometry; this subclass lets us store a tight box instead (the broad-phase trees and
            our pruning read it through getAABB()). */
        class ShapeObject : public fcl::CollisionObjectd
        {
        public:
            explicit ShapeObject(const std::shared_ptr<fcl::CollisionGeometryd> &geometry)
              : fcl::CollisionObjectd(geometry)
            {
            }
            void setAabb(const fcl::AABBd &box) { aabb = box; }
        };

        std::uint64_t pairKey(std::uint32_t a, std::uint32_t b)
        {
            if (a > b)
                std::swap(a, b);
            return (static_cast<std::uint64_t>(a) << 32) | b;
        }

        std::uint64_t orderedKey(std::uint32_t a, std::uint32_t b)
        {
            return (static_cast<std::uint64_t>(a) << 32) | b;
        }

        fcl::AABBd inflated(const fcl::AABBd &box, double margin)
        {
            const fcl::Vector3d m = fcl::Vector3d::Constant(margin);
            return fcl::AABBd(box.min_ - m, box.max_ + m);
        }

        bool overlaps(const fcl::AABBd &a, const fcl::AABBd &b, double margin)
        {
            return (a.min_.array() <= b.max_.array() + margin).all() &&
                   (b.min_.array() <= a.max_.array() + margin).all();
        }

        /** Whether a pair whose AABBs are `lowerBound` apart cannot beat the best signed distance
            so far. Overlapping boxes (bound 0) can always hide a deeper penetration. */
        bool cannotBeat(double lowerBound, double best)
        {
            return lowerBound > 0.0 && lowerBound >= best;
        }

        /** Lower bound of the distance between anything inside the two boxes. */
        double aabbDistance(const fcl::AABBd &a, const fcl::AABBd &b)
        {
            const Eigen::Vector3d gap =
                (a.min_ - b.max_).cwiseMax(b.min_ - a.max_).cwiseMax(Eigen::Vector3d::Zero());
            return gap.norm();
        }

        /** Closest points of segments [p1, q1] and [p2, q2] (Ericson, Real-Time Collision
            Detection, 5.1.9). */
        void closestSegmentPoints(const Eigen::Vector3d &p1, const Eigen::Vector3d &q1, const Eigen::Vector3d &p2,
                                  const Eigen::Vector3d &q2, Eigen::Vector3d &c1, Eigen::Vector3d &c2)
        {
            constexpr double eps = 1e-18;
            const Eigen::Vector3d d1 = q1 - p1;
            const Eigen::Vector3d d2 = q2 - p2;
            const Eigen::Vector3d r = p1 - p2;
            const double a = d1.squaredNorm();
            const double e = d2.squaredNorm();
            const double f = d2.dot(r);
            double s = 0.0;
            double t = 0.0;
            if (a <= eps && e <= eps)
            {
            }
            else if (a <= eps)
            {
                t = std::clamp(f / e, 0.0, 1.0);
            }
            else
            {
                const double c = d1.dot(r);
                if (e <= eps)
                {
                    s = std::clamp(-c / a, 0.0, 1.0);
                }
                else
                {
                    const double b = d1.dot(d2);
                    const double denom = a * e - b * b;
                    // Parallel segments: any s works, the clamping of t below fixes the pair.
                    s = denom > eps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
                    t = (b * s + f) / e;
                    if (t < 0.0)
                    {
                        t = 0.0;
                        s = std::clamp(-c / a, 0.0, 1.0);
                    }
                    else if (t > 1.0)
                    {
                        t = 1.0;
                        s = std::clamp((b - c) / a, 0.0, 1.0);
                    }
                }
            }
            c1 = p1 + s * d1;
            c2 = p2 + t * d2;
        }

        struct PairDistance
        {
            double distance{kInf};
            Eigen::Vector3d pointA{Eigen::Vector3d::Zero()};
            Eigen::Vector3d pointB{Eigen::Vector3d::Zero()};
            Eigen::Vector3d normal{Eigen::Vector3d::UnitZ()};
        };
    }  // namespace

    struct CollisionWorld::Impl
    {
        struct ShapeEntry
        {
            std::unique_ptr<ShapeObject> object;
            Shape shape;
            Eigen::Isometry3d X_body_shape{Eigen::Isometry3d::Identity()};
            BodyId body;
            bool moving{false};  // which tree: robot links (true) or static + parts (false)
            mutable bool dirty{false};  // moved since the tree last saw it (cleared by queries)
            // Spheres and capsules are swept segments: their distance is computed exactly here
            // (cheaper than GJK/EPA, and EPA on curved surfaces only converges to a tolerance).
            bool sweptSphere{false};
            Eigen::Vector3d segmentA{Eigen::Vector3d::Zero()};
            Eigen::Vector3d segmentB{Eigen::Vector3d::Zero()};
        };

        struct Body
        {
            std::string name;
            GroupId group;
            Eigen::Isometry3d X_world_body{Eigen::Isometry3d::Identity()};
            std::vector<PlacedShape> shapes;
            std::vector<std::uint32_t> shapeIndices;
            bool enabled{true};
        };

        struct Group
        {
            std::string name;
            BodyKind kind{BodyKind::Static};
            std::vector<BodyId> bodies;
            bool selfCollision{false};
        };

        struct Tree
        {
            fcl::DynamicAABBTreeCollisionManagerd manager;
            std::vector<fcl::CollisionObjectd *> dirty;
            std::size_t size{0};
            bool needsSetup{false};
        };

        std::vector<ShapeEntry> shapes;
        std::vector<Body> bodies;
        std::vector<Group> groups;
        std::unordered_map<std::string, std::uint32_t> groupByName;
        detail::MeshCache meshes;
        // Trees are refreshed lazily by queries, hence mutable.
        mutable Tree fixedTree;
        mutable Tree movingTree;
        std::unordered_set<std::uint64_t> allowedBodies;     // pairKey(body, body)
        std::unordered_set<std::uint64_t> allowedBodyGroup;  // orderedKey(body, group)
        std::unordered_set<std::uint64_t> allowedGroups;     // pairKey(group, group)
        bool broadPhase{true};

        // ---- helpers ---------------------------------------------------------------------------

        const Body &body(BodyId id) const
        {
            if (id.value >= bodies.size())
                throw std::out_of_range("CollisionWorld: body id " + std::to_string(id.value) + " out of range");
            return bodies[id.value];
        }
        Body &body(BodyId id)
        {
            return const_cast<Body &>(static_cast<const Impl *>(this)->body(id));
        }
        const Group &group(GroupId id) const
        {
            if (id.value >= groups.size())
                throw std::out_of_range("CollisionWorld: group id " + std::to_string(id.value) + " out of range");
            return groups[id.value];
        }
        Group &group(GroupId id)
        {
            return const_cast<Group &>(static_cast<const Impl *>(this)->group(id));
        }

        void placeShape(ShapeEntry &entry, const Eigen::Isometry3d &X_world_body)
        {
            const Eigen::Isometry3d X_world_shape = X_world_body * entry.X_body_shape;
            entry.object->setTransform(X_world_shape);
            entry.object->setAabb(
                detail::tightAabb(entry.shape, *entry.object->collisionGeometry(), X_world_shape));
            if (entry.sweptSphere)
            {
                const Eigen::Vector3d halfAxis = X_world_shape.linear().col(2) * (0.5 * entry.shape.length);
                entry.segmentA = X_world_shape.translation() - halfAxis;
                entry.segmentB = X_world_shape.translation() + halfAxis;
            }
            if (!entry.dirty)
            {
                entry.dirty = true;
                (entry.moving ? movingTree : fixedTree).dirty.push_back(entry.object.get());
            }
        }

        void syncTree(Tree &tree) const
        {
            if (!tree.dirty.empty())
            {
                // Refitting the whole tree is cheaper than re-inserting most leaves one by one
                // (robot links all move between queries); a few moved parts are re-inserted.
                if (4 * tree.dirty.size() > tree.size)
                    tree.manager.update();
                else
                    tree.manager.update(tree.dirty);
                for (fcl::CollisionObjectd *object : tree.dirty)
                    shapes[reinterpret_cast<std::uintptr_t>(object->getUserData())].dirty = false;
                tree.dirty.clear();
                tree.needsSetup = false;
            }
            if (tree.needsSetup)
            {
                tree.manager.setup();
                tree.needsSetup = false;
            }
        }

        void sync() const
        {
            syncTree(fixedTree);
            syncTree(movingTree);
        }

        bool allowed(BodyId a, BodyId b) const
        {
            if (allowedBodies.empty() && allowedBodyGroup.empty() && allowedGroups.empty())
                return false;
            const std::uint32_t ga = bodies[a.value].group.value;
            const std::uint32_t gb = bodies[b.value].group.value;
            return allowedBodies.count(pairKey(a.value, b.value)) != 0 ||
                   allowedBodyGroup.count(orderedKey(a.value, gb)) != 0 ||
                   allowedBodyGroup.count(orderedKey(b.value, ga)) != 0 ||
                   allowedGroups.count(pairKey(ga, gb)) != 0;
        }

        /** Whether the pair (query shape's body, other shape's body) takes part in a query of the
            query body's group against other groups. */
        bool relevantOther(const ShapeEntry &query, const ShapeEntry &other) const
        {
            const Body &qb = bodies[query.body.value];
            const Body &ob = bodies[other.body.value];
            return ob.enabled && ob.group != qb.group && !allowed(query.body, other.body);
        }

        // ---- narrow phase ----------------------------------------------------------------------

        static Eigen::Vector3d fallbackNormal(const ShapeEntry &a, const ShapeEntry &b)
        {
            // Witness points coincide (touching): the direction between the shapes' centres is
            // the best continuous guess for "from B towards A".
            const Eigen::Vector3d d = a.object->getAABB().center() - b.object->getAABB().center();
            const double n = d.norm();
            return n > kDegenerate ? Eigen::Vector3d(d / n) : Eigen::Vector3d::UnitZ();
        }

        /** Penetration from FCL's collision contacts, for pairs where EPA is unavailable
            (meshes) or failed. */
        static bool contactPenetration(const ShapeEntry &a, const ShapeEntry &b, PairDistance &out)
        {
            fcl::CollisionRequestd request(100, true);
            fcl::CollisionResultd result;
            fcl::collide(a.object.get(), b.object.get(), request, result);
            if (!result.isCollision())
                return false;
            double depth = -1.0;
            fcl::Contactd deepest;
            for (std::size_t i = 0; i < result.numContacts(); ++i)
            {
                const fcl::Contactd &c = result.getContact(i);
                if (c.penetration_depth > depth)
                {
                    depth = c.penetration_depth;
                    deepest = c;
                }
            }
            depth = std::max(depth, 0.0);
            // FCL's contact normal points from o1 (A) to o2 (B); ours points from B to A.
            Eigen::Vector3d n = -deepest.normal;
            if (!(n.norm() > 0.5))
                n = fallbackNormal(a, b);
            n.normalize();
            out.distance = -depth;
            out.normal = n;
            // Contact positions are not surface points; spread the witnesses along the normal so
            // that distance == normal . (pointA - pointB) still holds.
            out.pointA = deepest.pos - 0.5 * depth * n;
            out.pointB = deepest.pos + 0.5 * depth * n;
            return true;
        }

        static PairDistance distanceBetween(const ShapeEntry &a, const ShapeEntry &b)
        {
            PairDistance out;
            if (a.sweptSphere && b.sweptSphere)
            {
                Eigen::Vector3d ca, cb;
                closestSegmentPoints(a.segmentA, a.segmentB, b.segmentA, b.segmentB, ca, cb);
                const Eigen::Vector3d d = ca - cb;
                const double axisDistance = d.norm();
                if (axisDistance > kDegenerate)
                {
                    out.normal = d / axisDistance;
                    out.distance = axisDistance - a.shape.radius - b.shape.radius;
                    out.pointA = ca - a.shape.radius * out.normal;
                    out.pointB = cb + b.shape.radius * out.normal;
                    return out;
                }
                // Axes intersect: the direction is undefined here, let EPA decide below.
            }

            fcl::DistanceRequestd request(true, false);
            fcl::DistanceResultd result;
            fcl::distance(a.object.get(), b.object.get(), request, result);
            if (result.min_distance >= 0.0)
            {
                out.distance = result.min_distance;
                out.pointA = result.nearest_points[0];
                out.pointB = result.nearest_points[1];
                const Eigen::Vector3d d = out.pointA - out.pointB;
                const double n = d.norm();
                out.normal = n > kDegenerate ? Eigen::Vector3d(d / n) : fallbackNormal(a, b);
                return out;
            }

            // In collision. For convex primitives, libccd's GJK + EPA gives the exact
            // penetration depth with points on both surfaces; FCL's meshes only have a
            // contact-based estimate, which we compute directly to also get its normal.
            const bool primitives = a.object->getObjectType() == fcl::OT_GEOM && b.object->getObjectType() == fcl::OT_GEOM;
            if (primitives)
            {
                try
                {
                    fcl::DistanceRequestd signedRequest(true, true);
                    fcl::DistanceResultd signedResult;
                    fcl::distance(a.object.get(), b.object.get(), signedRequest, signedResult);
                    const Eigen::Vector3d d = signedResult.nearest_points[1] - signedResult.nearest_points[0];
                    const double n = d.norm();
                    if (signedResult.min_distance <= 0.0 && n > kDegenerate)
                    {
                        out.distance = signedResult.min_distance;
                        out.pointA = signedResult.nearest_points[0];
                        out.pointB = signedResult.nearest_points[1];
                        // Penetrating: pointA lies inside B and pointB inside A, so the
                        // direction from B towards A is pointB - pointA (and distance ==
                        // normal . (pointA - pointB) is negative, as it must be).
                        out.normal = d / n;
                        return out;
                    }
                }
                catch (const std::exception &)
                {
                    // libccd's EPA throws on degenerate configurations (e.g. exactly touching
                    // faces); the contact-based estimate below still works there.
                }
            }
            if (contactPenetration(a, b, out))
                return out;
            // Reported colliding by distance but not by collide: treat as touching.
            out.distance = 0.0;
            out.pointA = out.pointB = 0.5 * (a.object->getAABB().center() + b.object->getAABB().center());
            out.normal = fallbackNormal(a, b);
            return out;
        }

        static bool collideBetween(const ShapeEntry &a, const ShapeEntry &b, double margin)
        {
            if (a.sweptSphere && b.sweptSphere)
            {
                Eigen::Vector3d ca, cb;
                closestSegmentPoints(a.segmentA, a.segmentB, b.segmentA, b.segmentB, ca, cb);
                return (ca - cb).norm() - a.shape.radius - b.shape.radius < margin;
            }
            fcl::CollisionRequestd request(1, false);
            fcl::CollisionResultd result;
            fcl::collide(a.object.get(), b.object.get(), request, result);
            if (result.isCollision())
                return true;
            if (margin <= 0.0)
                return false;
            fcl::DistanceRequestd distanceRequest(false, false);
            fcl::DistanceResultd distanceResult;
            fcl::distance(a.object.get(), b.object.get(), distanceRequest, distanceResult);
            return distanceResult.min_distance < margin;
        }

        // ---- traversal -------------------------------------------------------------------------

        /** Calls visit(other) for every shape whose AABB overlaps the query shape's AABB grown by
            `grow` (every shape at all without the broad phase); visit returns true to stop.
            Returns true if stopped. */
        template <class Visit>
        bool forEachOverlapping(const ShapeEntry &query, double grow, Visit &&visit) const
        {
            if (!broadPhase)
            {
                for (const ShapeEntry &other : shapes)
                    if (&other != &query && visit(other))
                        return true;
                return false;
            }
            struct Data
            {
                const Impl *world;
                const ShapeEntry *query;
                Visit *visit;
                bool stopped;
            } data{this, &query, &visit, false};
            auto callback = [](fcl::CollisionObjectd *o1, fcl::CollisionObjectd *o2, void *raw) -> bool {
                auto &d = *static_cast<Data *>(raw);
                fcl::CollisionObjectd *other = o1 == d.query->object.get() ? o2 : o1;
                const ShapeEntry &entry = d.world->shapes[reinterpret_cast<std::uintptr_t>(other->getUserData())];
                if (&entry == d.query)
                    return false;
                d.stopped = (*d.visit)(entry);
                return d.stopped;
            };
            // The trees read the query's AABB; grow it for the margin, then restore it.
            const fcl::AABBd original = query.object->getAABB();
            if (grow > 0.0)
                query.object->setAabb(inflated(original, grow));
            fixedTree.manager.collide(query.object.get(), &data, callback);
            if (!data.stopped)
                movingTree.manager.collide(query.object.get(), &data, callback);
            query.object->setAabb(original);
            return data.stopped;
        }

        /** Nearest-first traversal for distance: visit(other) is called for shapes whose AABB
            distance is below the current bound returned by bound(). */
        template <class Visit, class Bound>
        void forEachNear(const ShapeEntry &query, Visit &&visit, Bound &&bound) const
        {
            if (!broadPhase)
            {
                for (const ShapeEntry &other : shapes)
                    if (&other != &query)
                        visit(other);
                return;
            }
            struct Data
            {
                const Impl *world;
                const ShapeEntry *query;
                Visit *visit;
                Bound *bound;
            } data{this, &query, &visit, &bound};
            auto callback = [](fcl::CollisionObjectd *o1, fcl::CollisionObjectd *o2, void *raw, double &dist) -> bool {
                auto &d = *static_cast<Data *>(raw);
                fcl::CollisionObjectd *other = o1 == d.query->object.get() ? o2 : o1;
                const ShapeEntry &entry = d.world->shapes[reinterpret_cast<std::uintptr_t>(other->getUserData())];
                if (&entry != d.query)
                    (*d.visit)(entry);
                // The tree descends into nodes whose AABB distance is strictly below `dist`;
                // AABB distances of overlapping boxes are 0, so keep the bound positive or a
                // first penetration would hide deeper ones.
                dist = std::max((*d.bound)(), 1e-9);
                return false;
            };
            fixedTree.manager.distance(query.object.get(), &data, callback);
            movingTree.manager.distance(query.object.get(), &data, callback);
        }

        // ---- queries ---------------------------------------------------------------------------

        /** Core of all collision queries over a set of query bodies. Collects up to maxPairs
            pairs (0 = only answer yes/no). */
        bool collisionQuery(const std::vector<BodyId> &queryBodies, bool withSelf, double margin,
                            std::vector<CollisionPair> *pairs, std::size_t maxPairs) const
        {
            if (!std::isfinite(margin) || margin < 0.0)
                throw std::invalid_argument("CollisionWorld: margin must be finite and >= 0");
            sync();
            std::unordered_set<std::uint64_t> seen;
            bool any = false;
            auto record = [&](BodyId a, BodyId b) {
                any = true;
                if (pairs == nullptr)
                    return true;
                if (seen.insert(orderedKey(a.value, b.value)).second)
                    pairs->push_back({a, b});
                return pairs->size() >= maxPairs;
            };
            for (BodyId bid : queryBodies)
            {
                const Body &qb = bodies[bid.value];
                if (!qb.enabled)
                    continue;
                for (std::uint32_t si : qb.shapeIndices)
                {
                    const ShapeEntry &q = shapes[si];
                    const bool stopped = forEachOverlapping(q, margin, [&](const ShapeEntry &other) {
                        if (!relevantOther(q, other))
                            return false;
                        if (pairs != nullptr && seen.count(orderedKey(bid.value, other.body.value)) != 0)
                            return false;
                        if (!collideBetween(q, other, margin))
                            return false;
                        return record(bid, other.body);
                    });
                    if (stopped)
                        return true;
                }
            }
            if (withSelf)
            {
                for (std::size_t i = 0; i < queryBodies.size(); ++i)
                {
                    const Body &bi = bodies[queryBodies[i].value];
                    if (!bi.enabled)
                        continue;
                    for (std::size_t j = i + 1; j < queryBodies.size(); ++j)
                    {
                        const Body &bj = bodies[queryBodies[j].value];
                        if (!bj.enabled || allowed(queryBodies[i], queryBodies[j]))
                            continue;
                        bool hit = false;
                        for (std::uint32_t si : bi.shapeIndices)
                        {
                            for (std::uint32_t sj : bj.shapeIndices)
                            {
                                const ShapeEntry &a = shapes[si];
                                const ShapeEntry &b = shapes[sj];
                                if (broadPhase && !overlaps(a.object->getAABB(), b.object->getAABB(), margin))
                                    continue;
                                if (collideBetween(a, b, margin))
                                {
                                    hit = true;
                                    break;
                                }
                            }
                            if (hit)
                                break;
                        }
                        if (hit && record(queryBodies[i], queryBodies[j]))
                            return true;
                    }
                }
            }
            return any;
        }

        static void keepMin(DistanceResult &best, const PairDistance &d, BodyId a, BodyId b)
        {
            if (d.distance < best.distance)
            {
                best.distance = d.distance;
                best.bodyA = a;
                best.bodyB = b;
                best.pointA = d.pointA;
                best.pointB = d.pointB;
                best.normal = d.normal;
            }
        }

        DistanceResult minDistanceQuery(const std::vector<BodyId> &queryBodies, bool withSelf, double maxDistance) const
        {
            if (std::isnan(maxDistance))
                throw std::invalid_argument("CollisionWorld: maxDistance is NaN");
            sync();
            DistanceResult best;
            best.distance = maxDistance;
            for (BodyId bid : queryBodies)
            {
                const Body &qb = bodies[bid.value];
                if (!qb.enabled)
                    continue;
                for (std::uint32_t si : qb.shapeIndices)
                {
                    const ShapeEntry &q = shapes[si];
                    forEachNear(
                        q,
                        [&](const ShapeEntry &other) {
                            if (!relevantOther(q, other))
                                return;
                            if (broadPhase &&
                                cannotBeat(aabbDistance(q.object->getAABB(), other.object->getAABB()), best.distance))
                                return;
                            keepMin(best, distanceBetween(q, other), bid, other.body);
                        },
                        [&]() { return best.distance; });
                }
            }
            if (withSelf)
            {
                for (std::size_t i = 0; i < queryBodies.size(); ++i)
                {
                    const Body &bi = bodies[queryBodies[i].value];
                    if (!bi.enabled)
                        continue;
                    for (std::size_t j = i + 1; j < queryBodies.size(); ++j)
                    {
                        const Body &bj = bodies[queryBodies[j].value];
                        if (!bj.enabled || allowed(queryBodies[i], queryBodies[j]))
                            continue;
                        for (std::uint32_t si : bi.shapeIndices)
                            for (std::uint32_t sj : bj.shapeIndices)
                            {
                                const ShapeEntry &a = shapes[si];
                                const ShapeEntry &b = shapes[sj];
                                if (broadPhase &&
                                    cannotBeat(aabbDistance(a.object->getAABB(), b.object->getAABB()), best.distance))
                                    continue;
                                keepMin(best, distanceBetween(a, b), queryBodies[i], queryBodies[j]);
                            }
                    }
                }
            }
            if (!best.found())
                best.distance = kInf;
            return best;
        }

        std::vector<DistanceResult> distancesBelowQuery(const std::vector<BodyId> &queryBodies, bool withSelf,
                                                        double threshold) const
        {
            if (!std::isfinite(threshold))
                throw std::invalid_argument("CollisionWorld: distance threshold must be finite");
            sync();
            std::vector<DistanceResult> results;
            std::unordered_map<std::uint64_t, std::size_t> index;  // orderedKey(a, b) -> result
            auto consider = [&](const ShapeEntry &a, const ShapeEntry &b, BodyId ba, BodyId bb) {
                const PairDistance d = distanceBetween(a, b);
                if (!(d.distance < threshold))
                    return;
                const auto [it, inserted] = index.emplace(orderedKey(ba.value, bb.value), results.size());
                if (inserted)
                    results.emplace_back();
                keepMin(results[it->second], d, ba, bb);
            };
            const double grow = std::max(threshold, 0.0);
            for (BodyId bid : queryBodies)
            {
                const Body &qb = bodies[bid.value];
                if (!qb.enabled)
                    continue;
                for (std::uint32_t si : qb.shapeIndices)
                {
                    const ShapeEntry &q = shapes[si];
                    forEachOverlapping(q, grow, [&](const ShapeEntry &other) {
                        if (relevantOther(q, other))
                            consider(q, other, bid, other.body);
                        return false;
                    });
                }
            }
            if (withSelf)
            {
                for (std::size_t i = 0; i < queryBodies.size(); ++i)
                {
                    const Body &bi = bodies[queryBodies[i].value];
                    if (!bi.enabled)
                        continue;
                    for (std::size_t j = i + 1; j < queryBodies.size(); ++j)
                    {
                        const Body &bj = bodies[queryBodies[j].value];
                        if (!bj.enabled || allowed(queryBodies[i], queryBodies[j]))
                            continue;
                        for (std::uint32_t si : bi.shapeIndices)
                            for (std::uint32_t sj : bj.shapeIndices)
                            {
                                const ShapeEntry &a = shapes[si];
                                const ShapeEntry &b = shapes[sj];
                                if (broadPhase && !overlaps(a.object->getAABB(), b.object->getAABB(), grow))
                                    continue;
                                consider(a, b, queryBodies[i], queryBodies[j]);
                            }
                    }
                }
            }
            return results;
        }
    };

    // ---- CollisionWorld ---------------------------------------------------------------------------

    CollisionWorld::CollisionWorld() : impl_(std::make_unique<Impl>())
    {
    }
    CollisionWorld::~CollisionWorld() = default;
    CollisionWorld::CollisionWorld(CollisionWorld &&) noexcept = default;
    CollisionWorld &CollisionWorld::operator=(CollisionWorld &&) noexcept = default;

    GroupId CollisionWorld::addGroup(const std::string &name, BodyKind kind)
    {
        if (name.empty())
            throw std::invalid_argument("CollisionWorld::addGroup: empty group name");
        if (impl_->groupByName.count(name) != 0)
            throw std::invalid_argument("CollisionWorld::addGroup: group '" + name + "' already exists");
        GroupId id{static_cast<std::uint32_t>(impl_->groups.size())};
        Impl::Group g;
        g.name = name;
        g.kind = kind;
        // Robots check their own links against each other by default (minus allowed pairs);
        // a static environment or a part never collides with itself.
        g.selfCollision = kind == BodyKind::RobotLink;
        impl_->groups.push_back(std::move(g));
        impl_->groupByName.emplace(name, id.value);
        return id;
    }

    BodyId CollisionWorld::addBody(GroupId groupId, const std::string &name, const std::vector<PlacedShape> &shapes,
                                   const Eigen::Isometry3d &X_world_body)
    {
        Impl::Group &g = impl_->group(groupId);
        const std::string where = g.name + "/" + name;
        if (name.empty())
            throw std::invalid_argument("CollisionWorld::addBody: empty body name in group '" + g.name + "'");
        if (findBody(groupId, name).valid())
            throw std::invalid_argument("CollisionWorld::addBody: body '" + where + "' already exists");
        if (shapes.empty())
            throw std::invalid_argument("CollisionWorld::addBody: body '" + where + "' has no shapes");
        for (const PlacedShape &s : shapes)
            detail::validateShape(s.shape, where);

        // Build all geometry first so that a failing mesh leaves the world unchanged.
        std::vector<std::shared_ptr<fcl::CollisionGeometryd>> geometries;
        for (const PlacedShape &s : shapes)
            geometries.push_back(detail::makeGeometry(s.shape, impl_->meshes));

        const BodyId id{static_cast<std::uint32_t>(impl_->bodies.size())};
        Impl::Body body;
        body.name = name;
        body.group = groupId;
        body.X_world_body = X_world_body;
        body.shapes = shapes;
        const bool moving = g.kind == BodyKind::RobotLink;
        Impl::Tree &tree = moving ? impl_->movingTree : impl_->fixedTree;
        for (std::size_t i = 0; i < shapes.size(); ++i)
        {
            Impl::ShapeEntry entry;
            entry.object = std::make_unique<ShapeObject>(geometries[i]);
            entry.shape = shapes[i].shape;
            entry.X_body_shape = shapes[i].X_parent_shape;
            entry.body = id;
            entry.moving = moving;
            entry.sweptSphere = shapes[i].shape.type == Shape::Type::Sphere || shapes[i].shape.type == Shape::Type::Capsule;
            const auto index = static_cast<std::uint32_t>(impl_->shapes.size());
            entry.object->setUserData(reinterpret_cast<void *>(static_cast<std::uintptr_t>(index)));
            // Marked dirty only while placing so that placeShape does not queue a tree update:
            // the object is registered with its final AABB right below.
            entry.dirty = true;
            impl_->placeShape(entry, X_world_body);
            entry.dirty = false;
            tree.manager.registerObject(entry.object.get());
            ++tree.size;
            tree.needsSetup = true;
            body.shapeIndices.push_back(index);
            impl_->shapes.push_back(std::move(entry));
        }
        impl_->bodies.push_back(std::move(body));
        g.bodies.push_back(id);
        return id;
    }

    std::size_t CollisionWorld::numBodies() const
    {
        return impl_->bodies.size();
    }
    std::size_t CollisionWorld::numGroups() const
    {
        return impl_->groups.size();
    }
    const std::string &CollisionWorld::bodyName(BodyId body) const
    {
        return impl_->body(body).name;
    }
    const std::string &CollisionWorld::groupName(GroupId group) const
    {
        return impl_->group(group).name;
    }
    BodyKind CollisionWorld::groupKind(GroupId group) const
    {
        return impl_->group(group).kind;
    }
    GroupId CollisionWorld::bodyGroup(BodyId body) const
    {
        return impl_->body(body).group;
    }
    const std::vector<BodyId> &CollisionWorld::groupBodies(GroupId group) const
    {
        return impl_->group(group).bodies;
    }
    const std::vector<PlacedShape> &CollisionWorld::bodyShapes(BodyId body) const
    {
        return impl_->body(body).shapes;
    }
    GroupId CollisionWorld::findGroup(const std::string &name) const
    {
        const auto it = impl_->groupByName.find(name);
        return it == impl_->groupByName.end() ? GroupId{} : GroupId{it->second};
    }
    BodyId CollisionWorld::findBody(GroupId group, const std::string &name) const
    {
        for (BodyId b : impl_->group(group).bodies)
            if (impl_->bodies[b.value].name == name)
                return b;
        return BodyId{};
    }

    void CollisionWorld::setBodyPose(BodyId bodyId, const Eigen::Isometry3d &X_world_body)
    {
        Impl::Body &body = impl_->body(bodyId);
        body.X_world_body = X_world_body;
        for (std::uint32_t si : body.shapeIndices)
            impl_->placeShape(impl_->shapes[si], X_world_body);
    }
    const Eigen::Isometry3d &CollisionWorld::bodyPose(BodyId body) const
    {
        return impl_->body(body).X_world_body;
    }
    void CollisionWorld::setGroupPoses(GroupId group, const std::vector<Eigen::Isometry3d> &X_world_bodies)
    {
        const Impl::Group &g = impl_->group(group);
        if (X_world_bodies.size() != g.bodies.size())
            throw std::invalid_argument("CollisionWorld::setGroupPoses: group '" + g.name + "' has " +
                                        std::to_string(g.bodies.size()) + " bodies, got " +
                                        std::to_string(X_world_bodies.size()) + " poses");
        for (std::size_t i = 0; i < g.bodies.size(); ++i)
            setBodyPose(g.bodies[i], X_world_bodies[i]);
    }

    void CollisionWorld::setBodyEnabled(BodyId body, bool enabled)
    {
        impl_->body(body).enabled = enabled;
    }
    bool CollisionWorld::bodyEnabled(BodyId body) const
    {
        return impl_->body(body).enabled;
    }
    void CollisionWorld::setGroupEnabled(GroupId group, bool enabled)
    {
        for (BodyId b : impl_->group(group).bodies)
            impl_->bodies[b.value].enabled = enabled;
    }
    void CollisionWorld::setSelfCollision(GroupId group, bool enabled)
    {
        impl_->group(group).selfCollision = enabled;
    }
    bool CollisionWorld::selfCollision(GroupId group) const
    {
        return impl_->group(group).selfCollision;
    }

    void CollisionWorld::setAllowedContact(BodyId a, BodyId b, bool allowed)
    {
        impl_->body(a);
        impl_->body(b);
        if (allowed)
            impl_->allowedBodies.insert(pairKey(a.value, b.value));
        else
            impl_->allowedBodies.erase(pairKey(a.value, b.value));
    }
    void CollisionWorld::setAllowedContact(BodyId body, GroupId group, bool allowed)
    {
        impl_->body(body);
        impl_->group(group);
        if (allowed)
            impl_->allowedBodyGroup.insert(orderedKey(body.value, group.value));
        else
            impl_->allowedBodyGroup.erase(orderedKey(body.value, group.value));
    }
    void CollisionWorld::setAllowedContact(GroupId a, GroupId b, bool allowed)
    {
        impl_->group(a);
        impl_->group(b);
        if (allowed)
            impl_->allowedGroups.insert(pairKey(a.value, b.value));
        else
            impl_->allowedGroups.erase(pairKey(a.value, b.value));
    }
    void CollisionWorld::setAllowedContacts(GroupId group,
                                            const std::vector<std::pair<std::string, std::string>> &bodyPairs,
                                            bool allowed)
    {
        std::vector<std::pair<BodyId, BodyId>> ids;
        for (const auto &[first, second] : bodyPairs)
        {
            const BodyId a = findBody(group, first);
            const BodyId b = findBody(group, second);
            if (!a.valid() || !b.valid())
                throw std::invalid_argument("CollisionWorld::setAllowedContacts: group '" + groupName(group) +
                                            "' has no body '" + (a.valid() ? second : first) + "'");
            ids.emplace_back(a, b);
        }
        for (const auto &[a, b] : ids)
            setAllowedContact(a, b, allowed);
    }
    bool CollisionWorld::isContactAllowed(BodyId a, BodyId b) const
    {
        impl_->body(a);
        impl_->body(b);
        return impl_->allowed(a, b);
    }
    void CollisionWorld::clearAllowedContacts()
    {
        impl_->allowedBodies.clear();
        impl_->allowedBodyGroup.clear();
        impl_->allowedGroups.clear();
    }

    bool CollisionWorld::inCollision(BodyId body, double margin) const
    {
        impl_->body(body);
        return impl_->collisionQuery({body}, false, margin, nullptr, 0);
    }
    bool CollisionWorld::inCollision(GroupId group, double margin) const
    {
        const Impl::Group &g = impl_->group(group);
        return impl_->collisionQuery(g.bodies, g.selfCollision, margin, nullptr, 0);
    }
    std::vector<CollisionPair> CollisionWorld::collidingPairs(GroupId group, double margin, std::size_t maxPairs) const
    {
        const Impl::Group &g = impl_->group(group);
        std::vector<CollisionPair> pairs;
        if (maxPairs > 0)
            impl_->collisionQuery(g.bodies, g.selfCollision, margin, &pairs, maxPairs);
        return pairs;
    }

    DistanceResult CollisionWorld::distance(BodyId a, BodyId b) const
    {
        const Impl::Body &ba = impl_->body(a);
        const Impl::Body &bb = impl_->body(b);
        DistanceResult best;
        for (std::uint32_t si : ba.shapeIndices)
            for (std::uint32_t sj : bb.shapeIndices)
                Impl::keepMin(best, Impl::distanceBetween(impl_->shapes[si], impl_->shapes[sj]), a, b);
        return best;
    }
    DistanceResult CollisionWorld::minDistance(BodyId body, double maxDistance) const
    {
        impl_->body(body);
        return impl_->minDistanceQuery({body}, false, maxDistance);
    }
    DistanceResult CollisionWorld::minDistance(GroupId group, double maxDistance) const
    {
        const Impl::Group &g = impl_->group(group);
        return impl_->minDistanceQuery(g.bodies, g.selfCollision, maxDistance);
    }
    std::vector<DistanceResult> CollisionWorld::distancesBelow(GroupId group, double threshold) const
    {
        const Impl::Group &g = impl_->group(group);
        return impl_->distancesBelowQuery(g.bodies, g.selfCollision, threshold);
    }

    void CollisionWorld::setUseBroadPhase(bool use)
    {
        impl_->broadPhase = use;
    }
    bool CollisionWorld::useBroadPhase() const
    {
        return impl_->broadPhase;
    }
}  // namespace stamp::scene
