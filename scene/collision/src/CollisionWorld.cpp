// SPDX-License-Identifier: BSD-3-Clause
#include <stamp/scene/CollisionWorld.h>
#include <stamp/scene/SegmentDistance.h>

#include "FclGeometry.h"
#include "GjkDistance.h"
#include "PenetrationDepth.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <unordered_set>
#include <unordered_map>

namespace stamp::scene
{
    namespace
    {
        constexpr double kInf = std::numeric_limits<double>::infinity();
        // Below this separation of the witness points the direction between them is noise and
        // the normal is taken from another source (contact normal or the shapes' centres).
        constexpr double kDegenerate = 1e-9;
        // Neighbourhood radii of minimum-distance queries (see minDistanceQuery).
        constexpr double kFirstSearchRadius = 0.25;
        constexpr double kLastFiniteSearchRadius = 1e4;

        /** FCL's CollisionObject recomputes its world AABB from the bounding sphere for rotated
            geometry; this subclass lets us store a tight box instead (the broad-phase trees and
            our pruning read it through getAABB()). */
        class ShapeObject : public fcl::CollisionObjectd
        {
        public:
            explicit ShapeObject(const std::shared_ptr<fcl::CollisionGeometryd> &geometry)
              : fcl::CollisionObjectd(geometry)
            {}
            void setAabb(const fcl::AABBd &box) { aabb = box; }
            /** The stored box. The same member getAABB() returns, but FCL's CollisionObject is
                an extern template, so getAABB() is an out-of-line library call: in the query
                loops (every query shape against every nearby one) the call cost more than the
                box test itself. */
            const fcl::AABBd &box() const { return aabb; }
        };

        /** fcl::AABB::overlap, inline (the library's is an out-of-line call, see ShapeObject). */
        bool boxesOverlap(const fcl::AABBd &a, const fcl::AABBd &b)
        {
            return !(a.min_.array() > b.max_.array()).any() && !(a.max_.array() < b.min_.array()).any();
        }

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
            const Eigen::Vector3d gap = (a.min_ - b.max_).cwiseMax(b.min_ - a.max_).cwiseMax(Eigen::Vector3d::Zero());
            return gap.norm();
        }

        /** Closest point of the segment p(t) = a + t b, t in [0, 1], to the box [-h, h] (all in
            the box frame): returns the squared distance and sets t. The squared distance is a
            convex piecewise quadratic in t whose pieces change where a coordinate crosses a face
            plane (at most 6 breakpoints), so each piece is minimized in closed form: exact and
            cheaper than GJK for the capsule-vs-box pairs (robot links vs parts) that dominate. */
        double closestSegmentBox(const Eigen::Vector3d &a, const Eigen::Vector3d &b, const Eigen::Vector3d &h,
                                 double &t)
        {
            std::array<double, 8> breaks;
            std::size_t n = 0;
            breaks[n++] = 0.0;
            breaks[n++] = 1.0;
            for (int i = 0; i < 3; ++i)
            {
                if (b[i] == 0.0)
                    continue;
                for (const double face : {h[i], -h[i]})
                {
                    const double tf = (face - a[i]) / b[i];
                    if (tf > 0.0 && tf < 1.0)
                        breaks[n++] = tf;
                }
            }
            // Insertion sort: at most 8 values (std::sort here trips GCC's -Warray-bounds).
            for (std::size_t i = 1; i < n; ++i)
                for (std::size_t j = i; j > 0 && breaks[j] < breaks[j - 1]; --j)
                    std::swap(breaks[j], breaks[j - 1]);
            auto squaredDistance = [&](double tt) {
                const Eigen::Vector3d q = a + tt * b;
                return (q - q.cwiseMax(-h).cwiseMin(h)).squaredNorm();
            };
            double best = squaredDistance(0.0);
            t = 0.0;
            for (std::size_t k = 0; k + 1 < n; ++k)
            {
                const double lo = breaks[k];
                const double hi = breaks[k + 1];
                if (!(hi > lo))
                    continue;
                const double mid = 0.5 * (lo + hi);
                // On this piece every coordinate is either inside its slab (no contribution) or
                // beyond one face c_i: sum of (a_i + t b_i - c_i)^2 = A t^2 + B t + const.
                double A = 0.0;
                double B = 0.0;
                for (int i = 0; i < 3; ++i)
                {
                    const double x = a[i] + mid * b[i];
                    const double c = x > h[i] ? h[i] : (x < -h[i] ? -h[i] : std::numeric_limits<double>::quiet_NaN());
                    if (std::isnan(c))
                        continue;
                    A += b[i] * b[i];
                    B += 2.0 * b[i] * (a[i] - c);
                }
                const double tt = A > 0.0 ? std::clamp(-B / (2.0 * A), lo, hi) : lo;
                const double f = squaredDistance(tt);
                if (f < best)
                {
                    best = f;
                    t = tt;
                }
            }
            if (squaredDistance(1.0) < best)
            {
                t = 1.0;
                best = squaredDistance(1.0);
            }
            return best;
        }

        /** A shape pair to compute a distance for, with the AABB lower bound of its distance. */
        struct Candidate
        {
            double lowerBound;
            std::uint32_t shapeA;
            std::uint32_t shapeB;
            BodyId bodyA;
            BodyId bodyB;
        };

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
            GroupId group;
            // Robot links (true) are found through their group's box; static bodies and parts
            // (false) through fixedBoxes, at fixedSlot.
            bool moving{false};
            std::uint32_t fixedSlot{0};
            // Spheres and capsules are swept segments: their distance is computed exactly here
            // (cheaper than GJK/EPA, and EPA on curved surfaces only converges to a tolerance).
            bool sweptSphere{false};
            bool isBox{false};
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
            bool ignored{false};  // setGroupIgnored: left out of queries as if disabled
            // RobotLink groups: all shapes and the union of their AABBs (refreshed lazily).
            std::vector<std::uint32_t> shapeIndices;
            mutable fcl::AABBd aabb;
            mutable bool aabbDirty{true};
        };

        std::vector<ShapeEntry> shapes;
        std::vector<Body> bodies;
        std::vector<Group> groups;
        std::unordered_map<std::string, std::uint32_t> groupByName;
        detail::MeshCache meshes;
        // Broad phase of the static bodies and parts: their shapes' boxes side by side, scanned
        // in shape order by every query. A few dozen to a few hundred boxes: a scan is as quick
        // as a tree's traversal, and a part carried in every query costs one box write instead
        // of a tree update (FCL's dynamic tree re-inserted the leaf and walked the whole tree for
        // its height after each one: ~9 % of a 10-robot plan, perf). The candidates also come out
        // in one order whatever moved before.
        std::vector<std::uint32_t> fixedShapes;  // shape indices, ascending
        std::vector<fcl::AABBd> fixedBoxes;      // their boxes, at ShapeEntry::fixedSlot
        // Broad phase of the robots: their links move with every query, and one robot's links
        // stay together, so a box per robot (then per link) beats keeping a dynamic tree of all
        // links refitted and rebalanced per query. A handful to a few dozen robots: a list.
        std::vector<GroupId> robotGroups;
        std::unordered_set<std::uint64_t> allowedBodies;     // pairKey(body, body)
        std::unordered_set<std::uint64_t> allowedBodyGroup;  // orderedKey(body, group)
        std::unordered_set<std::uint64_t> allowedGroups;     // pairKey(group, group)
        // Contact tolerances (setContactTolerance): pairKey(body, body) -> m of overlap allowed;
        // per body, whether it has any (most have none: the hot loops test one flag).
        struct Tolerance
        {
            double value{0.0};
            BodyId a;  // the body X_world_a of `where` is about
            std::vector<ContactPose> where;
            double reach{0.0}, reachAngle{0.0};
        };
        std::unordered_map<std::uint64_t, Tolerance> tolerances;
        std::vector<std::uint32_t> toleranceCount;
        mutable std::vector<std::uint64_t> allowedBits;  // cache of the three sets, see allowed()
        mutable std::size_t allowedBitsSize{0};
        mutable bool allowedBitsValid{false};
        bool broadPhase{true};
        std::uint64_t settingsRevision{0};  // settingsRevision()
        // Scratch buffers reused by queries (no allocation per query once warm).
        mutable std::vector<Candidate> candidateScratch;
        mutable std::vector<std::uint32_t> nearbyScratch;
        mutable std::vector<double> distanceScratch;

        // ---- helpers ---------------------------------------------------------------------------

        const Body &body(BodyId id) const
        {
            if (id.value >= bodies.size())
                throw std::out_of_range("CollisionWorld: body id " + std::to_string(id.value) + " out of range");
            return bodies[id.value];
        }
        Body &body(BodyId id) { return const_cast<Body &>(static_cast<const Impl *>(this)->body(id)); }
        const Group &group(GroupId id) const
        {
            if (id.value >= groups.size())
                throw std::out_of_range("CollisionWorld: group id " + std::to_string(id.value) + " out of range");
            return groups[id.value];
        }
        Group &group(GroupId id) { return const_cast<Group &>(static_cast<const Impl *>(this)->group(id)); }

        void placeShape(ShapeEntry &entry, const Eigen::Isometry3d &X_world_body)
        {
            const Eigen::Isometry3d X_world_shape = X_world_body * entry.X_body_shape;
            entry.object->setTransform(X_world_shape);
            entry.object->setAabb(detail::tightAabb(entry.shape, *entry.object->collisionGeometry(), X_world_shape));
            if (entry.sweptSphere)
            {
                const Eigen::Vector3d halfAxis = X_world_shape.linear().col(2) * (0.5 * entry.shape.length);
                entry.segmentA = X_world_shape.translation() - halfAxis;
                entry.segmentB = X_world_shape.translation() + halfAxis;
            }
            if (entry.moving)
                groups[entry.group.value].aabbDirty = true;
            else
                fixedBoxes[entry.fixedSlot] = entry.object->box();
        }

        /** Allowed-contact lookup in the hot loops: a dense symmetric bit matrix over bodies,
            rebuilt lazily from the rule sets after any change (a rebuild costs one clear plus the
            expansion of the rules, i.e. microseconds; queries then pay one bit test per pair
            instead of four hash lookups). */
        bool allowed(BodyId a, BodyId b) const
        {
            if (!allowedBitsValid || allowedBitsSize != bodies.size())
                rebuildAllowedBits();
            const std::size_t k = static_cast<std::size_t>(a.value) * allowedBitsSize + b.value;
            return (allowedBits[k >> 6] >> (k & 63)) & 1u;
        }

        /** m of overlap the pair may have (0 for almost every pair). */
        double tolerance(BodyId a, BodyId b) const
        {
            if (a.value >= toleranceCount.size() || b.value >= toleranceCount.size() || toleranceCount[a.value] == 0 ||
                toleranceCount[b.value] == 0)
                return 0.0;
            const auto it = tolerances.find(pairKey(a.value, b.value));
            if (it == tolerances.end())
                return 0.0;
            const Tolerance &t = it->second;
            if (t.where.empty())
                return t.value;
            const BodyId first = t.a, second = t.a == a ? b : a;
            const auto near = [&t](const Eigen::Isometry3d &x, const Eigen::Isometry3d &y) {
                if ((x.translation() - y.translation()).norm() > t.reach)
                    return false;
                const Eigen::Matrix3d R = x.linear().transpose() * y.linear();
                return std::acos(std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0)) <= t.reachAngle;
            };
            for (const ContactPose &pose : t.where)
                if (near(bodies[first.value].X_world_body, pose.X_world_a) &&
                    (!pose.withB || near(bodies[second.value].X_world_body, pose.X_world_b)))
                    return t.value;
            return 0.0;
        }

        /** collideBetween for a pair that may overlap by \a tol: in collision (or closer than
            margin) when its signed distance + tol < margin. A negative effective margin needs the
            exact signed distance (penetration depth), a non-negative one the boolean test. */
        static bool collideWithTolerance(const ShapeEntry &a, const ShapeEntry &b, double margin, double tol)
        {
            if (tol <= 0.0)
                return collideBetween(a, b, margin);
            const double effective = margin - tol;
            if (effective >= 0.0)
                return collideBetween(a, b, effective);
            if (apartBy(a, b, 0.0))
                return false;
            return distanceBetween(a, b).distance < effective;
        }

        void setAllowedBit(std::uint32_t a, std::uint32_t b, bool allowed = true) const
        {
            for (const std::size_t k :
                 {static_cast<std::size_t>(a) * allowedBitsSize + b, static_cast<std::size_t>(b) * allowedBitsSize + a})
                if (allowed)
                    allowedBits[k >> 6] |= std::uint64_t{1} << (k & 63);
                else
                    allowedBits[k >> 6] &= ~(std::uint64_t{1} << (k & 63));
        }

        /** Whether some rule allows the pair (a, b): what rebuildAllowedBits() sets for it. */
        bool ruleAllows(std::uint32_t a, std::uint32_t b) const
        {
            const std::uint32_t ga = bodies[a].group.value, gb = bodies[b].group.value;
            return allowedBodies.count(pairKey(a, b)) != 0 || allowedBodyGroup.count(orderedKey(a, gb)) != 0 ||
                   allowedBodyGroup.count(orderedKey(b, ga)) != 0 || allowedGroups.count(pairKey(ga, gb)) != 0;
        }

        /** The bits of the pairs (a, b) for b in \a others after a rule about them changed: kept
            current in place when the matrix is (a carried part's tool contact is switched at
            many queries; a rebuild expands every rule), else left for the next rebuild. */
        template <typename Bodies>
        void refreshAllowedBits(std::uint32_t a, const Bodies &others)
        {
            if (!allowedBitsValid || allowedBitsSize != bodies.size())
            {
                allowedBitsValid = false;
                return;
            }
            for (const BodyId b : others)
                setAllowedBit(a, b.value, ruleAllows(a, b.value));
        }

        void rebuildAllowedBits() const
        {
            allowedBitsSize = bodies.size();
            allowedBits.assign((allowedBitsSize * allowedBitsSize + 63) / 64, 0);
            for (const std::uint64_t key : allowedBodies)
                setAllowedBit(static_cast<std::uint32_t>(key >> 32), static_cast<std::uint32_t>(key & 0xffffffffu));
            for (const std::uint64_t key : allowedBodyGroup)
                for (const BodyId b : groups[key & 0xffffffffu].bodies)
                    setAllowedBit(static_cast<std::uint32_t>(key >> 32), b.value);
            for (const std::uint64_t key : allowedGroups)
                for (const BodyId a : groups[key >> 32].bodies)
                    for (const BodyId b : groups[key & 0xffffffffu].bodies)
                        setAllowedBit(a.value, b.value);
            allowedBitsValid = true;
        }

        // ---- narrow phase ----------------------------------------------------------------------

        static Eigen::Vector3d fallbackNormal(const ShapeEntry &a, const ShapeEntry &b)
        {
            // Witness points coincide (touching): the direction between the shapes' centres is
            // the best continuous guess for "from B towards A".
            const Eigen::Vector3d d = a.object->box().center() - b.object->box().center();
            const double n = d.norm();
            return n > kDegenerate ? Eigen::Vector3d(d / n) : Eigen::Vector3d::UnitZ();
        }

        /** Penetration from FCL's collision contacts, for pairs with a mesh. */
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

        /** Separation of a sphere/capsule axis from a box: false if the axis touches or enters
            the box (then see convexPenetration). Otherwise exact, with A = the swept
            sphere: distance = axis distance - radius, also when negative (the capsule is the
            axis grown by the radius, so its signed distance is the axis's minus the radius). */
        static bool sweptBoxDistance(const ShapeEntry &sw, const ShapeEntry &bx, PairDistance &out)
        {
            const fcl::Transform3d &X_world_box = bx.object->getTransform();
            const Eigen::Matrix3d &R = X_world_box.linear();
            const Eigen::Vector3d &c = X_world_box.translation();
            const Eigen::Vector3d a = R.transpose() * (sw.segmentA - c);
            const Eigen::Vector3d d = R.transpose() * (sw.segmentB - sw.segmentA);
            const Eigen::Vector3d h = 0.5 * bx.shape.size;
            double t = 0.0;
            const double axisDistance = std::sqrt(closestSegmentBox(a, d, h, t));
            if (!(axisDistance > kDegenerate))
                return false;
            const Eigen::Vector3d q = a + t * d;
            const Eigen::Vector3d onBox = q.cwiseMax(-h).cwiseMin(h);
            out.normal = R * ((q - onBox) / axisDistance);
            out.distance = axisDistance - sw.shape.radius;
            out.pointB = X_world_box * onBox;
            out.pointA = (R * q + c) - sw.shape.radius * out.normal;
            return true;
        }

        /** Signed distance of two boxes that FCL's distance reports as overlapping, by the
            separating-axis test over the 15 candidate axes. Overlapping (no axis separates): the
            axis of least overlap gives the depth and the normal (from B towards A), exact. Touching
            within GJK's tolerance (some axis separates by a hair): the largest separation, a lower
            bound of the distance, with that axis. Witnesses are the support points of A along
            -normal and of B along +normal, so distance == normal . (pointA - pointB).
            Used instead of FCL's EPA for box pairs, which aborts the process on some (nearly)
            touching boxes (assertion in ComputeVisiblePatch, FCL 0.7). */
        static void boxBoxSignedDistance(const ShapeEntry &a, const ShapeEntry &b, PairDistance &out)
        {
            const fcl::Transform3d &Xa = a.object->getTransform();
            const fcl::Transform3d &Xb = b.object->getTransform();
            const Eigen::Matrix3d Ra = Xa.linear();
            const Eigen::Matrix3d Rb = Xb.linear();
            const Eigen::Vector3d ha = 0.5 * a.shape.size;
            const Eigen::Vector3d hb = 0.5 * b.shape.size;
            const Eigen::Vector3d ab = Xa.translation() - Xb.translation();  // from B's centre to A's
            double bestOverlap = kInf;  // least overlap over all axes (negative: separated)
            Eigen::Vector3d bestAxis = Eigen::Vector3d::UnitZ();
            auto consider = [&](Eigen::Vector3d axis) {
                const double n = axis.norm();
                if (n < 1e-9)
                    return;  // parallel edges: the face axes cover this direction
                axis /= n;
                const double ra = (Ra.transpose() * axis).cwiseAbs().dot(ha);
                const double rb = (Rb.transpose() * axis).cwiseAbs().dot(hb);
                const double centre = axis.dot(ab);
                const double overlap = ra + rb - std::abs(centre);
                if (overlap < bestOverlap)
                {
                    bestOverlap = overlap;
                    bestAxis = centre >= 0.0 ? axis : Eigen::Vector3d(-axis);
                }
            };
            for (int i = 0; i < 3; ++i)
            {
                consider(Ra.col(i));
                consider(Rb.col(i));
            }
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j)
                    consider(Ra.col(i).cross(Rb.col(j)));
            // Witness points from the support features of both boxes along the normal (a vertex, an
            // edge or a face of each): they must be the points where the bodies actually touch, or
            // the rotational part of the distance gradient (normal . J(point)) is wrong.
            struct Feature
            {
                Eigen::Vector3d centre;
                int freeAxes{0};                                // 0 vertex, 1 edge, 2 face
                Eigen::Vector3d edge{Eigen::Vector3d::Zero()};  // half edge vector if freeAxes == 1
            };
            auto support = [](const Eigen::Matrix3d &R, const Eigen::Vector3d &c, const Eigen::Vector3d &h,
                              const Eigen::Vector3d &dir) {
                Feature f{c};
                for (int i = 0; i < 3; ++i)
                {
                    const double d = R.col(i).dot(dir);
                    if (std::abs(d) > 1e-9)
                        f.centre += (d > 0.0 ? h[i] : -h[i]) * R.col(i);
                    else
                    {
                        ++f.freeAxes;
                        f.edge = h[i] * R.col(i);
                    }
                }
                return f;
            };
            const Feature fa = support(Ra, Xa.translation(), ha, -bestAxis);
            const Feature fb = support(Rb, Xb.translation(), hb, bestAxis);
            const double depth = bestOverlap;  // distance = -depth
            out.normal = bestAxis;
            out.distance = -depth;
            if (fa.freeAxes == 1 && fb.freeAxes == 1)
            {
                // Edge against edge: the closest points of the two edges.
                closestSegmentPoints(fa.centre - fa.edge, fa.centre + fa.edge, fb.centre - fb.edge, fb.centre + fb.edge,
                                     out.pointA, out.pointB);
                // Keep distance == normal . (pointA - pointB) exactly.
                const Eigen::Vector3d mid = 0.5 * (out.pointA + out.pointB);
                out.pointA = mid - 0.5 * depth * bestAxis;
                out.pointB = mid + 0.5 * depth * bestAxis;
            }
            else if (fa.freeAxes >= fb.freeAxes)
            {
                // A touches with a face or edge, B with a lower feature (its deepest vertex or
                // edge): B's point, and its projection onto A's supporting plane.
                out.pointB = fb.centre;
                out.pointA = fb.centre - depth * bestAxis;
            }
            else
            {
                out.pointA = fa.centre;
                out.pointB = fa.centre + depth * bestAxis;
            }
        }

        /** Signed distance of two overlapping convex primitives from their support functions
            (see convexSignedDistance), instead of FCL's EPA: that aborts the whole process on
            some cylinder-box overlaps (assertion isOutsidePolytopeFace in ComputeVisiblePatch,
            FCL 0.7) and only converges to a tolerance on curved surfaces. */
        static PairDistance convexPenetration(const ShapeEntry &a, const ShapeEntry &b)
        {
            return pairDistance(detail::convexSignedDistance(primitive(a), primitive(b)));
        }

        static detail::ConvexPrimitive primitive(const ShapeEntry &s)
        {
            return detail::ConvexPrimitive::from(s.shape, s.object->getTransform());
        }

        static PairDistance pairDistance(const detail::ConvexDistance &d)
        {
            PairDistance out;
            out.distance = d.distance;
            out.pointA = d.pointA;
            out.pointB = d.pointB;
            out.normal = d.normal;
            return out;
        }

        /** Whether two shapes are certainly more than \a gap apart by a separating axis
            (detail::separatedBeyond; convex primitives only, false for meshes): most
            candidate pairs of the broad phase are, and this spares them FCL's GJK. Two swept
            spheres (capsules, spheres) have an exact distance cheaper than the filter: false. */
        static bool apartBy(const ShapeEntry &a, const ShapeEntry &b, double gap)
        {
            if (a.shape.type == Shape::Type::Mesh || b.shape.type == Shape::Type::Mesh ||
                (a.sweptSphere && b.sweptSphere))
                return false;
            return detail::separatedBeyond(primitive(a), primitive(b), gap);
        }

        static PairDistance distanceBetween(const ShapeEntry &a, const ShapeEntry &b)
        {
            PairDistance out;
            // A sphere/capsule axis that touches or enters a box, or two such axes that meet:
            // certainly overlapping, so straight to the penetration depth.
            if (a.sweptSphere && b.isBox)
                return sweptBoxDistance(a, b, out) ? out : convexPenetration(a, b);
            if (a.isBox && b.sweptSphere)
            {
                PairDistance swapped;
                if (!sweptBoxDistance(b, a, swapped))
                    return convexPenetration(a, b);
                out.distance = swapped.distance;
                out.pointA = swapped.pointB;
                out.pointB = swapped.pointA;
                out.normal = -swapped.normal;
                return out;
            }
            if (a.sweptSphere && b.sweptSphere)
            {
                Eigen::Vector3d ca, cb;
                closestSegmentPoints(a.segmentA, a.segmentB, b.segmentA, b.segmentB, ca, cb);
                const Eigen::Vector3d d = ca - cb;
                const double axisDistance = d.norm();
                if (!(axisDistance > kDegenerate))
                    return convexPenetration(a, b);  // axes meet: the normal is not along ca - cb
                out.normal = d / axisDistance;
                out.distance = axisDistance - a.shape.radius - b.shape.radius;
                out.pointA = ca - a.shape.radius * out.normal;
                out.pointB = cb + b.shape.radius * out.normal;
                return out;
            }

            if (a.object->getObjectType() == fcl::OT_GEOM && b.object->getObjectType() == fcl::OT_GEOM)
            {
                // Convex primitives: our GJK when apart (several times cheaper than FCL's libccd
                // one), else the exact box-box separating axes or the support-function depth.
                const detail::ConvexPrimitive pa = primitive(a), pb = primitive(b);
                if (const std::optional<detail::ConvexDistance> d = detail::gjkDistance(pa, pb))
                    return pairDistance(*d);
                if (a.isBox && b.isBox)
                {
                    boxBoxSignedDistance(a, b, out);
                    return out;
                }
                return pairDistance(detail::convexSignedDistance(pa, pb));
            }

            // A mesh: FCL's distance.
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

            // In collision, a mesh involved (convex primitives returned above): FCL's meshes
            // only have a contact-based estimate, which we compute directly to also get its normal.
            if (contactPenetration(a, b, out))
                return out;
            // Reported colliding by distance but not by collide: treat as touching.
            out.distance = 0.0;
            out.pointA = out.pointB = 0.5 * (a.object->box().center() + b.object->box().center());
            out.normal = fallbackNormal(a, b);
            return out;
        }

        static bool collideBetween(const ShapeEntry &a, const ShapeEntry &b, double margin)
        {
            if ((a.sweptSphere && b.isBox) || (a.isBox && b.sweptSphere))
            {
                PairDistance d;
                // An axis inside the box is a collision whatever the margin.
                return !(a.sweptSphere ? sweptBoxDistance(a, b, d) : sweptBoxDistance(b, a, d)) || d.distance < margin;
            }
            if (a.sweptSphere && b.sweptSphere)
            {
                Eigen::Vector3d ca, cb;
                closestSegmentPoints(a.segmentA, a.segmentB, b.segmentA, b.segmentB, ca, cb);
                return (ca - cb).norm() - a.shape.radius - b.shape.radius < margin;
            }
            if (apartBy(a, b, std::max(margin, 0.0)))
                return false;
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

        /** What a query is about: its bodies (those of one or several groups, or a single body),
            the groups they belong to (never paired with the query bodies from outside), and
            whether pairs among the query bodies are checked: pairs of bodies of different query
            groups always (a robot and the part it carries, unless allowed), pairs within one
            group if that group has self-collision. */
        struct Query
        {
            const std::vector<BodyId> &bodies;
            const GroupId *groups;
            std::size_t numGroups;
            bool internalPairs;

            bool contains(GroupId g) const
            {
                for (std::size_t i = 0; i < numGroups; ++i)
                    if (groups[i] == g)
                        return true;
                return false;
            }
        };

        /** Enabled and not in an ignored group. */
        bool active(const Body &b) const { return b.enabled && !groups[b.group.value].ignored; }

        bool internalPairNeeded(BodyId a, BodyId b) const
        {
            const Body &ba = bodies[a.value];
            const Body &bb = bodies[b.value];
            if (!active(ba) || !active(bb))
                return false;
            if (ba.group == bb.group && !groups[ba.group.value].selfCollision)
                return false;
            return !allowed(a, b);
        }

        /** Indices of the enabled shapes outside the query's groups whose AABBs overlap the union
            of the query bodies' AABBs grown by `grow` (all of them without the broad phase), in
            ascending order of shape index among the static bodies and parts, then robot by robot.
            One scan for the whole query: far cheaper than one per link, and the per-link
            filtering afterwards is a short loop of box tests. */
        void gatherNearby(const Query &query, double grow, std::vector<std::uint32_t> &out) const
        {
            out.clear();
            auto keep = [&](std::uint32_t index) {
                const Body &ob = bodies[shapes[index].body.value];
                if (active(ob) && !query.contains(ob.group))
                    out.push_back(index);
            };
            if (!broadPhase)
            {
                for (std::uint32_t i = 0; i < shapes.size(); ++i)
                    keep(i);
                return;
            }
            fcl::AABBd all;
            bool empty = true;
            for (BodyId bid : query.bodies)
            {
                const Body &qb = bodies[bid.value];
                if (!active(qb))
                    continue;
                for (std::uint32_t si : qb.shapeIndices)
                {
                    const fcl::AABBd &box = shapes[si].object->box();
                    if (empty)
                        all = box;
                    else
                    {
                        all.min_ = all.min_.cwiseMin(box.min_);
                        all.max_ = all.max_.cwiseMax(box.max_);
                    }
                    empty = false;
                }
            }
            if (empty)
                return;
            const fcl::AABBd region = inflated(all, grow);
            for (std::size_t k = 0; k < fixedShapes.size(); ++k)
                if (boxesOverlap(region, fixedBoxes[k]))
                    keep(fixedShapes[k]);
            for (GroupId gid : robotGroups)
            {
                if (query.contains(gid))
                    continue;
                const Group &g = groups[gid.value];
                if (g.shapeIndices.empty() || g.ignored)
                    continue;
                if (g.aabbDirty)
                {
                    g.aabb = shapes[g.shapeIndices.front()].object->box();
                    for (std::uint32_t si : g.shapeIndices)
                    {
                        const fcl::AABBd &box = shapes[si].object->box();
                        g.aabb.min_ = g.aabb.min_.cwiseMin(box.min_);
                        g.aabb.max_ = g.aabb.max_.cwiseMax(box.max_);
                    }
                    g.aabbDirty = false;
                }
                if (!boxesOverlap(region, g.aabb))
                    continue;
                for (std::uint32_t si : g.shapeIndices)
                    if (boxesOverlap(region, shapes[si].object->box()))
                        keep(si);
            }
        }

        /** Whether the pair (query shape, nearby shape) is worth a narrow-phase test. */
        bool pairNeeded(const ShapeEntry &q, const ShapeEntry &other, double grow) const
        {
            return (!broadPhase || overlaps(q.object->box(), other.object->box(), grow)) &&
                   !allowed(q.body, other.body);
        }

        // ---- queries ---------------------------------------------------------------------------

        /** Visits every shape pair (query shape, nearby shape of another group) that the query
            needs at this margin / growth: the broad-phase candidates of gatherNearby filtered by
            pairNeeded. visit(body, shapeIndex, shape, otherIndex, other) returns true to stop;
            the result says whether it stopped. Shared by the collision and distance queries. */
        template <typename Visit>
        bool forEachExternalPair(const Query &query, double grow, Visit &&visit) const
        {
            std::vector<std::uint32_t> &nearby = nearbyScratch;
            gatherNearby(query, grow, nearby);
            for (BodyId bid : query.bodies)
            {
                const Body &qb = bodies[bid.value];
                if (!active(qb))
                    continue;
                for (std::uint32_t si : qb.shapeIndices)
                {
                    const ShapeEntry &q = shapes[si];
                    for (std::uint32_t oi : nearby)
                    {
                        const ShapeEntry &other = shapes[oi];
                        if (pairNeeded(q, other, grow) && visit(bid, si, q, oi, other))
                            return true;
                    }
                }
            }
            return false;
        }

        /** Core of all collision queries over a set of query bodies. Collects up to maxPairs
            pairs (0 = only answer yes/no). */
        bool collisionQuery(const Query &query, double margin, std::vector<CollisionPair> *pairs,
                            std::size_t maxPairs) const
        {
            if (!std::isfinite(margin) || margin < 0.0)
                throw std::invalid_argument("CollisionWorld: margin must be finite and >= 0");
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
            const bool stopped = forEachExternalPair(
                query, margin,
                [&](BodyId bid, std::uint32_t, const ShapeEntry &q, std::uint32_t, const ShapeEntry &other) {
                    if (pairs != nullptr && seen.count(orderedKey(bid.value, other.body.value)) != 0)
                        return false;
                    return collideWithTolerance(q, other, margin, tolerance(bid, other.body)) &&
                           record(bid, other.body);
                });
            if (stopped)
                return true;
            const std::vector<BodyId> &queryBodies = query.bodies;
            if (query.internalPairs)
            {
                for (std::size_t i = 0; i < queryBodies.size(); ++i)
                {
                    const Body &bi = bodies[queryBodies[i].value];
                    for (std::size_t j = i + 1; j < queryBodies.size(); ++j)
                    {
                        const Body &bj = bodies[queryBodies[j].value];
                        if (!internalPairNeeded(queryBodies[i], queryBodies[j]))
                            continue;
                        bool hit = false;
                        const double tol = tolerance(queryBodies[i], queryBodies[j]);
                        for (std::uint32_t si : bi.shapeIndices)
                        {
                            for (std::uint32_t sj : bj.shapeIndices)
                            {
                                const ShapeEntry &a = shapes[si];
                                const ShapeEntry &b = shapes[sj];
                                if (broadPhase && !overlaps(a.object->box(), b.object->box(), margin))
                                    continue;
                                if (collideWithTolerance(a, b, margin, tol))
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

        /** Shape pairs of a query (the query bodies against other groups and, with self-collision,
            the query bodies' non-allowed pairs among themselves) whose AABBs are within `grow` of
            each other per axis. Without the broad phase: every relevant pair, lower bound 0. */
        void collectCandidates(const Query &query, double grow, std::vector<Candidate> &out) const
        {
            out.clear();
            forEachExternalPair(
                query, grow,
                [&](BodyId bid, std::uint32_t si, const ShapeEntry &q, std::uint32_t oi, const ShapeEntry &other) {
                    const double lb = broadPhase ? aabbDistance(q.object->box(), other.object->box()) : 0.0;
                    out.push_back({lb, si, oi, bid, other.body});
                    return false;
                });
            const std::vector<BodyId> &queryBodies = query.bodies;
            if (!query.internalPairs)
                return;
            for (std::size_t i = 0; i < queryBodies.size(); ++i)
            {
                const Body &bi = bodies[queryBodies[i].value];
                for (std::size_t j = i + 1; j < queryBodies.size(); ++j)
                {
                    const Body &bj = bodies[queryBodies[j].value];
                    if (!internalPairNeeded(queryBodies[i], queryBodies[j]))
                        continue;
                    for (std::uint32_t si : bi.shapeIndices)
                        for (std::uint32_t sj : bj.shapeIndices)
                        {
                            const fcl::AABBd &a = shapes[si].object->box();
                            const fcl::AABBd &b = shapes[sj].object->box();
                            if (broadPhase && !overlaps(a, b, grow))
                                continue;
                            out.push_back(
                                {broadPhase ? aabbDistance(a, b) : 0.0, si, sj, queryBodies[i], queryBodies[j]});
                        }
                }
            }
        }

        DistanceResult minDistanceQuery(const Query &query, double maxDistance) const
        {
            if (std::isnan(maxDistance))
                throw std::invalid_argument("CollisionWorld: maxDistance is NaN");
            DistanceResult best;
            best.distance = maxDistance;
            // Search growing neighbourhoods: pairs whose AABBs are farther apart than `grow` (on
            // some axis) are farther than `grow`, so once the best distance is <= grow nothing
            // outside can beat it. Most queries end in the first round: a robot at work is
            // rarely more than a few decimetres from something. Overlap traversals of the trees
            // prune far harder than FCL's nearest-first distance traversal.
            double radius = kFirstSearchRadius;
            std::vector<Candidate> &candidates = candidateScratch;
            while (true)
            {
                const double grow = broadPhase ? std::min(radius, std::max(maxDistance, 0.0)) : kInf;
                collectCandidates(query, grow, candidates);
                if (broadPhase)
                    std::sort(candidates.begin(), candidates.end(),
                              [](const Candidate &x, const Candidate &y) { return x.lowerBound < y.lowerBound; });
                for (const Candidate &c : candidates)
                {
                    // Sorted by lower bound: once one cannot beat the best, none of the rest can.
                    if (broadPhase && cannotBeat(c.lowerBound, best.distance))
                        break;
                    if (apartBy(shapes[c.shapeA], shapes[c.shapeB], best.distance))
                        continue;
                    // A pair with a contact tolerance counts as that much farther apart (its
                    // witness points and normal stay those of the true shapes).
                    PairDistance d = distanceBetween(shapes[c.shapeA], shapes[c.shapeB]);
                    d.distance += tolerance(c.bodyA, c.bodyB);
                    keepMin(best, d, c.bodyA, c.bodyB);
                }
                if (!broadPhase || std::isinf(grow) || grow >= maxDistance || best.distance <= grow)
                    break;
                radius = radius > kLastFiniteSearchRadius ? kInf : 4.0 * radius;
            }
            if (!best.found())
                best.distance = kInf;
            return best;
        }

        /** m: a shape pair the separating-axis test puts this much beyond the count-th distance
            is skipped; the margin covers the narrow phase's accuracy (1e-4 m), so that the test
            and the distance never disagree about a pair at the count-th. */
        static constexpr double kCountthMargin = 1e-3;
        /** The body pairs closer than threshold; with \a count, only the count closest by
            (distance, bodyA, bodyB). A shape pair whose lower bound exceeds the count-th smallest
            distance found so far is skipped (a positive bound only: boxes that touch bound no
            penetration depth): the values found so far only fall, so the count-th
            of the final list is no larger, and a skipped pair can neither enter the list nor
            lower a member's distance. The members come out exactly as without \a count (the
            shape pairs are taken in the same order: equal minima keep the same witness). */
        std::vector<DistanceResult> distancesBelowQuery(
            const Query &query, double threshold, std::size_t count = std::numeric_limits<std::size_t>::max()) const
        {
            if (!std::isfinite(threshold))
                throw std::invalid_argument("CollisionWorld: distance threshold must be finite");
            std::vector<DistanceResult> results;
            std::vector<Candidate> &candidates = candidateScratch;
            collectCandidates(query, broadPhase ? std::max(threshold, 0.0) : kInf, candidates);
            double countth = kInf;  // the count-th smallest distance in results
            std::vector<double> &smallest = distanceScratch;
            for (const Candidate &c : candidates)
            {
                if (broadPhase && cannotBeat(c.lowerBound, threshold))
                    continue;
                if (c.lowerBound > 0.0 && c.lowerBound > countth)
                    continue;  // (a lower bound of 0, touching boxes, says nothing of penetration)
                if (apartBy(shapes[c.shapeA], shapes[c.shapeB], std::min(threshold, countth + kCountthMargin)))
                    continue;
                PairDistance d = distanceBetween(shapes[c.shapeA], shapes[c.shapeB]);
                d.distance += tolerance(c.bodyA, c.bodyB);
                if (!(d.distance < threshold))
                    continue;
                // One result per body pair; the list is short (the active constraints), so a
                // linear search beats hashing.
                auto it = std::find_if(results.begin(), results.end(), [&](const DistanceResult &r) {
                    return r.bodyA == c.bodyA && r.bodyB == c.bodyB;
                });
                if (it == results.end())
                    it = results.emplace(results.end());
                keepMin(*it, d, c.bodyA, c.bodyB);
                if (results.size() >= count)
                {
                    smallest.clear();
                    for (const DistanceResult &r : results)
                        smallest.push_back(r.distance);
                    std::nth_element(smallest.begin(), smallest.begin() + static_cast<std::ptrdiff_t>(count - 1),
                                     smallest.end());
                    countth = smallest[count - 1];
                }
            }
            if (count != std::numeric_limits<std::size_t>::max())
            {
                std::sort(results.begin(), results.end(), closerPair);
                if (results.size() > count)
                    results.resize(count);
            }
            return results;
        }

        /** (distance, bodyA, bodyB): a total order of distance results. */
        static bool closerPair(const DistanceResult &a, const DistanceResult &b)
        {
            if (a.distance != b.distance)
                return a.distance < b.distance;
            if (a.bodyA != b.bodyA)
                return a.bodyA.value < b.bodyA.value;
            return a.bodyB.value < b.bodyB.value;
        }
    };

    namespace
    {
        /** The bodies of several groups, each group once (in the given order). */
        std::vector<GroupId> uniqueGroups(const std::vector<GroupId> &groups)
        {
            std::vector<GroupId> out;
            for (GroupId g : groups)
                if (std::find(out.begin(), out.end(), g) == out.end())
                    out.push_back(g);
            return out;
        }
    }  // namespace

    // ---- CollisionWorld ---------------------------------------------------------------------------

    CollisionWorld::CollisionWorld() : impl_(std::make_unique<Impl>()) {}
    CollisionWorld::~CollisionWorld() = default;
    CollisionWorld::CollisionWorld(CollisionWorld &&) noexcept = default;
    CollisionWorld &CollisionWorld::operator=(CollisionWorld &&) noexcept = default;

    GroupId CollisionWorld::addGroup(const std::string &name, BodyKind kind)
    {
        ++impl_->settingsRevision;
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
        if (kind == BodyKind::RobotLink)
            impl_->robotGroups.push_back(id);
        return id;
    }

    BodyId CollisionWorld::addBody(GroupId groupId, const std::string &name, const std::vector<PlacedShape> &shapes,
                                   const Eigen::Isometry3d &X_world_body)
    {
        ++impl_->settingsRevision;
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
        for (std::size_t i = 0; i < shapes.size(); ++i)
        {
            Impl::ShapeEntry entry;
            entry.object = std::make_unique<ShapeObject>(geometries[i]);
            entry.shape = shapes[i].shape;
            entry.X_body_shape = shapes[i].X_parent_shape;
            entry.body = id;
            entry.group = groupId;
            entry.moving = moving;
            entry.sweptSphere =
                shapes[i].shape.type == Shape::Type::Sphere || shapes[i].shape.type == Shape::Type::Capsule;
            entry.isBox = shapes[i].shape.type == Shape::Type::Box;
            const auto index = static_cast<std::uint32_t>(impl_->shapes.size());
            if (moving)
                g.shapeIndices.push_back(index);
            else
            {
                entry.fixedSlot = static_cast<std::uint32_t>(impl_->fixedShapes.size());
                impl_->fixedShapes.push_back(index);
                impl_->fixedBoxes.emplace_back();
            }
            impl_->placeShape(entry, X_world_body);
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
        ++impl_->settingsRevision;
        impl_->body(body).enabled = enabled;
    }
    bool CollisionWorld::bodyEnabled(BodyId body) const
    {
        return impl_->body(body).enabled;
    }
    void CollisionWorld::setGroupEnabled(GroupId group, bool enabled)
    {
        ++impl_->settingsRevision;
        for (BodyId b : impl_->group(group).bodies)
            impl_->bodies[b.value].enabled = enabled;
    }
    void CollisionWorld::setGroupIgnored(GroupId group, bool ignored)
    {
        impl_->group(group).ignored = ignored;
    }
    bool CollisionWorld::groupIgnored(GroupId group) const
    {
        return impl_->group(group).ignored;
    }
    void CollisionWorld::setSelfCollision(GroupId group, bool enabled)
    {
        ++impl_->settingsRevision;
        impl_->group(group).selfCollision = enabled;
    }
    bool CollisionWorld::selfCollision(GroupId group) const
    {
        return impl_->group(group).selfCollision;
    }

    namespace
    {
        template <typename Set, typename Key>
        void setMembership(Set &set, const Key &key, bool member)
        {
            if (member)
                set.insert(key);
            else
                set.erase(key);
        }
    }  // namespace

    // Each overload validates its ids (body()/group() throw on unknown ones) before changing
    // the allowed sets, and invalidates the cached allowed-pair bits.
    void CollisionWorld::setAllowedContact(BodyId a, BodyId b, bool allowed)
    {
        ++impl_->settingsRevision;
        impl_->body(a);
        impl_->body(b);
        setMembership(impl_->allowedBodies, pairKey(a.value, b.value), allowed);
        impl_->refreshAllowedBits(a.value, std::array<BodyId, 1>{b});
    }
    void CollisionWorld::setAllowedContact(BodyId body, GroupId group, bool allowed)
    {
        ++impl_->settingsRevision;
        impl_->body(body);
        impl_->group(group);
        setMembership(impl_->allowedBodyGroup, orderedKey(body.value, group.value), allowed);
        impl_->refreshAllowedBits(body.value, impl_->groups[group.value].bodies);
    }
    void CollisionWorld::setAllowedContact(GroupId a, GroupId b, bool allowed)
    {
        ++impl_->settingsRevision;
        impl_->group(a);
        impl_->group(b);
        impl_->allowedBitsValid = false;
        setMembership(impl_->allowedGroups, pairKey(a.value, b.value), allowed);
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
    void CollisionWorld::setContactTolerance(BodyId a, BodyId b, double tolerance)
    {
        setContactTolerance(a, b, tolerance, {}, 0.0, 0.0);
    }
    void CollisionWorld::setContactTolerance(BodyId a, BodyId b, double tolerance, std::vector<ContactPose> where,
                                             double reach, double reachAngle)
    {
        ++impl_->settingsRevision;
        impl_->body(a);
        impl_->body(b);
        if (!(std::isfinite(tolerance) && tolerance >= 0.0))
            throw std::invalid_argument("CollisionWorld::setContactTolerance: tolerance must be finite and >= 0");
        if (!(std::isfinite(reach) && reach >= 0.0 && std::isfinite(reachAngle) && reachAngle >= 0.0))
            throw std::invalid_argument("CollisionWorld::setContactTolerance: reach and angle must be finite and >= 0");
        if (a == b)
            throw std::invalid_argument("CollisionWorld::setContactTolerance: a body and itself");
        std::vector<std::uint32_t> &count = impl_->toleranceCount;
        if (count.size() < impl_->bodies.size())
            count.resize(impl_->bodies.size(), 0);
        const std::uint64_t key = pairKey(a.value, b.value);
        const auto it = impl_->tolerances.find(key);
        if (tolerance > 0.0)
        {
            Impl::Tolerance entry{tolerance, a, std::move(where), reach, reachAngle};
            if (it == impl_->tolerances.end())
            {
                impl_->tolerances.emplace(key, std::move(entry));
                ++count[a.value];
                ++count[b.value];
            }
            else
                it->second = std::move(entry);
        }
        else if (it != impl_->tolerances.end())
        {
            impl_->tolerances.erase(it);
            --count[a.value];
            --count[b.value];
        }
    }
    double CollisionWorld::contactTolerance(BodyId a, BodyId b) const
    {
        impl_->body(a);
        impl_->body(b);
        return impl_->tolerance(a, b);
    }
    void CollisionWorld::clearContactTolerances()
    {
        ++impl_->settingsRevision;
        impl_->tolerances.clear();
        impl_->toleranceCount.clear();
    }
    bool CollisionWorld::isContactAllowed(BodyId a, BodyId b) const
    {
        impl_->body(a);
        impl_->body(b);
        return impl_->allowed(a, b);
    }
    void CollisionWorld::clearAllowedContacts()
    {
        ++impl_->settingsRevision;
        impl_->allowedBitsValid = false;
        impl_->allowedBodies.clear();
        impl_->allowedBodyGroup.clear();
        impl_->allowedGroups.clear();
    }

    bool CollisionWorld::inCollision(BodyId body, double margin) const
    {
        const std::vector<BodyId> bodies{body};
        const GroupId group = impl_->body(body).group;
        return impl_->collisionQuery({bodies, &group, 1, false}, margin, nullptr, 0);
    }
    bool CollisionWorld::inCollision(GroupId group, double margin) const
    {
        return impl_->collisionQuery({impl_->group(group).bodies, &group, 1, true}, margin, nullptr, 0);
    }
    bool CollisionWorld::inCollision(const std::vector<GroupId> &groups, double margin) const
    {
        const std::vector<GroupId> unique = uniqueGroups(groups);
        const std::vector<BodyId> bodies = bodiesOf(unique);
        return impl_->collisionQuery({bodies, unique.data(), unique.size(), true}, margin, nullptr, 0);
    }
    std::vector<CollisionPair> CollisionWorld::collidingPairs(GroupId group, double margin, std::size_t maxPairs) const
    {
        std::vector<CollisionPair> pairs;
        if (maxPairs > 0)
            impl_->collisionQuery({impl_->group(group).bodies, &group, 1, true}, margin, &pairs, maxPairs);
        return pairs;
    }
    std::vector<CollisionPair> CollisionWorld::collidingPairs(const std::vector<GroupId> &groups, double margin,
                                                              std::size_t maxPairs) const
    {
        const std::vector<GroupId> unique = uniqueGroups(groups);
        const std::vector<BodyId> bodies = bodiesOf(unique);
        std::vector<CollisionPair> pairs;
        if (maxPairs > 0)
            impl_->collisionQuery({bodies, unique.data(), unique.size(), true}, margin, &pairs, maxPairs);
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
        const std::vector<BodyId> bodies{body};
        const GroupId group = impl_->body(body).group;
        return impl_->minDistanceQuery({bodies, &group, 1, false}, maxDistance);
    }
    DistanceResult CollisionWorld::minDistance(GroupId group, double maxDistance) const
    {
        return impl_->minDistanceQuery({impl_->group(group).bodies, &group, 1, true}, maxDistance);
    }
    DistanceResult CollisionWorld::minDistance(const std::vector<GroupId> &groups, double maxDistance) const
    {
        const std::vector<GroupId> unique = uniqueGroups(groups);
        const std::vector<BodyId> bodies = bodiesOf(unique);
        return impl_->minDistanceQuery({bodies, unique.data(), unique.size(), true}, maxDistance);
    }
    std::vector<DistanceResult> CollisionWorld::distancesBelow(GroupId group, double threshold) const
    {
        return impl_->distancesBelowQuery({impl_->group(group).bodies, &group, 1, true}, threshold);
    }
    std::vector<DistanceResult> CollisionWorld::closestBelow(GroupId group, double threshold, std::size_t count) const
    {
        if (count == 0)
            throw std::invalid_argument("CollisionWorld::closestBelow: count must be >= 1");
        return impl_->distancesBelowQuery({impl_->group(group).bodies, &group, 1, true}, threshold, count);
    }
    std::vector<DistanceResult> CollisionWorld::distancesBelow(const std::vector<GroupId> &groups,
                                                               double threshold) const
    {
        const std::vector<GroupId> unique = uniqueGroups(groups);
        const std::vector<BodyId> bodies = bodiesOf(unique);
        return impl_->distancesBelowQuery({bodies, unique.data(), unique.size(), true}, threshold);
    }

    std::vector<BodyId> CollisionWorld::bodiesOf(const std::vector<GroupId> &groups) const
    {
        std::vector<BodyId> out;
        for (GroupId g : groups)
        {
            const auto &b = impl_->group(g).bodies;
            out.insert(out.end(), b.begin(), b.end());
        }
        return out;
    }

    void CollisionWorld::setUseBroadPhase(bool use)
    {
        ++impl_->settingsRevision;
        impl_->broadPhase = use;
    }
    bool CollisionWorld::useBroadPhase() const
    {
        return impl_->broadPhase;
    }

    std::uint64_t CollisionWorld::settingsRevision() const
    {
        return impl_->settingsRevision;
    }

    void CollisionWorld::copySettingsFrom(const CollisionWorld &other)
    {
        if (&other == this)
            return;
        Impl &to = *impl_;
        const Impl &from = *other.impl_;
        if (to.bodies.size() != from.bodies.size() || to.groups.size() != from.groups.size())
            throw std::invalid_argument(
                "CollisionWorld::copySettingsFrom: the worlds differ in their groups or bodies");
        for (std::size_t g = 0; g < to.groups.size(); ++g)
        {
            if (to.groups[g].name != from.groups[g].name)
                throw std::invalid_argument("CollisionWorld::copySettingsFrom: group " + std::to_string(g) + " is '" +
                                            to.groups[g].name + "' here, '" + from.groups[g].name + "' there");
            to.groups[g].selfCollision = from.groups[g].selfCollision;
        }
        for (std::size_t b = 0; b < to.bodies.size(); ++b)
        {
            if (to.bodies[b].name != from.bodies[b].name)
                throw std::invalid_argument("CollisionWorld::copySettingsFrom: body " + std::to_string(b) + " is '" +
                                            to.bodies[b].name + "' here, '" + from.bodies[b].name + "' there");
            to.bodies[b].enabled = from.bodies[b].enabled;
        }
        to.allowedBodies = from.allowedBodies;
        to.allowedBodyGroup = from.allowedBodyGroup;
        to.allowedGroups = from.allowedGroups;
        to.allowedBits = from.allowedBits;
        to.allowedBitsSize = from.allowedBitsSize;
        to.allowedBitsValid = from.allowedBitsValid;
        to.tolerances = from.tolerances;
        to.toleranceCount = from.toleranceCount;
        to.broadPhase = from.broadPhase;
        ++to.settingsRevision;
    }
}  // namespace stamp::scene
