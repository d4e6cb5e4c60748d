// SPDX-License-Identifier: BSD-3-Clause
#include "PenetrationDepth.h"

#include <stamp/scene/SegmentDistance.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace stamp::scene::detail
{
    namespace
    {
        // A direction component below this (unit vectors) counts as zero when picking the
        // touching feature (face, edge, side line, cap) of a shape.
        constexpr double kFeatureTolerance = 1e-9;
        // Within this of a kink of the overlap function the exact kink point is tried.
        constexpr double kKinkTolerance = 1e-6;
        // Nelder-Mead stops when its simplex is this small (radians, about): coarsely for all
        // seeds, finely for the best. At a smooth minimum the overlap's error is quadratic in
        // the direction's; minima on kinks are made exact by polishKinks.
        constexpr double kCoarseTolerance = 2e-3;
        constexpr double kFineTolerance = 1e-9;
        constexpr int kMaxSimplexIterations = 300;
        constexpr int kNumSeeds = 5;
        constexpr int kNumSphereSamples = 128;

        /** The overlap of the two shapes along a unit direction n (from B towards A):
            h_B(n) + h_A(-n) = c . n + sum_k w_k |u_k . n| + sum_j r_j |a_j x n| + constant, with c
            the offset of the centres (all our primitives are centrally symmetric). Box half
            extents and cylinder/capsule half lengths give the |u . n| terms, cylinder radii the
            disc terms |a x n| (the norm of n's part orthogonal to the axis), sphere and capsule
            radii the constant. The terms are kinked where u . n = 0 (great circles) and at the
            poles of the discs; elsewhere the function is smooth. */
        struct Overlap
        {
            Eigen::Vector3d c{Eigen::Vector3d::Zero()};
            std::array<Eigen::Vector3d, 6> u;
            std::array<double, 6> w{};
            int numU{0};
            std::array<Eigen::Vector3d, 2> disc;
            std::array<double, 2> discRadius{};
            int numDiscs{0};
            double constant{0.0};

            void add(const ConvexPrimitive &s)
            {
                const Eigen::Vector3d axis = s.rotation.col(2);
                switch (s.type)
                {
                    case Shape::Type::Box:
                        for (int i = 0; i < 3; ++i)
                        {
                            u[numU] = s.rotation.col(i);
                            w[numU++] = s.halfSize[i];
                        }
                        break;
                    case Shape::Type::Cylinder:
                        u[numU] = axis;
                        w[numU++] = s.halfLength;
                        disc[numDiscs] = axis;
                        discRadius[numDiscs++] = s.radius;
                        break;
                    case Shape::Type::Capsule:
                        u[numU] = axis;
                        w[numU++] = s.halfLength;
                        constant += s.radius;
                        break;
                    case Shape::Type::Sphere:
                        constant += s.radius;
                        break;
                    case Shape::Type::Mesh:
                        break;
                }
            }

            double operator()(const Eigen::Vector3d &n) const
            {
                double f = c.dot(n) + constant;
                for (int k = 0; k < numU; ++k)
                    f += w[k] * std::abs(u[k].dot(n));
                // |a x n| rather than sqrt(1 - (a . n)^2): exact near the pole, where the kink is.
                for (int j = 0; j < numDiscs; ++j)
                    f += discRadius[j] * disc[j].cross(n).norm();
                return f;
            }
        };

        struct Direction
        {
            Eigen::Vector3d n{Eigen::Vector3d::UnitZ()};
            double f{std::numeric_limits<double>::infinity()};
        };

        /** Fixed, nearly uniform directions (Fibonacci sphere): the coarse global search. */
        const std::array<Eigen::Vector3d, kNumSphereSamples> &sphereSamples()
        {
            static const std::array<Eigen::Vector3d, kNumSphereSamples> samples = [] {
                std::array<Eigen::Vector3d, kNumSphereSamples> s;
                const double golden = M_PI * (3.0 - std::sqrt(5.0));
                for (int i = 0; i < kNumSphereSamples; ++i)
                {
                    const double z = 1.0 - (2.0 * i + 1.0) / kNumSphereSamples;
                    const double rho = std::sqrt(1.0 - z * z);
                    s[static_cast<std::size_t>(i)] = Eigen::Vector3d(rho * std::cos(golden * i), rho * std::sin(golden * i), z);
                }
                return s;
            }();
            return samples;
        }

        /** The best few directions that are not close to each other: local minima of the overlap
            are separated (e.g. the two thin sides of a slab), and each seed is refined locally. */
        struct Seeds
        {
            std::array<Direction, kNumSeeds> best;
            int size{0};

            void offer(const Overlap &f, const Eigen::Vector3d &n)
            {
                const double value = f(n);
                if (!std::isfinite(value))
                    return;
                // Strict comparisons: among equal values the first offered wins.
                for (int i = 0; i < size; ++i)
                {
                    if (best[static_cast<std::size_t>(i)].n.dot(n) > 0.95)
                    {
                        if (value < best[static_cast<std::size_t>(i)].f)
                        {
                            best[static_cast<std::size_t>(i)] = {n, value};
                            sort();
                        }
                        return;
                    }
                }
                if (size < kNumSeeds)
                    best[static_cast<std::size_t>(size++)] = {n, value};
                else if (value < best[kNumSeeds - 1].f)
                    best[kNumSeeds - 1] = {n, value};
                else
                    return;
                sort();
            }

            void offerBoth(const Overlap &f, const Eigen::Vector3d &v)
            {
                const double norm = v.norm();
                if (!(norm > 1e-9))
                    return;
                offer(f, v / norm);
                offer(f, -v / norm);
            }

            void sort()
            {
                for (int i = 1; i < size; ++i)
                    for (int j = i; j > 0 && best[static_cast<std::size_t>(j)].f < best[static_cast<std::size_t>(j - 1)].f; --j)
                        std::swap(best[static_cast<std::size_t>(j)], best[static_cast<std::size_t>(j - 1)]);
            }
        };

        /** Nelder-Mead in the tangent chart x -> normalize(n + x1 t1 + x2 t2) at the current
            direction: derivative-free, so the kinks of the overlap do not matter to it. */
        void nelderMead(const Overlap &f, Direction &d, double step, double tolerance)
        {
            const Eigen::Vector3d n0 = d.n;
            const Eigen::Vector3d t1 = n0.unitOrthogonal();
            const Eigen::Vector3d t2 = n0.cross(t1);
            auto at = [&](const Eigen::Vector2d &x) -> Eigen::Vector3d {
                return (n0 + x[0] * t1 + x[1] * t2).normalized();
            };
            std::array<Eigen::Vector2d, 3> x{Eigen::Vector2d::Zero(), Eigen::Vector2d(step, 0.0), Eigen::Vector2d(0.0, step)};
            std::array<double, 3> v{d.f, f(at(x[1])), f(at(x[2]))};
            auto order = [&] {
                for (int i = 1; i < 3; ++i)
                    for (int j = i; j > 0 && v[static_cast<std::size_t>(j)] < v[static_cast<std::size_t>(j - 1)]; --j)
                    {
                        std::swap(v[static_cast<std::size_t>(j)], v[static_cast<std::size_t>(j - 1)]);
                        std::swap(x[static_cast<std::size_t>(j)], x[static_cast<std::size_t>(j - 1)]);
                    }
            };
            for (int iteration = 0; iteration < kMaxSimplexIterations; ++iteration)
            {
                order();
                if ((x[1] - x[0]).lpNorm<Eigen::Infinity>() < tolerance &&
                    (x[2] - x[0]).lpNorm<Eigen::Infinity>() < tolerance)
                    break;
                const Eigen::Vector2d centroid = 0.5 * (x[0] + x[1]);
                const Eigen::Vector2d reflected = 2.0 * centroid - x[2];
                const double fr = f(at(reflected));
                if (fr < v[0])
                {
                    const Eigen::Vector2d expanded = 3.0 * centroid - 2.0 * x[2];
                    const double fe = f(at(expanded));
                    if (fe < fr)
                    {
                        x[2] = expanded;
                        v[2] = fe;
                    }
                    else
                    {
                        x[2] = reflected;
                        v[2] = fr;
                    }
                    continue;
                }
                if (fr < v[1])
                {
                    x[2] = reflected;
                    v[2] = fr;
                    continue;
                }
                const bool outside = fr < v[2];
                const Eigen::Vector2d contracted = outside ? Eigen::Vector2d(0.5 * (centroid + reflected))
                                                           : Eigen::Vector2d(0.5 * (centroid + x[2]));
                const double fc = f(at(contracted));
                if (fc < (outside ? fr : v[2]))
                {
                    x[2] = contracted;
                    v[2] = fc;
                    continue;
                }
                for (int i = 1; i < 3; ++i)
                {
                    x[static_cast<std::size_t>(i)] = 0.5 * (x[0] + x[static_cast<std::size_t>(i)]);
                    v[static_cast<std::size_t>(i)] = f(at(x[static_cast<std::size_t>(i)]));
                }
            }
            order();
            if (v[0] < d.f)
                d = {at(x[0]), v[0]};
        }

        /** Golden-section search of the overlap along the great circle orthogonal to u, within
            `range` radians of d: the minimizer often lies on such a kink (a box edge's normals,
            a cylinder's side), where Nelder-Mead only creeps along the valley. */
        void searchCircle(const Overlap &f, const Eigen::Vector3d &u, double range, Direction &d)
        {
            Eigen::Vector3d p = d.n - u.dot(d.n) * u;
            const double norm = p.norm();
            if (!(norm > 0.5))
                return;
            p /= norm;
            const Eigen::Vector3d q = u.cross(p);
            auto at = [&](double phi) -> Eigen::Vector3d { return std::cos(phi) * p + std::sin(phi) * q; };
            const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
            double lo = -range;
            double hi = range;
            double x1 = hi - ratio * (hi - lo);
            double x2 = lo + ratio * (hi - lo);
            double f1 = f(at(x1));
            double f2 = f(at(x2));
            for (int i = 0; i < 80 && hi - lo > 1e-13; ++i)
            {
                if (f1 <= f2)
                {
                    hi = x2;
                    x2 = x1;
                    f2 = f1;
                    x1 = hi - ratio * (hi - lo);
                    f1 = f(at(x1));
                }
                else
                {
                    lo = x1;
                    x1 = x2;
                    f1 = f2;
                    x2 = lo + ratio * (hi - lo);
                    f2 = f(at(x2));
                }
            }
            for (const double phi : {0.0, x1, x2})
            {
                const Eigen::Vector3d n = at(phi);
                const double value = f(n);
                if (value < d.f)
                    d = {n, value};
            }
        }

        /** Near a kink, the kink itself: a disc's pole, the crossing of two kink circles (a face
            normal of a box, a box edge crossed with a cylinder axis, ...) or the best point on one
            kink circle. These are exact where Nelder-Mead is only close. */
        void polishKinks(const Overlap &f, Direction &d, double range)
        {
            auto tryDirection = [&](const Eigen::Vector3d &m) {
                const double norm = m.norm();
                if (!(norm > 1e-9))
                    return;
                const Eigen::Vector3d n = m.dot(d.n) >= 0.0 ? Eigen::Vector3d(m / norm) : Eigen::Vector3d(-m / norm);
                const double value = f(n);
                if (value <= d.f)
                    d = {n, value};
            };
            for (int j = 0; j < f.numDiscs; ++j)
                if (f.disc[static_cast<std::size_t>(j)].cross(d.n).norm() < kKinkTolerance)
                    tryDirection(f.disc[static_cast<std::size_t>(j)]);
            std::array<int, 6> active{};
            int numActive = 0;
            for (int k = 0; k < f.numU; ++k)
                if (std::abs(f.u[static_cast<std::size_t>(k)].dot(d.n)) < kKinkTolerance)
                    active[static_cast<std::size_t>(numActive++)] = k;
            for (int i = 0; i < numActive; ++i)
                for (int j = i + 1; j < numActive; ++j)
                {
                    const Eigen::Vector3d m = f.u[static_cast<std::size_t>(active[static_cast<std::size_t>(i)])].cross(
                        f.u[static_cast<std::size_t>(active[static_cast<std::size_t>(j)])]);
                    if (m.norm() > 1e-6)
                        tryDirection(m);
                }
            for (int i = 0; i < numActive; ++i)
                searchCircle(f, f.u[static_cast<std::size_t>(active[static_cast<std::size_t>(i)])], range, d);
        }

        /** Local minimum of the overlap near a (coarsely refined) seed: Nelder-Mead, then the
            kinks, restarted with a fresh small simplex while that still gains (a simplex can
            collapse across a kink valley before reaching its bottom). */
        void refine(const Overlap &f, Direction &d)
        {
            double step = 1e-3;
            for (int round = 0; round < 6; ++round)
            {
                const double before = d.f;
                nelderMead(f, d, step, kFineTolerance);
                polishKinks(f, d, step);
                if (round > 0 && !(d.f < before - 1e-15 * (1.0 + std::abs(before))))
                    break;
                step = 1e-4;
            }
        }

        /** The set of points of a shape that are extreme along a direction: a point, a segment
            (centre p, half vector e1), a rectangle (centre p, orthogonal half vectors e1, e2) or
            a disc (centre p, normal axis, radius). */
        struct Feature
        {
            enum class Kind
            {
                Point,
                Segment,
                Rectangle,
                Disc
            };
            Kind kind{Kind::Point};
            Eigen::Vector3d p{Eigen::Vector3d::Zero()};
            Eigen::Vector3d e1{Eigen::Vector3d::Zero()};
            Eigen::Vector3d e2{Eigen::Vector3d::Zero()};
            Eigen::Vector3d axis{Eigen::Vector3d::UnitZ()};
            double radius{0.0};

            /** Closest point of the feature to x (x near the feature's plane). */
            Eigen::Vector3d project(const Eigen::Vector3d &x) const
            {
                const Eigen::Vector3d v = x - p;
                switch (kind)
                {
                    case Kind::Point:
                        return p;
                    case Kind::Segment:
                        return p + std::clamp(v.dot(e1) / e1.squaredNorm(), -1.0, 1.0) * e1;
                    case Kind::Rectangle:
                        return p + std::clamp(v.dot(e1) / e1.squaredNorm(), -1.0, 1.0) * e1 +
                               std::clamp(v.dot(e2) / e2.squaredNorm(), -1.0, 1.0) * e2;
                    case Kind::Disc:
                    {
                        Eigen::Vector3d radial = v - v.dot(axis) * axis;
                        const double r = radial.norm();
                        if (r > radius)
                            radial *= radius / r;
                        return p + radial;
                    }
                }
                return p;
            }
        };

        Feature supportFeature(const ConvexPrimitive &s, const Eigen::Vector3d &dir)
        {
            Feature f;
            f.p = s.centre;
            const Eigen::Vector3d axis = s.rotation.col(2);
            switch (s.type)
            {
                case Shape::Type::Box:
                {
                    int free = 0;
                    for (int i = 0; i < 3; ++i)
                    {
                        const double di = s.rotation.col(i).dot(dir);
                        const Eigen::Vector3d half = s.halfSize[i] * s.rotation.col(i);
                        if (std::abs(di) > kFeatureTolerance)
                            f.p += di > 0.0 ? half : Eigen::Vector3d(-half);
                        else if (free++ == 0)
                            f.e1 = half;
                        else
                            f.e2 = half;
                    }
                    f.kind = free == 0 ? Feature::Kind::Point : (free == 1 ? Feature::Kind::Segment : Feature::Kind::Rectangle);
                    break;
                }
                case Shape::Type::Cylinder:
                {
                    const double dz = axis.dot(dir);
                    const Eigen::Vector3d radial = dir - dz * axis;
                    const double rho = radial.norm();
                    const Eigen::Vector3d cap = (dz >= 0.0 ? s.halfLength : -s.halfLength) * axis;
                    if (rho < kFeatureTolerance)
                    {
                        f.kind = Feature::Kind::Disc;
                        f.p += cap;
                        f.axis = axis;
                        f.radius = s.radius;
                    }
                    else if (std::abs(dz) < kFeatureTolerance)
                    {
                        f.kind = Feature::Kind::Segment;
                        f.p += (s.radius / rho) * radial;
                        f.e1 = s.halfLength * axis;
                    }
                    else
                        f.p += cap + (s.radius / rho) * radial;
                    break;
                }
                case Shape::Type::Capsule:
                {
                    const double dz = axis.dot(dir);
                    if (std::abs(dz) < kFeatureTolerance && s.halfLength > 0.0)
                    {
                        f.kind = Feature::Kind::Segment;
                        f.p += s.radius * dir;
                        f.e1 = s.halfLength * axis;
                    }
                    else
                        f.p += (dz >= 0.0 ? s.halfLength : -s.halfLength) * axis + s.radius * dir;
                    break;
                }
                case Shape::Type::Sphere:
                    f.p += s.radius * dir;
                    break;
                case Shape::Type::Mesh:
                    break;
            }
            return f;
        }

        /** Where two features (in one plane) meet, as a point of each: a common point by
            alternating projections, or their closest points if they do not meet. */
        struct Contact
        {
            Eigen::Vector3d onA;
            Eigen::Vector3d onB;
        };

        Contact commonPointByProjections(const Feature &a, const Feature &b, Eigen::Vector3d x)
        {
            for (int i = 0; i < 100; ++i)
            {
                const Eigen::Vector3d next = b.project(a.project(x));
                if ((next - x).squaredNorm() < 1e-30)
                {
                    x = next;
                    break;
                }
                x = next;
            }
            return {a.project(x), x};
        }

        /** The middle of the part of segment s inside region r (same plane): the contact of a
            line lying on a face is an interval, and its middle is where the one-sided rotational
            derivatives average (what central finite differences see). */
        Contact segmentInRegion(const Feature &s, const Feature &r)
        {
            double lo = -1.0;
            double hi = 1.0;
            const Eigen::Vector3d v = s.p - r.p;
            auto slab = [&](const Eigen::Vector3d &e) {
                // -1 <= (v + t e1) . e / |e|^2 <= 1
                const double e2 = e.squaredNorm();
                const double a = v.dot(e) / e2;
                const double b = s.e1.dot(e) / e2;
                if (std::abs(b) < 1e-15)
                {
                    if (std::abs(a) > 1.0)
                        hi = lo - 1.0;
                    return;
                }
                const double t1 = (-1.0 - a) / b;
                const double t2 = (1.0 - a) / b;
                lo = std::max(lo, std::min(t1, t2));
                hi = std::min(hi, std::max(t1, t2));
            };
            if (r.kind == Feature::Kind::Rectangle)
            {
                slab(r.e1);
                slab(r.e2);
            }
            else
            {
                // |P (v + t e1)|^2 <= radius^2 with P the projection orthogonal to the axis.
                const Eigen::Vector3d pv = v - v.dot(r.axis) * r.axis;
                const Eigen::Vector3d pe = s.e1 - s.e1.dot(r.axis) * r.axis;
                const double qa = pe.squaredNorm();
                const double qb = 2.0 * pv.dot(pe);
                const double qc = pv.squaredNorm() - r.radius * r.radius;
                const double disc = qb * qb - 4.0 * qa * qc;
                if (qa < 1e-30 || disc < 0.0)
                {
                    if (qc > 0.0)
                        hi = lo - 1.0;
                }
                else
                {
                    const double root = std::sqrt(disc);
                    lo = std::max(lo, (-qb - root) / (2.0 * qa));
                    hi = std::min(hi, (-qb + root) / (2.0 * qa));
                }
            }
            if (lo <= hi)
            {
                const Eigen::Vector3d x = s.p + 0.5 * (lo + hi) * s.e1;
                return {x, r.project(x)};
            }
            return commonPointByProjections(s, r, s.p);
        }

        /** The contact of the features of A (moved onto B's plane) and of B. */
        Contact contactPoint(const Feature &a, const Feature &b)
        {
            using Kind = Feature::Kind;
            if (a.kind == Kind::Point)
                return {a.p, b.project(a.p)};
            if (b.kind == Kind::Point)
                return {a.project(b.p), b.p};
            if (a.kind == Kind::Segment && b.kind == Kind::Segment)
            {
                const Eigen::Vector3d da = a.e1.normalized();
                if (da.cross(b.e1.normalized()).norm() > 1e-9)
                {
                    Eigen::Vector3d ca, cb;
                    closestSegmentPoints(a.p - a.e1, a.p + a.e1, b.p - b.e1, b.p + b.e1, ca, cb);
                    return {ca, cb};
                }
                // Parallel: the middle of their common stretch.
                const double la = a.e1.norm();
                const double t0 = (b.p - b.e1 - a.p).dot(da);
                const double t1 = (b.p + b.e1 - a.p).dot(da);
                const double lo = std::max(-la, std::min(t0, t1));
                const double hi = std::min(la, std::max(t0, t1));
                const Eigen::Vector3d onA = a.p + (lo <= hi ? 0.5 * (lo + hi) : (t0 + t1 > 0.0 ? la : -la)) * da;
                return {onA, b.project(onA)};
            }
            if (a.kind == Kind::Segment)
                return segmentInRegion(a, b);
            if (b.kind == Kind::Segment)
            {
                const Contact c = segmentInRegion(b, a);
                return {c.onB, c.onA};
            }
            return commonPointByProjections(a, b, 0.5 * (a.p + b.p));
        }
    }  // namespace

    ConvexPrimitive ConvexPrimitive::from(const Shape &shape, const Eigen::Isometry3d &X_world_shape)
    {
        ConvexPrimitive p;
        p.type = shape.type;
        p.centre = X_world_shape.translation();
        p.rotation = X_world_shape.linear();
        p.halfSize = 0.5 * shape.size;
        p.radius = shape.radius;
        p.halfLength = 0.5 * shape.length;
        return p;
    }

    ConvexDistance convexSignedDistance(const ConvexPrimitive &a, const ConvexPrimitive &b)
    {
        Overlap f;
        f.c = b.centre - a.centre;
        f.add(a);
        f.add(b);

        // Seeds: the centre direction first (it wins ties), the directions where kinks cross
        // (face normals, axes, their cross products: the exact answer for flat contacts), then a
        // coarse covering of the sphere.
        Seeds seeds;
        seeds.offerBoth(f, -f.c);
        if (seeds.size == 0)
            seeds.offer(f, Eigen::Vector3d::UnitZ());
        for (int k = 0; k < f.numU; ++k)
        {
            seeds.offerBoth(f, f.u[static_cast<std::size_t>(k)]);
            for (int l = k + 1; l < f.numU; ++l)
                seeds.offerBoth(f, f.u[static_cast<std::size_t>(k)].cross(f.u[static_cast<std::size_t>(l)]));
        }
        for (const Eigen::Vector3d &n : sphereSamples())
            seeds.offer(f, n);

        // Every seed's basin roughly, then the best one exactly.
        Direction best;
        for (int i = 0; i < seeds.size; ++i)
        {
            Direction d = seeds.best[static_cast<std::size_t>(i)];
            nelderMead(f, d, 0.06, kCoarseTolerance);
            if (d.f < best.f)
                best = d;
        }
        refine(f, best);

        ConvexDistance out;
        out.normal = best.n;
        out.distance = -best.f;
        // Touching features: A's extreme points along -n, B's along +n. A's are moved by the
        // depth onto B's plane to find where they meet.
        Feature fa = supportFeature(a, -best.n);
        const Feature fb = supportFeature(b, best.n);
        fa.p += best.f * best.n;
        const Contact c = contactPoint(fa, fb);
        out.pointB = c.onB;
        // Both points lie in B's plane up to the feature tolerance; keep distance == n . (pointA
        // - pointB) exact anyway (the optimizer's gradients rely on it).
        out.pointA = c.onA - (best.f + best.n.dot(c.onA - c.onB)) * best.n;
        return out;
    }
}  // namespace stamp::scene::detail
